//! A simulated Mover6 behind a socketcand server on an ephemeral loopback port, as
//! `armlab sim` runs it, in a thread of the test: the viewer's `--backend socketcand:...`
//! talks to it over TCP, the test reads the arm's true joints directly, and
//! [`SimServer::kill`] ends it mid-session (the connection and the listening socket close, so
//! the viewer's reconnects are refused).

#![allow(dead_code)]

use armlab_robot::clock::RealClock;
use armlab_robot::sim::{self, SimArm, SimConfig};
use armlab_robot::spec::TransportSpec;
use armlab_robot::transport::socketcand::SocketcandServer;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A referenced arm at `q` (radians) whose joints' communication watchdog is 1 s instead of
/// the modules' 50 ms: the driver feeds it every cycle, but on a shared, loaded 2-core machine
/// a 50 ms stall between two TCP frames is common and would stop a move half way.
pub fn patient_arm(q: [f64; 6]) -> SimArm {
    SimArm::referenced_with(
        q,
        SimConfig {
            watchdog: Duration::from_secs(1),
            ..SimConfig::mover6()
        },
    )
}

/// The running server and its arm.
pub struct SimServer {
    /// The simulated arm (true joint angles in radians through `positions()`).
    pub arm: Arc<Mutex<SimArm>>,
    /// `socketcand:127.0.0.1:PORT` for the viewer.
    pub spec: TransportSpec,
    addr: std::net::SocketAddr,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl SimServer {
    /// Starts the server with `arm` (e.g. `SimArm::referenced_at(q)`).
    pub fn start(arm: SimArm) -> SimServer {
        let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
        let addr = server.local_addr().unwrap();
        let arm = Arc::new(Mutex::new(arm));
        let stop = Arc::new(AtomicBool::new(false));
        let (a, s) = (arm.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let clock = RealClock::new();
            // As `armlab sim`: one client at a time, again after one leaves (a driver that
            // timed out on a loaded machine reconnects), until killed; the listening socket
            // closes when the thread ends.
            while !s.load(Ordering::SeqCst) {
                if let Ok(mut conn) = server.accept(Duration::from_secs(5)) {
                    if s.load(Ordering::SeqCst) {
                        break;
                    }
                    let _ = sim::serve(&a, &mut conn, &clock, &s);
                }
            }
        });
        SimServer {
            arm,
            spec: TransportSpec::Socketcand {
                host: addr.ip().to_string(),
                port: addr.port(),
            },
            addr,
            stop,
            thread: Some(thread),
        }
    }

    /// The arm's true joints, radians.
    pub fn positions(&self) -> [f64; 6] {
        self.arm.lock().unwrap().positions()
    }

    /// Kills the server mid-session: the viewer's connection drops and nothing listens on
    /// the port any more. Returns once it is gone.
    pub fn kill(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wake an `accept` waiting for a client.
        let _ = std::net::TcpStream::connect(self.addr);
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
    }
}

impl Drop for SimServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}
