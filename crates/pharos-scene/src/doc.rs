//! The types of the current format version ([`crate::FORMAT_VERSION`]). Field names are the
//! JSON names (camelCase); every struct but [`View`] refuses unknown fields.
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A 4x4 rigid transform, row-major, mapping a fragment's own coordinates to the world
/// (the layout of `window.pharos.state()` poses and of CloudCompare's matrix files):
/// `[r00 r01 r02 tx, r10 r11 r12 ty, r20 r21 r22 tz, 0 0 0 1]`.
pub type Matrix = [f64; 16];

pub const IDENTITY: Matrix =
    [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];

fn identity() -> Matrix {
    IDENTITY
}

/// A scene: fragments placed in the world, the pairings made between them, the assembly they
/// form, and the settings to look at it with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Scene {
    pub format_version: u32,
    #[serde(default)]
    pub title: String,
    #[serde(default)]
    pub fragments: Vec<Fragment>,
    /// The pairings made so far, each with its constraint pairs.
    #[serde(default)]
    pub pairings: Vec<Pairing>,
    /// The current assembly: disjoint groups of fragments joined by validated pairings.
    #[serde(default)]
    pub groups: Vec<Group>,
    /// How the groups came to be, oldest first.
    #[serde(default)]
    pub history: Vec<HistoryEntry>,
    #[serde(default)]
    pub analysis: Analysis,
    /// The known correct assembly (training scenes, demos), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    #[serde(default)]
    pub view: View,
}

/// One fragment: a point set stored by content hash (`GET /api/fragments/{hash}`), and where
/// it currently is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Fragment {
    /// The fragment's name inside this scene (what pairs and groups refer to):
    /// 1 to 64 characters of `A-Z a-z 0-9 . _ -`.
    pub id: String,
    /// SHA-256 of the PLY bytes, 64 lowercase hexadecimal digits.
    pub hash: String,
    /// What the user calls it (a file name, usually); at most 256 characters.
    #[serde(default)]
    pub name: String,
    /// Number of points (at least 1).
    pub points: u64,
    #[serde(default)]
    pub has_color: bool,
    #[serde(default)]
    pub has_normals: bool,
    /// The fragment's current pose; identity when absent.
    #[serde(default = "identity")]
    pub pose: Matrix,
}

/// A point of a fragment, by index in its file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Anchor {
    pub fragment: String,
    pub point: u64,
}

/// A constraint pair: a point on the left fragment (or group) matched with a point on the
/// right one. A side is `null` while the pair is incomplete.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Pair {
    /// The number shown on both markers (unique within its pairing).
    pub id: u32,
    pub left: Option<Anchor>,
    pub right: Option<Anchor>,
}

/// The pairs placed between what was in the left and right panes at one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Pairing {
    pub id: String,
    #[serde(default)]
    pub pairs: Vec<Pair>,
    /// True once the user accepted the match ("Validate").
    #[serde(default)]
    pub validated: bool,
    /// The computed transform of the right side into the left side's frame, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub result: Option<Matrix>,
}

/// Fragments assembled together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Group {
    pub id: String,
    pub fragments: Vec<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HistoryOp {
    /// `fragments` joined `group` (through `pairing`).
    Join,
    /// `fragments` left `group`.
    Ungroup,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct HistoryEntry {
    pub op: HistoryOp,
    pub group: String,
    pub fragments: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pairing: Option<String>,
}

/// Analysis settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Analysis {
    /// The GLS scales t, strictly increasing and positive; empty: each fragment's default set.
    #[serde(default)]
    pub scales: Vec<f64>,
}

/// The reference assembly: a pose per fragment id.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Reference {
    pub poses: BTreeMap<String, Matrix>,
}

/// View settings: an open object that the app fills as it grows (camera, colour field,
/// scale slider, ...). Values are any JSON; `yaw`, `pitch` and `distance`, when present,
/// must be numbers (distance > 0). At most 64 keys.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct View(pub BTreeMap<String, serde_json::Value>);

impl Scene {
    /// An empty scene of the current version.
    pub fn empty() -> Scene {
        Scene {
            format_version: crate::FORMAT_VERSION,
            title: String::new(),
            fragments: Vec::new(),
            pairings: Vec::new(),
            groups: Vec::new(),
            history: Vec::new(),
            analysis: Analysis::default(),
            reference: None,
            view: View::default(),
        }
    }

    /// The distinct fragment hashes, in first-use order.
    pub fn hashes(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for f in &self.fragments {
            if !out.contains(&f.hash.as_str()) {
                out.push(&f.hash);
            }
        }
        out
    }
}
