//! Static hosting of the built app: a request path resolved under the dist root.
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
use crate::http::{Body, Method, Request, Response};
use crate::mime;
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};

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

pub struct StaticFiles {
    root: PathBuf,
    index: PathBuf,
}

impl StaticFiles {
    /// Fails when `root` is not a directory holding `index.html` (the app is not built).
    pub fn open(root: &Path) -> io::Result<StaticFiles> {
        let root = fs::canonicalize(root).map_err(|e| {
            io::Error::new(e.kind(), format!("{}: {e} (build the app first: npm start)", root.display()))
        })?;
        let index = root.join("index.html");
        if !index.is_file() {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!("{} has no index.html (build the app first: npm start)", root.display()),
            ));
        }
        Ok(StaticFiles { root, index })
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
                    return if index.is_file() { Resolved::File(index) } else { Resolved::Fallback };
                }
                Resolved::File(real)
            }
            Err(_) if last.contains('.') => Resolved::NotFound,
            Err(_) => Resolved::Fallback,
        }
    }

    /// Answers GET and HEAD; any other method is 405.
    pub fn respond(&self, req: &Request) -> Response {
        if !matches!(req.method, Method::Get | Method::Head) {
            return Response::text(405, "method not allowed").with_header("Allow", "GET, HEAD");
        }
        let path = match self.resolve(&req.path) {
            Resolved::File(p) => p,
            Resolved::Fallback => self.index.clone(),
            Resolved::NotFound => return Response::text(404, "not found"),
            Resolved::Refused => return Response::text(403, "path refused"),
        };
        let Ok((file, len)) = open_file(&path) else { return Response::text(404, "not found") };
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        // Vite puts content-hashed files under /assets/: they never change under their name.
        let cache = if req.path.starts_with("/assets/") {
            "public, max-age=31536000, immutable"
        } else {
            "no-cache"
        };
        Response::new(200, mime::content_type(name), Body::File { file, len }).with_header("Cache-Control", cache)
    }
}

fn open_file(path: &Path) -> io::Result<(File, u64)> {
    let file = File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(io::Error::other("not a file"));
    }
    Ok((file, meta.len()))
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
    use super::percent_decode;

    #[test]
    fn percent_decode_handles_escapes_and_refuses_malformed_ones() {
        assert_eq!(percent_decode("a%20b").as_deref(), Some("a b"));
        assert_eq!(percent_decode("%2e%2E").as_deref(), Some(".."));
        assert_eq!(percent_decode("%2").as_deref(), None);
        assert_eq!(percent_decode("%zz").as_deref(), None);
        assert_eq!(percent_decode("%ff").as_deref(), None);
    }
}
