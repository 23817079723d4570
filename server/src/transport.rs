//! The socket side: HTTP/1.1 on `std::net`, one thread per connection (at most
//! [`Config::max_connections`]), keep-alive, `Content-Length` and chunked request bodies,
//! `Expect: 100-continue`.
//!
//! It is written here rather than taken from a library so that hostile input meets limits
//! before it meets memory: the request line and each header line are read with a cap
//! ([`Limits`]), and a head over it is answered 431 without reading further; a body is never
//! read by the transport, only by the handler that wants it (as a stream, so an upload can be
//! refused with 413 after its `Content-Length` alone, and `100 Continue` is only sent once a
//! handler starts reading); a body left unread closes the connection after the answer instead
//! of being drained. Errors found here are JSON like the API's (`{"error": …}`).
use crate::http::{Body, Method, Request, Response};
use crate::{App, Config};
use std::io::{self, BufRead, BufReader, BufWriter, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Caps on what one request may make the server read before a handler sees it.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Bytes of the request line (method, target, version).
    pub request_line: usize,
    /// Bytes of all header lines together.
    pub headers_total: usize,
    /// Number of header lines.
    pub headers_count: usize,
    /// Wait for the next request on a kept-alive connection.
    pub idle_timeout: Duration,
    /// Wait for any one read or write once a request has started.
    pub io_timeout: Duration,
    /// Time to send the whole head once its first byte arrived (a client trickling its
    /// headers a byte at a time does not hold a thread longer).
    pub head_timeout: Duration,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            request_line: 8 * 1024,
            headers_total: 32 * 1024,
            headers_count: 100,
            idle_timeout: Duration::from_secs(15),
            io_timeout: Duration::from_secs(60),
            head_timeout: Duration::from_secs(20),
        }
    }
}

pub struct Server {
    listener: TcpListener,
    app: Arc<App>,
    addr: SocketAddr,
    max_connections: usize,
    limits: Limits,
    log: bool,
}

