//! Motion plans: every cycle's tick setpoints, built and checked before anything is sent.

use super::{DriverConfig, Joints};
use crate::error::{Result, RobotError};
use crate::protocol::NUM_JOINTS;

/// A point of a timed joint trajectory.
///
/// JSON (the `armlab robot follow --file` list form): `{"time_s": t, "q": [6 numbers]}`,
/// optionally with `"qd": [6 numbers]`; any other field is refused (a misspelt `"qd"` would
/// otherwise silently make the motion linear).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryPoint {
    /// Time from the start of the motion, seconds.
    pub time_s: f64,
    /// Joint values, radians.
    pub q: Joints,
    /// Joint velocities at this point, rad/s, or `None`. When every point has them the motion
    /// is a cubic Hermite spline through the points with these slopes; when none has them it is
    /// linear between the points (see [`JointPath`](super::JointPath)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<Joints>,
}

impl TrajectoryPoint {
    /// A point without velocities (linear interpolation to it).
    pub fn new(time_s: f64, q: Joints) -> Self {
        TrajectoryPoint {
            time_s,
            q,
            qd: None,
        }
    }
}

/// A motion as tick setpoints, one row per control cycle (the first row is sent one cycle
/// after the start position `start_ticks`).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The joints' ticks at the start.
    pub start_ticks: [i32; NUM_JOINTS],
    /// Setpoints per cycle (ticks, offset included).
    pub setpoints: Vec<[i32; NUM_JOINTS]>,
    /// The planned duration, seconds.
    pub planned_s: f64,
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

fn limits_err(c: &DriverConfig, i: usize, v: f64) -> RobotError {
    RobotError::OutOfLimits {
        joint: i + 1,
        value_deg: deg(v),
        lower_deg: (deg(c.limits_rad[i][0]) * 1e6).round() / 1e6,
        upper_deg: (deg(c.limits_rad[i][1]) * 1e6).round() / 1e6,
    }
}

/// Six finite values inside the limits.
pub(crate) fn check_config(c: &DriverConfig, q: &[f64], what: &str) -> Result<Joints> {
    if q.len() != NUM_JOINTS {
        return Err(RobotError::InvalidRequest(format!(
            "{what} has {} values; the Mover6 has {NUM_JOINTS} joints",
            q.len()
        )));
    }
    for (i, &v) in q.iter().enumerate() {
        if !v.is_finite() {
            return Err(RobotError::InvalidRequest(format!(
                "{what}: joint {} is not a finite number",
                i + 1
            )));
        }
        let [lo, hi] = c.limits_rad[i];
        if v < lo - 1e-9 || v > hi + 1e-9 {
            return Err(limits_err(c, i, v));
        }
    }
    Ok(std::array::from_fn(|i| q[i]))
}

/// Six finite velocities within the maxima.
pub(crate) fn check_velocity(c: &DriverConfig, v: &[f64]) -> Result<Joints> {
    if v.len() != NUM_JOINTS {
        return Err(RobotError::InvalidRequest(format!(
            "jog velocity has {} values; the Mover6 has {NUM_JOINTS} joints",
            v.len()
        )));
    }
    for (i, &x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(RobotError::InvalidRequest(format!(
                "jog velocity of joint {} is not a finite number",
                i + 1
            )));
        }
        if x.abs() > c.max_velocity_rad_s[i] * (1.0 + 1e-12) {
            return Err(RobotError::TooFast {
                joint: i + 1,
                speed_deg_s: deg(x.abs()),
                max_deg_s: (deg(c.max_velocity_rad_s[i]) * 1e6).round() / 1e6,
                context: "(jog)".into(),
            });
        }
    }
    Ok(std::array::from_fn(|i| v[i]))
}

