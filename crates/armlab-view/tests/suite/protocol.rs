//! Protocol tests: a Rust WebSocket client (tokio-tungstenite) against the viewer on an
//! ephemeral loopback port, no browser. Poses are checked against armlab's own forward
//! kinematics, computed here independently of the server's replies.

use armlab::Model;
use armlab_robot::spec::TransportSpec;
use armlab_view::{ViewOptions, Viewer};
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

use crate::common;

type Ws = WebSocketStream<MaybeTlsStream<TcpStream>>;

fn mover6() -> Model {
    armlab::robots::mover6().unwrap().compile().unwrap()
}

async fn start(opts: ViewOptions) -> SocketAddr {
    let v = Viewer::bind(
        mover6(),
        ViewOptions {
            port: 0,
            label: "mover6".into(),
            ..opts
        },
    )
    .await
    .unwrap();
    let addr = v.local_addr();
    tokio::spawn(v.serve(std::future::pending()));
    addr
}

async fn connect_with(addr: SocketAddr, origin: Option<&str>) -> Result<Ws, String> {
    let mut req = format!("ws://{addr}/ws").into_client_request().unwrap();
    if let Some(o) = origin {
        req.headers_mut().insert("Origin", o.parse().unwrap());
    }
    tokio_tungstenite::connect_async(req)
        .await
        .map(|(ws, _)| ws)
        .map_err(|e| e.to_string())
}

async fn next(ws: &mut Ws) -> Message {
    tokio::time::timeout(Duration::from_secs(10), ws.next())
        .await
        .expect("no message within 10 s")
        .expect("connection ended")
        .expect("websocket error")
}

/// The next text message that is not a `backend` status.
async fn next_json(ws: &mut Ws) -> Value {
    loop {
        match next(ws).await {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                if v["type"] != "backend" {
                    return v;
                }
            }
            Message::Binary(_) | Message::Ping(_) | Message::Pong(_) => {}
            other => panic!("unexpected {other:?}"),
        }
    }
}

/// Connects and reads the greeting: welcome, the binary scene, the first state.
async fn open(addr: SocketAddr) -> (Ws, Value, Vec<u8>, Value) {
    let mut ws = connect_with(addr, Some(&format!("http://{addr}")))
        .await
        .unwrap();
    let welcome = next_json(&mut ws).await;
    assert_eq!(welcome["type"], "welcome");
    let scene = match next(&mut ws).await {
        Message::Binary(b) => b.to_vec(),
        other => panic!("expected the scene, got {other:?}"),
    };
    let state = next_json(&mut ws).await;
    assert_eq!(state["type"], "state");
    (ws, welcome, scene, state)
}

async fn request(ws: &mut Ws, v: Value) -> Value {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
    next_json(ws).await
}

