//! Wavefront OBJ, parsed from bytes, as a point cloud: its vertices, their normals, and the faces
//! as triangles over them.
//!
//! Read:
//! - `v x y z [w]` and `v x y z r g b` (the vertex-colour extension). Colours are kept only when
//!   every vertex has them. Their scale is 0..1 (scaled by 255, rounded) unless some colour value of
//!   the file exceeds 1, in which case the file's colours are read as 0..255 (rounded, clamped).
//! - `vn x y z`.
//! - `f` corners in the forms `v`, `v/vt`, `v//vn`, `v/vt/vn`; negative indices count back from the
//!   last `v` (or `vn`) defined before that face line. Indices are checked once the whole file is read.
//!   A face needs at least 3 corners (fewer is an error naming the line).
//!
//! Triangles: each face of n corners becomes the fan (0, i, i+1) for i in 1..n-1 over its vertex
//! indices (0-based, relative ones resolved), in file order, as [`Cloud::triangles`]; `None`
//! when the file has no `f` line.
//!
//! Normals: when some face corner references a `vn`, each vertex's normal is the average direction
//! of all the `vn` its corners reference (their normalised sum; the plain sum when that vanishes).
//! A vertex no face gives a normal to then takes `vn` number i when the file has exactly as many
//! `vn` as `v`, and is an error otherwise. When no face references a `vn`, normals pair `vn` i with
//! `v` i if the counts agree, and are absent when the file has no `vn`; any other count is an error.
//!
//! Every other statement (`vt`, `vp`, `o`, `g`, `s`, `l`, `p`, `usemtl`, `mtllib`, …) is ignored.
//! NaN or infinite numbers in `v` and `vn` are refused, naming the line.

use super::cloud::{Cloud, FormatError};
use super::lines::text_lines;

fn err(message: impl Into<String>) -> FormatError {
    FormatError::new(message)
}

fn number(tok: &str, line: usize, what: &str) -> Result<f64, FormatError> {
    let v: f64 = tok.parse().map_err(|_| {
        let shown: String = tok.chars().take(40).collect();
        err(format!("line {line}: '{shown}' is not a number ({what})"))
    })?;
    if v.is_nan() {
        return Err(err(format!("line {line}: {what} is NaN")));
    }
    if v.is_infinite() {
        return Err(err(format!("line {line}: {what} is infinite")));
    }
    Ok(v)
}

/// Resolves an OBJ index (1-based, or negative = relative to `defined`) to 0-based.
/// The upper bound is checked later, against the final count.
fn resolve(tok: &str, defined: usize, line: usize, what: &str) -> Result<usize, FormatError> {
    let i: i64 = tok.parse().map_err(|_| {
        let shown: String = tok.chars().take(40).collect();
        err(format!("line {line}: '{shown}' is not a {what} index"))
    })?;
    if i > 0 {
        usize::try_from(i - 1)
            .map_err(|_| err(format!("line {line}: {what} index {i} is too large")))
    } else if i < 0 {
        let back = i.unsigned_abs();
        if back as u128 > defined as u128 {
            return Err(err(format!(
                "line {line}: {what} index {i} points before the first {what}"
            )));
        }
        Ok(defined - back as usize)
    } else {
        Err(err(format!("line {line}: {what} index 0 is invalid (OBJ indices start at 1)")))
    }
}

