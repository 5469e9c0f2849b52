//! Timed joint trajectories as the driver (and every backend that follows trajectories)
//! interpolates them, and the two JSON forms `armlab robot follow` reads.
//!
//! # Interpolation
//!
//! A [`JointPath`] is the trajectory's points preceded, when the first point is later than
//! time 0, by the arm's start position at time 0 (at rest). Between two knots
//! `(t0, q0, v0)` and `(t1, q1, v1)`, with `h = t1 - t0` and `s = (t - t0) / h`:
//!
//! - **with velocities** (every point has `qd`; the start knot then has velocity 0): the cubic
//!   Hermite polynomial
//!   `q(s) = (2s^3 - 3s^2 + 1) q0 + (s^3 - 2s^2 + s) h v0 + (-2s^3 + 3s^2) q1 + (s^3 - s^2) h v1`,
//!   which passes through both points with the given velocities (position and velocity are
//!   continuous at every point);
//! - **without** (no point has `qd`): the straight line `q0 + s (q1 - q0)`.
//!
//! Giving velocities at some points and not at others is refused. Sampled densely (as
//! `armlab traj --json` does), the Hermite spline of a C1 trajectory is within `O(h^4)` of it;
//! linear interpolation of the same samples is only `O(h^2)` close and its speed jumps at every
//! sample.
//!
//! # Speeds
//!
//! [`JointPath::check_speeds`] bounds the speed on every segment: `|q1 - q0| / h` for a line;
//! for a Hermite segment the exact peak of `|q'(t)|`, a quadratic in `s`
//! (`q'(s) = a s^2 + b s + v0` with `a = 3 (v0 + v1) - 6 D`, `b = 6 D - 4 v0 - 2 v1`,
//! `D = (q1 - q0) / h`), at `s = 0`, `s = 1` and its vertex `-b / 2a` when that is inside.

use super::Joints;
use crate::error::{Result, RobotError};
use crate::protocol::NUM_JOINTS;

use super::plan::TrajectoryPoint;

/// One knot of a [`JointPath`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knot {
    t: f64,
    q: Joints,
    v: Option<Joints>,
}

/// A timed joint trajectory from the arm's start, ready to sample (see the
/// [module documentation](self) for the interpolation).
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath {
    knots: Vec<Knot>,
    /// The start knot (the arm's position at time 0) was added before the points.
    with_start: bool,
}

