//! `pharos bench serve`: a load run against `pharos serve` on loopback (a benchmark, not a
//! test). It starts the server (this binary, or `--server BIN`, any build of `pharos` with a
//! `serve` command) on a temporary dist and data folder, seeds fragments and scenes, then runs
//! `--clients` concurrent keep-alive clients for `--seconds` (or until `--requests` answers),
//! each request drawn from a fixed mix: fragment GETs with a byte `Range` (60%), scene GETs
//! (25%), scene PUTs with `If-Match` (15%; a 409 from a concurrent edit is an answer, not an
//! error). `--mix scene-writes` (PUTs only) and `--mix fragment-reads` (ranged GETs only)
//! measure one kind of request. `--storage "--database URL --blobs URL"` starts the servers on
//! other stores; each `--server` × `--storage` × `--mix` is one row, measured one after the
//! other in one run (`scripts/bench-storage.sh` compares the data folder with PostgreSQL + S3).
//! Prints requests/s, p50 / p99 latency and errors (connection failures, 5xx, other
//! unexpected statuses). `--addr` measures a server that is already running instead.
use crate::error::{CliError, CliResult};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// A `pharos` binary whose `serve` is measured (default: this one). Repeat it to measure
    /// several (an old build and this one) in one run, one after the other.
    #[arg(long)]
    pub server: Vec<PathBuf>,
    /// Measure a server already running at this address (host:port) instead of starting one.
    #[arg(long)]
    pub addr: Option<SocketAddr>,
    /// Concurrent clients (one thread and one keep-alive connection each).
    #[arg(long, default_value_t = 500)]
    pub clients: usize,
    /// Length of the run.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Stop after this many answers (whichever comes first).
    #[arg(long)]
    pub requests: Option<u64>,
    /// Fragments seeded (each about 120 KB) and scenes created.
    #[arg(long, default_value_t = 8)]
    pub fragments: usize,
    #[arg(long, default_value_t = 32)]
    pub scenes: usize,
    /// Extra `serve` options that choose the stores, as one string (e.g. "--database
    /// postgres://pharos@db/pharos --blobs s3://bucket/bench"); "" is the data folder's. Repeat
    /// it to compare stores in one run. Default: the data folder's.
    #[arg(long, allow_hyphen_values = true)]
    pub storage: Vec<String>,
    /// The request mix. Repeat it to measure several.
    #[arg(long, value_enum, default_values_t = vec![Mix::Mixed])]
    pub mix: Vec<Mix>,
}

#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Mix {
    /// Fragment GETs with Range 60 %, scene GETs 25 %, scene PUTs 15 %.
    Mixed,
    /// Scene PUTs with If-Match only, each client on a scene of its own.
    SceneWrites,
    /// Fragment GETs with a byte Range only.
    FragmentReads,
}

impl Mix {
    /// Percent thresholds: below the first a fragment read, below the second a scene read,
    /// else a scene write.
    fn thresholds(self) -> (u64, u64) {
        match self {
            Mix::Mixed => (60, 85),
            Mix::SceneWrites => (0, 0),
            Mix::FragmentReads => (100, 100),
        }
    }
    fn name(self) -> &'static str {
        match self {
            Mix::Mixed => "mixed",
            Mix::SceneWrites => "scene writes",
            Mix::FragmentReads => "fragment reads",
        }
    }
}

struct Started {
    child: Child,
    dir: PathBuf,
}