/// Parses an OBJ file into a [`Cloud`] of dimension 3 (its vertices).
pub fn parse_obj(bytes: &[u8]) -> Result<Cloud, FormatError> {
    if bytes.is_empty() {
        return Err(err("empty file"));
    }
    let mut positions: Vec<f64> = Vec::new();
    let mut vertex_lines: Vec<usize> = Vec::new();
    let mut raw_colors: Vec<f64> = Vec::new();
    let mut all_colored = true;
    let mut vn: Vec<f64> = Vec::new();
    // (vertex index, normal index, line) for every face corner that references a vn.
    let mut corners: Vec<(usize, usize, usize)> = Vec::new();
    // Largest vertex index referenced by any face, with its line, for the final range check.
    let mut max_v: Option<(usize, usize)> = None;
    // The faces' fans (3 vertex indices per triangle), and the corners of the current face.
    let mut triangles: Vec<u32> = Vec::new();
    let mut face: Vec<u32> = Vec::new();

    for line in text_lines(bytes) {
        let (line_no, text) = line?;
        let mut tokens = text.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        match keyword {
            "v" => {
                let t: Vec<&str> = tokens.collect();
                if !matches!(t.len(), 3 | 4 | 6) {
                    return Err(err(format!(
                        "line {line_no}: v expects 3 numbers (or x y z w, or x y z r g b), found {}",
                        t.len()
                    )));
                }
                for (k, name) in ["x", "y", "z"].iter().enumerate() {
                    positions.push(number(t[k], line_no, name)?);
                }
                if t.len() == 4 {
                    number(t[3], line_no, "w")?;
                }
                if t.len() == 6 {
                    if all_colored {
                        for (k, name) in ["red", "green", "blue"].iter().enumerate() {
                            raw_colors.push(number(t[3 + k], line_no, name)?);
                        }
                    }
                } else {
                    all_colored = false;
                    raw_colors = Vec::new();
                }
                vertex_lines.push(line_no);
            }
            "vn" => {
                let t: Vec<&str> = tokens.collect();
                if t.len() != 3 {
                    return Err(err(format!(
                        "line {line_no}: vn expects 3 numbers, found {}",
                        t.len()
                    )));
                }
                for (k, name) in ["nx", "ny", "nz"].iter().enumerate() {
                    vn.push(number(t[k], line_no, name)?);
                }
            }
            "f" => {
                let nv = positions.len() / 3;
                let nn = vn.len() / 3;
                let mut n_corners = 0usize;
                face.clear();
                for corner in tokens {
                    n_corners += 1;
                    let mut parts = corner.split('/');
                    let vtok = parts.next().unwrap_or("");
                    let v = resolve(vtok, nv, line_no, "vertex")?;
                    if max_v.is_none_or(|(m, _)| v > m) {
                        max_v = Some((v, line_no));
                    }
                    // An index beyond u32 is beyond the vertex count too: refused below.
                    face.push(u32::try_from(v).unwrap_or(u32::MAX));
                    let _vt = parts.next();
                    if let Some(ntok) = parts.next() {
                        if !ntok.is_empty() {
                            let n = resolve(ntok, nn, line_no, "normal")?;
                            if n >= nn {
                                return Err(err(format!(
                                    "line {line_no}: normal index {} but only {nn} vn defined so far",
                                    n + 1
                                )));
                            }
                            corners.push((v, n, line_no));
                        }
                    }
                    if parts.next().is_some() {
                        let shown: String = corner.chars().take(40).collect();
                        return Err(err(format!(
                            "line {line_no}: face corner '{shown}' has more than 3 parts"
                        )));
                    }
                }
                if n_corners < 3 {
                    return Err(err(format!(
                        "line {line_no}: a face needs at least 3 corners, found {n_corners}"
                    )));
                }
                for i in 1..face.len() - 1 {
                    triangles.extend_from_slice(&[face[0], face[i], face[i + 1]]);
                }
            }
            _ => {}
        }
    }

    let n = positions.len() / 3;
    if n == 0 {
        return Err(err("no points (the file has no v lines)"));
    }
    if let Some((m, line)) = max_v {
        if m >= n {
            return Err(err(format!(
                "line {line}: vertex index {} but the file has {n} vertices",
                m + 1
            )));
        }
    }
    let nn = vn.len() / 3;
    let normals = if !corners.is_empty() {
        let mut sum = vec![0.0f64; n * 3];
        let mut has = vec![false; n];
        for &(v, k, _) in &corners {
            for c in 0..3 {
                sum[v * 3 + c] += vn[k * 3 + c];
            }
            has[v] = true;
        }
        for i in 0..n {
            let s = &mut sum[i * 3..i * 3 + 3];
            if !has[i] {
                if nn == n {
                    s.copy_from_slice(&vn[i * 3..i * 3 + 3]);
                    continue;
                }
                return Err(err(format!(
                    "vertex {} (line {}): no normal: no face gives it a vn, and the file has {nn} vn for {n} v",
                    i + 1,
                    vertex_lines[i]
                )));
            }
            let l = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            if l > 0.0 && l.is_finite() {
                for c in s.iter_mut() {
                    *c /= l;
                }
            }
        }
        Some(sum)
    } else if nn == 0 {
        None
    } else if nn == n {
        Some(vn)
    } else {
        return Err(err(format!(
            "the file has {nn} vn for {n} v and no face pairs them (f v//vn): normals are ambiguous"
        )));
    };
    let colors = if all_colored && raw_colors.len() == n * 3 {
        let scale = if raw_colors.iter().any(|&c| c > 1.0) { 1.0 } else { 255.0 };
        Some(raw_colors.iter().map(|&c| (c * scale).round().clamp(0.0, 255.0) as u8).collect())
    } else {
        None
    };
    let triangles = (!triangles.is_empty()).then_some(triangles);
    Ok(Cloud { dim: 3, positions, normals, colors, triangles })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_normals_averaged_and_negative_indices() {
        let src = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 1 0 0\nf 1//1 2//1 3//1\nf -3//-1 -2//-2 -1//-2\n";
        let c = parse_obj(src).unwrap();
        let n = c.normals.unwrap();
        let h = 0.5f64.sqrt();
        // vertex 1 gets vn1 (face 1) and vn2 (face 2): average direction (1,0,1)/sqrt2.
        assert!((n[0] - h).abs() < 1e-12 && n[1].abs() < 1e-12 && (n[2] - h).abs() < 1e-12);
        // vertices 2 and 3 get vn1 twice.
        assert_eq!(&n[3..6], &[0.0, 0.0, 1.0]);
        assert_eq!(c.triangles.unwrap(), [0, 1, 2, 0, 1, 2]);
    }

    #[test]
    fn faces_are_fan_triangulated_with_relative_indices_resolved() {
        let src = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1 -2/2 -1/3\nv 2 2 0\nf 2/1/ -1 3\n";
        let c = parse_obj(src).unwrap();
        assert_eq!(c.triangles.unwrap(), [0, 1, 2, 0, 2, 3, 0, 2, 3, 1, 4, 2]);
        let c = parse_obj(b"v 0 0 0\nv 1 0 0\n").unwrap();
        assert_eq!(c.triangles, None, "no f line");
    }

    #[test]
    fn no_vn_no_normals() {
        let c = parse_obj(b"v 0 0 0 1 0 0\nv 1 0 0 0 0.5 1\nv 0 1 0 0 0 0\nf 1 2 3\n").unwrap();
        assert!(c.normals.is_none());
        assert_eq!(c.colors.unwrap(), vec![255, 0, 0, 0, 128, 255, 0, 0, 0]);
    }

    #[test]
    fn bad_indices() {
        assert!(parse_obj(b"v 0 0 0\nf 1 2 0\n").unwrap_err().message.contains("index 0"));
        assert!(parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err().message.contains("vertex index 3"));
        assert!(parse_obj(b"v 0 0 0\nf -2 1 1\n")
            .unwrap_err()
            .message
            .contains("before the first"));
        assert_eq!(parse_obj(b"v 0 0 0\nv 1 nan 0\n").unwrap_err().message, "line 2: y is NaN");
    }
}
