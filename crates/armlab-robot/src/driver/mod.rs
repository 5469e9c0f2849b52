//! The driver: moves the arm safely over any [`Transport`].
//!
//! # Safety rules
//!
//! - **Refuse before sending.** Every motion is planned in full, as the tick setpoints of every
//!   cycle, and checked before its first frame: each setpoint inside the joint limits
//!   ([`RobotError::OutOfLimits`]) and each step between cycles within the rated velocity
//!   ([`RobotError::TooFast`]). Requests that ask for more (a target out of limits, a jog
//!   faster than the maximum, a trajectory segment too fast) are refused with nothing sent.
//! - **Never faster than rated, even after rounding.** Setpoints are rounded to encoder ticks
//!   such that no step exceeds `floor(v_max * cycle)` ticks; `move_to` plans at
//!   `min(speed_fraction * v_max, v_max - one tick per cycle)`, so the rounding never has to
//!   hold back (the wrist's 1024-tick encoders make one tick per 20 ms worth 17.6 deg/s).
//! - **Late is slower, never faster.** A cycle that starts late (the process was descheduled)
//!   shifts the rest of the plan; the driver never sends a joint two setpoints less than a
//!   cycle apart.
//! - **Hold first.** A motion starts with one cycle that commands the current position, so
//!   the joint modules know the command period before the first step.
//! - **Feed the watchdog.** While moving, every joint gets a position command every
//!   [`DriverConfig::cycle`] (20 ms by default: CPR's driver commands each joint every 50 ms,
//!   right at the modules' ~50 ms watchdog; armlab keeps a margin for a late cycle).
//! - **Stop means stopped.** [`Driver::stop`] commands every joint to hold (see
//!   [`Driver::hold`]: the last setpoint when the joints are within a cycle of it, else where
//!   they are; never a step back to where a joint was measured mid-step). A
//!   driver that stops sending (it returned, it was killed) leaves the joints to their
//!   watchdog: they stop at their last setpoint, at most one cycle ahead, and latch error 0x08
//!   until the next [`Driver::reset_and_enable`].
//! - **Faults stop the motion.** A reply with a fault bit ends the motion with
//!   [`RobotError::JointFault`] after commanding a hold.
//!
//! # Motion profiles
//!
//! `move_to` moves all joints on one synchronised trapezoidal profile in joint space: ramp
//! time `t_a = min(ramp, T / 2)`, duration `T = ramp + max_i |dq_i| / v_i`, which keeps every
//! joint's peak speed `|dq_i| / (T - t_a)` at or below its `v_i`. `jog` ramps each joint to
//! its velocity and back within the given duration. `follow` samples a timed joint trajectory
//! at the cycle, linearly between its points or, when they carry velocities, on the cubic
//! Hermite spline through them ([`JointPath`]).
//!
//! # Interrupting a motion
//!
//! The blocking calls run a motion to its end. A caller that must react while the arm moves
//! (a ROS node taking `stop` or a new goal) plans with [`Driver::plan_move_to`],
//! [`Driver::plan_jog`] or [`Driver::plan_follow`] (the same checks, nothing sent) and runs the
//! plan with [`Driver::execute_interruptible`], whose callback can return
//! `ControlFlow::Break(Interrupt::Hold)` to end the motion after the cycle just sent (the driver
//! then sends one more cycle that holds the last setpoint: the joints are at most one cycle
//! short of it, and the report has [`MotionReport::interrupted`] set), or
//! `ControlFlow::Break(Interrupt::Switch(plan))` to go on with another plan that starts where
//! and how fast the arm is going (a jog that blends into the next: [`Plan::jog_from`]).

pub mod path;
mod plan;

pub use std::ops::ControlFlow;

pub use path::{parse_trajectory_json, JointPath};
pub(crate) use plan::check_config as check_joints;
pub use plan::{Plan, TrajectoryPoint};

use crate::clock::Clock;
use crate::error::{Result, RobotError};
use crate::protocol::{
    ids, Command, ErrorBits, JointReply, JointScaling, Reply, MOVER6_SCALING, NUM_JOINTS,
};
use crate::transport::Transport;
use armlab::robots::{mover6_limits_rad, mover6_max_velocity_rad_s};
use std::time::Duration;

