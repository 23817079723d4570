//! Several `pharos serve` processes on one PostgreSQL and one S3 bucket (the real services of
//! `scripts/services.sh`) behave as one server:
//! - 200 concurrent scene updates from 20 clients alternating between two servers: every
//!   acknowledged revision is stored as sent, revisions are dense (1..N) and each was
//!   acknowledged to exactly one client, every refusal is a 409, nothing is lost;
//! - a fragment and its analysis made through one server are read (whole, with Range, from
//!   the cache) through the other;
//! - `kill -9` of one server during streams of uploads (one above the multipart threshold) and
//!   scene writes: every acknowledged write is readable through the other, and every object in
//!   the bucket hashes to its name (no partial object is visible);
//! - bad storage options fail the start, quickly, with a message naming the option.
mod serve_support;
use serde_json::Value;
use serve_support::*;
use std::collections::BTreeMap;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Two data folders (each server stages its uploads in its own) on one remote storage.
fn two_dirs(name: &str) -> Option<(TempDir, TempDir)> {
    let a = TempDir::remote(name)?;
    let b = TempDir::with_storage(&format!("remote-{name}-b"), a.storage.clone());
    Some((a, b))
}

fn normal(doc: &str) -> Value {
    serde_json::from_str(&pharos_scene::normalize(doc).unwrap()).unwrap()
}

/// Uploads `bytes` and creates a scene of it through `s`: (scene id, edit key).
fn fragment_and_scene(s: &Serve, bytes: &[u8], points: u64) -> (String, String) {
    let r = request(s.addr, "POST", "/api/fragments", &[], bytes);
    assert_eq!(r.status, 201, "{}", r.text());
    let hash = sha256_hex(bytes);
    let r = request(s.addr, "POST", "/api/scenes", &[], scene(&[(&hash, points)], 0).as_bytes());
    assert_eq!(r.status, 201, "{}", r.text());
    let j = r.json();
    (j["id"].as_str().unwrap().to_string(), j["editKey"].as_str().unwrap().to_string())
}

