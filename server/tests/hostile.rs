//! Hostile requests against a real socket (moved here from pharos-cli's serve_api.rs with
//! the hand-written transport): every one is answered or the connection is closed, nothing
//! crashes, nothing partial is stored, and other clients are served meanwhile.
//!
//! Where hyper parses the request head, its own answer counts (status only, no JSON body):
//! a head over 48 KiB or over 100 header lines 431, malformed lines 400, an HTTP version
//! other than 1.0 / 1.1 400 (was 505), a `Transfer-Encoding` other than chunked 400 (was 501),
//! a head not complete in time: the connection is closed (was 408). The rest is still ours
//! and JSON: a target over 8 KiB 414, absolute-form targets 400, unknown `Expect` 417, a
//! broken body 400 (also `Transfer-Encoding` with `Content-Length`: hyper reads the body as
//! chunked, then closes the connection).
mod support;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};
use support::*;

#[test]
fn hostile_requests_get_clear_errors() {
    let f = Fixture::start("hostile", |c| c.limits.max_scene = 4 * 1024);
    let a = f.addr;

    // Heads too large, too many lines, malformed: hyper's answers.
    let huge = format!("GET /api/status HTTP/1.1\r\nHost: x\r\nX-Big: {}", "a".repeat(100_000));
    assert_eq!(raw(a, &huge, b"").status, 431);
    let many: String = (0..200).map(|i| format!("\r\nX-{i}: v")).collect();
    assert_eq!(raw(a, &format!("GET /api/status HTTP/1.1\r\nHost: x{many}"), b"").status, 431);
    assert_eq!(raw(a, "GET /api/status HTTP/1.1\r\nHost: x\r\nno colon here", b"").status, 400);
    assert_eq!(raw(a, "NOT A REQUEST LINE AT ALL", b"").status, 400);
    assert_eq!(raw(a, "GET /api/status HTTP/2.0\r\nHost: x", b"").status, 400);
    let r = raw(a, "POST /api/scenes HTTP/1.1\r\nHost: x\r\nContent-Length: ten", b"");
    assert_eq!(r.status, 400);
    let r = raw(a, "POST /api/scenes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip", b"");
    assert_eq!(r.status, 400);

    // Ours, with a JSON body.
    let r = raw(a, &format!("GET /{} HTTP/1.1\r\nHost: x", "a".repeat(10_000)), b"");
    assert_eq!(r.status, 414);
    assert!(r.error().contains("longer than"));
    let r = raw(a, "GET http://evil/api/status HTTP/1.1\r\nHost: x", b"");
    assert_eq!(r.status, 400);
    r.error();
    let r = raw(
        a,
        "POST /api/scenes HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nTransfer-Encoding: chunked",
        b"{}",
    );
    // hyper drops the Content-Length, reads "{}" as a chunk size (malformed) and closes.
    assert_eq!(r.status, 400, "no request smuggling");
    r.error();
    let r = raw(
        a,
        "POST /api/scenes HTTP/1.1\r\nHost: x\r\nExpect: something-else\r\nContent-Length: 2",
        b"{}",
    );
    assert_eq!(r.status, 417);
    r.error();
    let r = raw(
        a,
        "POST /api/scenes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked",
        b"zz\r\n{}\r\n0\r\n\r\n",
    );
    assert_eq!(r.status, 400, "{}", r.text());
    r.error();

    // Bodies: bad JSON, wrong shape, too large, not UTF-8.
    for (body, want) in [
        (&b"{not json"[..], "not valid JSON"),
        (b"[]", "a scene document is a JSON object"),
        (b"{\"formatVersion\":2,\"fragments\":{}}", "invalid type"),
        (b"\xff\xfe", "not UTF-8"),
    ] {
        let r = request(a, "POST", "/api/scenes", &[], body);
        assert_eq!(r.status, 400, "{}", r.text());
        assert!(r.error().contains(want), "{} vs {want}", r.text());
    }
    let deep = format!(
        "{{\"formatVersion\":2,\"view\":{{\"x\":{}1{}}}}}",
        "[".repeat(1000),
        "]".repeat(1000)
    );
    let r = request(a, "POST", "/api/scenes", &[], deep.as_bytes());
    assert!(r.status == 400 || r.status == 413, "{}", r.status);
    let big = format!("{{\"formatVersion\":2,\"title\":\"{}\"}}", "x".repeat(5000));
    assert_eq!(request(a, "POST", "/api/scenes", &[], big.as_bytes()).status, 413);

    // Path tricks: every answer is a JSON 4xx, nothing outside the data is reached.
    for target in [
        "/api/fragments/..%2F..%2Fpharos.sqlite",
        "/api/fragments/../../etc/passwd",
        "/api/fragments/%2e%2e",
        "/api/scenes/..%2f..",
        "/api/scenes/a%00b",
        "/api/scenes/x/revisions/-1",
        "/api/scenes/x/revisions/1/../../../etc",
        "/api/../api/status/..",
        "/api/nothing",
    ] {
        let r = get(a, target);
        assert!((400..500).contains(&r.status), "{target}: {}", r.status);
        r.error();
    }

    // Wrong methods: 405 with Allow.
    for (m, target, allow) in [
        ("DELETE", "/api/scenes/abc", "GET, HEAD, PUT"),
        ("PUT", "/api/fragments", "POST"),
        ("GET", "/api/fragments", "POST"),
        ("POST", &format!("/api/fragments/{}", "a".repeat(64)), "GET, HEAD"),
        ("PATCH", "/api/scenes", "POST"),
        ("BREW", "/api/scenes/x/revisions", "GET, HEAD"),
    ] {
        let r = request(a, m, target, &[], b"");
        assert_eq!(r.status, 405, "{m} {target}");
        assert_eq!(r.header("Allow"), Some(allow), "{m} {target}");
        r.error();
    }

    // A body cut short: the upload is abandoned, nothing stored, the server goes on.
    let mut c = TcpStream::connect(a).unwrap();
    c.write_all(
        b"POST /api/fragments HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\nply\nformat",
    )
    .unwrap();
    drop(c);
    // A slow client that never finishes its headers does not block others.
    let _slow = {
        let mut c = TcpStream::connect(a).unwrap();
        c.write_all(b"GET /api/status HTTP/1.1\r\nHost:").unwrap();
        c
    };
    let r = get(a, "/api/status");
    assert_eq!(r.status, 200);
    assert_eq!(r.json()["ok"], true);
    std::thread::sleep(Duration::from_millis(300));
    assert!(files_under(&f.data().join("tmp")).is_empty());
    assert!(files_under(&f.data().join("blobs")).is_empty());
}

