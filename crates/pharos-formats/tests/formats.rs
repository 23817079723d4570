//! The format parsers against the real scans in `../shared/data`, against PLY files written here
//! in every encoding and scalar type, write → read round trips, and a deterministic mutation
//! fuzzer (seeded splitmix64, seeds printed on failure) that must never see a panic.
use pharos_formats::{parse_obj, parse_ply, parse_text, write_ply, Cloud, FormatError};
use pharos_test_support::{shared_dir, SplitMix64};
use std::path::PathBuf;

fn data(rel: &str) -> PathBuf {
    shared_dir().join("data").join(rel)
}

fn read(rel: &str) -> Vec<u8> {
    let p = data(rel);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn ply(rel: &str) -> Cloud {
    parse_ply(&read(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The count declared by `element vertex N` (read independently of the parser).
fn declared_vertices(bytes: &[u8]) -> usize {
    let end = bytes.windows(10).position(|w| w == b"end_header").unwrap();
    let head = std::str::from_utf8(&bytes[..end]).unwrap();
    let line = head.lines().find(|l| l.starts_with("element vertex")).unwrap();
    line.split_whitespace().nth(2).unwrap().parse().unwrap()
}

// ---------------------------------------------------------------- real files

#[test]
fn bunny_range_scans_obj_info_and_range_grid() {
    let names = [
        "bun000", "bun045", "bun090", "bun180", "bun270", "bun315", "chin", "ear_back", "top2",
        "top3",
    ];
    let mut total = 0;
    for name in names {
        let rel = format!("stanford_bunny/data/{name}.ply");
        let bytes = read(&rel);
        let c = parse_ply(&bytes).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(c.len(), declared_vertices(&bytes), "{rel}");
        assert!(c.normals.is_none() && c.colors.is_none());
        assert!(all_finite(&c.positions));
        total += c.len();
    }
    assert_eq!(total, 362_272);
    // First vertex of bun000, parsed by hand from the text.
    let bytes = read("stanford_bunny/data/bun000.ply");
    let text = String::from_utf8_lossy(&bytes);
    let first: Vec<f64> = text
        .lines()
        .skip_while(|l| *l != "end_header")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let c = parse_ply(&bytes).unwrap();
    assert_eq!(&c.positions[..3], &first[..3]);
}

#[test]
fn bunny_zippered_mesh_with_extra_vertex_properties() {
    let c = ply("stanford_bunny/reconstruction/bun_zipper.ply");
    assert_eq!(c.len(), 35_947);
    assert!(c.normals.is_none());
    let c = ply("stanford_bunny/reconstruction/bun_zipper_res3.ply");
    assert_eq!(c.len(), 1_889);
}

#[test]
fn igea_tristrips() {
    let c = ply("igea_cyberware/igea.ply");
    assert_eq!(c.len(), 134_345);
    assert!(all_finite(&c.positions));
}

#[test]
fn fumane_blade_int_property_and_empty_custom_element() {
    let c = ply("lithic_blade_fumane_neurolithic/test_annotated_mesh.ply");
    assert_eq!(c.len(), 27_874);
    assert!(c.normals.is_none());
    assert!(all_finite(&c.positions));
}

#[test]
fn aafr_pairs_double_properties_colours_and_non_unit_normals() {
    let cases = [
        ("FigurineS3/fracture_1_2", true),
        ("FigurineS4/fracture_1_2", false),
        ("FrescoDAM/fracture_2_10", true),
        ("FrescoRepair/fracture_2_3", true),
        ("Pot/fracture_1_2", false),
    ];
    for (case, coloured) in cases {
        for obj in ["obj1", "obj2"] {
            let rel = format!("real_fracture_pairs_aafr/{case}/objects/{obj}_challenge.ply");
            let bytes = read(&rel);
            let c = parse_ply(&bytes).unwrap_or_else(|e| panic!("{rel}: {e}"));
            assert_eq!(c.len(), declared_vertices(&bytes), "{rel}");
            let n = c.normals.as_ref().expect("normals");
            assert!(all_finite(n));
            assert_eq!(c.colors.is_some(), coloured, "{rel}");
            if case.starts_with("FrescoRepair") {
                let off_unit = n
                    .chunks_exact(3)
                    .filter(|v| {
                        ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() > 1e-3
                    })
                    .count();
                assert!(
                    off_unit > c.len() / 2,
                    "{rel}: normals are stored as given, not renormalised"
                );
            }
        }
    }
}

#[test]
fn derived_meshes_with_normals() {
    for rel in [
        "libigl_scans/armadillo_normals.ply",
        "libigl_scans/decimated-max_normals.ply",
        "libigl_scans/fertility_normals.ply",
        "nefertiti/nefertiti_normals.ply",
        "lithic_flakes_lithics3d/converted_ply/demoFlake1.ply",
    ] {
        let bytes = read(rel);
        let c = parse_ply(&bytes).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(c.len(), declared_vertices(&bytes), "{rel}");
        let n = c.normals.as_ref().unwrap();
        for v in n.chunks_exact(3) {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((l - 1.0).abs() < 1e-5, "{rel}: |n| = {l}");
        }
    }
}

#[test]
fn armadillo_obj_matches_its_derived_ply() {
    let obj = parse_obj(&read("libigl_scans/armadillo.obj")).unwrap();
    assert_eq!(obj.len(), 43_243);
    assert!(obj.normals.is_none(), "the OBJ has no vn");
    let p = ply("libigl_scans/armadillo_normals.ply");
    assert_eq!(p.len(), obj.len());
    for (a, b) in obj.positions.iter().zip(&p.positions) {
        assert_eq!(*a as f32 as f64, *b, "the derived PLY holds the OBJ vertices cast to f32");
    }
    let nef = parse_obj(&read("nefertiti/nefertiti.obj")).unwrap();
    assert_eq!(nef.len(), 49_971);
}

// ---------------------------------------------------------------- PLY written here, every type

#[derive(Clone, Copy, Debug)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

const TYPES: [Ty; 8] = [Ty::I8, Ty::U8, Ty::I16, Ty::U16, Ty::I32, Ty::U32, Ty::F32, Ty::F64];

impl Ty {
    fn name(self, alias: bool) -> &'static str {
        let (a, b) = match self {
            Ty::I8 => ("char", "int8"),
            Ty::U8 => ("uchar", "uint8"),
            Ty::I16 => ("short", "int16"),
            Ty::U16 => ("ushort", "uint16"),
            Ty::I32 => ("int", "int32"),
            Ty::U32 => ("uint", "uint32"),
            Ty::F32 => ("float", "float32"),
            Ty::F64 => ("double", "float64"),
        };
        if alias {
            b
        } else {
            a
        }
    }
    fn bytes(self, v: f64, big: bool) -> Vec<u8> {
        macro_rules! e {
            ($x:expr) => {
                if big {
                    $x.to_be_bytes().to_vec()
                } else {
                    $x.to_le_bytes().to_vec()
                }
            };
        }
        match self {
            Ty::I8 => e!(v as i8),
            Ty::U8 => e!(v as u8),
            Ty::I16 => e!(v as i16),
            Ty::U16 => e!(v as u16),
            Ty::I32 => e!(v as i32),
            Ty::U32 => e!(v as u32),
            Ty::F32 => e!(v as f32),
            Ty::F64 => e!(v),
        }
    }
    /// A value of this type for point i, coordinate k (exact in every type).
    fn sample(self, i: usize, k: usize) -> f64 {
        let base = (i * 7 + k * 3) % 50;
        match self {
            Ty::U8 | Ty::U16 | Ty::U32 => base as f64,
            Ty::I8 | Ty::I16 | Ty::I32 => base as f64 - 25.0,
            Ty::F32 | Ty::F64 => (base as f64 - 25.0) * 0.25,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Enc {
    Ascii,
    Le,
    Be,
}

/// A PLY with an element before `vertex` (a list and a scalar), a vertex element with a list,
/// an ignored scalar, x y z of type `tp`, normals of type `tn` and uchar colours, then faces and
/// an empty custom element.
fn synthetic_ply(
    enc: Enc,
    tp: Ty,
    tn: Ty,
    alias: bool,
    n: usize,
) -> (Vec<u8>, Vec<f64>, Vec<f64>, Vec<u8>) {
    let fmt = match enc {
        Enc::Ascii => "ascii",
        Enc::Le => "binary_little_endian",
        Enc::Be => "binary_big_endian",
    };
    let tpn = tp.name(alias);
    let tnn = tn.name(alias);
    let mut out = format!(
        "ply\nformat {fmt} 1.0\ncomment synthetic\nobj_info made by the tests\n\
         element camera 2\nproperty list uchar int ids\nproperty ushort q\n\
         element vertex {n}\nproperty list ushort float junk\nproperty {tpn} x\nproperty {tpn} y\nproperty {tpn} z\n\
         property float confidence\nproperty {tnn} nx\nproperty {tnn} ny\nproperty {tnn} nz\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face 2\nproperty list uchar int vertex_indices\n\
         element arrow 0\nproperty int start_index\nend_header\n"
    )
    .into_bytes();
    let big = enc == Enc::Be;
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut col = Vec::new();
    let push_scalar = |out: &mut Vec<u8>, t: Ty, v: f64| {
        if enc == Enc::Ascii {
            out.extend_from_slice(format!("{v} ").as_bytes());
        } else {
            out.extend(t.bytes(v, big));
        }
    };
    // camera: list of i items, then q
    for i in 0..2 {
        push_scalar(&mut out, Ty::U8, i as f64 + 1.0);
        for j in 0..=i {
            push_scalar(&mut out, Ty::I32, -(j as f64));
        }
        push_scalar(&mut out, Ty::U16, 65535.0);
        if enc == Enc::Ascii {
            out.push(b'\n');
        }
    }
    for i in 0..n {
        push_scalar(&mut out, Ty::U16, (i % 3) as f64);
        for j in 0..i % 3 {
            push_scalar(&mut out, Ty::F32, j as f64);
        }
        for k in 0..3 {
            let v = tp.sample(i, k);
            pos.push(v);
            push_scalar(&mut out, tp, v);
        }
        push_scalar(&mut out, Ty::F32, 0.5);
        for k in 0..3 {
            let v = tn.sample(i, k + 3);
            nrm.push(v);
            push_scalar(&mut out, tn, v);
        }
        for k in 0..3 {
            let v = ((i * 31 + k * 101) % 256) as u8;
            col.push(v);
            push_scalar(&mut out, Ty::U8, v as f64);
        }
        if enc == Enc::Ascii {
            out.push(b'\n');
        }
    }
    for f in 0..2 {
        push_scalar(&mut out, Ty::U8, 3.0);
        for k in 0..3 {
            push_scalar(&mut out, Ty::I32, ((f + k) % n.max(1)) as f64);
        }
        if enc == Enc::Ascii {
            out.push(b'\n');
        }
    }
    (out, pos, nrm, col)
}

#[test]
fn every_scalar_type_every_encoding() {
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        for (ti, &tp) in TYPES.iter().enumerate() {
            let tn = TYPES[(ti + 3) % TYPES.len()];
            for alias in [false, true] {
                let (bytes, pos, nrm, col) = synthetic_ply(enc, tp, tn, alias, 17);
                let c = parse_ply(&bytes).unwrap_or_else(|e| panic!("{enc:?} {tp:?} {tn:?}: {e}"));
                assert_eq!(c.positions, pos, "{enc:?} {tp:?}");
                assert_eq!(c.normals.as_ref(), Some(&nrm), "{enc:?} {tn:?}");
                assert_eq!(c.colors.as_ref(), Some(&col), "{enc:?}");
            }
        }
    }
}

#[test]
fn big_endian_real_cloud() {
    // FigurineS3 obj1 rewritten big-endian (double x y z, float nx ny nz) by a writer of the test.
    let src = ply("real_fracture_pairs_aafr/FigurineS3/fracture_1_2/objects/obj1_challenge.ply");
    let n = src.len();
    let mut out = format!(
        "ply\nformat binary_big_endian 1.0\nelement vertex {n}\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n"
    )
    .into_bytes();
    let nr = src.normals.as_ref().unwrap();
    for i in 0..n {
        for k in 0..3 {
            out.extend(src.positions[i * 3 + k].to_be_bytes());
        }
        for k in 0..3 {
            out.extend((nr[i * 3 + k] as f32).to_be_bytes());
        }
    }
    let c = parse_ply(&out).unwrap();
    assert_eq!(c.positions, src.positions);
    for (a, b) in c.normals.unwrap().iter().zip(nr) {
        assert_eq!(*a, *b as f32 as f64);
    }
}

// ---------------------------------------------------------------- round trips

fn sample_cloud(n: usize, normals: bool, colors: bool) -> Cloud {
    let mut s = SplitMix64::new(42);
    Cloud {
        dim: 3,
        positions: (0..3 * n).map(|_| s.next_f64() * 10.0 - 5.0).collect(),
        normals: normals.then(|| (0..3 * n).map(|_| s.next_f64() - 0.5).collect()),
        colors: colors.then(|| (0..3 * n).map(|_| (s.next_u64() >> 56) as u8).collect()),
        triangles: None,
    }
}

#[test]
fn write_then_read_is_exact() {
    for (nm, cl) in [(false, false), (true, false), (false, true), (true, true)] {
        let c = sample_cloud(1000, nm, cl);
        let bytes = write_ply(&c, &[]);
        assert_eq!(parse_ply(&bytes).unwrap(), c);
    }
}

#[test]
fn write_extra_properties_then_read() {
    let c = sample_cloud(100, true, true);
    let kappa: Vec<f32> = (0..100).map(|i| i as f32 * 0.5).collect();
    let tau: Vec<f32> = (0..100).map(|i| -(i as f32)).collect();
    let bytes = write_ply(&c, &[("kappa", &kappa), ("tau", &tau)]);
    let head_end = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let head = std::str::from_utf8(&bytes[..head_end]).unwrap();
    assert!(head.contains("property float kappa\nproperty float tau\nend_header"));
    assert_eq!(parse_ply(&bytes).unwrap(), c, "extras are ignored by the reader");
    // Record: 6 doubles + 3 bytes + 2 floats = 59 bytes; kappa of point 7 at offset 51.
    assert_eq!(bytes.len(), head_end + 100 * 59);
    let at = head_end + 7 * 59 + 51;
    assert_eq!(f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()), 3.5);
    assert_eq!(f32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap()), -7.0);
}

#[test]
fn real_cloud_round_trip() {
    // write_ply writes the points only (no faces): the triangles the meshes have are not compared.
    let c = ply("real_fracture_pairs_aafr/FrescoRepair/fracture_2_3/objects/obj1_challenge.ply");
    let c = Cloud { triangles: None, ..c };
    assert_eq!(parse_ply(&write_ply(&c, &[])).unwrap(), c);
    let o = parse_obj(&read("libigl_scans/armadillo.obj")).unwrap();
    assert!(o.triangles.is_some(), "the armadillo is a mesh");
    let o = Cloud { triangles: None, ..o };
    assert_eq!(parse_ply(&write_ply(&o, &[])).unwrap(), o);
}

#[test]
fn two_d_cloud_written_with_zero_z() {
    let c = parse_text(b"1 2 0 1\n3 4 1 0\n", 2).unwrap();
    let back = parse_ply(&write_ply(&c, &[])).unwrap();
    assert_eq!(back.dim, 3);
    assert_eq!(back.positions, vec![1.0, 2.0, 0.0, 3.0, 4.0, 0.0]);
    assert_eq!(back.normals.unwrap(), vec![0.0, 1.0, 0.0, 1.0, 0.0, 0.0]);
}

#[test]
fn text_of_a_real_cloud() {
    // FigurineS3 as `x y z nx ny nz r g b` text with commas, and as `x y z`.
    let c = ply("real_fracture_pairs_aafr/FigurineS3/fracture_1_2/objects/obj1_challenge.ply");
    let nr = c.normals.as_ref().unwrap();
    let col = c.colors.as_ref().unwrap();
    let mut nine = String::from("# x, y, z, nx, ny, nz, r, g, b\n");
    let mut three = String::new();
    for i in 0..c.len() {
        let p = &c.positions[i * 3..i * 3 + 3];
        let n = &nr[i * 3..i * 3 + 3];
        let k = &col[i * 3..i * 3 + 3];
        nine += &format!(
            "{},{},{},{},{},{},{},{},{}\n",
            p[0], p[1], p[2], n[0], n[1], n[2], k[0], k[1], k[2]
        );
        three += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    assert_eq!(
        parse_text(nine.as_bytes(), 3).unwrap(),
        c,
        "Rust's shortest float printing round-trips"
    );
    let t = parse_text(three.as_bytes(), 3).unwrap();
    assert_eq!(t.positions, c.positions);
    assert!(t.normals.is_none());
}

// ---------------------------------------------------------------- errors

fn e_ply(b: &[u8]) -> String {
    parse_ply(b).unwrap_err().message
}

const XYZ: &str = "property float x\nproperty float y\nproperty float z\n";

#[test]
fn ply_error_messages() {
    assert_eq!(e_ply(b""), "empty file");
    assert_eq!(e_ply(b"PK\x03\x04garbage"), "not a PLY file (the first line is not 'ply')");
    assert!(
        e_ply(b"ply\nformat ascii 1.0\nelement vertex 1\n").starts_with("header: no end_header")
    );
    assert_eq!(e_ply(b"ply\nformat ascii 1.0\nelement face 0\nend_header\n"), "no vertex element");
    let h = |fmt: &str, count: &str, body: &[u8]| {
        let mut v = format!("ply\nformat {fmt} 1.0\nelement vertex {count}\n{XYZ}end_header\n")
            .into_bytes();
        v.extend_from_slice(body);
        v
    };
    assert_eq!(e_ply(&h("ascii", "0", b"")), "no points (element vertex 0)");
    assert_eq!(
        e_ply(&h("binary_little_endian", "2", &[0u8; 20])),
        "vertex 1: truncated binary data (file ends at byte 135)"
    );
    assert_eq!(
        e_ply(&h("ascii", "3", b"1 2 3\n4 5 6\n")),
        "vertex 2: the file ends (line 9) after 2 of 3 vertices"
    );
    assert_eq!(
        e_ply(&h("ascii", "1", b"1 2 3\n4 5 6\n")),
        "line 9: unexpected data after the last element (wrong element counts?)"
    );
    let mut nan = Vec::new();
    nan.extend(1f32.to_le_bytes());
    nan.extend(f32::NAN.to_le_bytes());
    nan.extend(1f32.to_le_bytes());
    assert_eq!(e_ply(&h("binary_little_endian", "1", &nan)), "vertex 0: y is NaN");
    assert_eq!(
        e_ply(&h("ascii", "1", b"1 2 oops\n")),
        "line 8: 'oops' is not a number (z of vertex 0)"
    );
    assert_eq!(e_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty flaot y\nend_header\n"),
        "header line 5: unknown property type 'flaot'");
    assert_eq!(
        e_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n"),
        "vertex: no z property (x y z are required)"
    );
    assert_eq!(
        e_ply(format!("ply\nformat ascii 1.0\nelement vertex 1\n{XYZ}property float nx\nend_header\n1 2 3 4\n").as_bytes()),
        "vertex: normals need all three properties: has nx but not ny nz"
    );
    assert_eq!(
        e_ply(format!("ply\nformat ascii 1.0\nelement vertex -1\n{XYZ}end_header\n").as_bytes()),
        "header line 3: element vertex: count '-1' is not a non-negative integer"
    );
}

#[test]
fn ply_normals_absent_is_none_and_reported_by_callers() {
    let c = parse_ply(
        format!("ply\nformat ascii 1.0\nelement vertex 1\n{XYZ}end_header\n1 2 3\n").as_bytes(),
    )
    .unwrap();
    assert!(c.normals.is_none());
}

#[test]
fn huge_declared_counts_fail_fast() {
    for fmt in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for count in ["4000000000", "18446744073709551615", "1000000000000"] {
            let b =
                format!("ply\nformat {fmt} 1.0\nelement vertex {count}\n{XYZ}end_header\n1 2 3\n");
            let t = std::time::Instant::now();
            let e = parse_ply(b.as_bytes()).unwrap_err().message;
            assert!(t.elapsed().as_secs_f64() < 1.0, "{fmt} {count}: {e}");
            assert!(e.starts_with("vertex"), "{fmt} {count}: {e}");
            // A huge face count after the vertices, with list properties.
            let b = format!(
                "ply\nformat {fmt} 1.0\nelement vertex 1\n{XYZ}element face {count}\nproperty list uint int vertex_indices\nend_header\n"
            );
            let mut v = b.into_bytes();
            if fmt == "ascii" {
                v.extend_from_slice(b"1 2 3\n3 0 0 0\n");
            } else {
                v.extend_from_slice(&[0u8; 12]);
                v.extend_from_slice(&[0xFF, 0xFF, 0xFF, 0x7F]); // 2^31-ish items
            }
            let e = parse_ply(&v).unwrap_err().message;
            assert!(e.starts_with("face") || e.starts_with("line"), "{fmt} {count}: {e}");
        }
    }
    // An element without properties may declare any count: it holds no data.
    let b = format!("ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\nelement vertex 1\n{XYZ}end_header\n");
    let mut v = b.into_bytes();
    v.extend_from_slice(&[0u8; 12]);
    assert_eq!(parse_ply(&v).unwrap().len(), 1);
}

#[test]
fn text_and_obj_error_messages() {
    let t = |b: &[u8]| parse_text(b, 3).unwrap_err().message;
    assert_eq!(t(b""), "empty file");
    assert_eq!(t(b"# only a comment\n\n"), "no points (the file holds no data lines)");
    assert_eq!(t(b"1 2 3 4\n"), "line 1: expected 3, 6, 7 or 9 numbers per line, found 4");
    assert_eq!(t(b"1 2 3\n1 2 x\n"), "line 2: 'x' is not a number (column 3, z)");
    assert_eq!(t(b"1 2 3 0 0 inf\n"), "line 1: nz is infinite");
    assert_eq!(t(b"1 2 3 1 2 3 300 0 0\n"), "line 1: red = 300 is outside 0..255");
    assert_eq!(
        parse_text(b"1 2 3\n", 2).unwrap_err().message,
        "line 1: expected 2 or 4 numbers per line, found 3"
    );
    assert_eq!(
        parse_text(b"1 2\n", 4).unwrap_err().message,
        "unsupported dimension 4 (text point lists are 2D or 3D)"
    );
    let o = |b: &[u8]| parse_obj(b).unwrap_err().message;
    assert_eq!(o(b""), "empty file");
    assert_eq!(o(b"# nothing\nvt 0 0\n"), "no points (the file has no v lines)");
    assert_eq!(o(b"v 1 2\n"), "line 1: v expects 3 numbers (or x y z w, or x y z r g b), found 2");
    assert_eq!(
        o(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n"),
        "line 5: normal index 2 but only 1 vn defined so far"
    );
    assert_eq!(
        o(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nvn 0 0 1\nf 1//1 2//1 3//1\n"),
        "vertex 4 (line 4): no normal: no face gives it a vn, and the file has 1 vn for 4 v"
    );
    assert_eq!(
        o(b"v 0 0 0\nvn 0 0 1\nvn 0 1 0\n"),
        "the file has 2 vn for 1 v and no face pairs them (f v//vn): normals are ambiguous"
    );
}

#[test]
fn obj_forms_and_point_cloud_obj() {
    let c = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 2\nf 1/1/1 2/1/1 3/1/1\nf 1/1 2/1 3/1\nf 1 2 3\n").unwrap();
    assert_eq!(c.normals.unwrap(), vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    // v/vn pairs without faces (a point-cloud OBJ): paired by index, as stored.
    let c = parse_obj(b"v 0 0 0\nvn 0 0 2\nv 1 1 1\nvn 1 0 0\n").unwrap();
    assert_eq!(c.normals.unwrap(), vec![0.0, 0.0, 2.0, 1.0, 0.0, 0.0]);
}

// ---------------------------------------------------------------- fuzz

fn below(s: &mut SplitMix64, n: usize) -> usize {
    (s.next_u64() % n.max(1) as u64) as usize
}

fn mutate(s: &mut SplitMix64, src: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    let tokens: [&[u8]; 12] = [
        b"4294967295",
        b"18446744073709551615",
        b"-1",
        b"nan",
        b"list",
        b"\n",
        b" ",
        b"end_header\n",
        b"element vertex 99999999999\n",
        b"property list uint uint a\n",
        b"\xFF\xFF\xFF\xFF",
        b"1e308",
    ];
    for _ in 0..1 + below(s, 4) {
        if v.is_empty() {
            v.push(b'p');
        }
        let at = below(s, v.len());
        match below(s, 6) {
            0 => v[at] ^= 1 << below(s, 8),
            1 => v[at] = (s.next_u64() & 0xFF) as u8,
            2 => v.truncate(at),
            3 => {
                let t = tokens[below(s, tokens.len())];
                v.splice(at..at, t.iter().copied());
            }
            4 => {
                let end = (at + 1 + below(s, 8)).min(v.len());
                v.drain(at..end);
            }
            _ => {
                let t = tokens[below(s, tokens.len())];
                let end = (at + t.len()).min(v.len());
                v.splice(at..end, t.iter().copied());
            }
        }
    }
    v
}

fn check_no_panic(name: &str, seed: u64, bytes: &[u8]) {
    let r = std::panic::catch_unwind(|| {
        let results: [Result<Cloud, FormatError>; 4] =
            [parse_ply(bytes), parse_text(bytes, 3), parse_text(bytes, 2), parse_obj(bytes)];
        for r in results {
            match r {
                Ok(c) => {
                    assert!(c.dim == 2 || c.dim == 3);
                    assert!(!c.is_empty());
                    assert_eq!(c.positions.len(), c.len() * c.dim);
                    if let Some(n) = &c.normals {
                        assert_eq!(n.len(), c.positions.len());
                    }
                    if let Some(k) = &c.colors {
                        assert_eq!(k.len(), c.len() * 3);
                    }
                }
                Err(e) => {
                    assert!(!e.message.contains('\n') && !e.message.is_empty(), "{:?}", e.message)
                }
            }
        }
    });
    if r.is_err() {
        panic!(
            "{name}: a parser panicked on mutation seed {seed} ({} bytes: {:?})",
            bytes.len(),
            String::from_utf8_lossy(bytes)
        );
    }
}

#[test]
fn fuzz_mutations_never_panic() {
    let mut seeds: Vec<(&str, Vec<u8>)> = Vec::new();
    for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
        seeds.push(("synthetic ply", synthetic_ply(enc, Ty::F32, Ty::I16, false, 4).0));
        seeds.push(("synthetic ply", synthetic_ply(enc, Ty::F64, Ty::U8, true, 3).0));
    }
    seeds
        .push(("written ply", write_ply(&sample_cloud(3, true, true), &[("k", &[1.0, 2.0, 3.0])])));
    seeds.push(("text", b"# c\nx,y,z,nx,ny,nz\n1,2,3,0,0,1\n4 5 6 0 1 0\n".to_vec()));
    seeds.push((
        "text9",
        b"3\n1 2 3 0 0 1 0.5 0.2 1.0\n1 2 3 0 0 1 0.5 0.2 1.0\n1 2 3 0 0 1 0.5 0.2 1.0\n".to_vec(),
    ));
    seeds.push(("obj", b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvn 0 0 1\nf 1//1 -2//-1 3//1\nf 1/2/1 2/2/1 3/2/1\n".to_vec()));
    let mut s = SplitMix64::new(0x5EED_F0E5);
    // PHAROS_FUZZ_ITERS=N runs N mutations per seed file instead of 3000 (for a longer soak).
    let per_seed: usize =
        std::env::var("PHAROS_FUZZ_ITERS").ok().and_then(|v| v.parse().ok()).unwrap_or(3000);
    for (name, src) in &seeds {
        // Every prefix (truncation at every byte).
        for cut in 0..src.len() {
            check_no_panic(name, cut as u64, &src[..cut]);
        }
        for _ in 0..per_seed {
            let seed = s.state();
            let m = mutate(&mut s, src);
            check_no_panic(name, seed, &m);
        }
    }
    // Pure garbage.
    for _ in 0..2000 {
        let seed = s.state();
        let n = below(&mut s, 300);
        let mut g: Vec<u8> = (0..n).map(|_| (s.next_u64() & 0xFF) as u8).collect();
        if below(&mut s, 2) == 0 {
            g.splice(0..0, b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n".iter().copied());
        }
        check_no_panic("garbage", seed, &g);
    }
}

#[test]
fn every_truncation_of_a_binary_file_is_an_error_that_says_where() {
    let (src, ..) = synthetic_ply(Enc::Le, Ty::F32, Ty::F32, false, 5);
    assert!(parse_ply(&src).is_ok());
    let body = src.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    for cut in body..src.len() {
        let e = parse_ply(&src[..cut]).unwrap_err().message;
        assert!(
            e.contains("truncated binary data") || e.contains("the file ends"),
            "cut {cut}: {e}"
        );
    }
}
