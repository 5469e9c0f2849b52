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
    start_with(&[])
}

fn start_with(extra: &[&str]) -> Sim {
    let mut child = Process::new(BIN)
        .args(["sim", "--listen", "127.0.0.1:0", "--json"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    out.read_line(&mut line).unwrap();
    // Keep reading: the sim prints its state after each client, and a closed stdout would
    // end it.
    std::thread::spawn(move || {
        let mut sink = Vec::new();
        let _ = out.read_to_end(&mut sink);
    });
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

/// The bounded load test of issue 30: eight clients that finish the handshake and go silent
/// fill every served place, and clients that connect and never shake hands keep coming; a
/// real client is still served once the silent ones pass the idle timeout, and the silent
/// ones see their streams end. Loopback only; every loop bounded in count and time.
#[test]
fn silent_clients_give_their_places_up() {
    let sim = start_with(&["--idle-timeout-ms", "1500"]);
    let t0 = Instant::now();
    let silent: Vec<SocketcandClient> = (0..8)
        .map(|_| SocketcandClient::connect(&sim.addr, "can0", Duration::from_secs(3)).unwrap())
        .collect();
    // Full: a ninth is refused at once with an error element (the sim counts a client as
    // served just after its handshake: give it a moment).
    std::thread::sleep(Duration::from_millis(100));
    let mut ninth = TcpStream::connect(&sim.addr).unwrap();
    ninth
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let mut buf = Vec::new();
    let _ = ninth.read_to_end(&mut buf);
    assert!(
        String::from_utf8_lossy(&buf).contains("too many clients"),
        "{}",
        String::from_utf8_lossy(&buf)
    );
    // Twelve clients that never shake hands, reconnecting, for two seconds (bounded).
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let addr = sim.addr.clone();
    let s2 = stop.clone();
    let churn = std::thread::spawn(move || {
        let mut opened = 0usize;
        let until = Instant::now() + Duration::from_secs(2);
        while Instant::now() < until && !s2.load(std::sync::atomic::Ordering::SeqCst) {
            let conns: Vec<TcpStream> = (0..12)
                .filter_map(|_| TcpStream::connect(&addr).ok())
                .collect();
            opened += conns.len();
            std::thread::sleep(Duration::from_millis(300));
            drop(conns);
        }
        opened
    });
    // The silent ones pass the 1.5 s idle timeout and are dropped: a real client gets in
    // within a few seconds despite the churn.
    let deadline = Instant::now() + Duration::from_secs(15);
    let served = loop {
        if let Ok(mut c) = SocketcandClient::connect(&sim.addr, "can0", Duration::from_secs(2)) {
            let f = CanFrame::new(ids::command(1), &Command::Ping.encode()).unwrap();
            c.send(&f).unwrap();
            let until = Instant::now() + Duration::from_secs(3);
            let mut acked = false;
            while Instant::now() < until && !acked {
                if let Ok(Some(r)) = c.recv(Duration::from_millis(200)) {
                    acked = r.id() == ids::ack(1);
                }
            }
            if acked {
                break true;
            }
        }
        if Instant::now() > deadline {
            break false;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    let opened = churn.join().unwrap();
    assert!(
        served,
        "no client served within 15 s (churn opened {opened})"
    );
    assert!(t0.elapsed() < Duration::from_secs(30));
    // Each silent client's stream was closed by the sim.
    for mut c in silent {
        let mut closed = false;
        let until = Instant::now() + Duration::from_secs(5);
        while Instant::now() < until && !closed {
            closed = c.recv(Duration::from_millis(200)).is_err();
        }
        assert!(closed, "a silent client is still connected");
    }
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
    let e = fails(&["sim", "--idle-timeout-ms", "10"]);
    assert!(
        e.contains("--idle-timeout-ms") && e.contains("100..=3600000"),
        "{e}"
    );
    let e = fails(&["sim", "--degrees", "--start", "0,0,0,0,0,400"]);
    assert!(e.contains("joint 6") && e.contains("deg"), "{e}");
}
