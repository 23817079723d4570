//! STL (stereolithography) meshes, binary and ascii, parsed from bytes as a point cloud: the
//! mesh's vertices become the points, their normals the area-weighted face normals, and the
//! facets the triangles over them.
//!
//! Read:
//! - Binary: an 80-byte header, a little-endian `u32` triangle count, then 50 bytes per triangle
//!   (facet normal, three vertices, all `f32`, and a `u16` attribute). A file is binary when its
//!   size is exactly `84 + 50 · count`; a larger file is binary with trailing bytes refused, a
//!   smaller one is truncated (refused, saying how many triangles the bytes hold). The count is
//!   never trusted for an allocation: buffers are sized by what the bytes can hold.
//! - Ascii: `solid [name]`, then `facet normal nx ny nz` / `outer loop` / three `vertex x y z` /
//!   `endloop` / `endfacet` blocks, `endsolid`. Keywords are matched case-insensitively; a facet
//!   with other than three vertices is an error naming its line. Several solids in one file are
//!   read as one mesh.
//! - Which: a file that starts with `solid` (after whitespace) and is not an exact binary size
//!   is ascii; anything else is binary.
//!
//! Vertices are welded: a vertex written with exactly the same coordinates as an earlier one is
//! the same point (exporters write every triangle's corners anew; files that already share
//! vertices, such as meshes converted from indexed formats, weld the same way). Points come in
//! the order of their first appearance.
//!
//! Triangles: each facet is kept as the 3 indices of its welded corners, in file order, as
//! [`Cloud::triangles`]; a facet whose corners weld to fewer than 3 distinct points is dropped
//! (it still counts as a triangle read, and still adds its zero area to its points' normals).
//! `None` when every facet is dropped.
//!
//! Normals: each point's normal is the sum of the cross products `(b − a) × (c − a)` of its
//! triangles (twice their area times their unit normal: area-weighted), orientated by the
//! corners' winding, except that a facet whose stored normal is non-zero and points against the
//! winding is turned (the stored normal decides the outside). A point whose triangles are all
//! degenerate gets a zero normal: the caller estimates normals then. NaN or infinite
//! coordinates are refused, naming the triangle (binary) or line (ascii).

use super::cloud::{Cloud, FormatError};
use super::lines::text_lines;
use std::collections::HashMap;

fn err(message: impl Into<String>) -> FormatError {
    FormatError::new(message)
}

const HEADER: usize = 84;
const TRIANGLE: usize = 50;

/// Parses a binary or ascii STL file into a [`Cloud`] (dimension 3, normals, no colours).
pub fn parse_stl(bytes: &[u8]) -> Result<Cloud, FormatError> {
    if bytes.is_empty() {
        return Err(err("empty file"));
    }
    let declared = (bytes.len() >= HEADER)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    let exact_binary = declared.is_some_and(|n| {
        n.checked_mul(TRIANGLE).and_then(|b| b.checked_add(HEADER)) == Some(bytes.len())
    });
    let text_start = bytes.iter().position(|c| !c.is_ascii_whitespace()).unwrap_or(bytes.len());
    let looks_ascii = bytes[text_start..].len() >= 5
        && bytes[text_start..text_start + 5].eq_ignore_ascii_case(b"solid");
    let mut mesh = Mesh::default();
    if !exact_binary && looks_ascii {
        read_ascii(bytes, &mut mesh)?;
    } else {
        let Some(n) = declared else {
            return Err(err(format!(
                "{} bytes: too short for a binary STL (84-byte header) and not ascii STL",
                bytes.len()
            )));
        };
        let held = (bytes.len() - HEADER) / TRIANGLE;
        if held < n {
            return Err(err(format!(
                "truncated: the header says {n} triangles but the {} bytes hold {held}",
                bytes.len()
            )));
        }
        if bytes.len() != HEADER + n * TRIANGLE {
            return Err(err(format!(
                "{} bytes of unexpected data after triangle {n}",
                bytes.len() - HEADER - n * TRIANGLE
            )));
        }
        mesh.reserve(n);
        let f = |b: &[u8], k: usize| {
            f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]) as f64
        };
        for t in 0..n {
            let b = &bytes[HEADER + t * TRIANGLE..HEADER + (t + 1) * TRIANGLE];
            let v: [f64; 12] = std::array::from_fn(|k| f(b, k));
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(err(format!(
                    "triangle {}: {} is {}",
                    t + 1,
                    if k < 3 { "the normal" } else { "a vertex" },
                    if v[k].is_nan() { "NaN" } else { "infinite" }
                )));
            }
            // A non-finite stored normal is ignored like a zero one would be.
            mesh.triangle(
                [v[0], v[1], v[2]],
                [[v[3], v[4], v[5]], [v[6], v[7], v[8]], [v[9], v[10], v[11]]],
            );
        }
    }
    mesh.finish()
}

