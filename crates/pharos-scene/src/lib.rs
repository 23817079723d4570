//! pharos-scene: the scene document, the one definition of what a shared Pharos scene is.
//!
//! The server uses it natively (every `POST` / `PUT /api/scenes` goes through [`parse`]) and
//! the browser uses the same code compiled to wasm (`gls-wasm`'s `scene_normalize`), so both
//! sides accept and reject exactly the same documents; `tests/scene-docs/` holds the cases both
//! are tested on (`crates/pharos-scene/tests/corpus.rs` and `web/test/scene-doc.test.ts`).
//!
//! A document is JSON. Reading one is, in order:
//! 1. JSON syntax (serde_json, nesting at most 128 deep);
//! 2. `formatVersion`: required, an integer from 1 to [`FORMAT_VERSION`]; a newer version is
//!    refused ("written by a newer Pharos"), an older one is migrated up one step at a time
//!    ([`migrate`]);
//! 3. the typed shape ([`Scene`]): unknown fields are refused everywhere except in `view`,
//!    missing optional fields take their defaults;
//! 4. the rules no type can say ([`validate`]): unique ids, references that resolve, point
//!    indices inside their fragment, rigid poses, increasing scales, size limits.
//!
//! [`normalize`] returns the document as the current version writes it (defaults filled in,
//! fields in a fixed order): what the server stores and what the client keeps.
mod doc;
mod migrate;
mod validate;

pub use doc::*;
pub use migrate::migrate;
pub use validate::{check_rigid, is_valid_hash, is_valid_id, validate, Limits};

use std::fmt;

/// The version [`normalize`] writes. Version 1 was the draft layout (fragments with a
/// column-major `transform`, a `camera` and a scale range); it is kept as the first
/// migration step so that migrations are exercised by tests from the start.
pub const FORMAT_VERSION: u32 = 2;

/// Why a document was refused: where (a JSON path such as `fragments[2].pose`, empty for the
/// whole document) and what is wrong, on one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    pub path: String,
    pub message: String,
}

impl SceneError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> SceneError {
        SceneError { path: path.into(), message: message.into() }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// Parses, migrates, and validates a document (see the crate documentation).
pub fn parse(json: &str) -> Result<Scene, SceneError> {
    let value: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| SceneError::new("", format!("not valid JSON: {e}")))?;
    from_value(value)
}

/// [`parse`] from an already parsed JSON value.
pub fn from_value(value: serde_json::Value) -> Result<Scene, SceneError> {
    let value = migrate(value)?;
    let scene: Scene =
        serde_json::from_value(value).map_err(|e| SceneError::new("", e.to_string()))?;
    validate(&scene, &Limits::default())?;
    Ok(scene)
}

/// The document in the current version's canonical form (compact JSON).
pub fn normalize(json: &str) -> Result<String, SceneError> {
    Ok(to_json(&parse(json)?))
}

/// Compact JSON of a (valid) scene.
pub fn to_json(scene: &Scene) -> String {
    serde_json::to_string(scene).expect("a Scene always serialises")
}
