//! `trapveltraj`: trapezoidal velocity profiles through waypoints, the toolbox's
//! parameter-first form and armlab's limits-first form.

use super::error::{check_finite_matrix, check_positive, TrajError, MAX_SAMPLES};
use super::Trajectory;
use crate::error::Result;
use crate::Model;
use nalgebra::DMatrix;

/// One trapezoid parameter as the toolbox takes it: one value for everything, one per row
/// (dimension), or one per row and segment.
#[derive(Debug, Clone, PartialEq)]
pub enum TrapParam {
    /// A scalar: every row, every segment.
    Scalar(f64),
    /// An `n`-element vector: one value per row, every segment.
    PerRow(Vec<f64>),
    /// An `n x (p-1)` matrix: one value per row and segment.
    PerSegment(DMatrix<f64>),
}

impl TrapParam {
    fn check(&self, what: &'static str, n: usize, segments: usize) -> Result<(), TrajError> {
        match self {
            TrapParam::Scalar(v) => check_positive(what, &[*v]),
            TrapParam::PerRow(v) => {
                if v.len() != n {
                    return Err(TrajError::SizeMismatch {
                        what,
                        expected: format!("1 or {n} values (one per row)"),
                        got: format!("{} values", v.len()),
                    });
                }
                check_positive(what, v)
            }
            TrapParam::PerSegment(m) => {
                if m.shape() != (n, segments) {
                    return Err(TrajError::SizeMismatch {
                        what,
                        expected: format!("{n} x {segments} (rows x segments)"),
                        got: format!("{} x {}", m.nrows(), m.ncols()),
                    });
                }
                check_finite_matrix(what, m, "segment")?;
                for c in 0..m.ncols() {
                    for r in 0..m.nrows() {
                        if m[(r, c)] <= 0.0 {
                            return Err(TrajError::NonPositive {
                                what,
                                at: format!("row {}, segment {}", r + 1, c + 1),
                                value: m[(r, c)],
                            });
                        }
                    }
                }
                Ok(())
            }
        }
    }

    fn at(&self, row: usize, segment: usize) -> f64 {
        match self {
            TrapParam::Scalar(v) => *v,
            TrapParam::PerRow(v) => v[row],
            TrapParam::PerSegment(m) => m[(row, segment)],
        }
    }
}

/// The toolbox's name-value arguments of [`trapveltraj`]; give at most two.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrapvelOptions {
    /// `PeakVelocity`: the speed of the constant-velocity phase (> 0).
    pub peak_velocity: Option<TrapParam>,
    /// `Acceleration`: the magnitude of the acceleration and deceleration (> 0).
    pub acceleration: Option<TrapParam>,
    /// `EndTime`: the duration of each segment (> 0).
    pub end_time: Option<TrapParam>,
    /// `AccelTime`: the duration of the acceleration phase (> 0, at most half the segment).
    pub accel_time: Option<TrapParam>,
}

/// One phase of one row's motion: from `start` to `end`, `q(t) = q0 + v0 (t - start) +
/// a (t - start)^2 / 2`.
#[derive(Debug, Clone, Copy)]
struct Phase {
    start: f64,
    end: f64,
    q0: f64,
    v0: f64,
    a: f64,
}

/// Appends the phases of a rest-to-rest trapezoid from `qa` to `qb` starting at `t0` with peak
/// speed `v`, acceleration time `ta` and duration `t` (with `|qb - qa| = v (t - ta)`); returns
/// the end time. Zero-length phases are left out.
fn push_trapezoid(out: &mut Vec<Phase>, t0: f64, qa: f64, qb: f64, v: f64, ta: f64, t: f64) -> f64 {
    let s = (qb - qa).signum();
    let a = if ta > 0.0 { v / ta } else { 0.0 };
    let half = 0.5 * v * ta;
    let (t1, t2, t3) = (t0 + ta, t0 + t - ta, t0 + t);
    if t1 > t0 {
        out.push(Phase {
            start: t0,
            end: t1,
            q0: qa,
            v0: 0.0,
            a: s * a,
        });
    }
    if t2 > t1 {
        out.push(Phase {
            start: t1,
            end: t2,
            q0: qa + s * half,
            v0: s * v,
            a: 0.0,
        });
    }
    if t3 > t2 {
        out.push(Phase {
            start: t2,
            end: t3,
            q0: qb - s * half,
            v0: s * v,
            a: -s * a,
        });
    }
    t3
}

