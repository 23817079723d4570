//! The axum application: `/api/prop/{session}` to the prop relay ([`crate::prop`], a
//! WebSocket, async), `/api` and `/api/...` to [`crate::api`] (run on tokio's blocking
//! threads, at most `max_connections` at once), `/ca.crt` and `/connect` to
//! [`crate::connect`] (with `--https`), everything else to [`crate::site`].
//!
//! Middleware, outermost first: the cross-origin isolation headers on every answer (the app
//! uses wasm in a worker and may use `SharedArrayBuffer`); one log line per request (tracing,
//! when enabled); a panic becomes a JSON 500, never a dead connection; the request guards
//! ([`guard`]); a timeout between two pieces of a request body.
use crate::api::reply::{json_error, with_body, ApiRequest, SetHeader};
use crate::api::{self, Api};
use crate::connect::{qr_svg, without_https_page, Connect};
use crate::prop::{session_of, PropHub};
use crate::site::Site;
use crate::Config;
use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{header, Method, Version};
use axum::middleware::{self, Next};
use axum::response::Response;
use axum::Router;
use futures_util::TryStreamExt;
use std::io::{self, Read};
use std::net::SocketAddr;
use std::sync::Arc;
use tokio::sync::Semaphore;
use tokio_util::io::{StreamReader, SyncIoBridge};
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::timeout::RequestBodyTimeoutLayer;
use tower_http::trace::TraceLayer;

/// Headers added to every response.
pub const COMMON_HEADERS: [(&str, &str); 4] = [
    ("Cross-Origin-Opener-Policy", "same-origin"),
    ("Cross-Origin-Embedder-Policy", "require-corp"),
    ("Cross-Origin-Resource-Policy", "same-origin"),
    ("X-Content-Type-Options", "nosniff"),
];

/// Longest request target (path and query) accepted: 414 beyond.
pub const MAX_TARGET: usize = 8 * 1024;

/// The peer of a connection, put in each request's extensions by [`crate::serve`].
#[derive(Clone, Copy, Debug)]
pub struct Peer(pub SocketAddr);

pub struct App {
    site: Site,
    api: Option<Arc<Api>>,
    /// API requests worked on at once.
    permits: Arc<Semaphore>,
    connect: Option<Connect>,
    prop: PropHub,
}

impl App {
    /// Checks the dist root and opens the data directory (if any).
    pub fn new(config: &Config) -> io::Result<App> {
        let site = Site::open(&config.dist)?;
        let api = match &config.data {
            Some(dir) => Some(Arc::new(Api::open(dir, &config.storage, config.limits.clone())?)),
            None => None,
        };
        let permits = Arc::new(Semaphore::new(config.max_connections.max(1)));
        Ok(App { site, api, permits, connect: config.connect.clone(), prop: PropHub::default() })
    }

    pub fn site(&self) -> &Site {
        &self.site
    }
}

/// The whole application as an axum router.
pub fn router(app: Arc<App>, config: &Config) -> Router {
    // Each `layer` wraps what is above it: the last one is the outermost.
    let mut router = Router::new()
        .fallback(dispatch)
        .with_state(app)
        .layer(RequestBodyTimeoutLayer::new(config.timeouts.body))
        .layer(middleware::from_fn(guard))
        .layer(CatchPanicLayer::custom(|_| {
            // The panic message went to stderr (the default hook); the client gets JSON.
            json_error(500, "internal error (a bug: the server log has the details)")
        }));
    if config.log {
        router = router.layer(
            TraceLayer::new_for_http()
                .make_span_with(|req: &Request| {
                    let peer = req.extensions().get::<Peer>().map(|p| p.0.ip().to_string());
                    // Never the query string or any header: an edit key must not reach a log.
                    tracing::info_span!(
                        "request",
                        peer = peer.unwrap_or_default(),
                        method = %req.method(),
                        path = req.uri().path(),
                    )
                })
                .on_request(())
                .on_response(|res: &Response, latency: std::time::Duration, _: &tracing::Span| {
                    tracing::info!(status = res.status().as_u16(), ms = latency.as_millis() as u64);
                }),
        );
    }
    router.layer(middleware::map_response(isolation_headers))
}

async fn isolation_headers(mut res: Response) -> Response {
    for (k, v) in COMMON_HEADERS {
        res.set_header(k, v);
    }
    res
}

fn is_api(path: &str) -> bool {
    path == "/api" || path.starts_with("/api/")
}

async fn dispatch(State(app): State<Arc<App>>, req: Request) -> Response {
    let path = req.uri().path();
    if let Some(rest) = session_of(path) {
        if let Some(session) = rest.strip_suffix("/qr.svg") {
            return prop_qr(session, req.uri().query().unwrap_or(""));
        }
        // (the request moves into the relay: the name is copied out of its path first)
        let session = rest.to_owned();
        return app.prop.respond(&session, req).await;
    }
    if is_api(path) {
        return api_call(app, req).await;
    }
    if app.connect.is_none() && path == "/connect" {
        return with_body(200, "text/html; charset=utf-8", Body::from(without_https_page()))
            .with_header("Cache-Control", "no-cache");
    }
    if let (Some(c), "/ca.crt" | "/connect") = (&app.connect, path) {
        if !matches!(*req.method(), Method::GET | Method::HEAD) {
            return json_error(405, "method not allowed here (allowed: GET, HEAD)")
                .with_header("Allow", "GET, HEAD");
        }
        return match (path, &c.ca_pem) {
            ("/ca.crt", Some(pem)) => {
                with_body(200, "application/x-pem-file", Body::from(pem.clone()))
                    .with_header(
                        "Content-Disposition",
                        "attachment; filename=\"pharos-local-ca.crt\"",
                    )
                    .with_header("Cache-Control", "no-cache")
            }
            ("/ca.crt", None) => json_error(
                404,
                "this server uses its own certificate (--tls-cert): no local authority",
            ),
            _ => with_body(200, "text/html; charset=utf-8", Body::from(c.page()))
                .with_header("Cache-Control", "no-cache"),
        };
    }
    app.site.respond(req).await
}

