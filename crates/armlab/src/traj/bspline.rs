//! `bsplinepolytraj`: a clamped uniform cubic B-spline from control points.

use super::error::{check_finite_matrix, check_increasing, check_samples, TrajError};
use super::Trajectory;
use crate::error::Result;
use nalgebra::DMatrix;

/// The B-spline's degree (cubic, as the toolbox's).
const DEGREE: usize = 3;

/// `bsplinepolytraj(controlPoints, tInterval, tSamples)`: the cubic B-spline trajectory whose
/// control polygon is `ctrl_pts` (`n x p`, one column per control point, `p >= 4`), running
/// over `t_interval = [t0, tf]` (`t0 < tf`), evaluated at `t_samples`.
///
/// The knot vector is clamped and uniform: `t0` and `tf` each four times, and the `p - 4`
/// interior knots `t0 + (tf - t0) k / (p - 3)`, `k = 1..p-4`. So
///
/// ```text
/// q(t) = sum_{k=1}^{p} N_{k,3}(t) P_k
/// ```
///
/// with the Cox-de Boor cubic basis `N_{k,3}`: the curve starts at the first control point and
/// ends at the last, is tangent to the polygon's first and last legs there
/// (`q'(t0) = 3 (P_2 - P_1) / (knot_5 - knot_2)`), stays in the polygon's convex hull, and
/// is twice continuously differentiable. The returned `pp` has the `p - 2` distinct knots as
/// breaks and order 4; samples outside `[t0, tf]` extrapolate the end pieces (`ppval`).
///
/// ```
/// use armlab::traj::bsplinepolytraj;
/// use nalgebra::DMatrix;
/// // Four control points give one Bezier cubic: the middle is (P1 + 3 P2 + 3 P3 + P4) / 8.
/// let ctrl = DMatrix::from_row_slice(1, 4, &[0.0, 1.0, 3.0, 8.0]);
/// let tr = bsplinepolytraj(&ctrl, [0.0, 2.0], &[1.0]).unwrap();
/// assert!((tr.q[(0, 0)] - 20.0 / 8.0).abs() < 1e-14);
/// ```
pub fn bsplinepolytraj(
    ctrl_pts: &DMatrix<f64>,
    t_interval: [f64; 2],
    t_samples: &[f64],
) -> Result<Trajectory> {
    let (n, p) = ctrl_pts.shape();
    if n == 0 || p == 0 {
        return Err(TrajError::Empty {
            what: "controlPoints",
            need: DEGREE + 1,
        }
        .into());
    }
    if p < DEGREE + 1 {
        return Err(TrajError::TooFew {
            what: "controlPoints (columns)",
            got: p,
            need: DEGREE + 1,
        }
        .into());
    }
    check_finite_matrix("controlPoints", ctrl_pts, "control point")?;
    check_increasing("tInterval", &t_interval)?;
    check_samples("tSamples", t_samples)?;

    let [t0, tf] = t_interval;
    let spans = p - DEGREE;
    let mut knots = vec![t0; DEGREE + 1];
    for k in 1..spans {
        knots.push(t0 + (tf - t0) * k as f64 / spans as f64);
    }
    knots.extend(std::iter::repeat_n(tf, DEGREE + 1));
    let mut breaks: Vec<f64> = knots[DEGREE..=DEGREE + spans].to_vec();
    // Rounding can never make interior knots collide with the ends for t0 < tf finite, but keep
    // the last break exactly tf.
    breaks[spans] = tf;

    // The control points of the derivatives: Q_i = d (P_{i+1} - P_i) / (u_{i+d+1} - u_{i+1}),
    // on the knot vector without its first and last knot, degree d - 1.
    let mut levels: Vec<DMatrix<f64>> = vec![ctrl_pts.clone()];
    for d in (1..=DEGREE).rev() {
        let shift = DEGREE - d;
        let prev = levels.last().expect("one level at least");
        let mut q = DMatrix::zeros(n, prev.ncols() - 1);
        for i in 0..prev.ncols() - 1 {
            let du = knots[shift + i + d + 1] - knots[shift + i + 1];
            for r in 0..n {
                q[(r, i)] = if du > 0.0 {
                    d as f64 * (prev[(r, i + 1)] - prev[(r, i)]) / du
                } else {
                    0.0
                };
            }
        }
        levels.push(q);
    }

    // On span s (knots[DEGREE + s] .. knots[DEGREE + s + 1]) the k-th derivative at the span's
    // start is the degree-(3-k) spline of level k evaluated there by de Boor; the Taylor
    // coefficients c_{3-k} = q^(k)(start) / k! give the local cubic exactly.
    let mut coefs = vec![0.0; spans * n * 4];
    for s in 0..spans {
        let x = breaks[s];
        for (k, level) in levels.iter().enumerate() {
            let d = DEGREE - k;
            let fact = [1.0, 1.0, 2.0, 6.0][k];
            for r in 0..n {
                let v = de_boor(&knots[k..knots.len() - k], level, r, d, s, x);
                coefs[(s * n + r) * 4 + (3 - k)] = v / fact;
            }
        }
    }
    let pp = super::error::computed_pp(breaks, n, 4, coefs)?;
    super::error::finite(Trajectory::sample(pp, t_samples))
}