/// Points in order, finite, inside the limits; at most [`Plan::MAX_POINTS`] of them, the last
/// at most [`Plan::MAX_DURATION_S`] from the start.
pub(crate) fn check_trajectory_shape(c: &DriverConfig, traj: &[TrajectoryPoint]) -> Result<()> {
    if traj.is_empty() {
        return Err(RobotError::InvalidRequest("empty trajectory".into()));
    }
    if traj.len() > Plan::MAX_POINTS {
        return Err(RobotError::InvalidRequest(format!(
            "trajectory of {} points: at most {} points may be followed",
            traj.len(),
            Plan::MAX_POINTS
        )));
    }
    let mut prev = -1.0;
    for (k, p) in traj.iter().enumerate() {
        if !p.time_s.is_finite() || p.time_s < 0.0 || p.time_s <= prev {
            return Err(RobotError::InvalidRequest(format!(
                "trajectory point {k}: time {} s is not after the previous point's ({} s)",
                armlab::error::Short(p.time_s),
                armlab::error::Short(prev.max(0.0))
            )));
        }
        if p.time_s > Plan::MAX_DURATION_S {
            return Err(RobotError::InvalidRequest(format!(
                "trajectory point {k}: time {} s is past the {} s a motion may last",
                armlab::error::Short(p.time_s),
                Plan::MAX_DURATION_S
            )));
        }
        prev = p.time_s;
        check_config(c, &p.q, &format!("trajectory point {k}"))?;
    }
    Ok(())
}

/// The normalised trapezoid: position `s(t)` in `[0, 1]` over duration `t_total` with ramp
/// `ta <= t_total / 2`; peak speed `1 / (t_total - ta)`.
fn trapezoid(t: f64, t_total: f64, ta: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    if t >= t_total {
        return 1.0;
    }
    let vp = 1.0 / (t_total - ta);
    if ta <= 0.0 {
        return (t * vp).min(1.0);
    }
    if t < ta {
        0.5 * vp * t * t / ta
    } else if t <= t_total - ta {
        vp * (ta / 2.0 + (t - ta))
    } else {
        1.0 - 0.5 * vp * (t_total - t) * (t_total - t) / ta
    }
}

impl Plan {
    /// The longest motion planned, seconds (one hour): a move, jog or followed trajectory
    /// that would last longer (a very low speed fraction, a far-off last time) is refused
    /// before anything is computed for it.
    pub const MAX_DURATION_S: f64 = 3600.0;
    /// The most control cycles in one plan (an hour at 10 ms; at the default 20 ms cycle the
    /// duration bound comes first). Bounds the plan's memory (about 100 bytes a cycle).
    pub const MAX_CYCLES: usize = 360_000;
    /// The most points of a followed trajectory.
    pub const MAX_POINTS: usize = 100_000;

    /// Refuses a plan of `duration_s` seconds at the configured cycle that is longer than
    /// [`Plan::MAX_DURATION_S`] or [`Plan::MAX_CYCLES`]; `what` names the motion.
    fn check_size(c: &DriverConfig, duration_s: f64, what: &str) -> Result<usize> {
        let cycle = c.cycle.as_secs_f64();
        let cycles = (duration_s / cycle).ceil();
        let too_long = !duration_s.is_finite()
            || duration_s > Self::MAX_DURATION_S
            || cycles.is_nan()
            || cycles > Self::MAX_CYCLES as f64;
        if too_long {
            return Err(RobotError::InvalidRequest(format!(
                "{what} would last {} s ({} cycles of {} ms): a motion may last at most {} s and {} cycles",
                armlab::error::Short(duration_s),
                armlab::error::Short(cycles),
                armlab::error::Short(cycle * 1e3),
                Self::MAX_DURATION_S,
                Self::MAX_CYCLES
            )));
        }
        Ok(cycles as usize)
    }

    /// The most ticks joint `i` may move in one cycle at its rated speed (never negative).
    pub(super) fn max_step(c: &DriverConfig, i: usize) -> i32 {
        let ticks_per_cycle =
            c.max_velocity_rad_s[i] * c.cycle.as_secs_f64() * c.scaling[i].ticks_per_rad().abs();
        ((ticks_per_cycle + 1e-9).floor() as i32).max(0)
    }

