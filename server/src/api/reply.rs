//! What the API handlers answer with: axum responses built by a few helpers, and the view of
//! a request they read ([`ApiRequest`]: the head, and the body as a blocking stream).
use crate::storage::Blob;
use axum::body::Body;
use axum::http::header::{HeaderName, HeaderValue, CONTENT_LENGTH};
use axum::http::{request::Parts, HeaderMap, Method, StatusCode};
use axum::response::Response;
use std::io::Read;

/// One API request as the (synchronous) handlers see it.
pub struct ApiRequest<'a> {
    pub method: &'a Method,
    /// The raw (still percent-encoded) path.
    pub path: &'a str,
    pub query: &'a str,
    pub headers: &'a HeaderMap,
    /// Declared body length (`Content-Length`), if any: check it against limits before reading.
    pub content_length: Option<u64>,
    /// The body, read on demand (uploads are streamed; `100 Continue` goes out on first read).
    pub body: &'a mut dyn Read,
}

impl<'a> ApiRequest<'a> {
    pub fn new(parts: &'a Parts, body: &'a mut dyn Read) -> ApiRequest<'a> {
        let content_length = parts
            .headers
            .get(CONTENT_LENGTH)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse().ok());
        ApiRequest {
            method: &parts.method,
            path: parts.uri.path(),
            query: parts.uri.query().unwrap_or(""),
            headers: &parts.headers,
            content_length,
            body,
        }
    }

    /// A header as text (`None` when absent or not visible ASCII).
    pub fn header(&self, name: &str) -> Option<&'a str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }
}

pub fn status_code(status: u16) -> StatusCode {
    StatusCode::from_u16(status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR)
}

/// A response with a body and its content type.
pub fn with_body(status: u16, content_type: &str, body: Body) -> Response {
    let mut r = Response::new(body);
    *r.status_mut() = status_code(status);
    r.set_header("Content-Type", content_type);
    r
}

/// A JSON body, already serialised.
pub fn json(status: u16, json: String) -> Response {
    with_body(status, "application/json", Body::from(json))
}

/// `{"error": message}` with the given status.
pub fn json_error(status: u16, message: &str) -> Response {
    json(status, format!("{{\"error\":{}}}", json_string(message)))
}

/// A plain-text body (static hosting's errors).
pub fn text(status: u16, message: &str) -> Response {
    with_body(status, "text/plain; charset=utf-8", Body::from(format!("{message}\n")))
}

/// No body (304), with a content type for the record.
pub fn empty(status: u16, content_type: &str) -> Response {
    with_body(status, content_type, Body::empty())
}

/// Stored bytes, streamed from disk (or from the blob store's reader); `Content-Length` is
/// the blob's length.
pub fn blob(status: u16, content_type: &str, blob: Blob) -> Response {
    let len = blob.len();
    let mut r = with_body(status, content_type, blob_body(blob));
    r.set_header("Content-Length", &len.to_string());
    r
}

/// A blob as a response body: a file is read by tokio's file reader; any other reader is
/// pumped by a blocking task into a small channel.
fn blob_body(blob: Blob) -> Body {
    use futures_util::StreamExt;
    use tokio::io::AsyncReadExt;
    const CHUNK: usize = 64 * 1024;
    match blob {
        Blob::File { file, len } => {
            let file = tokio::fs::File::from_std(file).take(len);
            Body::from_stream(tokio_util::io::ReaderStream::with_capacity(file, CHUNK))
        }
        Blob::Reader { reader, len } => {
            let (tx, rx) = tokio::sync::mpsc::channel::<std::io::Result<bytes::Bytes>>(4);
            tokio::task::spawn_blocking(move || {
                let mut reader = reader.take(len);
                loop {
                    let mut buf = vec![0u8; CHUNK];
                    let item = match reader.read(&mut buf) {
                        Ok(0) => return,
                        Ok(n) => {
                            buf.truncate(n);
                            Ok(bytes::Bytes::from(buf))
                        }
                        Err(e) => Err(e),
                    };
                    let failed = item.is_err();
                    if tx.blocking_send(item).is_err() || failed {
                        return;
                    }
                }
            });
            let stream = futures_util::stream::unfold(rx, |mut rx| async move {
                rx.recv().await.map(|item| (item, rx))
            });
            Body::from_stream(stream.boxed())
        }
    }
}

/// A JSON string literal (quotes and escapes) for `s`.
pub fn json_string(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

/// Header setters on a response (names are case-insensitive; a value that is not a valid
/// header value is dropped, never sent).
pub trait SetHeader: Sized {
    fn set_header(&mut self, name: &str, value: &str);
    fn with_header(mut self, name: &str, value: &str) -> Self {
        self.set_header(name, value);
        self
    }
}

impl SetHeader for Response {
    fn set_header(&mut self, name: &str, value: &str) {
        if let (Ok(n), Ok(v)) =
            (HeaderName::from_bytes(name.as_bytes()), HeaderValue::from_str(value))
        {
            self.headers_mut().insert(n, v);
        }
    }
}
