//! A real `pharos serve` process on a temporary data directory, and a raw HTTP/1.1 client
//! (requests reach the server exactly as written: odd paths, huge headers, partial bodies).
#![allow(dead_code)]
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        let p =
            std::env::temp_dir().join(format!("pharos-serve-test-{}-{name}", std::process::id()));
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

// The raw HTTP/1.1 client (Reply, parse_reply, raw, request, get, files_under, sha256_hex) is
// the server crate's.
#[path = "../../../../server/tests/support/client.rs"]
mod client;
pub use client::*;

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