/// Builds the piecewise quadratic over the union of every row's phase boundaries, rows that
/// finish early held at their last waypoint, and samples it at `num_samples` evenly spaced
/// times from 0 to the end of the slowest row.
fn assemble(rows: &[Vec<Phase>], wpts: &DMatrix<f64>, num_samples: usize) -> Result<Trajectory> {
    let n = rows.len();
    let end = rows
        .iter()
        .filter_map(|r| r.last().map(|p| p.end))
        .fold(0.0, f64::max);
    // A trajectory that never moves still spans [0, 1] so that the pp has a piece.
    let end = if end > 0.0 { end } else { 1.0 };
    let mut breaks: Vec<f64> = rows.iter().flatten().map(|p| p.start).collect();
    breaks.push(0.0);
    breaks.push(end);
    breaks.sort_by(f64::total_cmp);
    let tol = 1e-12 * end;
    let mut merged: Vec<f64> = Vec::with_capacity(breaks.len());
    for b in breaks {
        if b > end - tol {
            continue;
        }
        if merged.last().is_none_or(|&l| b - l > tol) {
            merged.push(b);
        }
    }
    merged.push(end);
    let pieces = merged.len() - 1;
    let mut coefs = vec![0.0; pieces * n * 3];
    for k in 0..pieces {
        let (b, mid) = (merged[k], 0.5 * (merged[k] + merged[k + 1]));
        for (i, row) in rows.iter().enumerate() {
            let at = (k * n + i) * 3;
            match row.iter().find(|p| mid < p.end) {
                Some(p) => {
                    let d = b - p.start;
                    coefs[at] = 0.5 * p.a;
                    coefs[at + 1] = p.v0 + p.a * d;
                    coefs[at + 2] = p.q0 + p.v0 * d + 0.5 * p.a * d * d;
                }
                None => coefs[at + 2] = wpts[(i, wpts.ncols() - 1)],
            }
        }
    }
    let pp = super::error::computed_pp(merged, n, 3, coefs)?;
    let t: Vec<f64> = (0..num_samples)
        .map(|k| end * k as f64 / (num_samples - 1) as f64)
        .collect();
    let mut tr = Trajectory::sample(pp, &t);
    // The last sample is the last waypoint exactly (the toolbox's output ends there too).
    let m = t.len() - 1;
    for i in 0..n {
        tr.q[(i, m)] = wpts[(i, wpts.ncols() - 1)];
    }
    super::error::finite(tr)
}

fn check_wpts(wpts: &DMatrix<f64>, num_samples: usize) -> Result<(), TrajError> {
    if wpts.nrows() == 0 || wpts.ncols() == 0 {
        return Err(TrajError::Empty {
            what: "wayPoints",
            need: 2,
        });
    }
    if wpts.ncols() < 2 {
        return Err(TrajError::TooFew {
            what: "wayPoints (columns)",
            got: wpts.ncols(),
            need: 2,
        });
    }
    check_finite_matrix("wayPoints", wpts, "waypoint")?;
    if num_samples < 2 {
        return Err(TrajError::TooFew {
            what: "numSamples",
            got: num_samples,
            need: 2,
        });
    }
    if num_samples > MAX_SAMPLES {
        return Err(TrajError::TooManySamples {
            what: "numSamples",
            got: num_samples,
            max: MAX_SAMPLES,
        });
    }
    Ok(())
}

