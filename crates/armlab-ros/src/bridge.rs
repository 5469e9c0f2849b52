//! The ROS-independent core of the bridge nodes: validates incoming requests and drives an
//! [`ArmBackend`].
//!
//! Every `on_*` method either starts something on the backend and returns a one-line description
//! of what it did, or returns an [`InputError`] naming why the request was ignored; in that case
//! the backend is not touched, so the arm does not move. The nodes log both and keep running.
//!
//! Conventions (as CPR's driver): joint names `joint1`..`joint6`; JointJog velocities are
//! fractions `-1..=1` of each joint's maximum velocity, scaled by the override; positions in
//! radians within the limits of the robot model the bridge is given ([`JointLimits`]; by default
//! the Mover6 driver's, [`armlab::robots::MOVER6_LIMITS_DEG`]).

use crate::backend::{
    ArmBackend, BackendError, DriverCommand, JointSample, RobotState, TrajectoryPoint,
};
use crate::limits::JointLimits;
use crate::msgs::{JointJog, JointTrajectory, PoseGoal, Request, ServiceCall, ServiceReply};
use crate::LogLevel;
use armlab::robots::{MOVER6_JOINT_NAMES, MOVER6_NUM_JOINTS};
use armlab::spatial::Pose;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use std::time::Duration;

/// Why a request was ignored. The `Display` text is the logged reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// A joint name that is not `joint1`..`joint6`.
    #[error("{msg}: unknown joint name {name:?} (expected joint1..joint6)")]
    UnknownJoint {
        /// The message kind.
        msg: &'static str,
        /// The offending name.
        name: String,
    },
    /// A joint name given twice.
    #[error("{msg}: joint {name:?} given twice")]
    DuplicateJoint {
        /// The message kind.
        msg: &'static str,
        /// The repeated name.
        name: String,
    },
    /// An array whose length does not match the joint names.
    #[error("{msg}: {field} has {got} values for {expected} joint names")]
    Length {
        /// The message kind.
        msg: &'static str,
        /// The field.
        field: String,
        /// Its length.
        got: usize,
        /// The number of joint names.
        expected: usize,
    },
    /// A NaN or infinite number.
    #[error("{msg}: {field} is not finite ({value})")]
    NotFinite {
        /// The message kind.
        msg: &'static str,
        /// The field.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value outside its allowed range (velocity fractions, limits, times).
    #[error("{msg}: {what}")]
    OutOfRange {
        /// The message kind.
        msg: &'static str,
        /// What is out of range, with the numbers.
        what: String,
    },
    /// A pose goal that armlab's IK cannot reach (or IK is not available).
    #[error("pose goal: {0}")]
    Unreachable(String),
    /// A command string that is not one of the documented commands.
    #[error("command {text:?}: {why}")]
    BadCommand {
        /// The command text.
        text: String,
        /// Why it is not understood.
        why: String,
    },
    /// The backend refused the request.
    #[error("{msg}: the arm refused: {source}")]
    Backend {
        /// The message kind.
        msg: &'static str,
        /// The backend's error.
        #[source]
        source: BackendError,
    },
}

/// The driver commands offered as `std_srvs/Trigger` services, by service name (absolute:
/// `/connect`, ...). Override and digital outputs take an argument: they are on the
/// [`COMMAND_SERVICE`].
pub const TRIGGER_SERVICES: [(&str, DriverCommand); 7] = [
    ("connect", DriverCommand::Connect),
    ("disconnect", DriverCommand::Disconnect),
    ("enable", DriverCommand::Enable),
    ("disable", DriverCommand::Disable),
    ("reference", DriverCommand::Reference),
    ("zero", DriverCommand::Zero),
    ("stop", DriverCommand::Stop),
];

/// The service (type `armlab_msgs/RobotCommand`: request `string command`, response
/// `bool success`, `string message`) that takes any `/robot_command` text, CPR's numeric ids
/// included: named after CPR's `/RobotCommand` service.
pub const COMMAND_SERVICE: &str = "RobotCommand";

/// Solves a pose goal for the bridge: target pose of `link6` in `base_link`, the current
/// configuration as initial guess; returns a configuration or the reason it found none.
pub type PoseSolver = Box<
    dyn FnMut(&Pose, &[f64; MOVER6_NUM_JOINTS]) -> Result<[f64; MOVER6_NUM_JOINTS], String> + Send,
