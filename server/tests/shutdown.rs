//! Graceful shutdown: an upload in flight when the server is told to stop is either complete
//! (answered, stored whole, there after a restart) or absent, never partial.
mod support;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;
use support::*;

fn restart_and_get(f: &Fixture, id: &str) -> Reply {
    let config = pharos_server::Config::new(f.dir.join("dist"), "127.0.0.1:0".parse().unwrap())
        .with_data(f.data());
    let server = pharos_server::Server::bind(&config).unwrap();
    let addr = server.local_addr();
    let running = server.spawn();
    let r = get(addr, &format!("/api/fragments/{id}"));
    drop(running);
    r
}

#[test]
fn an_upload_in_flight_is_finished_before_the_server_stops() {
    let mut f = Fixture::start("drain", |_| {});
    let body = ply(5000, 3);
    let id = sha256_hex(&body);
    let mut c = TcpStream::connect(f.addr).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let head = format!(
        "POST /api/fragments HTTP/1.1\r\nHost: x\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    c.write_all(head.as_bytes()).unwrap();
    let half = body.len() / 2;
    c.write_all(&body[..half]).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // Stop while the upload is half sent; the rest arrives during the drain.
    let rest = body[half..].to_vec();
    let sender = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(500));
        c.write_all(&rest).unwrap();
        let mut buf = Vec::new();
        let _ = c.read_to_end(&mut buf);
        buf
    });
    f.stop();
    let answer = sender.join().unwrap();
    let r = parse_reply(&answer);
    assert_eq!(r.status, 201, "{}", r.text());
    assert_eq!(r.header("Connection"), Some("close"), "no keep-alive while stopping");
    assert!(files_under(&f.data().join("tmp")).is_empty());
    let again = restart_and_get(&f, &id);
    assert_eq!(again.status, 200);
    assert!(again.body == body, "stored whole");
}

#[test]
fn an_upload_that_outlives_the_drain_is_absent() {
    let mut f = Fixture::start("drain-cut", |c| c.timeouts.drain = Duration::from_millis(500));
    let body = ply(5000, 4);
    let id = sha256_hex(&body);
    let mut c = TcpStream::connect(f.addr).unwrap();
    let head = format!(
        "POST /api/fragments HTTP/1.1\r\nHost: x\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    c.write_all(head.as_bytes()).unwrap();
    c.write_all(&body[..body.len() / 2]).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // The client never sends the rest: the server stops after its drain time anyway.
    let t0 = std::time::Instant::now();
    f.stop();
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    drop(c);
    assert!(files_under(&f.data().join("blobs")).is_empty(), "nothing partial is stored");
    let again = restart_and_get(&f, &id);
    assert_eq!(again.status, 404);
    assert!(files_under(&f.data().join("tmp")).is_empty(), "staging is emptied at start");
}
