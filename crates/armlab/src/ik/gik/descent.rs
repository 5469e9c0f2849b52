//! The generalized IK's two descents on its problem (`Problem`): BFGS gradient projection
//! and error-damped Levenberg-Marquardt inside the box, the numeric solver's methods.

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

use super::problem::{Budget, Problem, State, Var};
use crate::ik::numeric::{StallTest, ARMIJO_BETA, ARMIJO_SIGMA};
use crate::ik::{ExitFlag, IkParams};
use nalgebra::{DMatrix, DVector};

/// One BFGS gradient-projection run from `st.x` (the numeric solver's method on this cost).
pub(super) fn run_bfgs(
    pb: &mut Problem,
    st: &mut State,
    p: &IkParams,
    budget: Budget,
) -> (ExitFlag, usize, f64) {
    let n = st.x.len();
    let tol = p.solution_tolerance;
    st.classify(&pb.movable);
    st.h.fill_with_identity();
    for i in 0..n {
        if st.state[i] != Var::Free {
            st.project_out(i);
        }
    }
    let mut cur = pb.eval(st.x.as_slice(), true);
    if cur.norm < tol {
        return (ExitFlag::LocalMinimumFound, 0, cur.norm);
    }
    pb.gradient(&st.state, &mut st.g);
    let mut iterations = 0;
    loop {
        if let Some(flag) = budget.stop_reason(iterations) {
            return (flag, iterations, cur.norm);
        }
        iterations += 1;
        st.s.gemv(1.0, &st.h, &st.g, 0.0);
        let mut hg_norm = st.s.norm();
        let (mut a_max, mut i_max) = (f64::NEG_INFINITY, usize::MAX);
        for i in 0..n {
            let a = match st.state[i] {
                Var::AtUpper => st.g[i],
                Var::AtLower => -st.g[i],
                _ => continue,
            };
            if a > a_max {
                a_max = a;
                i_max = i;
            }
        }
        if hg_norm < p.gradient_tolerance && a_max <= 0.0 {
            return (ExitFlag::LocalMinimumFound, iterations, cur.norm);
        }
        if i_max != usize::MAX && a_max > 2.0 * hg_norm {
            st.state[i_max] = Var::Free;
            st.h[(i_max, i_max)] += 1.0;
            st.s.gemv(1.0, &st.h, &st.g, 0.0);
            hg_norm = st.s.norm();
        }
        if !hg_norm.is_finite() {
            return (ExitFlag::SearchDirectionInvalid, iterations, cur.norm);
        }
        st.s.neg_mut();
        let gs = st.g.dot(&st.s);
        if gs.is_nan() || gs >= 0.0 {
            let flag = if hg_norm < p.gradient_tolerance {
                ExitFlag::LocalMinimumFound
            } else {
                ExitFlag::SearchDirectionInvalid
            };
            return (flag, iterations, cur.norm);
        }
        let (mut gamma_max, mut hit) = (1.0, usize::MAX);
        for i in 0..n {
            if st.state[i] != Var::Free {
                continue;
            }
            let si = st.s[i];
            let r = if si > 0.0 {
                (st.hi[i] - st.x[i]) / si
            } else if si < 0.0 {
                (st.lo[i] - st.x[i]) / si
            } else {
                continue;
            };
            if r < gamma_max {
                gamma_max = r.max(0.0);
                hit = i;
            }
        }
        let mut gamma = gamma_max;
        let new = loop {
            if gamma < p.step_tolerance {
                return (ExitFlag::StepSizeBelowMinimum, iterations, cur.norm);
            }
            for i in 0..n {
                st.x_new[i] = (st.x[i] + gamma * st.s[i]).clamp(st.lo[i], st.hi[i]);
            }
            if hit != usize::MAX && gamma == gamma_max {
                st.x_new[hit] = if st.s[hit] > 0.0 {
                    st.hi[hit]
                } else {
                    st.lo[hit]
                };
            }
            let trial = pb.eval(st.x_new.as_slice(), false);
            if trial.f <= cur.f + ARMIJO_SIGMA * gamma * gs {
                break trial;
            }
            gamma *= ARMIJO_BETA;
        };
        let landed = hit != usize::MAX && gamma == gamma_max;
        if new.norm < tol {
            st.x.copy_from(&st.x_new);
            return (ExitFlag::LocalMinimumFound, iterations, new.norm);
        }
        cur = pb.eval(st.x_new.as_slice(), true);
        pb.gradient(&st.state, &mut st.g_new);
        if landed {
            st.state[hit] = if st.s[hit] > 0.0 {
                Var::AtUpper
            } else {
                Var::AtLower
            };
            st.project_out(hit);
        } else {
            st.s.copy_from(&st.x_new);
            st.s -= &st.x;
            st.y.copy_from(&st.g_new);
            st.y -= &st.g;
            st.hy.gemv(1.0, &st.h, &st.y, 0.0);
            let mut sy = st.s.dot(&st.y);
            let yhy = st.y.dot(&st.hy);
            if sy < 0.2 * yhy {
                let theta = 0.8 * yhy / (yhy - sy);
                st.s *= theta;
                st.s.axpy(1.0 - theta, &st.hy, 1.0);
                sy = st.s.dot(&st.y);
            }
            if sy > 0.0 && sy.is_finite() && yhy.is_finite() {
                let rho = 1.0 / sy;
                st.h.ger(rho * rho * yhy + rho, &st.s, &st.s, 1.0);
                st.h.ger(-rho, &st.s, &st.hy, 1.0);
                st.h.ger(-rho, &st.hy, &st.s, 1.0);
                for i in 0..n {
                    let d = st.h[(i, i)];
                    if d < 0.0 || !d.is_finite() {
                        st.x.copy_from(&st.x_new);
                        return (
                            ExitFlag::HessianNotPositiveSemidefinite,
                            iterations,
                            cur.norm,
                        );
                    }
                }
            }
        }
        st.x.copy_from(&st.x_new);
        std::mem::swap(&mut st.g, &mut st.g_new);
    }
}

