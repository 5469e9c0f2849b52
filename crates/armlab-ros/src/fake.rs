//! [`FakeArm`]: a small kinematic stand-in for the Mover6, for tests and for running a node
//! without hardware.
//!
//! It is not the protocol-level simulated arm (that speaks CAN frames); it integrates joint
//! motion exactly: a jog moves each joint at its commanded velocity until the hold time ends or a
//! joint limit is reached, `move_to` goes straight in joint space with every joint at most at its
//! maximum velocity times the override (all joints arrive together), and `follow` interpolates
//! linearly between trajectory points in time. Motion needs `Connect` then `Enable`, as on the
//! real arm; `Reference` marks every joint referenced, `Zero` sets the current position as zero.

use crate::backend::{
    ArmBackend, BackendError, DriverCommand, JointSample, RobotState, TrajectoryPoint,
};
use armlab::robots::MOVER6_NUM_JOINTS;
use armlab::robots::{mover6_limits_rad, mover6_max_velocity_rad_s};
use armlab_robot::driver::JointPath;
use std::time::Duration;

#[derive(Debug, Clone)]
enum Motion {
    Idle,
    Jog {
        v: [f64; MOVER6_NUM_JOINTS],
        remaining: f64,
    },
    Move {
        target: [f64; MOVER6_NUM_JOINTS],
    },
    Follow {
        path: JointPath,
        elapsed: f64,
    },
}

/// A kinematic fake of the Mover6 with the driver's joint limits and maximum velocities.
#[derive(Debug, Clone)]
pub struct FakeArm {
    q: [f64; MOVER6_NUM_JOINTS],
    v: [f64; MOVER6_NUM_JOINTS],
    connected: bool,
    enabled: bool,
    referenced: [bool; MOVER6_NUM_JOINTS],
    override_factor: f64,
    digital_outputs: u8,
    motion: Motion,
    lower: [f64; MOVER6_NUM_JOINTS],
    upper: [f64; MOVER6_NUM_JOINTS],
    vmax: [f64; MOVER6_NUM_JOINTS],
}

impl Default for FakeArm {
    fn default() -> Self {
        Self::new()
    }
}

impl FakeArm {
    /// A disconnected, disabled arm at the zero configuration, override 0.25 (CPR's default).
    pub fn new() -> Self {
        let limits = mover6_limits_rad();
        Self {
            q: [0.0; MOVER6_NUM_JOINTS],
            v: [0.0; MOVER6_NUM_JOINTS],
            connected: false,
            enabled: false,
            referenced: [false; MOVER6_NUM_JOINTS],
            override_factor: 0.25,
            digital_outputs: 0,
            motion: Motion::Idle,
            lower: limits.map(|[lo, _]| lo),
            upper: limits.map(|[_, hi]| hi),
            vmax: mover6_max_velocity_rad_s(),
        }
    }

    /// The digital output bits (bit `c` = channel `c`).
    pub fn digital_outputs(&self) -> u8 {
        self.digital_outputs
    }

    /// The current joint positions (rad).
    pub fn positions(&self) -> [f64; MOVER6_NUM_JOINTS] {
        self.q
    }

    fn ready(&self) -> Result<(), BackendError> {
        if !self.connected {
            return Err(BackendError::NotConnected);
        }
        if !self.enabled {
            return Err(BackendError::NotEnabled);
        }
        Ok(())
    }

    fn check_limits(&self, q: &[f64; MOVER6_NUM_JOINTS]) -> Result<(), BackendError> {
        for i in 0..MOVER6_NUM_JOINTS {
            if !(self.lower[i]..=self.upper[i]).contains(&q[i]) {
                return Err(BackendError::Refused(format!(
                    "joint{} position {:.4} rad outside [{:.4}, {:.4}]",
                    i + 1,
                    q[i],
                    self.lower[i],
                    self.upper[i]
                )));
            }
        }
        Ok(())
    }

    fn clamp(&self, q: &mut [f64; MOVER6_NUM_JOINTS]) {
        for (i, qi) in q.iter_mut().enumerate() {
            *qi = qi.clamp(self.lower[i], self.upper[i]);
        }
    }
}

impl ArmBackend for FakeArm {
    fn joint_state(&mut self) -> Result<JointSample, BackendError> {
        Ok(JointSample {
            positions: self.q,
            velocities: self.v,
        })
    }

    fn status(&mut self) -> Result<RobotState, BackendError> {
        let not_enabled = if self.enabled { 0 } else { 0x04 };
        Ok(RobotState {
            connected: self.connected,
            enabled: self.enabled,
            errors: [not_enabled; MOVER6_NUM_JOINTS],
            referenced: self.referenced,
            override_factor: self.override_factor,
        })
    }