/// Joint values, one per joint, radians (or rad/s).
pub type Joints = [f64; NUM_JOINTS];

/// The driver's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct DriverConfig {
    /// The control cycle: every joint gets a position command this often (20 ms).
    pub cycle: Duration,
    /// How long to wait for a joint's reply (100 ms).
    pub reply_timeout: Duration,
    /// Joint limits `[lower, upper]`, radians.
    pub limits_rad: [[f64; 2]; NUM_JOINTS],
    /// Rated maximum speeds, rad/s.
    pub max_velocity_rad_s: Joints,
    /// Fraction of the maximum speed that `move_to` plans for (0 < f <= 1; 0.5).
    pub speed_fraction: f64,
    /// Ramp (acceleration) time of motion profiles (0.25 s).
    pub ramp: Duration,
    /// Radians <-> ticks.
    pub scaling: [JointScaling; NUM_JOINTS],
    /// How long referencing may take (120 s).
    pub reference_timeout: Duration,
    /// After a motion, hold cycles until every joint is within one tick (at most 25).
    pub settle_cycles: usize,
}

impl DriverConfig {
    /// The Mover6: the limits and speeds of [`armlab::robots::mover6`] (CPR's driver), CPR's
    /// scaling.
    pub fn mover6() -> Self {
        DriverConfig {
            cycle: Duration::from_millis(20),
            reply_timeout: Duration::from_millis(100),
            limits_rad: mover6_limits_rad(),
            max_velocity_rad_s: mover6_max_velocity_rad_s(),
            speed_fraction: 0.5,
            ramp: Duration::from_millis(250),
            scaling: MOVER6_SCALING,
            reference_timeout: Duration::from_secs(120),
            settle_cycles: 25,
        }
    }
}

impl Default for DriverConfig {
    fn default() -> Self {
        Self::mover6()
    }
}

/// One joint's state as its reply reports it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JointStatus {
    /// Joint number 1..6.
    pub joint: usize,
    /// Position, radians.
    pub position_rad: f64,
    /// The raw position field (ticks, offset included).
    pub raw_ticks: i32,
    /// ERR bits.
    pub errors: ErrorBits,
    /// DIN bit 7.
    pub referenced: bool,
    /// Digital inputs (DIN bits 0..6).
    pub inputs: u8,
}

impl JointStatus {
    /// Enabled: bit 0x04 (motor not enabled) clear.
    pub fn enabled(&self) -> bool {
        !self.errors.contains(ErrorBits::MOTOR_NOT_ENABLED)
    }
}

/// The whole arm's state.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ArmStatus {
    /// The joints, 1..6.
    pub joints: Vec<JointStatus>,
}

impl ArmStatus {
    /// Positions, radians.
    pub fn positions(&self) -> Joints {
        std::array::from_fn(|i| self.joints[i].position_rad)
    }

    /// Every joint referenced.
    pub fn all_referenced(&self) -> bool {
        self.joints.iter().all(|j| j.referenced)
    }

    /// Every joint enabled.
    pub fn all_enabled(&self) -> bool {
        self.joints.iter().all(|j| j.enabled())
    }

    /// Joints with fault bits (anything but "not enabled").
    pub fn faults(&self) -> Vec<(usize, ErrorBits)> {
        self.joints
            .iter()
            .filter(|j| !j.errors.faults().is_clear())
            .map(|j| (j.joint, j.errors.faults()))
            .collect()
    }

    /// CPR's `/robot_state` StatusFlags of the joints' replies
    /// ([`joint_status_word`](crate::protocol::joint_status_word)): low byte the OR of every
    /// joint's error bits, bit `16 + i` joint `i` (0-based) referenced.
    pub fn status_flags(&self) -> u32 {
        crate::protocol::joint_status_word(
            self.joints.iter().map(|j| j.errors.0),
            self.joints.iter().map(|j| j.referenced),
        )
    }
}

/// One control cycle of a motion, as the driver saw it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time since the motion started, seconds.
    pub t_s: f64,
    /// The setpoints sent this cycle, radians (after rounding to ticks).
    pub commanded: Joints,
    /// The positions the joints replied with, radians.
    pub measured: Joints,
}

