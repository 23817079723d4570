//! The HTTP API of `pharos serve`, against a real server process: fragments (upload, dedup,
//! range, 413, 400), scenes (create, read, update, 409 on a stale revision, 403 without the
//! key, every revision kept), the analysis cache, restart. Every test runs twice, from one
//! harness: `sqlite_files::*` on a data folder of its own (SQLite + blob files),
//! `postgres_s3::*` on a database and bucket prefix of its own on the real PostgreSQL and S3
//! server of `scripts/services.sh`. The hostile-request tests are the server crate's
//! (server/tests/hostile.rs); several servers on one storage are `serve_cluster.rs`.
mod serve_support;
use serve_support::*;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// Each test, once per storage backend.
macro_rules! on_each_backend {
    ($($name:ident),* $(,)?) => {
        mod sqlite_files {
            $( #[test] fn $name() { super::$name(super::TempDir::new(stringify!($name))) } )*
        }
        mod postgres_s3 {
            $( #[test] fn $name() {
                if let Some(dir) = super::TempDir::remote(stringify!($name)) { super::$name(dir) }
            } )*
        }
    };
}

on_each_backend!(
    fragments_upload_dedup_get_range,
    too_large_uploads_are_413_without_reading_the_body,
    invalid_point_sets_are_400_and_not_stored,
    scenes_create_read_update_conflict_forbidden_revisions,
    old_format_versions_are_migrated_on_the_way_in,
    keep_alive_serves_several_requests_on_one_connection,
    server_side_analysis_is_computed_once_and_matches_gls_core,
);

fn upload(s: &Serve, bytes: &[u8]) -> Reply {
    request(
        s.addr,
        "POST",
        "/api/fragments",
        &[("Content-Type", "application/octet-stream")],
        bytes,
    )
}

fn create(s: &Serve, doc: &str) -> Reply {
    request(s.addr, "POST", "/api/scenes", &[("Content-Type", "application/json")], doc.as_bytes())
}

fn put(s: &Serve, id: &str, key: Option<&str>, if_match: Option<&str>, doc: &str) -> Reply {
    let auth = key.map(|k| format!("Bearer {k}"));
    let mut h: Vec<(&str, &str)> = vec![("Content-Type", "application/json")];
    if let Some(a) = &auth {
        h.push(("Authorization", a));
    }
    if let Some(m) = if_match {
        h.push(("If-Match", m));
    }
    request(s.addr, "PUT", &format!("/api/scenes/{id}"), &h, doc.as_bytes())
}

