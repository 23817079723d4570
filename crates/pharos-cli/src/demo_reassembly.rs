//! `pharos demo reassembly --out DIR`: writes the built-in fractured statue
//! (pharos_demo::reassembly_scene) as one binary PLY per fragment (`x y z nx ny nz`, in the
//! fragment's file frame) plus `scene.json`:
//! `{"fragments": [{"id", "file", "pose", "referencePose"}, ...]}`, poses as 4×4 row-major
//! matrices mapping the fragment's file coordinates to the world (`pose`: scattered start,
//! `referencePose`: the assembled statue), in the app's order.
use crate::error::{CliError, CliResult};
use pharos_demo::reassembly_scene::{reassembly_scene, DEFAULT_POINTS_PER_FRAGMENT};
use pharos_formats::{write_ply, Cloud};
use serde_json::json;

pub fn write(out: &std::path::Path) -> CliResult {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::input(format!("cannot create {}: {e}", out.display())))?;
    let scene = reassembly_scene(DEFAULT_POINTS_PER_FRAGMENT);
    let mut entries = Vec::new();
    let mut total = 0;
    for f in &scene.fragments {
        let file = format!("{}.ply", f.id);
        let cloud = Cloud {
            dim: 3,
            positions: f.positions.iter().flatten().copied().collect(),
            normals: Some(f.normals.iter().flatten().copied().collect()),
            colors: None,
            triangles: None,
        };
        let path = out.join(&file);
        std::fs::write(&path, write_ply(&cloud, &[]))
            .map_err(|e| CliError::input(format!("cannot write {}: {e}", path.display())))?;
        total += f.positions.len();
        entries.push(json!({"id": f.id, "file": file, "pose": f.pose.to_rows(), "referencePose": f.reference_pose.to_rows()}));
    }
    let scene_json = serde_json::to_string_pretty(&json!({ "fragments": entries }))
        .map_err(|e| CliError::internal(format!("JSON: {e}")))?;
    let path = out.join("scene.json");
    std::fs::write(&path, scene_json + "\n")
        .map_err(|e| CliError::input(format!("cannot write {}: {e}", path.display())))?;
    println!(
        "wrote {} fragments ({} points with normals) and scene.json to {}",
        scene.fragments.len(),
        total,
        out.display()
    );
    Ok(())
}
