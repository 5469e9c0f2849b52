//! Error-damped Levenberg-Marquardt (Sugihara 2011; the toolbox's `LevenbergMarquardt`), on any
//! [`Objective`] within the box of [`Buffers`] (written once: the numeric and the generalized
//! IK both run it, and so does the numeric IK's Gauss-Newton polish).
//!
//! Step: `dq = -(Je^T W Je + lambda I)^-1 grad f` with
//! `lambda = UseErrorDamping * f + bias`, `bias` starting at `DampingBias`. When the cost rises
//! the step is rejected and `bias` is multiplied by 2.5; after an accepted step it is divided by
//! 2.5, never below `DampingBias` (armlab's choice: the toolbox documents only the increase).
//! Bounds are enforced by clamping after each step. Exits: gradient below
//! `GradientTolerance` (flag 1), step below `StepTolerance` (4), error change below
//! `ErrorChangeTolerance` (5), iteration (2) and time (3) limits, and, as for BFGS,
//! `PoseErrorNorm < SolutionTolerance` (1). armlab adds a stall test: a run whose cost does not
//! at least halve over 50 iterations ends with flag 5, leaving the budget to a restart. Like
//! BFGS, a run on a problem that is not redundant hands over to the solver's Gauss-Newton
//! polish once `PoseErrorNorm` is below [`LM_HANDOVER_BELOW`](crate::ik::numeric::LM_HANDOVER_BELOW) with
//! no variable on a bound (the bias of 0.0025 makes the convergence near a solution linear).

use super::{Budget, Buffers, Evaluation, Objective, RunOutcome, StallTest, VarState};
use crate::ik::params::IkParams;
use crate::ik::report::ExitFlag;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OMatrix, OVector};

/// Solves `A x = b` in place for symmetric positive definite `A` (Cholesky, lower triangle
/// overwritten); `b` becomes `x`. False when `A` is not positive definite.
pub fn cholesky_solve<D: Dim>(a: &mut OMatrix<f64, D, D>, b: &mut OVector<f64, D>) -> bool
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}

/// One error-damped LM run from `c.x` on `obj` (the bounds, the movable variables and the
/// handover threshold in `c`), its result left in `c.x`.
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
    let mut cur = obj.eval(c.x.as_slice());
    if cur.norm() < tol {
        return RunOutcome::new(ExitFlag::LocalMinimumFound, 0, cur.norm());
    }
    let mut need_jacobian = true;
    let mut bias = p.damping_bias;
    let mut iterations = 0;
    let mut stall = StallTest::new(cur.f());
    loop {
        if need_jacobian {
            // c.x is the last point evaluated (and accepted).
            obj.linearize(c.x.as_slice(), &cur, &mut c.g);
            for i in 0..n {
                if c.state[i] == VarState::Frozen {
                    c.g[i] = 0.0;
                }
            }
            need_jacobian = false;
        }
        if let Some(flag) = budget.stop_reason(iterations) {
            return RunOutcome::new(flag, iterations, cur.norm());
        }
        iterations += 1;
        if c.g.norm() < p.gradient_tolerance {
            return RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, cur.norm());
        }
        // (Je^T W Je + lambda I) dq = -g; frozen variables get an identity row, dq = 0.
        let lambda = if p.use_error_damping { cur.f() } else { 0.0 } + bias;
        obj.normal_matrix(&mut c.h);
        c.s.copy_from(&c.g);
        c.s.neg_mut();
        for i in 0..n {
            // A joint on a bound that the descent direction pushes outwards is held this
            // iteration (otherwise the clamp undoes its step and stalls the others).
            let blocked =
                (c.x[i] <= c.lo[i] && c.g[i] > 0.0) || (c.x[i] >= c.hi[i] && c.g[i] < 0.0);
            if c.state[i] == VarState::Frozen || blocked {
                c.s[i] = 0.0;
                for k in 0..n {
                    c.h[(i, k)] = 0.0;
                    c.h[(k, i)] = 0.0;
                }
                c.h[(i, i)] = 1.0;
            } else {
                c.h[(i, i)] += lambda;
            }
        }
        if !cholesky_solve(&mut c.h, &mut c.s) {
            return RunOutcome::new(ExitFlag::SearchDirectionInvalid, iterations, cur.norm());
        }
        for i in 0..n {
            c.x_new[i] = (c.x[i] + c.s[i]).clamp(c.lo[i], c.hi[i]);
        }
        c.y.copy_from(&c.x_new);
        c.y -= &c.x;
        if c.y.norm() < p.step_tolerance {
            return RunOutcome::new(ExitFlag::StepSizeBelowMinimum, iterations, cur.norm());
        }
        let trial = obj.eval(c.x_new.as_slice());
        if trial.f() < cur.f() {
            let change = cur.f() - trial.f();
            c.x.copy_from(&c.x_new);
            cur = trial;
            if cur.norm() < tol {
                return RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, cur.norm());
            }
            if cur.norm() < c.handover_below
                && (0..n).all(|i| {
                    c.state[i] == VarState::Frozen || (c.x[i] > c.lo[i] && c.x[i] < c.hi[i])
                })
            {
                // armlab's handover to the polish (see the module `numeric`).
                let mut out = RunOutcome::new(ExitFlag::LocalMinimumFound, iterations, cur.norm());
                out.handed_over = true;
                return out;
            }
            if change < p.error_change_tolerance {
                return RunOutcome::new(
                    ExitFlag::ChangeInErrorBelowMinimum,
                    iterations,
                    cur.norm(),
                );
            }
            bias = (bias / 2.5).max(p.damping_bias);
            need_jacobian = true;
            if stall.stalled(iterations, cur.f()) {
                // A crawl along a valley or a limit: the error change is too small to matter.
                return RunOutcome::new(
                    ExitFlag::ChangeInErrorBelowMinimum,
                    iterations,
                    cur.norm(),
                );
            }
        } else {
            bias *= 2.5;
            if !bias.is_finite() {
                return RunOutcome::new(ExitFlag::SearchDirectionInvalid, iterations, cur.norm());
            }
            // The objective's last evaluation is the rejected point; its Jacobian at c.x is
            // kept.
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    #[test]
    fn cholesky_solves_a_known_system() {
        // A = L L^T with L = [[2,0,0,0],[1,3,0,0],[0,1,1,0],[1,0,2,1]]; x = [1,-1,2,0.5].
        let l = Matrix4::new(
            2.0, 0.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 2.0, 1.0,
        );
        let a = l * l.transpose();
        let x = Vector4::new(1.0, -1.0, 2.0, 0.5);
        let mut b = a * x;
        let mut a2 = a;
        assert!(cholesky_solve(&mut a2, &mut b));
        assert!((b - x).abs().max() < 1e-12);
        let mut not_pd = -Matrix4::<f64>::identity();
        let mut b = x;
        assert!(!cholesky_solve(&mut not_pd, &mut b));
    }
}