impl Server {
    /// Checks the dist root, opens the data directory (if any) and binds the socket (port 0:
    /// any free port).
    pub fn bind(config: &Config) -> io::Result<Server> {
        let app = App::new(config)?;
        let listener = TcpListener::bind(config.addr)
            .map_err(|e| io::Error::new(e.kind(), format!("cannot listen on {}: {e}", config.addr)))?;
        let addr = listener.local_addr()?;
        Ok(Server {
            listener,
            app: Arc::new(app),
            addr,
            max_connections: config.max_connections.max(1),
            limits: Limits::default(),
            log: config.log,
        })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Serves until the process ends.
    pub fn run(self) {
        let stopping = Arc::new(AtomicBool::new(false));
        accept_loop(self.listener, self.app, self.max_connections, self.limits, self.log, stopping);
    }

    /// Serves on a background thread; the handle stops accepting when dropped (connections
    /// being answered finish on their own threads).
    pub fn spawn(self) -> Running {
        let stopping = Arc::new(AtomicBool::new(false));
        let s = stopping.clone();
        let Server { listener, app, max_connections, limits, log, addr } = self;
        let thread = std::thread::Builder::new()
            .name("pharos-accept".into())
            .spawn(move || accept_loop(listener, app, max_connections, limits, log, s))
            .expect("spawn the accept thread");
        Running { thread: Some(thread), stopping, addr }
    }
}

/// A server running on a background thread.
pub struct Running {
    thread: Option<JoinHandle<()>>,
    stopping: Arc<AtomicBool>,
    addr: SocketAddr,
}

impl Running {
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.stopping.store(true, Ordering::SeqCst);
        // Wake the accept call up.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_secs(1));
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn accept_loop(listener: TcpListener, app: Arc<App>, max: usize, limits: Limits, log: bool, stopping: Arc<AtomicBool>) {
    let active = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        if stopping.load(Ordering::SeqCst) {
            return;
        }
        let Ok(stream) = stream else { continue };
        if active.load(Ordering::SeqCst) >= max {
            // Answer without a thread, and close.
            let _ = stream.set_write_timeout(Some(Duration::from_secs(2)));
            let res = Response::json_error(503, "too many connections, try again").with_header("Retry-After", "1");
            let _ = write_response(&stream, res, false, true);
            continue;
        }
        active.fetch_add(1, Ordering::SeqCst);
        let (app, limits, active) = (app.clone(), limits.clone(), active.clone());
        let spawned = std::thread::Builder::new().name("pharos-conn".into()).spawn(move || {
            let _guard = Decrement(active);
            serve_connection(stream, &app, &limits, log);
        });
        if spawned.is_err() {
            eprintln!("pharos-server: cannot start a connection thread");
        }
    }
}

struct Decrement(Arc<AtomicUsize>);
impl Drop for Decrement {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Why a request head could not be read.
enum HeadError {
    /// Clean end of the connection before any byte of a new request.
    Closed,
    /// Timed out or broken mid-way: nothing sensible to answer.
    Io,
    /// 4xx/5xx to answer, then close.
    Answer(u16, String),
}

struct Head {
    method: Method,
    target: String,
    http10: bool,
    headers: Vec<(String, String)>,
}

impl Head {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

fn serve_connection(stream: TcpStream, app: &App, limits: &Limits, log: bool) {
    let _ = stream.set_nodelay(true);
    let peer = stream.peer_addr().ok();
    let Ok(read_half) = stream.try_clone() else { return };
    let mut reader = BufReader::with_capacity(16 * 1024, read_half);
    loop {
        let _ = stream.set_read_timeout(Some(limits.idle_timeout));
        let _ = stream.set_write_timeout(Some(limits.io_timeout));
        let head = read_head(&mut reader, &stream, limits);
        let head = match head {
            Ok(h) => h,
            Err(HeadError::Closed) | Err(HeadError::Io) => return,
            Err(HeadError::Answer(status, msg)) => {
                let _ = write_response(&stream, Response::json_error(status, &msg), false, true);
                linger_close(&stream, &mut reader);
                return;
            }
        };
        let started = Instant::now();
        let _ = stream.set_read_timeout(Some(limits.io_timeout));

        // Framing of the body (RFC 9112 section 6).
        let te = head.header("Transfer-Encoding").map(|v| v.trim().to_ascii_lowercase());
        let cl = head.header("Content-Length");
        let framing = match (te.as_deref(), cl) {
            (Some(_), Some(_)) => Err((400, "both Transfer-Encoding and Content-Length".to_string())),
            (Some("chunked"), None) => Ok(Framing::Chunked(ChunkState::Size)),
            (Some(other), None) => Err((501, format!("unsupported Transfer-Encoding {other:?} (only chunked)"))),
            (None, Some(n)) => match n.trim().parse::<u64>() {
                Ok(n) => Ok(Framing::Length(n)),
                Err(_) => Err((400, format!("invalid Content-Length {n:?}"))),
            },
            (None, None) => Ok(Framing::Length(0)),
        };
        let framing = match framing {
            Ok(f) => f,
            Err((status, msg)) => {
                let _ = write_response(&stream, Response::json_error(status, &msg), false, true);
                linger_close(&stream, &mut reader);
                return;
            }
        };
        let expect_continue = match head.header("Expect").map(|v| v.trim().to_ascii_lowercase()) {
            None => false,
            Some(v) if v == "100-continue" => !head.http10,
            Some(v) => {
                let res = Response::json_error(417, &format!("unsupported Expect {v:?}"));
                let _ = write_response(&stream, res, false, true);
                linger_close(&stream, &mut reader);
                return;
            }
        };
        let content_length = match framing {
            Framing::Length(n) => Some(n),
            _ => None,
        };
        let connection = head.header("Connection").map(|v| v.to_ascii_lowercase()).unwrap_or_default();
        let mut close = connection.contains("close") || (head.http10 && !connection.contains("keep-alive"));

        let (path, query) = match head.target.split_once('?') {
            Some((p, q)) => (p.to_string(), q.to_string()),
            None => (head.target.clone(), String::new()),
        };
        let mut body = BodyReader { reader: &mut reader, writer: &stream, framing, continue_pending: expect_continue, failed: false };
        let res = {
            let mut req = Request {
                method: head.method,
                path: path.clone(),
                query,
                headers: head.headers,
                content_length,
                body: Box::new(&mut body),
            };
            app.handle(&mut req)
        };
        // A body the handler left unread (or could not read) would have to be drained to
        // find the next request: close instead.
        let complete = body.is_complete();
        if !complete || body.failed {
            close = true;
        }
        let status = res.status;
        let is_head = head.method == Method::Head;
        let ok = write_response(&stream, res, is_head, close).is_ok();
        if log {
            let who = peer.map(|p| p.ip().to_string()).unwrap_or_default();
            // Never the query string or any header: an edit key must not reach a log.
            println!("{who} {:?} {path} {status} {} ms", head.method, started.elapsed().as_millis());
        }
        if !ok {
            return;
        }
        if close {
            if !complete {
                linger_close(&stream, &mut reader);
            }
            return;
        }
    }
}

/// After an answer sent with `Connection: close` while the client may still be sending:
/// stop writing, then read and discard for a short while so that the client sees the answer
/// instead of a connection reset, then close.
fn linger_close(stream: &TcpStream, reader: &mut BufReader<TcpStream>) {
    let _ = stream.shutdown(Shutdown::Write);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(200)));
    let deadline = Instant::now() + Duration::from_secs(2);
    let mut sink = [0u8; 16 * 1024];
    let mut total = 0usize;
    while Instant::now() < deadline && total < 64 * 1024 * 1024 {
        match reader.read(&mut sink) {
            Ok(0) | Err(_) => break,
            Ok(n) => total += n,
        }
    }
}

/// Reads one line ending in LF (CR LF or bare LF), without the line ending, refusing more
/// than `max` bytes. `Ok(None)`: end of stream before any byte.
fn read_line(reader: &mut BufReader<TcpStream>, max: usize) -> Result<Option<Vec<u8>>, LineError> {
    let mut line = Vec::new();
    loop {
        let buf = match reader.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(LineError::Io(e)),
        };
        if buf.is_empty() {
            return if line.is_empty() { Ok(None) } else { Err(LineError::Io(io::ErrorKind::UnexpectedEof.into())) };
        }
        if let Some(i) = buf.iter().position(|&b| b == b'\n') {
            if line.len() + i > max {
                return Err(LineError::TooLong);
            }
            line.extend_from_slice(&buf[..i]);
            reader.consume(i + 1);
            if line.last() == Some(&b'\r') {
                line.pop();
            }
            return Ok(Some(line));
        }
        let n = buf.len();
        if line.len() + n > max {
            return Err(LineError::TooLong);
        }
        line.extend_from_slice(buf);
        reader.consume(n);
    }
}