>;

/// The bridge between ROS messages and an [`ArmBackend`].
pub struct Bridge<B: ArmBackend> {
    backend: B,
    limits: JointLimits,
    /// How long a JointJog without a duration is held (s).
    pub default_jog_hold: Duration,
    solver: Option<PoseSolver>,
}

impl<B: ArmBackend> std::fmt::Debug for Bridge<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bridge")
            .field("backend", &self.backend.name())
            .field("default_jog_hold", &self.default_jog_hold)
            .field("pose_solver", &self.solver.is_some())
            .finish()
    }
}

/// Map joint names to indices 0..6, checking they are known and unique.
fn joint_indices(msg: &'static str, names: &[String]) -> Result<Vec<usize>, InputError> {
    let mut seen = [false; MOVER6_NUM_JOINTS];
    let mut out = Vec::with_capacity(names.len());
    for n in names {
        let i = MOVER6_JOINT_NAMES
            .iter()
            .position(|j| j == n)
            .ok_or_else(|| InputError::UnknownJoint {
                msg,
                name: n.clone(),
            })?;
        if seen[i] {
            return Err(InputError::DuplicateJoint {
                msg,
                name: n.clone(),
            });
        }
        seen[i] = true;
        out.push(i);
    }
    Ok(out)
}

fn check_finite(msg: &'static str, field: &str, values: &[f64]) -> Result<(), InputError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(InputError::NotFinite {
            msg,
            field: field.to_string(),
            value,
        }),
        None => Ok(()),
    }
}

fn check_len(
    msg: &'static str,
    field: &str,
    got: usize,
    expected: usize,
) -> Result<(), InputError> {
    if got != expected {
        return Err(InputError::Length {
            msg,
            field: field.to_string(),
            got,
            expected,
        });
    }
    Ok(())
}

impl<B: ArmBackend> Bridge<B> {
    /// A bridge over `backend` with the Mover6 driver's limits ([`JointLimits::mover6`]) and a
    /// 0.5 s default jog hold.
    pub fn new(backend: B) -> Self {
        Self::with_limits(backend, JointLimits::mover6())
    }

    /// A bridge over `backend` that checks requests against `limits` (e.g.
    /// [`JointLimits::from_model`] of the node's robot), with a 0.5 s default jog hold.
    pub fn with_limits(backend: B, limits: JointLimits) -> Self {
        Self {
            backend,
            limits,
            default_jog_hold: Duration::from_millis(500),
            solver: None,
        }
    }

    /// The limits requests are checked against.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Install the solver for pose goals. Without one, pose goals are ignored with a logged reason.
    pub fn set_pose_solver(&mut self, solver: PoseSolver) {
        self.solver = Some(solver);
    }

    /// The backend.
    pub fn backend(&mut self) -> &mut B {
        &mut self.backend
    }

    /// The latest joint sample.
    pub fn joint_state(&mut self) -> Result<JointSample, BackendError> {
        self.backend.joint_state()
    }

    /// The latest status.
    pub fn status(&mut self) -> Result<RobotState, BackendError> {
        self.backend.status()
    }

    /// Advance the backend by one cycle.
    pub fn tick(&mut self, dt: Duration) -> Result<(), BackendError> {
        self.backend.tick(dt)
    }

    fn check_limits(
        &self,
        msg: &'static str,
        q: &[f64; MOVER6_NUM_JOINTS],
    ) -> Result<(), InputError> {
        let JointLimits { lower, upper, .. } = &self.limits;
        for i in 0..MOVER6_NUM_JOINTS {
            if q[i] < lower[i] || q[i] > upper[i] {
                return Err(InputError::OutOfRange {
                    msg,
                    what: format!(
                        "{} = {:.4} rad is outside the limits [{:.4}, {:.4}]",
                        MOVER6_JOINT_NAMES[i], q[i], lower[i], upper[i]
                    ),
                });
            }
        }
        Ok(())
    }

    fn current(&mut self, msg: &'static str) -> Result<[f64; MOVER6_NUM_JOINTS], InputError> {
        self.backend
            .joint_state()
            .map(|s| s.positions)
            .map_err(|source| InputError::Backend { msg, source })
    }