/// Reads until the server closes the connection; `None` if it is still open after `limit`.
fn closed_within(c: &mut TcpStream, limit: Duration) -> Option<Vec<u8>> {
    c.set_read_timeout(Some(limit)).unwrap();
    let mut buf = Vec::new();
    match c.read_to_end(&mut buf) {
        Ok(_) => Some(buf),
        Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => Some(buf),
        Err(_) => None,
    }
}

#[test]
fn slow_headers_are_cut_off_and_others_are_served_meanwhile() {
    let f = Fixture::start("slow", |c| c.timeouts.head = Duration::from_millis(800));
    // A byte every 100 ms: the head is never complete within the time.
    let mut slow = TcpStream::connect(f.addr).unwrap();
    let t0 = Instant::now();
    let mut cut = false;
    for b in b"GET /api/status HTTP/1.1\r\nHost: localhost\r\nX-Slow: ".iter().cycle().take(100) {
        if slow.write_all(&[*b]).is_err() {
            cut = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        if t0.elapsed() > Duration::from_secs(3) {
            break;
        }
        // Others are served meanwhile.
        if t0.elapsed() < Duration::from_millis(300) {
            assert_eq!(get(f.addr, "/api/status").status, 200);
        }
    }
    let closed = cut || closed_within(&mut slow, Duration::from_secs(3)).is_some();
    assert!(closed, "a head trickled for {:?} is still being read", t0.elapsed());
    // An idle kept-alive connection is closed after the same time.
    let mut idle = TcpStream::connect(f.addr).unwrap();
    idle.write_all(b"GET /api/status HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let t1 = Instant::now();
    let buf =
        closed_within(&mut idle, Duration::from_secs(5)).expect("the idle connection is closed");
    assert!(String::from_utf8_lossy(&buf).starts_with("HTTP/1.1 200"));
    assert!(t1.elapsed() >= Duration::from_millis(500), "{:?}", t1.elapsed());
}

#[test]
fn huge_request_lines_are_refused_without_reading_on() {
    let f = Fixture::start("huge-lines", |_| {});
    // Under the head limit but over the target limit: ours, JSON.
    let r = raw(f.addr, &format!("GET /{} HTTP/1.1\r\nHost: x", "b".repeat(20_000)), b"");
    assert_eq!(r.status, 414);
    r.error();
    // Over the whole head limit (a 1 MiB request line, never ended): hyper's 431, and the
    // server stops reading.
    let mut c = TcpStream::connect(f.addr).unwrap();
    let _ = c.write_all(format!("GET /{}", "c".repeat(1 << 20)).as_bytes());
    let buf = closed_within(&mut c, Duration::from_secs(10)).expect("closed");
    assert!(
        String::from_utf8_lossy(&buf).starts_with("HTTP/1.1 431"),
        "{:?}",
        String::from_utf8_lossy(&buf)
    );
    assert_eq!(get(f.addr, "/api/status").status, 200);
}

#[test]
fn bad_chunking_is_400_and_nothing_is_stored() {
    let f = Fixture::start("chunking", |_| {});
    let body = ply(300, 1);
    let good = chunked(&body, 1000);
    let head = "POST /api/fragments HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked";
    let mut no_crlf = good.clone();
    // The CR LF after the first chunk's data replaced by two other bytes.
    let first_end = good.windows(2).position(|w| w == b"\r\n").unwrap() + 2 + 1000;
    no_crlf[first_end] = b'x';
    no_crlf[first_end + 1] = b'y';
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("malformed size", b"zz\r\nply\r\n0\r\n\r\n".to_vec()),
        ("negative size", b"-5\r\nply\r\n0\r\n\r\n".to_vec()),
        ("huge size", b"ffffffffffffffffffff\r\nply\r\n0\r\n\r\n".to_vec()),
        ("no CRLF after data", no_crlf),
    ];
    for (name, bad) in cases {
        let r = raw(f.addr, head, &bad);
        assert_eq!(r.status, 400, "{name}: {}", r.text());
        r.error();
    }
    // Ends inside a chunk (the client closes its side).
    let mut c = TcpStream::connect(f.addr).unwrap();
    c.write_all(format!("{head}\r\n\r\n").as_bytes()).unwrap();
    c.write_all(&good[..good.len() / 2]).unwrap();
    c.shutdown(std::net::Shutdown::Write).unwrap();
    let _ = closed_within(&mut c, Duration::from_secs(10));
    std::thread::sleep(Duration::from_millis(300));
    assert!(files_under(&f.data().join("blobs")).is_empty());
    assert!(files_under(&f.data().join("tmp")).is_empty(), "partial uploads are removed");
    // The good one is stored.
    let r = raw(f.addr, &format!("{head}\r\nConnection: close"), &good);
    assert_eq!(r.status, 201, "{}", r.text());
    assert_eq!(r.json()["id"], sha256_hex(&body).as_str());
}

#[test]
fn early_close_mid_body_stores_nothing_and_the_server_goes_on() {
    let f = Fixture::start("early-close", |_| {});
    let body = ply(2000, 2);
    for cut in [0, 10, body.len() / 2, body.len() - 1] {
        let mut c = TcpStream::connect(f.addr).unwrap();
        let head = format!(
            "POST /api/fragments HTTP/1.1\r\nHost: x\r\nContent-Length: {}\r\n\r\n",
            body.len()
        );
        c.write_all(head.as_bytes()).unwrap();
        c.write_all(&body[..cut]).unwrap();
        drop(c);
    }
    // A request line cut in the middle, and a connection opened and closed at once.
    let mut c = TcpStream::connect(f.addr).unwrap();
    c.write_all(b"GET /api/sta").unwrap();
    drop(c);
    drop(TcpStream::connect(f.addr).unwrap());
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(get(f.addr, "/api/status").status, 200);
    assert!(files_under(&f.data().join("blobs")).is_empty());
    assert!(files_under(&f.data().join("tmp")).is_empty());
}
