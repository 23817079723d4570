//! Scenes: `POST /api/scenes`, `GET` / `PUT /api/scenes/{id}`,
//! `GET /api/scenes/{id}/revisions[/{n}]`.
//!
//! Anyone with the id may read. Writing needs the edit key returned once by `POST`, sent as
//! `Authorization: Bearer <editKey>` (only its SHA-256 is stored), and `If-Match: <revision>`
//! naming the revision the edit was based on: an edit based on an older revision is refused
//! with 409 and the current revision, never written over it. Every revision is kept.
use super::reply::{empty, json, json_error, json_string, ApiRequest, SetHeader};
use super::{error_with, internal, Api};
use crate::ids;
use crate::storage::{StoredScene, Update};
use axum::response::Response;
use serde_json::json;
use std::io::Read;

fn bad_id() -> Response {
    json_error(400, "not a scene id")
}

/// The body as UTF-8 text, at most `limit` bytes.
fn read_text(req: &mut ApiRequest, limit: u64) -> Result<String, Response> {
    let too_large = || {
        error_with(
            413,
            &format!("the scene is larger than this server's limit of {limit} bytes"),
            json!({ "limit": limit }),
        )
    };
    if req.content_length.is_some_and(|n| n > limit) {
        return Err(too_large());
    }
    let mut buf = Vec::new();
    if let Err(e) = (&mut *req.body).take(limit + 1).read_to_end(&mut buf) {
        return Err(json_error(400, &format!("the body could not be read: {e}")));
    }
    if buf.len() as u64 > limit {
        return Err(too_large());
    }
    String::from_utf8(buf).map_err(|_| json_error(400, "the body is not UTF-8 text"))
}

/// Parses and validates a scene document, and checks that every fragment it names is stored
/// here with the point count it claims. The normalised JSON on success.
/// The request body as an accepted scene document (size limit, then the format's rules and the
/// fragments' presence), normalised; else the answer that says why not.
fn read_document(api: &Api, req: &mut ApiRequest) -> Result<String, Response> {
    accept_document(api, &read_text(req, api.limits.max_scene)?)
}

fn accept_document(api: &Api, text: &str) -> Result<String, Response> {
    let scene = pharos_scene::parse(text).map_err(|e| {
        error_with(400, &format!("invalid scene document: {e}"), json!({ "path": e.path }))
    })?;
    let mut missing = Vec::new();
    for f in &scene.fragments {
        match api.store.fragment(&f.hash) {
            Ok(Some(meta)) => {
                if meta.points != f.points {
                    return Err(json_error(
                        400,
                        &format!(
                            "fragment {:?} claims {} points, but {} has {}",
                            f.id, f.points, f.hash, meta.points
                        ),
                    ));
                }
            }
            Ok(None) => {
                if !missing.contains(&f.hash) {
                    missing.push(f.hash.clone());
                }
            }
            Err(e) => return Err(internal(e)),
        }
    }
    if !missing.is_empty() {
        return Err(error_with(
            400,
            &format!(
                "{} fragment(s) of the scene are not uploaded (POST /api/fragments first)",
                missing.len()
            ),
            json!({ "missing": missing }),
        ));
    }
    Ok(pharos_scene::to_json(&scene))
}

fn scene_body(id: &str, s: &StoredScene) -> String {
    // `s.doc` is JSON we wrote: embedded as is.
    format!(
        "{{\"id\":{},\"revision\":{},\"createdAt\":{},\"scene\":{}}}",
        json_string(id),
        s.revision,
        s.created_ms,
        s.doc
    )
}

fn etag(revision: u64) -> String {
    format!("\"{revision}\"")
}

pub fn create(api: &Api, req: &mut ApiRequest) -> Response {
    let doc = match read_document(api, req) {
        Ok(d) => d,
        Err(r) => return r,
    };
    let key = ids::new_edit_key();
    let key_hash = ids::sha256(key.as_bytes());
    let id = ids::new_scene_id();
    if let Err(e) = api.store.create(&id, &key_hash, &doc) {
        return internal(e);
    }
    json(201, json!({ "id": id, "editKey": key, "revision": 1 }).to_string())
        .with_header("Location", &format!("/api/scenes/{id}"))
        .with_header("ETag", &etag(1))
        .with_header("Cache-Control", "no-store")
}

pub fn get(api: &Api, req: &ApiRequest, id: &str) -> Response {
    if !ids::is_scene_id(id) {
        return bad_id();
    }
    match api.store.get(id, None) {
        Ok(Some(s)) => {
            let tag = etag(s.revision);
            if req.header("If-None-Match").is_some_and(|v| v.split(',').any(|t| t.trim() == tag)) {
                return empty(304, "application/json")
                    .with_header("ETag", &tag)
                    .with_header("Cache-Control", "no-cache");
            }
            json(200, scene_body(id, &s))
                .with_header("ETag", &tag)
                .with_header("Cache-Control", "no-cache")
        }
        Ok(None) => json_error(404, &format!("no scene {id}")),
        Err(e) => internal(e),
    }
}