/// `GET /api/prop/{session}/qr.svg?url=U`: the QR code of the phone page's address `U` (an
/// http(s) URL ending in `/prop/{session}`, as the tablet page sees its own origin), so the
/// pairing works offline.
fn prop_qr(session: &str, query: &str) -> Response {
    let url = query
        .split('&')
        .find_map(|kv| kv.strip_prefix("url="))
        .and_then(crate::site::percent_decode);
    match url {
        Some(u)
            if (u.starts_with("http://") || u.starts_with("https://"))
                && u.len() <= 512
                && u.ends_with(&format!("/prop/{session}")) =>
        {
            with_body(200, "image/svg+xml", Body::from(qr_svg(&u)))
                .with_header("Cache-Control", "no-cache")
        }
        _ => json_error(400, "url: the phone page's http(s) address, ending in /prop/{session}"),
    }
}

/// What hyper accepts but this server refuses, answered as the API answers (JSON), with the
/// connection closed on HTTP/1 when a body may follow: absolute-form targets
/// (`GET http://host/…`, 400), targets over [`MAX_TARGET`] (414), an `Expect` other than
/// `100-continue` (417). (`Transfer-Encoding` with `Content-Length`: hyper drops the length,
/// reads the body as chunked and closes the connection after the answer, RFC 9112 section
/// 6.3, so nothing can be smuggled behind it.)
pub async fn guard(req: Request, next: Next) -> Response {
    match check(&req) {
        Ok(()) => next.run(req).await,
        Err(res) if req.version() < Version::HTTP_2 => res.with_header("Connection", "close"),
        Err(res) => res,
    }
}

fn check(req: &Request) -> Result<(), Response> {
    let uri = req.uri();
    let http1 = req.version() < Version::HTTP_2;
    if (http1 && (uri.scheme().is_some() || uri.authority().is_some()))
        || !uri.path().starts_with('/')
    {
        return Err(json_error(400, "the request target must be a path starting with /"));
    }
    let target = uri.path_and_query().map_or(0, |p| p.as_str().len());
    if target > MAX_TARGET {
        return Err(json_error(414, &format!("request target longer than {MAX_TARGET} bytes")));
    }
    if let Some(v) = req.headers().get(header::EXPECT) {
        if !v.as_bytes().eq_ignore_ascii_case(b"100-continue") {
            let v = String::from_utf8_lossy(v.as_bytes()).to_ascii_lowercase();
            return Err(json_error(417, &format!("unsupported Expect {v:?}")));
        }
    }
    Ok(())
}

/// A request body read as a blocking stream, noting whether it was read to its end.
struct Tracked<R> {
    inner: R,
    done: bool,
}

impl<R: Read> Read for Tracked<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n == 0 && !buf.is_empty() {
            self.done = true;
        }
        Ok(n)
    }
}

/// Runs the synchronous API on a blocking thread; the body reaches it as a `Read` bridged
/// from the async stream (so an upload streams to disk while it is hashed).
async fn api_call(app: Arc<App>, req: Request) -> Response {
    let Ok(_permit) = app.permits.clone().acquire_owned().await else {
        return json_error(503, "the server is stopping");
    };
    let is_head = req.method() == Method::HEAD;
    let http1 = req.version() < Version::HTTP_2;
    let (parts, body) = req.into_parts();
    let has_body = parts.headers.contains_key(header::TRANSFER_ENCODING)
        || parts.headers.get(header::CONTENT_LENGTH).is_some_and(|v| v.as_bytes() != b"0");
    let stream = body.into_data_stream().map_err(io::Error::other);
    let body = SyncIoBridge::new(StreamReader::new(stream));
    let api = app.api.clone();
    let joined = tokio::task::spawn_blocking(move || {
        let mut body = Tracked { inner: body, done: false };
        let mut req = ApiRequest::new(&parts, &mut body);
        let res = match &api {
            Some(api) => api.handle(&mut req),
            None => api::handle_without_storage(&req),
        };
        (res, body.done)
    })
    .await;
    let (mut res, body_done) = match joined {
        Ok(r) => r,
        // The panic message went to stderr (the default hook); the client gets JSON.
        Err(_) => {
            (json_error(500, "internal error (a bug: the server log has the details)"), false)
        }
    };
    // A body left unread would have to be drained to find the next request: close instead.
    if has_body && !body_done && http1 {
        res.set_header("Connection", "close");
    }
    if is_head {
        let (mut parts, body) = res.into_parts();
        if !parts.headers.contains_key(header::CONTENT_LENGTH) {
            if let Some(n) = axum::body::HttpBody::size_hint(&body).exact() {
                parts.headers.insert(header::CONTENT_LENGTH, n.into());
            }
        }
        res = Response::from_parts(parts, Body::empty());
    }
    res
}