    fn jog(
        &mut self,
        velocities: [f64; MOVER6_NUM_JOINTS],
        hold: Duration,
    ) -> Result<(), BackendError> {
        self.ready()?;
        for (i, &vi) in velocities.iter().enumerate() {
            if !vi.is_finite() || vi.abs() > self.vmax[i] * (1.0 + 1e-9) {
                return Err(BackendError::Refused(format!(
                    "joint{} jog velocity {vi} rad/s beyond the maximum {:.4}",
                    i + 1,
                    self.vmax[i]
                )));
            }
        }
        self.motion = Motion::Jog {
            v: velocities,
            remaining: hold.as_secs_f64(),
        };
        Ok(())
    }

    fn move_to(&mut self, positions: [f64; MOVER6_NUM_JOINTS]) -> Result<(), BackendError> {
        self.ready()?;
        self.check_limits(&positions)?;
        self.motion = Motion::Move { target: positions };
        Ok(())
    }

    fn follow(&mut self, points: &[TrajectoryPoint]) -> Result<(), BackendError> {
        self.ready()?;
        for p in points {
            self.check_limits(&p.q)?;
        }
        // The driver's interpolation (linear, or cubic Hermite with velocities) and its exact
        // per-segment speed check.
        let refused = |e: armlab_robot::RobotError| BackendError::Refused(e.to_string());
        let path = JointPath::new(&self.q, points).map_err(refused)?;
        path.check_speeds(&self.vmax).map_err(refused)?;
        self.motion = Motion::Follow { path, elapsed: 0.0 };
        Ok(())
    }

    fn command(&mut self, cmd: DriverCommand) -> Result<(), BackendError> {
        match cmd {
            DriverCommand::Connect => self.connected = true,
            DriverCommand::Disconnect => {
                self.motion = Motion::Idle;
                self.connected = false;
                self.enabled = false;
            }
            DriverCommand::Enable => {
                if !self.connected {
                    return Err(BackendError::NotConnected);
                }
                self.enabled = true;
            }
            DriverCommand::Disable => {
                self.motion = Motion::Idle;
                self.enabled = false;
            }
            DriverCommand::Override(f) => {
                if !(0.0..=1.0).contains(&f) {
                    return Err(BackendError::Refused(format!(
                        "override {f} outside [0, 1]"
                    )));
                }
                self.override_factor = f;
            }
            DriverCommand::Reference => {
                self.ready()?;
                self.referenced = [true; MOVER6_NUM_JOINTS];
            }
            DriverCommand::Zero => {
                self.ready()?;
                self.motion = Motion::Idle;
                self.q = [0.0; MOVER6_NUM_JOINTS];
            }
            DriverCommand::DigitalOutput { channel, on } => {
                if channel >= 8 {
                    return Err(BackendError::Refused(format!(
                        "digital output channel {channel} outside 0..8"
                    )));
                }
                if !self.connected {
                    return Err(BackendError::NotConnected);
                }
                if on {
                    self.digital_outputs |= 1 << channel;
                } else {
                    self.digital_outputs &= !(1 << channel);
                }
            }
            DriverCommand::Stop => self.motion = Motion::Idle,
        }
        Ok(())
    }

    fn tick(&mut self, dt: Duration) -> Result<(), BackendError> {
        let dt = dt.as_secs_f64();
        if dt <= 0.0 {
            return Ok(());
        }
        let before = self.q;
        let mut motion = std::mem::replace(&mut self.motion, Motion::Idle);
        let keep = match &mut motion {
            Motion::Idle => false,
            Motion::Jog { v, remaining } => {
                let step = dt.min(*remaining);
                for i in 0..MOVER6_NUM_JOINTS {
                    self.q[i] += v[i] * step;
                }
                let mut q = self.q;
                self.clamp(&mut q);
                self.q = q;
                *remaining -= step;
                *remaining > 0.0
            }
            Motion::Move { target } => {
                // Time for the slowest joint at override-scaled speed; all arrive together.
                let speed: Vec<f64> = self
                    .vmax
                    .iter()
                    .map(|v| v * self.override_factor.max(1e-3))
                    .collect();
                let t_needed = (0..MOVER6_NUM_JOINTS)
                    .map(|i| (target[i] - self.q[i]).abs() / speed[i])
                    .fold(0.0, f64::max);
                if t_needed <= dt {
                    self.q = *target;
                    false
                } else {
                    let s = dt / t_needed;
                    for i in 0..MOVER6_NUM_JOINTS {
                        self.q[i] += (target[i] - self.q[i]) * s;
                    }
                    true
                }
            }
            Motion::Follow { path, elapsed } => {
                *elapsed += dt;
                self.q = path.sample(*elapsed);
                *elapsed < path.duration()
            }
        };
        if keep {
            self.motion = motion;
        }
        for i in 0..MOVER6_NUM_JOINTS {
            self.v[i] = (self.q[i] - before[i]) / dt;
        }
        Ok(())
    }

