//! `armlab sim` and `armlab robot` as two processes over socketcand on 127.0.0.1.

use crate::common;
use common::{fails, json};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, ChildStderr, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_armlab");

/// A running `armlab sim`, killed on drop.
struct Sim {
    child: Child,
    addr: String,
    stdout: BufReader<ChildStdout>,
}

impl Sim {
    fn start() -> Sim {
        // The 50 ms watchdog itself is tested on a virtual clock (driver_sim.rs); between two
        // processes on a shared, loaded 2-core machine a 50 ms scheduling stall is common, so
        // these tests give the watchdog 250 ms.
        let mut child = Command::new(BIN)
            .args([
                "sim",
                "--listen",
                "127.0.0.1:0",
                "--json",
                "--watchdog-ms",
                "250",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let v: Value = serde_json::from_str(&line).unwrap();
        let addr = v["listening"].as_str().unwrap().to_string();
        Sim {
            child,
            addr,
            stdout,
        }
    }

    /// The state the sim prints when a client disconnects.
    fn next_state(&mut self) -> Value {
        let mut line = String::new();
        self.stdout.read_line(&mut line).unwrap();
        serde_json::from_str(&line).unwrap()
    }

    fn transport(&self) -> String {
        format!("socketcand:{}", self.addr)
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn robot(sim: &Sim, args: &[&str]) -> Value {
    let transport = sim.transport();
    let mut all = vec!["robot", "--transport", &transport, "--json"];
    all.extend_from_slice(args);
    json(&all)
}

fn flange(q: &[f64]) -> nalgebra::Vector3<f64> {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let t = model
        .get_transform(&mut model.workspace(), q, "link6", None)
        .unwrap();
    nalgebra::Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

const MAX_DEG_S: [f64; 6] = [30.0, 30.0, 30.0, 30.0, 40.0, 100.0];

#[test]
fn move_across_two_processes_then_kill_the_driver_mid_move() {
    let sim = Sim::start();
    let s = robot(&sim, &["status"]);
    assert_eq!(s["joints"].as_array().unwrap().len(), 6);
    assert_eq!(s["joints"][0]["errors"], 4, "not enabled at start");

    // A move at full speed across processes: ends within a tick, never faster than rated.
    let target_deg = [12.0, -8.0, 10.0, 15.0, -10.0, 25.0];
    let cfg = target_deg.map(|d: f64| d.to_string()).join(",");
    let m = robot(
        &sim,
        &["--speed", "1", "move", "--config", &cfg, "--degrees"],
    );
    let q = f64s(&m["final_config"]);
    let target: Vec<f64> = target_deg.iter().map(|d| d.to_radians()).collect();
    for i in 0..6 {
        // Joints 5 and 6 have 1024 ticks per turn: 0.35 deg.
        assert!(
            (q[i] - target[i]).abs() < 0.4f64.to_radians(),
            "joint {}",
            i + 1
        );
    }
    let dp = (flange(&q) - flange(&target)).norm();
    assert!(dp < 1e-3, "flange error {dp} m");
    // Measured speeds over 200 ms windows: one tick of rounding (1.8 deg/s on the 1024-tick
    // wrist joints) and the timing jitter of two processes on a loaded machine (10 %) on top
    // of the rated maximum. The exact per-cycle check runs in-process (driver_sim.rs).
    let peak = f64s(&m["peak_speed_deg_s"]);
    for i in 0..6 {
        let tick = if i >= 4 { 360.0 / 1024.0 } else { 0.0005 };
        assert!(
            peak[i] <= MAX_DEG_S[i] * 1.1 + tick / 0.2,
            "joint {} peaked at {} deg/s",
            i + 1,
            peak[i]
        );
    }
    // Joint 4 (15 deg, the longest at 30 deg/s) did get near its maximum.
    assert!(peak[3] > 20.0, "{peak:?}");

    // A long move of joint 1 (100 deg at 15 deg/s: ~7 s), killed after 20 %.
    let mut child = Command::new(BIN)
        .args(["robot", "--transport", &sim.transport()])
        .args(["move", "--config", "100,0,0,0,0,0", "--degrees"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr: ChildStderr = child.stderr.take().unwrap();
    let mut lines = BufReader::new(stderr).lines();
    let t0 = Instant::now();
    let mut seen = Vec::new();
    loop {
        let line = match lines.next() {
            Some(l) => l.unwrap(),
            None => panic!("driver ended early: {seen:?}"),
        };
        seen.push(line.clone());
        if let Some(p) = line.strip_prefix("progress") {
            let pct: f64 = p.trim().split('%').next().unwrap().trim().parse().unwrap();
            if pct >= 20.0 {
                break;
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "no progress");
    }
    child.kill().unwrap(); // SIGKILL: no goodbye, the sockets just close
    child.wait().unwrap();
    // Past the 250 ms watchdog.
    std::thread::sleep(Duration::from_millis(400));
    let s1 = robot(&sim, &["status"]);
    let j1 = &s1["joints"][0];
    let p1 = j1["position_deg"].as_f64().unwrap();
    assert!(p1 > 15.0 && p1 < 60.0, "stopped mid-way, at {p1} deg");
    for j in s1["joints"].as_array().unwrap() {
        assert_eq!(
            j["errors"].as_u64().unwrap() & 0x08,
            0x08,
            "watchdog on joint {}",
            j["joint"]
        );
    }
    std::thread::sleep(Duration::from_millis(300));
    let s2 = robot(&sim, &["status"]);
    assert_eq!(
        s1["joints"][0]["raw_ticks"], s2["joints"][0]["raw_ticks"],
        "the arm does not drift"
    );

    // The next move resets the watchdog error and completes.
    let m = robot(&sim, &["--speed", "1", "move", "--config", "0,0,0,0,0,0"]);
    assert!(f64s(&m["final_config"]).iter().all(|q| q.abs() < 0.01));
}

fn read_element(s: &mut TcpStream) -> String {
    let mut out = Vec::new();
    let mut b = [0u8; 1];
    while !out.ends_with(b">") {
        s.read_exact(&mut b).unwrap();
        out.push(b[0]);
    }
    String::from_utf8(out).unwrap().trim().to_string()
}

#[test]
fn garbage_over_tcp_does_not_crash_the_sim() {
    let mut sim = Sim::start();
    let mut s = TcpStream::connect(&sim.addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    assert_eq!(read_element(&mut s), "< hi >");
    s.write_all(b"< open can0 >").unwrap();
    assert_eq!(read_element(&mut s), "< ok >");
    s.write_all(b"< rawmode >").unwrap();
    assert_eq!(read_element(&mut s), "< ok >");
    // Truncated frames (CAN and socketcand), unknown commands, nonsense.
    s.write_all(b"< send 010 3 14 00 >< send 010 2 14 00 >< send 010 1 01 >")
        .unwrap();
    s.write_all(b"< send 010 2 01 77 >\x00\xff garbage < send 999 1 00 >")
        .unwrap();
    s.write_all(b"< send 010 2 01 CC >").unwrap();
    let reply = read_element(&mut s);
    // < frame 011 SECONDS.MICROS 04 00000000 TS 00 80 >: not enabled, 0 ticks, referenced.
    let toks: Vec<&str> = reply.split_whitespace().collect();
    assert_eq!(toks[..3], ["<", "frame", "011"], "{reply}");
    assert!(
        toks[4].starts_with("0400000000") && toks[4].ends_with("0080"),
        "{reply}"
    );
    drop(s);
    // The sim counted and named every bad frame: 3 truncated or bad DLC, 1 unknown code,
    // 1 garbage, 1 extended id.
    let state = sim.next_state();
    assert_eq!(state["frames_rejected"], 6, "{state}");
    let why = state["recent_rejections"].to_string();
    for w in [
        "DLC 3 but 2",
        "set joint position",
        "truncated control command",
        "01 77",
        "garbage",
        "extended",
    ] {
        assert!(why.contains(w), "{w}: {why}");
    }
    // The sim still serves a proper client, which sees a healthy arm.
    let st = robot(&sim, &["status"]);
    assert_eq!(st["joints"][0]["errors"], 4);
}

#[test]
fn bad_transports_are_one_line_errors() {
    for (t, want) in [
        ("socketcand:127.0.0.1:1", "connecting to socketcand"),
        (
            "bogus",
            "expected sim, socketcan:IFACE or socketcand:HOST:PORT",
        ),
        ("socketcan:nosuchcan0", "nosuchcan0"),
    ] {
        let err = fails(&["robot", "--transport", t, "status"]);
        assert!(err.contains(want), "{t}: {err}");
    }
}

#[test]
fn virtual_time_sim_moves_and_refuses() {
    let out = Command::new(BIN)
        .args(["robot", "--virtual-time", "--json", "move", "--config"])
        .args(["20,10,-10,30,15,-40", "--degrees"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let q = f64s(&v["final_config_deg"]);
    assert!(
        (q[0] - 20.0).abs() < 0.01 && (q[5] + 40.0).abs() < 0.4,
        "{q:?}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("progress 100.0%"));
    let err = fails(&[
        "robot",
        "--virtual-time",
        "move",
        "--config",
        "0,70,0,0,0,0",
        "--degrees",
    ]);
    assert!(
        err.contains("joint 2 to 70.000 deg is outside its limits [-50, 60]"),
        "{err}"
    );
}

#[test]
fn move_to_an_ik_target_from_the_cli() {
    use armlab::spatial::{tform2eul, EulerSequence};
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let q_true = [0.4, 0.3, -0.5, 0.6, 0.5, -0.3];
    let t = model
        .get_transform(&mut model.workspace(), &q_true, "link6", None)
        .unwrap();
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), i.e. ZYX Euler angles [yaw, pitch, roll].
    let e = tform2eul(&t, EulerSequence::ZYX);
    let pose = [t[(0, 3)], t[(1, 3)], t[(2, 3)], e[2], e[1], e[0]]
        .map(|x| format!("{x:.12}"))
        .join(",");
    let v = json(&[
        "robot",
        "--virtual-time",
        "--json",
        "move",
        "--target",
        &pose,
    ]);
    let q = f64s(&v["final_config"]);
    let reached = model
        .get_transform(&mut model.workspace(), &q, "link6", None)
        .unwrap();
    let dp = (reached.fixed_view::<3, 1>(0, 3) - t.fixed_view::<3, 1>(0, 3)).norm();
    assert!(dp < 1e-3, "{dp} m");
    let r = reached.fixed_view::<3, 3>(0, 0).transpose() * t.fixed_view::<3, 3>(0, 0);
    let angle = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    assert!(angle < 0.5f64.to_radians(), "{angle} rad");
    // Position-only, and an unreachable target (2 m away) is a one-line error.
    let v = json(&[
        "robot",
        "--virtual-time",
        "--json",
        "move",
        "--target",
        "0.25,0.1,0.3",
    ]);
    let p = f64s(&v["flange_position"]);
    let d = ((p[0] - 0.25).powi(2) + (p[1] - 0.1).powi(2) + (p[2] - 0.3).powi(2)).sqrt();
    assert!(d < 1e-3, "{p:?}");
    let err = fails(&["robot", "--virtual-time", "move", "--target", "2,0,0"]);
    assert!(err.contains("IK found no configuration"), "{err}");
}

#[test]
fn follow_a_trajectory_file_and_refuse_a_too_fast_one() {
    let dir = std::env::temp_dir().join(format!("armlab-robot-follow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ok = dir.join("ok.json");
    // Joint 1 to 0.2 rad in 1 s (11.5 deg/s), joint 6 to -0.5 rad by 2 s.
    std::fs::write(
        &ok,
        r#"[{"time_s": 1.0, "q": [0.2, 0, 0, 0, 0, 0]}, {"time_s": 2.0, "q": [0.2, 0, 0, 0, 0, -0.5]}]"#,
    )
    .unwrap();
    let ok = ok.to_str().unwrap();
    let v = json(&["robot", "--virtual-time", "--json", "follow", "--file", ok]);
    let q = f64s(&v["final_config"]);
    assert!(
        (q[0] - 0.2).abs() < 1e-4 && (q[5] + 0.5).abs() < 0.01,
        "{q:?}"
    );
    // 1 rad on joint 2 in 1 s is 57 deg/s (max 30): refused.
    let fast = dir.join("fast.json");
    std::fs::write(&fast, r#"[{"time_s": 1.0, "q": [0, 1.0, 0, 0, 0, 0]}]"#).unwrap();
    let err = fails(&[
        "robot",
        "--virtual-time",
        "follow",
        "--file",
        fast.to_str().unwrap(),
    ]);
    assert!(err.contains("refused: joint 2 at 57.296 deg/s"), "{err}");
    assert!(
        err.contains("between the current position and trajectory point 0"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An `armlab sim` over TCP that starts at `start` (radians).
fn sim_at(start: &[f64; 6]) -> Sim {
    let start = start.map(|x| x.to_string()).join(",");
    let mut child = Command::new(BIN)
        .args(["sim", "--listen", "127.0.0.1:0", "--json"])
        .args(["--watchdog-ms", "250", "--start", &start])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    let v: Value = serde_json::from_str(&line).unwrap();
    let addr = v["listening"].as_str().unwrap().to_string();
    Sim {
        child,
        addr,
        stdout,
    }
}

/// Distance of `p` from the segment `a`-`b`.
fn off_line(
    p: nalgebra::Vector3<f64>,
    a: nalgebra::Vector3<f64>,
    b: nalgebra::Vector3<f64>,
) -> f64 {
    let d = b - a;
    let u = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - a - d * u).norm()
}

/// `x,y,z,roll,pitch,yaw` (URDF rpy) of the flange at `q`.
fn flange_pose_arg(q: &[f64; 6]) -> String {
    use armlab::spatial::{tform2eul, EulerSequence};
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let t = model
        .get_transform(&mut model.workspace(), q, "link6", None)
        .unwrap();
    let e = tform2eul(&t, EulerSequence::ZYX);
    [t[(0, 3)], t[(1, 3)], t[(2, 3)], e[2], e[1], e[0]]
        .map(|x| format!("{x:.12}"))
        .join(",")
}

const QA: [f64; 6] = [0.4, 0.3, -0.5, 0.6, 0.5, -0.3];

#[test]
fn move_linear_keeps_the_flange_on_the_line_over_tcp_and_refuses_bad_lines() {
    let sim = sim_at(&QA);
    let transport = sim.transport();
    let a = flange(&QA);
    let b = a + nalgebra::Vector3::new(-0.03, 0.05, -0.06);
    let target = format!("{},{},{}", b.x, b.y, b.z);
    let out = Command::new(BIN)
        .args(["robot", "--transport", &transport, "--json", "--speed", "1"])
        .args(["move", "--linear", "--target", &target])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // The sim's reported joints, sampled every 0.1 s on the progress lines (degrees to 0.01:
    // 0.1 mm of flange at most), stay within 1 mm of the line.
    let mut sampled = 0;
    for line in err.lines().filter(|l| l.starts_with("progress")) {
        let inside = line.split("q=[").nth(1).unwrap().split(']').next().unwrap();
        let q: Vec<f64> = inside
            .split(',')
            .map(|x| x.trim().parse::<f64>().unwrap().to_radians())
            .collect();
        let q: [f64; 6] = q.try_into().unwrap();
        let d = off_line(flange(&q), a, b);
        assert!(d < 1e-3 + 1e-4, "{d} m off the line at {line}");
        sampled += 1;
    }
    assert!(sampled >= 5, "{err}");
    assert!(err.contains("straight line: 0.08"), "{err}");
    let p = f64s(&v["flange_position"]);
    let end = (nalgebra::Vector3::new(p[0], p[1], p[2]) - b).norm();
    assert!(end < 1e-3, "ends {end} m from the target");
    let here = f64s(&v["final_config"]);

    // Refused before moving, one line each: through the wrist singularity (to the pose with
    // q5 mirrored), and in 0.2 s (too fast, naming the joint and the speed it needs).
    let mut mirrored = QA;
    mirrored[4] = -QA[4];
    let e = fails(&[
        "robot",
        "--transport",
        &transport,
        "move",
        "--linear",
        "--target",
        &flange_pose_arg(&mirrored),
    ]);
    assert!(
        e.contains("refused: straight line: the line passes a singularity"),
        "{e}"
    );
    let back = format!("{},{},{}", a.x, a.y, a.z);
    let e = fails(&[
        "robot",
        "--transport",
        &transport,
        "move",
        "--linear",
        "--target",
        &back,
        "--duration",
        "0.2",
    ]);
    assert!(e.contains("refused: straight line: joint"), "{e}");
    assert!(e.contains("deg/s"), "{e}");
    // Out of reach: the arm stretches first (the elbow singularity).
    let e = fails(&[
        "robot",
        "--transport",
        &transport,
        "move",
        "--linear",
        "--target",
        "2,0,0.3",
    ]);
    assert!(e.contains("passes a singularity"), "{e}");
    // Nothing moved.
    let s = robot(&sim, &["status"]);
    for i in 0..6 {
        let q = s["joints"][i]["position_rad"].as_f64().unwrap();
        assert!((q - here[i]).abs() < 1e-2, "joint {} moved", i + 1);
    }
    // --linear needs --target; --duration needs --linear.
    fails(&["robot", "move", "--linear", "--config", "home"]);
    fails(&["robot", "move", "--config", "home", "--duration", "2"]);
}

#[test]
fn move_linear_out_of_the_limits_is_refused_over_tcp() {
    // Joint 1 at 125 deg, to the flange pose of 135 deg (limit 130), quintic timing.
    let mut q1 = QA;
    q1[0] = 125f64.to_radians();
    let mut q2 = q1;
    q2[0] = 135f64.to_radians();
    let sim = sim_at(&q1);
    let e = fails(&[
        "robot",
        "--transport",
        &sim.transport(),
        "move",
        "--linear",
        "--time-scaling",
        "quintic",
        "--target",
        &flange_pose_arg(&q2),
    ]);
    assert!(
        e.contains("refused: straight line: joint 1 leaves its limits"),
        "{e}"
    );
    assert!(e.contains("outside [-130.000, 130.000] deg"), "{e}");
}

#[test]
fn follow_the_output_of_armlab_traj() {
    let dir = std::env::temp_dir().join(format!("armlab-robot-traj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, times: &str| {
        let out = Command::new(BIN)
            .args(["traj", "quintic", "mover6", "--waypoints"])
            .args(["0,0,0,0,0,0;20,10,-10,0,5,30", "--degrees"])
            .args(["--times", times, "--samples", "31", "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let path = dir.join(name);
        std::fs::write(&path, &out.stdout).unwrap();
        path.to_str().unwrap().to_string()
    };
    // 3 s: joint 6 peaks at 15/8 * 30 / 3 = 18.75 deg/s (max 100), joint 1 at 12.5 (max 30).
    let ok = write("ok.json", "0,3");
    let v = json(&["robot", "--virtual-time", "--json", "follow", "--file", &ok]);
    let q = f64s(&v["final_config_deg"]);
    let want = [20.0, 10.0, -10.0, 0.0, 5.0, 30.0];
    for i in 0..6 {
        // Joints 5 and 6: 1024 ticks per turn (0.35 deg).
        assert!((q[i] - want[i]).abs() < 0.36, "joint {}: {q:?}", i + 1);
    }
    // In 0.5 s joint 1 would peak at 15/8 * 20 / 0.5 = 75 deg/s (max 30): refused.
    let fast = write("fast.json", "0,0.5");
    let err = fails(&["robot", "--virtual-time", "follow", "--file", &fast]);
    assert!(err.contains("refused: joint 1 at"), "{err}");
    assert!(err.contains("exceeds its maximum 30 deg/s"), "{err}");
    // Neither form: one line naming the file.
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"t": [1], "q": [[0, 0]]}"#).unwrap();
    let err = fails(&[
        "robot",
        "--virtual-time",
        "follow",
        "--file",
        bad.to_str().unwrap(),
    ]);
    assert!(
        err.contains("bad.json: invalid request: q[0] has 2 values"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