/// Progress of a running motion, passed to the callback every cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress<'a> {
    /// Fraction of the planned cycles done, 0..1.
    pub fraction: f64,
    /// Planned duration, seconds.
    pub total_s: f64,
    /// This cycle.
    pub sample: &'a Sample,
}

/// The record of a finished motion.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MotionReport {
    /// Every cycle, in order.
    pub samples: Vec<Sample>,
    /// The positions at the end, radians.
    pub final_position: Joints,
    /// Planned duration, seconds.
    pub planned_s: f64,
    /// Highest speed of each joint between measured samples at least [`PEAK_WINDOW_S`] apart,
    /// rad/s (a window long enough that one encoder tick of rounding and a late cycle barely
    /// show; for the exact per-cycle record use `samples`).
    pub peak_measured_speed_rad_s: Joints,
    /// The callback of [`Driver::execute_interruptible`] ended the motion early (the arm holds
    /// where it was commanded last, short of the plan's end).
    pub interrupted: bool,
}

/// The driver.
pub struct Driver<T: Transport, C: Clock> {
    transport: T,
    clock: C,
    config: DriverConfig,
    counter: u8,
    dout: u8,
    skipped: u64,
    last_skip: Option<String>,
    last_position_sent: [Option<Duration>; NUM_JOINTS],
    /// The setpoint last sent to every joint, until a reset, disable or set-zero makes the
    /// modules forget it (or gives the ticks another meaning).
    last_setpoint: Option<[i32; NUM_JOINTS]>,
}

impl<T: Transport, C: Clock> Driver<T, C> {
    /// Connects: checks the configuration and that all six joints answer a ping.
    pub fn connect(transport: T, clock: C, config: DriverConfig) -> Result<Self> {
        if !(config.speed_fraction > 0.0 && config.speed_fraction <= 1.0) {
            return Err(RobotError::InvalidRequest(format!(
                "speed fraction {} is not in (0, 1]",
                config.speed_fraction
            )));
        }
        if config.cycle.is_zero() || config.cycle > Duration::from_millis(50) {
            return Err(RobotError::InvalidRequest(format!(
                "cycle {:?} must be in (0, 50 ms] to feed the ~50 ms watchdog",
                config.cycle
            )));
        }
        let mut d = Driver {
            transport,
            clock,
            config,
            counter: 0,
            dout: 0,
            skipped: 0,
            last_skip: None,
            last_position_sent: [None; NUM_JOINTS],
            last_setpoint: None,
        };
        d.status()?;
        Ok(d)
    }

    /// The configuration.
    pub fn config(&self) -> &DriverConfig {
        &self.config
    }

    /// The transport (e.g. to inspect a [`SimLink`](crate::sim::SimLink)).
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// Frames received and skipped as malformed or unexpected, and the last reason.
    pub fn skipped_frames(&self) -> (u64, Option<&str>) {
        (self.skipped, self.last_skip.as_deref())
    }

    /// Sends `cmd` to `joint` and waits for its reply on `(joint << 4) + 1`, skipping (and
    /// counting) acknowledgements, status frames, other nodes' frames and malformed frames.
    fn exchange(&mut self, joint: usize, cmd: Command) -> Result<JointReply> {
        self.transport.send(&cmd.to_frame(joint))?;
        let start = self.clock.now();
        let deadline = start + self.config.reply_timeout;
        loop {
            let now = self.clock.now();
            if now >= deadline {
                return Err(RobotError::Timeout {
                    joint,
                    timeout: self.config.reply_timeout,
                });
            }
            // Poll in slices: with a real clock the transport waits; with a manual one the
            // link lets that time pass.
            let slice = (deadline - now).min(Duration::from_millis(10));
            let frame = match self.transport.recv(slice) {
                Ok(Some(f)) => f,
                Ok(None) => continue,
                Err(e @ RobotError::Closed(_)) => return Err(e),
                Err(e @ RobotError::Io { .. }) => return Err(e),
                Err(e) => {
                    self.note_skip(e.to_string());
                    continue;
                }
            };
            if frame.id() != ids::reply(joint) {
                continue; // acks, status frames, other joints
            }
            match Reply::from_frame(&frame) {
                Ok((_, Reply::Joint(r))) => return Ok(r),
                Ok(_) => continue,
                Err(e) => self.note_skip(e.to_string()),
            }
        }
    }

