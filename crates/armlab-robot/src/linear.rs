//! Straight-line moves of the flange: the Mover6's `link6` origin moves along the segment from
//! where it is to a target, its orientation by SLERP, planned in full (IK at every control
//! cycle) and checked before the first frame is sent.
//!
//! # Planning
//!
//! 1. **The line.** `transformtraj` ([`armlab::traj::transformtraj`]) from the flange's pose at
//!    the arm's current joints (forward kinematics) to the target: the origin on the straight
//!    segment, the orientation by SLERP, both along one path parameter `s` in `[0, 1]`. A
//!    position-only target ([`LineTarget::Position`]) keeps the start orientation.
//! 2. **The geometric pass.** IK at `N` evenly spaced values of `s`, each solve warm-started
//!    from the previous answer, with `N` such that consecutive poses are at most
//!    [`GEOMETRIC_STEP_M`] and [`GEOMETRIC_STEP_RAD`] apart. It gives the joint path `q(s)`,
//!    its steepest slopes `max |dq_i/ds|`, and the refusals below.
//! 3. **The timing.** `T = t_a + max_i max_s |dq_i/ds| / v_i` for the trapezoid (ramp
//!    `t_a = min(ramp, T / 2)`, peak `s' = 1 / (T - t_a)`, the driver's `move_to` profile) or
//!    `T = (15 / 8) max_i max_s |dq_i/ds| / v_i` for the quintic `s = 10 u^3 - 15 u^4 + 6 u^5`
//!    (peak `s' = 15 / (8 T)`), where `v_i = min(speed_fraction * vmax_i, vmax_i - one encoder
//!    tick per cycle)` as in `move_to`; `T` is rounded up to whole cycles. A duration given in
//!    [`LinearOptions::duration_s`] replaces `T` (then the speed check below may refuse it).
//!    The time scaling `s(t)` is armlab's `trapveltraj` (`EndTime`, `AccelTime`) or
//!    `quinticpolytraj` of the waypoints `[0 1]`.
//! 4. **The control pass.** `transformtraj` sampled at every control cycle, and IK at every
//!    cycle warm-started from the previous cycle's answer (the solver's buffers are reused: no
//!    allocation per cycle), with the same checks, plus the speed check.
//! 5. **The plan.** The cycle configurations are rounded to encoder ticks
//!    ([`Plan`]) and validated like every plan.
//!
//! IK is armlab's numeric solver ([`armlab::ik::NumericSolver`], BFGS, pose weights all 1,
//! solution tolerance 1e-6, no random restarts, joint limits not enforced so that leaving them
//! is seen and named rather than hidden by a clamped answer).
//!
//! # Refusals (nothing is sent)
//!
//! Each is a [`LinearRefusal`] naming where along the line (`s`, the time, the flange position)
//! and is checked at every sample of both passes, in this order:
//!
//! - **IK fails**: the solve ends with a pose error norm above 1e-6 (the target or a point of
//!   the line is out of reach).
//! - **Singularity**: the smallest singular value of the flange's 6 x 6 geometric Jacobian
//!   (base frame, angular rows first) is below [`SINGULAR_SIGMA_MIN`] = 0.01. On the Mover6
//!   that is the wrist within about 3 degrees of `q5 = 0` (sigma is about `0.2 |q5|` there)
//!   and the arm near full stretch (elbow, `q3` near -82 degrees).
//! - **Joint limits**: a joint outside the driver's limits.
//! - **Branch change**: a joint moves more than [`BRANCH_JUMP_RAD`] (0.1 rad, 5.7 degrees)
//!   between consecutive samples of the geometric pass (at most 1 mm and 0.01 rad apart, where
//!   a branch-keeping joint away from singularities moves a few mrad). Such a step is redone in
//!   [`SUBSTEPS`] substeps: a steep but continuous stretch (near a singularity) then moves less
//!   than the bound per substep and passes; a jump to another branch does not. The control pass
//!   is also refused if it lands more than the bound away from the geometric pass's `q(s)`
//!   (linear between its samples) at the same `s`.
//!
//! The thresholds are [`LinearLimits`] in [`LinearOptions`] (the defaults above; tests turn the
//! singularity check off to reach the refusals it would otherwise pre-empt).
//! - **Too fast**: between two cycles a joint needs more than
//!   `vmax_i - one encoder tick per cycle` (so that rounding to ticks never holds a joint back
//!   off the line); the refusal names the joint and the speed it needs. Only a given
//!   [`LinearOptions::duration_s`] can cause it.