impl JointPath {
    /// The path from `start` (the arm's joints at time 0, rad) through `points` (times in
    /// seconds from now, strictly increasing, the first at or after 0). Refused
    /// ([`RobotError::InvalidRequest`]) if `points` is empty, its times do not increase or are not
    /// finite, or only some points have velocities. A first point at time 0 replaces the start.
    pub fn new(start: &Joints, points: &[TrajectoryPoint]) -> Result<Self> {
        let Some(first) = points.first() else {
            return Err(RobotError::InvalidRequest("empty trajectory".into()));
        };
        let with_v = first.qd.is_some();
        let mut prev = -1.0;
        for (k, p) in points.iter().enumerate() {
            if !p.time_s.is_finite() || p.time_s < 0.0 || p.time_s <= prev {
                return Err(RobotError::InvalidRequest(format!(
                    "trajectory point {k}: time {} s is not after the previous point's ({} s)",
                    p.time_s,
                    prev.max(0.0)
                )));
            }
            prev = p.time_s;
            if p.qd.is_some() != with_v {
                return Err(RobotError::InvalidRequest(format!(
                    "trajectory point {k} {} velocities but point 0 {}: give velocities at every point or at none",
                    if with_v { "has no" } else { "has" },
                    if with_v { "has them" } else { "has none" },
                )));
            }
            if let Some(v) = &p.qd {
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(RobotError::InvalidRequest(format!(
                        "trajectory point {k}: velocity of joint {} is not a finite number",
                        i + 1
                    )));
                }
            }
        }
        let mut knots = Vec::with_capacity(points.len() + 1);
        let with_start = first.time_s > 0.0;
        if with_start {
            knots.push(Knot {
                t: 0.0,
                q: *start,
                v: with_v.then_some([0.0; NUM_JOINTS]),
            });
        }
        knots.extend(points.iter().map(|p| Knot {
            t: p.time_s,
            q: p.q,
            v: p.qd,
        }));
        Ok(JointPath { knots, with_start })
    }

    /// The path interpolates with velocities (cubic Hermite), not linearly.
    pub fn has_velocities(&self) -> bool {
        self.knots[0].v.is_some()
    }

    /// The time of the last point, seconds.
    pub fn duration(&self) -> f64 {
        self.knots[self.knots.len() - 1].t
    }

    /// How knot `j` is named in messages: "the current position" or "trajectory point k".
    fn name(&self, j: usize) -> String {
        match (self.with_start, j) {
            (true, 0) => "the current position".into(),
            (true, j) => format!("trajectory point {}", j - 1),
            (false, j) => format!("trajectory point {j}"),
        }
    }

    /// Refuses ([`RobotError::TooFast`], naming the joint, the speed and the segment) a path
    /// whose speed on some segment exceeds `max_velocity` (rad/s, per joint); see the
    /// [module documentation](self) for how the peak is found.
    pub fn check_speeds(&self, max_velocity: &Joints) -> Result<()> {
        for j in 0..self.knots.len().saturating_sub(1) {
            let (a, b) = (&self.knots[j], &self.knots[j + 1]);
            for i in 0..NUM_JOINTS {
                let v = peak_speed(a, b, i);
                if v > max_velocity[i] * (1.0 + 1e-12) {
                    return Err(RobotError::TooFast {
                        joint: i + 1,
                        speed_deg_s: v.to_degrees(),
                        max_deg_s: (max_velocity[i].to_degrees() * 1e6).round() / 1e6,
                        context: format!("between {} and {}", self.name(j), self.name(j + 1)),
                    });
                }
            }
        }
        Ok(())
    }

    /// The joints at time `t` (seconds; before 0 the first knot, after the end the last).
    pub fn sample(&self, t: f64) -> Joints {
        let n = self.knots.len();
        if n == 1 || t <= self.knots[0].t {
            return self.knots[0].q;
        }
        if t >= self.knots[n - 1].t {
            return self.knots[n - 1].q;
        }
        // The segment [knot j, knot j + 1] that holds t.
        let j = self.knots.partition_point(|k| k.t < t).clamp(1, n - 1) - 1;
        interpolate(&self.knots[j], &self.knots[j + 1], t)
    }
}

fn interpolate(a: &Knot, b: &Knot, t: f64) -> Joints {
    let h = b.t - a.t;
    let s = ((t - a.t) / h).clamp(0.0, 1.0);
    match (a.v, b.v) {
        (Some(va), Some(vb)) => {
            let (s2, s3) = (s * s, s * s * s);
            let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
            let h10 = s3 - 2.0 * s2 + s;
            let h01 = -2.0 * s3 + 3.0 * s2;
            let h11 = s3 - s2;
            std::array::from_fn(|i| h00 * a.q[i] + h10 * h * va[i] + h01 * b.q[i] + h11 * h * vb[i])
        }
        _ => std::array::from_fn(|i| a.q[i] + (b.q[i] - a.q[i]) * s),
    }
}

/// The highest `|q_i'(t)|` on the segment from `a` to `b`.
fn peak_speed(a: &Knot, b: &Knot, i: usize) -> f64 {
    let h = b.t - a.t;
    let d = (b.q[i] - a.q[i]) / h;
    match (a.v, b.v) {
        (Some(va), Some(vb)) => {
            let (v0, v1) = (va[i], vb[i]);
            let qa = 3.0 * (v0 + v1) - 6.0 * d;
            let qb = 6.0 * d - 4.0 * v0 - 2.0 * v1;
            let mut peak = v0.abs().max(v1.abs());
            if qa != 0.0 {
                let s = -qb / (2.0 * qa);
                if s > 0.0 && s < 1.0 {
                    peak = peak.max((qa * s * s + qb * s + v0).abs());
                }
            }
            peak
        }
        _ => d.abs(),
    }
}

/// `armlab traj --json`'s form: sample times, and per sample the joints and (optionally) the
/// velocities; accelerations (`qdd`) and anything else are ignored.
/// `armlab traj --json`'s document; any field other than these four is refused.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Sampled {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    #[serde(default)]
    qd: Option<Vec<Vec<f64>>>,
    /// Written by `armlab traj --json`, not used.
    #[serde(default, rename = "qdd")]
    _qdd: Option<serde::de::IgnoredAny>,
}

