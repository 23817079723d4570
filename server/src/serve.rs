//! The sockets: tokio listeners (plain HTTP, and HTTPS through tokio-rustls when configured),
//! one task per connection, hyper 1 for HTTP/1.1 and HTTP/2 (h2c by prior knowledge, or ALPN
//! `h2` over TLS), and a graceful stop.
//!
//! Limits that hyper applies before the application sees a request (its own answers have
//! no body): a request head over [`MAX_HEAD`] bytes is 431, more than 100 header lines 431, a
//! malformed head 400 (an unknown HTTP version too), a `Transfer-Encoding` other than
//! `chunked` 400; a head not complete within [`crate::Timeouts::head`] (counted from the
//! moment the server waits for it, so also the idle time of a kept-alive connection) closes
//! the connection. The rest is [`crate::app::guard`]'s.
//!
//! A connection closed while the client may still be sending (an answer sent before the
//! body was read, e.g. 413) lingers: the server stops writing, reads and discards for up to 2
//! s, then closes, so that the client sees the answer rather than a connection reset.
//!
//! Stopping ([`Server::run`] on SIGINT / SIGTERM, or dropping [`Running`]): the listener
//! closes, idle connections close, requests in flight finish (up to
//! [`crate::Timeouts::drain`]), then the application, and with it the database, is dropped.
use crate::app::{self, App, Peer};
use crate::Config;
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use hyper_util::server::graceful::GracefulShutdown;
use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::thread::JoinHandle;
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tower::ServiceExt;

/// Bytes of one request head (request line and headers together).
pub const MAX_HEAD: usize = 48 * 1024;
/// Header lines of one request.
pub const MAX_HEADERS: usize = 100;

pub struct Server {
    listeners: Vec<Bound>,
    app: Arc<App>,
    config: Config,
    addr: SocketAddr,
    tls_addr: Option<SocketAddr>,
}

/// A bound socket, and the TLS configuration when it serves HTTPS.
struct Bound {
    listener: std::net::TcpListener,
    tls: Option<Arc<rustls::ServerConfig>>,
}

/// Longest TLS handshake accepted.
const HANDSHAKE: Duration = Duration::from_secs(10);

fn bind(addr: SocketAddr) -> io::Result<(std::net::TcpListener, SocketAddr)> {
    let listener = std::net::TcpListener::bind(addr)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot listen on {addr}: {e}")))?;
    listener.set_nonblocking(true)?;
    let local = listener.local_addr()?;
    Ok((listener, local))
}

impl Server {
    /// Checks the dist root, opens the data directory (if any) and binds the socket, and the
    /// HTTPS one when configured (port 0: any free port).
    pub fn bind(config: &Config) -> io::Result<Server> {
        let app = App::new(config)?;
        let (listener, addr) = bind(config.addr)?;
        let mut listeners = vec![Bound { listener, tls: None }];
        let mut tls_addr = None;
        if let Some(tls) = &config.tls {
            let (listener, local) = bind(tls.addr)?;
            listeners.push(Bound { listener, tls: Some(tls.config.clone()) });
            tls_addr = Some(local);
        }
        Ok(Server { listeners, app: Arc::new(app), config: config.clone(), addr, tls_addr })
    }

    /// The plain HTTP address.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The HTTPS address, when configured.
    pub fn tls_addr(&self) -> Option<SocketAddr> {
        self.tls_addr
    }

    /// Serves until SIGINT or SIGTERM, then stops gracefully.
    pub fn run(self) -> io::Result<()> {
        let rt = runtime()?;
        let result = rt.block_on(async move {
            let stop = async {
                let _ = shutdown_signal().await;
                eprintln!("pharos: stopping (finishing requests in flight)");
            };
            self.serve(stop).await
        });
        // A blocking task past the drain time does not hold the process.
        rt.shutdown_timeout(Duration::from_secs(1));
        result
    }

    /// Serves on a background thread (its own runtime) until the handle is dropped.
    pub fn spawn(self) -> Running {
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let (addr, tls_addr) = (self.addr, self.tls_addr);
        let thread = std::thread::Builder::new()
            .name("pharos-server".into())
            .spawn(move || {
                let rt = runtime().expect("a tokio runtime");
                let result = rt.block_on(self.serve(async move {
                    let _ = rx.await;
                }));
                rt.shutdown_timeout(Duration::from_secs(1));
                result
            })
            .expect("spawn the server thread");
        Running { stop: Some(tx), thread: Some(thread), addr, tls_addr }
    }