use crate::driver::{DriverConfig, Joints, Plan};
use crate::error::{Result, RobotError};
use crate::protocol::NUM_JOINTS;
use armlab::ik::{new_solver, Algorithm, IkParams, IkSolution, IkSolver, Weights};
use armlab::spatial::{pose_to_tform, tform_to_pose, Pose};
use armlab::traj::{
    quinticpolytraj, transformtraj, trapveltraj, QuinticOptions, TimeScaling, TrapParam,
    TrapvelOptions,
};
use armlab::{FrameId, JacobianFrame, Model, Workspace};
use nalgebra::{DMatrix, Matrix6, Vector3};
use std::fmt;
use std::sync::Arc;
use std::time::Duration;

/// Below this smallest singular value of the flange Jacobian the path counts as singular.
pub const SINGULAR_SIGMA_MIN: f64 = 0.01;
/// A joint step larger than this (rad) between neighbouring samples is a branch change.
pub const BRANCH_JUMP_RAD: f64 = 0.1;
/// Largest flange displacement between samples of the geometric pass (m).
pub const GEOMETRIC_STEP_M: f64 = 1e-3;
/// Largest flange rotation between samples of the geometric pass (rad).
pub const GEOMETRIC_STEP_RAD: f64 = 0.01;
/// Substeps of a geometric step whose joints moved more than the branch bound.
pub const SUBSTEPS: usize = 16;
/// Longest straight-line move (s); a longer one is refused.
pub const MAX_DURATION_S: f64 = 600.0;
/// The IK's solution tolerance (the toolbox's pose error norm, weights all 1).
pub const IK_TOLERANCE: f64 = 1e-6;

/// The time scaling along the line.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum LinearScaling {
    /// Trapezoidal speed in `s` with the driver's ramp (the `move_to` profile).
    #[default]
    Trapezoid,
    /// The rest-to-rest quintic (zero speed and acceleration at both ends).
    Quintic,
}

impl LinearScaling {
    /// `trapezoid` or `quintic`.
    pub fn name(self) -> &'static str {
        match self {
            LinearScaling::Trapezoid => "trapezoid",
            LinearScaling::Quintic => "quintic",
        }
    }
}

/// The refusal thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearLimits {
    /// Smallest allowed singular value of the flange Jacobian ([`SINGULAR_SIGMA_MIN`]; 0
    /// turns the singularity check off).
    pub sigma_min: f64,
    /// Largest joint step between neighbouring samples, rad ([`BRANCH_JUMP_RAD`]).
    pub branch_jump_rad: f64,
}

impl Default for LinearLimits {
    fn default() -> Self {
        LinearLimits {
            sigma_min: SINGULAR_SIGMA_MIN,
            branch_jump_rad: BRANCH_JUMP_RAD,
        }
    }
}

/// Options of a straight-line move.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearOptions {
    /// The refusal thresholds (the documented defaults unless a test changes them).
    pub limits: LinearLimits,
    /// The time scaling.
    pub scaling: LinearScaling,
    /// The duration (s, in `(0, 600]`); `None`: the shortest within
    /// [`DriverConfig::speed_fraction`] of the joint speeds.
    pub duration_s: Option<f64>,
}

/// Where the flange goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineTarget {
    /// A position in base_link (m); the orientation stays the start's.
    Position([f64; 3]),
    /// A full pose of `link6` in base_link.
    Pose(Pose),
}

/// A place on the line, for messages: the path parameter, the time (when the pass is timed)
/// and the flange's position there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinePoint {
    /// Path parameter in `[0, 1]`.
    pub s: f64,
    /// Seconds from the start of the move (`None` in the geometric pass).
    pub t_s: Option<f64>,
    /// The flange's position on the line (m, base_link).
    pub position: [f64; 3],
}

impl fmt::Display for LinePoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.position;
        write!(f, "{:.1} % of the line", 100.0 * self.s)?;
        if let Some(t) = self.t_s {
            write!(f, ", t = {t:.2} s")?;
        }
        write!(f, ", flange at [{:.4}, {:.4}, {:.4}] m", p[0], p[1], p[2])
    }
}