#[test]
fn two_servers_one_storage_lose_and_overwrite_nothing() {
    let Some((da, db)) = two_dirs("cluster") else { return };
    let a = Serve::start(&da, &[]);
    let b = Serve::start(&db, &[]);
    let servers = [a.addr, b.addr];

    let status = get(b.addr, "/api/status").json();
    assert_eq!(status["storage"]["scenes"], "postgresql", "{status}");
    assert_eq!(status["storage"]["blobs"], "s3", "{status}");

    // A fragment uploaded through A, read through B: whole, ranged, conditional, HEAD.
    let bytes = ply(3000, 11);
    let hash = sha256_hex(&bytes);
    let (id, key) = fragment_and_scene(&a, &bytes, 3000);
    let target = format!("/api/fragments/{hash}");
    let r = get(b.addr, &target);
    assert_eq!(r.status, 200);
    assert!(r.body == bytes, "the fragment read through B differs");
    let r = request(b.addr, "GET", &target, &[("Range", "bytes=1000-1999")], b"");
    assert_eq!(r.status, 206);
    assert!(r.body == bytes[1000..2000]);
    let want = format!("bytes 1000-1999/{}", bytes.len());
    assert_eq!(r.header("Content-Range"), Some(want.as_str()));
    let r = request(b.addr, "GET", &target, &[("Range", "bytes=-100")], b"");
    assert!(r.status == 206 && r.body == bytes[bytes.len() - 100..]);
    let r = request(b.addr, "HEAD", &target, &[], b"");
    assert_eq!(r.header("Content-Length"), Some(bytes.len().to_string().as_str()));
    // Uploaded again through B: already there, nothing new stored.
    let r = request(b.addr, "POST", "/api/fragments", &[], &bytes);
    assert_eq!((r.status, &r.json()["stored"]), (200, &Value::Bool(false)));
    assert_eq!(da.stored_blobs().len(), 1);

    // The analysis computed through A is B's cache hit: the same bytes, nothing recomputed.
    let analysis = format!("{target}/analysis?scales=0.5,1");
    let first = get(a.addr, &analysis);
    assert_eq!(first.status, 200, "{}", first.text());
    assert_eq!(da.analysis_objects().len(), 1);
    let second = get(b.addr, &analysis);
    assert_eq!(second.status, 200);
    assert!(second.body == first.body);
    assert_eq!(second.header("ETag"), first.header("ETag"));
    assert_eq!(da.analysis_objects().len(), 1, "B recomputed what A had stored");

    // 20 clients, 10 updates each, alternating servers; each bases its write on the last
    // revision it saw (its own, or the one a 409 told it).
    let acked: Arc<Mutex<BTreeMap<u64, Value>>> = Arc::default();
    let refused = Arc::new(Mutex::new(0u64));
    let threads: Vec<_> = (0..20u64)
        .map(|client| {
            let (acked, refused, id, key, hash) =
                (acked.clone(), refused.clone(), id.clone(), key.clone(), hash.clone());
            std::thread::spawn(move || {
                let auth = format!("Bearer {key}");
                let mut base = 1u64;
                for k in 0..10u64 {
                    let addr = servers[((client + k) % 2) as usize];
                    let doc = scene(&[(&hash, 3000)], client * 1000 + k + 1);
                    let m = base.to_string();
                    let r = request(
                        addr,
                        "PUT",
                        &format!("/api/scenes/{id}"),
                        &[("Authorization", &auth), ("If-Match", &m)],
                        doc.as_bytes(),
                    );
                    match r.status {
                        200 => {
                            let rev = r.json()["revision"].as_u64().unwrap();
                            assert_eq!(rev, base + 1, "a write on {base} made revision {rev}");
                            let prev = acked.lock().unwrap().insert(rev, normal(&doc));
                            assert!(prev.is_none(), "revision {rev} acknowledged twice");
                            base = rev;
                        }
                        409 => {
                            *refused.lock().unwrap() += 1;
                            let now = r.json()["revision"].as_u64().unwrap();
                            assert!(now > base, "409 on {base} while the head is {now}");
                            base = now;
                        }
                        s => panic!("client {client}: unexpected {s}: {}", r.text()),
                    }
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("a client failed");
    }
    let acked = acked.lock().unwrap();
    let refused = *refused.lock().unwrap();
    assert_eq!(acked.len() as u64 + refused, 200, "every write was answered 200 or 409");
    assert!(acked.len() >= 10, "only {} of 200 writes got through", acked.len());
    let n = acked.len() as u64 + 1;
    assert_eq!(acked.keys().copied().collect::<Vec<_>>(), (2..=n).collect::<Vec<_>>());
    for addr in servers {
        let j = get(addr, &format!("/api/scenes/{id}/revisions")).json();
        assert_eq!(j["head"], n);
        assert_eq!(listed_revisions(&j), (1..=n).collect::<Vec<_>>(), "revisions are dense");
    }
    for (rev, doc) in acked.iter() {
        let r = get(servers[(*rev % 2) as usize], &format!("/api/scenes/{id}/revisions/{rev}"));
        assert_eq!(&r.json()["scene"], doc, "revision {rev} is not what was acknowledged");
    }
    println!(
        "cluster: 200 writes from 20 clients on 2 servers: {} stored, {refused} refused with 409",
        acked.len()
    );
}

#[test]
fn kill_9_of_one_server_loses_no_acknowledged_write() {
    let Some((da, db)) = two_dirs("cluster-crash") else { return };
    let victim = Serve::start(&da, &[]);
    let survivor = Serve::start(&db, &[]);
    let base_fragment = ply(30, 21);
    let hash = sha256_hex(&base_fragment);
    let (id, key) = fragment_and_scene(&survivor, &base_fragment, 30);

    let revisions: Arc<Mutex<BTreeMap<u64, Value>>> = Arc::default();
    let blobs: Arc<Mutex<BTreeMap<String, Vec<u8>>>> = Arc::default();
    let stop = Arc::new(AtomicBool::new(false));
    let mut threads = Vec::new();
    // Scene writers: one on each server, on the same scene.
    for (writer, addr) in [victim.addr, survivor.addr].into_iter().enumerate() {
        let (revisions, stop, id, key, hash) =
            (revisions.clone(), stop.clone(), id.clone(), key.clone(), hash.clone());
        threads.push(std::thread::spawn(move || {
            let auth = format!("Bearer {key}");
            let mut base = 1u64;
            let mut k = 0u64;
            while !stop.load(Ordering::SeqCst) {
                k += 1;
                let doc = scene(&[(&hash, 30)], writer as u64 * 1_000_000 + k);
                let m = base.to_string();
                let headers = [("Authorization", auth.as_str()), ("If-Match", m.as_str())];
                let target = format!("/api/scenes/{id}");
                let Some(r) = try_request(addr, "PUT", &target, &headers, doc.as_bytes()) else {
                    return; // the server is gone
                };
                match r.status {
                    200 => {
                        base = r.json()["revision"].as_u64().unwrap();
                        let prev = revisions.lock().unwrap().insert(base, normal(&doc));
                        assert!(prev.is_none(), "revision {base} acknowledged twice");
                    }
                    409 => base = r.json()["revision"].as_u64().unwrap(),
                    s => panic!("unexpected {s}: {}", r.text()),
                }
            }
        }));
    }
    // Uploads to the victim: small ones, and one stream of fragments above the multipart
    // threshold (16 MiB) so the kill can land inside a multipart upload.
    for (uploader, points) in [(0u64, 300usize), (1, 400_000)] {
        let (blobs, stop, addr) = (blobs.clone(), stop.clone(), victim.addr);
        threads.push(std::thread::spawn(move || {
            let mut k = 0u64;
            while !stop.load(Ordering::SeqCst) {
                k += 1;
                let bytes = ply(points + k as usize, 1000 * (uploader + 1) + k);
                let Some(r) = try_request(addr, "POST", "/api/fragments", &[], &bytes) else {
                    return;
                };
                assert!(r.status == 201 || r.status == 200, "{}", r.text());
                blobs.lock().unwrap().insert(r.json()["id"].as_str().unwrap().to_string(), bytes);
            }
        }));
    }
    // Kill once writes have been acknowledged through the victim, a multipart one among them
    // (the next is then likely in flight), or after 30 s at most.
    let large = |b: &BTreeMap<String, Vec<u8>>| b.values().filter(|v| v.len() > 16 << 20).count();
    let t0 = Instant::now();
    while ({
        let b = blobs.lock().unwrap();
        b.len() < 3 || large(&b) < 1
    } || revisions.lock().unwrap().len() < 10)
        && t0.elapsed() < Duration::from_secs(30)
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    victim.kill();
    // The survivor's writer goes on a little after the kill, then everyone stops.
    let after = revisions.lock().unwrap().len();
    let t1 = Instant::now();
    while revisions.lock().unwrap().len() < after + 5 && t1.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(10));
    }
    stop.store(true, Ordering::SeqCst);
    for t in threads {
        t.join().expect("a client thread failed");
    }

    let revisions = revisions.lock().unwrap();
    let blobs = blobs.lock().unwrap();
    assert!(
        blobs.len() >= 3 && large(&blobs) >= 1 && revisions.len() >= 10,
        "too little was acknowledged to test"
    );
    let s = survivor.addr;
    let head = get(s, &format!("/api/scenes/{id}")).json()["revision"].as_u64().unwrap();
    // (A write the victim committed but could not acknowledge may lie above the last one.)
    let last = *revisions.keys().next_back().unwrap();
    assert!(head >= last, "the head {head} is below the acknowledged {last}");
    for (rev, doc) in revisions.iter() {
        let r = get(s, &format!("/api/scenes/{id}/revisions/{rev}"));
        assert_eq!(r.status, 200, "acknowledged revision {rev} is missing");
        assert_eq!(&r.json()["scene"], doc, "revision {rev} differs from what was acknowledged");
    }
    let listed =
        listed_revisions(&get(s, &format!("/api/scenes/{id}/revisions")).json()).len() as u64;
    assert_eq!(listed, head, "revisions 1..=head are all listed");
    for (h, bytes) in blobs.iter() {
        let r = get(s, &format!("/api/fragments/{h}"));
        assert_eq!(r.status, 200, "acknowledged fragment {h} is missing");
        assert!(&r.body == bytes, "fragment {h} differs");
    }
    // What the bucket holds is whole: every blob hashes to its name.
    let stored = da.stored_blobs();
    for (name, bytes) in &stored {
        assert_eq!(&sha256_hex(bytes), name, "a partial or corrupt object is visible");
    }
    assert!(stored.len() > blobs.len(), "the acknowledged fragments and the scene's are listed");
    println!(
        "cluster crash: {} revisions and {} fragments acknowledged, all read back through the other server; {} objects in the bucket, all whole",
        revisions.len(),
        blobs.len(),
        stored.len()
    );
}

/// `pharos serve` with storage options that cannot work: (exit status, stderr, seconds).
fn failed_start(args: &[&str], env: &[(&str, &str)]) -> (String, f64) {
    let dir = TempDir::new("bad-storage");
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_pharos"))
        .args(["serve", "--port", "0", "--quiet", "--dist"])
        .arg(dir.dist())
        .arg("--data")
        .arg(dir.data())
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let took = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} started: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?} printed a serving line");
    (stderr, took)
}

