//! Reading point sets for the command line: file bytes → pharos-formats → PointSet.
//! Every failure is a one-line [`CliError::input`] naming the file.

use crate::error::CliError;
use gls_core::math::to_points;
use gls_core::point_set::PointSet;
use pharos_formats::{read_any_with_dim, Cloud};
use std::path::Path;

/// Reads a file whole, naming it in the error.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path)
        .map_err(|e| CliError::input(format!("{}: cannot read: {e}", path.display())))
}

/// Parses the file by pharos-formats' one rule ([`read_any_with_dim`]: PLY by its `ply`
/// magic, OBJ and text by extension, other names as text), text of dimension `dim`.
pub fn read_cloud(path: &Path, dim: usize) -> Result<Cloud, CliError> {
    let bytes = read_bytes(path)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    read_any_with_dim(&bytes, &name, dim)
        .map(|(c, _)| c)
        .map_err(|e| CliError::input(format!("{}: {e}", path.display())))
}

/// An oriented point set of dimension `D`; the file must carry normals.
pub fn read_point_set<const D: usize>(path: &Path) -> Result<(PointSet<D>, Cloud), CliError> {
    let cloud = read_cloud(path, D)?;
    let Some(normals) = &cloud.normals else {
        return Err(CliError::input(format!(
            "{}: no normals (nx ny nz): GLS needs oriented points",
            path.display()
        )));
    };
    let set = PointSet::new(to_points::<D>(&cloud.positions), to_points::<D>(normals))
        .map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    Ok((set, cloud))
}

/// One number per line (blank lines and `#` comments skipped), naming the line on error.
pub fn read_numbers<T: std::str::FromStr>(path: &Path, what: &str) -> Result<Vec<T>, CliError> {
    let bytes = read_bytes(path)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| CliError::input(format!("{}: not UTF-8 text", path.display())))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let v = l.parse::<T>().map_err(|_| {
            CliError::input(format!("{}: line {}: '{l}' is not {what}", path.display(), i + 1))
        })?;
        out.push(v);
    }
    if out.is_empty() {
        return Err(CliError::input(format!(
            "{}: empty: expected one {what} per line",
            path.display()
        )));
    }
    Ok(out)
}
