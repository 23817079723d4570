//! The rules of a valid scene that the types cannot express. Each error names the JSON path
//! of the first offending value.
use crate::doc::*;
use crate::SceneError;
use std::collections::{BTreeMap, BTreeSet};

/// Size limits of one document. A hostile or broken client cannot make the server or the app
/// hold more than this per scene.
#[derive(Clone, Debug)]
pub struct Limits {
    pub fragments: usize,
    pub pairings: usize,
    /// Pairs over all pairings.
    pub pairs: usize,
    pub history: usize,
    pub scales: usize,
    pub view_keys: usize,
    /// Characters of a name or title.
    pub text: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            fragments: 4096,
            pairings: 16384,
            pairs: 262_144,
            history: 65_536,
            scales: 1024,
            view_keys: 64,
            text: 256,
        }
    }
}

/// Tolerance of the rigidity check: |RᵀR − I| entries and |det R − 1|.
const RIGID_TOLERANCE: f64 = 1e-4;

fn err(path: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::new(path, message)
}

/// `A-Z a-z 0-9 . _ -`, 1 to 64 characters.
pub fn is_valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 64
        && id.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
}

/// 64 lowercase hexadecimal digits.
pub fn is_valid_hash(h: &str) -> bool {
    h.len() == 64 && h.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

fn check_id(path: &str, id: &str) -> Result<(), SceneError> {
    if is_valid_id(id) {
        Ok(())
    } else {
        Err(err(path, format!("{id:?} is not an id (1 to 64 characters of A-Z a-z 0-9 . _ -)")))
    }
}

fn check_text(path: &str, s: &str, limits: &Limits) -> Result<(), SceneError> {
    if s.chars().count() > limits.text {
        return Err(err(path, format!("longer than {} characters", limits.text)));
    }
    if s.chars().any(|c| c.is_control()) {
        return Err(err(path, "contains control characters"));
    }
    Ok(())
}

/// Finite, last row `0 0 0 1`, rotation part orthonormal with determinant +1 (to 1e-4).
pub fn check_rigid(path: &str, m: &Matrix) -> Result<(), SceneError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(err(path, "not finite"));
    }
    if m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0 {
        return Err(err(path, "the last row of a row-major rigid transform must be 0 0 0 1"));
    }
    let r = |i: usize, j: usize| m[i * 4 + j];
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r(k, i) * r(k, j)).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            if (dot - want).abs() > RIGID_TOLERANCE {
                return Err(err(
                    path,
                    "not a rigid transform (the rotation part is not orthonormal)",
                ));
            }
        }
    }
    let det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1))
        - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
        + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
    if (det - 1.0).abs() > RIGID_TOLERANCE {
        return Err(err(path, "not a rigid transform (a reflection: determinant -1)"));
    }
    Ok(())
}