#[test]
fn bad_storage_urls_fail_the_start_with_the_reason() {
    for (args, says) in [
        (&["--database", "mysql://root@db/pharos"][..], "expected postgres://"),
        (&["--database", "postgres://u@h:notaport/db"][..], "--database"),
        (&["--blobs", "https://bucket/x"][..], "expected s3://BUCKET/PREFIX"),
        (&["--blobs", "s3:///prefix"][..], "no bucket"),
    ] {
        let (stderr, took) = failed_start(args, &[]);
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(stderr.contains(args[0]), "{args:?} does not name the option: {stderr}");
        assert!(took < 10.0, "{args:?} took {took:.1} s");
    }
    // Nothing listens on port 1 of loopback: refused at once.
    let (stderr, took) = failed_start(&["--database", "postgres://pharos@127.0.0.1:1/pharos"], &[]);
    assert!(stderr.contains("--database") && stderr.contains("127.0.0.1"), "{stderr}");
    assert!(took < 20.0, "an unreachable database took {took:.1} s to report");
}

#[test]
fn unreachable_or_missing_object_stores_fail_the_start() {
    let Some(dir) = TempDir::remote("bad-s3") else { return };
    let Storage::Remote { database, bucket, .. } = &dir.storage else { unreachable!() };
    let (stderr, took) = failed_start(&["--blobs", "s3://pharos-no-such-bucket/x"], &[]);
    assert!(stderr.contains("--blobs") && stderr.contains("pharos-no-such-bucket"), "{stderr}");
    assert!(took < 20.0, "a missing bucket took {took:.1} s to report");
    let blobs = format!("s3://{bucket}/x");
    let (stderr, took) = failed_start(
        &["--database", database, "--blobs", &blobs],
        &[("AWS_ENDPOINT_URL", "http://127.0.0.1:1")],
    );
    assert!(stderr.contains("--blobs"), "{stderr}");
    assert!(took < 30.0, "an unreachable object store took {took:.1} s to report");
    let (stderr, _) = failed_start(&["--blobs", &blobs], &[("AWS_SECRET_ACCESS_KEY", "wrong")]);
    assert!(stderr.contains("--blobs"), "wrong credentials: {stderr}");
}

