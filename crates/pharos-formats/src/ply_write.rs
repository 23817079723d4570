//! PLY writer: a binary little-endian point cloud, to bytes.

use super::cloud::Cloud;

/// Writes `cloud` as a binary little-endian PLY with one `vertex` element:
/// `double x y z`, then `double nx ny nz` when the cloud has normals, then `uchar red green blue`
/// when it has colours, then one `float` property per entry of `extra`, in order.
///
/// A 2D cloud is written with `z = 0` (and `nz = 0`), so that every PLY reader, this crate's
/// included, reads it back as 3D points.
///
/// Panics (programming errors, not input errors): when `cloud.dim` is not 2 or 3, when the
/// normals or colours do not have one entry per point, when an extra array does not have one value
/// per point, or when an extra name is empty, holds whitespace, or repeats a name written before.
pub fn write_ply(cloud: &Cloud, extra: &[(&str, &[f32])]) -> Vec<u8> {
    let dim = cloud.dim;
    assert!(dim == 2 || dim == 3, "write_ply: dimension {dim} is not 2 or 3");
    assert_eq!(
        cloud.positions.len() % dim,
        0,
        "write_ply: positions are not a multiple of the dimension"
    );
    let n = cloud.positions.len() / dim;
    if let Some(nr) = &cloud.normals {
        assert_eq!(nr.len(), n * dim, "write_ply: {} normal values for {n} points", nr.len());
    }
    if let Some(c) = &cloud.colors {
        assert_eq!(c.len(), n * 3, "write_ply: {} colour bytes for {n} points", c.len());
    }
    let mut names: Vec<&str> = vec!["x", "y", "z"];
    if cloud.normals.is_some() {
        names.extend(["nx", "ny", "nz"]);
    }
    if cloud.colors.is_some() {
        names.extend(["red", "green", "blue"]);
    }
    for (name, values) in extra {
        assert!(
            !name.is_empty() && !name.chars().any(|c| c.is_whitespace() || c.is_control()),
            "write_ply: property name {name:?} is empty or holds whitespace"
        );
        assert!(!names.contains(name), "write_ply: property {name} written twice");
        assert_eq!(
            values.len(),
            n,
            "write_ply: property {name} has {} values for {n} points",
            values.len()
        );
        names.push(name);
    }

    let mut header = String::new();
    header.push_str("ply\nformat binary_little_endian 1.0\ncomment written by Pharos (gls-core)\n");
    header.push_str(&format!("element vertex {n}\n"));
    header.push_str("property double x\nproperty double y\nproperty double z\n");
    if cloud.normals.is_some() {
        header.push_str("property double nx\nproperty double ny\nproperty double nz\n");
    }
    if cloud.colors.is_some() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    for (name, _) in extra {
        header.push_str(&format!("property float {name}\n"));
    }
    header.push_str("end_header\n");

    let record = 24
        + if cloud.normals.is_some() { 24 } else { 0 }
        + if cloud.colors.is_some() { 3 } else { 0 }
        + 4 * extra.len();
    let mut out = Vec::with_capacity(header.len() + n * record);
    out.extend_from_slice(header.as_bytes());
    for i in 0..n {
        let p = &cloud.positions[i * dim..(i + 1) * dim];
        for k in 0..3 {
            let v = if k < dim { p[k] } else { 0.0 };
            out.extend_from_slice(&v.to_le_bytes());
        }
        if let Some(nr) = &cloud.normals {
            let q = &nr[i * dim..(i + 1) * dim];
            for k in 0..3 {
                let v = if k < dim { q[k] } else { 0.0 };
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        if let Some(c) = &cloud.colors {
            out.extend_from_slice(&c[i * 3..i * 3 + 3]);
        }
        for (_, values) in extra {
            out.extend_from_slice(&values[i].to_le_bytes());
        }
    }
    out
}