fn read_ascii(bytes: &[u8], mesh: &mut Mesh) -> Result<(), FormatError> {
    let mut facet: Option<(usize, [f64; 3], Vec<[f64; 3]>)> = None;
    let mut saw_solid = false;
    for line in text_lines(bytes) {
        let (line_no, text) = line?;
        let mut tok = text.split_ascii_whitespace();
        let Some(key) = tok.next() else { continue };
        let key = key.to_ascii_lowercase();
        let numbers = |tok: std::str::SplitAsciiWhitespace<'_>,
                       what: &str|
         -> Result<[f64; 3], FormatError> {
            let v: Vec<&str> = tok.collect();
            if v.len() != 3 {
                return Err(err(format!(
                    "line {line_no}: {what} needs 3 numbers, found {}",
                    v.len()
                )));
            }
            let mut out = [0.0; 3];
            for (k, t) in v.iter().enumerate() {
                let x: f64 = t.parse().map_err(|_| {
                    err(format!(
                        "line {line_no}: '{}' is not a number ({what})",
                        t.chars().take(40).collect::<String>()
                    ))
                })?;
                if !x.is_finite() {
                    return Err(err(format!(
                        "line {line_no}: {what} is {}",
                        if x.is_nan() { "NaN" } else { "infinite" }
                    )));
                }
                out[k] = x;
            }
            Ok(out)
        };
        match key.as_str() {
            "solid" => saw_solid = true,
            "endsolid" | "outer" | "endloop" => {}
            "facet" => {
                if facet.is_some() {
                    return Err(err(format!(
                        "line {line_no}: facet inside a facet (missing endfacet)"
                    )));
                }
                let normal = match tok.next().map(|t| t.to_ascii_lowercase()) {
                    Some(t) if t == "normal" => numbers(tok, "facet normal")?,
                    _ => [0.0; 3],
                };
                facet = Some((line_no, normal, Vec::with_capacity(3)));
            }
            "vertex" => {
                let v = numbers(tok, "vertex")?;
                let Some((_, _, corners)) = facet.as_mut() else {
                    return Err(err(format!("line {line_no}: vertex outside a facet")));
                };
                if corners.len() == 3 {
                    return Err(err(format!("line {line_no}: a facet has more than 3 vertices")));
                }
                corners.push(v);
            }
            "endfacet" => {
                let Some((at, normal, corners)) = facet.take() else {
                    return Err(err(format!("line {line_no}: endfacet without facet")));
                };
                if corners.len() != 3 {
                    return Err(err(format!(
                        "line {at}: the facet has {} vertices, not 3",
                        corners.len()
                    )));
                }
                mesh.triangle(normal, [corners[0], corners[1], corners[2]]);
            }
            other => {
                return Err(err(format!(
                    "line {line_no}: unexpected '{}' in ascii STL",
                    other.chars().take(40).collect::<String>()
                )))
            }
        }
    }
    if !saw_solid {
        return Err(err("not an ascii STL (no 'solid' line)"));
    }
    if let Some((at, _, _)) = facet {
        return Err(err(format!(
            "line {at}: the facet is not closed (missing endfacet: truncated?)"
        )));
    }
    Ok(())
}

#[derive(Default)]
struct Mesh {
    index: HashMap<[u64; 3], usize>,
    positions: Vec<f64>,
    normals: Vec<f64>,
    /// Facets read (degenerate ones included).
    triangles: usize,
    /// 3 welded point indices per facet with 3 distinct corners.
    indices: Vec<u32>,
}

impl Mesh {
    fn reserve(&mut self, triangles: usize) {
        // Welded meshes have about half as many vertices as triangles.
        self.positions.reserve(3 * (triangles / 2 + 3));
        self.normals.reserve(3 * (triangles / 2 + 3));
        self.indices.reserve(3 * triangles);
    }

    fn point(&mut self, p: [f64; 3]) -> usize {
        // -0.0 and 0.0 are the same coordinate
        let key = p.map(|x| if x == 0.0 { 0u64 } else { x.to_bits() });
        let next = self.positions.len() / 3;
        let i = *self.index.entry(key).or_insert(next);
        if i == next {
            self.positions.extend_from_slice(&p);
            self.normals.extend_from_slice(&[0.0; 3]);
        }
        i
    }