enum LineError {
    TooLong,
    Io(io::Error),
}

fn is_token(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b"!#$%&'*+-.^_`|~".contains(&b))
}

fn read_head(reader: &mut BufReader<TcpStream>, stream: &TcpStream, limits: &Limits) -> Result<Head, HeadError> {
    // Tolerate empty lines before a request (RFC 9112 section 2.2).
    let line = loop {
        match read_line(reader, limits.request_line) {
            Ok(None) => return Err(HeadError::Closed),
            Ok(Some(l)) if l.is_empty() => continue,
            Ok(Some(l)) => break l,
            Err(LineError::TooLong) => return Err(HeadError::Answer(414, format!("request line longer than {} bytes", limits.request_line))),
            Err(LineError::Io(_)) => return Err(HeadError::Io),
        }
    };
    // The first line arrived: the rest of the head must follow before a deadline.
    let deadline = Instant::now() + limits.head_timeout;
    let bad = |m: &str| HeadError::Answer(400, m.to_string());
    let line = String::from_utf8(line).map_err(|_| bad("request line is not UTF-8"))?;
    let mut parts = line.split(' ');
    let (Some(method), Some(target), Some(version), None) = (parts.next(), parts.next(), parts.next(), parts.next()) else {
        return Err(bad("malformed request line (want: METHOD /path HTTP/1.1)"));
    };
    if !is_token(method) {
        return Err(bad("malformed method"));
    }
    let http10 = match version {
        "HTTP/1.1" => false,
        "HTTP/1.0" => true,
        v if v.starts_with("HTTP/") => return Err(HeadError::Answer(505, format!("{v} is not supported (HTTP/1.1 only)"))),
        _ => return Err(bad("malformed HTTP version")),
    };
    if !target.starts_with('/') {
        return Err(bad("the request target must be a path starting with /"));
    }
    if target.bytes().any(|b| b <= b' ' || b == 0x7f) {
        return Err(bad("control characters in the request target"));
    }
    let mut headers = Vec::new();
    let mut total = 0usize;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(HeadError::Answer(408, "the request headers took too long".into()));
        }
        let _ = stream.set_read_timeout(Some(left));
        let remaining = limits.headers_total.saturating_sub(total);
        let l = match read_line(reader, remaining) {
            Ok(Some(l)) => l,
            Err(LineError::Io(e)) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {
                return Err(HeadError::Answer(408, "the request headers took too long".into()))
            }
            Ok(None) | Err(LineError::Io(_)) => return Err(HeadError::Io),
            Err(LineError::TooLong) => {
                return Err(HeadError::Answer(431, format!("request headers larger than {} bytes", limits.headers_total)))
            }
        };
        total += l.len() + 2;
        if l.is_empty() {
            break;
        }
        if headers.len() >= limits.headers_count {
            return Err(HeadError::Answer(431, format!("more than {} request headers", limits.headers_count)));
        }
        if l[0] == b' ' || l[0] == b'\t' {
            return Err(bad("folded header lines are not accepted"));
        }
        let l = String::from_utf8(l).map_err(|_| bad("a header is not UTF-8"))?;
        let Some((name, value)) = l.split_once(':') else { return Err(bad("a header line has no colon")) };
        if !is_token(name) {
            return Err(bad("malformed header name"));
        }
        let value = value.trim_matches([' ', '\t']);
        if value.bytes().any(|b| (b < b' ' && b != b'\t') || b == 0x7f) {
            return Err(bad("control characters in a header value"));
        }
        headers.push((name.to_string(), value.to_string()));
    }
    Ok(Head { method: Method::parse(method), target: target.to_string(), http10, headers })
}

