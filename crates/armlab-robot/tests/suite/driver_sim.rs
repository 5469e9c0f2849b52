//! The driver against the simulated arm in one process.

use armlab_robot::clock::{Clock, ManualClock, RealClock};
use armlab_robot::driver::{ControlFlow, Driver, DriverConfig, Interrupt, Plan, TrajectoryPoint};
use armlab_robot::protocol::{CanFrame, Command, ErrorBits, MOVER6_SCALING};
use armlab_robot::sim::{self, SimArm, SimConfig, SimLink};
use armlab_robot::transport::{Transport, VirtualBus};
use armlab_robot::RobotError;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn deg(d: [f64; 6]) -> [f64; 6] {
    d.map(f64::to_radians)
}

fn lockstep(q: [f64; 6]) -> Driver<SimLink<ManualClock>, ManualClock> {
    on_sim(SimArm::referenced_at(q)).0
}

/// A driver connected to `arm` in lock-step on a virtual clock, the arm (to inspect or
/// disturb it) and the clock (to let time pass).
fn on_sim(
    arm: SimArm,
) -> (
    Driver<SimLink<ManualClock>, ManualClock>,
    Arc<Mutex<SimArm>>,
    ManualClock,
) {
    let clock = ManualClock::new();
    let link = SimLink::new(arm, clock.clone());
    let arm = link.arm();
    let d = Driver::connect(link, clock.clone(), DriverConfig::mover6()).unwrap();
    (d, arm, clock)
}

fn position_commands(log: &Arc<Mutex<Vec<CanFrame>>>) -> usize {
    log.lock()
        .unwrap()
        .iter()
        .filter(|f| matches!(Command::from_frame(f), Ok((_, Command::SetPosition { .. }))))
        .count()
}

/// The flange pose of the Mover6 model at `q`.
fn flange(q: &[f64; 6]) -> nalgebra::Matrix4<f64> {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    model.get_transform(&mut ws, q, "link6", None).unwrap()
}

/// Checks that consecutive measured samples never move a joint faster than its rated speed,
/// allowing one encoder tick for the rounding of each reported position.
fn assert_within_velocity_limits(report: &armlab_robot::driver::MotionReport, c: &DriverConfig) {
    for w in report.samples.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        assert!(dt > 0.0);
        for i in 0..6 {
            let dq = (w[1].measured[i] - w[0].measured[i]).abs();
            let allowed = c.max_velocity_rad_s[i] * dt + c.scaling[i].resolution_rad();
            assert!(
                dq <= allowed,
                "joint {} moved {dq} rad in {dt} s (allowed {allowed})",
                i + 1
            );
            // The commanded setpoints themselves never step faster than rated.
            let dc = (w[1].commanded[i] - w[0].commanded[i]).abs();
            assert!(dc <= c.max_velocity_rad_s[i] * dt * (1.0 + 1e-9) + 1e-12);
        }
    }
}