/// A statement on the test's own database, through a client of the test's own.
fn sql(database: &str, statement: &str) -> Vec<tokio_postgres::Row> {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let (client, conn) =
            tokio_postgres::connect(database, tokio_postgres::NoTls).await.unwrap();
        tokio::spawn(conn);
        client.query(statement, &[]).await.unwrap()
    })
}

#[test]
fn servers_started_together_migrate_once_and_refuse_a_newer_schema() {
    use pharos_server::storage::postgres::PgStore;
    let Some(dir) = TempDir::remote("migrate") else { return };
    let Storage::Remote { database, .. } = &dir.storage else { unreachable!() };
    let opened: Vec<_> = (0..4)
        .map(|_| {
            let url = database.clone();
            std::thread::spawn(move || PgStore::open(&url).map(|s| s.schema_version().unwrap()))
        })
        .collect();
    let versions: Vec<i32> = opened.into_iter().map(|t| t.join().unwrap().unwrap()).collect();
    assert!(versions.iter().all(|&v| v == versions[0] && v >= 2), "{versions:?}");
    let rows = sql(database, "SELECT version FROM pharos_schema ORDER BY version");
    let applied: Vec<i32> = rows.iter().map(|r| r.get(0)).collect();
    assert_eq!(applied, (1..=versions[0]).collect::<Vec<_>>(), "each migration applied once");

    sql(database, "INSERT INTO pharos_schema (version) VALUES (99)");
    let e = PgStore::open(database).err().expect("a newer schema is refused");
    assert!(e.to_string().contains("schema version 99 is newer"), "{e}");
    let (stderr, _) = failed_start(&["--database", database], &[]);
    assert!(stderr.contains("--database") && stderr.contains("newer"), "{stderr}");
}
