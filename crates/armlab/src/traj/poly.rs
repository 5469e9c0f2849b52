//! `cubicpolytraj` and `quinticpolytraj`: piecewise Hermite polynomials through waypoints, and
//! armlab's C2 cubic spline ([`cubic_spline_traj`]).

use super::error::{check_finite_matrix, check_increasing, check_samples, TrajError};
use super::{PiecewisePolynomial, Trajectory};
use crate::error::Result;
use nalgebra::DMatrix;

/// Options of [`cubicpolytraj`], the toolbox's name-value arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CubicOptions {
    /// `VelocityBoundaryCondition`: the velocity at every waypoint, `n x p` like the waypoints.
    /// `None` is the toolbox's default, `zeros(n, p)`: the trajectory stops at every waypoint.
    pub velocity_boundary_condition: Option<DMatrix<f64>>,
}

/// Options of [`quinticpolytraj`], the toolbox's name-value arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QuinticOptions {
    /// `VelocityBoundaryCondition`, `n x p`; `None` = `zeros(n, p)` (the toolbox's default).
    pub velocity_boundary_condition: Option<DMatrix<f64>>,
    /// `AccelerationBoundaryCondition`, `n x p`; `None` = `zeros(n, p)` (the toolbox's default).
    pub acceleration_boundary_condition: Option<DMatrix<f64>>,
}

/// The checks shared by the polynomial generators: `wpts` is `n x p` with `n >= 1`, `p >= 2`,
/// finite; `tpts` has `p` strictly increasing finite times; `t_samples` is non-empty, finite,
/// at most [`MAX_SAMPLES`](super::MAX_SAMPLES) long.
fn check_waypoints(wpts: &DMatrix<f64>, tpts: &[f64], t_samples: &[f64]) -> Result<(), TrajError> {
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
    if tpts.len() != wpts.ncols() {
        return Err(TrajError::SizeMismatch {
            what: "timePoints",
            expected: format!("{} times (one per waypoint)", wpts.ncols()),
            got: format!("{} times", tpts.len()),
        });
    }
    check_increasing("timePoints", tpts)?;
    check_samples("tSamples", t_samples)
}

/// A boundary-condition matrix: `None` is zeros; otherwise it must be `n x p` and finite.
fn boundary(
    what: &'static str,
    given: Option<&DMatrix<f64>>,
    wpts: &DMatrix<f64>,
) -> Result<DMatrix<f64>, TrajError> {
    match given {
        None => Ok(DMatrix::zeros(wpts.nrows(), wpts.ncols())),
        Some(m) => {
            if m.shape() != wpts.shape() {
                return Err(TrajError::SizeMismatch {
                    what,
                    expected: format!(
                        "{} x {} (rows x waypoints, like wayPoints)",
                        wpts.nrows(),
                        wpts.ncols()
                    ),
                    got: format!("{} x {}", m.nrows(), m.ncols()),
                });
            }
            check_finite_matrix(what, m, "waypoint")?;
            Ok(m.clone())
        }
    }
}

/// The cubic with `p(0) = q0, p'(0) = v0, p(h) = q1, p'(h) = v1`, highest power first:
/// `[(v0 + v1 - 2 D/h)/h^2, (3 D/h - 2 v0 - v1)/h, v0, q0]` with `D = q1 - q0`.
pub(crate) fn cubic_hermite(q0: f64, q1: f64, v0: f64, v1: f64, h: f64) -> [f64; 4] {
    let s = (q1 - q0) / h;
    [
        (v0 + v1 - 2.0 * s) / (h * h),
        (3.0 * s - 2.0 * v0 - v1) / h,
        v0,
        q0,
    ]
}

/// The quintic with position, velocity and acceleration `(q0, v0, a0)` at 0 and `(q1, v1, a1)`
/// at `h`, highest power first:
///
/// ```text
/// c5 = (12 D - 6 (v0 + v1) h + (a1 - a0) h^2) / (2 h^5)
/// c4 = (-30 D + (16 v0 + 14 v1) h + (3 a0 - 2 a1) h^2) / (2 h^4)
/// c3 = (20 D - (12 v0 + 8 v1) h - (3 a0 - a1) h^2) / (2 h^3)
/// c2 = a0 / 2,  c1 = v0,  c0 = q0,   D = q1 - q0
/// ```
pub(crate) fn quintic_hermite([q0, v0, a0]: [f64; 3], [q1, v1, a1]: [f64; 3], h: f64) -> [f64; 6] {
    let d = q1 - q0;
    let (h2, h3) = (h * h, h * h * h);
    [
        (12.0 * d - 6.0 * (v0 + v1) * h + (a1 - a0) * h2) / (2.0 * h3 * h2),
        (-30.0 * d + (16.0 * v0 + 14.0 * v1) * h + (3.0 * a0 - 2.0 * a1) * h2) / (2.0 * h3 * h),
        (20.0 * d - (12.0 * v0 + 8.0 * v1) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3),
        0.5 * a0,
        v0,
        q0,
    ]
}