async fn still_serving(ws: &mut Ws) {
    assert_eq!(request(ws, json!({"type": "ping"})).await["type"], "pong");
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn fk(model: &Model, q: &[f64], body: &str) -> armlab::spatial::Pose {
    let mut ws = model.workspace();
    *model
        .forward_kinematics(&mut ws, q)
        .unwrap()
        .pose(model.frame(body).unwrap())
}

/// `pose` message's row-major matrix against a pose: largest entry difference.
fn matrix_gap(rows: &Value, p: &armlab::spatial::Pose) -> f64 {
    let h = p.to_homogeneous();
    let mut gap: f64 = 0.0;
    for r in 0..4 {
        let row = nums(&rows[r]);
        for c in 0..4 {
            gap = gap.max((row[c] - h[(r, c)]).abs());
        }
    }
    gap
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn set_configuration_and_read_poses_against_fk() {
    let addr = start(ViewOptions::default()).await;
    let (mut ws, welcome, scene, _) = open(addr).await;
    assert_eq!(welcome["robot"], "mover6");
    assert_eq!(welcome["joints"].as_array().unwrap().len(), 6);
    assert_eq!(welcome["marker_body"], "link6");
    assert_eq!(welcome["closed_form"], true);
    assert_eq!(&scene[..4], b"ALVS");
    let model = mover6();
    let q = vec![0.3, -0.4, 0.5, 0.2, -0.6, 1.0];
    let st = request(&mut ws, json!({"type": "set_config", "q": q, "id": 5})).await;
    assert_eq!(st["type"], "state");
    assert_eq!(st["id"], 5);
    assert_eq!(nums(&st["q"]), q);
    // Every frame's column-major matrix is FK of its frame.
    let mut kws = model.workspace();
    let kin = model.forward_kinematics(&mut kws, &q).unwrap();
    for (i, f) in st["frames"].as_array().unwrap().iter().enumerate() {
        let h = kin.poses()[i].to_homogeneous();
        let got = nums(f);
        for (a, b) in got.iter().zip(h.as_slice()) {
            assert!((a - b).abs() < 1e-12, "frame {i}");
        }
    }
    let p = request(&mut ws, json!({"type": "get_pose", "body": "link4"})).await;
    assert_eq!(p["type"], "pose");
    assert!(matrix_gap(&p["matrix"], &fk(&model, &q, "link4")) < 1e-12);
    // Position and quaternion agree with the matrix.
    let t = fk(&model, &q, "link4");
    let pos = nums(&p["position"]);
    assert!((pos[0] - t.translation.x).abs() < 1e-12);
    let qu = nums(&p["quaternion"]);
    let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        qu[0], qu[1], qu[2], qu[3],
    ));
    assert!((r.to_rotation_matrix().matrix() - t.rotation.matrix()).norm() < 1e-12);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dragging_the_marker_lands_fk_on_the_marker_pose() {
    let addr = start(ViewOptions::default()).await;
    let (mut ws, _, _, _) = open(addr).await;
    let model = mover6();
    let q0 = vec![0.2, -0.3, 0.6, 0.1, 0.5, -0.2];
    request(&mut ws, json!({"type": "set_config", "q": q0})).await;
    // A nearby reachable pose, made by FK of another configuration.
    let q1: Vec<f64> = q0.iter().map(|x| x + 0.03).collect();
    let target = fk(&model, &q1, "link6");
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&target.rotation);
    let p = target.translation.vector;
    let st = request(
        &mut ws,
        json!({"type": "drag", "position": [p.x, p.y, p.z], "quaternion": [uq.w, uq.i, uq.j, uq.k]}),
    )
    .await;
    assert_eq!(st["ik"]["reached"], true, "{}", st["ik"]);
    let q = nums(&st["q"]);
    let got = fk(&model, &q, "link6");
    assert!((got.translation.vector - p).norm() < 1e-6);
    assert!((got.rotation.matrix() - target.rotation.matrix()).norm() < 1e-6);
    // The marker the page is sent is that FK too.
    assert!(matrix_gap(&st["marker"]["matrix"], &got) < 1e-12);
    // Every closed-form branch reaches the marker.
    let branches = st["branches"].as_array().unwrap();
    assert!(branches.len() >= 2);
    for b in branches {
        let g = fk(&model, &nums(&b["q"]), "link6");
        assert!((g.translation.vector - p).norm() < 1e-6);
    }
    // Taking a branch within limits puts the robot there.
    let k = branches
        .iter()
        .position(|b| b["within_limits"] == true)
        .unwrap();
    let st = request(&mut ws, json!({"type": "choose_branch", "index": k})).await;
    assert_eq!(nums(&st["q"]), nums(&branches[k]["q"]));

    // Another marker body and position-only weights: a link4 drag with LM.
    request(&mut ws, json!({"type": "set_marker_body", "body": "link4"})).await;
    let st = request(
        &mut ws,
        json!({"type": "set_weights", "weights": [0, 0, 0, 1, 1, 1]}),
    )
    .await;
    assert_eq!(st["marker"]["body"], "link4");
    let qa = nums(&st["q"]);
    let qb: Vec<f64> = qa.iter().map(|x| x - 0.05).collect();
    let t4 = fk(&model, &qb, "link4").translation.vector;
    let st = request(
        &mut ws,
        json!({"type": "drag", "position": [t4.x, t4.y, t4.z], "quaternion": [1, 0, 0, 0]}),
    )
    .await;
    assert_eq!(st["ik"]["reached"], true, "{}", st["ik"]);
    let got = fk(&model, &nums(&st["q"]), "link4").translation.vector;
    assert!((got - t4).norm() < 1e-6);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_gets_a_clear_error_and_the_server_keeps_serving() {
    let addr = start(ViewOptions::default()).await;
    let (mut ws, _, _, _) = open(addr).await;
    let cases: Vec<(String, &str, &str)> = vec![
        ("{not json".into(), "malformed", "not JSON"),
        (r#"{"type":"teleport"}"#.into(), "malformed", "teleport"),
        (
            r#"{"type":"set_config","q":[NaN,0,0,0,0,0]}"#.into(),
            "malformed",
            "not JSON",
        ),
        (
            r#"{"type":"set_config","q":[1e999,0,0,0,0,0]}"#.into(),
            "malformed",
            "number",
        ),
        (
            r#"{"type":"set_config","q":[0,0,0]}"#.into(),
            "out_of_range",
            "expected 6",
        ),
        (
            r#"{"type":"set_config","q":[0,9,0,0,0,0]}"#.into(),
            "out_of_range",
            "joint2",
        ),
        (
            r#"{"type":"set_weights","weights":[1,1,1,1,1,-2]}"#.into(),
            "out_of_range",
            "-2",
        ),
        (
            r#"{"type":"set_weights","weights":[0,0,0,0,0,0]}"#.into(),
            "kinematics",
            "",
        ),
        (
            r#"{"type":"drag","position":[500,0,0],"quaternion":[1,0,0,0]}"#.into(),
            "out_of_range",
            "more than",
        ),
        (
            r#"{"type":"drag","position":[0,0,0],"quaternion":[0,0,0,0]}"#.into(),
            "out_of_range",
            "norm",
        ),
        (
            r#"{"type":"set_marker_body","body":"nope"}"#.into(),
            "kinematics",
            "nope",
        ),
        // A name with a newline, echoed by the kinematics error: still one line.
        (
            r#"{"type":"set_marker_body","body":"no\npe"}"#.into(),
            "kinematics",
            "no\\npe",
        ),
        (
            r#"{"type":"choose_branch","index":99}"#.into(),
            "out_of_range",
            "no branch 99",
        ),
        (
            r#"{"type":"store_export"}"#.into(),
            "unavailable",
            "no stored",
        ),
        (
            r#"{"type":"store_export","seconds_per_step":-1}"#.into(),
            "out_of_range",
            "seconds_per_step",
        ),
        (
            format!(r#"{{"type":"ping","pad":"{}"}}"#, "x".repeat(40_000)),
            "too_large",
            "exceeds",
        ),
    ];
    for (text, code, needle) in cases {
        ws.send(Message::Text(text.clone().into())).await.unwrap();
        let e = next_json(&mut ws).await;
        assert_eq!(e["type"], "error", "{text:.60}: {e}");
        assert_eq!(e["code"], code, "{text:.60}: {e}");
        let msg = e["message"].as_str().unwrap();
        assert!(msg.contains(needle), "{text:.60}: {msg}");
        assert!(!msg.contains('\n'));
        still_serving(&mut ws).await;
    }
    // A binary request is refused too.
    ws.send(Message::Binary(vec![1, 2, 3].into()))
        .await
        .unwrap();
    assert_eq!(next_json(&mut ws).await["code"], "malformed");
    // Errors echo the request's id.
    let e = request(&mut ws, json!({"type": "store_goto", "index": 0, "id": 42})).await;
    assert_eq!(
        (e["code"].as_str(), e["id"].as_u64()),
        (Some("out_of_range"), Some(42))
    );

    // An unreachable pose: the best available one, said so, and the robot moved to it.
    let st = request(
        &mut ws,
        json!({"type": "drag", "position": [3.0, 0.0, 0.4], "quaternion": [1, 0, 0, 0]}),
    )
    .await;
    assert_eq!(st["ik"]["reached"], false);
    assert_eq!(st["ik"]["status"], "best available");
    assert!(st["ik"]["message"]
        .as_str()
        .unwrap()
        .contains("out of reach"));
    let q = nums(&st["q"]);
    let model = mover6();
    model.check_config(&q).unwrap();
    still_serving(&mut ws).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flood_is_rate_limited_and_served_again_after() {
    let addr = start(ViewOptions::default()).await;
    let (mut ws, _, _, _) = open(addr).await;
    for _ in 0..400 {
        ws.send(Message::Text(r#"{"type":"ping"}"#.into()))
            .await
            .unwrap();
    }
    let mut limited = 0;
    let mut pongs = 0;
    while limited + pongs < 400 {
        let v = match tokio::time::timeout(Duration::from_millis(500), ws.next()).await {
            Ok(Some(Ok(Message::Text(t)))) => serde_json::from_str::<Value>(t.as_str()).unwrap(),
            _ => break,
        };
        match v["type"].as_str() {
            Some("pong") => pongs += 1,
            Some("error") if v["code"] == "rate_limited" => limited += 1,
            _ => {}
        }
    }
    assert!(limited >= 1, "no rate-limit error ({pongs} pongs)");
    assert!(pongs < 400);
    tokio::time::sleep(Duration::from_millis(1100)).await;
    still_serving(&mut ws).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_page_at_a_time_and_foreign_origins_are_refused() {
    let addr = start(ViewOptions::default()).await;
    let (mut first, _, _, _) = open(addr).await;
    // A second page gets a clear error and is closed; the first keeps working.
    let mut second = connect_with(addr, None).await.unwrap();
    let e = next_json(&mut second).await;
    assert_eq!(e["code"], "busy");
    assert!(e["message"]
        .as_str()
        .unwrap()
        .contains("one page at a time"));
    assert!(matches!(next(&mut second).await, Message::Close(_)));
    still_serving(&mut first).await;
    // Another site's page cannot open the WebSocket.
    let e = connect_with(addr, Some("http://evil.example"))
        .await
        .unwrap_err();
    assert!(e.contains("403"), "{e}");
    let e = connect_with(addr, Some(&format!("http://localhost:{}0", addr.port())))
        .await
        .unwrap_err();
    assert!(e.contains("403"), "{e}");
    // After the first page closes, a new one is welcome.
    first.close(None).await.unwrap();
    drop(first);
    tokio::time::sleep(Duration::from_millis(200)).await;
    let (mut again, _, _, _) = open(addr).await;
    still_serving(&mut again).await;
}

async fn http_get(addr: SocketAddr, path: &str, host: &str) -> String {
    let mut s = TcpStream::connect(addr).await.unwrap();
    let req = format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n");
    s.write_all(req.as_bytes()).await.unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).await.unwrap();
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serves_only_its_own_page() {
    let addr = start(ViewOptions::default()).await;
    let host = addr.to_string();
    let page = http_get(addr, "/", &host).await;
    assert!(page.starts_with("HTTP/1.1 200"), "{page:.80}");
    assert!(page.contains("content-security-policy: default-src 'none'"));
    assert!(page.contains("<script src=\"/app.js\">"));
    // No external script or style: every src/href is a path on this server.
    for attr in ["src=\"", "href=\""] {
        for part in page.split(attr).skip(1) {
            assert!(part.starts_with('/'), "external {attr}{part:.40}");
        }
    }
    let js = http_get(addr, "/app.js", &host).await;
    assert!(js.starts_with("HTTP/1.1 200") && js.contains("webgl2"));
    assert!(!js.contains("import ") && !js.contains("http://") && !js.contains("https://"));
    for path in [
        "/etc/passwd",
        "/../Cargo.toml",
        "/robots/mover6.urdf",
        "/app.js/..",
    ] {
        let r = http_get(addr, path, &host).await;
        assert!(
            !r.starts_with("HTTP/1.1 200") || path == "/app.js/..",
            "{path}: {r:.60}"
        );
    }
    // A page under another name (DNS rebinding) is refused.
    let r = http_get(addr, "/", "evil.example:80").await;
    assert!(r.starts_with("HTTP/1.1 403"), "{r:.60}");
    let r = http_get(addr, "/", &format!("localhost:{}", addr.port())).await;
    assert!(r.starts_with("HTTP/1.1 200"), "{r:.60}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stored_configurations_round_trip_and_export() {
    let addr = start(ViewOptions::default()).await;
    let (mut ws, _, _, _) = open(addr).await;
    let qa = vec![0.1, 0.2, 0.3, 0.0, 0.1, 0.0];
    let qb = vec![-0.1, 0.0, 0.2, 0.3, -0.2, 0.4];
    for q in [&qa, &qb] {
        request(&mut ws, json!({"type": "set_config", "q": q})).await;
        request(&mut ws, json!({"type": "store_add"})).await;
    }
    let st = request(&mut ws, json!({"type": "store_goto", "index": 0})).await;
    assert_eq!(nums(&st["q"]), qa);
    assert_eq!(st["stored_cursor"], 0);
    let ex = request(
        &mut ws,
        json!({"type": "store_export", "seconds_per_step": 1.0}),
    )
    .await;
    assert_eq!(ex["type"], "export");
    assert_eq!(ex["playable"], true);
    // The format `armlab robot follow --file` reads.
    let traj: Vec<armlab_robot::driver::TrajectoryPoint> =
        serde_json::from_value(ex["trajectory"].clone()).unwrap();
    assert_eq!(traj[1].q.to_vec(), qb);
    assert_eq!((traj[0].time_s, traj[1].time_s), (1.0, 2.0));
    let st = request(&mut ws, json!({"type": "store_remove", "index": 0})).await;
    assert_eq!(st["stored"].as_array().unwrap().len(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_the_sim_backend_nothing_moves_without_allow_motion() {
    let addr = start(ViewOptions {
        backend: Some(TransportSpec::Sim),
        allow_motion: false,
        ..Default::default()
    })
    .await;
    let (mut ws, welcome, _, _) = open(addr).await;
    assert_eq!(welcome["backend"]["motion_allowed"], false);
    // Live joints arrive as `backend` messages.
    let status = loop {
        if let Message::Text(t) = next(&mut ws).await {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == "backend" && v["measured_q"].is_array() {
                break v;
            }
        }
    };
    assert_eq!(nums(&status["measured_q"]), vec![0.0; 6]);
    let q = [0.2, 0.1, 0.1, 0.0, 0.0, 0.0];
    let e = request(&mut ws, json!({"type": "backend_move", "q": q})).await;
    assert_eq!(e["code"], "motion_refused");
    assert!(e["message"].as_str().unwrap().contains("--allow-motion"));
    let e = request(
        &mut ws,
        json!({"type": "backend_jog", "velocity": [0.1, 0, 0, 0, 0, 0], "duration_s": 1.0}),
    )
    .await;
    assert_eq!(e["code"], "motion_refused");
    // Half a second later the arm still measures zero.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let later = loop {
        if let Message::Text(t) = next(&mut ws).await {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == "backend" && v["measured_q"].is_array() {
                break v;
            }
        }
    };
    assert_eq!(nums(&later["measured_q"]), vec![0.0; 6]);
    // Stop is always allowed; adopting the measured joints sets the viewer's configuration.
    assert_eq!(
        request(&mut ws, json!({"type": "backend_stop"})).await["type"],
        "accepted"
    );
    let st = request(&mut ws, json!({"type": "backend_adopt"})).await;
    assert_eq!(nums(&st["q"]), vec![0.0; 6]);
}

/// The next `backend` status for which `f` holds (other messages are skipped), within 10 s.
async fn backend_until(ws: &mut Ws, f: impl Fn(&Value) -> bool) -> Value {
    let t0 = std::time::Instant::now();
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "no such backend status"
        );
        if let Message::Text(t) = next(ws).await {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == "backend" && f(&v) {
                return v;
            }
        }
    }
}

fn close_to(v: &Value, q: &[f64], tol: f64) -> bool {
    v.as_array().is_some_and(|a| {
        a.len() == q.len()
            && a.iter()
                .zip(q)
                .all(|(x, y)| x.as_f64().is_some_and(|x| (x - y).abs() <= tol))
    })
}

/// How close measured joints come to the true ones: the encoders' tick (joints 5 and 6 are the
/// coarsest, about 2.5 mrad).
const TICK: f64 = 5e-3;

/// Where a test arm starts: away from zero, so "did not move" is not "reads zero".
const Q0: [f64; 6] = [0.1, -0.2, 0.3, 0.05, 0.2, -0.1];

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn without_allow_motion_the_arms_true_joints_do_not_change() {
    let sim = common::SimServer::start(common::patient_arm(Q0));
    let addr = start(ViewOptions {
        backend: Some(sim.spec.clone()),
        allow_motion: false,
        ..Default::default()
    })
    .await;
    let (mut ws, welcome, _, _) = open(addr).await;
    assert_eq!(welcome["backend"]["motion_allowed"], false);
    backend_until(&mut ws, |v| close_to(&v["measured_q"], &Q0, TICK)).await;
    for req in [
        json!({"type": "backend_move", "q": [0.4, 0.1, 0.1, 0.0, 0.0, 0.0]}),
        json!({"type": "backend_jog", "velocity": [0.3, 0.3, 0, 0, 0, 0], "duration_s": 2.0}),
    ] {
        let e = request(&mut ws, req).await;
        assert_eq!(e["code"], "motion_refused", "{e}");
    }
    tokio::time::sleep(Duration::from_millis(600)).await;
    // The simulated arm's own joints, read from the arm, not from the viewer: unchanged.
    assert_eq!(sim.positions(), Q0);
    still_serving(&mut ws).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_allow_motion_moves_reach_the_arm_and_refusals_are_shown() {
    // A referenced arm: "Move arm here" moves it to the viewer's configuration.
    let sim = common::SimServer::start(common::patient_arm(Q0));
    let addr = start(ViewOptions {
        backend: Some(sim.spec.clone()),
        allow_motion: true,
        ..Default::default()
    })
    .await;
    let (mut ws, welcome, _, _) = open(addr).await;
    assert_eq!(welcome["backend"]["motion_allowed"], true);
    backend_until(&mut ws, |v| v["connected"] == true).await;
    let target = [0.15, -0.15, 0.35, 0.05, 0.25, -0.05];
    let a = request(&mut ws, json!({"type": "backend_move", "q": target})).await;
    assert_eq!(a["what"], "backend_move", "{a}");
    backend_until(&mut ws, |v| {
        v["moving"] == false && close_to(&v["measured_q"], &target, TICK)
    })
    .await;
    let at = sim.positions();
    assert!(
        at.iter().zip(&target).all(|(a, b)| (a - b).abs() < TICK),
        "{at:?}"
    );

    // A driver that refuses: an arm that was never referenced. The refusal is the backend's
    // `last_error`, one line, and the arm does not move.
    let q1 = [0.0; 6];
    let sim2 = common::SimServer::start(armlab_robot::sim::SimArm::powered_on_at(
        q1,
        armlab_robot::sim::SimConfig::mover6(),
    ));
    let addr2 = start(ViewOptions {
        backend: Some(sim2.spec.clone()),
        allow_motion: true,
        ..Default::default()
    })
    .await;
    let (mut ws2, _, _, _) = open(addr2).await;
    backend_until(&mut ws2, |v| v["connected"] == true).await;
    let a = request(&mut ws2, json!({"type": "backend_move", "q": target})).await;
    assert_eq!(a["type"], "accepted", "{a}");
    let st = backend_until(&mut ws2, |v| v["last_error"].is_string()).await;
    let e = st["last_error"].as_str().unwrap();
    assert!(e.contains("refused by the driver"), "{e}");
    assert!(!e.contains('\n'));
    assert_eq!(sim2.positions(), q1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_backend_dying_mid_session_is_reported_and_the_server_keeps_serving() {
    let mut sim = common::SimServer::start(common::patient_arm(Q0));
    let addr = start(ViewOptions {
        backend: Some(sim.spec.clone()),
        allow_motion: true,
        ..Default::default()
    })
    .await;
    let (mut ws, _, _, _) = open(addr).await;
    backend_until(&mut ws, |v| {
        v["connected"] == true && close_to(&v["measured_q"], &Q0, TICK)
    })
    .await;
    sim.kill();
    // The page is told, in one line that names the backend.
    let lost = backend_until(&mut ws, |v| v["connected"] == false).await;
    assert!(lost["measured_q"].is_null());
    let e = lost["last_error"].as_str().unwrap();
    assert!(e.starts_with("lost socketcand at 127.0.0.1:"), "{e}");
    assert!(!e.contains('\n'));
    // The viewer keeps serving: poses, configurations, and motion requests refused clearly.
    still_serving(&mut ws).await;
    let q = [0.2, 0.1, 0.3, 0.0, 0.4, 0.0];
    let st = request(&mut ws, json!({"type": "set_config", "q": q})).await;
    assert_eq!(nums(&st["q"]), q);
    let e = request(&mut ws, json!({"type": "backend_adopt"})).await;
    assert_eq!(e["code"], "backend", "{e}");
    assert!(e["message"].as_str().unwrap().contains("not connected"));
    // Its reconnects are refused (nothing listens any more) and said so.
    let again = backend_until(&mut ws, |v| {
        v["last_error"]
            .as_str()
            .is_some_and(|e| e.starts_with("cannot connect to socketcand"))
    })
    .await;
    assert_eq!(again["connected"], false);
    still_serving(&mut ws).await;
}

/// The default marker body is the tool end: the Mover6 with a fixed frame welded to the base
/// and added last (the last body, as a URDF's `world` or `base` link often is) still puts the
/// marker on link6, the end of the longest chain of moving joints.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_default_marker_is_the_tool_end_not_a_frame_on_the_base() {
    let mut tree = armlab::robots::mover6().unwrap();
    let mut b = armlab::RigidBody::new("fixed_on_base").unwrap();
    b.set_joint(armlab::Joint::new("fixed_on_base_joint", armlab::JointType::Fixed).unwrap());
    tree.add_body(b, "base_link").unwrap();
    let model = tree.compile().unwrap();
    assert_eq!(
        model.frame_name(model.last_body().unwrap()),
        "fixed_on_base"
    );
    let v = Viewer::bind(
        model,
        ViewOptions {
            port: 0,
            label: "mover6+".into(),
            ..ViewOptions::default()
        },
    )
    .await
    .unwrap();
    let addr = v.local_addr();
    tokio::spawn(v.serve(std::future::pending()));
    let (_ws, welcome, _, _) = open(addr).await;
    assert_eq!(welcome["marker_body"], "link6");
}
