//! An in-process server on 127.0.0.1 (ephemeral port) with a temporary dist and data folder,
//! and the raw HTTP/1.1 client of [`client`].
#![allow(dead_code)]
mod client;
pub use client::*;
use pharos_server::{Config, Running, Server};
use std::net::SocketAddr;
use std::path::PathBuf;

pub struct Fixture {
    pub dir: PathBuf,
    pub addr: SocketAddr,
    pub server: Option<Running>,
}

impl Fixture {
    /// `configure` adjusts the config (limits, timeouts) before the server binds.
    pub fn start(name: &str, configure: impl FnOnce(&mut Config)) -> Fixture {
        let dir = std::env::temp_dir().join(format!("pharos-srv-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("dist")).unwrap();
        std::fs::write(dir.join("dist/index.html"), "<!doctype html><title>test</title>").unwrap();
        let mut config = Config::new(dir.join("dist"), "127.0.0.1:0".parse().unwrap())
            .with_data(dir.join("data"));
        configure(&mut config);
        let server = Server::bind(&config).unwrap();
        let addr = server.local_addr();
        Fixture { dir, addr, server: Some(server.spawn()) }
    }

    pub fn data(&self) -> PathBuf {
        self.dir.join("data")
    }

    /// Stops the server gracefully (in-flight requests finish) and waits for it.
    pub fn stop(&mut self) {
        self.server.take();
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        self.server.take();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// An ASCII PLY of `n` points on a grid (valid, different for each `seed`).
pub fn ply(n: usize, seed: u64) -> Vec<u8> {
    let mut s = format!(
        "ply\nformat ascii 1.0\ncomment seed {seed}\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    );
    for i in 0..n {
        s.push_str(&format!("{} {} {}\n", i % 97, i / 97, (i * 7 + seed as usize) % 13));
    }
    s.into_bytes()
}