    /// `control_msgs/JointJog`: velocities (fractions of the maximum, scaled by the override),
    /// held for `duration` (or the default hold), or relative displacements (a move).
    pub fn on_jog(&mut self, m: &JointJog) -> Result<String, InputError> {
        const MSG: &str = "JointJog";
        let idx = joint_indices(MSG, &m.joint_names)?;
        if idx.is_empty() {
            return Err(InputError::Length {
                msg: MSG,
                field: "joint_names".into(),
                got: 0,
                expected: 1,
            });
        }
        check_finite(MSG, "duration", &[m.duration])?;
        if m.duration < 0.0 {
            return Err(InputError::OutOfRange {
                msg: MSG,
                what: format!("duration {} s is negative", m.duration),
            });
        }
        match (m.velocities.is_empty(), m.displacements.is_empty()) {
            (false, true) => {
                check_len(MSG, "velocities", m.velocities.len(), idx.len())?;
                check_finite(MSG, "velocities", &m.velocities)?;
                if let Some(v) = m.velocities.iter().find(|v| v.abs() > 1.0) {
                    return Err(InputError::OutOfRange {
                        msg: MSG,
                        what: format!(
                            "velocity {} is outside -1..1 (a fraction of the maximum)",
                            armlab::error::Short(*v)
                        ),
                    });
                }
                let st = self
                    .backend
                    .status()
                    .map_err(|source| InputError::Backend { msg: MSG, source })?;
                let mut v = [0.0; MOVER6_NUM_JOINTS];
                for (k, &i) in idx.iter().enumerate() {
                    v[i] = m.velocities[k] * self.limits.max_velocity[i] * st.override_factor;
                }
                // A positive duration is held at most 10 s; zero, negative or NaN takes the
                // default hold (the checked conversion cannot panic whatever the message says).
                let hold = if m.duration > 0.0 {
                    armlab::seconds::duration_from_secs(
                        "duration",
                        m.duration.min(10.0),
                        0.0..=10.0,
                    )
                    .unwrap_or(self.default_jog_hold)
                } else {
                    self.default_jog_hold
                };
                self.backend
                    .jog(v, hold)
                    .map_err(|source| InputError::Backend { msg: MSG, source })?;
                Ok(format!("jog {v:.4?} rad/s for {:.3} s", hold.as_secs_f64()))
            }
            (true, false) => {
                check_len(MSG, "displacements", m.displacements.len(), idx.len())?;
                check_finite(MSG, "displacements", &m.displacements)?;
                let mut q = self.current(MSG)?;
                for (k, &i) in idx.iter().enumerate() {
                    q[i] += m.displacements[k];
                }
                self.check_limits(MSG, &q)?;
                self.backend
                    .move_to(q)
                    .map_err(|source| InputError::Backend { msg: MSG, source })?;
                Ok(format!("move by displacements to {q:.4?}"))
            }
            (true, true) => Err(InputError::Length {
                msg: MSG,
                field: "velocities and displacements".into(),
                got: 0,
                expected: idx.len(),
            }),
            (false, false) => Err(InputError::OutOfRange {
                msg: MSG,
                what: "give velocities or displacements, not both".into(),
            }),
        }
    }

    /// Point `k`'s velocities in joint order (`None` when the message has none): every point
    /// gives one per joint name or none does (point 0 decides), all finite.
    fn trajectory_velocities(
        &self,
        msg: &'static str,
        k: usize,
        p: &crate::msgs::JointTrajectoryPoint,
        idx: &[usize],
        first: &crate::msgs::JointTrajectoryPoint,
    ) -> Result<Option<[f64; MOVER6_NUM_JOINTS]>, InputError> {
        let field = format!("points[{k}].velocities");
        if first.velocities.is_empty() {
            if !p.velocities.is_empty() {
                return Err(InputError::OutOfRange {
                    msg,
                    what: format!("{field} given but points[0].velocities empty: give velocities at every point or at none"),
                });
            }
            return Ok(None);
        }
        check_len(msg, &field, p.velocities.len(), MOVER6_NUM_JOINTS)?;
        check_finite(msg, &field, &p.velocities)?;
        let mut v = [0.0; MOVER6_NUM_JOINTS];
        for (j, &i) in idx.iter().enumerate() {
            v[i] = p.velocities[j];
        }
        Ok(Some(v))
    }

