//! pharos-server: the HTTP side of Pharos.
//!
//! It hosts the built web app (`web/dist`) with the headers a cross-origin isolated page
//! needs (COOP/COEP, so that `SharedArrayBuffer` and wasm threads are allowed), and the API
//! under `/api/`: fragments (PLY blobs, content-addressed) and scenes (JSON documents in the
//! `pharos-scene` format, with every revision kept). See the README, "API".
//!
//! Layers, each in its own module:
//! - [`serve`]: the sockets: hyper 1 (HTTP/1.1 and HTTP/2) on tokio, limits on request heads,
//!   header timeout, graceful shutdown on SIGINT / SIGTERM;
//! - [`app`]: the axum router and its middleware: request guards (414, 417, absolute-form
//!   targets, smuggling), COOP/COEP/CORP on every answer, tracing, a panic as a JSON 500;
//!   `/api/...` to [`api`], the rest to [`site`];
//! - [`api`]: the endpoints, synchronous code run on tokio's blocking threads, on two storage
//!   interfaces ([`storage::BlobStore`], [`storage::SceneStore`]);
//! - [`storage`]: blobs as files named by hash or S3 objects, scenes in SQLite or PostgreSQL;
//! - [`site`]: the built app through tower-http's `ServeFile` (precompressed `.br` / `.gz`,
//!   ETag / Last-Modified, conditional GETs), path traversal refused, SPA fallback;
//! - [`tls`]: rustls configurations, the local certificate authority of `--https`;
//!   [`connect`]: `GET /ca.crt` and the `GET /connect` page (how a tablet trusts it, QR code);
//! - [`ids`].
pub mod api;
pub mod app;
pub mod connect;
pub mod ids;
pub mod prop;
pub mod serve;
pub mod site;
pub mod storage;
pub mod tls;

pub use api::ApiLimits;
pub use serve::{Running, Server};

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// Everything `pharos serve` can configure.
#[derive(Clone, Debug)]
pub struct Config {
    /// Root of the built app: must contain `index.html`.
    pub dist: PathBuf,
    /// Address to listen on; port 0 picks a free port (see [`Server::local_addr`]).
    pub addr: SocketAddr,
    /// API requests worked on at once (each holds one blocking thread while it runs); more
    /// wait for their turn. Connections themselves are not limited (idle ones cost no thread).
    pub max_connections: usize,
    /// Where fragments and scenes are stored; `None`: static hosting only (the API answers 503).
    pub data: Option<PathBuf>,
    /// PostgreSQL for scenes and S3 for blobs instead of the data folder's own stores
    /// (`--database`, `--blobs`); the data folder still holds this server's staging.
    pub storage: storage::select::StorageUrls,
    pub limits: ApiLimits,
    /// One line per request through `tracing` (method, path without query, status, time;
    /// never headers).
    pub log: bool,
    pub timeouts: Timeouts,
    /// A second listener, for HTTPS.
    pub tls: Option<TlsListen>,
    /// What `/ca.crt` and `/connect` serve (`pharos serve --https`); `None`: they are 404.
    pub connect: Option<connect::Connect>,
}

/// Where HTTPS is served, with which certificate.
#[derive(Clone, Debug)]
pub struct TlsListen {
    pub addr: SocketAddr,
    pub config: std::sync::Arc<rustls::ServerConfig>,
}

/// How long the server waits for a client.
#[derive(Clone, Debug)]
pub struct Timeouts {
    /// A whole request head, counted from the moment the server waits for it (so also the
    /// idle time of a kept-alive connection): then the connection is closed.
    pub head: Duration,
    /// Between two pieces of a request body: then the body fails (the request is answered 400).
    pub body: Duration,
    /// In-flight requests get this long to finish after SIGINT / SIGTERM.
    pub drain: Duration,
}

impl Default for Timeouts {
    fn default() -> Timeouts {
        Timeouts {
            head: Duration::from_secs(20),
            body: Duration::from_secs(60),
            drain: Duration::from_secs(30),
        }
    }
}

impl Config {
    pub fn new(dist: impl Into<PathBuf>, addr: SocketAddr) -> Self {
        Config {
            dist: dist.into(),
            addr,
            max_connections: 256,
            data: None,
            storage: storage::select::StorageUrls::default(),
            limits: ApiLimits::default(),
            log: false,
            timeouts: Timeouts::default(),
            tls: None,
            connect: None,
        }
    }

    pub fn with_data(mut self, data: impl Into<PathBuf>) -> Self {
        self.data = Some(data.into());
        self
    }
}
