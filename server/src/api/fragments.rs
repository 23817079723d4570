//! `POST /api/fragments` (a PLY body) and `GET /api/fragments/{id}` (the stored bytes).
//!
//! Content-addressed: the id is the SHA-256 of the bytes as received, so the same file
//! uploaded twice is stored once, and its URL never changes what it names (immutable caching,
//! the hash as ETag).
use super::range::{self, RangeRequest};
use super::reply::{blob, empty, json, json_error, ApiRequest, SetHeader};
use super::{error_with, internal, Api};
use crate::storage::{FragmentMeta, StoreError};
use axum::response::Response;
use serde_json::json;

const IMMUTABLE: &str = "public, max-age=31536000, immutable";

fn meta_json(m: &FragmentMeta, stored: bool) -> String {
    json!({
        "id": m.hash,
        "points": m.points,
        "bytes": m.bytes,
        "hasColor": m.has_color,
        "hasNormals": m.has_normals,
        "stored": stored,
    })
    .to_string()
}

pub fn upload(api: &Api, req: &mut ApiRequest) -> Response {
    let limit = api.limits.max_upload;
    if let Some(n) = req.content_length {
        if n > limit {
            // Answered from the header alone: not one byte of the body is read.
            return too_large(limit);
        }
        if n == 0 {
            return json_error(400, "empty body: send the PLY file as the request body");
        }
    }
    let staged = match api.blobs.stage(req.body, limit) {
        Ok(s) => s,
        Err(StoreError::TooLarge(_)) => return too_large(limit),
        Err(e @ StoreError::Client(_)) => return json_error(400, &e.to_string()),
        Err(e) => return internal(e),
    };
    if staged.len == 0 {
        return json_error(400, "empty body: send the PLY file as the request body");
    }
    // Already stored: nothing to parse or write.
    match (api.store.fragment(&staged.hash), api.blobs.len(&staged.hash)) {
        (Ok(Some(meta)), Ok(Some(_))) => return json(200, meta_json(&meta, false)),
        (Err(e), _) | (_, Err(e)) => return internal(e),
        _ => {}
    }
    let cloud = {
        let _one_at_a_time = api.parse_lock.lock().unwrap_or_else(|e| e.into_inner());
        let file = match std::fs::File::open(&staged.path) {
            Ok(f) => f,
            Err(e) => return internal(StoreError::Internal(format!("staged upload: {e}"))),
        };
        // SAFETY: the staged file is ours (a private temporary name under DATA/tmp) and
        // nothing writes to it any more.
        #[allow(unsafe_code)] // the one unsafe block of the workspace: mapping the staged upload
        let map = match unsafe { memmap2::Mmap::map(&file) } {
            Ok(m) => m,
            Err(e) => return internal(StoreError::Internal(format!("staged upload: {e}"))),
        };
        pharos_formats::parse_ply(&map)
    };
    let cloud = match cloud {
        Ok(c) => c,
        Err(e) => {
            return error_with(
                400,
                &format!("not a valid PLY point set: {e}"),
                json!({ "bytes": staged.len }),
            );
        }
    };
    let meta = FragmentMeta {
        hash: staged.hash.clone(),
        bytes: staged.len,
        points: cloud.len() as u64,
        has_color: cloud.colors.is_some(),
        has_normals: cloud.normals.is_some(),
    };
    drop(cloud);
    let created = match api.blobs.commit(staged) {
        Ok(c) => c,
        Err(e) => return internal(e),
    };
    if let Err(e) = api.store.put_fragment(&meta) {
        return internal(e);
    }
    let status = if created { 201 } else { 200 };
    json(status, meta_json(&meta, created))
        .with_header("Location", &format!("/api/fragments/{}", meta.hash))
}

fn too_large(limit: u64) -> Response {
    error_with(
        413,
        &format!("the fragment is larger than this server's limit of {limit} bytes"),
        json!({ "limit": limit }),
    )
}

pub fn get(api: &Api, req: &ApiRequest, id: &str) -> Response {
    if !pharos_scene::is_valid_hash(id) {
        return json_error(400, "not a fragment id (a SHA-256: 64 lowercase hexadecimal digits)");
    }
    let len = match api.blobs.len(id) {
        Ok(Some(n)) => n,
        Ok(None) => return json_error(404, &format!("no fragment {id}")),
        Err(e) => return internal(e),
    };
    let etag = format!("\"{id}\"");
    let common = |r: Response| {
        r.with_header("ETag", &etag)
            .with_header("Cache-Control", IMMUTABLE)
            .with_header("Accept-Ranges", "bytes")
    };
    if let Some(inm) = req.header("If-None-Match") {
        if inm.split(',').any(|t| {
            let t = t.trim();
            t == "*" || t == etag || t.strip_prefix("W/") == Some(etag.as_str())
        }) {
            return common(empty(304, "application/octet-stream"));
        }
    }
    // If-Range with another validator: the client's copy is not this one, send it whole.
    let range_header = match req.header("If-Range") {
        Some(v) if v.trim() != etag => None,
        _ => req.header("Range"),
    };
    let (status, start, n) = match range::parse(range_header, len) {
        RangeRequest::Full => (200, 0, len),
        RangeRequest::Part { start, end } => (206, start, end - start + 1),
        RangeRequest::Unsatisfiable => {
            return common(json_error(
                416,
                &format!("the range is outside the fragment ({len} bytes)"),
            ))
            .with_header("Content-Range", &format!("bytes */{len}"));
        }
    };
    let body = match api.blobs.open(id, start, n) {
        Ok(b) => b,
        Err(e) => return internal(e),
    };
    let mut res = common(blob(status, "application/octet-stream", body));
    if status == 206 {
        res.set_header("Content-Range", &format!("bytes {}-{}/{len}", start, start + n - 1));
    }
    res
}