/// `trapveltraj(wayPoints, numSamples, PeakVelocity=, Acceleration=, EndTime=, AccelTime=)`:
/// each row of `wpts` (`n x p`, one column per waypoint, `p >= 2`) moves from waypoint to
/// waypoint with a rest-to-rest trapezoidal velocity profile; `num_samples` (2 to
/// [`MAX_SAMPLES`]) evenly spaced samples from 0 to the end are returned with the piecewise
/// quadratic `pp` (order 3).
///
/// On a segment of distance `d = |q_{j+1} - q_j|` a trapezoid has peak speed `V`,
/// acceleration `A`, acceleration time `Ta = V / A` (equal to the deceleration time) and
/// duration `T`, tied by `d = V (T - Ta)` and `Ta <= T / 2` (`Ta = T / 2` is a triangle). Any
/// two of the four define it, as in the toolbox:
///
/// | given | the other two |
/// |---|---|
/// | `V`, `A` | `Ta = V/A`, `T = d/V + V/A` (needs `V^2/A <= d`) |
/// | `V`, `T` | `Ta = T - d/V` (needs `d/T <= V <= 2d/T`) |
/// | `V`, `Ta` | `T = d/V + Ta` (needs `V Ta <= d`) |
/// | `A`, `T` | `Ta = (T - sqrt(T^2 - 4d/A)) / 2` (needs `A >= 4d/T^2`) |
/// | `A`, `Ta` | `V = A Ta`, `T = d/V + Ta` (needs `A Ta^2 <= d`) |
/// | `T`, `Ta` | `V = d / (T - Ta)` (needs `Ta <= T/2`) |
///
/// With fewer than two, the missing ones follow from the toolbox's default shape, each
/// segment 1 s long with a third of it accelerating (`T = 1`, `Ta = T/3`, so
/// `V = 1.5 d / T`): `EndTime` alone takes `Ta = T/3`, `AccelTime` alone `T = 3 Ta`,
/// `PeakVelocity` alone `T = 1.5 d / V`, `Acceleration` alone `Ta = sqrt(d / (2A))`. A
/// segment over which a row does not move lasts its `EndTime` (1 s by default, `3 Ta` with
/// `AccelTime` alone) and zero when the duration follows from `V` or `A`.
///
/// As in the toolbox each row is timed on its own: unless every row's segments last the same
/// (`EndTime` given, or the defaults), rows reach their waypoints at different times, and a
/// row that finishes early holds its last waypoint until the slowest row ends. The `pp`'s
/// breaks are the union of every row's phase boundaries. Each parameter is a
/// [`TrapParam`]; all must be positive; more than two, or two that no trapezoid satisfies on
/// some segment, are an error naming the segment and row. For joints synchronised on every
/// segment under velocity and acceleration limits, see [`trapveltraj_limits`].
///
/// ```
/// use armlab::traj::{trapveltraj, TrapvelOptions};
/// use nalgebra::DMatrix;
/// let wpts = DMatrix::from_row_slice(1, 2, &[0.0, 3.0]);
/// let tr = trapveltraj(&wpts, 3, &TrapvelOptions::default()).unwrap();
/// // Default: 1 s, a third accelerating, peak speed 1.5 d = 4.5 at the middle sample.
/// assert_eq!(tr.t, vec![0.0, 0.5, 1.0]);
/// assert!((tr.qd[(0, 1)] - 4.5).abs() < 1e-12);
/// ```
pub fn trapveltraj(
    wpts: &DMatrix<f64>,
    num_samples: usize,
    opts: &TrapvelOptions,
) -> Result<Trajectory> {
    check_wpts(wpts, num_samples)?;
    let (n, p) = wpts.shape();
    let segs = p - 1;
    let given = [
        ("PeakVelocity", &opts.peak_velocity),
        ("Acceleration", &opts.acceleration),
        ("EndTime", &opts.end_time),
        ("AccelTime", &opts.accel_time),
    ];
    let count = given.iter().filter(|(_, g)| g.is_some()).count();
    if count > 2 {
        return Err(TrajError::TooManyTrapezoidParameters(count).into());
    }
    for (what, g) in given {
        if let Some(g) = g {
            g.check(what, n, segs)?;
        }
    }
    let get = |g: &Option<TrapParam>, i: usize, j: usize| g.as_ref().map(|g| g.at(i, j));
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        let mut phases = Vec::new();
        let mut t0 = 0.0;
        for j in 0..segs {
            let (qa, qb) = (wpts[(i, j)], wpts[(i, j + 1)]);
            let d = (qb - qa).abs();
            let v = get(&opts.peak_velocity, i, j);
            let a = get(&opts.acceleration, i, j);
            let tt = get(&opts.end_time, i, j);
            let ta = get(&opts.accel_time, i, j);
            let infeasible = |reason: String| TrajError::Infeasible {
                segment: j + 1,
                row: i + 1,
                reason,
            };
            if d == 0.0 {
                let hold = match (v, a, tt, ta) {
                    (_, _, Some(t), _) => t,
                    (None, None, None, None) => 1.0,
                    (None, None, None, Some(ta)) => 3.0 * ta,
                    _ => 0.0,
                };
                if hold > 0.0 {
                    phases.push(Phase {
                        start: t0,
                        end: t0 + hold,
                        q0: qa,
                        v0: 0.0,
                        a: 0.0,
                    });
                    t0 += hold;
                }
                continue;
            }
            // (V, Ta, T) of this segment.
            let (vv, ta, t) = match (v, a, tt, ta) {
                (None, None, None, None) => (1.5 * d, 1.0 / 3.0, 1.0),
                (None, None, Some(t), None) => (1.5 * d / t, t / 3.0, t),
                (None, None, None, Some(ta)) => (d / (2.0 * ta), ta, 3.0 * ta),
                (Some(v), None, None, None) => (v, 0.5 * d / v, 1.5 * d / v),
                (None, Some(a), None, None) => {
                    let ta = (d / (2.0 * a)).sqrt();
                    (a * ta, ta, 3.0 * ta)
                }
                (Some(v), Some(a), None, None) => {
                    if v * v / a > d {
                        return Err(infeasible(format!(
                            "PeakVelocity {v} needs {} to reach and leave at Acceleration {a}, more than the distance {d}",
                            v * v / a
                        ))
                        .into());
                    }
                    (v, v / a, d / v + v / a)
                }
                (Some(v), None, Some(t), None) => {
                    if v * t < d || v * t > 2.0 * d {
                        return Err(infeasible(format!(
                            "PeakVelocity {v} over EndTime {t} must lie in [d/T, 2d/T] = [{}, {}] for the distance {d}",
                            d / t,
                            2.0 * d / t
                        ))
                        .into());
                    }
                    (v, t - d / v, t)
                }
                (Some(v), None, None, Some(ta)) => {
                    if v * ta > d {
                        return Err(infeasible(format!(
                            "PeakVelocity {v} with AccelTime {ta} covers {} while accelerating and braking, more than the distance {d}",
                            v * ta
                        ))
                        .into());
                    }
                    (v, ta, d / v + ta)
                }
                (None, Some(a), Some(t), None) => {
                    let disc = t * t - 4.0 * d / a;
                    if disc < 0.0 {
                        return Err(infeasible(format!(
                            "Acceleration {a} cannot cover the distance {d} in EndTime {t} (needs at least 4d/T^2 = {})",
                            4.0 * d / (t * t)
                        ))
                        .into());
                    }
                    let ta = 0.5 * (t - disc.sqrt());
                    (d / (t - ta), ta, t)
                }
                (None, Some(a), None, Some(ta)) => {
                    if a * ta * ta > d {
                        return Err(infeasible(format!(
                            "Acceleration {a} for AccelTime {ta} covers {} while accelerating and braking, more than the distance {d}",
                            a * ta * ta
                        ))
                        .into());
                    }
                    let v = a * ta;
                    (v, ta, d / v + ta)
                }
                (None, None, Some(t), Some(ta)) => {
                    if ta > 0.5 * t {
                        return Err(infeasible(format!(
                            "AccelTime {ta} is more than half of EndTime {t}"
                        ))
                        .into());
                    }
                    (d / (t - ta), ta, t)
                }
                _ => unreachable!("at most two parameters, checked above"),
            };
            t0 = push_trapezoid(&mut phases, t0, qa, qb, vv, ta, t);
        }
        rows.push(phases);
    }
    assemble(&rows, wpts, num_samples)
}