/// Why a straight-line move is refused (see the [module documentation](self)).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearRefusal {
    /// IK found no configuration for a pose on the line.
    #[error("IK finds no configuration at {at} (pose error norm {error:.2e} after {iterations} iterations): the line leaves the reachable workspace")]
    IkFailed {
        /// Where.
        at: LinePoint,
        /// The best pose error norm.
        error: f64,
        /// The solver's iterations.
        iterations: usize,
    },
    /// The line passes (near) a singularity.
    #[error("the line passes a singularity at {at}: the Jacobian's smallest singular value is {sigma:.2e} < {threshold} (q5 = {q5_deg:.2} deg)")]
    Singular {
        /// Where.
        at: LinePoint,
        /// The smallest singular value there.
        sigma: f64,
        /// [`SINGULAR_SIGMA_MIN`].
        threshold: f64,
        /// Joint 5 there, degrees (near 0: the wrist singularity).
        q5_deg: f64,
    },
    /// A joint leaves its limits.
    #[error("joint {joint} leaves its limits at {at}: {value_deg:.3} deg is outside [{lower_deg:.3}, {upper_deg:.3}] deg")]
    OutOfLimits {
        /// Joint 1..6.
        joint: usize,
        /// Where.
        at: LinePoint,
        /// Its value there, degrees.
        value_deg: f64,
        /// Lower limit, degrees.
        lower_deg: f64,
        /// Upper limit, degrees.
        upper_deg: f64,
    },
    /// The IK changed branch (a joint jumps).
    #[error("joint {joint} jumps {jump_deg:.2} deg at {at} (more than {bound_deg:.2} deg between neighbouring samples): the line needs a change of IK branch")]
    BranchChange {
        /// Joint 1..6.
        joint: usize,
        /// Where.
        at: LinePoint,
        /// The jump, degrees.
        jump_deg: f64,
        /// [`BRANCH_JUMP_RAD`] in degrees.
        bound_deg: f64,
    },
    /// A joint would be faster than it may go.
    #[error("joint {joint} needs {needed_deg_s:.3} deg/s at {at}, more than its {allowed_deg_s:.3} deg/s (rated {rated_deg_s} deg/s less one encoder tick per cycle)")]
    TooFast {
        /// Joint 1..6.
        joint: usize,
        /// Where.
        at: LinePoint,
        /// The speed it needs, deg/s.
        needed_deg_s: f64,
        /// The speed allowed, deg/s.
        allowed_deg_s: f64,
        /// The rated maximum, deg/s.
        rated_deg_s: f64,
    },
}

/// A planned straight-line move.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlan {
    /// The flange's pose at the start.
    pub start: Pose,
    /// The flange's pose at the end (the target; a position-only target with the start's
    /// orientation).
    pub target: Pose,
    /// The joints at every control cycle (cycle 1 to the end), rad, before rounding to ticks.
    pub configs: Vec<Joints>,
    /// The tick setpoints (validated), ready for [`Driver::execute`](crate::driver::Driver::execute).
    pub plan: Plan,
    /// Duration, seconds.
    pub duration_s: f64,
    /// Samples of the geometric pass.
    pub geometric_samples: usize,
    /// Largest distance of the flange, at a rounded setpoint, from the line (m; forward
    /// kinematics of every setpoint).
    pub max_line_error_m: f64,
    /// Smallest singular value of the Jacobian met along the line.
    pub min_singular_value: f64,
}

/// The planner: the Mover6 model, its flange, and one numeric IK solver with its buffers.
#[derive(Debug)]
pub struct LinearPlanner {
    model: Arc<Model>,
    body: FrameId,
    solver: Box<dyn IkSolver>,
    sol: IkSolution,
    ws: Workspace,
}

/// The joint that moves most from `a` to `b`, and by how much (rad).
fn max_jump(a: &Joints, b: &Joints) -> (usize, f64) {
    (0..NUM_JOINTS)
        .map(|i| (i, (b[i] - a[i]).abs()))
        .fold((0, 0.0), |m, x| if x.1 > m.1 { x } else { m })
}

fn model_err(e: armlab::Error) -> RobotError {
    RobotError::InvalidRequest(format!("straight line: {e}"))
}

