//! The prop relay: `GET /api/prop/{session}?role=tablet|phone` upgrades to a WebSocket that
//! joins the session `{session}`; every text message a member sends reaches every other member
//! of the session, with the sender's `from` (its number in the session) and, for a phone, its
//! `hand` (0 for the first phone, which drives B, 1 for the second, which drives A) added. The
//! tablet page and the phones of the thesis's tangible mode talk through it (web/src/prop/).
//!
//! What the relay itself answers, to one member only:
//! - `{"type":"welcome","id":N,"role":…,"hand":H}` when it joins (`hand` for phones);
//! - `{"type":"pong","t":T,"server":S}` to `{"type":"ping","t":T}` (`S`: the server's clock in
//!   milliseconds since the UNIX epoch), from which each member estimates its clock's offset to
//!   the server's, so a phone's event time and a tablet's frame time can be compared;
//! - `{"type":"peers","phones":P,"tablets":T}`, to everyone, when a member joins or leaves.
//!
//! Limits: session names of 4 to 64 characters `[A-Za-z0-9_-]`; at most [`MAX_PHONES`] phones
//! and [`MAX_MEMBERS`] members per session and [`MAX_SESSIONS`] sessions; messages of at most
//! [`MAX_MESSAGE`] bytes, JSON objects only (a member sending anything else is closed with
//! 1008, "policy violation"). A member that does not keep up loses messages rather than
//! holding the others back: its queue keeps [`QUEUE`] messages (the latest orientation is
//! what matters). Binary frames are refused the same way. Nothing is stored.
use crate::api::reply::json_error;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::extract::FromRequestParts;
use axum::extract::Request;
use axum::response::Response;
use serde_json::{json, Map, Value};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;

pub const MAX_PHONES: usize = 2;
pub const MAX_MEMBERS: usize = 8;
pub const MAX_SESSIONS: usize = 1024;
pub const MAX_MESSAGE: usize = 2048;
pub const QUEUE: usize = 64;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Tablet,
    Phone,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Tablet => "tablet",
            Role::Phone => "phone",
        }
    }
}

struct Member {
    role: Role,
    hand: Option<usize>,
    queue: mpsc::Sender<String>,
}

#[derive(Default)]
struct Session {
    members: HashMap<u64, Member>,
    next: u64,
}

impl Session {
    fn counts(&self) -> Value {
        let phones = self.members.values().filter(|m| m.role == Role::Phone).count();
        json!({"type": "peers", "phones": phones, "tablets": self.members.len() - phones})
    }

    fn broadcast(&self, text: &str, except: Option<u64>) {
        for (id, m) in &self.members {
            if Some(*id) != except {
                // a full queue drops this message for that member only
                let _ = m.queue.try_send(text.to_string());
            }
        }
    }
}

/// The sessions of the prop relay.
#[derive(Clone, Default)]
pub struct PropHub {
    sessions: Arc<Mutex<HashMap<String, Session>>>,
}

/// The session name of a `/api/prop/…` path, if it is one.
pub fn session_of(path: &str) -> Option<&str> {
    path.strip_prefix("/api/prop/")
}

fn valid_session(s: &str) -> bool {
    (4..=64).contains(&s.len())
        && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

fn now_ms() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64() * 1000.0)
}

impl PropHub {
    /// Answers `GET /api/prop/{session}`: the upgrade, or a JSON error.
    pub async fn respond(&self, session: &str, req: Request) -> Response {
        if !valid_session(session) {
            return json_error(400, "a prop session is 4 to 64 characters of A-Z a-z 0-9 _ -");
        }
        let role = match req
            .uri()
            .query()
            .unwrap_or("")
            .split('&')
            .find_map(|kv| kv.strip_prefix("role="))
        {
            Some("tablet") => Role::Tablet,
            Some("phone") | None => Role::Phone,
            Some(other) => {
                return json_error(400, &format!("role {other:?}: tablet or phone"));
            }
        };
        let (mut parts, _body) = req.into_parts();
        let ws = match WebSocketUpgrade::from_request_parts(&mut parts, &()).await {
            Ok(ws) => ws,
            Err(_) => {
                return json_error(
                    426,
                    "this is a WebSocket endpoint: connect with Upgrade: websocket",
                );
            }
        };
        let (id, hand, rx) = match self.join(session, role) {
            Ok(j) => j,
            Err(why) => return json_error(409, &why),
        };
        let hub = self.clone();
        let session = session.to_string();
        ws.max_message_size(MAX_MESSAGE).max_frame_size(MAX_MESSAGE).on_upgrade(
            move |socket| async move {
                hub.run(&session, id, role, hand, rx, socket).await;
                hub.leave(&session, id);
            },
        )
    }