    /// `trajectory_msgs/JointTrajectory`: all six joints, strictly increasing times, every point
    /// within the limits; a single point at time 0 is a move at the override-scaled speed.
    /// Velocities (at every point or at none) make the motion the cubic Hermite spline through
    /// the points (the driver's `JointPath`, the same for every backend); without them it is
    /// linear between the points.
    pub fn on_trajectory(&mut self, m: &JointTrajectory) -> Result<String, InputError> {
        const MSG: &str = "JointTrajectory";
        let idx = joint_indices(MSG, &m.joint_names)?;
        check_len(MSG, "joint_names", idx.len(), MOVER6_NUM_JOINTS)?;
        if m.points.is_empty() {
            return Err(InputError::Length {
                msg: MSG,
                field: "points".into(),
                got: 0,
                expected: 1,
            });
        }
        let mut pts = Vec::with_capacity(m.points.len());
        let mut prev_t = 0.0;
        for (k, p) in m.points.iter().enumerate() {
            let field = format!("points[{k}].positions");
            check_len(MSG, &field, p.positions.len(), MOVER6_NUM_JOINTS)?;
            check_finite(MSG, &field, &p.positions)?;
            check_finite(
                MSG,
                &format!("points[{k}].time_from_start"),
                &[p.time_from_start],
            )?;
            let mut q = [0.0; MOVER6_NUM_JOINTS];
            for (j, &i) in idx.iter().enumerate() {
                q[i] = p.positions[j];
            }
            self.check_limits(MSG, &q)?;
            let qd = self.trajectory_velocities(MSG, k, p, &idx, &m.points[0])?;
            let t = p.time_from_start;
            let ok = if k == 0 { t >= 0.0 } else { t > prev_t };
            if !ok {
                return Err(InputError::OutOfRange {
                    msg: MSG,
                    what: format!("points[{k}].time_from_start {t} s does not increase"),
                });
            }
            prev_t = t;
            pts.push(TrajectoryPoint { time_s: t, q, qd });
        }
        if pts.len() == 1 && pts[0].time_s == 0.0 {
            let q = pts[0].q;
            self.backend
                .move_to(q)
                .map_err(|source| InputError::Backend { msg: MSG, source })?;
            return Ok(format!("move to {q:.4?}"));
        }
        if pts[0].time_s == 0.0 {
            return Err(InputError::OutOfRange {
                msg: MSG,
                what: "points[0].time_from_start is 0 in a multi-point trajectory".into(),
            });
        }
        self.backend
            .follow(&pts)
            .map_err(|source| InputError::Backend { msg: MSG, source })?;
        Ok(format!(
            "follow {} points over {:.3} s",
            pts.len(),
            pts.last().map_or(0.0, |p| p.time_s)
        ))
    }