fn fragments_upload_dedup_get_range(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let bytes = ply(500, 1);
    let r = upload(&s, &bytes);
    assert_eq!(r.status, 201, "{}", r.text());
    let j = r.json();
    let id = sha256_hex(&bytes);
    assert_eq!(j["id"], id.as_str());
    assert_eq!(j["points"], 500);
    assert_eq!(j["hasNormals"], true);
    assert_eq!(j["hasColor"], false);

    // The same bytes again: nothing new stored.
    let r = upload(&s, &bytes);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["id"], id.as_str());
    assert_eq!(r.json()["stored"], false);
    let blobs = dir.stored_blobs();
    assert_eq!(blobs.len(), 1, "{:?}", blobs.iter().map(|b| &b.0).collect::<Vec<_>>());
    assert_eq!(blobs[0].0, id, "blobs are named by hash");
    assert_eq!(blobs[0].1, bytes);
    assert!(files_under(&dir.data().join("tmp")).is_empty(), "staging is cleaned");

    let r = get(s.addr, &format!("/api/fragments/{id}"));
    assert_eq!(r.status, 200);
    assert_eq!(r.body, bytes);
    let etag = format!("\"{id}\"");
    assert_eq!(r.header("ETag"), Some(etag.as_str()));
    assert!(r.header("Cache-Control").unwrap().contains("immutable"));
    assert_eq!(r.header("Accept-Ranges"), Some("bytes"));

    let r =
        request(s.addr, "GET", &format!("/api/fragments/{id}"), &[("If-None-Match", &etag)], b"");
    assert_eq!(r.status, 304);
    assert!(r.body.is_empty());

    let r =
        request(s.addr, "GET", &format!("/api/fragments/{id}"), &[("Range", "bytes=10-19")], b"");
    assert_eq!(r.status, 206);
    assert_eq!(r.body, &bytes[10..20]);
    let want = format!("bytes 10-19/{}", bytes.len());
    assert_eq!(r.header("Content-Range"), Some(want.as_str()));
    let r = request(s.addr, "GET", &format!("/api/fragments/{id}"), &[("Range", "bytes=-7")], b"");
    assert_eq!(r.status, 206);
    assert_eq!(r.body, &bytes[bytes.len() - 7..]);
    let r =
        request(s.addr, "GET", &format!("/api/fragments/{id}"), &[("Range", "bytes=999999-")], b"");
    assert_eq!(r.status, 416);
    let want = format!("bytes */{}", bytes.len());
    assert_eq!(r.header("Content-Range"), Some(want.as_str()));

    let r = request(s.addr, "HEAD", &format!("/api/fragments/{id}"), &[], b"");
    assert_eq!(r.status, 200);
    assert_eq!(r.header("Content-Length"), Some(bytes.len().to_string().as_str()));
    assert!(r.body.is_empty());

    let r = get(s.addr, &format!("/api/fragments/{}", "0".repeat(64)));
    assert_eq!(r.status, 404);
    assert!(r.error().contains("no fragment"));
}