/// Cubic Hermite pieces through `wpts` at `tpts` with velocities `vel` (all `n x p`).
fn cubic_pp(wpts: &DMatrix<f64>, tpts: &[f64], vel: &DMatrix<f64>) -> Result<PiecewisePolynomial> {
    let (n, p) = wpts.shape();
    let mut coefs = Vec::with_capacity((p - 1) * n * 4);
    for j in 0..p - 1 {
        let h = tpts[j + 1] - tpts[j];
        for i in 0..n {
            coefs.extend_from_slice(&cubic_hermite(
                wpts[(i, j)],
                wpts[(i, j + 1)],
                vel[(i, j)],
                vel[(i, j + 1)],
                h,
            ));
        }
    }
    super::error::computed_pp(tpts.to_vec(), n, 4, coefs)
}

/// `cubicpolytraj(wayPoints, timePoints, tSamples, VelocityBoundaryCondition=)`: a piecewise
/// cubic trajectory through the waypoints.
///
/// `wpts` is `n x p` (one column per waypoint, MATLAB's layout), `tpts` the `p` strictly
/// increasing times of the waypoints, `t_samples` the `m` times to evaluate at (any finite
/// times, at most [`MAX_SAMPLES`](super::MAX_SAMPLES); outside `[tpts(1), tpts(p)]` the end
/// cubics are extrapolated, as `ppval` does). On segment `j` (`h = t_{j+1} - t_j`,
/// `x = t - t_j`) row `i` is the cubic Hermite polynomial
///
/// ```text
/// q(x) = q_j + v_j x + (3 D/h - 2 v_j - v_{j+1}) x^2 / h + (v_j + v_{j+1} - 2 D/h) x^3 / h^2,
/// D = q_{j+1} - q_j
/// ```
///
/// that meets the waypoints `q_j`, `q_{j+1}` with the velocities `v_j`, `v_{j+1}` of
/// `VelocityBoundaryCondition` (default zero at every waypoint, the toolbox's default: the
/// trajectory comes to rest at each waypoint; velocity is continuous, acceleration in general
/// not). For velocities chosen so that the acceleration is continuous too, see
/// [`cubic_spline_traj`]. The returned `pp` has order 4 and the waypoint times as breaks.
///
/// ```
/// use armlab::traj::{cubicpolytraj, CubicOptions};
/// use nalgebra::DMatrix;
/// let wpts = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
/// let tr = cubicpolytraj(&wpts, &[0.0, 2.0], &[1.0], &CubicOptions::default()).unwrap();
/// // Half way through a rest-to-rest cubic: half the distance, peak speed 1.5 D / T.
/// assert!((tr.q[(0, 0)] - 0.5).abs() < 1e-15);
/// assert!((tr.qd[(0, 0)] - 0.75).abs() < 1e-15);
/// ```
pub fn cubicpolytraj(
    wpts: &DMatrix<f64>,
    tpts: &[f64],
    t_samples: &[f64],
    opts: &CubicOptions,
) -> Result<Trajectory> {
    check_waypoints(wpts, tpts, t_samples)?;
    let vel = boundary(
        "VelocityBoundaryCondition",
        opts.velocity_boundary_condition.as_ref(),
        wpts,
    )?;
    let pp = cubic_pp(wpts, tpts, &vel)?;
    super::error::finite(Trajectory::sample(pp, t_samples))
}