    /// `geometry_msgs/PoseStamped`: the pose of `link6` in `base_link`, solved with the installed
    /// [`PoseSolver`] (armlab's IK) from the current configuration, then a move.
    pub fn on_pose_goal(&mut self, m: &PoseGoal) -> Result<String, InputError> {
        const MSG: &str = "pose goal";
        if !(m.frame_id.is_empty() || m.frame_id == "base_link") {
            return Err(InputError::OutOfRange {
                msg: MSG,
                what: format!("frame_id {:?} is not base_link", m.frame_id),
            });
        }
        check_finite(MSG, "position", &m.position)?;
        check_finite(MSG, "orientation", &m.orientation)?;
        let [x, y, z, w] = m.orientation;
        let norm = (x * x + y * y + z * z + w * w).sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(InputError::OutOfRange {
                msg: MSG,
                what: format!("orientation quaternion has norm {norm:.6}, not 1"),
            });
        }
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let pose = Pose::from_parts(
            Translation3::new(m.position[0], m.position[1], m.position[2]),
            rot.to_rotation_matrix(),
        );
        let q0 = self.current(MSG)?;
        let Some(solver) = self.solver.as_mut() else {
            return Err(InputError::Unreachable(
                "no IK solver is installed in this node".into(),
            ));
        };
        let q = solver(&pose, &q0).map_err(InputError::Unreachable)?;
        check_finite(MSG, "IK solution", &q)?;
        self.check_limits(MSG, &q)?;
        self.backend
            .move_to(q)
            .map_err(|source| InputError::Backend { msg: MSG, source })?;
        Ok(format!("move to IK solution {q:.4?}"))
    }

    /// Any request: dispatches to the `on_*` method of its kind. Both nodes call this.
    pub fn handle(&mut self, r: &Request) -> Result<String, InputError> {
        match r {
            Request::Jog(m) => self.on_jog(m),
            Request::Trajectory(m) => self.on_trajectory(m),
            Request::Pose(m) => self.on_pose_goal(m),
            Request::Command(c) => self.on_command(c),
            Request::Service(ServiceCall::Trigger(c)) => self.on_driver_command(*c),
            Request::Service(ServiceCall::Command(c)) => self.on_command(c),
        }
    }

    /// [`handle`](Self::handle) with the outcome as a log line: `(Info, what was done)` or
    /// `(Warn, "ignored: <reason>")`, and as a [`ServiceReply`] (for service calls).
    pub fn serve(&mut self, r: &Request) -> (LogLevel, String, ServiceReply) {
        match self.handle(r) {
            Ok(s) => (
                LogLevel::Info,
                s.clone(),
                ServiceReply {
                    success: true,
                    message: s,
                },
            ),
            Err(e) => (
                LogLevel::Warn,
                format!("ignored: {e}"),
                ServiceReply {
                    success: false,
                    message: e.to_string(),
                },
            ),
        }
    }

    /// One driver command (the services of [`TRIGGER_SERVICES`]). `reference` answers once
    /// the joints are referencing, not when they are done (that can take a minute on the real
    /// arm): `/robot_state`'s referenced bits show the progress.
    pub fn on_driver_command(&mut self, cmd: DriverCommand) -> Result<String, InputError> {
        self.backend
            .command(cmd)
            .map_err(|source| InputError::Backend {
                msg: "command",
                source,
            })?;
        Ok(match cmd {
            DriverCommand::Reference => {
                "command Reference started (the referenced bits of /robot_state show progress)"
                    .to_string()
            }
            _ => format!("command {cmd:?} done"),
        })
    }

    /// A text command (the `/robot_command` topic): `connect`, `disconnect`, `enable`, `disable`,
    /// `reference`, `zero`, `stop`, `override F` (F in 0..1), `dout C on|off` (channel C from 0).
    /// CPR's numeric `RobotCommand` ids are accepted too (`1`..`9`, with the same arguments).
    pub fn on_command(&mut self, text: &str) -> Result<String, InputError> {
        let cmd = parse_command(text)?;
        self.on_driver_command(cmd)
    }
}

