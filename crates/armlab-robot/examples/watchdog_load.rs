//! Diagnostic for issue 30, item 15: a driver recovering from a watchdog trip over socketcand
//! TCP, with the machine loaded, and where the time goes.
//!
//! A sim (50 ms watchdog) serves on loopback; a first driver moves and is dropped mid-move (its
//! connection closes as a SIGKILLed process's would), the watchdog trips; a second driver
//! resets, enables and moves home, as `armlab robot move --config home` does. Both ends log
//! every position command per joint: the driver when it sends it, the sim when it handles it.
//! The largest gap between two commands to one joint on each side says whether the driver
//! sent late (its cycle missed the deadline) or the sim handled late, and the fault's reply
//! says whether a stale frame was read.
//!
//! `cargo run --release -p armlab-robot --example watchdog_load -- [RUNS] [HOGS]` (HOGS busy
//! threads beside it; run a build at the same time for a loaded machine).

use armlab_robot::clock::{Clock, RealClock};
use armlab_robot::driver::{Driver, DriverConfig, Interrupt};
use armlab_robot::protocol::{CanFrame, Command};
use armlab_robot::sim::{self, SimArm, SimConfig};
use armlab_robot::transport::socketcand::{SocketcandClient, SocketcandServer};
use armlab_robot::transport::Transport;
use armlab_robot::Result;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// (time, joint) of every position command seen on one side.
type Log = Arc<Mutex<Vec<(Duration, usize)>>>;

/// A transport that logs the position commands it sends (driver side) or receives (sim side).
struct Logged<T> {
    inner: T,
    clock: RealClock,
    log: Log,
}

fn position_joint(f: &CanFrame) -> Option<usize> {
    match Command::from_frame(f) {
        Ok((j, Command::SetPosition { .. })) => Some(j),
        _ => None,
    }
}

impl<T: Transport> Transport for Logged<T> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        if let Some(j) = position_joint(frame) {
            self.log.lock().unwrap().push((self.clock.now(), j));
        }
        self.inner.send(frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        let r = self.inner.recv(timeout)?;
        if let Some(f) = &r {
            if let Some(j) = position_joint(f) {
                self.log.lock().unwrap().push((self.clock.now(), j));
            }
        }
        Ok(r)
    }
    fn describe(&self) -> String {
        self.inner.describe()
    }
}

/// The largest gap between two position commands to one joint, and the joint, in `log` from
/// `from` on.
fn worst_gap(log: &Log, from: Duration) -> (Duration, usize) {
    let log = log.lock().unwrap();
    let mut last = [None::<Duration>; 7];
    let mut worst = (Duration::ZERO, 0);
    for &(t, j) in log.iter().filter(|(t, _)| *t >= from) {
        if let Some(p) = last[j] {
            if t - p > worst.0 {
                worst = (t - p, j);
            }
        }
        last[j] = Some(t);
    }
    worst
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let runs = args.first().copied().unwrap_or(6);
    let hogs = args.get(1).copied().unwrap_or(2);
    let stop_hogs = Arc::new(AtomicBool::new(false));
    let hog_threads: Vec<_> = (0..hogs)
        .map(|_| {
            let s = stop_hogs.clone();
            std::thread::spawn(move || {
                let mut x = 0u64;
                while !s.load(Ordering::Relaxed) {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                    std::hint::black_box(x);
                }
            })
        })
        .collect();
    let mut failures = 0;
    for run in 0..runs {
        let clock = RealClock::new();
        let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
        let addr = server.local_addr().unwrap().to_string();
        let arm = Arc::new(Mutex::new(SimArm::referenced_with(
            [0.0; 6],
            SimConfig::mover6(),
        )));
        let sim_log: Log = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let server_thread = {
            let (arm, stop, sim_log, clock) = (arm.clone(), stop.clone(), sim_log.clone(), clock);
            std::thread::spawn(move || {
                for _ in 0..2 {
                    let Ok(conn) = server.accept(Duration::from_secs(10)) else {
                        continue;
                    };
                    let mut conn = Logged {
                        inner: conn,
                        clock,
                        log: sim_log.clone(),
                    };
                    let _ = sim::serve(&arm, &mut conn, &clock, &stop);
                }
            })
        };
        let drv_log: Log = Arc::default();
        let connect = |log: &Log| {
            let link = SocketcandClient::connect(&addr, "can0", Duration::from_secs(5)).unwrap();
            Driver::connect(
                Logged {
                    inner: link,
                    clock,
                    log: log.clone(),
                },
                clock,
                DriverConfig::mover6(),
            )
        };
        // The first driver: a move, dropped after 0.3 s (a SIGKILL closes its socket).
        {
            let mut d = connect(&drv_log).unwrap();
            d.reset_and_enable().unwrap();
            let t0 = clock.now();
            let plan = d.plan_move_to(&[0.5, 0.3, 0.3, 0.0, 0.0, 0.0]).unwrap();
            let _ = d.execute_interruptible(&plan, &mut |_| {
                if clock.now() - t0 > Duration::from_millis(300) {
                    std::ops::ControlFlow::Break(Interrupt::Hold)
                } else {
                    std::ops::ControlFlow::Continue(())
                }
            });
        }
        std::thread::sleep(Duration::from_millis(200));
        // The second: as `armlab robot move --config home`.
        let from = clock.now();
        let mut d = connect(&drv_log).unwrap();
        let s = d.status().unwrap();
        let faults = s.faults();
        if !faults.is_empty() || !s.all_enabled() {
            d.reset_and_enable().unwrap();
        }
        let r = d.move_to(&[0.0; 6], &mut |_| {});
        let (dg, dj) = worst_gap(&drv_log, from);
        let (sg, sj) = worst_gap(&sim_log, from);
        let tripped = {
            let a = arm.lock().unwrap();
            (1..=6)
                .filter_map(|j| a.joint(j).watchdog_tripped_at_s.map(|t| (j, t)))
                .collect::<Vec<_>>()
        };
        match &r {
            Ok(_) => println!(
                "run {run}: ok; worst gap driver {dg:?} (joint {dj}), sim {sg:?} (joint {sj})"
            ),
            Err(e) => {
                failures += 1;
                println!(
                    "run {run}: FAILED {e}; worst gap driver {dg:?} (joint {dj}), sim {sg:?} (joint {sj}); trips {tripped:?}"
                )
            }
        }
        drop(d);
        stop.store(true, Ordering::SeqCst);
        let _ = server_thread.join();
    }
    stop_hogs.store(true, Ordering::SeqCst);
    for h in hog_threads {
        let _ = h.join();
    }
    println!("{failures} of {runs} runs failed");
}