    /// Adds a member (refused when the session or the relay is full).
    fn join(
        &self,
        session: &str,
        role: Role,
    ) -> Result<(u64, Option<usize>, mpsc::Receiver<String>), String> {
        let mut all = self.sessions.lock().unwrap_or_else(|e| e.into_inner());
        if !all.contains_key(session) && all.len() >= MAX_SESSIONS {
            return Err(format!("the relay holds {MAX_SESSIONS} sessions already"));
        }
        let s = all.entry(session.to_string()).or_default();
        if s.members.len() >= MAX_MEMBERS {
            return Err(format!("session {session} has {MAX_MEMBERS} members already"));
        }
        let hand = match role {
            Role::Tablet => None,
            Role::Phone => {
                let taken: Vec<usize> = s.members.values().filter_map(|m| m.hand).collect();
                match (0..MAX_PHONES).find(|h| !taken.contains(h)) {
                    Some(h) => Some(h),
                    None => {
                        return Err(format!("session {session} has {MAX_PHONES} phones already"))
                    }
                }
            }
        };
        let (queue, rx) = mpsc::channel(QUEUE);
        let id = s.next;
        s.next += 1;
        s.members.insert(id, Member { role, hand, queue });
        s.broadcast(&s.counts().to_string(), None);
        Ok((id, hand, rx))
    }

    fn leave(&self, session: &str, id: u64) {
        let mut all = self.sessions.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = all.get_mut(session) {
            s.members.remove(&id);
            if s.members.is_empty() {
                all.remove(session);
            } else {
                s.broadcast(&s.counts().to_string(), None);
            }
        }
    }

    fn relay(&self, session: &str, id: u64, text: &str) {
        let all = self.sessions.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = all.get(session) {
            s.broadcast(text, Some(id));
        }
    }

    async fn run(
        &self,
        session: &str,
        id: u64,
        role: Role,
        hand: Option<usize>,
        mut rx: mpsc::Receiver<String>,
        mut socket: WebSocket,
    ) {
        let mut welcome = json!({"type": "welcome", "id": id, "role": role.name()});
        if let Some(h) = hand {
            welcome["hand"] = json!(h);
        }
        if socket.send(Message::Text(welcome.to_string().into())).await.is_err() {
            return;
        }
        loop {
            tokio::select! {
                incoming = socket.recv() => {
                    let text = match incoming {
                        Some(Ok(Message::Text(t))) => t,
                        Some(Ok(Message::Ping(_) | Message::Pong(_))) => continue,
                        Some(Ok(Message::Binary(_))) => return refuse(socket, "binary frames are not relayed").await,
                        Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                    };
                    let Ok(Value::Object(mut msg)) = serde_json::from_str::<Value>(text.as_str()) else {
                        return refuse(socket, "a message is a JSON object").await;
                    };
                    if msg.get("type").and_then(Value::as_str) == Some("ping") {
                        let pong = json!({"type": "pong", "t": msg.get("t").cloned().unwrap_or(Value::Null), "server": now_ms()});
                        if socket.send(Message::Text(pong.to_string().into())).await.is_err() {
                            return;
                        }
                        continue;
                    }
                    stamp(&mut msg, id, role, hand);
                    self.relay(session, id, &Value::Object(msg).to_string());
                }
                out = rx.recv() => {
                    let Some(text) = out else { return };
                    if socket.send(Message::Text(text.into())).await.is_err() {
                        return;
                    }
                }
            }
        }
    }
}

/// The sender's number, role and hand on a relayed message (overwriting what it claimed).
fn stamp(msg: &mut Map<String, Value>, id: u64, role: Role, hand: Option<usize>) {
    msg.insert("from".into(), json!(id));
    msg.insert("role".into(), json!(role.name()));
    match hand {
        Some(h) => msg.insert("hand".into(), json!(h)),
        None => msg.remove("hand"),
    };
}

async fn refuse(mut socket: WebSocket, why: &'static str) {
    let _ = socket.send(Message::Close(Some(CloseFrame { code: 1008, reason: why.into() }))).await;
}