    /// A plan from one configuration per cycle (`path[k]` is sent at cycle `k + 1`), rounded
    /// as every plan is; `planned_s` its duration.
    pub(crate) fn from_path(
        c: &DriverConfig,
        start: &Joints,
        path: &[Joints],
        planned_s: f64,
    ) -> Result<Self> {
        Self::quantize(c, start, path, planned_s)
    }

    /// Rounds a path (one configuration per cycle) to ticks so that no step exceeds the rated
    /// speed, then adds cycles until the final configuration's ticks are reached.
    fn quantize(c: &DriverConfig, start: &Joints, path: &[Joints], planned_s: f64) -> Result<Self> {
        let start_ticks = ticks_of(c, start)?;
        let max_step: [i32; NUM_JOINTS] = std::array::from_fn(|i| Self::max_step(c, i));
        let mut prev = start_ticks;
        let mut setpoints = Vec::with_capacity(path.len() + 4);
        // Saturating: a joint reported at the encoder's extreme (near i32::MIN or MAX ticks)
        // gives a window clipped to the tick range, never one with min > max.
        let step_to = |prev: &[i32; NUM_JOINTS], want: &[i32; NUM_JOINTS]| {
            std::array::from_fn(|i| {
                let lo = prev[i].saturating_sub(max_step[i]);
                let hi = prev[i].saturating_add(max_step[i]);
                want[i].clamp(lo, hi)
            })
        };
        for q in path {
            let want = ticks_of(c, q)?;
            let next: [i32; NUM_JOINTS] = step_to(&prev, &want);
            setpoints.push(next);
            prev = next;
        }
        let goal = match path.last() {
            Some(q) => ticks_of(c, q)?,
            None => start_ticks,
        };
        let mut guard = 0;
        while prev != goal {
            let next = step_to(&prev, &goal);
            setpoints.push(next);
            prev = next;
            guard += 1;
            if guard > 1_000_000 {
                return Err(RobotError::InvalidRequest("plan does not converge".into()));
            }
        }
        if setpoints.is_empty() {
            setpoints.push(start_ticks);
        }
        Ok(Plan {
            start_ticks,
            setpoints,
            planned_s,
        })
    }

