//! One page's WebSocket session: the greeting (`welcome`, the binary `scene`, `state`), then
//! requests in, replies and backend status out. One page at a time: a second gets a `busy`
//! error and is closed, and the first keeps its session. Every bad message gets an `error`
//! reply and the session goes on.

use crate::error::ViewError;
use crate::protocol::{self as p, RateLimiter};
use crate::server::App;
use axum::extract::ws::{CloseFrame, Message, WebSocket};
use serde_json::{json, Value};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Instant;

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

async fn send_json(ws: &mut WebSocket, v: &Value) -> bool {
    ws.send(Message::Text(v.to_string().into())).await.is_ok()
}

/// Runs a session to its end (the page closes, or the connection fails).
pub async fn run(mut ws: WebSocket, app: Arc<App>) {
    if app
        .page_open
        .compare_exchange(false, true, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        let e = json!({
            "type": "error", "code": "busy", "id": null,
            "message": "another page is already connected to this viewer: close it first (one page at a time)",
        });
        let _ = send_json(&mut ws, &e).await;
        let _ = ws
            .send(Message::Close(Some(CloseFrame {
                code: 1008,
                reason: "another page is connected".into(),
            })))
            .await;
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
            let _ = send_json(&mut ws, &error_json(&e, None)).await;
            return;
        }
    };
    if !send_json(&mut ws, &welcome).await
        || ws
            .send(Message::Binary(app.scene.clone().into()))
            .await
            .is_err()
        || !send_json(&mut ws, &state).await
    {
        return;
    }
    let mut backend_rx = app.backend.as_ref().map(|b| b.subscribe());
    let mut limiter = RateLimiter::new(p::MAX_MESSAGES_PER_SECOND, p::RATE_BURST);
    // At most one rate-limit error per second, so a flood does not become a reply flood.
    let mut last_rate_error: Option<Instant> = None;
    loop {
        let msg = tokio::select! {
            m = ws.recv() => m,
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
                        if !send_json(&mut ws, &v).await {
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
                if !send_json(&mut ws, &error_json(&e, None)).await {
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
                if !send_json(&mut ws, &error_json(&e, None)).await {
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
            if !send_json(&mut ws, r).await {
                return;
            }
        }
    }
}
