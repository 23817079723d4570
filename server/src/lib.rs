//! pharos-server: the HTTP side of Pharos.
//!
//! It hosts the built web app (`web/dist`) with the headers a cross-origin isolated page
//! needs (COOP/COEP, so that `SharedArrayBuffer` and wasm threads are allowed), and the API
//! under `/api/`: fragments (PLY blobs, content-addressed) and scenes (JSON documents in the
//! `pharos-scene` format, with every revision kept). See the README, "API".
//!
//! Layers, each in its own module:
//! - [`http`]: our own `Request` / `Response` types;
//! - `transport`: HTTP/1.1 on `std::net` with limits on everything it reads (431, 413, …);
//! - [`router`]: `Request -> Response`; `/api/...` to [`api`], the rest to [`static_files`];
//!   a panic in a handler becomes a JSON 500, never a dead connection thread;
//! - [`api`]: the endpoints, on two storage interfaces ([`storage::BlobStore`],
//!   [`storage::SceneStore`]);
//! - [`storage`]: blobs as files named by hash, scenes in SQLite;
//! - [`static_files`], [`mime`], [`ids`].
pub mod api;
pub mod http;
pub mod ids;
pub mod mime;
pub mod router;
pub mod static_files;
pub mod storage;
mod transport;

pub use api::ApiLimits;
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
    /// Connections answered at once (one thread each); more are answered 503.
    pub max_connections: usize,
    /// Where fragments and scenes are stored; `None`: static hosting only (the API answers 503).
    pub data: Option<PathBuf>,
    pub limits: ApiLimits,
    /// One line per request on stdout (method, path without query, status, time; never headers).
    pub log: bool,
}

impl Config {
    pub fn new(dist: impl Into<PathBuf>, addr: SocketAddr) -> Self {
        Config { dist: dist.into(), addr, max_connections: 256, data: None, limits: ApiLimits::default(), log: false }
    }

    pub fn with_data(mut self, data: impl Into<PathBuf>) -> Self {
        self.data = Some(data.into());
        self
    }
}