impl Drop for Started {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn start_server(bin: &PathBuf, storage: &str) -> Result<(Started, SocketAddr), CliError> {
    let dir = std::env::temp_dir().join(format!("pharos-bench-serve-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("dist")).map_err(|e| CliError::internal(e.to_string()))?;
    std::fs::write(dir.join("dist/index.html"), "<!doctype html><title>bench</title>")
        .map_err(|e| CliError::internal(e.to_string()))?;
    let mut child = Command::new(bin)
        .args(["serve", "--port", "0", "--quiet", "--dist"])
        .arg(dir.join("dist"))
        .arg("--data")
        .arg(dir.join("data"))
        .args(storage.split_whitespace())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| CliError::input(format!("{}: {e}", bin.display())))?;
    let mut line = String::new();
    let stdout = child.stdout.take().expect("piped");
    BufReader::new(stdout).read_line(&mut line).map_err(|e| CliError::internal(e.to_string()))?;
    let started = Started { child, dir };
    let port: u16 = line
        .split("http://localhost:")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .and_then(|p| p.parse().ok())
        .ok_or_else(|| {
            CliError::internal(format!("no port in the server's first line {line:?}"))
        })?;
    Ok((started, SocketAddr::from(([127, 0, 0, 1], port))))
}

/// A keep-alive HTTP/1.1 connection that reconnects when the server closes it.
struct Client {
    addr: SocketAddr,
    conn: Option<BufReader<TcpStream>>,
}

struct Answer {
    status: u16,
    body: Vec<u8>,
}

impl Client {
    fn new(addr: SocketAddr) -> Client {
        Client { addr, conn: None }
    }

    fn send(
        &mut self,
        method: &str,
        target: &str,
        headers: &[(&str, &str)],
        body: &[u8],
    ) -> std::io::Result<Answer> {
        if self.conn.is_none() {
            let s = TcpStream::connect_timeout(&self.addr, Duration::from_secs(10))?;
            s.set_nodelay(true)?;
            s.set_read_timeout(Some(Duration::from_secs(30)))?;
            self.conn = Some(BufReader::new(s));
        }
        let result = self.exchange(method, target, headers, body);
        if result.as_ref().map_or(true, |(_, close)| *close) {
            self.conn = None;
        }
        result.map(|(a, _)| a)
    }

