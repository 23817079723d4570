//! `GET /api/fragments/{id}/analysis[?scales=t1,t2,…]`: the GLS descriptors of every point of
//! a stored fragment, computed natively (gls-core, multi-threaded) on the first request and
//! cached in the server's stores, so that a weak tablet can fetch them instead of computing.
//!
//! The body is little-endian f32, point-major then scale: for point i and scale k the four
//! values `tau, kappa, phi, v` (gls-wasm's `COMPACT_FIELDS`, the browser's layout) at offset
//! `((i * S + k) * 4) * 4`; a fit that does not exist is NaN. Headers say the layout:
//! `X-Pharos-Points`, `X-Pharos-Scales` (comma-separated, full precision) and
//! `X-Pharos-Fields: tau,kappa,phi,v`. Without `scales`, gls-core's default set of the cloud
//! (which reaches 33% of the diagonal: slow for large clouds; the app passes its own).
//! Fragments without normals get estimated ones (PCA over 16 neighbours, MST orientation).
//!
//! The cache: the result is written in the blob store's scratch folder, stored beside the
//! fragments as a derived object ([`BlobStore::put_derived`]), then indexed in the scene store
//! ([`SceneStore::put_analysis`]); a request with explicit scales is answered from the index
//! without reading the fragment. Results are deterministic, so two servers computing the same
//! one at once store the same bytes. One computation runs at a time per server.
//!
//! [`BlobStore::put_derived`]: crate::storage::BlobStore::put_derived
//! [`SceneStore::put_analysis`]: crate::storage::SceneStore::put_analysis
use super::reply::{blob, json_error, ApiRequest, SetHeader};
use super::{internal, Api};
use crate::storage::{AnalysisEntry, StoreError};
use axum::response::Response;
use gls_core::math::to_points;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::Mutex;

pub const FIELDS: &str = "tau,kappa,phi,v";
const MAX_SCALES: usize = 256;
/// Points evaluated per batch (bounds the memory of one computation).
const BATCH: usize = 4096;

/// The lock that makes one computation run at a time on this server.
#[derive(Default)]
pub struct AnalysisCache {
    lock: Mutex<()>,
}

fn parse_scales(query: &str) -> Result<Option<Vec<f64>>, String> {
    for pair in query.split('&') {
        let Some(v) = pair.strip_prefix("scales=") else { continue };
        let v = crate::site::percent_decode(v).ok_or("scales: malformed escape")?;
        let list: Result<Vec<f64>, _> = v.split(',').map(|t| t.trim().parse::<f64>()).collect();
        let list = list.map_err(|_| "scales: a comma-separated list of numbers".to_string())?;
        if list.is_empty() || list.len() > MAX_SCALES {
            return Err(format!("scales: 1 to {MAX_SCALES} scales"));
        }
        gls_core::scales::validate(&list).map_err(|e| format!("scales: {e}"))?;
        return Ok(Some(list));
    }
    Ok(None)
}

fn read_blob(api: &Api, id: &str, len: u64) -> Result<Vec<u8>, StoreError> {
    api.blobs.open(id, 0, len)?.read_all().map_err(|e| StoreError::Internal(format!("blob: {e}")))
}

/// The cache key of a fragment's descriptors at `scales` (as sent in `X-Pharos-Scales`).
fn cache_key(id: &str, scales: &str) -> String {
    crate::ids::hex(&crate::ids::sha256(format!("{id}|{scales}|{FIELDS}|v1").as_bytes()))
}

fn scales_text(scales: &[f64]) -> String {
    let text: Vec<String> = scales.iter().map(|t| format!("{t:?}")).collect();
    text.join(",")
}

/// The stored result `key`, if both its index entry and its object exist.
fn cached(api: &Api, key: &str) -> Result<Option<Response>, StoreError> {
    let Some(entry) = api.store.analysis(key)? else { return Ok(None) };
    let Some(body) = api.blobs.open_derived(&entry.object_name())? else { return Ok(None) };
    Ok(Some(
        blob(200, "application/octet-stream", body)
            .with_header("ETag", &format!("\"{}\"", &key[..32]))
            .with_header("Cache-Control", "public, max-age=31536000, immutable")
            .with_header("X-Pharos-Points", &entry.points.to_string())
            .with_header("X-Pharos-Scales", &entry.scales)
            .with_header("X-Pharos-Fields", FIELDS),
    ))
}

