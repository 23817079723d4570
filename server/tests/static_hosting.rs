//! Static hosting against a real socket: a server on 127.0.0.1 with an ephemeral port,
//! a dist folder written by the test, and raw HTTP/1.1 requests (so that paths reach the
//! server exactly as written, `..` included).
#[path = "support/client.rs"]
mod client;
use client::Reply;
use pharos_server::{Config, Running, Server};
use std::path::PathBuf;

const INDEX: &str = "<!doctype html><title>pharos test index</title>";
const SECRET: &str = "TOP-SECRET-outside-dist";

struct Fixture {
    dir: PathBuf,
    server: Option<Running>,
}

impl Drop for Fixture {
    fn drop(&mut self) {
        self.server.take();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// `<tmp>/secret.txt` and `<tmp>/dist/{index.html, app.js, engine.wasm, assets/...}`.
fn start(name: &str) -> (Fixture, std::net::SocketAddr) {
    let dir =
        std::env::temp_dir().join(format!("pharos-server-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let dist = dir.join("dist");
    std::fs::create_dir_all(dist.join("assets")).unwrap();
    std::fs::write(dir.join("secret.txt"), SECRET).unwrap();
    std::fs::write(dist.join("index.html"), INDEX).unwrap();
    std::fs::write(dist.join("app.js"), "export const x = 1;\n").unwrap();
    std::fs::write(dist.join("engine.wasm"), b"\0asm\x01\0\0\0").unwrap();
    std::fs::write(dist.join("assets").join("index-abc.css"), "body{}").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(dir.join("secret.txt"), dist.join("link.txt")).unwrap();
    let server = Server::bind(&Config::new(&dist, "127.0.0.1:0".parse().unwrap())).unwrap();
    let addr = server.local_addr();
    assert_ne!(addr.port(), 0);
    (Fixture { dir, server: Some(server.spawn()) }, addr)
}

fn request(addr: std::net::SocketAddr, method: &str, target: &str) -> Reply {
    client::request(addr, method, target, &[], b"")
}

fn get(addr: std::net::SocketAddr, target: &str) -> Reply {
    request(addr, "GET", target)
}

#[test]
fn root_serves_index_html_with_isolation_headers() {
    let (_f, addr) = start("root");
    let r = get(addr, "/");
    assert_eq!(r.status, 200);
    assert_eq!(r.text(), INDEX);
    assert_eq!(r.header("Content-Type"), Some("text/html; charset=utf-8"));
    assert_eq!(r.header("Cross-Origin-Opener-Policy"), Some("same-origin"));
    assert_eq!(r.header("Cross-Origin-Embedder-Policy"), Some("require-corp"));
    assert_eq!(r.header("Content-Length"), Some(INDEX.len().to_string().as_str()));
}

#[test]
fn scripts_and_wasm_get_the_mime_types_browsers_require() {
    let (_f, addr) = start("mime");
    let js = get(addr, "/app.js");
    assert_eq!(js.status, 200);
    assert_eq!(js.header("Content-Type"), Some("text/javascript"));
    assert_eq!(js.text(), "export const x = 1;\n");
    let wasm = get(addr, "/engine.wasm");
    assert_eq!(wasm.status, 200);
    assert_eq!(wasm.header("Content-Type"), Some("application/wasm"));
    assert_eq!(wasm.body, b"\0asm\x01\0\0\0");
    assert_eq!(wasm.header("Cross-Origin-Embedder-Policy"), Some("require-corp"));
    let css = get(addr, "/assets/index-abc.css?v=1");
    assert_eq!(css.header("Content-Type"), Some("text/css; charset=utf-8"));
    assert!(css.header("Cache-Control").unwrap().contains("immutable"));
}

#[test]
fn client_routes_fall_back_to_index_html() {
    let (_f, addr) = start("fallback");
    for target in
        ["/analyze", "/analyze/", "/reassemble/scene-42", "/analyze?cloud=bunny", "/assets"]
    {
        let r = get(addr, target);
        assert_eq!(r.status, 200, "{target}");
        assert_eq!(r.text(), INDEX, "{target}");
        assert_eq!(r.header("Content-Type"), Some("text/html; charset=utf-8"), "{target}");
    }
}

#[test]
fn missing_files_with_an_extension_are_404_not_html() {
    let (_f, addr) = start("missing");
    for target in ["/assets/gone-123.js", "/nope.wasm", "/favicon.ico"] {
        let r = get(addr, target);
        assert_eq!(r.status, 404, "{target}");
        assert_ne!(r.text(), INDEX, "{target}");
    }
}

#[test]
fn api_paths_never_fall_back_to_the_app() {
    let (_f, addr) = start("api");
    for target in ["/api", "/api/", "/api/nothing/1"] {
        let r = get(addr, target);
        assert_eq!(r.status, 404, "{target}");
        assert_eq!(r.header("Content-Type"), Some("application/json"), "{target}");
        assert!(r.text().starts_with("{\"error\":"), "{target}: {}", r.text());
        assert_eq!(r.header("Cross-Origin-Opener-Policy"), Some("same-origin"));
    }
}

#[test]
fn path_traversal_is_refused() {
    let (_f, addr) = start("traversal");
    for target in [
        "/../secret.txt",
        "/assets/../../secret.txt",
        "/%2e%2e/secret.txt",
        "/%2E%2E%2Fsecret.txt",
        "/assets/..%2f..%2fsecret.txt",
        "/..%5csecret.txt",
        "/.%2e/secret.txt",
        "/app.js%00.html",
        "/%zz",
    ] {
        let r = get(addr, target);
        assert!(r.status == 403 || r.status == 400, "{target}: status {}", r.status);
        assert!(!r.text().contains(SECRET), "{target} leaked the file");
    }
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_dist_are_refused() {
    let (_f, addr) = start("symlink");
    let r = get(addr, "/link.txt");
    assert_eq!(r.status, 403);
    assert!(!r.text().contains(SECRET));
}

#[test]
fn head_has_length_and_no_body_and_other_methods_are_405() {
    let (_f, addr) = start("methods");
    let r = request(addr, "HEAD", "/app.js");
    assert_eq!(r.status, 200);
    assert_eq!(r.header("Content-Length"), Some("20"));
    assert!(r.body.is_empty());
    let r = request(addr, "POST", "/index.html");
    assert_eq!(r.status, 405);
    assert_eq!(r.header("Allow"), Some("GET, HEAD"));
}

#[test]
fn serving_without_a_built_app_fails_with_a_hint() {
    let dir =
        std::env::temp_dir().join(format!("pharos-server-test-{}-nodist", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let err =
        Server::bind(&Config::new(&dir, "127.0.0.1:0".parse().unwrap())).err().expect("must fail");
    assert!(err.to_string().contains("npm start"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn answers_many_concurrent_clients() {
    let (_f, addr) = start("concurrent");
    let threads: Vec<_> = (0..16)
        .map(|i| {
            std::thread::spawn(move || {
                get(addr, if i % 2 == 0 { "/app.js" } else { "/analyze" }).status
            })
        })
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), 200);
    }
}

fn request_with(addr: std::net::SocketAddr, target: &str, headers: &[(&str, &str)]) -> Reply {
    client::request(addr, "GET", target, headers, b"")
}

#[test]
fn precompressed_copies_are_sent_to_clients_that_accept_them() {
    let (f, addr) = start("precompressed");
    let assets = f.dir.join("dist/assets");
    std::fs::write(assets.join("app-123.js"), "console.log('plain');\n").unwrap();
    std::fs::write(assets.join("app-123.js.br"), b"BROTLI-BYTES").unwrap();
    std::fs::write(assets.join("app-123.js.gz"), b"GZIP-BYTES").unwrap();
    let br = request_with(addr, "/assets/app-123.js", &[("Accept-Encoding", "gzip, deflate, br")]);
    assert_eq!(br.status, 200);
    assert_eq!(br.body, b"BROTLI-BYTES");
    assert_eq!(br.header("Content-Encoding"), Some("br"));
    assert_eq!(br.header("Content-Type"), Some("text/javascript"));
    assert!(br.header("Vary").unwrap().to_ascii_lowercase().contains("accept-encoding"));
    assert!(br.header("Cache-Control").unwrap().contains("immutable"));
    let gz = request_with(addr, "/assets/app-123.js", &[("Accept-Encoding", "gzip")]);
    assert_eq!(gz.body, b"GZIP-BYTES");
    assert_eq!(gz.header("Content-Encoding"), Some("gzip"));
    let plain = get(addr, "/assets/app-123.js");
    assert_eq!(plain.text(), "console.log('plain');\n");
    assert_eq!(plain.header("Content-Encoding"), None);
}

#[test]
fn the_app_shell_is_no_cache_with_validators_and_conditional_gets_are_304() {
    let (f, addr) = start("validators");
    std::fs::write(f.dir.join("dist/sw.js"), "self.addEventListener('fetch', () => {});\n")
        .unwrap();
    std::fs::write(f.dir.join("dist/precache.json"), "{\"files\":[]}\n").unwrap();
    for target in ["/", "/index.html", "/sw.js", "/precache.json", "/analyze"] {
        let r = get(addr, target);
        assert_eq!(r.status, 200, "{target}");
        assert_eq!(r.header("Cache-Control"), Some("no-cache"), "{target}");
        let etag = r.header("ETag").unwrap_or_else(|| panic!("{target}: no ETag")).to_string();
        let modified = r.header("Last-Modified").expect("Last-Modified").to_string();
        let again = request_with(addr, target, &[("If-None-Match", &etag)]);
        assert_eq!(again.status, 304, "{target}");
        assert!(again.body.is_empty());
        assert_eq!(again.header("Cross-Origin-Embedder-Policy"), Some("require-corp"));
        assert_eq!(again.header("Cross-Origin-Resource-Policy"), Some("same-origin"));
        let since = request_with(addr, target, &[("If-Modified-Since", &modified)]);
        assert_eq!(since.status, 304, "{target}");
    }
    let css = get(addr, "/assets/index-abc.css");
    assert_eq!(css.header("Cache-Control"), Some("public, max-age=31536000, immutable"));
    assert!(css.header("ETag").is_some());
}
