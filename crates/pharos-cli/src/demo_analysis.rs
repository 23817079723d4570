//! `pharos demo analysis --out FILE.ply [--points N]`: writes the built-in analysis object
//! (pharos_demo::analysis_object, 200 000 points or N, the same points as the browser's
//! `?demo=N`, exact normals) as a binary PLY with
//! `x y z nx ny nz` and one extra float property `letter`, the ground-truth relief fraction of
//! the raised letters (0 off the letters, 1 on a stroke's flat top).
use crate::error::{CliError, CliResult};
use pharos_demo::analysis_object::{analysis_object_with_letters, DEFAULT_POINTS};
use pharos_formats::{write_ply, Cloud};

pub fn write(out: &std::path::Path, points: Option<usize>) -> CliResult {
    let n = points.unwrap_or(DEFAULT_POINTS);
    if n == 0 {
        return Err(CliError::input("--points must be at least 1"));
    }
    let (positions, normals, letters) = analysis_object_with_letters(n);
    let cloud = Cloud {
        dim: 3,
        positions: positions.iter().flatten().copied().collect(),
        normals: Some(normals.iter().flatten().copied().collect()),
        colors: None,
        triangles: None,
    };
    let letter: Vec<f32> = letters.iter().map(|&l| l as f32).collect();
    let bytes = write_ply(&cloud, &[("letter", &letter)]);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::input(format!("cannot create {}: {e}", dir.display())))?;
    }
    std::fs::write(out, &bytes)
        .map_err(|e| CliError::input(format!("cannot write {}: {e}", out.display())))?;
    println!("wrote {} ({} points with normals, {} bytes)", out.display(), n, bytes.len());
    Ok(())
}
