//! A real `pharos serve` process on a temporary data directory, and a raw HTTP/1.1 client
//! (requests reach the server exactly as written: odd paths, huge headers, partial bodies).
#![allow(dead_code)]
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("pharos-serve-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(p.join("dist")).unwrap();
        std::fs::write(p.join("dist/index.html"), "<!doctype html><title>test</title>").unwrap();
        TempDir(p)
    }
    pub fn data(&self) -> PathBuf {
        self.0.join("data")
    }
    pub fn dist(&self) -> PathBuf {
        self.0.join("dist")
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub struct Serve {
    pub child: Child,
    pub addr: SocketAddr,
}

impl Serve {
    /// `pharos serve --port 0 --dist DIR/dist --data DIR/data --quiet [extra]`; waits for the
    /// line that gives the port.
    pub fn start(dir: &TempDir, extra: &[&str]) -> Serve {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pharos"))
            .args(["serve", "--port", "0", "--quiet", "--dist"])
            .arg(dir.dist())
            .arg("--data")
            .arg(dir.data())
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start pharos serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let port: u16 = line
            .split("http://localhost:")
            .nth(1)
            .and_then(|r| r.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no port in {line:?}"));
        Serve { child, addr: SocketAddr::from(([127, 0, 0, 1], port)) }
    }

    /// SIGKILL: no chance to flush or clean anything up.
    pub fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text()))
    }
    /// The `error` message of a JSON error answer.
    pub fn error(&self) -> String {
        assert_eq!(self.header("Content-Type"), Some("application/json"), "{}", self.text());
        self.json()["error"].as_str().unwrap_or_else(|| panic!("no error field: {}", self.text())).to_string()
    }
}

/// Parses one answer from raw bytes (`Connection: close`, so the body runs to the end).
pub fn parse_reply(raw: &[u8]) -> Reply {
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap_or_else(|| panic!("no end of headers in {:?}", String::from_utf8_lossy(raw)));
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    let mut lines = head.split("\r\n");
    let status = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
    let headers = lines.filter_map(|l| l.split_once(':')).map(|(k, v)| (k.trim().to_string(), v.trim().to_string())).collect();
    Reply { status, headers, body: raw[split + 4..].to_vec() }
}

/// Sends `head` (request line and headers, without the blank line) and `body`; reads the whole answer.
pub fn raw(addr: SocketAddr, head: &str, body: &[u8]) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let mut out = head.as_bytes().to_vec();
    out.extend_from_slice(b"\r\n\r\n");
    out.extend_from_slice(body);
    // The server may answer (and stop reading) before the whole body is sent.
    let _ = s.write_all(&out);
    let mut buf = Vec::new();
    let _ = s.read_to_end(&mut buf);
    parse_reply(&buf)
}

pub fn request(addr: SocketAddr, method: &str, target: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
    let mut head = format!("{method} {target} HTTP/1.1\r\nHost: localhost\r\nConnection: close");
    for (k, v) in headers {
        head.push_str(&format!("\r\n{k}: {v}"));
    }
    if !body.is_empty() || matches!(method, "POST" | "PUT") {
        head.push_str(&format!("\r\nContent-Length: {}", body.len()));
    }
    raw(addr, &head, body)
}

pub fn get(addr: SocketAddr, target: &str) -> Reply {
    request(addr, "GET", target, &[], b"")
}

/// A small valid PLY (binary, with normals), different for each `seed`.
pub fn ply(points: usize, seed: u64) -> Vec<u8> {
    let mut positions = Vec::with_capacity(points * 3);
    let mut normals = Vec::with_capacity(points * 3);
    let mut x = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    for _ in 0..points {
        for _ in 0..3 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            positions.push((x % 10_000) as f64 / 1000.0);
        }
        normals.extend_from_slice(&[0.0, 0.0, 1.0]);
    }
    let cloud = pharos_formats::Cloud { dim: 3, positions, normals: Some(normals), colors: None };
    pharos_formats::write_ply(&cloud, &[])
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    pharos_server::ids::hex(&pharos_server::ids::sha256(bytes))
}

/// A valid scene with one fragment per `(hash, points)`, and a marker value in the view.
pub fn scene(fragments: &[(&str, u64)], marker: u64) -> String {
    let frags: Vec<_> = fragments
        .iter()
        .enumerate()
        .map(|(i, (h, n))| serde_json::json!({ "id": format!("f{i}"), "hash": h, "name": format!("f{i}.ply"), "points": n }))
        .collect();
    serde_json::json!({ "formatVersion": 2, "title": "test", "fragments": frags, "view": { "marker": marker, "distance": 3 } })
        .to_string()
}

/// Files below a folder (recursively).
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}