/// Per-joint limits of [`trapveltraj_limits`]: speed and acceleration magnitudes, one per row.
#[derive(Debug, Clone, PartialEq)]
pub struct TrapLimits {
    /// Maximum speed of each row (> 0; rad/s or m/s for joints).
    pub max_velocity: Vec<f64>,
    /// Maximum acceleration magnitude of each row (> 0).
    pub max_acceleration: Vec<f64>,
}

impl TrapLimits {
    /// Limits for `model`'s moving joints: `max_velocity` where given (one per configuration
    /// entry), otherwise the model's joint speeds (`Model::max_velocities`, the Mover6's
    /// driver speeds); `max_acceleration` (the model has none) one per entry. A joint with
    /// neither is an error naming it.
    pub fn from_model(
        model: &Model,
        max_velocity: Option<Vec<f64>>,
        max_acceleration: Vec<f64>,
    ) -> Result<TrapLimits> {
        let names = model.config_joint_names();
        let max_velocity = match max_velocity {
            Some(v) => v,
            None => model
                .max_velocities()
                .iter()
                .zip(&names)
                .map(|(v, name)| {
                    v.ok_or_else(|| crate::Error::NoSpeedLimit {
                        joint: name.to_string(),
                    })
                })
                .collect::<Result<Vec<f64>>>()?,
        };
        Ok(TrapLimits {
            max_velocity,
            max_acceleration,
        })
    }
}

