//! A real `pharos serve` process on a temporary data directory, and a raw HTTP/1.1 client
//! (requests reach the server exactly as written: odd paths, huge headers, partial bodies).
#![allow(dead_code)]
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Where a test server keeps scenes and fragments.
#[derive(Clone, Debug)]
pub enum Storage {
    /// The data folder's own: SQLite and blob files.
    Local,
    /// A PostgreSQL database and an S3 bucket prefix of this test's own, on the services
    /// that `scripts/services.sh` starts.
    Remote { database: String, bucket: String, prefix: String },
}

static REMOTE_COUNT: AtomicUsize = AtomicUsize::new(0);

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap()
}

impl Storage {
    /// A fresh database (`CREATE DATABASE`) and bucket prefix for the test `name`. Without
    /// the services' environment the test fails, unless `PHAROS_REQUIRE_SERVICES=0` (set by
    /// hand) makes it a loud skip: then `None`.
    pub fn remote(name: &str) -> Option<Storage> {
        let (Ok(admin), Ok(bucket)) =
            (std::env::var("PHAROS_TEST_POSTGRES"), std::env::var("PHAROS_TEST_S3_BUCKET"))
        else {
            if std::env::var("PHAROS_REQUIRE_SERVICES").as_deref() == Ok("0") {
                eprintln!(
                    "SKIPPED {name} on PostgreSQL + S3: PHAROS_REQUIRE_SERVICES=0 and no services"
                );
                return None;
            }
            panic!(
                "{name}: no PostgreSQL / S3 to test against: run the tests through `bash scripts/services.sh cargo test ...` (npm test does), or set PHAROS_REQUIRE_SERVICES=0 to skip them"
            );
        };
        let n = REMOTE_COUNT.fetch_add(1, Ordering::SeqCst);
        let db = format!("pharos_{}_{n}", std::process::id());
        runtime().block_on(async {
            let (client, conn) = tokio_postgres::connect(&admin, tokio_postgres::NoTls)
                .await
                .unwrap_or_else(|e| panic!("PostgreSQL at {admin}: {e}"));
            tokio::spawn(conn);
            // (One statement each: several in one batch run as one transaction, which
            // CREATE DATABASE refuses.)
            for sql in [format!("DROP DATABASE IF EXISTS {db}"), format!("CREATE DATABASE {db}")] {
                client.batch_execute(&sql).await.unwrap();
            }
        });
        let base = admin.rsplit_once('/').expect("a postgres:// URL with a database").0;
        let prefix = format!("{}-{n}-{name}", std::process::id());
        Some(Storage::Remote { database: format!("{base}/{db}"), bucket, prefix })
    }

    /// The `pharos serve` options that select this storage.
    pub fn args(&self) -> Vec<String> {
        match self {
            Storage::Local => Vec::new(),
            Storage::Remote { database, bucket, prefix } => vec![
                "--database".into(),
                database.clone(),
                "--blobs".into(),
                format!("s3://{bucket}/{prefix}"),
            ],
        }
    }
}

/// The bucket, through object_store's AWS client configured from the same `AWS_*` variables.
fn bucket(bucket: &str) -> object_store::aws::AmazonS3 {
    #[allow(deprecated)]
    let _ = rustls::crypto::ring::default_provider().install_default();
    object_store::aws::AmazonS3Builder::from_env().with_bucket_name(bucket).build().unwrap()
}

/// A temporary folder with `dist/` (a stub page) and `data/`, and the storage its servers use.
pub struct TempDir {
    pub path: PathBuf,
    pub storage: Storage,
}

impl TempDir {
    /// SQLite and blob files in `data/`.
    pub fn new(name: &str) -> TempDir {
        TempDir::with_storage(name, Storage::Local)
    }

    /// PostgreSQL and S3 of its own ([`Storage::remote`]).
    pub fn remote(name: &str) -> Option<TempDir> {
        Some(TempDir::with_storage(&format!("remote-{name}"), Storage::remote(name)?))
    }