/// armlab's C2 cubic spline (no toolbox counterpart; SciPy's
/// `CubicSpline(tpts, wpts, bc_type=((1, v_start), (1, v_end)))`, "clamped" ends): the
/// piecewise cubic through the waypoints at `tpts` with the given velocities at the first and
/// last waypoint and the interior velocities chosen so that the acceleration is continuous.
///
/// With `h_k = t_{k+1} - t_k` and `D_k = q_{k+1} - q_k`, the interior velocities solve the
/// tridiagonal system (for each row, `k = 1..p-2`)
///
/// ```text
/// h_k v_{k-1} + 2 (h_{k-1} + h_k) v_k + h_{k-1} v_{k+1} = 3 (h_k D_{k-1} / h_{k-1} + h_{k-1} D_k / h_k)
/// ```
///
/// (strictly diagonally dominant, solved by elimination without pivoting), then each segment
/// is the Hermite cubic of [`cubicpolytraj`]. `v_start` and `v_end` have one entry per row.
pub fn cubic_spline_traj(
    wpts: &DMatrix<f64>,
    tpts: &[f64],
    t_samples: &[f64],
    v_start: &[f64],
    v_end: &[f64],
) -> Result<Trajectory> {
    check_waypoints(wpts, tpts, t_samples)?;
    let (n, p) = wpts.shape();
    for (what, v) in [("v_start", v_start), ("v_end", v_end)] {
        if v.len() != n {
            return Err(TrajError::SizeMismatch {
                what,
                expected: format!("{n} values (one per row of wayPoints)"),
                got: format!("{} values", v.len()),
            }
            .into());
        }
        super::error::check_finite_slice(what, v)?;
    }
    let mut vel = DMatrix::zeros(n, p);
    let h: Vec<f64> = tpts.windows(2).map(|w| w[1] - w[0]).collect();
    let m = p - 2;
    let (mut diag, mut rhs) = (vec![0.0; m], vec![0.0; m]);
    for i in 0..n {
        vel[(i, 0)] = v_start[i];
        vel[(i, p - 1)] = v_end[i];
        if m == 0 {
            continue;
        }
        // Forward elimination of the tridiagonal system (sub h_k, diag 2(h_{k-1}+h_k),
        // super h_{k-1}) with the known end velocities moved to the right-hand side.
        for r in 0..m {
            let k = r + 1;
            let d0 = wpts[(i, k)] - wpts[(i, k - 1)];
            let d1 = wpts[(i, k + 1)] - wpts[(i, k)];
            diag[r] = 2.0 * (h[k - 1] + h[k]);
            rhs[r] = 3.0 * (h[k] * d0 / h[k - 1] + h[k - 1] * d1 / h[k]);
            if r == 0 {
                rhs[r] -= h[k] * v_start[i];
            }
            if r == m - 1 {
                rhs[r] -= h[k - 1] * v_end[i];
            }
            if r > 0 {
                // Sub-diagonal entry of row r is h_k; super-diagonal of row r-1 is h_{k-2}.
                let w = h[k] / diag[r - 1];
                diag[r] -= w * h[k - 2];
                rhs[r] -= w * rhs[r - 1];
            }
        }
        for r in (0..m).rev() {
            let k = r + 1;
            let mut x = rhs[r];
            if r + 1 < m {
                x -= h[k - 1] * vel[(i, k + 1)];
            }
            vel[(i, k)] = x / diag[r];
        }
    }
    let pp = cubic_pp(wpts, tpts, &vel)?;
    super::error::finite(Trajectory::sample(pp, t_samples))
}

