//! One page's WebSocket session: the greeting (`welcome`, the binary `scene`, `state`), then
//! requests in, replies and backend status out. One page at a time: a second gets a `busy`
//! error and is closed, and the first keeps its session. Every bad message gets an `error`
//! reply and the session goes on.
//!
//! A page that goes silent gives the slot up: the server pings every third of
//! [`ServerLimits::ws_idle_timeout`](crate::ServerLimits) and closes the session when nothing
//! (no message, no pong) has arrived for that long; every send waits at most
//! `ws_send_timeout` for the page to take it (a client that never reads fills its buffers and
//! is closed).

use crate::error::ViewError;
use crate::protocol::{self as p, RateLimiter};
use crate::server::App;
use axum::extract::ws::{CloseFrame, Message, WebSocket};
use serde_json::{json, Value};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Releases the one-page slot when the session ends.
struct Slot(Arc<App>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.page_open.store(false, Ordering::SeqCst);
    }
}

fn error_json(e: &ViewError, id: Option<u64>) -> Value {
    let message = crate::protocol::escape_controls(&e.to_string());
    json!({"type": "error", "code": e.code(), "message": message, "id": id})
}

/// Sends one message, waiting at most `timeout` for the page to take it; false if it failed
/// or timed out (the session then ends).
async fn send(ws: &mut WebSocket, m: Message, timeout: Duration) -> bool {
    matches!(tokio::time::timeout(timeout, ws.send(m)).await, Ok(Ok(())))
}

async fn send_json(ws: &mut WebSocket, v: &Value, timeout: Duration) -> bool {
    send(ws, Message::Text(v.to_string().into()), timeout).await
}

/// Runs a session to its end (the page closes, or the connection fails).
pub async fn run(mut ws: WebSocket, app: Arc<App>) {
    let limits = app.limits;
    let st = limits.ws_send_timeout;
    if app
        .page_open
        .compare_exchange(false, true, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        let e = json!({
            "type": "error", "code": "busy", "id": null,
            "message": "another page is already connected to this viewer: close it first (one page at a time)",
        });
        let _ = send_json(&mut ws, &e, st).await;
        let close = Message::Close(Some(CloseFrame {
            code: 1008,
            reason: "another page is connected".into(),
        }));
        let _ = send(&mut ws, close, st).await;
        return;
    }
    let _slot = Slot(app.clone());
    let greeting = {
        let mut st = app.state.lock().unwrap_or_else(|e| e.into_inner());
        let w = st.welcome(app.backend.as_ref());
        st.state(None).map(|s| (w, s))
    };
    let (welcome, state) = match greeting {
        Ok(x) => x,
        Err(e) => {
            let _ = send_json(&mut ws, &error_json(&e, None), st).await;
            return;
        }
    };
    if !send_json(&mut ws, &welcome, st).await
        || !send(&mut ws, Message::Binary(app.scene.clone().into()), st).await
        || !send_json(&mut ws, &state, st).await
    {
        return;
    }
    let idle = limits.ws_idle_timeout;
    let mut ping = tokio::time::interval(idle / 3);
    ping.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    ping.tick().await;
    let mut last_heard = Instant::now();
    let mut backend_rx = app.backend.as_ref().map(|b| b.subscribe());
    let mut limiter = RateLimiter::new(p::MAX_MESSAGES_PER_SECOND, p::RATE_BURST);
    // At most one rate-limit error per second, so a flood does not become a reply flood.
    let mut last_rate_error: Option<Instant> = None;
    loop {
        let msg = tokio::select! {
            m = ws.recv() => {
                last_heard = Instant::now();
                m
            }
            _ = ping.tick() => {
                if last_heard.elapsed() >= idle {
                    let close = Message::Close(Some(CloseFrame {
                        code: 1001,
                        reason: "nothing received for the idle timeout".into(),
                    }));
                    let _ = send(&mut ws, close, st).await;
                    return;
                }
                if !send(&mut ws, Message::Ping(Vec::new().into()), st).await {
                    return;
                }
                continue;
            }
            changed = async {
                match backend_rx.as_mut() {
                    Some(rx) => rx.changed().await.map(|_| rx.borrow_and_update().clone()),
                    None => std::future::pending().await,
                }
            } => {
                match changed {
                    Ok(s) => {
                        let mut v = serde_json::to_value(&s).unwrap_or(Value::Null);
                        v["type"] = json!("backend");
                        if !send_json(&mut ws, &v, st).await {
                            return;
                        }
                    }
                    Err(_) => backend_rx = None,
                }
                continue;
            }
        };
        let text = match msg {
            None | Some(Err(_)) | Some(Ok(Message::Close(_))) => return,
            Some(Ok(Message::Ping(_) | Message::Pong(_))) => continue,
            Some(Ok(Message::Binary(b))) => {
                let e = ViewError::Malformed {
                    why: format!(
                        "binary message of {} bytes: requests are JSON text",
                        b.len()
                    ),
                };
                if !send_json(&mut ws, &error_json(&e, None), st).await {
                    return;
                }
                continue;
            }
            Some(Ok(Message::Text(t))) => t,
        };
        let now = Instant::now();
        if !limiter.allow(now) {
            if last_rate_error.is_none_or(|t| now.duration_since(t).as_secs_f64() >= 1.0) {
                last_rate_error = Some(now);
                let e = ViewError::RateLimited {
                    rate: p::MAX_MESSAGES_PER_SECOND,
                };
                if !send_json(&mut ws, &error_json(&e, None), st).await {
                    return;
                }
            }
            continue;
        }
        let replies = match p::parse(text.as_str()) {
            Err(e) => vec![error_json(&e, None)],
            Ok(env) => {
                let r = {
                    let mut st = app.state.lock().unwrap_or_else(|e| e.into_inner());
                    st.handle(env.request, app.backend.as_ref())
                };
                match r {
                    Ok(mut v) => {
                        if let (Some(first), Some(id)) = (v.first_mut(), env.id) {
                            first["id"] = json!(id);
                        }
                        v
                    }
                    Err(e) => vec![error_json(&e, env.id)],
                }
            }
        };
        for r in &replies {
            if !send_json(&mut ws, r, st).await {
                return;
            }
        }
    }
}