    fn exchange(
        &mut self,
        method: &str,
        target: &str,
        headers: &[(&str, &str)],
        body: &[u8],
    ) -> std::io::Result<(Answer, bool)> {
        let conn = self.conn.as_mut().expect("connected");
        let mut head = format!(
            "{method} {target} HTTP/1.1\r\nHost: localhost\r\nContent-Length: {}\r\n",
            body.len()
        );
        for (k, v) in headers {
            head.push_str(&format!("{k}: {v}\r\n"));
        }
        head.push_str("\r\n");
        let s = conn.get_mut();
        s.write_all(head.as_bytes())?;
        s.write_all(body)?;
        let mut line = String::new();
        if conn.read_line(&mut line)? == 0 {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        let status: u16 = line
            .split(' ')
            .nth(1)
            .and_then(|s| s.parse().ok())
            .ok_or(std::io::ErrorKind::InvalidData)?;
        let (mut len, mut close) = (0usize, false);
        loop {
            line.clear();
            conn.read_line(&mut line)?;
            let l = line.trim_end();
            if l.is_empty() {
                break;
            }
            if let Some((k, v)) = l.split_once(':') {
                if k.eq_ignore_ascii_case("content-length") {
                    len = v.trim().parse().map_err(|_| std::io::ErrorKind::InvalidData)?;
                } else if k.eq_ignore_ascii_case("connection")
                    && v.trim().eq_ignore_ascii_case("close")
                {
                    close = true;
                }
            }
        }
        let mut body = vec![0u8; if status == 304 || method == "HEAD" { 0 } else { len }];
        conn.read_exact(&mut body)?;
        Ok((Answer { status, body }, close))
    }
}

/// A small xorshift generator: the mix is the same on every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
}

fn fragment(seed: u64) -> Vec<u8> {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let n = 4000;
    let mut s = format!("ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
    for _ in 0..n {
        let (x, y, z) = (rng.below(100_000), rng.below(100_000), rng.below(100_000));
        s.push_str(&format!(
            "{}.{:03} {}.{:03} {}.{:03}\n",
            x / 1000,
            x % 1000,
            y / 1000,
            y % 1000,
            z / 1000,
            z % 1000
        ));
    }
    s.into_bytes()
}

fn scene_doc(hash: &str, points: u64, marker: u64) -> String {
    serde_json::json!({
        "formatVersion": 2, "title": "bench",
        "fragments": [{ "id": "f0", "hash": hash, "name": "f0.ply", "points": points }],
        "view": { "marker": marker, "distance": 3 }
    })
    .to_string()
}

struct Scene {
    id: String,
    key: String,
    fragment: usize,
}

#[derive(Default)]
struct Tally {
    latencies_us: Vec<u64>,
    errors_conn: u64,
    errors_5xx: u64,
    errors_other: u64,
    conflicts: u64,
}

pub fn run(a: Args) -> CliResult {
    let mut rows = Vec::new();
    if let Some(addr) = a.addr {
        for &mix in &a.mix {
            rows.push(measure(&a, mix, &format!("{addr} | - | {}", mix.name()), addr)?);
        }
    } else {
        let mut bins = a.server.clone();
        if bins.is_empty() {
            bins.push(std::env::current_exe().map_err(|e| CliError::internal(e.to_string()))?);
        }
        let storages = if a.storage.is_empty() { vec![String::new()] } else { a.storage.clone() };
        for bin in &bins {
            for storage in &storages {
                let shown = if storage.trim().is_empty() { "data folder" } else { storage.trim() };
                for &mix in &a.mix {
                    let (server, addr) = start_server(bin, storage)?;
                    let name = format!("{} | {shown} | {}", bin.display(), mix.name());
                    rows.push(measure(&a, mix, &name, addr)?);
                    drop(server);
                }
            }
        }
    }
    println!("| server | storage | mix | clients | requests | wall s | requests/s | p50 ms | p99 ms | errors (connection / 5xx / other) | 409 conflicts |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for row in rows {
        println!("{row}");
    }
    Ok(())
}

/// One load run against `addr`; the table row.
fn measure(a: &Args, mix: Mix, name: &str, addr: SocketAddr) -> Result<String, CliError> {
    let (fragment_reads, scene_reads) = mix.thresholds();
    eprintln!("bench serve: {name} on {addr}: seeding, then {} clients", a.clients);
    // Seed.
    let mut seed = Client::new(addr);
    let mut frags: Vec<(String, u64, u64)> = Vec::new(); // hash, points, bytes
    for i in 0..a.fragments.max(1) {
        let bytes = fragment(i as u64 + 1);
        let r = seed
            .send("POST", "/api/fragments", &[], &bytes)
            .map_err(|e| CliError::internal(format!("seeding: {e}")))?;
        let j: serde_json::Value = serde_json::from_slice(&r.body)
            .map_err(|e| CliError::internal(format!("seeding: {e}")))?;
        if r.status != 201 && r.status != 200 {
            return Err(CliError::internal(format!("seeding a fragment: {} {j}", r.status)));
        }
        frags.push((
            j["id"].as_str().unwrap_or_default().to_string(),
            j["points"].as_u64().unwrap_or(0),
            bytes.len() as u64,
        ));
    }
    let mut scenes = Vec::new();
    // Scene writes: a scene per client, so that each write is stored (a shared one would mostly
    // measure 409s).
    let n_scenes = if mix == Mix::SceneWrites { a.scenes.max(a.clients) } else { a.scenes };
    for i in 0..n_scenes.max(1) {
        let f = i % frags.len();
        let r = seed
            .send("POST", "/api/scenes", &[], scene_doc(&frags[f].0, frags[f].1, 0).as_bytes())
            .map_err(|e| CliError::internal(format!("seeding: {e}")))?;
        let j: serde_json::Value = serde_json::from_slice(&r.body)
            .map_err(|e| CliError::internal(format!("seeding: {e}")))?;
        if r.status != 201 {
            return Err(CliError::internal(format!("seeding a scene: {} {j}", r.status)));
        }
        scenes.push(Scene {
            id: j["id"].as_str().unwrap_or_default().into(),
            key: j["editKey"].as_str().unwrap_or_default().into(),
            fragment: f,
        });
    }
    drop(seed);
    let (frags, scenes) = (Arc::new(frags), Arc::new(scenes));
    let stop = Arc::new(AtomicBool::new(false));
    let answered = Arc::new(AtomicU64::new(0));
    let limit = a.requests.unwrap_or(u64::MAX);
    let barrier = Arc::new(Barrier::new(a.clients + 1));
    let mut threads = Vec::new();
    for c in 0..a.clients {
        let (frags, scenes, stop, answered, barrier) =
            (frags.clone(), scenes.clone(), stop.clone(), answered.clone(), barrier.clone());
        let t = std::thread::Builder::new().stack_size(256 * 1024).spawn(move || {
            let mut rng = Rng((c as u64 + 1).wrapping_mul(0x2545_F491_4F6C_DD1D) | 1);
            let mut client = Client::new(addr);
            let mut tally = Tally::default();
            let mut revisions = vec![1u64; scenes.len()];
            barrier.wait();
            while !stop.load(Ordering::Relaxed) {
                let pick = rng.below(100);
                let t0 = Instant::now();
                let result = if pick < fragment_reads {
                    let (hash, _, len) = &frags[rng.below(frags.len() as u64) as usize];
                    let start = rng.below(*len);
                    let end = (start + 1 + rng.below(64 * 1024)).min(len - 1);
                    let range = format!("bytes={start}-{end}");
                    client
                        .send("GET", &format!("/api/fragments/{hash}"), &[("Range", &range)], b"")
                        .map(|r| (r, 206, None))
                } else if pick < scene_reads {
                    let s = rng.below(scenes.len() as u64) as usize;
                    client
                        .send("GET", &format!("/api/scenes/{}", scenes[s].id), &[], b"")
                        .map(|r| (r, 200, Some(s)))
                } else {
                    let s = if mix == Mix::SceneWrites {
                        c % scenes.len()
                    } else {
                        rng.below(scenes.len() as u64) as usize
                    };
                    let (hash, points, _) = &frags[scenes[s].fragment];
                    let doc = scene_doc(hash, *points, rng.next() % 1_000_000);
                    let auth = format!("Bearer {}", scenes[s].key);
                    let m = format!("\"{}\"", revisions[s]);
                    client
                        .send(
                            "PUT",
                            &format!("/api/scenes/{}", scenes[s].id),
                            &[("Authorization", &auth), ("If-Match", &m)],
                            doc.as_bytes(),
                        )
                        .map(|r| (r, 200, Some(s)))
                };
                let us = t0.elapsed().as_micros() as u64;
                match result {
                    Err(_) => tally.errors_conn += 1,
                    Ok((r, want, scene)) => {
                        if let (Some(s), 200 | 409) = (scene, r.status) {
                            if let Ok(j) = serde_json::from_slice::<serde_json::Value>(&r.body) {
                                if let Some(n) = j["revision"].as_u64() {
                                    revisions[s] = n;
                                }
                            }
                        }
                        match r.status {
                            s if s == want => {}
                            409 => tally.conflicts += 1,
                            500..=599 => tally.errors_5xx += 1,
                            _ => tally.errors_other += 1,
                        }
                    }
                }
                tally.latencies_us.push(us);
                if answered.fetch_add(1, Ordering::Relaxed) + 1 >= limit {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            tally
        });
        threads.push(t.map_err(|e| CliError::internal(format!("client thread: {e}")))?);
    }
    barrier.wait();
    let t0 = Instant::now();
    while t0.elapsed().as_secs_f64() < a.seconds && !stop.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(20));
    }
    stop.store(true, Ordering::Relaxed);
    let mut all = Tally::default();
    for t in threads {
        let r = t.join().map_err(|_| CliError::internal("a client thread panicked"))?;
        all.latencies_us.extend(r.latencies_us);
        all.errors_conn += r.errors_conn;
        all.errors_5xx += r.errors_5xx;
        all.errors_other += r.errors_other;
        all.conflicts += r.conflicts;
    }
    let wall = t0.elapsed().as_secs_f64();
    let mut lat = all.latencies_us;
    lat.sort_unstable();
    let pct = |p: f64| {
        lat.get(((lat.len() as f64 * p) as usize).min(lat.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0) as f64
            / 1000.0
    };
    let errors = all.errors_conn + all.errors_5xx + all.errors_other;
    Ok(format!(
        "| {name} | {} | {} | {wall:.1} | {:.0} | {:.2} | {:.2} | {errors} ({} / {} / {}) | {} |",
        a.clients,
        lat.len(),
        lat.len() as f64 / wall,
        pct(0.50),
        pct(0.99),
        all.errors_conn,
        all.errors_5xx,
        all.errors_other,
        all.conflicts
    ))
}
