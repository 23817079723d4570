//! The socket side: tiny_http accepts connections and parses HTTP/1.1; a fixed pool of
//! worker threads takes requests from it, converts them to [`crate::http::Request`],
//! asks the [`App`] and writes the answer back.
use crate::http::{Body, Method, Request, Response};
use crate::{App, Config};
use std::io::{self, Cursor, Read};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

pub struct Server {
    http: Arc<tiny_http::Server>,
    app: Arc<App>,
    workers: usize,
    addr: SocketAddr,
}

impl Server {
    /// Checks the dist root and binds the socket (port 0: any free port).
    pub fn bind(config: &Config) -> io::Result<Server> {
        let app = App::new(config)?;
        let http = tiny_http::Server::http(config.addr)
            .map_err(|e| io::Error::new(io::ErrorKind::AddrNotAvailable, format!("cannot listen on {}: {e}", config.addr)))?;
        let addr = http.server_addr().to_ip().ok_or_else(|| io::Error::other("not an IP socket"))?;
        Ok(Server { http: Arc::new(http), app: Arc::new(app), workers: config.workers.max(1), addr })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Serves until the process ends.
    pub fn run(self) {
        self.spawn().join();
    }

    /// Serves on background threads; the handle stops them when dropped.
    pub fn spawn(self) -> Running {
        let stopping = Arc::new(AtomicBool::new(false));
        let threads = (0..self.workers)
            .map(|i| {
                let (http, app, stopping) = (self.http.clone(), self.app.clone(), stopping.clone());
                std::thread::Builder::new()
                    .name(format!("pharos-http-{i}"))
                    .spawn(move || worker(&http, &app, &stopping))
                    .expect("spawn worker thread")
            })
            .collect();
        Running { http: self.http, threads, stopping, addr: self.addr }
    }
}

/// A server running on background threads.
pub struct Running {
    http: Arc<tiny_http::Server>,
    threads: Vec<JoinHandle<()>>,
    stopping: Arc<AtomicBool>,
    addr: SocketAddr,
}

impl Running {
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }
    /// Waits for the workers (forever, unless stopped from elsewhere).
    fn join(mut self) {
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if self.threads.is_empty() {
            return;
        }
        self.stopping.store(true, Ordering::SeqCst);
        for _ in 0..self.threads.len() {
            self.http.unblock();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

fn worker(http: &tiny_http::Server, app: &App, stopping: &AtomicBool) {
    loop {
        match http.recv() {
            Ok(rq) => serve_one(app, rq),
            Err(_) if stopping.load(Ordering::SeqCst) => return,
            Err(e) => eprintln!("pharos-server: accept: {e}"),
        }
    }
}

fn serve_one(app: &App, mut rq: tiny_http::Request) {
    let method = Method::parse(rq.method().as_str());
    let url = rq.url().to_string();
    let (path, query) = match url.split_once('?') {
        Some((p, q)) => (p.to_string(), q.to_string()),
        None => (url.clone(), String::new()),
    };
    let headers = rq.headers().iter().map(|h| (h.field.to_string(), h.value.to_string())).collect();
    let content_length = rq.body_length().map(|n| n as u64);
    let res = {
        let mut req = Request { method, path, query, headers, content_length, body: Box::new(rq.as_reader()) };
        app.handle(&mut req)
    };
    if let Err(e) = rq.respond(to_tiny(res)) {
        // The client went away mid-answer: nothing to do.
        let _ = e;
    }
}

fn to_tiny(res: Response) -> tiny_http::Response<Box<dyn Read + Send>> {
    let len = res.body.len() as usize;
    let reader: Box<dyn Read + Send> = match res.body {
        Body::Empty => Box::new(io::empty()),
        Body::Bytes(b) => Box::new(Cursor::new(b)),
        Body::File { file, len } => Box::new(file.take(len)),
    };
    let headers = res
        .headers
        .iter()
        .filter_map(|(k, v)| tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).ok())
        .collect();
    // Always send Content-Length (no chunking): the length is known for every body.
    tiny_http::Response::new(tiny_http::StatusCode(res.status), headers, reader, Some(len), None)
        .with_chunked_threshold(usize::MAX)
}
