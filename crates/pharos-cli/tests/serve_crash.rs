//! Crash safety of `pharos serve`: while clients stream scene updates and fragment uploads,
//! the server is killed with SIGKILL (no flush, no cleanup); after each kill the database
//! must pass `PRAGMA integrity_check`, and after a restart every write the server had
//! acknowledged must be there, byte for byte: each acknowledged revision with the document
//! that was sent, each acknowledged fragment with its bytes.
//!
//! `cargo test` runs 3 kills; `PHAROS_CRASH_ITERS=N` runs N (`scripts/crash-soak.sh`, a
//! benchmark-style soak that prints its totals). Kill times are fixed per iteration, not random.
mod serve_support;
use pharos_server::storage::sqlite::SqliteStore;
use serde_json::Value;
use serve_support::*;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

struct Acked {
    /// revision -> the normalised document the server acknowledged storing as it.
    revisions: BTreeMap<u64, Value>,
    /// fragment hash -> bytes.
    blobs: BTreeMap<String, Vec<u8>>,
    conflicts: u64,
}

#[test]
fn acknowledged_writes_survive_sigkill() {
    let iters: usize =
        std::env::var("PHAROS_CRASH_ITERS").ok().and_then(|v| v.parse().ok()).unwrap_or(3);
    let dir = TempDir::new("crash");
    let fragment = ply(30, 99);
    let hash = sha256_hex(&fragment);
    let (id, key) = {
        let s = Serve::start(&dir, &[]);
        assert_eq!(request(s.addr, "POST", "/api/fragments", &[], &fragment).status, 201);
        let j =
            request(s.addr, "POST", "/api/scenes", &[], scene(&[(&hash, 30)], 0).as_bytes()).json();
        (j["id"].as_str().unwrap().to_string(), j["editKey"].as_str().unwrap().to_string())
    };
    let acked = Arc::new(Mutex::new(Acked {
        revisions: BTreeMap::new(),
        blobs: BTreeMap::new(),
        conflicts: 0,
    }));
    let t0 = Instant::now();
    for iter in 0..iters {
        let s = Serve::start(&dir, &[]);
        let addr = s.addr;
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        for writer in 0..2u64 {
            let (acked, stop, id, key, hash) =
                (acked.clone(), stop.clone(), id.clone(), key.clone(), hash.clone());
            threads.push(std::thread::spawn(move || {
                let Some(r) = try_request(addr, "GET", &format!("/api/scenes/{id}"), &[], b"")
                else {
                    return;
                };
                let mut base = r.json()["revision"].as_u64().unwrap();
                let auth = format!("Bearer {key}");
                let mut k = 0u64;
                while !stop.load(Ordering::SeqCst) {
                    k += 1;
                    let marker = (iter as u64 + 1) * 1_000_000 + writer * 100_000 + k;
                    let doc = scene(&[(&hash, 30)], marker);
                    let m = base.to_string();
                    let Some(r) = try_request(
                        addr,
                        "PUT",
                        &format!("/api/scenes/{id}"),
                        &[("Authorization", &auth), ("If-Match", &m)],
                        doc.as_bytes(),
                    ) else {
                        return; // the server is gone
                    };
                    match r.status {
                        200 => {
                            let rev = r.json()["revision"].as_u64().unwrap();
                            let normal: Value =
                                serde_json::from_str(&pharos_scene::normalize(&doc).unwrap())
                                    .unwrap();
                            let prev = acked.lock().unwrap().revisions.insert(rev, normal);
                            assert!(prev.is_none(), "revision {rev} acknowledged twice");
                            base = rev;
                        }
                        409 => {
                            acked.lock().unwrap().conflicts += 1;
                            base = r.json()["revision"].as_u64().unwrap();
                        }
                        s => panic!("unexpected {s}: {}", r.text()),
                    }
                }
            }));
        }
        {
            let (acked, stop) = (acked.clone(), stop.clone());
            threads.push(std::thread::spawn(move || {
                let mut k = 0u64;
                while !stop.load(Ordering::SeqCst) {
                    k += 1;
                    let bytes = ply(200 + (k as usize % 50), (iter as u64 + 1) * 1_000_000 + k);
                    let Some(r) = try_request(addr, "POST", "/api/fragments", &[], &bytes) else {
                        return;
                    };
                    assert!(r.status == 201 || r.status == 200, "{}", r.text());
                    acked
                        .lock()
                        .unwrap()
                        .blobs
                        .insert(r.json()["id"].as_str().unwrap().to_string(), bytes);
                }
            }));
        }
        // Fixed, varied kill times.
        std::thread::sleep(Duration::from_millis(80 + (iter as u64 * 53) % 240));
        s.kill();
        stop.store(true, Ordering::SeqCst);
        for t in threads {
            t.join().expect("a client thread failed");
        }

        // No server runs now: check the file as the crash left it (WAL recovery happens on open).
        let store = SqliteStore::open(&dir.data().join("pharos.sqlite"))
            .expect("the database opens after a crash");
        assert_eq!(store.integrity_check().unwrap(), "ok", "iteration {iter}");
        drop(store);

        let s = Serve::start(&dir, &[]);
        let a = acked.lock().unwrap();
        let head = get(s.addr, &format!("/api/scenes/{id}")).json()["revision"].as_u64().unwrap();
        if let Some((&last, _)) = a.revisions.iter().next_back() {
            assert!(head >= last, "iteration {iter}: head {head} < acknowledged {last}");
        }
        for (rev, doc) in &a.revisions {
            let r = get(s.addr, &format!("/api/scenes/{id}/revisions/{rev}"));
            assert_eq!(r.status, 200, "iteration {iter}: acknowledged revision {rev} is missing");
            assert_eq!(
                &r.json()["scene"],
                doc,
                "iteration {iter}: revision {rev} differs from what was acknowledged"
            );
        }
        for (h, bytes) in &a.blobs {
            let r = get(s.addr, &format!("/api/fragments/{h}"));
            assert_eq!(r.status, 200, "iteration {iter}: acknowledged fragment {h} is missing");
            assert!(&r.body == bytes, "iteration {iter}: fragment {h} differs");
        }
        assert!(files_under(&dir.data().join("tmp")).is_empty(), "staging is emptied at start");
        let revs = get(s.addr, &format!("/api/scenes/{id}/revisions")).json();
        let listed = revs["revisions"].as_array().unwrap().len() as u64;
        assert_eq!(listed, head, "revisions 1..=head are all listed");
        drop(a);
        s.kill();
    }
    let a = acked.lock().unwrap();
    println!(
        "crash soak: {iters} SIGKILLs in {:.1} s, {} acknowledged revisions and {} fragments all intact, {} conflicts answered 409, integrity_check ok every time",
        t0.elapsed().as_secs_f64(),
        a.revisions.len(),
        a.blobs.len(),
        a.conflicts
    );
    assert!(!a.revisions.is_empty(), "some writes were acknowledged");
}