/// Parse a `/robot_command` text into a [`DriverCommand`].
///
/// ```
/// use armlab_ros::backend::DriverCommand;
/// use armlab_ros::bridge::parse_command;
/// assert_eq!(parse_command("enable").unwrap(), DriverCommand::Enable);
/// assert_eq!(parse_command(" override 0.5 ").unwrap(), DriverCommand::Override(0.5));
/// assert_eq!(parse_command("8 2").unwrap(), DriverCommand::DigitalOutput { channel: 2, on: true });
/// assert!(parse_command("override 2").is_err());
/// ```
pub fn parse_command(text: &str) -> Result<DriverCommand, InputError> {
    let bad = |why: &str| InputError::BadCommand {
        text: text.to_string(),
        why: why.to_string(),
    };
    let words: Vec<&str> = text.split_whitespace().collect();
    let Some((&head, args)) = words.split_first() else {
        return Err(bad("empty"));
    };
    let head = match head {
        "1" => "connect",
        "2" => "disconnect",
        "3" => "enable",
        "4" => "disable",
        "5" => "override",
        "6" => "reference",
        "7" => "zero",
        "8" => "dout-on",
        "9" => "dout-off",
        h => h,
    };
    let no_args = |c: DriverCommand| {
        if args.is_empty() {
            Ok(c)
        } else {
            Err(bad("takes no arguments"))
        }
    };
    match head {
        "connect" => no_args(DriverCommand::Connect),
        "disconnect" => no_args(DriverCommand::Disconnect),
        "enable" => no_args(DriverCommand::Enable),
        "disable" => no_args(DriverCommand::Disable),
        "reference" => no_args(DriverCommand::Reference),
        "zero" => no_args(DriverCommand::Zero),
        "stop" => no_args(DriverCommand::Stop),
        "override" => {
            let [a] = args else {
                return Err(bad("expects one number in 0..1"));
            };
            let f: f64 = a.parse().map_err(|_| bad("expects one number in 0..1"))?;
            if !(0.0..=1.0).contains(&f) {
                return Err(bad("override must be in 0..1"));
            }
            Ok(DriverCommand::Override(f))
        }
        "dout" | "dout-on" | "dout-off" => {
            let (ch, on) = match (head, args) {
                ("dout", [c, s]) => (
                    *c,
                    match *s {
                        "on" | "1" => true,
                        "off" | "0" => false,
                        _ => return Err(bad("expects `dout CHANNEL on|off`")),
                    },
                ),
                ("dout-on", [c]) => (*c, true),
                ("dout-off", [c]) => (*c, false),
                _ => return Err(bad("expects `dout CHANNEL on|off`")),
            };
            let channel: u8 = ch
                .parse()
                .ok()
                .filter(|c| *c < 8)
                .ok_or_else(|| bad("channel must be 0..7"))?;
            Ok(DriverCommand::DigitalOutput { channel, on })
        }
        _ => Err(bad(
            "unknown (connect, disconnect, enable, disable, reference, zero, stop, override F, dout C on|off)",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::FakeArm;
    use crate::msgs::JointTrajectoryPoint;

    fn bridge() -> Bridge<FakeArm> {
        let mut b = Bridge::new(FakeArm::new());
        b.on_command("connect").unwrap();
        b.on_command("enable").unwrap();
        b
    }

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    fn run(b: &mut Bridge<FakeArm>, secs: f64) {
        let n = (secs / 0.05).round() as usize;
        for _ in 0..n {
            b.tick(Duration::from_millis(50)).unwrap();
        }
    }

    #[test]
    fn jog_scales_by_max_velocity_and_override() {
        let mut b = bridge();
        // joint6 at full stick (1.0): 100 deg/s * override 0.25 = 25 deg/s, for 0.4 s = 10 deg.
        let jog = JointJog {
            joint_names: names(&["joint6"]),
            velocities: vec![1.0],
            duration: 0.4,
            ..Default::default()
        };
        b.on_jog(&jog).unwrap();
        run(&mut b, 1.0);
        let q = b.joint_state().unwrap().positions;
        assert!((q[5] - 10f64.to_radians()).abs() < 1e-9, "{q:?}");
        assert_eq!(&q[..5], &[0.0; 5]);
    }

    #[test]
    fn bad_jogs_are_ignored_and_do_not_move() {
        let mut b = bridge();
        let base = JointJog {
            joint_names: names(&["joint1", "joint2"]),
            velocities: vec![0.5, 0.5],
            ..Default::default()
        };
        let cases: Vec<(JointJog, &str)> = vec![
            (
                JointJog {
                    joint_names: names(&["joint1", "elbow"]),
                    ..base.clone()
                },
                "unknown joint name \"elbow\"",
            ),
            (
                JointJog {
                    joint_names: names(&["joint1", "joint1"]),
                    ..base.clone()
                },
                "given twice",
            ),
            (
                JointJog {
                    velocities: vec![0.5],
                    ..base.clone()
                },
                "velocities has 1 values for 2",
            ),
            (
                JointJog {
                    velocities: vec![0.5, f64::NAN],
                    ..base.clone()
                },
                "not finite",
            ),
            (
                JointJog {
                    velocities: vec![0.5, 1.5],
                    ..base.clone()
                },
                "outside -1..1",
            ),
            (
                JointJog {
                    duration: f64::INFINITY,
                    ..base.clone()
                },
                "duration is not finite",
            ),
        ];
        for (jog, want) in cases {
            let err = b.on_jog(&jog).unwrap_err().to_string();
            assert!(err.contains(want), "{err} should contain {want}");
            run(&mut b, 0.2);
            assert_eq!(b.joint_state().unwrap().positions, [0.0; 6]);
        }
        // And the node is still usable: the valid one moves.
        b.on_jog(&base).unwrap();
        run(&mut b, 0.2);
        assert!(b.joint_state().unwrap().positions[0] > 0.0);
    }

    #[test]
    fn jog_when_disabled_is_refused_by_the_arm() {
        let mut b = Bridge::new(FakeArm::new());
        b.on_command("connect").unwrap();
        let jog = JointJog {
            joint_names: names(&["joint1"]),
            velocities: vec![1.0],
            ..Default::default()
        };
        let err = b.on_jog(&jog).unwrap_err();
        assert!(matches!(
            err,
            InputError::Backend {
                source: BackendError::NotEnabled,
                ..
            }
        ));
    }

    #[test]
    fn displacement_jog_moves_relative() {
        let mut b = bridge();
        let jog = JointJog {
            joint_names: names(&["joint3"]),
            displacements: vec![-0.1],
            ..Default::default()
        };
        b.on_jog(&jog).unwrap();
        run(&mut b, 3.0);
        assert!((b.joint_state().unwrap().positions[2] + 0.1).abs() < 1e-12);
    }

    #[test]
    fn trajectory_in_any_joint_order() {
        let mut b = bridge();
        // Names reversed: positions[0] is joint6.
        let t = JointTrajectory {
            joint_names: names(&["joint6", "joint5", "joint4", "joint3", "joint2", "joint1"]),
            points: vec![JointTrajectoryPoint {
                positions: vec![0.6, 0.0, 0.0, 0.0, 0.0, 0.1],
                velocities: vec![],
                time_from_start: 2.0,
            }],
        };
        b.on_trajectory(&t).unwrap();
        run(&mut b, 2.5);
        let q = b.joint_state().unwrap().positions;
        assert!(
            (q[0] - 0.1).abs() < 1e-12 && (q[5] - 0.6).abs() < 1e-12,
            "{q:?}"
        );
    }

    #[test]
    fn trajectory_velocities_make_a_hermite_spline() {
        let mut b = bridge();
        // Joint 1 (named last): rest at 0 -> 0.1 rad moving at 0.2 rad/s at t = 1 s -> 0.3 rad
        // at rest at t = 2 s. By hand, Hermite at s = 1/2 (h00 = h01 = 1/2, h10 = 1/8,
        // h11 = -1/8): t = 0.5 s gives 0.1/2 - 0.2/8 = 0.025; t = 1.5 s gives
        // (0.1 + 0.3)/2 + 0.2/8 = 0.225 (the straight line would give 0.05 and 0.2).
        let v = |x: f64| vec![0.0, 0.0, 0.0, 0.0, 0.0, x];
        let t = JointTrajectory {
            joint_names: names(&["joint6", "joint5", "joint4", "joint3", "joint2", "joint1"]),
            points: vec![
                JointTrajectoryPoint {
                    positions: v(0.1),
                    velocities: v(0.2),
                    time_from_start: 1.0,
                },
                JointTrajectoryPoint {
                    positions: v(0.3),
                    velocities: v(0.0),
                    time_from_start: 2.0,
                },
            ],
        };
        b.on_trajectory(&t).unwrap();
        run(&mut b, 0.5);
        let q = b.joint_state().unwrap().positions;
        assert!((q[0] - 0.025).abs() < 1e-9, "{q:?}");
        run(&mut b, 1.0);
        let q = b.joint_state().unwrap().positions;
        assert!((q[0] - 0.225).abs() < 1e-9, "{q:?}");
        run(&mut b, 1.0);
        assert!((b.joint_state().unwrap().positions[0] - 0.3).abs() < 1e-12);
        // Velocities at some points only, or of the wrong length, are ignored with the reason.
        let mut mixed = t.clone();
        mixed.points[1].velocities.clear();
        let mut late = t.clone();
        late.points[0].velocities.clear();
        let mut short = t.clone();
        short.points[1].velocities.pop();
        for (m, want) in [
            (mixed, "points[1].velocities has 0 values"),
            (late, "give velocities at every point or at none"),
            (short, "points[1].velocities has 5 values"),
        ] {
            let err = b.on_trajectory(&m).unwrap_err().to_string();
            assert!(err.contains(want), "{err} should contain {want}");
        }
        // A Hermite segment whose peak, not its chord, is too fast is refused: rest to rest
        // over 0.4 rad in 1 s has the chord 0.4 rad/s (within 30 deg/s = 0.524 rad/s) but
        // peaks at 1.5 * 0.4 = 0.6 rad/s = 34.377 deg/s half way.
        let mut peak = t.clone();
        peak.points.truncate(1);
        peak.points[0].positions = v(0.4 + 0.3);
        peak.points[0].velocities = v(0.0);
        let err = b.on_trajectory(&peak).unwrap_err().to_string();
        assert!(err.contains("refused: joint 1 at 34.377 deg/s"), "{err}");
    }

    #[test]
    fn bad_trajectories_are_ignored() {
        let mut b = bridge();
        let good = JointTrajectory {
            joint_names: names(&MOVER6_JOINT_NAMES),
            points: vec![JointTrajectoryPoint {
                positions: vec![0.1; 6],
                velocities: vec![],
                time_from_start: 1.0,
            }],
        };
        let mut five = good.clone();
        five.joint_names.pop();
        let mut short = good.clone();
        short.points[0].positions.pop();
        let mut out = good.clone();
        out.points[0].positions[1] = 2.0; // joint2 upper limit is 60 deg = 1.047 rad
        let mut back = good.clone();
        back.points.push(JointTrajectoryPoint {
            positions: vec![0.1; 6],
            velocities: vec![],
            time_from_start: 0.5,
        });
        let mut nan = good.clone();
        nan.points[0].time_from_start = f64::NAN;
        for (t, want) in [
            (five, "joint_names has 5 values for 6"),
            (short, "points[0].positions has 5 values"),
            (out, "joint2 = 2.0000 rad is outside"),
            (back, "points[1].time_from_start 0.5 s does not increase"),
            (nan, "time_from_start is not finite"),
        ] {
            let err = b.on_trajectory(&t).unwrap_err().to_string();
            assert!(err.contains(want), "{err} should contain {want}");
        }
        run(&mut b, 1.0);
        assert_eq!(b.joint_state().unwrap().positions, [0.0; 6]);
    }

    #[test]
    fn pose_goal_without_solver_is_ignored_with_reason() {
        let mut b = bridge();
        let g = PoseGoal {
            frame_id: "base_link".into(),
            position: [0.3, 0.0, 0.4],
            orientation: [0.0, 0.0, 0.0, 1.0],
        };
        let err = b.on_pose_goal(&g).unwrap_err().to_string();
        assert!(err.contains("no IK solver"), "{err}");
        let mut g2 = g.clone();
        g2.orientation = [0.0, 0.0, 0.0, 2.0];
        assert!(b
            .on_pose_goal(&g2)
            .unwrap_err()
            .to_string()
            .contains("norm 2"));
        g2.frame_id = "world".into();
        assert!(b
            .on_pose_goal(&g2)
            .unwrap_err()
            .to_string()
            .contains("not base_link"));
        run(&mut b, 0.5);
        assert_eq!(b.joint_state().unwrap().positions, [0.0; 6]);
    }

    #[test]
    fn commands_parse_and_reach_the_arm() {
        let mut b = Bridge::new(FakeArm::new());
        assert!(b.on_command("enable").is_err()); // not connected yet
        b.on_command("1").unwrap();
        b.on_command("3").unwrap();
        b.on_command("override 0.8").unwrap();
        assert_eq!(b.status().unwrap().override_factor, 0.8);
        b.on_command("dout 3 on").unwrap();
        b.on_command("8 1").unwrap();
        b.on_command("9 3").unwrap();
        assert_eq!(b.backend().digital_outputs(), 0b10);
        for bad in [
            "",
            "fly",
            "override",
            "override x",
            "dout 9 on",
            "enable now",
        ] {
            assert!(b.on_command(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn service_calls_reply_with_the_outcome() {
        let mut b = Bridge::new(FakeArm::new());
        let call = |c| Request::Service(ServiceCall::Trigger(c));
        // Not connected yet: refused, with the reason in the reply and a warning.
        let (level, line, reply) = b.serve(&call(DriverCommand::Enable));
        assert_eq!(level, LogLevel::Warn);
        assert!(!reply.success);
        assert!(reply.message.contains("not connected"), "{}", reply.message);
        assert_eq!(line, format!("ignored: {}", reply.message));
        for c in [DriverCommand::Connect, DriverCommand::Enable] {
            assert!(b.serve(&call(c)).2.success);
        }
        assert!(b.status().unwrap().enabled);
        let (_, _, r) = b.serve(&Request::Service(ServiceCall::Command("5 0.6".into())));
        assert!(r.success, "{}", r.message);
        assert_eq!(b.status().unwrap().override_factor, 0.6);
        let (_, _, r) = b.serve(&Request::Service(ServiceCall::Command("dout 9 on".into())));
        assert!(!r.success && r.message.contains("channel must be 0..7"));
        // Every trigger service maps to its own command, named as the service.
        for (name, cmd) in TRIGGER_SERVICES {
            assert_eq!(parse_command(name).unwrap(), cmd);
        }
    }
}
