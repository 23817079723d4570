//! `pharos serve --https` on loopback: the first start makes a local certificate authority and
//! a server certificate in DATA/tls; /api/status answers over TLS to a client that trusts only
//! that authority (by name and by IP address); /ca.crt serves it, /connect explains how to
//! trust it; a second start reuses both, and a changed set of addresses renews only the
//! server certificate.
mod serve_support;
use serve_support::*;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

struct Https {
    child: Child,
    http: SocketAddr,
    https: SocketAddr,
    lines: Vec<String>,
}

impl Drop for Https {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn port_after(lines: &[String], prefix: &str) -> u16 {
    lines
        .iter()
        .find_map(|l| l.split(prefix).nth(1))
        .and_then(|r| r.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no {prefix} in {lines:?}"))
}

/// Starts the server and reads its start lines (up to the authority line); the rest of its
/// output keeps being read so that it never writes into a closed pipe.
fn start(dir: &TempDir) -> Https {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pharos"))
        .args(["serve", "--port", "0", "--https", "--https-port", "0", "--quiet", "--dist"])
        .arg(dir.dist())
        .arg("--data")
        .arg(dir.data())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start pharos serve --https");
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { return };
            let _ = tx.send(line);
        }
    });
    let mut lines = Vec::new();
    while !lines.iter().any(|l: &String| l.contains("local certificate authority")) {
        let line = rx.recv_timeout(Duration::from_secs(30)).expect("the start lines");
        lines.push(line);
    }
    let http = SocketAddr::from(([127, 0, 0, 1], port_after(&lines, "http://localhost:")));
    let https = SocketAddr::from(([127, 0, 0, 1], port_after(&lines, "https://localhost:")));
    Https { child, http, https, lines }
}

/// One request over TLS, trusting only `ca_pem`, with `name` as the server name.
fn tls_get(addr: SocketAddr, name: &str, ca_pem: &str, target: &str) -> Reply {
    use rustls::pki_types::pem::PemObject;
    let mut roots = rustls::RootCertStore::empty();
    for cert in rustls::pki_types::CertificateDer::pem_slice_iter(ca_pem.as_bytes()) {
        roots.add(cert.unwrap()).unwrap();
    }
    #[allow(deprecated)] // ring's provider: the one the server uses too
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .unwrap()
        .with_root_certificates(roots)
        .with_no_client_auth();
    let server_name = rustls::pki_types::ServerName::try_from(name.to_string()).unwrap();
    let conn = rustls::ClientConnection::new(Arc::new(config), server_name).unwrap();
    let tcp = TcpStream::connect(addr).unwrap();
    tcp.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut tls = rustls::StreamOwned::new(conn, tcp);
    write!(tls, "GET {target} HTTP/1.1\r\nHost: {name}\r\nConnection: close\r\n\r\n").unwrap();
    let mut buf = Vec::new();
    // A peer that closes without close_notify ends in an error after the whole answer.
    let _ = tls.read_to_end(&mut buf);
    parse_reply(&buf)
}

#[test]
fn https_with_a_local_authority_made_once_and_reused() {
    let dir = TempDir::new("https");
    let tls_dir = dir.data().join("tls");
    let (ca, server_crt) = {
        let s = start(&dir);
        assert!(s.lines.iter().any(|l| l.contains("authority created")), "{:?}", s.lines);
        let ca = std::fs::read_to_string(tls_dir.join("ca.crt")).unwrap();
        for name in ["localhost", "127.0.0.1"] {
            let r = tls_get(s.https, name, &ca, "/api/status");
            assert_eq!(r.status, 200, "{name}: {}", r.text());
            assert_eq!(r.json()["ok"], true);
            assert_eq!(r.header("Cross-Origin-Embedder-Policy"), Some("require-corp"));
        }
        // The authority over plain HTTP (before the tablet trusts anything) and over HTTPS.
        let r = get(s.http, "/ca.crt");
        assert_eq!(r.status, 200);
        assert_eq!(r.header("Content-Type"), Some("application/x-pem-file"));
        assert_eq!(r.text(), ca);
        assert!(ca.starts_with("-----BEGIN CERTIFICATE-----"));
        assert_eq!(tls_get(s.https, "localhost", &ca, "/ca.crt").text(), ca);
        let r = tls_get(s.https, "localhost", &ca, "/connect");
        assert_eq!(r.status, 200);
        assert_eq!(r.header("Content-Type"), Some("text/html; charset=utf-8"));
        let page = r.text();
        for want in ["<svg", "iPad", "Certificate Trust Settings", "Android", "/ca.crt"] {
            assert!(page.contains(want), "/connect lacks {want:?}");
        }
        assert!(page.contains(&format!(":{}/", s.https.port())), "the page names the port");
        (ca, std::fs::read_to_string(tls_dir.join("server.crt")).unwrap())
    };
    // Second start: both reused, and still trusted.
    {
        let s = start(&dir);
        assert!(s.lines.iter().any(|l| l.contains("authority reused")), "{:?}", s.lines);
        assert_eq!(std::fs::read_to_string(tls_dir.join("ca.crt")).unwrap(), ca);
        assert_eq!(std::fs::read_to_string(tls_dir.join("server.crt")).unwrap(), server_crt);
        assert_eq!(tls_get(s.https, "localhost", &ca, "/api/status").status, 200);
    }
    // Another set of addresses (another network): a new server certificate, the same authority.
    std::fs::write(tls_dir.join("server.names"), "localhost\n10.9.8.7").unwrap();
    let s = start(&dir);
    assert!(s.lines.iter().any(|l| l.contains("renewed the server certificate")), "{:?}", s.lines);
    assert_eq!(std::fs::read_to_string(tls_dir.join("ca.crt")).unwrap(), ca);
    assert_ne!(std::fs::read_to_string(tls_dir.join("server.crt")).unwrap(), server_crt);
    assert_eq!(tls_get(s.https, "localhost", &ca, "/api/status").status, 200);
}
