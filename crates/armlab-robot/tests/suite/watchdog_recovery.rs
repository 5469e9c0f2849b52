//! Issue 30, item 15, reproduced deterministically: recovery after a watchdog trip on a link
//! where every round trip is slow, as on a loaded machine.
//!
//! `examples/watchdog_load.rs` found the cause under real load: the driver's position commands
//! to a joint went out more than the modules' 50 ms apart (the driver's and the sim's logs
//! agree to the microsecond, and the sim's trip is genuine), i.e. the cycle missed its
//! deadline; no stale status frame was read after the reset. A cycle used to send the six
//! joints' commands one at a time, each waiting for its reply, so every round trip's delay
//! counted six times. Here each round trip costs [`LAG`] of virtual time (the link delivers a
//! reply that long after the request that caused it): six of them per cycle (60 ms) pass the
//! 50 ms watchdog on every cycle, one (10 ms) does not. The test fails with the old cycle and
//! passes with the pipelined one, on a virtual clock: no timing, no load, no flakiness.

use armlab_robot::clock::{Clock, ManualClock};
use armlab_robot::driver::{ControlFlow, Driver, DriverConfig, Interrupt};
use armlab_robot::protocol::CanFrame;
use armlab_robot::sim::{SimArm, SimLink};
use armlab_robot::transport::Transport;
use armlab_robot::Result;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What one round trip costs: the delay between a request going out and its reply arriving.
const LAG: Duration = Duration::from_millis(10);

/// A link to one simulated arm, shared by the drivers that connect to it in turn, on which
/// the first reply after a burst of requests arrives [`LAG`] later (a burst of requests and
/// their replies travel together, as on TCP or a CAN bus).
#[derive(Clone)]
struct SlowLink {
    link: Arc<Mutex<SimLink<ManualClock>>>,
    clock: ManualClock,
    turnaround: Arc<Mutex<bool>>,
}

impl Transport for SlowLink {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        *self.turnaround.lock().unwrap() = true;
        self.link.lock().unwrap().send(frame)
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        let mut t = self.turnaround.lock().unwrap();
        if *t {
            *t = false;
            let at = self.clock.now() + LAG;
            self.clock.sleep_until(at);
        }
        drop(t);
        self.link.lock().unwrap().recv(timeout)
    }

    fn describe(&self) -> String {
        "a simulated arm behind a slow link".into()
    }
}

#[test]
fn recovery_after_a_watchdog_trip_holds_on_a_slow_link() {
    let clock = ManualClock::new();
    let link = SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone());
    let arm = link.arm();
    let slow = SlowLink {
        link: Arc::new(Mutex::new(link)),
        clock: clock.clone(),
        turnaround: Arc::default(),
    };
    // The first session: a move, abandoned mid-way (as a SIGKILLed driver leaves it).
    {
        let mut d = Driver::connect(slow.clone(), clock.clone(), DriverConfig::mover6()).unwrap();
        d.reset_and_enable().unwrap();
        let plan = d.plan_move_to(&[0.4, 0.2, 0.2, 0.0, 0.0, 0.0]).unwrap();
        let mut cycles = 0;
        let r = d.execute_interruptible(&plan, &mut |_| {
            cycles += 1;
            if cycles == 10 {
                ControlFlow::Break(Interrupt::Hold)
            } else {
                ControlFlow::Continue(())
            }
        });
        assert!(
            r.is_ok(),
            "the first session's cycles fed the watchdog: {r:?}"
        );
    }
    // Nobody commands the arm for 200 ms: every joint's watchdog trips.
    let later = clock.now() + Duration::from_millis(200);
    clock.sleep_until(later);
    // The second session, as `armlab robot move --config home`: the faults are seen, reset,
    // the motors enabled, and the move must reach home on the same slow link.
    let mut d = Driver::connect(slow, clock.clone(), DriverConfig::mover6()).unwrap();
    let s = d.status().unwrap();
    assert!(
        s.faults().iter().any(|(_, b)| b.0 & 0x08 != 0),
        "the watchdog tripped: {s:?}"
    );
    d.reset_and_enable().unwrap();
    let r = d.move_to(&[0.0; 6], &mut |_| {});
    let a = arm.lock().unwrap();
    assert!(r.is_ok(), "{r:?}\n{}", a.dump());
    for j in 1..=6 {
        assert_eq!(a.joint(j).errors & 0x08, 0, "joint {j}: {}", a.dump());
        assert!(a.joint(j).position_rad.abs() < 2e-3, "{}", a.dump());
    }
}
