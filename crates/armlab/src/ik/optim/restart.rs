//! The one restart loop: runs of one method from the initial guess and then from seeded
//! random points, the Gauss-Newton polish and the handover, within one budget.

use super::{lm, run, Budget, Buffers, Objective, RunOutcome};
use crate::ik::params::{IkParams, Method};
use crate::ik::report::{ExitFlag, IkReport, IkStatus};
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::time::Instant;

/// A run that stops with its norm below this (but above the tolerance) is polished.
pub const POLISH_BELOW: f64 = 1e-2;
/// Iterations a polish may take at most. A polish is an LM run, so it also ends as soon as its
/// cost does not halve over 50 iterations; near a singularity (a shoulder or wrist almost
/// aligned at the solution) convergence is linear and 20 iterations were too few: on the
/// peer-bench kit's 10,000 Mover6 poses from q = 0 they left 67 LM and 2 BFGS failures that a
/// longer polish solves.
pub const POLISH_ITERATIONS: usize = 200;
/// The damping bias of the polish (against `DampingBias = 0.0025` for LM itself).
pub const POLISH_BIAS: f64 = 1e-10;

/// The settings of one solve's restart loop (the parameters are the solver's [`IkParams`]).
#[derive(Debug, Clone, Copy)]
pub struct Restarts<'a> {
    /// The method of every run (the polish is always LM).
    pub method: Method,
    /// The initial guess, within the bounds: the first run's start, the centre of the random
    /// windows of unbounded variables, and the value every variable that is not movable keeps.
    pub start: &'a [f64],
    /// The first run of each start hands over to the polish below this norm with no bound
    /// active (0: never; see [`Buffers::handover_below`]).
    pub handover_below: f64,
    /// Iterations the polish after a handover may take at most before the run resumes.
    pub handover_iterations: usize,
    /// When the solve started (`MaxTime` counts from here).
    pub started: Instant,
}

