//! The prop relay (`/api/prop/{session}`, server/src/prop.rs) through a real WebSocket client
//! (tungstenite) on an in-process server: a phone's messages reach the tablet stamped with the
//! phone's number and hand and not the sender; ping → pong with the server's clock; peers
//! counted as members join and leave; a third phone, a bad session name, a plain GET, a
//! non-JSON or oversized message are refused; the QR code of the phone page.
mod support;
use serde_json::{json, Value};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;
use support::*;
use tungstenite::{Message, WebSocket};

type Ws = WebSocket<TcpStream>;

fn connect(addr: SocketAddr, session: &str, role: &str) -> Result<Ws, tungstenite::Error> {
    let stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let url = format!("ws://{addr}/api/prop/{session}?role={role}");
    tungstenite::client(url, stream).map(|(ws, _)| ws).map_err(|e| match e {
        tungstenite::HandshakeError::Failure(e) => e,
        tungstenite::HandshakeError::Interrupted(_) => panic!("interrupted handshake"),
    })
}

/// The next text message as JSON, skipping the types in `skip`.
fn next(ws: &mut Ws, skip: &[&str]) -> Value {
    loop {
        match ws.read().expect("a message") {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                if !skip.contains(&v["type"].as_str().unwrap_or("")) {
                    return v;
                }
            }
            Message::Close(c) => panic!("closed: {c:?}"),
            _ => {}
        }
    }
}

/// Reads `peers` messages until one counts `phones` and `tablets` (each join and leave sends
/// one, the member's own join included, so earlier counts may come first).
fn peers(ws: &mut Ws, phones: u64, tablets: u64) {
    loop {
        let v = next(ws, &[]);
        assert_eq!(v["type"], "peers", "{v}");
        if v == json!({"type": "peers", "phones": phones, "tablets": tablets}) {
            return;
        }
    }
}

fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::text(v.to_string())).unwrap();
}

#[test]
fn phones_and_tablet_talk_through_the_relay() {
    let f = Fixture::start("prop-relay", |_| {});
    let mut tablet = connect(f.addr, "field-42", "tablet").unwrap();
    let w = next(&mut tablet, &["peers"]);
    assert_eq!(
        (w["type"].as_str(), w["role"].as_str(), w.get("hand")),
        (Some("welcome"), Some("tablet"), None)
    );
    let mut phone = connect(f.addr, "field-42", "phone").unwrap();
    let w = next(&mut phone, &["peers"]);
    assert_eq!((w["role"].as_str(), w["hand"].as_u64()), (Some("phone"), Some(0)));
    let phone_id = w["id"].as_u64().unwrap();
    peers(&mut tablet, 1, 1);

    // the phone's orientation reaches the tablet stamped (what it claimed is overwritten)
    send(
        &mut phone,
        json!({"type": "orientation", "q": [0, 0, 0.38268343, 0.92387953], "at": 123.5, "hand": 7, "from": 99}),
    );
    let m = next(&mut tablet, &["peers"]);
    assert_eq!(m["type"], "orientation");
    assert_eq!(m["q"], json!([0, 0, 0.38268343, 0.92387953]));
    assert_eq!(
        (m["from"].as_u64(), m["hand"].as_u64(), m["role"].as_str()),
        (Some(phone_id), Some(0), Some("phone"))
    );
    // the tablet's answer reaches the phone, not the tablet itself
    send(&mut tablet, json!({"type": "drawn", "seq": 1}));
    let m = next(&mut phone, &["peers"]);
    assert_eq!(
        (m["type"].as_str(), m["role"].as_str(), m.get("hand")),
        (Some("drawn"), Some("tablet"), None)
    );

    // ping → pong with the server's clock (ms since the epoch)
    send(&mut phone, json!({"type": "ping", "t": 5.25}));
    let p = next(&mut phone, &["peers"]);
    assert_eq!(p["t"], json!(5.25));
    let now =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_secs_f64()
            * 1000.0;
    assert!((p["server"].as_f64().unwrap() - now).abs() < 5_000.0, "{p}");

    // a second phone is hand 1; a third is refused; the first leaving frees hand 0
    let mut second = connect(f.addr, "field-42", "phone").unwrap();
    assert_eq!(next(&mut second, &["peers"])["hand"].as_u64(), Some(1));
    match connect(f.addr, "field-42", "phone") {
        Err(tungstenite::Error::Http(r)) => assert_eq!(r.status().as_u16(), 409),
        other => panic!("a third phone: {:?}", other.map(|_| ())),
    }
    peers(&mut tablet, 2, 1);
    phone.close(None).unwrap();
    while phone.read().is_ok() {}
    peers(&mut tablet, 1, 1);
    let mut again = connect(f.addr, "field-42", "phone").unwrap();
    assert_eq!(next(&mut again, &["peers"])["hand"].as_u64(), Some(0));

    // another session hears nothing of this one
    let mut other = connect(f.addr, "other-session", "tablet").unwrap();
    next(&mut other, &["peers"]);
    send(&mut again, json!({"type": "orientation", "q": [0, 0, 0, 1]}));
    assert_eq!(next(&mut tablet, &["peers"])["type"], "orientation");
    other.get_ref().set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    loop {
        match other.read() {
            Ok(Message::Text(t)) => {
                assert!(t.as_str().contains("\"peers\""), "other session got {t}")
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
}

#[test]
fn the_relay_refuses_what_it_does_not_relay() {
    let f = Fixture::start("prop-refuse", |_| {});
    // bad names, a bad role, a plain GET
    for (target, status) in [
        ("/api/prop/ab", 400),
        ("/api/prop/has%20space", 400),
        ("/api/prop/okay-1?role=drone", 400),
        ("/api/prop/okay-1", 426),
    ] {
        let r = get(f.addr, target);
        assert_eq!(r.status, status, "{target}: {}", r.text());
        assert!(!r.error().is_empty());
    }
    // not JSON: closed with 1008
    let mut ws = connect(f.addr, "refuse-1", "phone").unwrap();
    next(&mut ws, &["peers"]);
    ws.send(Message::text("hello")).unwrap();
    let closed = loop {
        match ws.read() {
            Ok(Message::Close(Some(c))) => break c,
            Ok(_) => {}
            Err(e) => panic!("no close frame: {e}"),
        }
    };
    assert_eq!(u16::from(closed.code), 1008);
    // too long: the connection ends
    let mut ws = connect(f.addr, "refuse-1", "phone").unwrap();
    next(&mut ws, &["peers"]);
    let big = json!({"type": "orientation", "pad": "x".repeat(4096)});
    let _ = ws.send(Message::text(big.to_string()));
    let ended = loop {
        match ws.read() {
            Ok(Message::Close(_)) | Err(_) => break true,
            Ok(_) => {}
        }
    };
    assert!(ended);

    // the QR code of the phone page: an SVG for a matching address, an error otherwise
    let r = get(
        f.addr,
        "/api/prop/refuse-1/qr.svg?url=http%3A%2F%2F192.168.1.20%3A8080%2Fprop%2Frefuse-1",
    );
    assert_eq!(r.status, 200);
    assert_eq!(r.header("content-type"), Some("image/svg+xml"));
    assert!(r.text().contains("<svg"));
    let r = get(f.addr, "/api/prop/refuse-1/qr.svg?url=javascript%3Aalert(1)%2Fprop%2Frefuse-1");
    assert_eq!(r.status, 400);
}