    fn note_skip(&mut self, msg: String) {
        self.skipped += 1;
        self.last_skip = Some(msg);
    }

    fn joint_status(&self, joint: usize, r: &JointReply) -> JointStatus {
        JointStatus {
            joint,
            position_rad: self.config.scaling[joint - 1].to_rad(r.position),
            raw_ticks: r.position,
            errors: r.errors,
            referenced: r.referenced(),
            inputs: r.inputs(),
        }
    }

    fn broadcast(&mut self, cmd: Command) -> Result<ArmStatus> {
        let mut joints = Vec::with_capacity(NUM_JOINTS);
        for j in 1..=NUM_JOINTS {
            let r = self.exchange(j, cmd)?;
            joints.push(self.joint_status(j, &r));
        }
        Ok(ArmStatus { joints })
    }

    /// Reads every joint's status and position (a ping to each).
    pub fn status(&mut self) -> Result<ArmStatus> {
        self.broadcast(Command::Ping)
    }

    /// Joint positions, radians.
    pub fn positions(&mut self) -> Result<Joints> {
        Ok(self.status()?.positions())
    }

    /// Clears the error bits of every joint (the motors are then not enabled).
    pub fn reset(&mut self) -> Result<ArmStatus> {
        self.last_setpoint = None;
        self.broadcast(Command::ResetError)
    }

    /// Reset, then enable twice 20 ms apart (as CPR's driver does). Fails, naming the joints,
    /// if a joint is still faulted or not enabled.
    pub fn reset_and_enable(&mut self) -> Result<ArmStatus> {
        self.reset()?;
        self.pause(Duration::from_millis(20));
        self.broadcast(Command::Enable)?;
        self.pause(Duration::from_millis(20));
        let s = self.broadcast(Command::Enable)?;
        let bad: Vec<String> = s
            .joints
            .iter()
            .filter(|j| !j.errors.is_clear())
            .map(|j| format!("joint {}: {}", j.joint, j.errors))
            .collect();
        if !bad.is_empty() {
            return Err(RobotError::NotReady(format!(
                "not enabled after reset and enable ({})",
                bad.join("; ")
            )));
        }
        Ok(s)
    }

    /// Disables every motor.
    pub fn disable(&mut self) -> Result<ArmStatus> {
        self.last_setpoint = None;
        self.broadcast(Command::Disable)
    }

    /// References every joint: enables, sends `start referencing` twice and waits (polling each
    /// cycle) until every joint reports referenced or [`DriverConfig::reference_timeout`].
    pub fn reference(&mut self, progress: &mut dyn FnMut(&ArmStatus)) -> Result<ArmStatus> {
        self.reference_interruptible(&mut |s| {
            progress(s);
            ControlFlow::Continue(())
        })
    }

    /// [`reference`](Self::reference), calling `progress` with every cycle's status; when it
    /// returns [`ControlFlow::Break`] the driver disables every joint (how to abort referencing
    /// on the modules is not public; a disabled motor stops) and returns
    /// [`RobotError::Interrupted`]. The first call comes right after the start commands, so a
    /// caller that must not block can answer its own client there.
    pub fn reference_interruptible(
        &mut self,
        progress: &mut dyn FnMut(&ArmStatus) -> ControlFlow<()>,
    ) -> Result<ArmStatus> {
        self.reset_and_enable()?;
        self.broadcast(Command::StartReferencing)?;
        self.pause(Duration::from_millis(20));
        self.broadcast(Command::StartReferencing)?;
        let t0 = self.clock.now();
        loop {
            let s = self.status()?;
            if progress(&s).is_break() {
                self.disable()?;
                return Err(RobotError::Interrupted(
                    "referencing aborted: every joint disabled".into(),
                ));
            }
            if let Some((j, bits)) = s.faults().first() {
                return Err(fault(*j, *bits));
            }
            if s.all_referenced() {
                return Ok(s);
            }
            if self.clock.now() - t0 > self.config.reference_timeout {
                return Err(RobotError::NotReady(format!(
                    "referencing did not finish within {:?}",
                    self.config.reference_timeout
                )));
            }
            self.pause(self.config.cycle);
        }
    }