fn joints_of(v: &[f64], what: &str, k: usize) -> Result<Joints> {
    v.try_into().map_err(|_| {
        RobotError::InvalidRequest(format!(
            "{what}[{k}] has {} values; the Mover6 has {NUM_JOINTS} joints",
            v.len()
        ))
    })
}

/// Reads a trajectory in either JSON form, told apart by its first character:
///
/// - a list `[{"time_s": t, "q": [6 numbers], "qd": [6 numbers]?}, ..]` (see
///   [`TrajectoryPoint`]);
/// - an object `{"t": [..], "q": [[6 numbers], ..], "qd": [[..], ..]?, "qdd": ..}`, the output
///   of `armlab traj --json`: point `k` is `t[k]`, `q[k]`, `qd[k]` (`qdd` is not used).
///
/// A field neither form has (`"qdd"` aside, which the object form may carry) is refused, so a
/// misspelt `"qd"` is an error rather than a silently linear motion.
///
/// Errors are [`RobotError::InvalidRequest`] with the JSON parser's line and column, or the
/// field and sample that has the wrong length. Times and limits are checked later, by
/// [`JointPath::new`] and the driver.
pub fn parse_trajectory_json(text: &str) -> Result<Vec<TrajectoryPoint>> {
    let bad = |e: serde_json::Error, form: &str| {
        RobotError::InvalidRequest(format!("{e} (expected {form})"))
    };
    match text.trim_start().chars().next() {
        Some('[') => serde_json::from_str::<Vec<TrajectoryPoint>>(text)
            .map_err(|e| bad(e, "[{\"time_s\": t, \"q\": [6 numbers]}, ..]")),
        Some('{') => {
            let s: Sampled = serde_json::from_str(text)
                .map_err(|e| bad(e, "{\"t\": [..], \"q\": [[6 numbers], ..], \"qd\": ..}"))?;
            if s.q.len() != s.t.len() {
                return Err(RobotError::InvalidRequest(format!(
                    "q has {} samples but t has {}",
                    s.q.len(),
                    s.t.len()
                )));
            }
            if let Some(qd) = &s.qd {
                if qd.len() != s.t.len() {
                    return Err(RobotError::InvalidRequest(format!(
                        "qd has {} samples but t has {}",
                        qd.len(),
                        s.t.len()
                    )));
                }
            }
            (0..s.t.len())
                .map(|k| {
                    Ok(TrajectoryPoint {
                        time_s: s.t[k],
                        q: joints_of(&s.q[k], "q", k)?,
                        qd: match &s.qd {
                            Some(qd) => Some(joints_of(&qd[k], "qd", k)?),
                            None => None,
                        },
                    })
                })
                .collect()
        }
        _ => Err(RobotError::InvalidRequest(
            "a trajectory is a JSON list [{\"time_s\", \"q\"}, ..] or an object {\"t\", \"q\", \"qd\"}"
                .into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(t: f64, q0: f64, v0: Option<f64>) -> TrajectoryPoint {
        let mut q = [0.0; NUM_JOINTS];
        q[0] = q0;
        TrajectoryPoint {
            time_s: t,
            q,
            qd: v0.map(|v| {
                let mut x = [0.0; NUM_JOINTS];
                x[0] = v;
                x
            }),
        }
    }

    #[test]
    fn hermite_reproduces_a_cubic_exactly() {
        // q(t) = t^3 - t on [0, 2]: q' = 3t^2 - 1. Hermite of the end values and slopes is the
        // cubic itself.
        let f = |t: f64| t * t * t - t;
        let df = |t: f64| 3.0 * t * t - 1.0;
        let pts = [
            pt(0.0, f(0.0), Some(df(0.0))),
            pt(2.0, f(2.0), Some(df(2.0))),
        ];
        let p = JointPath::new(&[0.0; NUM_JOINTS], &pts).unwrap();
        assert!(p.has_velocities());
        for k in 0..=20 {
            let t = k as f64 * 0.1;
            assert!((p.sample(t)[0] - f(t)).abs() < 1e-12, "t = {t}");
        }
        // Peak |q'| on [0, 2] is at t = 2 (11); at t = 0 it is 1. A limit of 10 refuses it.
        let mut vmax = [100.0; NUM_JOINTS];
        vmax[0] = 10.0;
        let e = p.check_speeds(&vmax).unwrap_err();
        assert!(
            matches!(e, RobotError::TooFast { joint: 1, speed_deg_s, .. } if (speed_deg_s - 11f64.to_degrees()).abs() < 1e-9),
            "{e}"
        );
        vmax[0] = 11.0 + 1e-9;
        p.check_speeds(&vmax).unwrap();
    }

    #[test]
    fn interior_speed_peak_is_found() {
        // Rest to rest over 1 unit in 1 s: the Hermite is 3s^2 - 2s^3, speed 6s - 6s^2, peak
        // 1.5 at s = 1/2 (more than the chord's 1).
        let pts = [pt(1.0, 1.0, Some(0.0))];
        let p = JointPath::new(&[0.0; NUM_JOINTS], &pts).unwrap();
        assert!((p.sample(0.5)[0] - 0.5).abs() < 1e-15);
        assert!((p.sample(0.25)[0] - (3.0 / 16.0 - 2.0 / 64.0)).abs() < 1e-15);
        let mut vmax = [1.0; NUM_JOINTS];
        vmax[0] = 1.49;
        let e = p.check_speeds(&vmax).unwrap_err();
        assert!(e.to_string().contains("85.944 deg/s"), "{e}");
        assert!(
            e.to_string()
                .contains("between the current position and trajectory point 0"),
            "{e}"
        );
        vmax[0] = 1.5;
        p.check_speeds(&vmax).unwrap();
    }

    #[test]
    fn linear_without_velocities_and_mixed_refused() {
        let pts = [pt(1.0, 0.2, None), pt(2.0, 0.0, None)];
        let p = JointPath::new(&[0.0; NUM_JOINTS], &pts).unwrap();
        assert!(!p.has_velocities());
        assert!((p.sample(0.5)[0] - 0.1).abs() < 1e-15);
        assert!((p.sample(1.75)[0] - 0.05).abs() < 1e-15);
        assert_eq!(p.sample(5.0)[0], 0.0);
        let mixed = [pt(1.0, 0.2, Some(0.0)), pt(2.0, 0.0, None)];
        let e = JointPath::new(&[0.0; NUM_JOINTS], &mixed).unwrap_err();
        assert!(e.to_string().contains("point 1 has no velocities"), "{e}");
        let back = [pt(1.0, 0.2, None), pt(1.0, 0.0, None)];
        assert!(JointPath::new(&[0.0; NUM_JOINTS], &back).is_err());
        assert!(JointPath::new(&[0.0; NUM_JOINTS], &[]).is_err());
    }

    #[test]
    fn both_json_forms_are_read() {
        let list = r#"[{"time_s": 1, "q": [0.1, 0, 0, 0, 0, 0]},
                       {"time_s": 2, "q": [0.2, 0, 0, 0, 0, 0], "qd": [0, 0, 0, 0, 0, 0]}]"#;
        let l = parse_trajectory_json(list).unwrap();
        assert_eq!(l.len(), 2);
        assert_eq!(l[0].qd, None);
        assert_eq!(l[1].qd, Some([0.0; 6]));
        let obj = r#" {"t": [0, 0.5], "q": [[0,0,0,0,0,0],[0.1,0,0,0,0,0]],
                       "qd": [[0,0,0,0,0,0],[0.2,0,0,0,0,0]], "qdd": [[],[]]}"#;
        let o = parse_trajectory_json(obj).unwrap();
        assert_eq!(o[1].time_s, 0.5);
        assert_eq!(o[1].q[0], 0.1);
        assert_eq!(o[1].qd.unwrap()[0], 0.2);
        let no_qd = r#"{"t": [1], "q": [[0,0,0,0,0,0]]}"#;
        assert_eq!(parse_trajectory_json(no_qd).unwrap()[0].qd, None);
        let short = r#"{"t": [1], "q": [[0,0,0,0,0]]}"#;
        let e = parse_trajectory_json(short).unwrap_err();
        assert!(e.to_string().contains("q[0] has 5 values"), "{e}");
        let uneven = r#"{"t": [1, 2], "q": [[0,0,0,0,0,0]]}"#;
        assert!(parse_trajectory_json(uneven)
            .unwrap_err()
            .to_string()
            .contains("q has 1 samples but t has 2"));
        assert!(parse_trajectory_json("3").is_err());
        let e = parse_trajectory_json("[{\"time_s\": 1}]").unwrap_err();
        assert!(e.to_string().contains("missing field `q`"), "{e}");
    }
}
