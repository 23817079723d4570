//! The scene document (crate `pharos-scene`) for the browser: the same parse, migration and
//! validation the server runs, so that the app and the server accept and reject the same
//! documents (`tests/scene-docs/`, checked from both sides).
use wasm_bindgen::prelude::*;

/// The `formatVersion` this build writes.
#[wasm_bindgen]
pub fn scene_format_version() -> u32 {
    pharos_scene::FORMAT_VERSION
}

/// Parses, migrates and validates a scene document (JSON text) and returns it normalised
/// (current version, defaults filled in, compact). Throws an `Error` whose message says where
/// and what is wrong, e.g. `fragments[2].pose: not a rigid transform`.
#[wasm_bindgen]
pub fn scene_normalize(json: &str) -> Result<String, JsError> {
    pharos_scene::normalize(json).map_err(|e| JsError::new(&e.to_string()))
}
