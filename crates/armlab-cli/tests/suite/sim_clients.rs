//! `armlab sim` serves several socketcand clients at once, a silent client locks nobody out,
//! and options that would make the sim unusable are refused with one line (issue 18).

use crate::common;
use armlab_robot::protocol::{ids, CanFrame, Command};
use armlab_robot::transport::socketcand::SocketcandClient;
use armlab_robot::transport::Transport;
use common::fails;
use std::io::{BufRead, BufReader, Read};
use std::net::TcpStream;
use std::process::{Child, Command as Process, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_armlab");

struct Sim {
    child: Child,
    addr: String,
}

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start() -> Sim {
    let mut child = Process::new(BIN)
        .args(["sim", "--listen", "127.0.0.1:0", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    let addr = v["listening"].as_str().unwrap().to_string();
    Sim { child, addr }
}

/// Connects a client and pings joint 1: the sim answers the ping with an acknowledgement.
fn ping(addr: &str) {
    let mut c = SocketcandClient::connect(addr, "can0", Duration::from_secs(3))
        .unwrap_or_else(|e| panic!("second client not served: {e}"));
    let f = CanFrame::new(ids::command(1), &Command::Ping.encode()).unwrap();
    c.send(&f).unwrap();
    let deadline = Instant::now() + Duration::from_secs(3);
    while Instant::now() < deadline {
        if let Some(r) = c.recv(Duration::from_millis(200)).unwrap() {
            if r.id() == ids::ack(1) {
                return;
            }
        }
    }
    panic!("no acknowledgement of the ping");
}

#[test]
fn a_client_silent_in_the_handshake_locks_nobody_out_and_is_dropped() {
    let sim = start();
    // Connects, reads nothing, says nothing.
    let mut silent = TcpStream::connect(&sim.addr).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let t0 = Instant::now();
    ping(&sim.addr);
    assert!(t0.elapsed() < Duration::from_secs(3));
    // The silent one is dropped after the 2 s handshake timeout: its stream ends (after the
    // greeting) within a few seconds.
    silent
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let mut buf = Vec::new();
    let t1 = Instant::now();
    silent.read_to_end(&mut buf).unwrap();
    assert!(t1.elapsed() < Duration::from_secs(5), "{:?}", t1.elapsed());
    assert!(String::from_utf8_lossy(&buf).contains("< hi >"));
}

#[test]
fn several_clients_are_served_at_once() {
    let sim = start();
    // Two clients that finished the handshake and stay connected, silent.
    let _a = SocketcandClient::connect(&sim.addr, "can0", Duration::from_secs(3)).unwrap();
    let _b = SocketcandClient::connect(&sim.addr, "can0", Duration::from_secs(3)).unwrap();
    // A third is served while they are connected.
    ping(&sim.addr);
}

#[test]
fn unusable_options_are_refused() {
    let e = fails(&["sim", "--watchdog-ms", "0"]);
    assert!(
        e.contains("--watchdog-ms") && e.contains("1..=60000"),
        "{e}"
    );
    fails(&["sim", "--watchdog-ms", "60001"]);
    // Joint 2 is limited to [-50, 60] deg (MOVER6_LIMITS_DEG), about [-0.87, 1.05] rad.
    let e = fails(&["sim", "--start", "0,3,0,0,0,0"]);
    assert!(
        e.contains("joint 2") && e.contains("outside its limits"),
        "{e}"
    );
    let e = fails(&["sim", "--degrees", "--start", "0,0,0,0,0,400"]);
    assert!(e.contains("joint 6") && e.contains("deg"), "{e}");
}