    /// A synchronised trapezoidal move from `start` to `target` (see the module docs).
    pub fn move_to(c: &DriverConfig, start: &Joints, target: &Joints) -> Result<Self> {
        let cycle = c.cycle.as_secs_f64();
        let mut t_move: f64 = 0.0;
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
            t_move = t_move.max((target[i] - start[i]).abs() / v);
        }
        if t_move == 0.0 {
            return Self::quantize(c, start, &[], 0.0);
        }
        let ramp = c.ramp.as_secs_f64();
        let t_total = ramp + t_move;
        let ta = ramp.min(t_total / 2.0);
        let n = Self::check_size(c, t_total, "the move")?;
        let path: Vec<Joints> = (1..=n)
            .map(|k| {
                let s = trapezoid(k as f64 * cycle, t_total, ta);
                std::array::from_fn(|i| start[i] + (target[i] - start[i]) * s)
            })
            .collect();
        Self::quantize(c, start, &path, t_total)
    }

    /// A jog at `velocity` (rad/s) for `duration`, ramping within it.
    pub fn jog(
        c: &DriverConfig,
        start: &Joints,
        velocity: &Joints,
        duration: std::time::Duration,
    ) -> Result<Self> {
        let d = duration.as_secs_f64();
        if !(d > 0.0 && d.is_finite()) || d > Self::MAX_DURATION_S {
            return Err(RobotError::InvalidRequest(format!(
                "jog duration {} s must be in (0, {}]",
                armlab::error::Short(d),
                Self::MAX_DURATION_S
            )));
        }
        let ta = c.ramp.as_secs_f64().min(d / 2.0);
        let reach = d - ta;
        for i in 0..NUM_JOINTS {
            let end = start[i] + velocity[i] * reach;
            let [lo, hi] = c.limits_rad[i];
            if end < lo - 1e-9 || end > hi + 1e-9 {
                return Err(limits_err(c, i, end));
            }
        }
        let cycle = c.cycle.as_secs_f64();
        let n = Self::check_size(c, d, "the jog")?;
        let path: Vec<Joints> = (1..=n)
            .map(|k| {
                let s = trapezoid(k as f64 * cycle, d, ta);
                std::array::from_fn(|i| start[i] + velocity[i] * reach * s)
            })
            .collect();
        Self::quantize(c, start, &path, d)
    }

    /// A jog that starts moving: at `v0` (rad/s, e.g. the velocity of the motion it replaces),
    /// changes linearly to `velocity` within the ramp `t_a = min(ramp, duration / 2)`, holds it,
    /// and ramps down to rest within the last `t_a`. With `v0 = 0` this is [`Plan::jog`].
    /// Position: `q(t) = q0 + v0 t + (v - v0) t^2 / (2 t_a)` on the first ramp, then `+ v` per
    /// second, then `v tau - v tau^2 / (2 t_a)` on the last; it ends at
    /// `q0 + (v0 + v) t_a / 2 + v (d - 3 t_a / 2)`. Refused if `velocity` exceeds a maximum or
    /// any point of the path leaves the limits.
    pub fn jog_from(
        c: &DriverConfig,
        start: &Joints,
        v0: &Joints,
        velocity: &Joints,
        duration: std::time::Duration,
    ) -> Result<Self> {
        let v = check_velocity(c, velocity)?;
        let d = duration.as_secs_f64();
        if !(d > 0.0 && d.is_finite()) || d > Self::MAX_DURATION_S {
            return Err(RobotError::InvalidRequest(format!(
                "jog duration {} s must be in (0, {}]",
                armlab::error::Short(d),
                Self::MAX_DURATION_S
            )));
        }
        if v0.iter().any(|x| !x.is_finite()) {
            return Err(RobotError::InvalidRequest(
                "jog start velocity is not finite".into(),
            ));
        }
        let ta = c.ramp.as_secs_f64().min(d / 2.0);
        let pos = |i: usize, t: f64| -> f64 {
            let t = t.clamp(0.0, d);
            if ta <= 0.0 {
                return start[i] + v[i] * t;
            }
            let t1 = t.min(ta);
            let mut q = start[i] + v0[i] * t1 + (v[i] - v0[i]) * t1 * t1 / (2.0 * ta);
            if t > ta {
                q += v[i] * (t.min(d - ta) - ta);
            }
            if t > d - ta {
                let tau = t - (d - ta);
                q += v[i] * tau - v[i] * tau * tau / (2.0 * ta);
            }
            q
        };
        let cycle = c.cycle.as_secs_f64();
        let n = Self::check_size(c, d, "the jog")?;
        let mut path = Vec::with_capacity(n);
        for k in 1..=n {
            let t = k as f64 * cycle;
            let q: Joints = std::array::from_fn(|i| pos(i, t));
            for i in 0..NUM_JOINTS {
                let [lo, hi] = c.limits_rad[i];
                if q[i] < lo - 1e-9 || q[i] > hi + 1e-9 {
                    return Err(limits_err(c, i, q[i]));
                }
            }
            path.push(q);
        }
        Self::quantize(c, start, &path, d)
    }

    /// A timed trajectory sampled at the cycle: linear between the points, or cubic Hermite
    /// when the points carry velocities ([`JointPath`](super::JointPath)). Refused if a segment
    /// is faster than the rated speed (its exact peak, for a Hermite segment) or a sampled
    /// position leaves the limits (a Hermite segment can overshoot its points).
    pub fn follow(c: &DriverConfig, start: &Joints, traj: &[TrajectoryPoint]) -> Result<Self> {
        check_trajectory_shape(c, traj)?;
        if traj[0].time_s == 0.0 {
            for i in 0..NUM_JOINTS {
                if (traj[0].q[i] - start[i]).abs() > 0.5f64.to_radians() {
                    return Err(RobotError::InvalidRequest(format!(
                        "trajectory point 0 at time 0 has joint {} at {:.3} deg, the arm is at {:.3} deg",
                        i + 1,
                        deg(traj[0].q[i]),
                        deg(start[i])
                    )));
                }
            }
        }
        let path = super::JointPath::new(start, traj)?;
        path.check_speeds(&c.max_velocity_rad_s)?;
        let cycle = c.cycle.as_secs_f64();
        let t_end = path.duration();
        let n = Self::check_size(c, t_end, "the trajectory")?;
        let mut out: Vec<Joints> = Vec::with_capacity(n);
        for k in 1..=n {
            let q = path.sample((k as f64 * cycle).min(t_end));
            for i in 0..NUM_JOINTS {
                let [lo, hi] = c.limits_rad[i];
                if q[i] < lo - 1e-9 || q[i] > hi + 1e-9 {
                    return Err(limits_err(c, i, q[i]));
                }
            }
            out.push(q);
        }
        Self::quantize(c, start, &out, t_end)
    }

    /// Checks every setpoint against the limits (one tick of slack for rounding) and every
    /// step against the rated speed: the last gate before anything is sent.
    pub fn validate(&self, c: &DriverConfig) -> Result<()> {
        if self.setpoints.is_empty() {
            return Err(RobotError::InvalidRequest("empty plan".into()));
        }
        let mut prev = self.start_ticks;
        for (k, sp) in self.setpoints.iter().enumerate() {
            for i in 0..NUM_JOINTS {
                let s = c.scaling[i];
                let q = s.to_rad(sp[i]);
                let [lo, hi] = c.limits_rad[i];
                let slack = s.resolution_rad();
                if q < lo - slack || q > hi + slack {
                    return Err(limits_err(c, i, q));
                }
                let step = f64::from((sp[i] - prev[i]).abs()) * s.resolution_rad();
                let v = step / c.cycle.as_secs_f64();
                if v > c.max_velocity_rad_s[i] * (1.0 + 1e-9) {
                    return Err(RobotError::TooFast {
                        joint: i + 1,
                        speed_deg_s: deg(v),
                        max_deg_s: (deg(c.max_velocity_rad_s[i]) * 1e6).round() / 1e6,
                        context: format!("at cycle {k} of the plan"),
                    });
                }
            }
            prev = *sp;
        }
        Ok(())
    }
}

