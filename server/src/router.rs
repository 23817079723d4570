//! `Request -> Response` for the whole server: `/api` and `/api/...` go to [`crate::api`],
//! everything else to static hosting. Every response gets the cross-origin isolation
//! headers (the app uses wasm in a worker and may use `SharedArrayBuffer`).
use crate::api::{self, Api};
use crate::http::{Request, Response};
use crate::static_files::StaticFiles;
use crate::Config;
use std::io;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Headers added to every response.
pub const COMMON_HEADERS: [(&str, &str); 4] = [
    ("Cross-Origin-Opener-Policy", "same-origin"),
    ("Cross-Origin-Embedder-Policy", "require-corp"),
    ("Cross-Origin-Resource-Policy", "same-origin"),
    ("X-Content-Type-Options", "nosniff"),
];

pub struct App {
    files: StaticFiles,
    api: Option<Api>,
}

impl App {
    pub fn new(config: &Config) -> io::Result<App> {
        let files = StaticFiles::open(&config.dist)?;
        let api = match &config.data {
            Some(dir) => Some(Api::open(dir, config.limits.clone())?),
            None => None,
        };
        Ok(App { files, api })
    }

    pub fn files(&self) -> &StaticFiles {
        &self.files
    }

    pub fn handle(&self, req: &mut Request) -> Response {
        let result = catch_unwind(AssertUnwindSafe(|| {
            if is_api(&req.path) {
                match &self.api {
                    Some(api) => api.handle(req),
                    None => api::handle_without_storage(req),
                }
            } else {
                self.files.respond(req)
            }
        }));
        let mut res = result.unwrap_or_else(|_| {
            // The panic message went to stderr (the default hook); the client gets JSON.
            Response::json_error(500, "internal error (a bug: the server log has the details)")
        });
        for (k, v) in COMMON_HEADERS {
            res.set_header(k, v);
        }
        res
    }
}

fn is_api(path: &str) -> bool {
    path == "/api" || path.starts_with("/api/")
}
