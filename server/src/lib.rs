//! pharos-server: the HTTP side of Pharos.
//!
//! Today it hosts the built web app (`web/dist`) with the headers a cross-origin isolated
//! page needs (COOP/COEP, so that `SharedArrayBuffer` and wasm threads are allowed).
//! `/api/...` is reserved for the scenes API (a later issue): it already has its own
//! branch in [`router`], so adding endpoints does not touch static hosting.
//!
//! Layers, each in its own module:
//! - [`http`]: our own `Request` / `Response` types (no HTTP library types leak out);
//! - [`router`]: `Request -> Response`, pure apart from reading files; tested without sockets too;
//! - [`static_files`]: path resolution under the dist root (traversal refused), SPA fallback;
//! - [`mime`]: file extension -> Content-Type;
//! - [`api`]: the `/api/` branch (for now: JSON 404 for every path);
//! - `transport`: the socket, a fixed pool of worker threads, conversion to and from `tiny_http`.
pub mod api;
pub mod http;
pub mod mime;
pub mod router;
pub mod static_files;
mod transport;

pub use router::App;
pub use transport::{Running, Server};

use std::net::SocketAddr;
use std::path::PathBuf;

/// Everything `pharos serve` can configure.
#[derive(Clone, Debug)]
pub struct Config {
    /// Root of the built app: must contain `index.html`.
    pub dist: PathBuf,
    /// Address to listen on; port 0 picks a free port (see [`Server::local_addr`]).
    pub addr: SocketAddr,
    /// Worker threads answering requests (connections are accepted by tiny_http's own pool).
    pub workers: usize,
}

impl Config {
    pub fn new(dist: impl Into<PathBuf>, addr: SocketAddr) -> Self {
        Config { dist: dist.into(), addr, workers: 4 }
    }
}