/// armlab's limits-first `trapveltraj`: the fastest motion through the waypoints, stopping at
/// each, with every row (joint) within its speed and acceleration limits and all rows
/// synchronised: on each segment they start, stop accelerating, start braking and arrive
/// together, so the motion follows the straight line between waypoints in joint space.
///
/// On segment `j` with `D_i = q_{i,j+1} - q_{i,j}`, the path parameter `s` (0 to 1) gets the
/// limits `Vs = min_i vmax_i / |D_i|` and `As = min_i amax_i / |D_i|` over the moving rows, and
/// the time-optimal rest-to-rest profile under them: a trapezoid with `Ta = Vs/As`,
/// `T = 1/Vs + Vs/As` when `Vs^2/As <= 1`, otherwise a triangle with `Ta = sqrt(1/As)`,
/// `T = 2 Ta`. Row `i` then has peak speed `|D_i| As Ta <= vmax_i` and acceleration
/// `|D_i| As <= amax_i`, with equality for the limiting rows. A segment where no row moves
/// takes no time. `limits` needs one positive finite entry per row; `num_samples` as
/// [`trapveltraj`].
///
/// ```
/// use armlab::traj::{trapveltraj_limits, TrapLimits};
/// use nalgebra::DMatrix;
/// let wpts = DMatrix::from_row_slice(2, 2, &[0.0, 2.0, 0.0, 1.0]);
/// let lim = TrapLimits { max_velocity: vec![1.0, 1.0], max_acceleration: vec![1.0, 1.0] };
/// let tr = trapveltraj_limits(&wpts, 101, &lim).unwrap();
/// // Row 1 limits: 1 s accelerating to 1, 1 s cruising, 1 s braking; row 2 at half the rate.
/// assert!((tr.t[100] - 3.0).abs() < 1e-12);
/// assert!((tr.qd[(1, 50)] - 0.5).abs() < 1e-12);
/// ```
pub fn trapveltraj_limits(
    wpts: &DMatrix<f64>,
    num_samples: usize,
    limits: &TrapLimits,
) -> Result<Trajectory> {
    check_wpts(wpts, num_samples)?;
    let (n, p) = wpts.shape();
    for (what, v) in [
        ("max_velocity", &limits.max_velocity),
        ("max_acceleration", &limits.max_acceleration),
    ] {
        if v.len() != n {
            return Err(TrajError::SizeMismatch {
                what,
                expected: format!("{n} values (one per row of wayPoints)"),
                got: format!("{} values", v.len()),
            }
            .into());
        }
        check_positive(what, v)?;
    }
    let mut rows: Vec<Vec<Phase>> = vec![Vec::new(); n];
    let mut t0 = 0.0;
    for j in 0..p - 1 {
        let (mut vs, mut as_) = (f64::INFINITY, f64::INFINITY);
        for i in 0..n {
            let d = (wpts[(i, j + 1)] - wpts[(i, j)]).abs();
            if d > 0.0 {
                vs = vs.min(limits.max_velocity[i] / d);
                as_ = as_.min(limits.max_acceleration[i] / d);
            }
        }
        if vs == f64::INFINITY {
            continue; // no row moves
        }
        let (vs, ta, t) = if vs * vs / as_ <= 1.0 {
            (vs, vs / as_, 1.0 / vs + vs / as_)
        } else {
            let ta = (1.0 / as_).sqrt();
            (as_ * ta, ta, 2.0 * ta)
        };
        let mut end = t0 + t;
        for (i, row) in rows.iter_mut().enumerate() {
            let (qa, qb) = (wpts[(i, j)], wpts[(i, j + 1)]);
            let d = (qb - qa).abs();
            if d == 0.0 {
                row.push(Phase {
                    start: t0,
                    end: t0 + t,
                    q0: qa,
                    v0: 0.0,
                    a: 0.0,
                });
            } else {
                end = push_trapezoid(row, t0, qa, qb, d * vs, ta, t);
            }
        }
        t0 = end;
    }
    assemble(&rows, wpts, num_samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_row(q: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(1, q.len(), q)
    }

    /// The closed form of a rest-to-rest trapezoid from `q0` by `d` (signed) with `V`, `Ta`,
    /// `T`, written out independently of the generator: (q, qd, qdd) at `t`.
    fn closed_form(q0: f64, d: f64, v: f64, ta: f64, t_end: f64, t: f64) -> [f64; 3] {
        let s = d.signum();
        let a = v / ta;
        if t <= ta {
            [q0 + s * 0.5 * a * t * t, s * a * t, s * a]
        } else if t <= t_end - ta {
            [q0 + s * (0.5 * a * ta * ta + v * (t - ta)), s * v, 0.0]
        } else {
            let r = t_end - t;
            [q0 + d - s * 0.5 * a * r * r, s * a * r, -s * a]
        }
    }

    fn check_closed_form(tr: &Trajectory, q0: f64, d: f64, v: f64, ta: f64, t_end: f64) {
        assert!((tr.t[tr.t.len() - 1] - t_end).abs() < 1e-12 * t_end);
        for (c, &t) in tr.t.iter().enumerate() {
            let [q, qd, qdd] = closed_form(q0, d, v, ta, t_end, t);
            assert!((tr.q[(0, c)] - q).abs() < 1e-12, "q at {t}");
            assert!((tr.qd[(0, c)] - qd).abs() < 1e-12, "qd at {t}");
            // At a phase boundary the generator takes the right-hand piece (ppval's rule), the
            // closed form the left-hand one: compare accelerations away from the boundaries.
            let near = [ta, t_end - ta].iter().any(|b| (t - b).abs() < 1e-9);
            if !near && t < t_end {
                assert!((tr.qdd[(0, c)] - qdd).abs() < 1e-12, "qdd at {t}");
            }
        }
    }

    #[test]
    fn every_pair_of_parameters_gives_the_closed_form() {
        // d = 2 (downwards), V = 1.6, A = 3.2: Ta = 0.5, T = 2/1.6 + 0.5 = 1.75.
        let (q0, d, v, a, ta, t) = (1.0, -2.0, 1.6, 3.2, 0.5, 1.75);
        let w = one_row(&[q0, q0 + d]);
        let s = TrapParam::Scalar;
        let cases = [
            TrapvelOptions {
                peak_velocity: Some(s(v)),
                acceleration: Some(s(a)),
                ..Default::default()
            },
            TrapvelOptions {
                peak_velocity: Some(s(v)),
                end_time: Some(s(t)),
                ..Default::default()
            },
            TrapvelOptions {
                peak_velocity: Some(s(v)),
                accel_time: Some(s(ta)),
                ..Default::default()
            },
            TrapvelOptions {
                acceleration: Some(s(a)),
                end_time: Some(s(t)),
                ..Default::default()
            },
            TrapvelOptions {
                acceleration: Some(s(a)),
                accel_time: Some(s(ta)),
                ..Default::default()
            },
            TrapvelOptions {
                end_time: Some(s(t)),
                accel_time: Some(s(ta)),
                ..Default::default()
            },
        ];
        for o in &cases {
            let tr = trapveltraj(&w, 36, o).unwrap();
            check_closed_form(&tr, q0, d, v, ta, t);
        }
    }

    #[test]
    fn defaults_are_one_second_a_third_accelerating() {
        let tr = trapveltraj(&one_row(&[0.0, 3.0]), 31, &TrapvelOptions::default()).unwrap();
        check_closed_form(&tr, 0.0, 3.0, 4.5, 1.0 / 3.0, 1.0);
        let o = TrapvelOptions {
            peak_velocity: Some(TrapParam::Scalar(2.0)),
            ..Default::default()
        };
        let tr = trapveltraj(&one_row(&[0.0, 3.0]), 31, &o).unwrap();
        check_closed_form(&tr, 0.0, 3.0, 2.0, 0.75, 2.25);
    }

    #[test]
    fn rows_are_timed_on_their_own_and_hold_at_the_end() {
        // Row 1: d = 4, V = 2, A = 2: T = 3. Row 2: d = 1, V = 1, A = 2: T = 1.5.
        let w = DMatrix::from_row_slice(2, 2, &[0.0, 4.0, 0.0, 1.0]);
        let o = TrapvelOptions {
            peak_velocity: Some(TrapParam::PerRow(vec![2.0, 1.0])),
            acceleration: Some(TrapParam::Scalar(2.0)),
            ..Default::default()
        };
        let tr = trapveltraj(&w, 7, &o).unwrap();
        assert_eq!(tr.t.len(), 7);
        assert!((tr.t[6] - 3.0).abs() < 1e-15);
        // t = 2: row 2 has arrived and holds; row 1 is braking 1 s before its end: 4 - 1.
        assert!((tr.q[(1, 4)] - 1.0).abs() < 1e-15);
        assert_eq!(tr.qd[(1, 4)], 0.0);
        assert!((tr.q[(0, 4)] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn several_segments_join_at_rest() {
        let w = one_row(&[0.0, 1.0, 1.0, -2.0]);
        let tr = trapveltraj(&w, 61, &TrapvelOptions::default()).unwrap();
        // Three 1-s segments (the still one included): waypoints at t = 0, 1, 2, 3.
        for (k, &q) in [0.0, 1.0, 1.0, -2.0].iter().enumerate() {
            let c = 20 * k;
            assert!((tr.q[(0, c)] - q).abs() < 1e-12);
            assert!(tr.qd[(0, c)].abs() < 1e-12);
        }
    }

    #[test]
    fn limits_first_is_synchronised_and_within_limits() {
        let w = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, -1.0, 0.0, -0.2, 0.5, 2.0, 2.0, 2.3]);
        let lim = TrapLimits {
            max_velocity: vec![0.5, 0.3, 2.0],
            max_acceleration: vec![1.0, 0.2, 5.0],
        };
        let tr = trapveltraj_limits(&w, 2001, &lim).unwrap();
        let m = tr.t.len();
        for c in 0..m {
            for i in 0..3 {
                assert!(tr.qd[(i, c)].abs() <= lim.max_velocity[i] * (1.0 + 1e-12));
                assert!(tr.qdd[(i, c)].abs() <= lim.max_acceleration[i] * (1.0 + 1e-12));
            }
            // Straight lines in joint space: on segment 1 the rows' progress fractions agree.
            let s0 = tr.q[(0, c)] / 1.0;
            if (0.0..=1.0).contains(&s0) && tr.pp.piece_at(tr.t[c]) < 3 {
                assert!((tr.q[(1, c)] - (-0.2 * s0)).abs() < 1e-12);
            }
        }
        for i in 0..3 {
            assert!((tr.q[(i, m - 1)] - w[(i, 2)]).abs() < 1e-12);
        }
        // Segment 1 by hand: Vs = min(0.5/1, 0.3/0.2) = 0.5, As = min(1/1, 0.2/0.2) = 1;
        // Vs^2/As = 0.25 <= 1: trapezoid T = 1/0.5 + 0.5 = 2.5. Segment 2: D = (-2, 0.7, 0.3),
        // Vs = min(0.25, 0.4286, 6.67) = 0.25, As = min(0.5, 0.2857, 16.7) = 0.2857;
        // T = 4 + 0.25/0.2857 = 4.875. Total 7.375.
        assert!((tr.t[m - 1] - (2.5 + 4.0 + 0.25 / (0.2 / 0.7))).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_one_line_errors() {
        let w = one_row(&[0.0, 1.0]);
        let s = TrapParam::Scalar;
        let o = TrapvelOptions {
            peak_velocity: Some(s(3.0)),
            acceleration: Some(s(1.0)),
            ..Default::default()
        };
        let e = trapveltraj(&w, 10, &o).unwrap_err().to_string();
        assert!(
            e.starts_with("segment 1, row 1: PeakVelocity 3 needs 9"),
            "{e}"
        );
        let o = TrapvelOptions {
            peak_velocity: Some(s(1.0)),
            acceleration: Some(s(1.0)),
            end_time: Some(s(1.0)),
            ..Default::default()
        };
        assert!(trapveltraj(&w, 10, &o)
            .unwrap_err()
            .to_string()
            .contains("3 of PeakVelocity"));
        let o = TrapvelOptions {
            end_time: Some(s(-1.0)),
            ..Default::default()
        };
        assert_eq!(
            trapveltraj(&w, 10, &o).unwrap_err().to_string(),
            "EndTime: entry index 1 is -1, but it must be positive"
        );
        let o = TrapvelOptions {
            end_time: Some(TrapParam::PerRow(vec![1.0, 2.0])),
            ..Default::default()
        };
        assert!(trapveltraj(&w, 10, &o).is_err());
        assert!(trapveltraj(&w, 1, &TrapvelOptions::default()).is_err());
        assert_eq!(
            trapveltraj(&w, MAX_SAMPLES + 1, &TrapvelOptions::default())
                .unwrap_err()
                .to_string(),
            "numSamples: 1000001 samples asked for, at most 1000000 are allowed"
        );
        let lim = TrapLimits {
            max_velocity: vec![0.0],
            max_acceleration: vec![1.0],
        };
        assert_eq!(
            trapveltraj_limits(&w, 10, &lim).unwrap_err().to_string(),
            "max_velocity: entry index 1 is 0, but it must be positive"
        );
    }

    #[test]
    fn model_limits_fill_in_the_speeds() {
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let lim = TrapLimits::from_model(&model, None, vec![1.0; 6]).unwrap();
        assert!((lim.max_velocity[5] - 100f64.to_radians()).abs() < 1e-12);
        let task1 = crate::robots::lab_task1().unwrap().compile().unwrap();
        let e = TrapLimits::from_model(&task1, None, vec![1.0; 4]).unwrap_err();
        assert!(e.to_string().contains("has no speed limit"), "{e}");
    }
}