/// Cholesky solve of `a x = b` in place (`b` becomes `x`); false if not positive definite.
pub(super) fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    crate::ik::numeric::cholesky_solve(a, b)
}

/// One error-damped LM run from `st.x` (the numeric solver's method on this cost).
pub(super) fn run_lm(
    pb: &mut Problem,
    st: &mut State,
    p: &IkParams,
    budget: Budget,
) -> (ExitFlag, usize, f64) {
    let n = st.x.len();
    let m = pb.m;
    let tol = p.solution_tolerance;
    st.classify(&pb.movable);
    let mut cur = pb.eval(st.x.as_slice(), true);
    if cur.norm < tol {
        return (ExitFlag::LocalMinimumFound, 0, cur.norm);
    }
    let mut need_jacobian = false;
    pb.gradient(&st.state, &mut st.g);
    let mut bias = p.damping_bias;
    let mut iterations = 0;
    let mut stall = StallTest::new(cur.f);
    loop {
        if need_jacobian {
            cur = pb.eval(st.x.as_slice(), true);
            pb.gradient(&st.state, &mut st.g);
            need_jacobian = false;
        }
        if let Some(flag) = budget.stop_reason(iterations) {
            return (flag, iterations, cur.norm);
        }
        iterations += 1;
        if st.g.norm() < p.gradient_tolerance {
            return (ExitFlag::LocalMinimumFound, iterations, cur.norm);
        }
        let lambda = if p.use_error_damping { cur.f } else { 0.0 } + bias;
        // H = J^T W J over the rows in use.
        for a in 0..n {
            for b in a..n {
                let mut s = 0.0;
                for i in 0..m {
                    s += pb.jm[(i, a)] * pb.w[i] * pb.jm[(i, b)];
                }
                st.h[(a, b)] = s;
                st.h[(b, a)] = s;
            }
        }
        st.s.copy_from(&st.g);
        st.s.neg_mut();
        for i in 0..n {
            let blocked =
                (st.x[i] <= st.lo[i] && st.g[i] > 0.0) || (st.x[i] >= st.hi[i] && st.g[i] < 0.0);
            if st.state[i] == Var::Frozen || blocked {
                st.s[i] = 0.0;
                for k in 0..n {
                    st.h[(i, k)] = 0.0;
                    st.h[(k, i)] = 0.0;
                }
                st.h[(i, i)] = 1.0;
            } else {
                st.h[(i, i)] += lambda;
            }
        }
        if !cholesky_solve(&mut st.h, &mut st.s) {
            return (ExitFlag::SearchDirectionInvalid, iterations, cur.norm);
        }
        for i in 0..n {
            st.x_new[i] = (st.x[i] + st.s[i]).clamp(st.lo[i], st.hi[i]);
        }
        st.y.copy_from(&st.x_new);
        st.y -= &st.x;
        if st.y.norm() < p.step_tolerance {
            return (ExitFlag::StepSizeBelowMinimum, iterations, cur.norm);
        }
        let trial = pb.eval(st.x_new.as_slice(), false);
        if trial.f < cur.f {
            let change = cur.f - trial.f;
            st.x.copy_from(&st.x_new);
            cur = trial;
            if cur.norm < tol {
                return (ExitFlag::LocalMinimumFound, iterations, cur.norm);
            }
            if change < p.error_change_tolerance {
                return (ExitFlag::ChangeInErrorBelowMinimum, iterations, cur.norm);
            }
            bias = (bias / 2.5).max(p.damping_bias);
            need_jacobian = true;
            if stall.stalled(iterations, cur.f) {
                return (ExitFlag::ChangeInErrorBelowMinimum, iterations, cur.norm);
            }
        } else {
            bias *= 2.5;
            if !bias.is_finite() {
                return (ExitFlag::SearchDirectionInvalid, iterations, cur.norm);
            }
        }
    }
}