enum ChunkState {
    /// Expecting a chunk-size line.
    Size,
    /// Inside a chunk: bytes left.
    Data(u64),
    /// After the last chunk and its trailers.
    Done,
}

enum Framing {
    /// Bytes left.
    Length(u64),
    Chunked(ChunkState),
}

/// The request body as the handler reads it.
struct BodyReader<'a> {
    reader: &'a mut BufReader<TcpStream>,
    writer: &'a TcpStream,
    framing: Framing,
    continue_pending: bool,
    failed: bool,
}

impl BodyReader<'_> {
    fn is_complete(&self) -> bool {
        matches!(self.framing, Framing::Length(0) | Framing::Chunked(ChunkState::Done))
    }

    fn fail(&mut self, msg: &str) -> io::Error {
        self.failed = true;
        io::Error::new(io::ErrorKind::InvalidData, msg.to_string())
    }

    /// Reads at most `left` bytes of the body into `buf`; at least one, else `early` (the
    /// connection ended before the framing said it would).
    fn read_some(&mut self, buf: &mut [u8], left: u64, early: &str) -> io::Result<usize> {
        let want = (buf.len() as u64).min(left) as usize;
        match self.reader.read(&mut buf[..want]) {
            Ok(0) => Err(self.fail(early)),
            Ok(n) => Ok(n),
            Err(e) => {
                self.failed = true;
                Err(e)
            }
        }
    }

    fn read_chunk_line(&mut self) -> io::Result<Vec<u8>> {
        match read_line(self.reader, 4096) {
            Ok(Some(l)) => Ok(l),
            Ok(None) => Err(self.fail("the body ended early")),
            Err(LineError::TooLong) => Err(self.fail("chunk header too long")),
            Err(LineError::Io(e)) => {
                self.failed = true;
                Err(e)
            }
        }
    }
}