fn too_large_uploads_are_413_without_reading_the_body(dir: TempDir) {
    let s = Serve::start(&dir, &["--max-upload", "64KiB"]);
    // A declared 10 GiB: answered from the headers alone, no byte of the body is sent.
    let t0 = Instant::now();
    let r =
        raw(s.addr, "POST /api/fragments HTTP/1.1\r\nHost: x\r\nContent-Length: 10737418240", b"");
    assert_eq!(r.status, 413, "{}", r.text());
    assert!(r.error().contains("65536"), "{}", r.text());
    assert_eq!(r.header("Connection"), Some("close"));
    assert!(t0.elapsed() < Duration::from_secs(5));

    // With Expect: 100-continue the client is told before it sends anything.
    let mut c = TcpStream::connect(s.addr).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    c.write_all(b"POST /api/fragments HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\nContent-Length: 1000000\r\n\r\n").unwrap();
    let mut buf = Vec::new();
    let _ = c.read_to_end(&mut buf);
    let r = parse_reply(&buf);
    assert_eq!(r.status, 413, "no 100 Continue before the 413");

    // Chunked, no length: cut at the limit while streaming.
    let big = ply(5000, 2); // > 64 KiB
    assert!(big.len() > 65536);
    let mut body = Vec::new();
    for chunk in big.chunks(10_000) {
        body.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
        body.extend_from_slice(chunk);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(b"0\r\n\r\n");
    let r =
        raw(s.addr, "POST /api/fragments HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked", &body);
    assert_eq!(r.status, 413, "{}", r.text());
    assert!(dir.stored_blobs().is_empty());
    assert!(files_under(&dir.data().join("tmp")).is_empty(), "the partial upload is removed");

    // Under the limit, chunked works.
    let small = ply(100, 3);
    let mut body = Vec::new();
    for chunk in small.chunks(333) {
        body.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
        body.extend_from_slice(chunk);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(b"0\r\n\r\n");
    let r = raw(s.addr, "POST /api/fragments HTTP/1.1\r\nHost: x\r\nConnection: close\r\nTransfer-Encoding: chunked", &body);
    assert_eq!(r.status, 201, "{}", r.text());
    assert_eq!(r.json()["id"], sha256_hex(&small).as_str());
}

fn invalid_point_sets_are_400_and_not_stored(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let good = ply(50, 4);
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("garbage", b"this is not a point set at all".to_vec()),
        ("truncated", good[..good.len() - 10].to_vec()),
        ("no vertices", b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec()),
        ("nan", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 0 0\n".to_vec()),
    ];
    for (name, bytes) in cases {
        let r = upload(&s, &bytes);
        assert_eq!(r.status, 400, "{name}: {}", r.text());
        assert!(r.error().starts_with("not a valid PLY point set: "), "{name}: {}", r.text());
    }
    let r = request(s.addr, "POST", "/api/fragments", &[], b"");
    assert_eq!(r.status, 400);
    assert!(r.error().contains("empty body"));
    assert!(dir.stored_blobs().is_empty());
    assert!(files_under(&dir.data().join("tmp")).is_empty());
    // ASCII PLY is fine.
    let r = upload(&s, b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n");
    assert_eq!(r.status, 201, "{}", r.text());
    assert_eq!(r.json()["points"], 2);
}

fn scenes_create_read_update_conflict_forbidden_revisions(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let bytes = ply(40, 5);
    let hash = sha256_hex(&bytes);

    // A scene naming a fragment the server does not have is refused, and says which.
    let doc1 = scene(&[(&hash, 40)], 1);
    let r = create(&s, &doc1);
    assert_eq!(r.status, 400, "{}", r.text());
    assert_eq!(r.json()["missing"][0], hash.as_str());
    assert_eq!(upload(&s, &bytes).status, 201);
    // ... and one that claims the wrong point count.
    let r = create(&s, &scene(&[(&hash, 41)], 1));
    assert_eq!(r.status, 400);
    assert!(r.error().contains("claims 41 points"), "{}", r.text());

    let r = create(&s, &doc1);
    assert_eq!(r.status, 201, "{}", r.text());
    let j = r.json();
    let id = j["id"].as_str().unwrap().to_string();
    let key = j["editKey"].as_str().unwrap().to_string();
    assert_eq!(j["revision"], 1);
    assert!(key.len() >= 40);
    assert_eq!(r.header("Location"), Some(format!("/api/scenes/{id}").as_str()));

    let r = get(s.addr, &format!("/api/scenes/{id}"));
    assert_eq!(r.status, 200);
    let j = r.json();
    assert_eq!(j["revision"], 1);
    assert_eq!(
        j["scene"],
        serde_json::from_str::<serde_json::Value>(&pharos_scene::normalize(&doc1).unwrap())
            .unwrap()
    );
    assert_eq!(r.header("ETag"), Some("\"1\""));
    assert!(r.text().find(&key).is_none(), "the key is never served");

    // Update: key and If-Match.
    let doc2 = scene(&[(&hash, 40)], 2);
    let r = put(&s, &id, Some(&key), Some("1"), &doc2);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["revision"], 2);
    assert_eq!(r.header("ETag"), Some("\"2\""));

    // Stale base: 409 with the current revision and scene; nothing written.
    let doc3 = scene(&[(&hash, 40)], 3);
    let r = put(&s, &id, Some(&key), Some("\"1\""), &doc3);
    assert_eq!(r.status, 409, "{}", r.text());
    let j = r.json();
    assert_eq!(j["revision"], 2);
    assert_eq!(j["scene"]["view"]["marker"], 2);
    assert!(j["error"].as_str().unwrap().contains("stale revision"));

    // No key, a wrong key, a key of another scene: 403, nothing written.
    let r = put(&s, &id, None, Some("2"), &doc3);
    assert_eq!(r.status, 403, "{}", r.text());
    assert!(r.error().contains("edit key"));
    let r = put(&s, &id, Some("not-the-key"), Some("2"), &doc3);
    assert_eq!(r.status, 403);
    let other = create(&s, &doc1).json();
    let r = put(&s, &id, Some(other["editKey"].as_str().unwrap()), Some("2"), &doc3);
    assert_eq!(r.status, 403);
    let r = request(
        s.addr,
        "PUT",
        &format!("/api/scenes/{id}"),
        &[("Authorization", &format!("Basic {key}")), ("If-Match", "2")],
        doc3.as_bytes(),
    );
    assert_eq!(r.status, 403, "only Bearer");
    // No If-Match: 428; If-Match * : 400 (never a blind overwrite).
    let r = put(&s, &id, Some(&key), None, &doc3);
    assert_eq!(r.status, 428, "{}", r.text());
    let r = put(&s, &id, Some(&key), Some("*"), &doc3);
    assert_eq!(r.status, 400);
    // An invalid document with a good key and base: 400 with the path.
    let r = put(
        &s,
        &id,
        Some(&key),
        Some("2"),
        r#"{"formatVersion":2,"fragments":[{"id":"a","hash":"x","points":1}]}"#,
    );
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["path"], "fragments[0].hash");
    // Unknown scene.
    let r = put(&s, "nosuchscene", Some(&key), Some("1"), &doc3);
    assert_eq!(r.status, 404);

    let r = put(&s, &id, Some(&key), Some("2"), &doc3);
    assert_eq!(r.status, 200);
    assert_eq!(r.json()["revision"], 3);

    // Every revision is kept.
    let r = get(s.addr, &format!("/api/scenes/{id}/revisions"));
    assert_eq!(r.status, 200);
    let j = r.json();
    assert_eq!(j["head"], 3);
    assert_eq!(listed_revisions(&j), vec![1, 2, 3]);
    for (n, marker) in [(1, 1), (2, 2), (3, 3)] {
        let r = get(s.addr, &format!("/api/scenes/{id}/revisions/{n}"));
        assert_eq!(r.status, 200);
        assert_eq!(r.json()["scene"]["view"]["marker"], marker, "revision {n}");
    }
    assert_eq!(get(s.addr, &format!("/api/scenes/{id}/revisions/9")).status, 404);
    assert_eq!(get(s.addr, &format!("/api/scenes/{id}/revisions/0")).status, 400);
    assert_eq!(get(s.addr, "/api/scenes/nosuchscene").status, 404);

    // A restart on the same data directory keeps everything.
    drop(s);
    let s = Serve::start(&dir, &[]);
    let r = get(s.addr, &format!("/api/scenes/{id}"));
    assert_eq!(r.json()["revision"], 3);
    assert_eq!(get(s.addr, &format!("/api/fragments/{hash}")).body, bytes);
    let r = put(&s, &id, Some(&key), Some("3"), &doc1);
    assert_eq!(r.json()["revision"], 4, "the key still works");
}

fn old_format_versions_are_migrated_on_the_way_in(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let bytes = ply(10, 6);
    let hash = sha256_hex(&bytes);
    assert_eq!(upload(&s, &bytes).status, 201);
    let v1 = format!(
        r#"{{"formatVersion":1,"name":"old","fragments":[{{"hash":"{hash}","points":10}}],"camera":{{"yaw":1}}}}"#
    );
    let r = create(&s, &v1);
    assert_eq!(r.status, 201, "{}", r.text());
    let j = get(s.addr, &format!("/api/scenes/{}", r.json()["id"].as_str().unwrap())).json();
    assert_eq!(j["scene"]["formatVersion"], pharos_scene::FORMAT_VERSION);
    assert_eq!(j["scene"]["title"], "old");
    assert_eq!(j["scene"]["fragments"][0]["id"], "f1");
    let r = create(&s, r#"{"formatVersion":99}"#);
    assert_eq!(r.status, 400);
    assert!(r.error().contains("newer Pharos"));
}

fn keep_alive_serves_several_requests_on_one_connection(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let mut c = TcpStream::connect(s.addr).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    c.write_all(b"GET /api/status HTTP/1.1\r\nHost: x\r\n\r\nGET /api/nothing HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").unwrap();
    let mut buf = Vec::new();
    c.read_to_end(&mut buf).unwrap();
    let text = String::from_utf8_lossy(&buf);
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    assert!(text.contains("HTTP/1.1 404"), "{text}");
}

fn server_side_analysis_is_computed_once_and_matches_gls_core(dir: TempDir) {
    let s = Serve::start(&dir, &[]);
    let bytes = ply(400, 7);
    let id = sha256_hex(&bytes);
    assert_eq!(upload(&s, &bytes).status, 201);
    let scales = [0.5, 1.0, 2.0];
    let target = format!("/api/fragments/{id}/analysis?scales=0.5,1,2");
    let r = get(s.addr, &target);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("X-Pharos-Points"), Some("400"));
    assert_eq!(r.header("X-Pharos-Fields"), Some("tau,kappa,phi,v"));
    assert_eq!(r.header("X-Pharos-Scales"), Some("0.5,1.0,2.0"));
    assert!(r.header("Cache-Control").unwrap().contains("immutable"));
    assert_eq!(r.body.len(), 400 * 3 * 4 * 4);
    let values: Vec<f32> =
        r.body.chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
    // The twin: gls-core on the same parsed points.
    let cloud = pharos_formats::parse_ply(&bytes).unwrap();
    let set = gls_core::point_set::PointSet::new(
        gls_core::math::to_points::<3>(&cloud.positions),
        gls_core::math::to_points::<3>(cloud.normals.as_ref().unwrap()),
    )
    .unwrap();
    let ms = gls_core::multiscale::MultiScale::new(&set);
    let want = ms.evaluate_points(&[0, 123, 399], &scales);
    for (row, &i) in [0usize, 123, 399].iter().enumerate() {
        for k in 0..3 {
            let d = &want[row * 3 + k];
            let got = &values[(i * 3 + k) * 4..(i * 3 + k) * 4 + 4];
            for (g, w) in got.iter().zip([d.tau, d.kappa, d.phi, d.v]) {
                assert!(
                    (g.is_nan() && w.is_nan()) || *g == w as f32,
                    "point {i} scale {k}: {g} vs {w}"
                );
            }
        }
    }
    assert_eq!(dir.analysis_objects().len(), 1);
    let again = get(s.addr, &target);
    assert_eq!(again.body, r.body);
    assert_eq!(dir.analysis_objects().len(), 1, "cached, not recomputed");

    // Without normals in the file: estimated.
    let mut ascii = String::from("ply\nformat ascii 1.0\nelement vertex 60\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
    for i in 0..60 {
        ascii.push_str(&format!("{} {} 0\n", i % 8, i / 8));
    }
    let h = upload(&s, ascii.as_bytes()).json()["id"].as_str().unwrap().to_string();
    let r = get(s.addr, &format!("/api/fragments/{h}/analysis?scales=1.5,3"));
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.body.len(), 60 * 2 * 16);

    for bad in ["scales=2,1", "scales=x", "scales=-1,1"] {
        let r = get(s.addr, &format!("/api/fragments/{id}/analysis?{bad}"));
        assert_eq!(r.status, 400, "{bad}");
        r.error();
    }
    assert_eq!(get(s.addr, &format!("/api/fragments/{}/analysis", "0".repeat(64))).status, 404);
    assert_eq!(
        request(s.addr, "POST", &format!("/api/fragments/{id}/analysis"), &[], b"").status,
        405
    );
}

#[test]
fn sigterm_drains_and_closes_the_database_cleanly() {
    let dir = TempDir::new("sigterm");
    let mut s = Serve::start(&dir, &[]);
    assert_eq!(upload(&s, &ply(30, 8)).status, 201);
    assert!(dir.data().join("pharos.sqlite-wal").exists(), "WAL in use while serving");
    let pid = s.child.id().to_string();
    assert!(std::process::Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let t0 = Instant::now();
    let status = loop {
        if let Some(status) = s.child.try_wait().unwrap() {
            break status;
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "still running after SIGTERM");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{status:?}");
    // The last connection closed: SQLite checkpointed and removed its write-ahead log.
    assert!(!dir.data().join("pharos.sqlite-wal").exists(), "the database was not closed");
}