pub fn get(api: &Api, req: &ApiRequest, id: &str) -> Response {
    if !pharos_scene::is_valid_hash(id) {
        return json_error(400, "not a fragment id (a SHA-256: 64 lowercase hexadecimal digits)");
    }
    let Some(cache) = &api.analysis else {
        return json_error(503, "this server keeps no analysis cache");
    };
    let scales = match parse_scales(req.query) {
        Ok(s) => s,
        Err(e) => return json_error(400, &e),
    };
    if let Some(s) = &scales {
        match cached(api, &cache_key(id, &scales_text(s))) {
            Ok(Some(r)) => return r,
            Ok(None) => {}
            Err(e) => return internal(e),
        }
    }
    let len = match api.blobs.len(id) {
        Ok(Some(n)) => n,
        Ok(None) => return json_error(404, &format!("no fragment {id}")),
        Err(e) => return internal(e),
    };
    let _one_at_a_time = cache.lock.lock().unwrap_or_else(|e| e.into_inner());
    let bytes = match read_blob(api, id, len) {
        Ok(b) => b,
        Err(e) => return internal(e),
    };
    let cloud = match pharos_formats::parse_ply(&bytes) {
        Ok(c) => c,
        Err(e) => {
            return internal(StoreError::Internal(format!(
                "stored fragment {id} does not parse: {e}"
            )))
        }
    };
    drop(bytes);
    let positions = to_points::<3>(&cloud.positions);
    let set = match &cloud.normals {
        Some(n) => PointSet::new(positions, to_points::<3>(n)).map_err(|e| e.to_string()),
        None => gls_core::normals::with_estimated_normals(positions, 16).map_err(|e| e.to_string()),
    };
    let set = match set {
        Ok(s) => s,
        Err(e) => return json_error(422, &format!("this fragment cannot be analysed: {e}")),
    };
    let scales = match scales {
        Some(s) => s,
        None => match gls_core::scales::default_scales(&set) {
            Ok(s) => s,
            Err(e) => return json_error(422, &format!("no default scales for this fragment: {e}")),
        },
    };
    let text = scales_text(&scales);
    let key = cache_key(id, &text);
    let entry = AnalysisEntry {
        key: key.clone(),
        fragment: id.to_string(),
        scales: text,
        points: set.len() as u64,
        bytes: (set.len() * scales.len() * 16) as u64,
    };
    // Computed meanwhile by the request this one waited for, or by another server.
    let stored = match cached(api, &key) {
        Ok(Some(r)) => return r,
        Ok(None) => store(api, &set, &scales, &entry),
        Err(e) => Err(e),
    };
    match stored.and_then(|()| cached(api, &key)) {
        Ok(Some(r)) => r,
        Ok(None) => internal(StoreError::Internal(format!("analysis {key}: stored, then missing"))),
        Err(e) => internal(e),
    }
}

/// Computes into the scratch folder, stores the object, then indexes it.
fn store(
    api: &Api,
    set: &PointSet<3>,
    scales: &[f64],
    entry: &AnalysisEntry,
) -> Result<(), StoreError> {
    let name = entry.object_name();
    let tmp = api.blobs.scratch().join(format!("analysis-{name}.tmp"));
    let result = compute(set, scales, &tmp)
        .map_err(|e| StoreError::Internal(format!("analysis: {e}")))
        .and_then(|()| api.blobs.put_derived(&name, &tmp));
    let _ = std::fs::remove_file(&tmp);
    result?;
    api.store.put_analysis(entry)
}

/// Evaluates in batches of points and writes the rows to `path`, fsynced.
fn compute(set: &PointSet<3>, scales: &[f64], path: &Path) -> std::io::Result<()> {
    let ms = MultiScale::new(set);
    let mut w = BufWriter::with_capacity(1 << 20, File::create(path)?);
    let n = set.len();
    let mut start = 0;
    while start < n {
        let end = (start + BATCH).min(n);
        let points: Vec<usize> = (start..end).collect();
        for d in ms.evaluate_points(&points, scales) {
            for v in [d.tau, d.kappa, d.phi, d.v] {
                w.write_all(&(v as f32).to_le_bytes())?;
            }
        }
        start = end;
    }
    w.into_inner().map_err(|e| e.into_error())?.sync_all()
}

#[cfg(test)]
mod tests {
    use super::parse_scales;

    #[test]
    fn scales_parameter() {
        assert_eq!(parse_scales("").unwrap(), None);
        assert_eq!(parse_scales("x=1&scales=0.1,0.2").unwrap(), Some(vec![0.1, 0.2]));
        assert_eq!(parse_scales("scales=0.1%2C0.3").unwrap(), Some(vec![0.1, 0.3]));
        assert!(parse_scales("scales=0.2,0.1").is_err());
        assert!(parse_scales("scales=a").is_err());
        assert!(parse_scales("scales=-1").is_err());
    }
}
