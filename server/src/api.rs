//! The `/api/` branch of the router. No endpoint exists yet: every path answers a JSON 404.
//!
//! To add an endpoint, match on `(method, segments)` in [`handle`]; the request body is a
//! stream (`req.body`) and `req.content_length` is known before reading it, so size limits
//! (413) are checked before any byte is read. Errors are JSON: `{"error": "..."}`.
use crate::http::{Request, Response};

pub fn handle(req: &mut Request) -> Response {
    let rest = req.path.strip_prefix("/api").unwrap_or("");
    let segments: Vec<&str> = rest.split('/').filter(|s| !s.is_empty()).collect();
    #[allow(clippy::match_single_binding)]
    match (req.method, segments.as_slice()) {
        // e.g. (Method::Get, ["scenes", id]) => scenes::get(id),
        _ => Response::json_error(404, &format!("no such endpoint: {}", req.path)),
    }
}
