//! The `/api/` branch of the router: fragments ([`fragments`]) and scenes ([`scenes`]).
//!
//! Every answer is JSON; every error is `{"error": "…"}` with a 4xx status that says what
//! kind of mistake it was (400 malformed, 403 key, 404 unknown, 405 method, 409 stale,
//! 413 too large, 428 missing If-Match) and a message that says which; 500 only for our own
//! failures (disk, database), never for anything a client sends.
use crate::storage::select::{self, StorageUrls};
use crate::storage::{BlobStore, SceneStore, StoreError};
use axum::response::Response;
pub use reply::ApiRequest;
use reply::{json, json_error, SetHeader};
use std::io;
use std::path::Path;
use std::sync::{Arc, Mutex};

pub mod analysis;
pub mod fragments;
pub mod range;
pub mod reply;
pub mod scenes;

/// Sizes the API accepts.
#[derive(Clone, Debug)]
pub struct ApiLimits {
    /// Bytes of one uploaded fragment (PLY).
    pub max_upload: u64,
    /// Bytes of one scene document (JSON).
    pub max_scene: u64,
}

impl Default for ApiLimits {
    fn default() -> ApiLimits {
        ApiLimits { max_upload: 512 * 1024 * 1024, max_scene: 16 * 1024 * 1024 }
    }
}

pub struct Api {
    pub(crate) blobs: Arc<dyn BlobStore>,
    pub(crate) store: Arc<dyn SceneStore>,
    pub(crate) limits: ApiLimits,
    /// One PLY validation at a time: parsing holds the point set in memory.
    pub(crate) parse_lock: Mutex<()>,
    /// Server-side GLS descriptors (`GET /api/fragments/{id}/analysis`), when enabled.
    pub(crate) analysis: Option<analysis::AnalysisCache>,
}

impl Api {
    /// The stores that `urls` name, the data folder's own (`blobs/`, `tmp/`,
    /// `pharos.sqlite`) where they name none; the analysis cache lives in them.
    pub fn open(data: &Path, urls: &StorageUrls, limits: ApiLimits) -> io::Result<Api> {
        let (blobs, store) = select::open(data, urls)?;
        let mut api = Api::new(blobs, store, limits);
        api.analysis = Some(analysis::AnalysisCache::default());
        Ok(api)
    }

    /// Any pair of stores (the README's PostgreSQL + S3 path, tests).
    pub fn new(blobs: Arc<dyn BlobStore>, store: Arc<dyn SceneStore>, limits: ApiLimits) -> Api {
        Api { blobs, store, limits, parse_lock: Mutex::new(()), analysis: None }
    }

    pub fn handle(&self, req: &mut ApiRequest) -> Response {
        let segments = segments(req.path);
        let seg: Vec<&str> = segments.iter().map(String::as_str).collect();
        match (req.method.as_str(), seg.as_slice()) {
            ("GET" | "HEAD", ["status"]) => self.status(),
            (_, ["status"]) => not_allowed("GET, HEAD"),
            ("POST", ["fragments"]) => fragments::upload(self, req),
            (_, ["fragments"]) => not_allowed("POST"),
            ("GET" | "HEAD", ["fragments", id]) => fragments::get(self, req, id),
            (_, ["fragments", _]) => not_allowed("GET, HEAD"),
            ("GET" | "HEAD", ["fragments", id, "analysis"]) => analysis::get(self, req, id),
            (_, ["fragments", _, "analysis"]) => not_allowed("GET, HEAD"),
            ("POST", ["scenes"]) => scenes::create(self, req),
            (_, ["scenes"]) => not_allowed("POST"),
            ("GET" | "HEAD", ["scenes", id]) => scenes::get(self, req, id),
            ("PUT", ["scenes", id]) => scenes::update(self, req, id),
            (_, ["scenes", _]) => not_allowed("GET, HEAD, PUT"),
            ("GET" | "HEAD", ["scenes", id, "revisions"]) => scenes::revisions(self, id),
            ("GET" | "HEAD", ["scenes", id, "revisions", n]) => scenes::revision(self, id, n),
            (_, ["scenes", _, "revisions", ..]) => not_allowed("GET, HEAD"),
            _ => not_found(req.path),
        }
    }

    fn status(&self) -> Response {
        json(
            200,
            serde_json::json!({
                "ok": true,
                "formatVersion": pharos_scene::FORMAT_VERSION,
                "maxUpload": self.limits.max_upload,
                "maxScene": self.limits.max_scene,
                "storage": {"scenes": self.store.kind(), "blobs": self.blobs.kind()},
            })
            .to_string(),
        )
        .with_header("Cache-Control", "no-store")
    }
}

/// The API without a data directory: known endpoints say why they cannot answer.
pub fn handle_without_storage(req: &ApiRequest) -> Response {
    let segments = segments(req.path);
    match segments.first().map(String::as_str) {
        Some("status") | Some("fragments") | Some("scenes") => {
            json_error(503, "this server has no data directory (pharos serve --data DIR)")
        }
        _ => not_found(req.path),
    }
}

/// Path segments after `/api`, empty ones dropped (kept raw: ids are checked by each endpoint).
fn segments(path: &str) -> Vec<String> {
    let rest = path.strip_prefix("/api").unwrap_or("");
    rest.split('/').filter(|s| !s.is_empty()).map(str::to_string).collect()
}

pub(crate) fn not_found(path: &str) -> Response {
    // The path is echoed back as JSON text, escaped: never as markup.
    let shown: String = path.chars().take(200).collect();
    json_error(404, &format!("no such endpoint: {shown}"))
}

pub(crate) fn not_allowed(allow: &str) -> Response {
    json_error(405, &format!("method not allowed here (allowed: {allow})"))
        .with_header("Allow", allow)
}

/// A storage failure: 500, logged (it is ours, not the client's).
pub(crate) fn internal(e: StoreError) -> Response {
    eprintln!("pharos-server: {e}");
    json_error(500, &e.to_string())
}

/// `{"error": message, ...extra}`.
pub(crate) fn error_with(status: u16, message: &str, extra: serde_json::Value) -> Response {
    let mut obj = serde_json::Map::new();
    obj.insert("error".into(), message.into());
    if let serde_json::Value::Object(m) = extra {
        obj.extend(m);
    }
    json(status, serde_json::Value::Object(obj).to_string())
}