/// Checks every rule; the first failure is returned.
pub fn validate(scene: &Scene, limits: &Limits) -> Result<(), SceneError> {
    if scene.format_version != crate::FORMAT_VERSION {
        return Err(err(
            "formatVersion",
            format!("must be {} after migration", crate::FORMAT_VERSION),
        ));
    }
    check_text("title", &scene.title, limits)?;

    if scene.fragments.len() > limits.fragments {
        return Err(err("fragments", format!("more than {} fragments", limits.fragments)));
    }
    let mut points: BTreeMap<&str, u64> = BTreeMap::new();
    for (i, f) in scene.fragments.iter().enumerate() {
        let p = format!("fragments[{i}]");
        check_id(&format!("{p}.id"), &f.id)?;
        if points.insert(&f.id, f.points).is_some() {
            return Err(err(format!("{p}.id"), format!("duplicate fragment id {:?}", f.id)));
        }
        if !is_valid_hash(&f.hash) {
            return Err(err(
                format!("{p}.hash"),
                "must be a SHA-256: 64 lowercase hexadecimal digits",
            ));
        }
        check_text(&format!("{p}.name"), &f.name, limits)?;
        if f.points == 0 {
            return Err(err(format!("{p}.points"), "a fragment has at least one point"));
        }
        check_rigid(&format!("{p}.pose"), &f.pose)?;
    }
    let fragment = |path: &str, id: &str| -> Result<u64, SceneError> {
        points
            .get(id)
            .copied()
            .ok_or_else(|| err(path, format!("no fragment {id:?} in this scene")))
    };

    if scene.pairings.len() > limits.pairings {
        return Err(err("pairings", format!("more than {} pairings", limits.pairings)));
    }
    let mut pairing_ids = BTreeSet::new();
    let mut total_pairs = 0usize;
    for (i, pairing) in scene.pairings.iter().enumerate() {
        let p = format!("pairings[{i}]");
        check_id(&format!("{p}.id"), &pairing.id)?;
        if !pairing_ids.insert(pairing.id.as_str()) {
            return Err(err(format!("{p}.id"), format!("duplicate pairing id {:?}", pairing.id)));
        }
        total_pairs += pairing.pairs.len();
        if total_pairs > limits.pairs {
            return Err(err(
                format!("{p}.pairs"),
                format!("more than {} pairs in the scene", limits.pairs),
            ));
        }
        let mut pair_ids = BTreeSet::new();
        for (j, pair) in pairing.pairs.iter().enumerate() {
            let q = format!("{p}.pairs[{j}]");
            if !pair_ids.insert(pair.id) {
                return Err(err(format!("{q}.id"), format!("duplicate pair id {}", pair.id)));
            }
            if pair.left.is_none() && pair.right.is_none() {
                return Err(err(&q, "a pair has at least one side"));
            }
            for (side, anchor) in [("left", &pair.left), ("right", &pair.right)] {
                if let Some(a) = anchor {
                    let n = fragment(&format!("{q}.{side}.fragment"), &a.fragment)?;
                    if a.point >= n {
                        return Err(err(
                            format!("{q}.{side}.point"),
                            format!(
                                "point {} is outside fragment {:?} ({n} points)",
                                a.point, a.fragment
                            ),
                        ));
                    }
                }
            }
            if let (Some(l), Some(r)) = (&pair.left, &pair.right) {
                if l.fragment == r.fragment {
                    return Err(err(&q, "both sides of a pair are on the same fragment"));
                }
            }
        }
        if let Some(m) = &pairing.result {
            check_rigid(&format!("{p}.result"), m)?;
        }
    }

    let mut group_ids = BTreeSet::new();
    let mut grouped: BTreeMap<&str, &str> = BTreeMap::new();
    for (i, g) in scene.groups.iter().enumerate() {
        let p = format!("groups[{i}]");
        check_id(&format!("{p}.id"), &g.id)?;
        if !group_ids.insert(g.id.as_str()) {
            return Err(err(format!("{p}.id"), format!("duplicate group id {:?}", g.id)));
        }
        if g.fragments.is_empty() {
            return Err(err(format!("{p}.fragments"), "a group has at least one fragment"));
        }
        for (j, f) in g.fragments.iter().enumerate() {
            let q = format!("{p}.fragments[{j}]");
            fragment(&q, f)?;
            if let Some(other) = grouped.insert(f, &g.id) {
                return Err(err(q, format!("fragment {f:?} is already in group {other:?}")));
            }
        }
    }

    if scene.history.len() > limits.history {
        return Err(err("history", format!("more than {} entries", limits.history)));
    }
    for (i, h) in scene.history.iter().enumerate() {
        let p = format!("history[{i}]");
        check_id(&format!("{p}.group"), &h.group)?;
        if h.fragments.is_empty() {
            return Err(err(format!("{p}.fragments"), "an entry names at least one fragment"));
        }
        for (j, f) in h.fragments.iter().enumerate() {
            fragment(&format!("{p}.fragments[{j}]"), f)?;
        }
        if let Some(pid) = &h.pairing {
            if !pairing_ids.contains(pid.as_str()) {
                return Err(err(
                    format!("{p}.pairing"),
                    format!("no pairing {pid:?} in this scene"),
                ));
            }
        }
    }

    let scales = &scene.analysis.scales;
    if scales.len() > limits.scales {
        return Err(err("analysis.scales", format!("more than {} scales", limits.scales)));
    }
    for (i, t) in scales.iter().enumerate() {
        if !(t.is_finite() && *t > 0.0) {
            return Err(err(format!("analysis.scales[{i}]"), "a scale is a positive number"));
        }
        if i > 0 && *t <= scales[i - 1] {
            return Err(err(format!("analysis.scales[{i}]"), "scales must be strictly increasing"));
        }
    }

    if let Some(reference) = &scene.reference {
        for (id, m) in &reference.poses {
            let p = format!("reference.poses.{id}");
            fragment(&p, id)?;
            check_rigid(&p, m)?;
        }
    }

    let view = &scene.view.0;
    if view.len() > limits.view_keys {
        return Err(err("view", format!("more than {} settings", limits.view_keys)));
    }
    for key in view.keys() {
        check_text("view", key, limits)?;
    }
    for key in ["yaw", "pitch", "distance"] {
        if let Some(v) = view.get(key) {
            let Some(x) = v.as_f64() else {
                return Err(err(format!("view.{key}"), "must be a number"));
            };
            if key == "distance" && x <= 0.0 {
                return Err(err("view.distance", "must be positive"));
            }
        }
    }
    Ok(())
}
