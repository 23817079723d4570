//! Reading point sets for the command line: file bytes → gls-core formats → PointSet.
//! Every failure is a one-line [`CliError::input`] naming the file.

use crate::error::CliError;
use gls_core::formats::{parse_obj, parse_ply, parse_text, Cloud};
use gls_core::math::to_points;
use gls_core::point_set::PointSet;
use std::path::Path;

/// Reads a file whole, naming it in the error.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| CliError::input(format!("{}: cannot read: {e}", path.display())))
}

/// Parses PLY (by its `ply` magic), OBJ (by extension) or whitespace text of dimension `dim`.
pub fn read_cloud(path: &Path, dim: usize) -> Result<Cloud, CliError> {
    let bytes = read_bytes(path)?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let parsed = if bytes.starts_with(b"ply") {
        parse_ply(&bytes).map(|c| if dim == 2 { flatten_to_2d(c) } else { c })
    } else if ext == "obj" {
        parse_obj(&bytes)
    } else {
        parse_text(&bytes, dim)
    };
    parsed.map_err(|e| CliError::input(format!("{}: {e}", path.display())))
}

/// A PLY read as 2D keeps x and y (and nx, ny).
fn flatten_to_2d(c: Cloud) -> Cloud {
    let keep = |v: &[f64]| v.chunks_exact(3).flat_map(|p| [p[0], p[1]]).collect::<Vec<f64>>();
    Cloud { dim: 2, positions: keep(&c.positions), normals: c.normals.as_deref().map(keep), colors: c.colors }
}

/// An oriented point set of dimension `D`; the file must carry normals.
pub fn read_point_set<const D: usize>(path: &Path) -> Result<(PointSet<D>, Cloud), CliError> {
    let cloud = read_cloud(path, D)?;
    let Some(normals) = &cloud.normals else {
        return Err(CliError::input(format!("{}: no normals (nx ny nz): GLS needs oriented points", path.display())));
    };
    let set = PointSet::new(to_points::<D>(&cloud.positions), to_points::<D>(normals))
        .map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    Ok((set, cloud))
}

/// One number per line (blank lines and `#` comments skipped), naming the line on error.
pub fn read_numbers<T: std::str::FromStr>(path: &Path, what: &str) -> Result<Vec<T>, CliError> {
    let bytes = read_bytes(path)?;
    let text = std::str::from_utf8(&bytes).map_err(|_| CliError::input(format!("{}: not UTF-8 text", path.display())))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let v = l.parse::<T>().map_err(|_| CliError::input(format!("{}: line {}: '{l}' is not {what}", path.display(), i + 1)))?;
        out.push(v);
    }
    if out.is_empty() {
        return Err(CliError::input(format!("{}: empty: expected one {what} per line", path.display())));
    }
    Ok(out)
}