    /// Accepts until `stop` completes, then drains.
    pub async fn serve(self, stop: impl Future<Output = ()>) -> io::Result<()> {
        let Server { listeners, app, config, .. } = self;
        let router = app::router(app.clone(), &config);
        let mut builder = auto::Builder::new(TokioExecutor::new());
        builder
            .http1()
            .timer(TokioTimer::new())
            .header_read_timeout(config.timeouts.head)
            .max_buf_size(MAX_HEAD)
            .max_headers(MAX_HEADERS)
            .keep_alive(true);
        builder
            .http2()
            .timer(TokioTimer::new())
            .max_header_list_size(MAX_HEAD as u32)
            .keep_alive_interval(Some(Duration::from_secs(30)));
        let graceful = GracefulShutdown::new();
        let mut accepting = Vec::new();
        for bound in listeners {
            let listener = TcpListener::from_std(bound.listener)?;
            accepting.push(accept_loop(listener, bound.tls, &router, &builder, &graceful));
        }
        // Dropping the accept loops closes the listeners.
        tokio::select! {
            _ = futures_util::future::join_all(accepting) => {}
            () = stop => {}
        }
        if tokio::time::timeout(config.timeouts.drain, graceful.shutdown()).await.is_err() {
            eprintln!(
                "pharos-server: requests still running after the drain time; stopping anyway"
            );
        }
        // The last holder of the application: the database closes here.
        drop(router);
        drop(app);
        Ok(())
    }
}

async fn accept_loop(
    listener: TcpListener,
    tls: Option<Arc<rustls::ServerConfig>>,
    router: &axum::Router,
    builder: &auto::Builder<TokioExecutor>,
    graceful: &GracefulShutdown,
) {
    let tls = tls.map(tokio_rustls::TlsAcceptor::from);
    loop {
        let (stream, peer) = match listener.accept().await {
            Ok(a) => a,
            Err(e) => {
                // Out of file descriptors, or a connection reset before accept: wait a
                // little rather than spin.
                eprintln!("pharos-server: accept: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let service = router.clone().map_request(move |mut req: axum::extract::Request<_>| {
            req.extensions_mut().insert(Peer(peer));
            req
        });
        let service = hyper_util::service::TowerToHyperService::new(service);
        let (watcher, builder, tls) = (graceful.watcher(), builder.clone(), tls.clone());
        tokio::spawn(async move {
            let stream = Linger(Some(stream));
            match tls {
                None => {
                    let conn =
                        builder.serve_connection_with_upgrades(TokioIo::new(stream), service);
                    let _ = watcher.watch(conn).await;
                }
                Some(acceptor) => {
                    let Ok(Ok(stream)) =
                        tokio::time::timeout(HANDSHAKE, acceptor.accept(stream)).await
                    else {
                        return;
                    };
                    let conn =
                        builder.serve_connection_with_upgrades(TokioIo::new(stream), service);
                    let _ = watcher.watch(conn).await;
                }
            }
        });
    }
}

fn runtime() -> io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread().enable_all().thread_name("pharos-io").build()
}

async fn shutdown_signal() -> io::Result<()> {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        let mut term = signal(SignalKind::terminate())?;
        let mut int = signal(SignalKind::interrupt())?;
        tokio::select! {
            _ = term.recv() => {}
            _ = int.recv() => {}
        }
        Ok(())
    }
    #[cfg(not(unix))]
    {
        tokio::signal::ctrl_c().await
    }
}

/// A server running on a background thread; dropping it stops the server gracefully and
/// waits for it.
pub struct Running {
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<JoinHandle<io::Result<()>>>,
    addr: SocketAddr,
    tls_addr: Option<SocketAddr>,
}

impl Running {
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }
    pub fn tls_addr(&self) -> Option<SocketAddr> {
        self.tls_addr
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A TCP stream that, when dropped, lingers: write side shut, unread input discarded for a
/// short while (see the module documentation).
struct Linger(Option<TcpStream>);

impl Linger {
    fn stream(&mut self) -> &mut TcpStream {
        self.0.as_mut().expect("a stream until dropped")
    }
}

impl Drop for Linger {
    fn drop(&mut self) {
        let Some(mut stream) = self.0.take() else { return };
        let Ok(rt) = tokio::runtime::Handle::try_current() else { return };
        rt.spawn(async move {
            let _ = stream.shutdown().await;
            let deadline = tokio::time::Instant::now() + Duration::from_secs(2);
            let mut sink = vec![0u8; 16 * 1024];
            let mut total = 0usize;
            while total < 64 * 1024 * 1024 {
                let left = deadline.saturating_duration_since(tokio::time::Instant::now());
                let wait = left.min(Duration::from_millis(200));
                match tokio::time::timeout(wait, stream.read(&mut sink)).await {
                    Ok(Ok(n)) if n > 0 => total += n,
                    _ => break,
                }
            }
        });
    }
}

impl AsyncRead for Linger {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(self.stream()).poll_read(cx, buf)
    }
}

impl AsyncWrite for Linger {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(self.stream()).poll_write(cx, buf)
    }
    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(self.stream()).poll_write_vectored(cx, bufs)
    }
    fn is_write_vectored(&self) -> bool {
        true
    }
    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(self.stream()).poll_flush(cx)
    }
    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(self.stream()).poll_shutdown(cx)
    }
}