    /// Sets the current position of every joint as its zero (sent twice).
    pub fn set_zero(&mut self) -> Result<ArmStatus> {
        self.last_setpoint = None;
        self.broadcast(Command::SetZero)?;
        self.broadcast(Command::SetZero)
    }

    /// Sets digital output `channel` of joint `joint` (1..6).
    pub fn set_output(&mut self, joint: usize, channel: u8, on: bool) -> Result<JointStatus> {
        if !(1..=NUM_JOINTS).contains(&joint) || channel > 15 {
            return Err(RobotError::InvalidRequest(format!(
                "joint {joint} channel {channel}: joints are 1..6, channels 0..15"
            )));
        }
        let r = self.exchange(joint, Command::DigitalOutput { channel, on })?;
        Ok(self.joint_status(joint, &r))
    }

    fn pause(&self, d: Duration) {
        let t = self.clock.now() + d;
        self.clock.sleep_until(t);
    }

    /// Checks that the arm can move: referenced, enabled, no faults.
    fn ready(&mut self) -> Result<ArmStatus> {
        let s = self.status()?;
        if let Some((j, bits)) = s.faults().first() {
            return Err(RobotError::NotReady(format!(
                "joint {j} has error bits 0x{:02X} ({bits}); reset and enable first",
                bits.0
            )));
        }
        if !s.all_referenced() {
            let js: Vec<String> = s
                .joints
                .iter()
                .filter(|j| !j.referenced)
                .map(|j| j.joint.to_string())
                .collect();
            return Err(RobotError::NotReady(format!(
                "joints {} are not referenced; reference the arm first",
                js.join(", ")
            )));
        }
        if !s.all_enabled() {
            return Err(RobotError::NotReady("motors not enabled".into()));
        }
        Ok(s)
    }

    /// Commands every joint to hold (one cycle of [`hold`](Self::hold)). The joints then stay
    /// there: if nothing follows, their watchdog keeps them stopped.
    pub fn stop(&mut self) -> Result<ArmStatus> {
        self.hold(1)
    }

    /// Holds for `cycles` control cycles, feeding the watchdog. The hold position is the
    /// setpoint last sent when every joint is within one cycle of rated travel (plus two
    /// ticks) of it, else where the joints are now (measured by a ping first):
    ///
    /// - right after a motion (finished, interrupted, or stopped on a fault) the joints are at
    ///   most one step short of its last setpoint; holding the measured position instead would
    ///   send a joint that is still finishing that step back to where it was pinged;
    /// - an idle arm held every cycle stays at its commanded position instead of following its
    ///   own measurement (which would let a joint that yields a tick under load creep);
    /// - a joint that is farther off (pushed, or after a reset, disable or set-zero, which
    ///   forget the setpoint) is held where it is, never pulled back in one cycle.
    pub fn hold(&mut self, cycles: usize) -> Result<ArmStatus> {
        let here = self.status()?;
        let ticks = self.hold_ticks(&here);
        let mut last = here;
        for k in 0..cycles.max(1) {
            if k > 0 {
                self.pause(self.config.cycle);
            }
            last = self.send_setpoints(&ticks)?;
        }
        Ok(last)
    }

    /// Where [`hold`](Self::hold) holds, given the arm's status `here`.
    fn hold_ticks(&self, here: &ArmStatus) -> [i32; NUM_JOINTS] {
        let measured: [i32; NUM_JOINTS] = std::array::from_fn(|i| here.joints[i].raw_ticks);
        match self.last_setpoint {
            Some(sp)
                if (0..NUM_JOINTS).all(|i| {
                    let off = (i64::from(sp[i]) - i64::from(measured[i])).abs();
                    off <= i64::from(Plan::max_step(&self.config, i)) + 2
                }) =>
            {
                sp
            }
            _ => measured,
        }
    }

