//! The server's bounds under a bounded load test on loopback (issue 30, item 8): unfinished
//! headers time out, connections past the bound are refused at once and the server keeps
//! serving, a WebSocket page that goes silent gives the one-page slot up, a store export past
//! the hour is not playable, and the `Host` header is taken once and must match an
//! absolute-form target. Every loop is bounded in count and time; only 127.0.0.1 is used.

use armlab_view::{ServerLimits, ViewOptions, Viewer};
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;

/// Short bounds, so the test sees them pass within seconds.
fn limits() -> ServerLimits {
    ServerLimits {
        header_timeout: Duration::from_millis(500),
        max_connections: 16,
        ws_idle_timeout: Duration::from_millis(900),
        ws_send_timeout: Duration::from_millis(500),
    }
}

async fn start(limits: ServerLimits) -> SocketAddr {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let v = Viewer::bind(
        model,
        ViewOptions {
            port: 0,
            label: "mover6".into(),
            limits,
            ..ViewOptions::default()
        },
    )
    .await
    .unwrap();
    let addr = v.local_addr();
    tokio::spawn(v.serve(std::future::pending()));
    addr
}

/// Sends `raw` and reads the reply to its end (bounded by 10 s).
async fn raw(addr: SocketAddr, raw: &str) -> String {
    let mut s = TcpStream::connect(addr).await.unwrap();
    s.write_all(raw.as_bytes()).await.unwrap();
    let mut out = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(10), s.read_to_end(&mut out)).await;
    String::from_utf8_lossy(&out).into_owned()
}

async fn get(addr: SocketAddr) -> String {
    raw(
        addr,
        &format!("GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"),
    )
    .await
}