/// de Boor's algorithm: row `r` of the degree-`d` spline with knots `u` and control points
/// `ctrl` at `x` in span `s` (`u[d + s] <= x < u[d + s + 1]`).
fn de_boor(u: &[f64], ctrl: &DMatrix<f64>, r: usize, d: usize, s: usize, x: f64) -> f64 {
    let mut c = [0.0; DEGREE + 1];
    for (j, cj) in c.iter_mut().enumerate().take(d + 1) {
        *cj = ctrl[(r, s + j)];
    }
    let span = d + s;
    for lvl in 1..=d {
        for j in (lvl..=d).rev() {
            let i = span - d + j;
            let den = u[i + d + 1 - lvl] - u[i];
            let a = if den > 0.0 { (x - u[i]) / den } else { 0.0 };
            c[j] = (1.0 - a) * c[j - 1] + a * c[j];
        }
    }
    c[d]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_points_are_a_bezier_curve() {
        // Bernstein form: B(s) = (1-s)^3 P1 + 3 s (1-s)^2 P2 + 3 s^2 (1-s) P3 + s^3 P4.
        let p = [0.5, -1.0, 2.0, 4.0];
        let ctrl = DMatrix::from_row_slice(1, 4, &p);
        let ts: Vec<f64> = (0..=10).map(|k| 1.0 + 0.3 * k as f64).collect();
        let tr = bsplinepolytraj(&ctrl, [1.0, 4.0], &ts).unwrap();
        for (c, &t) in ts.iter().enumerate() {
            let s = (t - 1.0) / 3.0;
            let b = (1.0 - s).powi(3) * p[0]
                + 3.0 * s * (1.0 - s).powi(2) * p[1]
                + 3.0 * s * s * (1.0 - s) * p[2]
                + s.powi(3) * p[3];
            // dB/ds = 3 [(1-s)^2 (P2-P1) + 2 s (1-s) (P3-P2) + s^2 (P4-P3)], ds/dt = 1/3.
            let db = 3.0
                * ((1.0 - s).powi(2) * (p[1] - p[0])
                    + 2.0 * s * (1.0 - s) * (p[2] - p[1])
                    + s * s * (p[3] - p[2]))
                / 3.0;
            assert!((tr.q[(0, c)] - b).abs() < 1e-13, "t = {t}");
            assert!((tr.qd[(0, c)] - db).abs() < 1e-13, "t = {t}");
        }
    }

    #[test]
    fn many_points_start_and_end_on_the_polygon_and_are_c2() {
        let ctrl = DMatrix::from_row_slice(
            2,
            7,
            &[
                0.0, 1.0, 3.0, 2.0, 5.0, 4.0, 6.0, 0.0, 2.0, -1.0, 1.0, 0.0, 3.0, 2.0,
            ],
        );
        let tr = bsplinepolytraj(&ctrl, [0.0, 4.0], &[0.0, 4.0]).unwrap();
        for r in 0..2 {
            assert!((tr.q[(r, 0)] - ctrl[(r, 0)]).abs() < 1e-14);
            assert!((tr.q[(r, 1)] - ctrl[(r, 6)]).abs() < 1e-13);
        }
        // Start tangent: 3 (P2 - P1) / (u5 - u2) = 3 (P2 - P1) / (4/4).
        assert!((tr.qd[(0, 0)] - 3.0).abs() < 1e-13);
        let pp = &tr.pp;
        assert_eq!(pp.pieces(), 4);
        for &b in &pp.breaks()[1..4] {
            for k in 0..3 {
                let l = pp.eval_derivative(b - 1e-10, k);
                let r = pp.eval_derivative(b, k);
                for i in 0..2 {
                    assert!((l[i] - r[i]).abs() < 1e-7, "derivative {k} jumps at {b}");
                }
            }
        }
    }

    #[test]
    fn bad_input() {
        let ctrl = DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 2.0]);
        let e = bsplinepolytraj(&ctrl, [0.0, 1.0], &[0.5]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "controlPoints (columns): 3 given but at least 4 are needed"
        );
        let ctrl = DMatrix::from_row_slice(1, 4, &[0.0, 1.0, 2.0, 3.0]);
        let e = bsplinepolytraj(&ctrl, [1.0, 1.0], &[0.5]).unwrap_err();
        assert!(e.to_string().starts_with("tInterval: time 2"));
        let e = bsplinepolytraj(&ctrl, [0.0, 1.0], &[f64::INFINITY]).unwrap_err();
        assert!(e.to_string().contains("inf"));
    }
}