    /// One cycle's position commands: all six are sent first, then the six replies are
    /// collected (each joint answers on its own identifier), so a cycle waits for one round trip
    /// rather than six. Sent one joint at a time, each reply awaited before the next command, a
    /// cycle on a loaded machine (or over TCP) had six chances to be held up; a hold-up of
    /// 30 ms on top of the 20 ms cycle passed the modules' 50 ms watchdog (issue 30: the cycle
    /// missed its deadline, measured by `examples/watchdog_load.rs`; no stale frame was read).
    fn send_setpoints(&mut self, ticks: &[i32; NUM_JOINTS]) -> Result<ArmStatus> {
        self.counter = self.counter.wrapping_add(1);
        for j in 1..=NUM_JOINTS {
            // No joint gets two position commands less than a cycle apart, even when the
            // previous cycle's later joints were delayed: the modules pace themselves on it.
            if let Some(t) = self.last_position_sent[j - 1] {
                self.clock.sleep_until(t + self.config.cycle);
            }
            self.last_position_sent[j - 1] = Some(self.clock.now());
            let cmd = Command::SetPosition {
                ticks: ticks[j - 1],
                counter: self.counter,
                dout: self.dout,
            };
            self.transport.send(&cmd.to_frame(j))?;
        }
        let replies = self.collect_replies()?;
        let joints = (1..=NUM_JOINTS)
            .map(|j| self.joint_status(j, &replies[j - 1]))
            .collect();
        self.last_setpoint = Some(*ticks);
        Ok(ArmStatus { joints })
    }

    /// Waits for one reply from every joint (on `(joint << 4) + 1`), at most
    /// [`DriverConfig::reply_timeout`] from now, skipping (and counting) acknowledgements,
    /// status frames, other nodes' frames and malformed frames, as [`exchange`] does.
    ///
    /// [`exchange`]: Self::exchange
    fn collect_replies(&mut self) -> Result<Vec<JointReply>> {
        let mut got: [Option<JointReply>; NUM_JOINTS] = [None; NUM_JOINTS];
        let deadline = self.clock.now() + self.config.reply_timeout;
        while let Some(missing) = got.iter().position(Option::is_none) {
            let now = self.clock.now();
            if now >= deadline {
                return Err(RobotError::Timeout {
                    joint: missing + 1,
                    timeout: self.config.reply_timeout,
                });
            }
            let slice = (deadline - now).min(Duration::from_millis(10));
            let frame = match self.transport.recv(slice) {
                Ok(Some(f)) => f,
                Ok(None) => continue,
                Err(e @ RobotError::Closed(_)) => return Err(e),
                Err(e @ RobotError::Io { .. }) => return Err(e),
                Err(e) => {
                    self.note_skip(e.to_string());
                    continue;
                }
            };
            let Some(j) = (1..=NUM_JOINTS).find(|&j| frame.id() == ids::reply(j)) else {
                continue; // acks, status frames, other nodes
            };
            match Reply::from_frame(&frame) {
                Ok((_, Reply::Joint(r))) if got[j - 1].is_none() => got[j - 1] = Some(r),
                Ok(_) => continue,
                Err(e) => self.note_skip(e.to_string()),
            }
        }
        // Every slot is filled here (the loop ends when none is missing).
        Ok(got.into_iter().flatten().collect())
    }

    /// Plans [`move_to`](Self::move_to) from the current position, with the same checks;
    /// sends nothing but the status pings.
    pub fn plan_move_to(&mut self, target: &[f64]) -> Result<Plan> {
        let target = plan::check_config(&self.config, target, "target")?;
        let start = self.ready()?.positions();
        Plan::move_to(&self.config, &start, &target)
    }

    /// Plans [`jog`](Self::jog) from the current position, with the same checks.
    pub fn plan_jog(&mut self, velocity: &[f64], duration: Duration) -> Result<Plan> {
        let v = plan::check_velocity(&self.config, velocity)?;
        let start = self.ready()?.positions();
        Plan::jog(&self.config, &start, &v, duration)
    }

    /// Plans [`follow`](Self::follow) from the current position, with the same checks.
    pub fn plan_follow(&mut self, trajectory: &[TrajectoryPoint]) -> Result<Plan> {
        plan::check_trajectory_shape(&self.config, trajectory)?;
        let start = self.ready()?.positions();
        Plan::follow(&self.config, &start, trajectory)
    }

