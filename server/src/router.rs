//! `Request -> Response` for the whole server: `/api` and `/api/...` go to [`crate::api`],
//! everything else to static hosting. Every response gets the cross-origin isolation
//! headers (the app uses wasm in a worker and may use `SharedArrayBuffer`).
use crate::http::{Request, Response};
use crate::static_files::StaticFiles;
use crate::{api, Config};
use std::io;

/// Headers added to every response.
pub const COMMON_HEADERS: [(&str, &str); 4] = [
    ("Cross-Origin-Opener-Policy", "same-origin"),
    ("Cross-Origin-Embedder-Policy", "require-corp"),
    ("Cross-Origin-Resource-Policy", "same-origin"),
    ("X-Content-Type-Options", "nosniff"),
];

pub struct App {
    files: StaticFiles,
}

impl App {
    pub fn new(config: &Config) -> io::Result<App> {
        Ok(App { files: StaticFiles::open(&config.dist)? })
    }

    pub fn files(&self) -> &StaticFiles {
        &self.files
    }

    pub fn handle(&self, req: &mut Request) -> Response {
        let mut res = if is_api(&req.path) { api::handle(req) } else { self.files.respond(req) };
        for (k, v) in COMMON_HEADERS {
            res.set_header(k, v);
        }
        res
    }
}

fn is_api(path: &str) -> bool {
    path == "/api" || path.starts_with("/api/")
}
