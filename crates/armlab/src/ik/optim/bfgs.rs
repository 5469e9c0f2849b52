//! BFGS gradient projection (the toolbox's `BFGSGradientProjection`), on any
//! [`Objective`] within the box of [`Buffers`] (written once: the numeric and the generalized
//! IK both run it).
//!
//! Each variable `i` gives two constraints, `x_i <= ub_i` and `-x_i <= -lb_i`. The active set `A` holds
//! the bounds that hold with equality; the inverse Hessian approximation `H` (starting at `I`) is
//! kept projected onto the null space of `A`, so `s = -H g` never leaves an active bound.
//! Per iteration:
//!
//! 1. Multipliers `alpha = (A^T A)^-1 A^T g`; for bound constraints `A^T A = I` and
//!    `alpha = +g_i` (upper) or `-g_i` (lower). Stop with flag 1 when `|H g| < GradientTolerance`
//!    and every `alpha <= 0` (a KKT point).
//! 2. If the largest `alpha_i` exceeds `2 |H g|`, drop that bound and re-expand `H` by
//!    `P a a^T P / (a^T P a)`, which for a coordinate bound is `e_i e_i^T`. (On a redundant
//!    problem armlab drops it as soon as `alpha_i > 0`, see below.)
//! 3. `s = -H g`; a ratio test over the inactive bounds caps the step at
//!    `gamma = min(1, lambda_min)`.
//! 4. Armijo backtracking `gamma <- beta gamma` (beta = 0.4) until
//!    `f(x + gamma s) <= f(x) + sigma gamma g^T s` (sigma = 1e-5); flag 4 when
//!    `gamma < StepTolerance`.
//! 5. If the full capped step reached a new bound, activate it and project
//!    `H -= H a a^T H / (a^T H a)`; otherwise update `H` with Powell-damped BFGS (with
//!    `s^T y < 0.2 y^T H y` the step is replaced by `theta s + (1 - theta) H y`,
//!    `theta = 0.8 y^T H y / (y^T H y - s^T y)`).
//!
//! The run also stops, with flag 1, as soon as `PoseErrorNorm < SolutionTolerance`: further
//! iterations cannot improve the answer's status.
//!
//! armlab hands the local phase over to Gauss-Newton: once `PoseErrorNorm` is below
//! [`HANDOVER_BELOW`](crate::ik::numeric::HANDOVER_BELOW) with no bound active, on a problem that is not
//! redundant (no more variables than non-zero weights), the run stops and the solver polishes
//! its point for at most [`HANDOVER_ITERATIONS`](crate::ik::numeric::HANDOVER_ITERATIONS) iterations (see
//! the module `numeric`); if that does not reach `SolutionTolerance`, BFGS resumes from the
//! polished point without a handover. BFGS from `H = I` needs about as many iterations to learn
//! the curvature near a solution as it took to get there: on the peer-bench kit's Mover6 poses
//! from q = 0 the handover took the median iterations from 41 to 16.
//!
//! On a redundant problem (more variables than non-zero weights: a 7-joint arm and a full
//! pose) armlab changes three things, each measured on the Panda (see the constants): the
//! handover happens below [`REDUNDANT_HANDOVER_BELOW`](crate::ik::numeric::REDUNDANT_HANDOVER_BELOW); the
//! active bound with the largest positive multiplier is dropped whatever `|H g|`
//! ([`REDUNDANT_RELEASE`](crate::ik::numeric::REDUNDANT_RELEASE)): with the toolbox's rule a bound
//! reached early, far from the target, is kept until the run has converged on it, at a KKT
//! point of the bounds that is no solution of the arm's; and `H = I` is scaled so that the
//! first step moves no free variable by more than
//! [`REDUNDANT_FIRST_STEP`](crate::ik::numeric::REDUNDANT_FIRST_STEP) (a full gradient step lands joints
//! on their bounds).
//!
//! armlab adds LM's stall test (the toolbox has none for BFGS): a run whose cost does not at
//! least halve over `STALL_WINDOW` (50) iterations ends with flag 5 and leaves the rest of the
//! budget to a random restart. Without it, a run creeping along a valley or a bound could spend
//! all 1500 iterations of a solve: on the peer-bench kit's 10,000 Mover6 poses from q = 0 that
//! was 29 of the 34 failures. A second, shorter test counts only while a bound is active: a
//! run whose cost has not fallen below 0.9 of its value `BOUND_STALL_WINDOW` (10) iterations
//! earlier with a bound active ends with flag 5 too. Nearly every BFGS run that failed on the
//! Panda with the toolbox's rules ended on a bound (4,351 of 4,374 in a sample of 3000 solves), most after creeping
//! along it for tens of iterations; the test took the Panda's mean iterations from 74.6 to
//! 67.2 (10,000 poses, success 99.99 -> 100 %) and the Mover6's with its driver limits from
//! 54.5 to 52.9 (99.99 % either way). Both stall tests run unless
//! [`Buffers::bfgs_stall_tests`] is false (the generalized IK's runs, as before the core was
//! shared).

