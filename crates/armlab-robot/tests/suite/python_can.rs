//! The socketcand framing against an independent implementation: python-can's socketcand
//! client (installed into `.venv-robot/` by `scripts/setup.d/40-robot.sh`) talks to armlab's
//! socketcand server with the simulated arm behind it, on 127.0.0.1.

use armlab_robot::clock::RealClock;
use armlab_robot::protocol::MOVER6_SCALING;
use armlab_robot::sim::{self, SimArm};
use armlab_robot::transport::socketcand::SocketcandServer;
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const SCRIPT: &str = r#"
import json, sys, can
port = int(sys.argv[1])
bus = can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="can0")
def exchange(arb, data, n):
    bus.send(can.Message(arbitration_id=arb, data=bytes(data), is_extended_id=False))
    got = []
    while len(got) < n:
        m = bus.recv(5.0)
        if m is None:
            raise SystemExit("timed out waiting for a reply")
        got.append({"id": m.arbitration_id, "ext": m.is_extended_id, "data": m.data.hex()})
    return got
out = {}
out["ping"] = exchange(0x10, [0x01, 0xCC], 3)
out["enable"] = exchange(0x50, [0x01, 0x09], 2)
# Set joint 5 to 501 ticks (0x1F5): python-can writes the bytes unpadded, '14 0 0 0 1 f5 1 0'.
out["position"] = exchange(0x50, [0x14, 0x00, 0x00, 0x00, 0x01, 0xF5, 0x01, 0x00], 1)
bus.shutdown()
print(json.dumps(out))
"#;

fn venv_python() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.venv-robot/bin/python")
}

#[test]
fn python_can_socketcand_client_talks_to_the_sim_server() {
    if Command::new("python3").arg("--version").output().is_err() {
        // scripts/test.sh runs the setup first and sets this: there python-can must be present.
        assert!(
            std::env::var_os("ARMLAB_REQUIRE_PEERS").is_none(),
            "python3 is not installed (scripts/setup.d/40-robot.sh failed?)"
        );
        eprintln!("\n\n*** SKIPPED: python3 is not installed, so the socketcand framing was NOT checked against python-can ***\n");
        return;
    }
    let py = venv_python();
    assert!(
        py.exists(),
        "python3 is installed but {} is missing: run scripts/setup.d/40-robot.sh (scripts/test.sh does)",
        py.display()
    );
    let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
    let port = server.local_addr().unwrap().port();
    let arm = Arc::new(Mutex::new(SimArm::referenced_at([0.0; 6])));
    let stop = Arc::new(AtomicBool::new(false));
    let t = {
        let (arm, stop) = (arm.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut conn = server.accept(Duration::from_secs(20)).unwrap();
            sim::serve(&arm, &mut conn, &RealClock::new(), &stop).unwrap()
        })
    };
    let out = Command::new(&py)
        .arg("-c")
        .arg(SCRIPT)
        .arg(port.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python-can failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    stop.store(true, Ordering::Relaxed);
    t.join().unwrap();

    // Ping to joint 1: reply on 0x11, ack on 0x12, status on 0x13, all 11-bit.
    let ping = v["ping"].as_array().unwrap();
    let ids: Vec<u64> = ping.iter().map(|m| m["id"].as_u64().unwrap()).collect();
    assert_eq!(ids, vec![0x11, 0x12, 0x13]);
    assert!(ping.iter().all(|m| m["ext"] == false));
    // Reply ERR 04 (not enabled), position 0, TS (time, any), x 00, DIN 80 (referenced).
    let r = ping[0]["data"].as_str().unwrap();
    assert_eq!(r.len(), 16, "{r}");
    assert_eq!(&r[..10], "0400000000");
    assert_eq!(&r[12..], "0080");
    assert_eq!(ping[1]["data"], "01cc");
    // 24000 mV = 5DC0, motor 30 C = 1E, board 28 C = 1C.
    assert_eq!(ping[2]["data"], "12005dc01e1c");
    // Enable joint 5: reply (no errors, 500 ticks = 0x1F4 = its offset, referenced) and ack.
    let en = v["enable"].as_array().unwrap();
    assert_eq!(en[0]["id"], 0x51);
    assert_eq!(&en[0]["data"].as_str().unwrap()[..10], "00000001f4");
    assert_eq!(en[1]["data"], "0109");
    // The unpadded position command arrived intact: joint 5's setpoint is 501 ticks.
    let a = arm.lock().unwrap();
    let want = MOVER6_SCALING[4].to_rad(501);
    assert!(
        (a.joint(5).setpoint_rad - want).abs() < 1e-12,
        "{}",
        a.dump()
    );
    assert_eq!(a.joint(5).last_counter, Some(1));
    assert_eq!(a.frames_rejected(), 0, "{}", a.dump());
}