#[test]
fn move_to_a_configuration_ends_within_tolerance_and_never_too_fast() {
    for fraction in [1.0, 0.5] {
        let clock = ManualClock::new();
        let link = SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone());
        let arm = link.arm();
        let config = DriverConfig {
            speed_fraction: fraction,
            ..DriverConfig::mover6()
        };
        let mut d = Driver::connect(link, clock.clone(), config.clone()).unwrap();
        d.reset_and_enable().unwrap();
        let target = deg([100.0, -40.0, 60.0, -120.0, 50.0, 110.0]);
        let mut calls = 0;
        let mut last_fraction = 0.0;
        let report = d
            .move_to(&target, &mut |p| {
                calls += 1;
                assert!(p.fraction >= last_fraction);
                last_fraction = p.fraction;
            })
            .unwrap();
        assert!(calls >= report.samples.len().min(10));
        assert_eq!(last_fraction, 1.0);
        // Within a tick of the target, joint by joint.
        for i in 0..6 {
            let err = (report.final_position[i] - target[i]).abs();
            assert!(
                err <= MOVER6_SCALING[i].resolution_rad(),
                "joint {}: {err}",
                i + 1
            );
        }
        // And in task space: FK of the reported joints against FK of the target. The wrist's
        // 0.35 deg ticks bound the flange error to well under a millimetre.
        let (a, b) = (flange(&report.final_position), flange(&target));
        let dp = (a.fixed_view::<3, 1>(0, 3) - b.fixed_view::<3, 1>(0, 3)).norm();
        assert!(dp < 1e-3, "flange position error {dp} m");
        let r = a.fixed_view::<3, 3>(0, 0).transpose() * b.fixed_view::<3, 3>(0, 0);
        let angle = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
        assert!(
            angle < 0.5f64.to_radians(),
            "flange orientation error {angle} rad"
        );
        assert_within_velocity_limits(&report, &config);
        // The sim agrees: no joint ever moved faster than rated, nothing faulted.
        let arm = arm.lock().unwrap();
        for j in 1..=6 {
            let m = arm.joint(j);
            assert_eq!(m.errors, 0, "joint {j}");
            assert_eq!(m.overspeed_commands, 0, "joint {j}");
            assert!(
                m.peak_speed_rad_s <= config.max_velocity_rad_s[j - 1] * (1.0 + 1e-9),
                "joint {j} peaked at {} rad/s",
                m.peak_speed_rad_s
            );
            assert_eq!(m.counter_skips, 0);
        }
        // At full speed the slowest joint decides the duration: joint 4's 120 deg at 30 deg/s
        // less a tick per cycle is about 4.0 s plus the 0.25 s ramp; joint 5 (50 deg at
        // 40 - 17.6 deg/s) 2.2 s. At half speed joint 4 takes 8 s.
        let expect = if fraction == 1.0 { 4.25 } else { 8.25 };
        assert!(
            (report.planned_s - expect).abs() < 0.05,
            "{}",
            report.planned_s
        );
        assert!(clock.now().as_secs_f64() >= report.planned_s);
    }
}

#[test]
fn full_sequence_from_power_on_reset_enable_reference_move() {
    let start = deg([10.0, -5.0, 3.0, 0.0, -8.0, 20.0]);
    let (mut d, arm, clock) = on_sim(SimArm::powered_on_at(start, SimConfig::mover6()));
    let s = d.status().unwrap();
    assert!(!s.all_referenced());
    assert!(s.joints.iter().all(|j| j.errors == ErrorBits(0x04)));
    // Moving an unreferenced arm is refused.
    let e = d.move_to(&[0.0; 6], &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("not referenced"), "{e}");
    let mut polls = 0;
    let s = d.reference(&mut |_| polls += 1).unwrap();
    assert!(s.all_referenced());
    assert!(polls > 1);
    // Joint 6 had the furthest to go: 20 deg at half of 100 deg/s = 0.4 s; joint 1 10 deg at
    // 15 deg/s = 0.67 s.
    assert!(clock.now() > Duration::from_millis(600));
    for (i, p) in d.positions().unwrap().iter().enumerate() {
        assert!(p.abs() < 1e-9, "joint {} at {p}", i + 1);
    }
    let target = deg([-20.0, 10.0, -30.0, 45.0, 20.0, -60.0]);
    let r = d.move_to(&target, &mut |_| {}).unwrap();
    for i in 0..6 {
        assert!((r.final_position[i] - target[i]).abs() <= MOVER6_SCALING[i].resolution_rad());
    }
    assert_eq!(arm.lock().unwrap().frames_rejected(), 0);
}