use super::{
    Budget, Buffers, Evaluation, Objective, RunOutcome, StallTest, VarState, BOUND_STALL_RATIO,
    BOUND_STALL_WINDOW,
};
use crate::ik::params::IkParams;
use crate::ik::report::ExitFlag;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim};

/// Armijo backtracking factor.
pub const BETA: f64 = 0.4;
/// Armijo sufficient-decrease constant.
pub const SIGMA: f64 = 1e-5;

/// Zeroes row and column `i` of `H` through the projection `H -= H e_i e_i^T H / H_ii`.
fn project_out<D: Dim>(c: &mut Buffers<D>, i: usize)
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let n = c.h.nrows();
    let hii = c.h[(i, i)];
    if hii > 0.0 {
        for k in 0..n {
            c.hy[k] = c.h[(k, i)];
        }
        c.h.ger(-1.0 / hii, &c.hy, &c.hy, 1.0);
    }
    // Exact zeros, whatever the rounding of the update.
    for k in 0..n {
        c.h[(k, i)] = 0.0;
        c.h[(i, k)] = 0.0;
    }
}

/// One BFGS gradient projection run from `c.x` on `obj` (the bounds, the movable variables
/// and the settings in `c`), its result left in `c.x`.
pub fn run<D: Dim, O: Objective<D>>(
    c: &mut Buffers<D>,
    obj: &mut O,
    p: &IkParams,
    budget: Budget,
) -> RunOutcome
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let n = c.x.nrows();
    let tol = p.solution_tolerance;
    c.classify();
    c.h.fill_with_identity();
    for i in 0..n {
        if c.state[i] != VarState::Free {
            project_out(c, i);
        }
    }
    let mut cur = obj.eval(c.x.as_slice());
    let mut iterations = 0;
    if cur.norm() < tol {
        return RunOutcome::new(ExitFlag::LocalMinimumFound, 0, cur.norm());
    }
    obj.gradient(c.x.as_slice(), &cur, &mut c.g);
    // armlab's cap on the first step (redundant problems only, see `REDUNDANT_FIRST_STEP`).
    let mut g_max = 0.0f64;
    for i in 0..n {
        if c.state[i] == VarState::Free {
            g_max = g_max.max(c.g[i].abs());
        }
    }
    if g_max > c.first_step_max {
        c.h *= c.first_step_max / g_max;
    }
    let mut stall = StallTest::new(cur.f());
    let mut bound_stall = StallTest::with(BOUND_STALL_WINDOW, BOUND_STALL_RATIO, cur.f());
    loop {
        if let Some(flag) = budget.stop_reason(iterations) {
            return RunOutcome::new(flag, iterations, cur.norm());
        }
        if c.bfgs_stall_tests && stall.stalled(iterations, cur.f()) {
            return RunOutcome::new(ExitFlag::ChangeInErrorBelowMinimum, iterations, cur.norm());
        }
        // armlab's bound stall test: a slow run with a bound active ends early (the bounds
        // are looked at only where a window closes).
        if c.bfgs_stall_tests && iterations > 0 && iterations % BOUND_STALL_WINDOW == 0 {
            let on_bound = c
                .state
                .iter()
                .any(|s| matches!(s, VarState::AtUpper | VarState::AtLower));
            if bound_stall.stalled_if(on_bound, iterations, cur.f()) {
                return RunOutcome::new(
                    ExitFlag::ChangeInErrorBelowMinimum,
                    iterations,
                    cur.norm(),
                );
            }
        }
        iterations += 1;

        // s = -H g (s holds H g first).
        c.s.gemv(1.0, &c.h, &c.g, 0.0);
        let mut hg_norm = c.s.norm();
        // Multipliers of the active bounds.
        let (mut a_max, mut i_max) = (f64::NEG_INFINITY, usize::MAX);
        for i in 0..n {
            let a = match c.state[i] {
                VarState::AtUpper => c.g[i],
                VarState::AtLower => -c.g[i],
                _ => continue,
            };
            if a > a_max {
                a_max = a;
                i_max = i;
            }
        }
        if hg_norm < p.gradient_tolerance && a_max <= 0.0 {
            return RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, cur.norm());
        }
        if i_max != usize::MAX && a_max > c.release_factor * hg_norm {
            // Drop the bound: P e_i = e_i since the other active bounds are other coordinates.
            c.state[i_max] = VarState::Free;
            c.h[(i_max, i_max)] += 1.0;
            c.s.gemv(1.0, &c.h, &c.g, 0.0);
            hg_norm = c.s.norm();
        }
        if !hg_norm.is_finite() {
            return RunOutcome::new(ExitFlag::SearchDirectionInvalid, iterations, cur.norm());
        }
        c.s.neg_mut();
        let gs = c.g.dot(&c.s);
        if gs.is_nan() || gs >= 0.0 {
            // No descent along -H g: at a stationary point in the free directions.
            let flag = if hg_norm < p.gradient_tolerance {
                ExitFlag::LocalMinimumFound
            } else {
                ExitFlag::SearchDirectionInvalid
            };
            return RunOutcome::new(flag, iterations, cur.norm());
        }

        // Ratio test over the inactive bounds.
        let (mut gamma_max, mut hit) = (1.0, usize::MAX);
        for i in 0..n {
            if c.state[i] != VarState::Free {
                continue;
            }
            let si = c.s[i];
            let r = if si > 0.0 {
                (c.hi[i] - c.x[i]) / si
            } else if si < 0.0 {
                (c.lo[i] - c.x[i]) / si
            } else {
                continue;
            };
            if r < gamma_max {
                gamma_max = r.max(0.0);
                hit = i;
            }
        }

        // Armijo backtracking.
        let mut gamma = gamma_max;
        let new = loop {
            if gamma < p.step_tolerance {
                return RunOutcome::new(ExitFlag::StepSizeBelowMinimum, iterations, cur.norm());
            }
            for i in 0..n {
                let xi = c.x[i] + gamma * c.s[i];
                c.x_new[i] = xi.clamp(c.lo[i], c.hi[i]);
            }
            if hit != usize::MAX && gamma == gamma_max {
                // The full capped step: put the blocking joint on its bound exactly.
                c.x_new[hit] = if c.s[hit] > 0.0 { c.hi[hit] } else { c.lo[hit] };
            }
            let trial = obj.eval(c.x_new.as_slice());
            if trial.f() <= cur.f() + SIGMA * gamma * gs {
                break trial;
            }
            gamma *= BETA;
        };
        let landed = hit != usize::MAX && gamma == gamma_max;
        if new.norm() < tol {
            c.x.copy_from(&c.x_new);
            return RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, new.norm());
        }
        if new.norm() < c.handover_below
            && !landed
            && c.state
                .iter()
                .all(|s| matches!(s, VarState::Free | VarState::Frozen))
        {
            c.x.copy_from(&c.x_new);
            let mut out = RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, new.norm());
            out.handed_over = true;
            return out;
        }
        cur = new;
        // x_new is the last point evaluated.
        obj.gradient(c.x_new.as_slice(), &cur, &mut c.g_new);

        if landed {
            c.state[hit] = if c.s[hit] > 0.0 {
                VarState::AtUpper
            } else {
                VarState::AtLower
            };
            project_out(c, hit);
        } else {
            // Powell-damped BFGS update of the inverse Hessian.
            c.s.copy_from(&c.x_new);
            c.s -= &c.x;
            c.y.copy_from(&c.g_new);
            c.y -= &c.g;
            c.hy.gemv(1.0, &c.h, &c.y, 0.0);
            let mut sy = c.s.dot(&c.y);
            let yhy = c.y.dot(&c.hy);
            if sy < 0.2 * yhy {
                let theta = 0.8 * yhy / (yhy - sy);
                c.s *= theta;
                c.s.axpy(1.0 - theta, &c.hy, 1.0);
                sy = c.s.dot(&c.y);
            }
            if sy > 0.0 && sy.is_finite() && yhy.is_finite() {
                let rho = 1.0 / sy;
                // H += (rho^2 yHy + rho) s s^T - rho (s hy^T + hy s^T).
                c.h.ger(rho * rho * yhy + rho, &c.s, &c.s, 1.0);
                c.h.ger(-rho, &c.s, &c.hy, 1.0);
                c.h.ger(-rho, &c.hy, &c.s, 1.0);
                for i in 0..n {
                    let d = c.h[(i, i)];
                    if d < 0.0 || !d.is_finite() {
                        c.x.copy_from(&c.x_new);
                        return RunOutcome::new(
                            ExitFlag::HessianNotPositiveSemidefinite,
                            iterations,
                            cur.norm(),
                        );
                    }
                }
            }
        }
        c.x.copy_from(&c.x_new);
        std::mem::swap(&mut c.g, &mut c.g_new);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Dyn};

    #[test]
    fn projecting_out_a_bound_zeroes_its_row_and_column() {
        // H = [[2, 1], [1, 2]]; H - H e0 e0^T H / H00 = [[0, 0], [0, 2 - 1/2]] by hand.
        let mut c = Buffers::<Dyn>::new(Dyn(2));
        c.h = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        project_out(&mut c, 0);
        assert_eq!(c.h, DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.5]));
    }
}