impl Read for BodyReader<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() || self.is_complete() {
            return Ok(0);
        }
        if self.continue_pending {
            self.continue_pending = false;
            let mut w = self.writer;
            w.write_all(b"HTTP/1.1 100 Continue\r\n\r\n")?;
        }
        loop {
            match self.framing {
                Framing::Length(left) => {
                    let n = self.read_some(buf, left, "the body is shorter than its Content-Length")?;
                    self.framing = Framing::Length(left - n as u64);
                    return Ok(n);
                }
                Framing::Chunked(ChunkState::Size) => {
                    let line = self.read_chunk_line()?;
                    let line = String::from_utf8_lossy(&line);
                    let size = line.split(';').next().unwrap_or("").trim();
                    let size = u64::from_str_radix(size, 16).map_err(|_| self.fail("malformed chunk size"))?;
                    if size == 0 {
                        // Trailers, up to the empty line.
                        loop {
                            if self.read_chunk_line()?.is_empty() {
                                break;
                            }
                        }
                        self.framing = Framing::Chunked(ChunkState::Done);
                        return Ok(0);
                    }
                    self.framing = Framing::Chunked(ChunkState::Data(size));
                }
                Framing::Chunked(ChunkState::Data(left)) => {
                    let n = self.read_some(buf, left, "the body ended inside a chunk")?;
                    let left = left - n as u64;
                    if left == 0 {
                        if !self.read_chunk_line()?.is_empty() {
                            return Err(self.fail("a chunk is not followed by CRLF"));
                        }
                        self.framing = Framing::Chunked(ChunkState::Size);
                    } else {
                        self.framing = Framing::Chunked(ChunkState::Data(left));
                    }
                    return Ok(n);
                }
                Framing::Chunked(ChunkState::Done) => return Ok(0),
            }
        }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        100 => "Continue",
        200 => "OK",
        201 => "Created",
        204 => "No Content",
        206 => "Partial Content",
        304 => "Not Modified",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        411 => "Length Required",
        412 => "Precondition Failed",
        413 => "Content Too Large",
        414 => "URI Too Long",
        415 => "Unsupported Media Type",
        416 => "Range Not Satisfiable",
        417 => "Expectation Failed",
        422 => "Unprocessable Content",
        428 => "Precondition Required",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "",
    }
}

/// Writes status line, headers (with `Content-Length`, except where the status has no body)
/// and, unless `head_only`, the body.
fn write_response(stream: &TcpStream, res: Response, head_only: bool, close: bool) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(64 * 1024, stream);
    let no_body_status = res.status == 204 || res.status == 304 || (100..200).contains(&res.status);
    write!(w, "HTTP/1.1 {} {}\r\n", res.status, reason(res.status))?;
    for (k, v) in &res.headers {
        // Never let a handler's value split the header block.
        if k.eq_ignore_ascii_case("content-length") || k.eq_ignore_ascii_case("connection") || v.contains(['\r', '\n']) {
            continue;
        }
        write!(w, "{k}: {v}\r\n")?;
    }
    if !no_body_status {
        write!(w, "Content-Length: {}\r\n", res.body.len())?;
    }
    w.write_all(if close { b"Connection: close\r\n\r\n" } else { b"Connection: keep-alive\r\n\r\n" })?;
    if !head_only && !no_body_status {
        match res.body {
            Body::Empty => {}
            Body::Bytes(b) => w.write_all(&b)?,
            Body::File { file, len } => {
                let copied = io::copy(&mut file.take(len), &mut w)?;
                if copied != len {
                    return Err(io::Error::other("file shorter than announced"));
                }
            }
            Body::Reader { mut reader, len } => {
                let copied = io::copy(&mut (&mut reader).take(len), &mut w)?;
                if copied != len {
                    return Err(io::Error::other("stream shorter than announced"));
                }
            }
        }
    }
    w.flush()
}
