//! Many idle keep-alive connections do not stop new requests (the old transport answered the
//! 257th connection 503): 2,000 connections held open and idle while 100 requests succeed.
//! Loopback only.
mod support;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;
use support::*;

/// Raises this process's soft limit of open files to its hard limit (client and server ends
/// of every connection are both in this process). The workspace denies unsafe code; this
/// test needs the one libc call std does not wrap.
#[allow(unsafe_code)]
fn raise_fd_limit(want: u64) {
    // SAFETY: getrlimit / setrlimit on a local struct.
    unsafe {
        let mut lim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) == 0
            && lim.rlim_cur < want as libc::rlim_t
        {
            lim.rlim_cur = lim.rlim_max.min(want as libc::rlim_t);
            libc::setrlimit(libc::RLIMIT_NOFILE, &lim);
        }
    }
}

/// One answer on a kept-alive connection (read by its Content-Length).
fn read_answer(c: &mut TcpStream) -> (u16, Vec<u8>) {
    let mut buf = Vec::new();
    let mut byte = [0u8; 4096];
    loop {
        if let Some(split) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            let r = parse_reply(&buf);
            let len: usize = r.header("Content-Length").map_or(0, |v| v.parse().unwrap());
            if buf.len() >= split + 4 + len {
                return (r.status, r.body[..len].to_vec());
            }
        }
        let n = c.read(&mut byte).expect("read an answer");
        assert!(n > 0, "closed before a whole answer");
        buf.extend_from_slice(&byte[..n]);
    }
}

#[test]
fn two_thousand_idle_keep_alive_connections_do_not_stop_new_requests() {
    const IDLE: usize = 2000;
    raise_fd_limit(2 * IDLE as u64 + 512);
    let f = Fixture::start("idle", |_| {});
    let mut idle = Vec::with_capacity(IDLE);
    for i in 0..IDLE {
        let mut c = TcpStream::connect(f.addr).unwrap_or_else(|e| panic!("connection {i}: {e}"));
        c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        c.write_all(b"GET /api/status HTTP/1.1\r\nHost: localhost\r\n\r\n").unwrap();
        assert_eq!(read_answer(&mut c).0, 200, "connection {i}");
        idle.push(c);
    }
    // All of them open and idle; 100 new requests from 10 threads.
    let threads: Vec<_> = (0..10)
        .map(|t| {
            let addr = f.addr;
            std::thread::spawn(move || {
                (0..10)
                    .map(|i| {
                        let target = if (t + i) % 2 == 0 { "/api/status" } else { "/analyze" };
                        get(addr, target).status
                    })
                    .collect::<Vec<u16>>()
            })
        })
        .collect();
    let statuses: Vec<u16> = threads.into_iter().flat_map(|t| t.join().unwrap()).collect();
    assert_eq!(statuses.len(), 100);
    assert!(statuses.iter().all(|&s| s == 200), "{statuses:?}");
    // The idle ones were kept: each still answers.
    for (i, c) in idle.iter_mut().enumerate().step_by(50) {
        c.write_all(b"GET /api/status HTTP/1.1\r\nHost: localhost\r\n\r\n").unwrap();
        let (status, body) = read_answer(c);
        assert_eq!(status, 200, "idle connection {i}");
        assert!(String::from_utf8_lossy(&body).contains("\"ok\":true"));
    }
}