/// Whether the server closed `s` (a read returns end of stream or an error) within `within`.
async fn closed_within(s: &mut TcpStream, within: Duration) -> bool {
    let mut buf = [0u8; 512];
    let until = Instant::now() + within;
    while Instant::now() < until {
        match tokio::time::timeout(Duration::from_millis(100), s.read(&mut buf)).await {
            Ok(Ok(0)) | Ok(Err(_)) => return true,
            _ => {}
        }
    }
    false
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unfinished_headers_time_out_and_a_flood_is_refused_at_once() {
    let addr = start(limits()).await;
    // 16 connections with unfinished headers fill every slot.
    let mut slow = Vec::new();
    for _ in 0..16 {
        let mut s = TcpStream::connect(addr).await.unwrap();
        s.write_all(b"GET / HTTP/1.1\r\nHost: ").await.unwrap();
        slow.push(s);
    }
    tokio::time::sleep(Duration::from_millis(50)).await;
    // 40 more are answered 503 at once and closed: the flood holds no descriptors.
    let t0 = Instant::now();
    for _ in 0..40 {
        let r = get(addr).await;
        assert!(r.starts_with("HTTP/1.1 503"), "{r:.80}");
        assert!(r.contains("too many connections"), "{r}");
    }
    assert!(t0.elapsed() < Duration::from_secs(10));
    // The unfinished ones are closed after the 500 ms header timeout...
    for s in &mut slow {
        assert!(closed_within(s, Duration::from_secs(5)).await);
    }
    // ... and a normal request is served again.
    let r = get(addr).await;
    assert!(r.starts_with("HTTP/1.1 200"), "{r:.80}");
    // A kept-alive connection that sends nothing more is closed after the timeout too.
    let mut idle = TcpStream::connect(addr).await.unwrap();
    idle.write_all(format!("GET /app.css HTTP/1.1\r\nHost: {addr}\r\n\r\n").as_bytes())
        .await
        .unwrap();
    assert!(closed_within(&mut idle, Duration::from_secs(5)).await);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_page_gives_the_slot_up() {
    let addr = start(limits()).await;
    // A page that completes the WebSocket handshake and then never reads or sends.
    let (silent, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(100)).await;
    // Meanwhile another is busy...
    let (mut second, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .unwrap();
    let first = tokio::time::timeout(Duration::from_secs(5), second.next())
        .await
        .unwrap()
        .unwrap()
        .unwrap();
    let v: Value = serde_json::from_str(first.to_text().unwrap()).unwrap();
    assert_eq!(v["code"], "busy");
    drop(second);
    // ... but within the idle timeout (0.9 s) plus a ping period the silent one is closed,
    // and a new page is welcome. Bounded: 20 tries, 10 s.
    let t0 = Instant::now();
    let mut welcomed = false;
    for _ in 0..20 {
        tokio::time::sleep(Duration::from_millis(500)).await;
        let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
            .await
            .unwrap();
        let m = tokio::time::timeout(Duration::from_secs(5), ws.next())
            .await
            .unwrap()
            .unwrap()
            .unwrap();
        let v: Value = serde_json::from_str(m.to_text().unwrap()).unwrap();
        if v["type"] == "welcome" {
            welcomed = true;
            // This page answers pings (tungstenite does so while it reads): it stays.
            let until = Instant::now() + Duration::from_secs(2);
            while Instant::now() < until {
                match tokio::time::timeout(Duration::from_millis(200), ws.next()).await {
                    Ok(Some(Ok(Message::Close(_)))) | Ok(None) => {
                        panic!("a page that reads was closed")
                    }
                    _ => {}
                }
            }
            ws.send(Message::Text(json!({"type": "ping"}).to_string().into()))
                .await
                .unwrap();
            break;
        }
        if t0.elapsed() > Duration::from_secs(10) {
            break;
        }
    }
    assert!(welcomed, "the silent page still holds the slot");
    drop(silent);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_host_header_is_taken_once_and_checked_against_the_target() {
    let addr = start(ServerLimits::default()).await;
    let two = raw(
        addr,
        &format!(
            "GET / HTTP/1.1\r\nHost: {addr}\r\nHost: evil.example\r\nConnection: close\r\n\r\n"
        ),
    )
    .await;
    assert!(!two.starts_with("HTTP/1.1 200"), "{two:.80}");
    let foreign = raw(
        addr,
        &format!("GET http://evil.example/ HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"),
    )
    .await;
    assert!(foreign.starts_with("HTTP/1.1 403"), "{foreign:.120}");
    assert!(foreign.contains("evil.example"), "{foreign}");
    let own = raw(
        addr,
        &format!("GET http://{addr}/ HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"),
    )
    .await;
    assert!(own.starts_with("HTTP/1.1 200"), "{own:.80}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn numbers_in_errors_are_short_and_long_exports_are_not_playable() {
    let addr = start(ServerLimits::default()).await;
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .unwrap();
    // welcome, scene, state
    for _ in 0..3 {
        ws.next().await.unwrap().unwrap();
    }
    for req in [
        json!({"type": "set_config", "q": [1e308, 0, 0, 0, 0, 0]}),
        json!({"type": "set_weights", "weights": [1e308, 1, 1, 1, 1, 1]}),
        json!({"type": "store_export", "seconds_per_step": 1e308}),
        json!({"type": "drag", "position": [1e200, 1e200, 0], "quaternion": [1, 0, 0, 0]}),
    ] {
        let e = ask(&mut ws, req.clone()).await;
        assert_eq!(e["type"], "error", "{req}: {e}");
        let m = e["message"].as_str().unwrap();
        assert!(m.len() < 200 && !m.contains("0000000000"), "{req}: {m}");
        let words: Vec<&str> = m.split(|c: char| !c.is_alphanumeric()).collect();
        assert!(!words.contains(&"inf"), "{req}: {m}");
    }
    // Two configurations at an hour a step: two hours, past what `robot follow` plays.
    for _ in 0..2 {
        let r = ask(&mut ws, json!({"type": "store_add"})).await;
        assert_ne!(r["type"], "error", "{r}");
    }
    let ex = ask(
        &mut ws,
        json!({"type": "store_export", "seconds_per_step": 3600.0}),
    )
    .await;
    assert_eq!(ex["type"], "export");
    assert_eq!(ex["duration_s"], 7200.0);
    assert_eq!(ex["playable"], false);
    let ex = ask(
        &mut ws,
        json!({"type": "store_export", "seconds_per_step": 1800.0}),
    )
    .await;
    assert_eq!(ex["playable"], true);
}

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Sends a request and returns its reply (backend status messages skipped).
async fn ask(ws: &mut Ws, v: Value) -> Value {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
    loop {
        let m = tokio::time::timeout(Duration::from_secs(10), ws.next())
            .await
            .unwrap()
            .unwrap()
            .unwrap();
        if let Message::Text(t) = m {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] != "backend" {
                return v;
            }
        }
    }
}
