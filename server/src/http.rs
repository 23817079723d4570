//! The request and response types the router works on, independent of the socket library.
use std::fs::File;
use std::io::Read;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Get,
    Head,
    Post,
    Put,
    Delete,
    Patch,
    Options,
    Other,
}

impl Method {
    pub fn parse(s: &str) -> Method {
        match s.to_ascii_uppercase().as_str() {
            "GET" => Method::Get,
            "HEAD" => Method::Head,
            "POST" => Method::Post,
            "PUT" => Method::Put,
            "DELETE" => Method::Delete,
            "PATCH" => Method::Patch,
            "OPTIONS" => Method::Options,
            _ => Method::Other,
        }
    }
}

/// One request. `path` is the raw (still percent-encoded) path without the query string.
pub struct Request<'a> {
    pub method: Method,
    pub path: String,
    pub query: String,
    /// Header names as sent; look them up with [`Request::header`] (case-insensitive).
    pub headers: Vec<(String, String)>,
    /// Declared body length (`Content-Length`), if any: check it against limits before reading.
    pub content_length: Option<u64>,
    /// The body, read lazily (uploads are streamed, never buffered by the transport).
    pub body: Box<dyn Read + 'a>,
}

impl<'a> Request<'a> {
    /// A request without body (tests, internal use).
    pub fn new(method: Method, target: &str) -> Request<'static> {
        let (path, query) = match target.split_once('?') {
            Some((p, q)) => (p.to_string(), q.to_string()),
            None => (target.to_string(), String::new()),
        };
        Request {
            method,
            path,
            query,
            headers: Vec::new(),
            content_length: None,
            body: Box::new(std::io::empty()),
        }
    }

    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

pub enum Body {
    Empty,
    Bytes(Vec<u8>),
    /// A file streamed from disk; `len` bytes are sent (the Content-Length).
    File { file: File, len: u64 },
    /// A stream (a blob store that is not local files); `len` bytes are sent.
    Reader { reader: Box<dyn Read + Send>, len: u64 },
}

impl Body {
    pub fn len(&self) -> u64 {
        match self {
            Body::Empty => 0,
            Body::Bytes(b) => b.len() as u64,
            Body::File { len, .. } | Body::Reader { len, .. } => *len,
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

pub struct Response {
    pub status: u16,
    /// Extra headers; `Content-Length` is set by the transport from the body.
    pub headers: Vec<(String, String)>,
    pub body: Body,
}

impl Response {
    pub fn new(status: u16, content_type: &str, body: Body) -> Response {
        Response { status, headers: vec![("Content-Type".into(), content_type.into())], body }
    }
    pub fn text(status: u16, message: &str) -> Response {
        Response::new(status, "text/plain; charset=utf-8", Body::Bytes(format!("{message}\n").into_bytes()))
    }
    /// A JSON body, already serialised.
    pub fn json(status: u16, json: String) -> Response {
        Response::new(status, "application/json", Body::Bytes(json.into_bytes()))
    }
    /// `{"error": message}` with the given status.
    pub fn json_error(status: u16, message: &str) -> Response {
        Response::json(status, format!("{{\"error\":{}}}", json_string(message)))
    }
    pub fn with_header(mut self, name: &str, value: &str) -> Response {
        self.set_header(name, value);
        self
    }
    /// Sets a header, replacing any header of the same name.
    pub fn set_header(&mut self, name: &str, value: &str) {
        self.headers.retain(|(k, _)| !k.eq_ignore_ascii_case(name));
        self.headers.push((name.to_string(), value.to_string()));
    }
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

/// A JSON string literal (quotes and escapes) for `s`.
pub fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