/// `quinticpolytraj(wayPoints, timePoints, tSamples, VelocityBoundaryCondition=,
/// AccelerationBoundaryCondition=)`: a piecewise quintic trajectory through the waypoints.
///
/// Arguments and ranges as [`cubicpolytraj`]. On each segment row `i` is the quintic that meets
/// position, velocity and acceleration at both waypoints (closed form, `D = q_{j+1} - q_j`,
/// `h = t_{j+1} - t_j`):
///
/// ```text
/// q(x) = q_j + v_j x + a_j x^2/2 + c3 x^3 + c4 x^4 + c5 x^5
/// c3 = (20 D - (12 v_j + 8 v_{j+1}) h - (3 a_j - a_{j+1}) h^2) / (2 h^3)
/// c4 = (-30 D + (16 v_j + 14 v_{j+1}) h + (3 a_j - 2 a_{j+1}) h^2) / (2 h^4)
/// c5 = (12 D - 6 (v_j + v_{j+1}) h + (a_{j+1} - a_j) h^2) / (2 h^5)
/// ```
///
/// The velocities and accelerations default to zero at every waypoint (the toolbox's
/// defaults), so by default the arm comes to rest at each waypoint and position, velocity and
/// acceleration are continuous. The returned `pp` has order 6.
///
/// ```
/// use armlab::traj::{quinticpolytraj, QuinticOptions};
/// use nalgebra::DMatrix;
/// let wpts = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
/// let tr = quinticpolytraj(&wpts, &[0.0, 1.0], &[0.5], &QuinticOptions::default()).unwrap();
/// // The rest-to-rest quintic 10 s^3 - 15 s^4 + 6 s^5 peaks at 15/8 D/T half way.
/// assert!((tr.q[(0, 0)] - 0.5).abs() < 1e-15);
/// assert!((tr.qd[(0, 0)] - 1.875).abs() < 1e-14);
/// ```
pub fn quinticpolytraj(
    wpts: &DMatrix<f64>,
    tpts: &[f64],
    t_samples: &[f64],
    opts: &QuinticOptions,
) -> Result<Trajectory> {
    check_waypoints(wpts, tpts, t_samples)?;
    let vel = boundary(
        "VelocityBoundaryCondition",
        opts.velocity_boundary_condition.as_ref(),
        wpts,
    )?;
    let acc = boundary(
        "AccelerationBoundaryCondition",
        opts.acceleration_boundary_condition.as_ref(),
        wpts,
    )?;
    let (n, p) = wpts.shape();
    let mut coefs = Vec::with_capacity((p - 1) * n * 6);
    for j in 0..p - 1 {
        let h = tpts[j + 1] - tpts[j];
        for i in 0..n {
            coefs.extend_from_slice(&quintic_hermite(
                [wpts[(i, j)], vel[(i, j)], acc[(i, j)]],
                [wpts[(i, j + 1)], vel[(i, j + 1)], acc[(i, j + 1)]],
                h,
            ));
        }
    }
    let pp = super::error::computed_pp(tpts.to_vec(), n, 6, coefs)?;
    super::error::finite(Trajectory::sample(pp, t_samples))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn hermite_pieces_meet_their_end_conditions() {
        let h = 1.7;
        let c = cubic_hermite(0.3, -1.1, 0.4, 2.0, h);
        let pp = PiecewisePolynomial::new(vec![0.0, h], 1, 4, c.to_vec()).unwrap();
        assert!(close(pp.eval(0.0)[0], 0.3, 1e-15));
        assert!(close(pp.eval(h)[0], -1.1, 1e-14));
        assert!(close(pp.eval_derivative(0.0, 1)[0], 0.4, 1e-15));
        assert!(close(pp.eval_derivative(h, 1)[0], 2.0, 1e-14));
        let c = quintic_hermite([0.3, 0.4, -0.5], [-1.1, 2.0, 0.7], h);
        let pp = PiecewisePolynomial::new(vec![0.0, h], 1, 6, c.to_vec()).unwrap();
        for (k, (a, b)) in [(0.3, -1.1), (0.4, 2.0), (-0.5, 0.7)]
            .into_iter()
            .enumerate()
        {
            assert!(close(pp.eval_derivative(0.0, k)[0], a, 1e-14));
            assert!(
                close(pp.eval_derivative(h, k)[0], b, 1e-13),
                "derivative {k}"
            );
        }
    }

    #[test]
    fn spline_is_c2_at_interior_waypoints() {
        let wpts = DMatrix::from_row_slice(2, 4, &[0.0, 1.0, -0.5, 2.0, 1.0, 1.0, 0.0, 0.3]);
        let tpts = [0.0, 0.7, 2.0, 2.5];
        let tr = cubic_spline_traj(&wpts, &tpts, &[0.0], &[0.2, 0.0], &[0.0, -1.0]).unwrap();
        for &tk in &tpts[1..3] {
            let (l, r) = (tk - 1e-9, tk);
            let al = tr.pp.eval_derivative(l, 2);
            let ar = tr.pp.eval_derivative(r, 2);
            for i in 0..2 {
                assert!((al[i] - ar[i]).abs() < 1e-6, "acceleration jumps at {tk}");
            }
        }
        assert!(close(tr.pp.eval_derivative(0.0, 1)[0], 0.2, 1e-15));
        assert!(close(tr.pp.eval_derivative(2.5, 1)[1], -1.0, 1e-13));
    }

    #[test]
    fn bad_input_names_the_entry() {
        let wpts = DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 2.0]);
        let o = CubicOptions::default();
        let e = cubicpolytraj(&wpts, &[0.0, 1.0, 1.0], &[0.5], &o).unwrap_err();
        assert_eq!(
            e.to_string(),
            "timePoints: time 3 (1) is not after time 2 (1)"
        );
        let e = cubicpolytraj(&wpts, &[0.0, 1.0], &[0.5], &o).unwrap_err();
        assert!(e.to_string().starts_with("timePoints: expected 3 times"));
        let mut bad = wpts.clone();
        bad[(0, 1)] = f64::NAN;
        let e = cubicpolytraj(&bad, &[0.0, 1.0, 2.0], &[0.5], &o).unwrap_err();
        assert_eq!(
            e.to_string(),
            "wayPoints: entry row 1, waypoint 2 is NaN, not a finite number"
        );
        let e = cubicpolytraj(&DMatrix::zeros(0, 0), &[], &[0.5], &o).unwrap_err();
        assert!(e.to_string().starts_with("wayPoints: nothing given"));
        let e = cubicpolytraj(&wpts, &[0.0, 1.0, 2.0], &[], &o).unwrap_err();
        assert!(e.to_string().starts_with("tSamples: nothing given"));
        let e = quinticpolytraj(
            &wpts,
            &[0.0, 1.0, 2.0],
            &[0.5],
            &QuinticOptions {
                velocity_boundary_condition: Some(DMatrix::zeros(2, 3)),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e
            .to_string()
            .starts_with("VelocityBoundaryCondition: expected 1 x 3"));
    }
}