    /// Plans a straight-line move of the flange from the current position with `planner`
    /// ([`LinearPlanner::plan`](crate::linear::LinearPlanner::plan): every cycle's IK and every
    /// refusal before anything is sent); run it with [`execute`](Self::execute) on its `plan`.
    pub fn plan_linear(
        &mut self,
        planner: &mut crate::linear::LinearPlanner,
        target: &crate::linear::LineTarget,
        opts: &crate::linear::LinearOptions,
    ) -> Result<crate::linear::LinearPlan> {
        let start = self.ready()?.positions();
        planner.plan(&self.config, &start, target, opts)
    }

    /// Moves to `target` (radians) on a synchronised trapezoidal profile at
    /// [`DriverConfig::speed_fraction`] of the rated speeds. Refused, with nothing sent, if the
    /// target is outside the limits; fails if the arm is not referenced and enabled.
    pub fn move_to(
        &mut self,
        target: &[f64],
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<MotionReport> {
        let plan = self.plan_move_to(target)?;
        self.execute(&plan, progress)
    }

    /// Jogs with joint velocities `velocity` (rad/s) for `duration` (ramping up and down
    /// within it). Refused if a velocity exceeds its joint's maximum or the jog would leave
    /// the limits.
    pub fn jog(
        &mut self,
        velocity: &[f64],
        duration: Duration,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<MotionReport> {
        let plan = self.plan_jog(velocity, duration)?;
        self.execute(&plan, progress)
    }

    /// Follows a timed joint trajectory (times from now, seconds). A first point at time 0
    /// must be within 0.5 degrees of the current position; otherwise the segment from the
    /// current position to the first point is checked like the others. Refused if a point
    /// is outside the limits or a segment is faster than the maximum speed.
    pub fn follow(
        &mut self,
        trajectory: &[TrajectoryPoint],
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<MotionReport> {
        let plan = self.plan_follow(trajectory)?;
        self.execute(&plan, progress)
    }

    /// Sends a validated plan cycle by cycle, to its end.
    pub fn execute(
        &mut self,
        plan: &Plan,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<MotionReport> {
        self.execute_interruptible(plan, &mut |p| {
            progress(p);
            ControlFlow::Continue(())
        })
    }

    /// Sends a validated plan cycle by cycle, calling `progress` after each cycle. When it
    /// returns [`ControlFlow::Break`]:
    ///
    /// - [`Interrupt::Hold`]: the next cycle repeats the setpoint just sent (a hold, no faster
    ///   than the plan) and the motion ends there, with [`MotionReport::interrupted`] set;
    /// - [`Interrupt::Switch`]: the motion goes on with another plan from the next cycle, without
    ///   the hold cycle a new motion starts with. Its `start_ticks` must be the setpoint just
    ///   sent ([`Progress::sample`]'s `commanded`, in ticks) and it is validated like any plan,
    ///   so it must start at the velocity the arm has (e.g. [`Plan::jog_from`]); otherwise the
    ///   arm holds and the error is returned.
    pub fn execute_interruptible(
        &mut self,
        plan: &Plan,
        progress: &mut dyn FnMut(&Progress) -> ControlFlow<Interrupt>,
    ) -> Result<MotionReport> {
        plan.validate(&self.config)?;
        let cycle = self.config.cycle;
        let t0 = self.clock.now();
        let mut cur: std::borrow::Cow<'_, Plan> = std::borrow::Cow::Borrowed(plan);
        // The current plan's time origin (its cycle k is due at t_base + k cycles).
        let mut t_base = t0;
        let mut total = plan.planned_s;
        let mut samples: Vec<Sample> =
            Vec::with_capacity(plan.setpoints.len() + 1 + self.config.settle_cycles);
        let mut k = 0usize;
        let mut settle = 0usize;
        let mut last_sent: Option<Duration> = None;
        let mut interrupted = false;
        let mut held: Option<[i32; NUM_JOINTS]> = None;
        let mut switch_error: Option<RobotError> = None;
        loop {
            // Cycle 0 holds the start; setpoint k - 1 goes out at cycle k.
            let n = cur.setpoints.len() + 1;
            let last = cur.setpoints[n - 2];
            let ticks = match (held, k) {
                (Some(h), _) => h,
                (None, 0) => cur.start_ticks,
                (None, k) if k < n => cur.setpoints[k - 1],
                _ => last,
            };
            // Never catch up after a late cycle: sending setpoints closer together than the
            // cycle would ask the joints for more speed. A late cycle slows the motion down.
            let due = match last_sent {
                Some(t) => (t_base + cycle * k as u32).max(t + cycle),
                None => t0,
            };
            self.clock.sleep_until(due);
            let sent_at = self.clock.now();
            last_sent = Some(sent_at);
            let t_s = (sent_at - t0).as_secs_f64();
            let status = self.send_setpoints(&ticks)?;
            let sample = Sample {
                t_s,
                commanded: std::array::from_fn(|i| self.config.scaling[i].to_rad(ticks[i])),
                measured: status.positions(),
            };
            if let Some((j, bits)) = status.faults().first().copied() {
                let _ = self.stop();
                return Err(fault(j, bits));
            }
            if held.is_some() {
                samples.push(sample);
                if let Some(e) = switch_error {
                    return Err(e);
                }
                break;
            }
            let flow = progress(&Progress {
                fraction: ((k + 1) as f64 / n as f64).min(1.0),
                total_s: total,
                sample: &sample,
            });
            samples.push(sample);
            match flow {
                ControlFlow::Continue(()) => {}
                ControlFlow::Break(Interrupt::Hold) => {
                    interrupted = true;
                    held = Some(ticks);
                    k += 1;
                    continue;
                }
                ControlFlow::Break(Interrupt::Switch(next)) => {
                    let ok = if next.start_ticks != ticks {
                        Err(RobotError::InvalidRequest(
                            "a switched-to plan must start at the setpoint just sent".into(),
                        ))
                    } else {
                        next.validate(&self.config)
                    };
                    match ok {
                        Ok(()) => {
                            total = t_s + next.planned_s;
                            cur = std::borrow::Cow::Owned(next);
                            t_base = sent_at;
                            k = 1;
                            settle = 0;
                        }
                        Err(e) => {
                            interrupted = true;
                            held = Some(ticks);
                            switch_error = Some(e);
                            k += 1;
                        }
                    }
                    continue;
                }
            }
            k += 1;
            if k >= n {
                let arrived = status
                    .joints
                    .iter()
                    .zip(last)
                    .all(|(j, t)| (j.raw_ticks - t).abs() <= 1);
                if arrived || settle >= self.config.settle_cycles {
                    break;
                }
                settle += 1;
            }
        }
        let final_position = samples[samples.len() - 1].measured;
        let peak = windowed_peak_speed(&samples, PEAK_WINDOW_S);
        Ok(MotionReport {
            samples,
            final_position,
            planned_s: total,
            peak_measured_speed_rad_s: peak,
            interrupted,
        })
    }
}

/// What [`Driver::execute_interruptible`]'s callback breaks with.
#[derive(Debug, Clone, PartialEq)]
pub enum Interrupt {
    /// End the motion: hold the setpoint just sent.
    Hold,
    /// Go on with this plan from the next cycle (it starts at the setpoint just sent).
    Switch(Plan),
}

/// The window of [`MotionReport::peak_measured_speed_rad_s`], seconds.
pub const PEAK_WINDOW_S: f64 = 0.2;

/// The highest `|q(t_j) - q(t_i)| / (t_j - t_i)` per joint over pairs of samples where `t_j` is
/// the first sample at least `window` seconds after `t_i`.
pub fn windowed_peak_speed(samples: &[Sample], window: f64) -> Joints {
    let mut peak = [0.0; NUM_JOINTS];
    let mut j = 0;
    for (i, a) in samples.iter().enumerate() {
        j = j.max(i + 1);
        while j < samples.len() && samples[j].t_s - a.t_s < window - 1e-9 {
            j += 1;
        }
        let Some(b) = samples.get(j) else { break };
        let dt = b.t_s - a.t_s;
        for k in 0..NUM_JOINTS {
            peak[k] = f64::max(peak[k], (b.measured[k] - a.measured[k]).abs() / dt);
        }
    }
    peak
}

fn fault(joint: usize, bits: ErrorBits) -> RobotError {
    RobotError::JointFault {
        joint,
        bits: bits.0,
        names: bits.to_string(),
    }
}