impl LinearPlanner {
    /// The built-in Mover6 (the driver's limits), `link6`, BFGS (see the module docs).
    pub fn mover6() -> Result<Self> {
        let model = Arc::new(
            armlab::robots::mover6()
                .and_then(|t| t.compile())
                .map_err(model_err)?,
        );
        let body = model
            .body_frame("link6", "it is the Mover6's flange")
            .map_err(model_err)?;
        let mut params = IkParams::bfgs();
        params.enforce_joint_limits = false;
        params.allow_random_restart = false;
        params.solution_tolerance = IK_TOLERANCE;
        params.max_time = Duration::from_secs(2);
        let solver = new_solver(model.clone(), Algorithm::Bfgs, params, body).map_err(model_err)?;
        let sol = IkSolution::new(model.nq());
        let ws = model.workspace();
        Ok(LinearPlanner {
            model,
            body,
            solver,
            sol,
            ws,
        })
    }

    /// The flange's pose at `q`.
    pub fn flange_pose(&mut self, q: &Joints) -> Result<Pose> {
        let k = self
            .model
            .forward_kinematics(&mut self.ws, q)
            .map_err(model_err)?;
        Ok(*k.pose(self.body))
    }

    /// The smallest singular value of the flange's geometric Jacobian at `q` (no allocation).
    pub fn min_singular_value(&mut self, q: &Joints) -> Result<f64> {
        let mut k = self
            .model
            .forward_kinematics(&mut self.ws, q)
            .map_err(model_err)?;
        let j = k.jacobian(self.body, JacobianFrame::Base);
        let m = Matrix6::from_iterator(j.iter().copied());
        Ok(m.singular_values().min())
    }

    /// IK of `target` from `q0` into `out`; `Err((error, iterations))` when it does not converge.
    fn ik(
        &mut self,
        target: &Pose,
        q0: &Joints,
    ) -> Result<std::result::Result<Joints, (f64, usize)>> {
        self.solver
            .solve_into(self.body, target, &Weights::ONES, q0, &mut self.sol)
            .map_err(model_err)?;
        let r = &self.sol.report;
        if r.pose_error_norm > IK_TOLERANCE || self.sol.config.len() != NUM_JOINTS {
            return Ok(Err((r.pose_error_norm, r.iterations)));
        }
        Ok(Ok(std::array::from_fn(|i| self.sol.config[i])))
    }

    /// IK at one pose of the line from `prev`, with the checks that do not need neighbours:
    /// IK failure, singularity, limits. Returns the joints and the smallest singular value.
    fn solve_checked(
        &mut self,
        c: &DriverConfig,
        target: &Pose,
        prev: &Joints,
        at: LinePoint,
        opts: &LinearOptions,
    ) -> Result<(Joints, f64)> {
        let q = match self.ik(target, prev)? {
            Ok(q) => q,
            Err((error, iterations)) => {
                return Err(LinearRefusal::IkFailed {
                    at,
                    error,
                    iterations,
                }
                .into())
            }
        };
        let sigma = self.min_singular_value(&q)?;
        if sigma < opts.limits.sigma_min {
            return Err(LinearRefusal::Singular {
                at,
                sigma,
                threshold: opts.limits.sigma_min,
                q5_deg: q[4].to_degrees(),
            }
            .into());
        }
        for i in 0..NUM_JOINTS {
            let [lo, hi] = c.limits_rad[i];
            if q[i] < lo - 1e-9 || q[i] > hi + 1e-9 {
                return Err(LinearRefusal::OutOfLimits {
                    joint: i + 1,
                    at,
                    value_deg: q[i].to_degrees(),
                    lower_deg: lo.to_degrees(),
                    upper_deg: hi.to_degrees(),
                }
                .into());
            }
        }
        Ok((q, sigma))
    }