    fn triangle(&mut self, stored: [f64; 3], [a, b, c]: [[f64; 3]; 3]) {
        self.triangles += 1;
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let mut n =
            [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        if n[0] * stored[0] + n[1] * stored[1] + n[2] * stored[2] < 0.0 {
            n = n.map(|x| -x);
        }
        let mut corners = [0u32; 3];
        for (corner, p) in corners.iter_mut().zip([a, b, c]) {
            let i = self.point(p);
            for k in 0..3 {
                self.normals[3 * i + k] += n[k];
            }
            // A point index fits u32 (2^32 points would be 100 GB of positions).
            *corner = u32::try_from(i).unwrap_or(u32::MAX);
        }
        let [i, j, k] = corners;
        if i != j && j != k && i != k {
            self.indices.extend_from_slice(&corners);
        }
    }

    fn finish(self) -> Result<Cloud, FormatError> {
        if self.triangles == 0 {
            return Err(err("no triangles"));
        }
        Ok(Cloud {
            dim: 3,
            positions: self.positions,
            normals: Some(self.normals),
            colors: None,
            triangles: (!self.indices.is_empty()).then_some(self.indices),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square in z = 0 as two triangles, binary, with the given stored normals.
    fn binary(triangles: &[[f32; 12]]) -> Vec<u8> {
        let mut out = vec![b' '; 80];
        out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for t in triangles {
            for x in t {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out.extend_from_slice(&[0, 0]);
        }
        out
    }

    const SQUARE: [[f32; 12]; 2] = [
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0],
    ];

    #[test]
    fn binary_vertices_are_welded_with_area_weighted_normals() {
        let c = parse_stl(&binary(&SQUARE)).unwrap();
        assert_eq!(c.len(), 4, "6 corners, 4 distinct vertices");
        assert_eq!(&c.positions[..6], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let n = c.normals.unwrap();
        // vertex 0 is in both triangles (area 1/2 each: cross products of length 1)
        assert_eq!(&n[..3], &[0.0, 0.0, 2.0]);
        assert!(n.chunks(3).all(|v| v[0] == 0.0 && v[1] == 0.0 && v[2] > 0.0));
    }

    #[test]
    fn triangles_index_the_welded_points() {
        let c = parse_stl(&binary(&SQUARE)).unwrap();
        assert_eq!(c.len(), 4);
        assert_eq!(c.triangles.unwrap(), [0, 1, 2, 0, 2, 3]);
        // A facet whose corners weld to 2 points is dropped; all dropped: None.
        let mut t = SQUARE.to_vec();
        t.push([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let c = parse_stl(&binary(&t)).unwrap();
        assert_eq!(c.triangles.unwrap(), [0, 1, 2, 0, 2, 3]);
        let c = parse_stl(&binary(&t[2..])).unwrap();
        assert_eq!((c.len(), c.triangles), (2, None));
    }

    #[test]
    fn a_stored_normal_against_the_winding_turns_the_facet() {
        let mut t = SQUARE;
        t[0][2] = -1.0;
        t[1][2] = -1.0;
        let n = parse_stl(&binary(&t)).unwrap().normals.unwrap();
        assert!(n.chunks(3).all(|v| v[2] < 0.0));
    }

    #[test]
    fn ascii_with_and_without_a_solid_name() {
        let src = b"solid square\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n\
                    FACET NORMAL 0 0 0\n OUTER LOOP\n VERTEX 0 0 0\n VERTEX 1 1 0\n VERTEX 0 1 0\n ENDLOOP\n ENDFACET\nendsolid square\n";
        let c = parse_stl(src).unwrap();
        assert_eq!(c.len(), 4);
        assert_eq!(&c.normals.unwrap()[..3], &[0.0, 0.0, 2.0]);
        let unnamed = b"solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\nvertex 0 2 0\nendloop\nendfacet\nendsolid\n";
        assert_eq!(parse_stl(unnamed).unwrap().len(), 3);
    }

    #[test]
    fn a_binary_file_whose_header_starts_with_solid_is_binary() {
        let mut b = binary(&SQUARE);
        b[..5].copy_from_slice(b"solid");
        assert_eq!(parse_stl(&b).unwrap().len(), 4);
    }

    #[test]
    fn bad_files_are_refused_with_the_place() {
        assert_eq!(parse_stl(b"").unwrap_err().message, "empty file");
        let b = binary(&SQUARE);
        let e = parse_stl(&b[..b.len() - 10]).unwrap_err().message;
        assert!(e.contains("truncated") && e.contains("hold 1"), "{e}");
        // a header claiming 4 billion triangles: refused before any allocation
        let mut huge = b.clone();
        huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse_stl(&huge).unwrap_err().message.contains("4294967295 triangles"));
        let mut nan = SQUARE;
        nan[1][4] = f32::NAN;
        assert_eq!(parse_stl(&binary(&nan)).unwrap_err().message, "triangle 2: a vertex is NaN");
        assert_eq!(parse_stl(&binary(&[])).unwrap_err().message, "no triangles");
        let open = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
        assert!(parse_stl(open).unwrap_err().message.contains("not closed"));
        let four = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\n";
        assert!(parse_stl(four).unwrap_err().message.contains("more than 3"));
        assert!(parse_stl(b"solid x\nvertex 0 0 nan\n").unwrap_err().message.contains("line 2"));
        assert!(parse_stl(b"hello").unwrap_err().message.contains("too short"));
    }
}