    fn name(&self) -> &str {
        "fake"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ready_arm() -> FakeArm {
        let mut a = FakeArm::new();
        a.command(DriverCommand::Connect).unwrap();
        a.command(DriverCommand::Enable).unwrap();
        a
    }

    #[test]
    fn motion_needs_connect_and_enable() {
        let mut a = FakeArm::new();
        assert_eq!(a.move_to([0.1; 6]), Err(BackendError::NotConnected));
        a.command(DriverCommand::Connect).unwrap();
        assert_eq!(a.move_to([0.1; 6]), Err(BackendError::NotEnabled));
        a.command(DriverCommand::Enable).unwrap();
        assert!(a.move_to([0.1; 6]).is_ok());
    }

    #[test]
    fn jog_integrates_velocity_for_the_hold_time() {
        let mut a = ready_arm();
        // 0.1 rad/s on joint1 for 0.5 s, ticked for 1 s in 10 steps: 0.05 rad, then at rest.
        a.jog([0.1, 0.0, 0.0, 0.0, 0.0, 0.0], Duration::from_millis(500))
            .unwrap();
        for _ in 0..10 {
            a.tick(Duration::from_millis(100)).unwrap();
        }
        assert!((a.positions()[0] - 0.05).abs() < 1e-12);
        assert_eq!(a.joint_state().unwrap().velocities, [0.0; 6]);
    }

    #[test]
    fn move_takes_the_time_of_the_slowest_joint() {
        let mut a = ready_arm();
        a.command(DriverCommand::Override(1.0)).unwrap();
        // joint1 0.5236 rad (30 deg) at 30 deg/s: 1 s; joint6 0.1 rad at 100 deg/s is faster.
        let target = [30f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.1];
        a.move_to(target).unwrap();
        for _ in 0..5 {
            a.tick(Duration::from_millis(100)).unwrap();
        }
        // Half way after 0.5 s, all joints proportionally.
        assert!((a.positions()[0] - 15f64.to_radians()).abs() < 1e-9);
        assert!((a.positions()[5] - 0.05).abs() < 1e-9);
        for _ in 0..6 {
            a.tick(Duration::from_millis(100)).unwrap();
        }
        assert_eq!(a.positions(), target);
    }

    #[test]
    fn refuses_out_of_limit_and_too_fast() {
        let mut a = ready_arm();
        // joint2 upper limit is 60 deg.
        assert!(matches!(
            a.move_to([0.0, 61f64.to_radians(), 0.0, 0.0, 0.0, 0.0]),
            Err(BackendError::Refused(_))
        ));
        // 1 rad in 0.1 s on joint1 (max 30 deg/s = 0.52 rad/s).
        let p = TrajectoryPoint::new(0.1, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(matches!(a.follow(&[p]), Err(BackendError::Refused(_))));
        assert_eq!(a.positions(), [0.0; 6]);
    }

    #[test]
    fn follow_interpolates_in_time() {
        let mut a = ready_arm();
        let pts = [
            TrajectoryPoint::new(1.0, [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]),
            TrajectoryPoint::new(2.0, [0.2, 0.3, 0.0, 0.0, 0.0, 0.0]),
        ];
        a.follow(&pts).unwrap();
        for _ in 0..15 {
            a.tick(Duration::from_millis(100)).unwrap();
        }
        // t = 1.5: joint1 done (0.2), joint2 half way (0.15).
        assert!((a.positions()[0] - 0.2).abs() < 1e-9);
        assert!((a.positions()[1] - 0.15).abs() < 1e-9);
    }

    #[test]
    fn status_flags_follow_state() {
        let mut a = FakeArm::new();
        // Disconnected, motors not enabled (0x04 on every joint).
        assert_eq!(a.status().unwrap().flags(), 0x104);
        a.command(DriverCommand::Connect).unwrap();
        a.command(DriverCommand::Enable).unwrap();
        a.command(DriverCommand::Reference).unwrap();
        assert_eq!(a.status().unwrap().flags(), 0x200 | (0x3F << 16));
    }
}