fn ticks_of(c: &DriverConfig, q: &Joints) -> Result<[i32; NUM_JOINTS]> {
    let mut t = [0i32; NUM_JOINTS];
    for i in 0..NUM_JOINTS {
        t[i] = c.scaling[i].to_ticks(q[i])?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jog_from_blends_from_the_start_velocity() {
        let c = DriverConfig::mover6();
        let d = std::time::Duration::from_secs(1);
        let start = [0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let v = [0.2, 0.0, 0.0, 0.0, 0.0, -0.1];
        // From rest it is the plain jog.
        assert_eq!(
            Plan::jog_from(&c, &start, &[0.0; 6], &v, d).unwrap(),
            Plan::jog(&c, &start, &v, d).unwrap()
        );
        // Already at speed: no ramp up. By hand (ramp 0.25 s): 0.75 s at 0.2 rad/s = 0.15, the
        // ramp down adds 0.2 * 0.25 / 2 = 0.025: joint1 ends at 0.1 + 0.175.
        let p = Plan::jog_from(&c, &start, &v, &v, d).unwrap();
        p.validate(&c).unwrap();
        let s0 = c.scaling[0];
        let tick = s0.resolution_rad();
        let q = |k: usize| s0.to_rad(p.setpoints[k][0]);
        assert!((q(p.setpoints.len() - 1) - 0.275).abs() <= tick);
        // The first steps are already 0.2 rad/s * 20 ms = 4 mrad (within a tick each).
        assert!((q(0) - 0.1 - 0.004).abs() <= tick, "{}", q(0));
        assert!((q(1) - q(0) - 0.004).abs() <= 2.0 * tick);
        // Reversing: from -0.2 rad/s to +0.2 within the ramp, never faster than rated.
        let back = Plan::jog_from(&c, &start, &[-0.2, 0.0, 0.0, 0.0, 0.0, 0.0], &v, d).unwrap();
        back.validate(&c).unwrap();
        assert!(
            s0.to_rad(back.setpoints[0][0]) < 0.1,
            "still going down at first"
        );
        // Too fast or out of the limits: refused.
        assert!(Plan::jog_from(&c, &start, &v, &[10.0; 6], d).is_err());
        let far = Plan::jog_from(&c, &[2.2, 0.0, 0.0, 0.0, 0.0, 0.0], &[0.5; 6], &v, d);
        assert!(
            matches!(far, Err(RobotError::OutOfLimits { joint: 1, .. })),
            "{far:?}"
        );
    }

    #[test]
    fn trapezoid_shape() {
        // T = 2, ta = 0.5: peak 1 / 1.5; s(0.5) = 0.5 * (2/3) * 0.5 = 1/6; s(1) = 1/2 by symmetry.
        assert!((trapezoid(0.5, 2.0, 0.5) - 1.0 / 6.0).abs() < 1e-12);
        assert!((trapezoid(1.0, 2.0, 0.5) - 0.5).abs() < 1e-12);
        assert!((trapezoid(1.5, 2.0, 0.5) - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(trapezoid(3.0, 2.0, 0.5), 1.0);
    }

    #[test]
    fn plans_respect_rated_steps_and_end_on_target() {
        let c = DriverConfig {
            speed_fraction: 1.0,
            ..DriverConfig::mover6()
        };
        let start = [0.0; NUM_JOINTS];
        let target = [1.0, -0.5, 0.8, -1.2, 0.9, 2.0];
        let p = Plan::move_to(&c, &start, &target).unwrap();
        p.validate(&c).unwrap();
        let last = p.setpoints.last().unwrap();
        for i in 0..NUM_JOINTS {
            assert!(
                (c.scaling[i].to_rad(last[i]) - target[i]).abs() <= c.scaling[i].resolution_rad()
            );
        }
        // Joint 5 is the slowest: 0.9 rad at 40 deg/s less one tick (2 pi / 1024) per 20 ms,
        // 0.6981 - 0.3068 = 0.3913 rad/s, so T = 0.25 + 0.9 / 0.3913 = 2.55 s.
        assert!(p.planned_s > 2.5 && p.planned_s < 2.6, "{}", p.planned_s);
        // A jog beyond the limit is refused.
        let e = Plan::jog(
            &c,
            &start,
            &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
            std::time::Duration::from_secs(10),
        )
        .unwrap_err();
        assert!(matches!(e, RobotError::OutOfLimits { joint: 1, .. }), "{e}");
    }

    #[test]
    fn validate_catches_a_hand_made_jump() {
        let c = DriverConfig::mover6();
        // Joint 1 may step floor(0.5236 * 0.02 * 121054.3) = 1267 ticks per cycle.
        assert_eq!(Plan::max_step(&c, 0), 1267);
        let mut p = Plan {
            start_ticks: [0, 0, 0, 0, 500, 509],
            setpoints: vec![[1267, 0, 0, 0, 500, 509]],
            planned_s: 0.02,
        };
        p.validate(&c).unwrap();
        p.setpoints[0][0] = 1268;
        let e = p.validate(&c).unwrap_err();
        assert!(matches!(e, RobotError::TooFast { joint: 1, .. }), "{e}");
    }
}