/// The revision an `If-Match` names: `3`, `"3"` or `W/"3"`.
fn parse_if_match(v: &str) -> Option<u64> {
    let v = v.trim();
    let v = v.strip_prefix("W/").unwrap_or(v);
    let v = v.strip_prefix('"').and_then(|x| x.strip_suffix('"')).unwrap_or(v);
    if v.is_empty() || !v.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    v.parse().ok()
}

fn bearer<'r>(req: &'r ApiRequest) -> Option<&'r str> {
    let v = req.header("Authorization")?.trim();
    let (scheme, token) = v.split_once(' ')?;
    if !scheme.eq_ignore_ascii_case("bearer") {
        return None;
    }
    let token = token.trim();
    (!token.is_empty()).then_some(token)
}

pub fn update(api: &Api, req: &mut ApiRequest, id: &str) -> Response {
    if !ids::is_scene_id(id) {
        return bad_id();
    }
    let forbidden =
        || json_error(403, "this link cannot edit the scene: the edit key is missing or wrong");
    let Some(key) = bearer(req) else { return forbidden() };
    let key_hash = ids::sha256(key.as_bytes());
    match api.store.key_matches(id, &key_hash) {
        Ok(None) => return json_error(404, &format!("no scene {id}")),
        Ok(Some(false)) => return forbidden(),
        Ok(Some(true)) => {}
        Err(e) => return internal(e),
    }
    let base = match req.header("If-Match") {
        None => return json_error(
            428,
            "If-Match is required: the revision this edit is based on (never a blind overwrite)",
        ),
        Some(v) => match parse_if_match(v) {
            Some(n) => n,
            None => {
                return json_error(400, "If-Match must name one revision, e.g. If-Match: \"3\"")
            }
        },
    };
    let doc = match read_document(api, req) {
        Ok(d) => d,
        Err(r) => return r,
    };
    match api.store.update(id, &key_hash, base, &doc) {
        Ok(Update::Stored(n)) => json(200, json!({ "id": id, "revision": n }).to_string())
            .with_header("ETag", &etag(n))
            .with_header("Cache-Control", "no-store"),
        Ok(Update::Stale(current)) => {
            let body = format!(
                "{{\"error\":{},\"revision\":{},\"scene\":{}}}",
                json_string(&format!(
                    "stale revision: the edit is based on revision {base}, the scene is at revision {}; nothing was written",
                    current.revision
                )),
                current.revision,
                current.doc
            );
            json(409, body).with_header("ETag", &etag(current.revision))
        }
        Ok(Update::NotFound) => json_error(404, &format!("no scene {id}")),
        Ok(Update::Forbidden) => forbidden(),
        Err(e) => internal(e),
    }
}

pub fn revisions(api: &Api, id: &str) -> Response {
    if !ids::is_scene_id(id) {
        return bad_id();
    }
    match api.store.revisions(id) {
        Ok(Some(list)) => {
            let head = list.last().map(|r| r.revision).unwrap_or(0);
            let revs: Vec<_> =
                list.iter().map(|r| json!({ "revision": r.revision, "createdAt": r.created_ms, "bytes": r.bytes })).collect();
            json(200, json!({ "id": id, "head": head, "revisions": revs }).to_string())
                .with_header("Cache-Control", "no-cache")
        }
        Ok(None) => json_error(404, &format!("no scene {id}")),
        Err(e) => internal(e),
    }
}

pub fn revision(api: &Api, id: &str, n: &str) -> Response {
    if !ids::is_scene_id(id) {
        return bad_id();
    }
    let Some(n) = n.parse::<u64>().ok().filter(|n| *n >= 1) else {
        return json_error(400, "a revision is a positive integer");
    };
    match api.store.get(id, Some(n)) {
        // A revision never changes.
        Ok(Some(s)) => json(200, scene_body(id, &s))
            .with_header("ETag", &etag(s.revision))
            .with_header("Cache-Control", "public, max-age=31536000, immutable"),
        Ok(None) => json_error(404, &format!("scene {id} has no revision {n}")),
        Err(e) => internal(e),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_if_match;

    #[test]
    fn if_match_forms() {
        assert_eq!(parse_if_match("3"), Some(3));
        assert_eq!(parse_if_match("\"12\""), Some(12));
        assert_eq!(parse_if_match(" W/\"7\" "), Some(7));
        assert_eq!(parse_if_match("*"), None);
        assert_eq!(parse_if_match("\"3\", \"4\""), None);
        assert_eq!(parse_if_match("-1"), None);
    }
}