#[test]
fn refusals_send_no_motion_command() {
    let mut d = lockstep([0.0; 6]);
    d.reset_and_enable().unwrap();
    let log = d.transport().sent_log();
    let before = position_commands(&log);
    // Out of limits: joint 2's upper limit is 60 deg.
    let e = d
        .move_to(&deg([0.0, 61.0, 0.0, 0.0, 0.0, 0.0]), &mut |_| {})
        .unwrap_err();
    assert!(matches!(e, RobotError::OutOfLimits { joint: 2, .. }), "{e}");
    assert!(e.to_string().contains("[-50, 60]"), "{e}");
    // Wrong length, not finite.
    assert!(d.move_to(&[0.0; 5], &mut |_| {}).is_err());
    assert!(d
        .move_to(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], &mut |_| {})
        .is_err());
    // Jog too fast: joint 6 at 101 deg/s (max 100).
    let e = d
        .jog(
            &deg([0.0, 0.0, 0.0, 0.0, 0.0, 101.0]),
            Duration::from_secs(1),
            &mut |_| {},
        )
        .unwrap_err();
    assert!(matches!(e, RobotError::TooFast { joint: 6, .. }), "{e}");
    // Jog that would leave the limits: joint 5 at 40 deg/s for 3 s reaches 110 deg (max 60).
    let e = d
        .jog(
            &deg([0.0, 0.0, 0.0, 0.0, 40.0, 0.0]),
            Duration::from_secs(3),
            &mut |_| {},
        )
        .unwrap_err();
    assert!(matches!(e, RobotError::OutOfLimits { joint: 5, .. }), "{e}");
    // A trajectory segment too fast: joint 1 by 20 deg in 0.5 s = 40 deg/s (max 30).
    let traj = [
        TrajectoryPoint::new(0.5, deg([10.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
        TrajectoryPoint::new(1.0, deg([30.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
    ];
    let e = d.follow(&traj, &mut |_| {}).unwrap_err();
    assert!(matches!(e, RobotError::TooFast { joint: 1, .. }), "{e}");
    assert!(
        e.to_string()
            .contains("between trajectory point 0 and trajectory point 1"),
        "{e}"
    );
    // Times not increasing; a point out of limits.
    let mut bad = traj;
    bad[1].time_s = 0.5;
    assert!(d.follow(&bad, &mut |_| {}).is_err());
    let mut bad = traj;
    bad[1].q[3] = 150f64.to_radians();
    assert!(matches!(
        d.follow(&bad, &mut |_| {}).unwrap_err(),
        RobotError::OutOfLimits { joint: 4, .. }
    ));
    // A hand-made plan with a jump is refused by the last gate.
    let plan = Plan {
        start_ticks: [0, 0, 0, 0, 500, 509],
        setpoints: vec![[50_000, 0, 0, 0, 500, 509]],
        planned_s: 0.02,
    };
    assert!(matches!(
        d.execute(&plan, &mut |_| {}).unwrap_err(),
        RobotError::TooFast { joint: 1, .. }
    ));
    assert_eq!(position_commands(&log), before, "nothing was sent");
}

#[test]
fn follow_a_timed_trajectory() {
    let mut d = lockstep([0.0; 6]);
    d.reset_and_enable().unwrap();
    // Joint 1 up 15 deg in 1 s (15 deg/s), then joint 3 down 10 deg in 1 s, back in 1 s.
    let traj = [
        TrajectoryPoint::new(1.0, deg([15.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
        TrajectoryPoint::new(2.0, deg([15.0, 0.0, -10.0, 0.0, 0.0, 0.0])),
        TrajectoryPoint::new(3.0, deg([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
    ];
    let r = d.follow(&traj, &mut |_| {}).unwrap();
    // Cycle 0 holds; cycle k >= 1 sends the point of time k * 20 ms. Its reply reports where
    // the joint was when that setpoint arrived: the previous cycle's point. So at t = 1.02 s
    // joint 1 reports the t = 1.0 s point.
    let at = |t: f64| {
        r.samples
            .iter()
            .find(|s| (s.t_s - t).abs() < 1e-9)
            .unwrap()
            .measured
    };
    assert!((at(1.02)[0] - 15f64.to_radians()).abs() < 1e-4);
    assert!((at(2.02)[2] + 10f64.to_radians()).abs() < 1e-4);
    assert!((at(0.52)[0] - 7.5f64.to_radians()).abs() < 1e-4);
    assert!(r.final_position.iter().all(|q| q.abs() < 1e-4));
    assert_within_velocity_limits(&r, d.config());
}

#[test]
fn a_driver_that_stops_sending_mid_move_leaves_the_arm_stopped_by_its_watchdog() {
    let clock = ManualClock::new();
    let link = SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone());
    let arm = link.arm();
    let mut d = Driver::connect(link, clock.clone(), DriverConfig::mover6()).unwrap();
    d.reset_and_enable().unwrap();
    let c = d.config().clone();
    let start = d.positions().unwrap();
    let full = Plan::move_to(&c, &start, &deg([60.0, 0.0, 0.0, 0.0, 0.0, 0.0])).unwrap();
    // The driver dies half-way: only the first half of the cycles is ever sent.
    let half = Plan {
        setpoints: full.setpoints[..full.setpoints.len() / 2].to_vec(),
        ..full.clone()
    };
    let mut last_t = Duration::ZERO;
    let t0 = clock.now();
    // Run the half plan without the settling cycles: feed cycles by hand.
    for (n, sp) in half.setpoints.iter().enumerate() {
        clock.sleep_until(t0 + c.cycle * n as u32);
        let mut a = arm.lock().unwrap();
        a.advance(clock.now());
        for j in 1..=6 {
            a.handle(
                &Command::SetPosition {
                    ticks: sp[j - 1],
                    counter: n as u8,
                    dout: 0,
                }
                .to_frame(j),
            );
        }
        last_t = clock.now();
    }
    drop(d);
    let last_sp = MOVER6_SCALING[0].to_rad(half.setpoints.last().unwrap()[0]);
    clock.advance(Duration::from_secs(2));
    let mut a = arm.lock().unwrap();
    a.advance(clock.now());
    let j1 = a.joint(1).clone();
    assert_eq!(j1.errors & ErrorBits::WATCHDOG, ErrorBits::WATCHDOG);
    let tripped = j1.watchdog_tripped_at_s.unwrap();
    assert!((tripped - (last_t + Duration::from_millis(50)).as_secs_f64()).abs() < 1e-9);
    // It stopped at (or short of) its last setpoint, half-way, not at the 60 deg target.
    assert!(j1.position_rad <= last_sp + 1e-12);
    assert!(j1.position_rad > 20f64.to_radians() && j1.position_rad < 40f64.to_radians());
    let p = j1.position_rad;
    a.advance(clock.now() + Duration::from_secs(5));
    assert_eq!(a.joint(1).position_rad, p, "no drift");
}

/// A transport that slips malformed frames in front of every reply.
struct Noisy<T: Transport> {
    inner: T,
    pending: Vec<CanFrame>,
}

impl<T: Transport> Transport for Noisy<T> {
    fn send(&mut self, f: &CanFrame) -> armlab_robot::Result<()> {
        // A truncated reply on the joint's reply id and a reply with a bad status layout.
        let joint = f.id() >> 4;
        self.pending
            .push(CanFrame::new((joint << 4) + 1, &[0x00, 0x01]).unwrap());
        self.pending
            .push(CanFrame::new((joint << 4) + 3, &[0x99]).unwrap());
        self.inner.send(f)
    }
    fn recv(&mut self, t: Duration) -> armlab_robot::Result<Option<CanFrame>> {
        if let Some(f) = self.pending.pop() {
            return Ok(Some(f));
        }
        self.inner.recv(t)
    }
    fn describe(&self) -> String {
        "noisy".into()
    }
}

#[test]
fn malformed_replies_are_skipped_with_a_clear_reason() {
    let clock = ManualClock::new();
    let link = Noisy {
        inner: SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone()),
        pending: Vec::new(),
    };
    let mut d = Driver::connect(link, clock, DriverConfig::mover6()).unwrap();
    d.reset_and_enable().unwrap();
    let target = deg([5.0, 5.0, 5.0, 5.0, 5.0, 5.0]);
    let r = d.move_to(&target, &mut |_| {}).unwrap();
    assert!((r.final_position[0] - target[0]).abs() < 1e-4);
    let (n, why) = d.skipped_frames();
    assert!(n > 0);
    assert!(
        why.unwrap().contains("has 8 bytes, this one has 2"),
        "{why:?}"
    );
}

#[test]
fn a_silent_joint_is_a_timeout_naming_it() {
    struct Deaf;
    impl Transport for Deaf {
        fn send(&mut self, _: &CanFrame) -> armlab_robot::Result<()> {
            Ok(())
        }
        fn recv(&mut self, t: Duration) -> armlab_robot::Result<Option<CanFrame>> {
            std::thread::sleep(t);
            Ok(None)
        }
        fn describe(&self) -> String {
            "deaf".into()
        }
    }
    let err = Driver::connect(Deaf, RealClock::new(), DriverConfig::mover6())
        .err()
        .unwrap();
    assert!(matches!(err, RobotError::Timeout { joint: 1, .. }), "{err}");
}

#[test]
fn real_time_over_the_virtual_bus_with_a_sim_thread() {
    let bus = VirtualBus::new();
    let mut sim_end = bus.endpoint();
    let drv_end = bus.endpoint();
    // Real threads on a shared 2-core machine can stall past 50 ms; the watchdog's timing is
    // tested on the virtual clock above, so here it gets 250 ms.
    let config = SimConfig {
        watchdog: Duration::from_millis(250),
        ..SimConfig::mover6()
    };
    let arm = Arc::new(Mutex::new(SimArm::referenced_with([0.0; 6], config)));
    let stop = Arc::new(AtomicBool::new(false));
    let clock = RealClock::new();
    let t = {
        let (arm, stop) = (arm.clone(), stop.clone());
        std::thread::spawn(move || sim::serve(&arm, &mut sim_end, &clock, &stop).unwrap())
    };
    let mut d = Driver::connect(drv_end, clock, DriverConfig::mover6()).unwrap();
    d.reset_and_enable().unwrap();
    // 6 deg on joint 1 at 15 deg/s: ~0.65 s of real time.
    let target = deg([6.0, 0.0, 0.0, 0.0, 0.0, -6.0]);
    let r = d.move_to(&target, &mut |_| {}).unwrap();
    assert!((r.final_position[0] - target[0]).abs() < 1e-3);
    assert!((r.final_position[5] - target[5]).abs() < 0.01);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    assert_eq!(t.join().unwrap(), sim::ServeOutcome::Stopped);
    let a = arm.lock().unwrap();
    assert_eq!(a.joint(1).errors, 0, "{}", a.dump());
}

#[test]
fn windowed_peak_speed_by_hand() {
    use armlab_robot::driver::{windowed_peak_speed, Sample};
    // Joint 1 at 0, 0, 1, 3 rad at t = 0, 0.1, 0.2, 0.3 s; window 0.2 s: pairs (0, 0.2) ->
    // 5 rad/s and (0.1, 0.3) -> 15 rad/s.
    let s = |t: f64, q: f64| Sample {
        t_s: t,
        commanded: [0.0; 6],
        measured: [q, 0.0, 0.0, 0.0, 0.0, 0.0],
    };
    let samples = [s(0.0, 0.0), s(0.1, 0.0), s(0.2, 1.0), s(0.3, 3.0)];
    let p = windowed_peak_speed(&samples, 0.2);
    assert!((p[0] - 15.0).abs() < 1e-9, "{p:?}");
    assert_eq!(p[1], 0.0);
}

#[test]
fn move_to_an_ik_solution_reaches_the_pose() {
    use armlab::ik::{Algorithm, IkParams, IkSolver, IkStatus, NumericSolver, Weights};
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let body = model.frame("link6").unwrap();
    let mut ws = model.workspace();
    for seed in [1u64, 2, 3] {
        // A reachable pose: the flange at a random configuration within the driver's limits.
        let q_true = model.random_configuration_seeded(seed);
        let target = *model
            .forward_kinematics(&mut ws, &q_true)
            .unwrap()
            .pose(body);
        let mut d = lockstep([0.0; 6]);
        d.reset_and_enable().unwrap();
        let here = d.positions().unwrap();
        let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs()).unwrap();
        let sol = ik.solve(body, &target, &Weights::ONES, &here).unwrap();
        assert_eq!(sol.report.status, IkStatus::Success);
        let r = d.move_to(&sol.config, &mut |_| {}).unwrap();
        // FK of the joints the arm reported against the target pose.
        let reached = *model
            .forward_kinematics(&mut ws, &r.final_position)
            .unwrap()
            .pose(body);
        let dp = (reached.translation.vector - target.translation.vector).norm();
        let dr = (reached.rotation.inverse() * target.rotation).angle();
        assert!(dp < 1e-3, "seed {seed}: {dp} m from the target");
        assert!(
            dr < 0.5f64.to_radians(),
            "seed {seed}: {dr} rad from the target"
        );
        assert_within_velocity_limits(&r, d.config());
        let arm = d.transport().arm();
        let arm = arm.lock().unwrap();
        for j in 1..=6 {
            assert_eq!(arm.joint(j).overspeed_commands, 0);
            assert_eq!(arm.joint(j).errors, 0);
        }
    }
}

#[test]
fn an_interrupted_motion_stops_within_a_cycle_and_stays_stopped() {
    let mut d = lockstep([0.0; 6]);
    d.reset_and_enable().unwrap();
    let c = d.config().clone();
    // joint1 by 100 deg at half of 30 deg/s: about 6.9 s planned.
    let target = deg([100.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let plan = d.plan_move_to(&target).unwrap();
    assert!(plan.planned_s > 6.0, "{}", plan.planned_s);
    let mut cycles = 0;
    let mut at_break = None;
    let report = d
        .execute_interruptible(&plan, &mut |p| {
            cycles += 1;
            if p.sample.t_s >= 1.0 {
                at_break = Some(p.sample.commanded);
                ControlFlow::Break(Interrupt::Hold)
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert!(report.interrupted);
    // The callback is not called again after Break; one more cycle (the hold) is recorded.
    assert_eq!(report.samples.len(), cycles + 1);
    let last = report.samples.last().unwrap();
    assert_eq!(
        Some(last.commanded),
        at_break,
        "the hold repeats the last setpoint"
    );
    // After 1 s at most 15 deg/s: well short of the target (about 11 deg with the ramp).
    let q1 = report.final_position[0].to_degrees();
    assert!(q1 > 5.0 && q1 < 16.0, "joint1 at {q1} deg");
    assert_within_velocity_limits(&report, &c);
    // It stays there: holding for 0.5 s more moves it by at most a couple of ticks (it was at
    // most one cycle short of the held setpoint).
    let held = d.hold(25).unwrap().positions();
    let tick = MOVER6_SCALING[0].resolution_rad();
    assert!(
        (held[0] - at_break.unwrap()[0]).abs() <= 2.0 * tick,
        "{} vs {}",
        held[0],
        at_break.unwrap()[0]
    );
    // A plan that runs to its end is not marked interrupted.
    let back = d.plan_move_to(&[0.0; 6]).unwrap();
    let r = d
        .execute_interruptible(&back, &mut |_| ControlFlow::Continue(()))
        .unwrap();
    assert!(!r.interrupted);
    assert!(r.final_position[0].abs() <= tick);
}

#[test]
fn a_jog_switched_to_another_blends_without_stopping() {
    let mut d = lockstep([0.0; 6]);
    d.reset_and_enable().unwrap();
    let c = d.config().clone();
    let s0 = c.scaling[0];
    let cycle = c.cycle.as_secs_f64();
    let v1 = [0.2, 0.0, 0.0, 0.0, 0.0, 0.0];
    let v2 = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let plan = d.plan_jog(&v1, Duration::from_secs(2)).unwrap();
    let mut prev: Option<[f64; 6]> = None;
    let mut switched = false;
    let report = d
        .execute_interruptible(&plan, &mut |p| {
            let cmd = p.sample.commanded;
            let v0: [f64; 6] = match prev {
                Some(q) => std::array::from_fn(|i| (cmd[i] - q[i]) / cycle),
                None => [0.0; 6],
            };
            prev = Some(cmd);
            if !switched && p.sample.t_s >= 0.6 {
                switched = true;
                let next = Plan::jog_from(&c, &cmd, &v0, &v2, Duration::from_secs(1)).unwrap();
                return ControlFlow::Break(Interrupt::Switch(next));
            }
            ControlFlow::Continue(())
        })
        .unwrap();
    assert!(switched && !report.interrupted);
    assert_within_velocity_limits(&report, &c);
    // From the end of the first ramp (0.25 s) to the start of the last (0.6 + 1 - 0.25 s), joint1
    // is commanded at least 0.2 rad/s every cycle (less a tick of rounding): no hold, no dip.
    let tick = s0.resolution_rad();
    let mid: Vec<&armlab_robot::driver::Sample> = report
        .samples
        .iter()
        .filter(|s| s.t_s > 0.3 && s.t_s < 1.3)
        .collect();
    assert!(mid.len() > 40, "{}", mid.len());
    for w in mid.windows(2) {
        let step = w[1].commanded[0] - w[0].commanded[0];
        assert!(step >= 0.2 * cycle - tick, "step {step} at {} s", w[1].t_s);
    }
    // And it reached the new speed: 0.3 rad/s after the switch's ramp.
    let late: Vec<&&armlab_robot::driver::Sample> = mid.iter().filter(|s| s.t_s > 0.9).collect();
    let v = (late[late.len() - 1].commanded[0] - late[0].commanded[0])
        / (late[late.len() - 1].t_s - late[0].t_s);
    assert!((v - 0.3).abs() < 0.01, "{v}");
    // A plan that does not start at the setpoint just sent is refused; the arm holds there.
    let plan = d.plan_jog(&v1, Duration::from_secs(1)).unwrap();
    let mut at = None;
    let err = d
        .execute_interruptible(&plan, &mut |p| {
            if p.sample.t_s < 0.4 {
                return ControlFlow::Continue(());
            }
            at = Some(p.sample.commanded);
            let wrong = Plan::jog(&c, &[0.0; 6], &v1, Duration::from_secs(1)).unwrap();
            ControlFlow::Break(Interrupt::Switch(wrong))
        })
        .unwrap_err();
    assert!(
        err.to_string().contains("must start at the setpoint"),
        "{err}"
    );
    let held = d.hold(10).unwrap().positions();
    assert!((held[0] - at.unwrap()[0]).abs() <= 2.0 * tick);
}

#[test]
fn holds_keep_the_commanded_position_and_never_pull_a_joint_far() {
    let (mut d, arm, _) = on_sim(SimArm::referenced_at([0.0; 6]));
    d.reset_and_enable().unwrap();
    d.move_to(&deg([10.0, -5.0, 0.0, 0.0, 0.0, 0.0]), &mut |_| {})
        .unwrap();
    let joint2 = || arm.lock().unwrap().joint(2).clone();
    let commanded = joint2().setpoint_rad;
    let tick = MOVER6_SCALING[1].resolution_rad();
    assert!((joint2().position_rad - commanded).abs() <= tick);

    // Joint 2 yields 3 ticks (under load, say): idle holds bring it back to the commanded
    // position instead of holding wherever it was measured (which would let it creep).
    arm.lock().unwrap().displace(2, -3.0 * tick);
    d.hold(3).unwrap();
    assert_eq!(joint2().setpoint_rad, commanded);
    assert!((joint2().position_rad - commanded).abs() < 1e-9);

    // Pushed 0.1 rad, farther than one cycle of travel at the rated speed (30 deg/s x 20 ms =
    // 0.0105 rad): held where it is, not pulled back in one cycle (no position-lag fault).
    arm.lock().unwrap().displace(2, 0.1);
    let s = d.hold(3).unwrap();
    assert!(s.faults().is_empty(), "{:?}", s.faults());
    let j = joint2();
    assert!((j.setpoint_rad - (commanded + 0.1)).abs() <= tick, "{j:?}");

    // A disable forgets the setpoint: moved by hand while disabled by less than a cycle's
    // travel, the joint is held where it is found after the next enable.
    d.hold(1).unwrap();
    let before = joint2().setpoint_rad;
    d.disable().unwrap();
    arm.lock().unwrap().displace(2, 5.0 * tick);
    d.reset_and_enable().unwrap();
    d.hold(2).unwrap();
    let j = joint2();
    assert!(
        (j.setpoint_rad - (before + 5.0 * tick)).abs() <= tick,
        "{j:?}"
    );
    assert!(
        (j.position_rad - (before + 5.0 * tick)).abs() <= tick,
        "{j:?}"
    );
}

#[test]
fn referencing_can_be_aborted_and_disables_every_joint() {
    let start = deg([20.0, -10.0, 15.0, 5.0, -5.0, 10.0]);
    let (mut d, arm, clock) = on_sim(SimArm::powered_on_at(start, SimConfig::mover6()));
    let mut calls = 0;
    let mut first_referencing = None;
    let err = d
        .reference_interruptible(&mut |_| {
            calls += 1;
            if calls == 1 {
                // The first call comes once referencing has started.
                first_referencing = Some((1..=6).all(|j| arm.lock().unwrap().joint(j).referencing));
            }
            if calls == 10 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap_err();
    assert_eq!(first_referencing, Some(true));
    assert!(matches!(err, RobotError::Interrupted(_)), "{err}");
    let moved = arm.lock().unwrap().positions();
    // Part way: every joint moved towards its mark (zero) and none got there.
    for i in 0..6 {
        assert!(
            moved[i].abs() < start[i].abs() && moved[i] != 0.0,
            "{moved:?}"
        );
    }
    // Aborted means disabled: not referencing, not referenced, and still a second later.
    let s = d.status().unwrap();
    assert!(!s.all_enabled() && !s.joints.iter().any(|j| j.referenced));
    clock.advance(Duration::from_secs(1));
    let a = arm.lock().unwrap();
    for j in 1..=6 {
        assert!(!a.joint(j).referencing && !a.joint(j).enabled);
    }
    drop(a);
    d.status().unwrap();
    assert_eq!(arm.lock().unwrap().positions(), moved);
    // And it can be referenced afterwards, to the end.
    let s = d.reference(&mut |_| {}).unwrap();
    assert!(s.all_referenced());
}

#[test]
fn follow_with_velocities_is_the_hermite_spline_of_the_samples() {
    use armlab::traj::{quinticpolytraj, QuinticOptions};
    // Joint 1: the rest-to-rest quintic 0 -> 0.3 rad in 2 s, sampled every 0.5 s only.
    // Closed form q(t) = D (10 u^3 - 15 u^4 + 6 u^5), u = t / T. Hermite interpolation of
    // exact values and slopes misses it by at most h^4 / 384 max|q''''| = 0.5^4 / 384 * 360 D / T^4
    // = 1.1e-3 rad; straight lines between the samples by up to h^2 / 8 max|q''| = 1.4e-2 rad.
    let (d, t_end) = (0.3, 2.0);
    let exact = |t: f64| {
        let u = t / t_end;
        d * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5))
    };
    let wpts =
        nalgebra::DMatrix::from_row_slice(6, 2, &[0.0, d, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.]);
    let times = [0.0, 0.5, 1.0, 1.5, 2.0];
    let tr = quinticpolytraj(&wpts, &[0.0, t_end], &times, &QuinticOptions::default()).unwrap();
    let points: Vec<TrajectoryPoint> = (0..times.len())
        .map(|k| TrajectoryPoint {
            time_s: times[k],
            q: std::array::from_fn(|i| tr.q[(i, k)]),
            qd: Some(std::array::from_fn(|i| tr.qd[(i, k)])),
        })
        .collect();
    let worst = |pts: &[TrajectoryPoint]| {
        let mut d = lockstep([0.0; 6]);
        d.reset_and_enable().unwrap();
        let r = d.follow(pts, &mut |_| {}).unwrap();
        assert!((r.final_position[0] - 0.3).abs() < 1e-4);
        assert_within_velocity_limits(&r, d.config());
        r.samples
            .iter()
            .filter(|s| s.t_s <= t_end)
            .map(|s| (s.commanded[0] - exact(s.t_s)).abs())
            .fold(0.0, f64::max)
    };
    let hermite = worst(&points);
    assert!(hermite < 1.2e-3, "{hermite}");
    let linear: Vec<TrajectoryPoint> = points
        .iter()
        .map(|p| TrajectoryPoint { qd: None, ..*p })
        .collect();
    let lin = worst(&linear);
    assert!(lin > 5e-3 && lin < 1.5e-2, "{lin}");
}