    pub fn with_storage(name: &str, storage: Storage) -> TempDir {
        let p =
            std::env::temp_dir().join(format!("pharos-serve-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(p.join("dist")).unwrap();
        std::fs::write(p.join("dist/index.html"), "<!doctype html><title>test</title>").unwrap();
        TempDir { path: p, storage }
    }

    pub fn data(&self) -> PathBuf {
        self.path.join("data")
    }
    pub fn dist(&self) -> PathBuf {
        self.path.join("dist")
    }

    /// Every stored fragment blob, as (the name it is stored under, its bytes), sorted.
    pub fn stored_blobs(&self) -> Vec<(String, Vec<u8>)> {
        self.objects("blobs")
    }

    /// The names of the stored analysis results, sorted.
    pub fn analysis_objects(&self) -> Vec<String> {
        self.objects("analysis").into_iter().map(|(name, _)| name).collect()
    }

    fn objects(&self, folder: &str) -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = match &self.storage {
            Storage::Local => files_under(&self.data().join(folder))
                .into_iter()
                .map(|p| {
                    let name = p.file_name().unwrap().to_string_lossy().into_owned();
                    (name, std::fs::read(&p).unwrap())
                })
                .collect(),
            Storage::Remote { bucket: b, prefix, .. } => runtime().block_on(async {
                use futures_util::TryStreamExt;
                use object_store::{ObjectStore, ObjectStoreExt};
                let store = bucket(b);
                let under = object_store::path::Path::from(format!("{prefix}/{folder}"));
                let metas: Vec<_> = store.list(Some(&under)).try_collect().await.unwrap();
                let mut out = Vec::new();
                for m in metas {
                    let bytes = store.get(&m.location).await.unwrap().bytes().await.unwrap();
                    out.push((m.location.filename().unwrap().to_string(), bytes.to_vec()));
                }
                out
            }),
        };
        out.sort();
        out
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

pub struct Serve {
    pub child: Child,
    pub addr: SocketAddr,
}

impl Serve {
    /// `pharos serve --port 0 --dist DIR/dist --data DIR/data --quiet [storage] [extra]`;
    /// waits for the line that gives the port.
    pub fn start(dir: &TempDir, extra: &[&str]) -> Serve {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pharos"))
            .args(["serve", "--port", "0", "--quiet", "--dist"])
            .arg(dir.dist())
            .arg("--data")
            .arg(dir.data())
            .args(dir.storage.args())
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

/// One request that may fail because the server is gone: `None` then (also when the answer
/// is cut short: a connection cut mid-answer is not an acknowledgement).
pub fn try_request(
    addr: SocketAddr,
    method: &str,
    target: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> Option<Reply> {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect_timeout(&addr, Duration::from_secs(2)).ok()?;
    s.set_read_timeout(Some(Duration::from_secs(30))).ok()?;
    let mut head = format!(
        "{method} {target} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\nContent-Length: {}",
        body.len()
    );
    for (k, v) in headers {
        head.push_str(&format!("\r\n{k}: {v}"));
    }
    head.push_str("\r\n\r\n");
    s.write_all(head.as_bytes()).ok()?;
    s.write_all(body).ok()?;
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).ok()?;
    let split = buf.windows(4).position(|w| w == b"\r\n\r\n")?;
    let r = parse_reply(&buf);
    let len: usize = r.header("Content-Length")?.parse().ok()?;
    (buf.len() - split - 4 == len).then_some(r)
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
    let cloud = pharos_formats::Cloud {
        dim: 3,
        positions,
        normals: Some(normals),
        colors: None,
        triangles: None,
    };
    pharos_formats::write_ply(&cloud, &[])
}

/// The revision numbers of a `GET /api/scenes/{id}/revisions` answer, in its order.
pub fn listed_revisions(j: &serde_json::Value) -> Vec<u64> {
    j["revisions"].as_array().unwrap().iter().map(|r| r["revision"].as_u64().unwrap()).collect()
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