    /// Plans the straight-line move from the joints `start` to `target` under the driver's
    /// configuration `c` (limits, speeds, `speed_fraction`, ramp, cycle, scaling); see the
    /// [module documentation](self). Refusals are [`RobotError::Linear`]; a start outside the
    /// limits or a bad option is [`RobotError::InvalidRequest`] / [`RobotError::OutOfLimits`].
    pub fn plan(
        &mut self,
        c: &DriverConfig,
        start: &Joints,
        target: &LineTarget,
        opts: &LinearOptions,
    ) -> Result<LinearPlan> {
        crate::driver::check_joints(c, start, "the arm's position")?;
        if let Some(d) = opts.duration_s {
            if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
                return Err(RobotError::InvalidRequest(format!(
                    "straight-line duration {d} s is not in (0, {MAX_DURATION_S}]"
                )));
            }
        }
        let p0 = self.flange_pose(start)?;
        let pf = match *target {
            LineTarget::Position(x) => {
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(RobotError::InvalidRequest(
                        "straight-line target position is not finite".into(),
                    ));
                }
                let mut p = p0;
                p.translation.vector = Vector3::from(x);
                p
            }
            LineTarget::Pose(p) => p,
        };
        armlab::ik::check_target(&pf).map_err(model_err)?;
        let (t0, tf) = (pose_to_tform(&p0), pose_to_tform(&pf));
        let origin = p0.translation.vector;
        let dp = pf.translation.vector - origin;
        let length = dp.norm();
        let angle = (p0.rotation.inverse() * pf.rotation).angle();
        let at = |s: f64, t_s: Option<f64>| {
            let p = origin + dp * s;
            LinePoint {
                s,
                t_s,
                position: [p.x, p.y, p.z],
            }
        };

        // The geometric pass.
        let n_geo = ((length / GEOMETRIC_STEP_M)
            .max(angle / GEOMETRIC_STEP_RAD)
            .ceil() as usize)
            .clamp(1, 1_000_000);
        let s_geo: Vec<f64> = (0..=n_geo).map(|k| k as f64 / n_geo as f64).collect();
        let scaling = TimeScaling::Given(s_geo.iter().map(|&s| [s, 0.0, 0.0]).collect());
        let poses = transformtraj(&t0, &tf, [0.0, 1.0], &s_geo, &scaling).map_err(model_err)?;
        let mut q_geo: Vec<Joints> = Vec::with_capacity(n_geo + 1);
        q_geo.push(*start);
        let mut slope = [0.0f64; NUM_JOINTS];
        let mut min_sigma = self.min_singular_value(start)?;
        if min_sigma < opts.limits.sigma_min {
            return Err(LinearRefusal::Singular {
                at: at(0.0, None),
                sigma: min_sigma,
                threshold: opts.limits.sigma_min,
                q5_deg: start[4].to_degrees(),
            }
            .into());
        }
        for k in 1..=n_geo {
            let target = tform_to_pose(&poses.tforms[k], "line pose").map_err(model_err)?;
            let prev = q_geo[k - 1];
            let here = at(s_geo[k], None);
            let (mut q, sigma) = self.solve_checked(c, &target, &prev, here, opts)?;
            min_sigma = min_sigma.min(sigma);
            let ds = s_geo[k] - s_geo[k - 1];
            let jump = max_jump(&prev, &q);
            if jump.1 > opts.limits.branch_jump_rad {
                // Steep but continuous (near a singularity) or a jump to another branch: in
                // SUBSTEPS steps a continuous path moves less than the bound in each.
                let mut p = prev;
                for j in 1..=SUBSTEPS {
                    let s = s_geo[k - 1] + ds * j as f64 / SUBSTEPS as f64;
                    let one = TimeScaling::Given(vec![[s, 0.0, 0.0]]);
                    let pose =
                        transformtraj(&t0, &tf, [0.0, 1.0], &[s], &one).map_err(model_err)?;
                    let target = tform_to_pose(&pose.tforms[0], "line pose").map_err(model_err)?;
                    let sub = at(s, None);
                    let (qs, sigma) = self.solve_checked(c, &target, &p, sub, opts)?;
                    min_sigma = min_sigma.min(sigma);
                    let (i, jump) = max_jump(&p, &qs);
                    if jump > opts.limits.branch_jump_rad {
                        return Err(LinearRefusal::BranchChange {
                            joint: i + 1,
                            at: sub,
                            jump_deg: jump.to_degrees(),
                            bound_deg: opts.limits.branch_jump_rad.to_degrees(),
                        }
                        .into());
                    }
                    for i in 0..NUM_JOINTS {
                        slope[i] = slope[i].max((qs[i] - p[i]).abs() * SUBSTEPS as f64 / ds);
                    }
                    p = qs;
                }
                q = p;
            }
            for i in 0..NUM_JOINTS {
                slope[i] = slope[i].max((q[i] - prev[i]).abs() / ds);
            }
            q_geo.push(q);
        }

        // The timing.
        let cycle = c.cycle.as_secs_f64();
        let mut m = 0.0f64;
        for i in 0..NUM_JOINTS {
            let vmax = c.max_velocity_rad_s[i];
            let v = (c.speed_fraction * vmax).min(vmax - c.scaling[i].resolution_rad() / cycle);
            if v <= 0.0 {
                return Err(RobotError::InvalidRequest(format!(
                    "joint {}: one encoder tick per {:?} cycle is already its maximum speed",
                    i + 1,
                    c.cycle
                )));
            }
            m = m.max(slope[i] / v);
        }
        let ramp = c.ramp.as_secs_f64();
        let wanted = match (opts.duration_s, opts.scaling) {
            (Some(d), _) => d,
            (None, LinearScaling::Trapezoid) => ramp + m,
            (None, LinearScaling::Quintic) => 15.0 / 8.0 * m,
        };
        if wanted > MAX_DURATION_S {
            return Err(RobotError::InvalidRequest(format!(
                "the straight line would take {wanted:.1} s at the allowed joint speeds, more than {MAX_DURATION_S} s"
            )));
        }
        let n = ((wanted / cycle - 1e-9).ceil() as usize).max(2);
        let duration = n as f64 * cycle;
        let t_samples: Vec<f64> = (0..=n).map(|k| k as f64 * cycle).collect();
        let unit = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let s_traj = match opts.scaling {
            LinearScaling::Trapezoid => {
                let ta = ramp.min(duration / 2.0);
                let o = TrapvelOptions {
                    end_time: Some(TrapParam::Scalar(duration)),
                    accel_time: Some(TrapParam::Scalar(ta)),
                    ..TrapvelOptions::default()
                };
                trapveltraj(&unit, n + 1, &o)
            }
            LinearScaling::Quintic => quinticpolytraj(
                &unit,
                &[0.0, duration],
                &t_samples,
                &QuinticOptions::default(),
            ),
        }
        .map_err(model_err)?;
        let scaling = TimeScaling::from_trajectory(&s_traj);
        let s_of: Vec<f64> = (0..=n).map(|k| s_traj.q[(0, k)].clamp(0.0, 1.0)).collect();
        let poses =
            transformtraj(&t0, &tf, [0.0, duration], &t_samples, &scaling).map_err(model_err)?;

        // The control pass.
        let mut configs: Vec<Joints> = Vec::with_capacity(n);
        let mut prev = *start;
        for k in 1..=n {
            let target = tform_to_pose(&poses.tforms[k], "line pose").map_err(model_err)?;
            let here = at(s_of[k], Some(t_samples[k]));
            let (q, sigma) = self.solve_checked(c, &target, &prev, here, opts)?;
            min_sigma = min_sigma.min(sigma);
            // The geometric pass's q(s) at this s, linearly between its samples.
            let x = s_of[k] * n_geo as f64;
            let j = (x.floor() as usize).min(n_geo - 1);
            let a = x - j as f64;
            for i in 0..NUM_JOINTS {
                let reference = q_geo[j][i] + (q_geo[j + 1][i] - q_geo[j][i]) * a;
                let off = (q[i] - reference).abs();
                if off > opts.limits.branch_jump_rad {
                    return Err(LinearRefusal::BranchChange {
                        joint: i + 1,
                        at: here,
                        jump_deg: off.to_degrees(),
                        bound_deg: opts.limits.branch_jump_rad.to_degrees(),
                    }
                    .into());
                }
                let vmax = c.max_velocity_rad_s[i];
                let allowed = vmax - c.scaling[i].resolution_rad() / cycle;
                let needed = (q[i] - prev[i]).abs() / cycle;
                if needed > allowed {
                    return Err(LinearRefusal::TooFast {
                        joint: i + 1,
                        at: here,
                        needed_deg_s: needed.to_degrees(),
                        allowed_deg_s: allowed.to_degrees(),
                        rated_deg_s: (vmax.to_degrees() * 1e6).round() / 1e6,
                    }
                    .into());
                }
            }
            configs.push(q);
            prev = q;
        }

        let plan = Plan::from_path(c, start, &configs, duration)?;
        plan.validate(c)?;
        let mut max_line_error_m = 0.0f64;
        for sp in &plan.setpoints {
            let q: Joints = std::array::from_fn(|i| c.scaling[i].to_rad(sp[i]));
            let p = self.flange_pose(&q)?.translation.vector - origin;
            let along = if length > 0.0 {
                (p.dot(&dp) / (length * length)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            max_line_error_m = max_line_error_m.max((p - dp * along).norm());
        }
        Ok(LinearPlan {
            start: p0,
            target: pf,
            configs,
            plan,
            duration_s: duration,
            geometric_samples: n_geo + 1,
            max_line_error_m,
            min_singular_value: min_sigma,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const QA: Joints = [0.4, 0.3, -0.5, 0.6, 0.5, -0.3];

    fn flange(q: &Joints) -> Vector3<f64> {
        let model = armlab::robots::mover6().unwrap().compile().unwrap();
        let t = model
            .get_transform(&mut model.workspace(), q, "link6", None)
            .unwrap();
        Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
    }

    /// Distance of `p` from the segment `a`-`b`, by projection.
    fn off_line(p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
        let d = b - a;
        let u = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (p - a - d * u).norm()
    }

    fn refusal(r: Result<LinearPlan>) -> LinearRefusal {
        match r {
            Err(RobotError::Linear(l)) => l,
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn a_line_is_followed_within_the_speeds_and_ends_on_target() {
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        let a = flange(&QA);
        let b = a + Vector3::new(-0.05, 0.08, -0.1);
        for scaling in [LinearScaling::Trapezoid, LinearScaling::Quintic] {
            let opts = LinearOptions {
                scaling,
                ..LinearOptions::default()
            };
            let p = pl
                .plan(&c, &QA, &LineTarget::Position([b.x, b.y, b.z]), &opts)
                .unwrap();
            let cycle = c.cycle.as_secs_f64();
            assert!((p.duration_s - p.configs.len() as f64 * cycle).abs() < 1e-9);
            let mut prev = QA;
            let mut peak_ratio = 0.0f64;
            for q in &p.configs {
                assert!(off_line(flange(q), a, b) < 1e-5, "{scaling:?}");
                for i in 0..NUM_JOINTS {
                    let v = (q[i] - prev[i]).abs() / cycle;
                    assert!(v <= c.max_velocity_rad_s[i], "joint {}", i + 1);
                    peak_ratio = peak_ratio.max(v / c.max_velocity_rad_s[i]);
                }
                prev = *q;
            }
            // Timed from the speeds: no joint over speed_fraction (0.5) of its maximum, and the
            // limiting one not far below (its steepest stretch may fall in a ramp).
            assert!(peak_ratio > 0.3 && peak_ratio <= 0.5 + 1e-6, "{peak_ratio}");
            assert!((flange(&prev) - b).norm() < 1e-6);
            // The orientation is kept (position-only target): the rotation at the end is the
            // start's, within the IK tolerance.
            let model = armlab::robots::mover6().unwrap().compile().unwrap();
            let mut ws = model.workspace();
            let r0 = model.get_transform(&mut ws, &QA, "link6", None).unwrap();
            let r1 = model.get_transform(&mut ws, &prev, "link6", None).unwrap();
            let r = r0.fixed_view::<3, 3>(0, 0).transpose() * r1.fixed_view::<3, 3>(0, 0);
            assert!(((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos() < 1e-5);
            // Every rounded setpoint within 1 mm of the line.
            assert!(p.max_line_error_m < 1e-3, "{}", p.max_line_error_m);
            for sp in &p.plan.setpoints {
                let q: Joints = std::array::from_fn(|i| c.scaling[i].to_rad(sp[i]));
                assert!(off_line(flange(&q), a, b) < 1e-3);
            }
        }
    }

    #[test]
    fn a_line_through_the_wrist_singularity_is_refused() {
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        // From q5 = +0.3 to the pose of q5 = -0.3: the wrist passes q5 = 0.
        let mut q1 = QA;
        q1[4] = 0.3;
        let mut q2 = q1;
        q2[4] = -0.3;
        let target = LineTarget::Pose(pl.flange_pose(&q2).unwrap());
        let r = refusal(pl.plan(&c, &q1, &target, &LinearOptions::default()));
        let LinearRefusal::Singular { sigma, q5_deg, .. } = r else {
            panic!("{r}")
        };
        assert!(sigma < SINGULAR_SIGMA_MIN && q5_deg.abs() < 5.0, "{r}");
        assert!(r.to_string().contains("passes a singularity"), "{r}");
        // Starting at the singularity (home has q5 = 0) is refused too.
        let r = refusal(pl.plan(
            &c,
            &[0.0; 6],
            &LineTarget::Position([0.0, 0.0, 0.6]),
            &LinearOptions::default(),
        ));
        assert!(matches!(r, LinearRefusal::Singular { .. }), "{r}");
    }

    #[test]
    fn a_branch_change_is_refused_when_the_singularity_check_is_off() {
        // Without the singularity check the same line swings joints 4 and 6 round as the wrist
        // flips near q5 = 0: a jump that substeps do not resolve.
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        let mut q1 = QA;
        q1[4] = 0.3;
        let mut q2 = q1;
        q2[4] = -0.3;
        let target = LineTarget::Pose(pl.flange_pose(&q2).unwrap());
        let opts = LinearOptions {
            limits: LinearLimits {
                sigma_min: 0.0,
                ..LinearLimits::default()
            },
            ..LinearOptions::default()
        };
        let r = refusal(pl.plan(&c, &q1, &target, &opts));
        let LinearRefusal::BranchChange { jump_deg, .. } = r else {
            panic!("{r}")
        };
        assert!(jump_deg > BRANCH_JUMP_RAD.to_degrees(), "{r}");
        assert!(r.to_string().contains("change of IK branch"), "{r}");
    }

    #[test]
    fn a_line_out_of_the_limits_is_refused() {
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        // Joint 1 from 125 to the pose of 135 degrees (limit 130).
        let mut q1 = QA;
        q1[0] = 125f64.to_radians();
        let mut q2 = q1;
        q2[0] = 135f64.to_radians();
        let target = LineTarget::Pose(pl.flange_pose(&q2).unwrap());
        let r = refusal(pl.plan(&c, &q1, &target, &LinearOptions::default()));
        assert!(
            matches!(r, LinearRefusal::OutOfLimits { joint: 1, value_deg, upper_deg, .. } if value_deg > 130.0 && (upper_deg - 130.0).abs() < 1e-9),
            "{r}"
        );
    }

    #[test]
    fn a_line_out_of_reach_fails_ik_or_meets_the_stretch_singularity() {
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        let far = LineTarget::Position([2.0, 0.0, 0.3]);
        // The arm stretches before the line leaves its reach: the singularity comes first.
        let r = refusal(pl.plan(&c, &QA, &far, &LinearOptions::default()));
        assert!(matches!(r, LinearRefusal::Singular { .. }), "{r}");
        // Without that check, IK fails where the line leaves the reachable workspace (the
        // Mover6 reaches at most 0.06 + 0.19 + 0.29 + 0.055 = 0.6 m from joint 2's axis).
        let opts = LinearOptions {
            limits: LinearLimits {
                sigma_min: 0.0,
                ..LinearLimits::default()
            },
            ..LinearOptions::default()
        };
        let r = refusal(pl.plan(&c, &QA, &far, &opts));
        let LinearRefusal::IkFailed { at, .. } = r else {
            panic!("{r}")
        };
        let shoulder = Vector3::new(0.0, 0.0, 0.13 + 0.0625);
        let reach = (Vector3::from(at.position) - shoulder).norm();
        assert!(reach > 0.5 && reach < 0.62, "{reach} m: {r}");
    }

    #[test]
    fn a_given_duration_too_short_is_refused_naming_the_joint_and_speed() {
        let c = DriverConfig::mover6();
        let mut pl = LinearPlanner::mover6().unwrap();
        let a = flange(&QA);
        let b = a + Vector3::new(-0.05, 0.08, -0.1);
        let opts = LinearOptions {
            duration_s: Some(0.2),
            ..LinearOptions::default()
        };
        let r = refusal(pl.plan(&c, &QA, &LineTarget::Position([b.x, b.y, b.z]), &opts));
        let LinearRefusal::TooFast {
            needed_deg_s,
            allowed_deg_s,
            ..
        } = r
        else {
            panic!("{r}")
        };
        assert!(needed_deg_s > allowed_deg_s, "{r}");
        assert!(r.to_string().contains("deg/s"), "{r}");
        // A bad duration and a start out of the limits are plain errors.
        let bad = LinearOptions {
            duration_s: Some(-1.0),
            ..LinearOptions::default()
        };
        assert!(matches!(
            pl.plan(&c, &QA, &LineTarget::Position([0.3, 0.0, 0.3]), &bad),
            Err(RobotError::InvalidRequest(_))
        ));
        let mut out = QA;
        out[1] = 1.2;
        assert!(matches!(
            pl.plan(
                &c,
                &out,
                &LineTarget::Position([0.3, 0.0, 0.3]),
                &LinearOptions::default()
            ),
            Err(RobotError::OutOfLimits { joint: 2, .. })
        ));
    }
}
