//! Up-migrations on the JSON value, one version step at a time, before the typed parse.
//!
//! Version 1 (the draft layout):
//! ```json
//! { "formatVersion": 1, "name": "…",
//!   "fragments": [{ "hash": "…", "name": "…", "points": 10, "colors": false,
//!                   "transform": [16 numbers, column-major] }],
//!   "camera": { "yaw": 0, "pitch": 0, "distance": 3 },
//!   "scales": { "min": 0.01, "max": 0.5, "count": 16 } }
//! ```
//! Version 2 (current) renames `name` to `title`, gives each fragment an `id` (`f1`, `f2`, …
//! in order), `colors` becomes `hasColor`, the column-major `transform` becomes the row-major
//! `pose`, `camera` becomes `view`, and the scale range becomes the list of `analysis.scales`
//! (geometric spacing from min to max).
use crate::{SceneError, FORMAT_VERSION};
use serde_json::{json, Map, Value};

fn err(path: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::new(path, message)
}

/// The `formatVersion` of a document, checked (1 ..= [`FORMAT_VERSION`]).
pub fn version_of(doc: &Value) -> Result<u32, SceneError> {
    let obj = doc.as_object().ok_or_else(|| err("", "a scene document is a JSON object"))?;
    let v = obj.get("formatVersion").ok_or_else(|| err("formatVersion", "missing"))?;
    let n = v.as_u64().ok_or_else(|| err("formatVersion", "must be a positive integer"))?;
    if n == 0 {
        return Err(err("formatVersion", "must be a positive integer"));
    }
    if n > FORMAT_VERSION as u64 {
        return Err(err(
            "formatVersion",
            format!("version {n} was written by a newer Pharos (this one reads versions 1 to {FORMAT_VERSION})"),
        ));
    }
    Ok(n as u32)
}

/// Migrates a document of any known version to [`FORMAT_VERSION`].
pub fn migrate(mut doc: Value) -> Result<Value, SceneError> {
    let mut v = version_of(&doc)?;
    while v < FORMAT_VERSION {
        doc = match v {
            1 => v1_to_v2(doc)?,
            _ => unreachable!("every version below FORMAT_VERSION has a step"),
        };
        v += 1;
    }
    Ok(doc)
}

fn take_object(doc: Value) -> Map<String, Value> {
    match doc {
        Value::Object(m) => m,
        _ => unreachable!("checked by version_of"),
    }
}

fn v1_to_v2(doc: Value) -> Result<Value, SceneError> {
    let mut old = take_object(doc);
    let mut new = Map::new();
    new.insert("formatVersion".into(), json!(2));
    if let Some(name) = old.remove("name") {
        new.insert("title".into(), name);
    }
    let mut fragments = Vec::new();
    if let Some(list) = old.remove("fragments") {
        let Value::Array(list) = list else { return Err(err("fragments", "must be an array")) };
        for (i, f) in list.into_iter().enumerate() {
            let p = format!("fragments[{i}]");
            let Value::Object(mut f) = f else { return Err(err(p, "must be an object")) };
            let mut g = Map::new();
            g.insert("id".into(), json!(format!("f{}", i + 1)));
            for key in ["hash", "name", "points"] {
                if let Some(v) = f.remove(key) {
                    g.insert(key.into(), v);
                }
            }
            if let Some(c) = f.remove("colors") {
                g.insert("hasColor".into(), c);
            }
            if let Some(t) = f.remove("transform") {
                g.insert("pose".into(), transpose(&format!("{p}.transform"), t)?);
            }
            if let Some((k, _)) = f.into_iter().next() {
                return Err(err(format!("{p}.{k}"), "unknown field in a version 1 fragment"));
            }
            fragments.push(Value::Object(g));
        }
    }
    new.insert("fragments".into(), Value::Array(fragments));
    if let Some(camera) = old.remove("camera") {
        new.insert("view".into(), camera);
    }
    if let Some(s) = old.remove("scales") {
        new.insert("analysis".into(), json!({ "scales": scale_range("scales", &s)? }));
    }
    old.remove("formatVersion");
    if let Some((k, _)) = old.into_iter().next() {
        return Err(err(k, "unknown field in a version 1 document"));
    }
    Ok(Value::Object(new))
}

/// Column-major 16 numbers to row-major.
fn transpose(path: &str, t: Value) -> Result<Value, SceneError> {
    let a =
        t.as_array().filter(|a| a.len() == 16).ok_or_else(|| err(path, "must be 16 numbers"))?;
    let mut out = Vec::with_capacity(16);
    for r in 0..4 {
        for c in 0..4 {
            out.push(a[c * 4 + r].clone());
        }
    }
    Ok(Value::Array(out))
}

/// `{min, max, count}` to `count` geometrically spaced scales.
fn scale_range(path: &str, s: &Value) -> Result<Vec<f64>, SceneError> {
    let get = |k: &str| {
        s.get(k)
            .and_then(Value::as_f64)
            .ok_or_else(|| err(format!("{path}.{k}"), "must be a number"))
    };
    let (min, max) = (get("min")?, get("max")?);
    let count = s
        .get("count")
        .and_then(Value::as_u64)
        .ok_or_else(|| err(format!("{path}.count"), "must be a positive integer"))?;
    if !(min > 0.0 && max >= min && (1..=1024).contains(&count)) {
        return Err(err(path, "needs 0 < min <= max and 1 <= count <= 1024"));
    }
    if count == 1 {
        return Ok(vec![min]);
    }
    let ratio = (max / min).ln() / (count - 1) as f64;
    Ok((0..count)
        .map(|i| if i + 1 == count { max } else { min * (ratio * i as f64).exp() })
        .collect())
}