/// The restart loop over `obj` with the bounds and movable variables of `b` (set by the
/// caller): a run of `r.method` from `r.start`, then, while the best norm is not below
/// `SolutionTolerance` and `AllowRandomRestart` is set, runs from random points until the
/// budget (`MaxIterations`, `MaxTime`, shared by every run) is spent. The best point is left
/// in `best`; the report says how it went.
///
/// - A run that stops (other than on a budget) with its norm below [`POLISH_BELOW`] but above
///   the tolerance is polished by at most [`POLISH_ITERATIONS`] error-damped Gauss-Newton
///   iterations (LM with bias [`POLISH_BIAS`], no gradient or error-change exit), counted in
///   the iterations.
/// - A run that hands over (norm below `r.handover_below`) is polished for at most
///   `r.handover_iterations`; if that does not reach the tolerance the run resumes from the
///   polished point, without a handover.
/// - After each run `after_run(b, obj)` may move `b.x` to an equivalent point and return its
///   norm (the numeric IK turns continuous joints back into their limits), or return `None`.
/// - A random start draws every movable variable `k` uniformly in `window(b, k)` (the stream is
///   ChaCha8 seeded by `IkParams::seed` at the first restart: the same inputs give the same
///   answer); the others keep `r.start`.
///
/// Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn solve<D, O, W, A>(
    b: &mut Buffers<D>,
    obj: &mut O,
    p: &IkParams,
    r: &Restarts,
    best: &mut [f64],
    window: W,
    mut after_run: A,
) -> IkReport
where
    D: Dim,
    O: Objective<D>,
    W: Fn(&Buffers<D>, usize) -> (f64, f64),
    A: FnMut(&mut Buffers<D>, &mut O) -> Option<f64>,
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let n = r.start.len();
    let deadline = r.started.checked_add(p.max_time);
    // Gauss-Newton polish: error damping with a tiny bias, no gradient or error-change exit.
    let polish = IkParams {
        gradient_tolerance: 0.0,
        error_change_tolerance: 0.0,
        damping_bias: POLISH_BIAS,
        use_error_damping: true,
        ..p.clone()
    };
    // The polish from the current point, at most `cap` iterations within what is left.
    let polish_run = |b: &mut Buffers<D>, obj: &mut O, total: usize, cap: usize| {
        lm::run(
            b,
            obj,
            &polish,
            Budget {
                max_iterations: (p.max_iterations - total).min(cap),
                deadline,
            },
        )
    };
    let out_of_time = || deadline.is_some_and(|d| Instant::now() >= d);
    let mut rng: Option<ChaCha8Rng> = None;
    let mut total = 0usize;
    let mut restarts = 0usize;
    let mut best_norm = f64::INFINITY;
    let mut best_flag = ExitFlag::IterationLimitExceeded;
    best.copy_from_slice(r.start);
    b.x.copy_from_slice(r.start);
    loop {
        let budget = Budget {
            max_iterations: p.max_iterations - total,
            deadline,
        };
        b.handover_below = r.handover_below;
        let mut out = run(r.method, b, obj, p, budget);
        // No handover in the polish or a resumed run.
        b.handover_below = 0.0;
        total += out.iterations;
        if out.handed_over {
            let polished = polish_run(b, obj, total, r.handover_iterations);
            total += polished.iterations;
            out = if polished.norm < p.solution_tolerance {
                RunOutcome::new(ExitFlag::LocalMinimumFound, 0, polished.norm)
            } else if total >= p.max_iterations {
                RunOutcome::new(ExitFlag::IterationLimitExceeded, 0, polished.norm)
            } else if out_of_time() {
                RunOutcome::new(ExitFlag::TimeLimitExceeded, 0, polished.norm)
            } else {
                // The run resumes from the polished point, without a handover this time.
                let resumed = run(
                    r.method,
                    b,
                    obj,
                    p,
                    Budget {
                        max_iterations: p.max_iterations - total,
                        deadline,
                    },
                );
                total += resumed.iterations;
                resumed
            };
        }
        let RunOutcome {
            mut exit_flag,
            mut norm,
            ..
        } = out;
        let budget_hit = matches!(
            exit_flag,
            ExitFlag::IterationLimitExceeded | ExitFlag::TimeLimitExceeded
        );
        if norm >= p.solution_tolerance
            && norm < POLISH_BELOW
            && total < p.max_iterations
            && !budget_hit
        {
            let polished = polish_run(b, obj, total, POLISH_ITERATIONS);
            total += polished.iterations;
            norm = polished.norm;
            if norm < p.solution_tolerance {
                exit_flag = ExitFlag::LocalMinimumFound;
            }
        }
        if let Some(moved) = after_run(b, obj) {
            norm = moved;
        }
        if norm < best_norm || best_norm.is_infinite() {
            best_norm = norm;
            best_flag = exit_flag;
            best.copy_from_slice(b.x.as_slice());
        }
        let stop = best_norm < p.solution_tolerance
            || !p.allow_random_restart
            || budget_hit
            || total >= p.max_iterations
            || out_of_time()
            || !b.movable.iter().any(|m| *m);
        if stop {
            break;
        }
        restarts += 1;
        let rng = rng.get_or_insert_with(|| ChaCha8Rng::seed_from_u64(p.seed));
        for k in 0..n {
            b.x[k] = if b.movable[k] {
                let (lo, hi) = window(b, k);
                crate::model::uniform_in(rng, lo, hi)
            } else {
                r.start[k]
            };
        }
    }
    IkReport {
        iterations: total,
        num_random_restarts: restarts,
        pose_error_norm: best_norm,
        exit_flag: best_flag,
        status: if best_norm < p.solution_tolerance {
            IkStatus::Success
        } else {
            IkStatus::BestAvailable
        },
    }
}

/// The sampling window of a restart for a variable with bounds `[lo, hi]`: the bounds when
/// both are finite, or a `2 pi` window about `centre` (the initial guess) for an infinite one,
/// shifted to lie against a finite bound, so that continuous joints never overflow.
pub fn restart_window(lo: f64, hi: f64, centre: f64) -> (f64, f64) {
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo, hi),
        (false, false) => (centre - PI, centre + PI),
        (true, false) => {
            let a = (centre - PI).max(lo);
            (a, a + 2.0 * PI)
        }
        (false, true) => {
            let b = (centre + PI).min(hi);
            (b - 2.0 * PI, b)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restart_windows_are_finite_and_2pi_wide_for_infinite_limits() {
        assert_eq!(restart_window(-1.0, 2.0, 0.5), (-1.0, 2.0));
        let (a, b) = restart_window(f64::NEG_INFINITY, f64::INFINITY, 10.0);
        assert!((a - (10.0 - PI)).abs() < 1e-15 && (b - (10.0 + PI)).abs() < 1e-15);
        // Lower bound 0, guess at 0: the window [0, 2 pi] lies against the bound.
        let (a, b) = restart_window(0.0, f64::INFINITY, 0.0);
        assert_eq!(a, 0.0);
        assert!((b - 2.0 * PI).abs() < 1e-15);
        let (a, b) = restart_window(f64::NEG_INFINITY, 1.0, 5.0);
        assert_eq!(b, 1.0);
        assert!((a - (1.0 - 2.0 * PI)).abs() < 1e-15);
    }
}
