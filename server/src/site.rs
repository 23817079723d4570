//! Static hosting of the built app: a request path resolved under the dist root, then served
//! by tower-http's `ServeFile`: `ETag` and `Last-Modified` with conditional GETs (304) and
//! ranges, and the precompressed `.br` / `.gz` sibling the build wrote when the client accepts
//! it (`web/scripts/precompress.mjs`).
//!
//! Resolution, in order:
//! 1. the raw path is split on `/`; each segment is percent-decoded (invalid escapes or
//!    invalid UTF-8 refuse the request) and a segment that is `.` or `..`, or contains `/`,
//!    `\` or NUL after decoding, refuses it (403);
//! 2. the joined path is canonicalised (symbolic links followed) and must still lie under
//!    the canonical root, otherwise 403;
//! 3. an existing file is served; a directory serves its `index.html`;
//! 4. a missing path whose last segment has no extension (`/analyze`, `/s/abc`) is a client
//!    route of the single-page app and gets the root `index.html` (200); a missing path with
//!    an extension (`/assets/gone.js`) is 404, so a stale script is never answered with HTML.
//!
//! Caching: Vite's content-hashed files under `/assets/` never change under their name
//! (`public, max-age=31536000, immutable`); everything else (`index.html`, `sw.js`,
//! `precache.json`, …) is `no-cache`: kept, but revalidated with its ETag on every use.
use crate::api::reply::{text, SetHeader};
use axum::body::Body;
use axum::extract::Request;
use axum::http::Method;
use axum::response::Response;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use tower::ServiceExt;
use tower_http::services::ServeFile;

/// What a request path names under the root.
#[derive(Debug, PartialEq, Eq)]
pub enum Resolved {
    File(PathBuf),
    /// A client-side route: answer with the root index.html.
    Fallback,
    NotFound,
    /// Traversal or malformed path.
    Refused,
}

#[derive(Clone)]
pub struct Site {
    root: PathBuf,
    index: PathBuf,
}

pub const IMMUTABLE: &str = "public, max-age=31536000, immutable";

impl Site {
    /// Fails when `root` is not a directory holding `index.html` (the app is not built).
    pub fn open(root: &Path) -> io::Result<Site> {
        let root = fs::canonicalize(root).map_err(|e| {
            io::Error::new(
                e.kind(),
                format!("{}: {e} (build the app first: npm start)", root.display()),
            )
        })?;
        let index = root.join("index.html");
        if !index.is_file() {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!("{} has no index.html (build the app first: npm start)", root.display()),
            ));
        }
        Ok(Site { root, index })
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn resolve(&self, raw_path: &str) -> Resolved {
        let mut candidate = self.root.clone();
        let mut last = String::new();
        for raw in raw_path.split('/').filter(|s| !s.is_empty()) {
            let Some(seg) = percent_decode(raw) else { return Resolved::Refused };
            if seg == "." || seg == ".." || seg.contains(['/', '\\', '\0']) {
                return Resolved::Refused;
            }
            candidate.push(&seg);
            last = seg;
        }
        match fs::canonicalize(&candidate) {
            Ok(real) => {
                if !real.starts_with(&self.root) {
                    return Resolved::Refused;
                }
                if real.is_dir() {
                    let index = real.join("index.html");
                    return if index.is_file() {
                        Resolved::File(index)
                    } else {
                        Resolved::Fallback
                    };
                }
                Resolved::File(real)
            }
            Err(_) if last.contains('.') => Resolved::NotFound,
            Err(_) => Resolved::Fallback,
        }
    }

    /// Answers GET and HEAD; any other method is 405.
    pub async fn respond(&self, req: Request) -> Response {
        if !matches!(*req.method(), Method::GET | Method::HEAD) {
            return text(405, "method not allowed").with_header("Allow", "GET, HEAD");
        }
        let immutable = req.uri().path().starts_with("/assets/");
        // Canonicalisation touches the disk: not on an async thread.
        let resolved = {
            let (site, raw) = (self.clone(), req.uri().path().to_string());
            tokio::task::spawn_blocking(move || site.resolve(&raw)).await
        };
        let path = match resolved {
            Ok(Resolved::File(p)) => p,
            Ok(Resolved::Fallback) => self.index.clone(),
            Ok(Resolved::NotFound) => return text(404, "not found"),
            Ok(Resolved::Refused) => return text(403, "path refused"),
            Err(_) => return text(500, "internal error"),
        };
        let file = ServeFile::new_with_mime(&path, &content_type(&path))
            .precompressed_br()
            .precompressed_gzip();
        let res = match file.oneshot(req).await {
            Ok(r) => r.map(Body::new),
            Err(e) => return text(404, &format!("not found ({e})")),
        };
        res.with_header("Cache-Control", if immutable { IMMUTABLE } else { "no-cache" })
    }
}

/// The Content-Type of a file, from its extension: `mime_guess`, with the types browsers
/// require for scripts and wasm, and UTF-8 on text. Unknown extensions are
/// `application/octet-stream`, which browsers never execute or render.
pub fn content_type(path: &Path) -> mime::Mime {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let named = match ext.as_str() {
        "js" | "mjs" => "text/javascript",
        "wasm" => "application/wasm",
        "map" => "application/json",
        "webmanifest" => "application/manifest+json",
        "wgsl" | "md" | "csv" | "txt" => "text/plain; charset=utf-8",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        "" => "application/octet-stream",
        _ => "",
    };
    if !named.is_empty() {
        return named.parse().expect("a valid type");
    }
    let guess = mime_guess::from_ext(&ext).first_or_octet_stream();
    if guess.type_() == mime::TEXT && guess.get_param(mime::CHARSET).is_none() {
        return format!("{guess}; charset=utf-8").parse().unwrap_or(guess);
    }
    guess
}

/// Decodes `%XX` escapes; `None` for a malformed escape or a result that is not UTF-8.
pub fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3)?;
            let hi = (hex[0] as char).to_digit(16)?;
            let lo = (hex[1] as char).to_digit(16)?;
            out.push((hi * 16 + lo) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::{content_type, percent_decode};
    use std::path::Path;

    #[test]
    fn percent_decode_handles_escapes_and_refuses_malformed_ones() {
        assert_eq!(percent_decode("a%20b").as_deref(), Some("a b"));
        assert_eq!(percent_decode("%2e%2E").as_deref(), Some(".."));
        assert_eq!(percent_decode("%2").as_deref(), None);
        assert_eq!(percent_decode("%zz").as_deref(), None);
        assert_eq!(percent_decode("%ff").as_deref(), None);
    }

    #[test]
    fn script_and_wasm_types_are_the_ones_browsers_require() {
        let t = |n: &str| content_type(Path::new(n)).to_string();
        assert_eq!(t("index-abc123.js"), "text/javascript");
        assert_eq!(t("worker.MJS"), "text/javascript");
        assert_eq!(t("gls_wasm_bg.wasm"), "application/wasm");
        assert_eq!(t("index.html"), "text/html; charset=utf-8");
        assert_eq!(t("index-abc.css"), "text/css; charset=utf-8");
        assert_eq!(t("README"), "application/octet-stream");
    }
}
