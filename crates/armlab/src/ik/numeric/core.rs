//! Buffers shared by both algorithms, generic over the dimension so that a robot with 6, 7 or 8
//! configuration entries runs on fixed-size matrices and any other size on matrices allocated
//! once.

use super::cost::Evaluator;
use crate::ik::{ExitFlag, IkParams};
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OMatrix, OVector, U6};
use std::time::Instant;

/// The state of one variable with respect to its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VarState {
    /// Strictly inside (or unbounded).
    Free,
    /// On its lower bound (the constraint `-x <= -lb` is active).
    AtLower,
    /// On its upper bound (the constraint `x <= ub` is active).
    AtUpper,
    /// Not a variable of this solve: off the body's path, or `lb == ub`.
    Frozen,
}

/// Every buffer a run needs; `D` is `U6`, `U7` or `U8` for that many configuration entries and
/// `Dyn` otherwise.
#[derive(Debug)]
pub(crate) struct Core<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    /// BFGS inverse Hessian, or LM normal matrix.
    pub h: OMatrix<f64, D, D>,
    pub x: OVector<f64, D>,
    pub x_new: OVector<f64, D>,
    pub g: OVector<f64, D>,
    pub g_new: OVector<f64, D>,
    pub s: OVector<f64, D>,
    pub y: OVector<f64, D>,
    pub hy: OVector<f64, D>,
    /// Bounds used by the run (+-inf when limits are not enforced).
    pub lo: OVector<f64, D>,
    pub hi: OVector<f64, D>,
    /// Error Jacobian (LM).
    pub je: OMatrix<f64, U6, D>,
    /// `W Je` (LM).
    pub wje: OMatrix<f64, U6, D>,
    pub state: Vec<VarState>,
    /// Which variables move in this solve (the body's path).
    pub movable: Vec<bool>,
    /// Which variables turn the body's path only through revolute joints by whole turns (a
    /// change of `2 pi` leaves the body's pose unchanged): the ones a wrap may turn.
    pub periodic: Vec<bool>,
    /// A run hands over to the Gauss-Newton polish once `PoseErrorNorm` is below this with no
    /// bound active (0: never; set by the solver for each run).
    pub handover_below: f64,
    /// BFGS drops an active bound whose multiplier exceeds this times `|H g|` (the toolbox's
    /// 2; 0 on a redundant problem, see [`REDUNDANT_RELEASE`](super::REDUNDANT_RELEASE)).
    pub release_factor: f64,
    /// BFGS scales `H = I` so that its first step moves no variable by more than this
    /// (infinite: no scaling, the toolbox's start; see
    /// [`REDUNDANT_FIRST_STEP`](super::REDUNDANT_FIRST_STEP)).
    pub first_step_max: f64,
}

impl<D: Dim> Core<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    pub fn new(d: D) -> Self {
        let n = d.value();
        let v = || OVector::<f64, D>::zeros_generic(d, nalgebra::U1);
        Core {
            h: OMatrix::<f64, D, D>::identity_generic(d, d),
            x: v(),
            x_new: v(),
            g: v(),
            g_new: v(),
            s: v(),
            y: v(),
            hy: v(),
            lo: v(),
            hi: v(),
            je: OMatrix::<f64, U6, D>::zeros_generic(U6, d),
            wje: OMatrix::<f64, U6, D>::zeros_generic(U6, d),
            state: vec![VarState::Free; n],
            movable: vec![false; n],
            periodic: vec![false; n],
            handover_below: 0.0,
            release_factor: 2.0,
            first_step_max: f64::INFINITY,
        }
    }

    /// Marks each variable free, at a bound or frozen, from `x` and the bounds.
    pub fn classify(&mut self) {
        for i in 0..self.x.nrows() {
            self.state[i] = if !self.movable[i] || self.lo[i] >= self.hi[i] {
                VarState::Frozen
            } else if self.x[i] <= self.lo[i] {
                VarState::AtLower
            } else if self.x[i] >= self.hi[i] {
                VarState::AtUpper
            } else {
                VarState::Free
            };
        }
    }
}

/// The budget of one run: what is left of the solve's iterations and time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Budget {
    pub max_iterations: usize,
    pub deadline: Option<Instant>,
}

impl Budget {
    /// True once the deadline has passed.
    #[inline]
    pub fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Why a run must stop before its next iteration, if it must: the iteration limit, or the
    /// deadline (read every [`CLOCK_EVERY`] iterations).
    #[inline]
    pub fn stop_reason(&self, iterations: usize) -> Option<ExitFlag> {
        if iterations >= self.max_iterations {
            Some(ExitFlag::IterationLimitExceeded)
        } else if iterations % CLOCK_EVERY == 0 && self.out_of_time() {
            Some(ExitFlag::TimeLimitExceeded)
        } else {
            None
        }
    }
}

/// Iterations over which the cost must at least halve (armlab's stall test, [`StallTest`]).
pub(crate) const STALL_WINDOW: usize = 50;

/// Iterations of BFGS's bound stall test: with a bound active at the end of a window of this
/// many iterations, the cost must have fallen below [`BOUND_STALL_RATIO`] times its value at
/// the window's start, or the run ends with flag 5 (armlab's addition; see the module
/// `bfgs`).
pub(crate) const BOUND_STALL_WINDOW: usize = 10;

/// The cost ratio of [`BOUND_STALL_WINDOW`].
pub(crate) const BOUND_STALL_RATIO: f64 = 0.9;

/// armlab's stall test, shared by BFGS, LM and the generalized IK's LM (the toolbox has none):
/// a run whose cost does not at least halve over [`STALL_WINDOW`] iterations is crawling along
/// a valley or a bound, and ends with flag 5, leaving the budget to a restart. BFGS also runs
/// one with [`BOUND_STALL_WINDOW`] and [`BOUND_STALL_RATIO`] that only counts while a bound is
/// active.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StallTest {
    /// The cost at the start of the current window.
    f_window: f64,
    /// Iterations per window.
    window: usize,
    /// The largest ratio of the cost at a window's end to its start that is not a stall.
    ratio: f64,
}

impl StallTest {
    /// A test whose first window starts at cost `f`: [`STALL_WINDOW`] iterations to halve it.
    pub fn new(f: f64) -> Self {
        Self::with(STALL_WINDOW, 0.5, f)
    }

    /// A test of windows of `window` iterations (above 0) over which the cost must fall below
    /// `ratio` times its value at the window's start; the first starts at cost `f`.
    pub fn with(window: usize, ratio: f64, f: f64) -> Self {
        StallTest {
            f_window: f,
            window,
            ratio,
        }
    }

    /// Whether the run has stalled, checked when `iterations` (above 0) closes a window: the
    /// cost `f` is more than `ratio` times the window's first; otherwise a new window starts at
    /// `f`.
    #[inline]
    pub fn stalled(&mut self, iterations: usize, f: f64) -> bool {
        self.stalled_if(true, iterations, f)
    }

    /// [`stalled`](Self::stalled), but a window that closes with `counts` false is never a
    /// stall (a new window starts at `f` all the same).
    #[inline]
    pub fn stalled_if(&mut self, counts: bool, iterations: usize, f: f64) -> bool {
        if iterations == 0 || iterations % self.window != 0 {
            return false;
        }
        if counts && f > self.ratio * self.f_window {
            return true;
        }
        self.f_window = f;
        false
    }
}

/// How one run ended.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RunOutcome {
    pub exit_flag: ExitFlag,
    pub iterations: usize,
    /// `PoseErrorNorm` at the run's final `x`.
    pub norm: f64,
    /// The run stopped to hand over to the polish (below [`Core::handover_below`]), not on one
    /// of its exits: `exit_flag` means nothing.
    pub handed_over: bool,
}

impl RunOutcome {
    /// A run that ended with `exit_flag` after `iterations`, at pose error norm `norm`.
    pub fn new(exit_flag: ExitFlag, iterations: usize, norm: f64) -> Self {
        RunOutcome {
            exit_flag,
            iterations,
            norm,
            handed_over: false,
        }
    }
}

/// Iterations between two clock reads (a read costs about as much as a tenth of an iteration).
pub(crate) const CLOCK_EVERY: usize = 4;

/// One algorithm run from `core.x`, leaving its result in `core.x`.
pub(crate) type RunFn<D> = fn(&mut Core<D>, &mut Evaluator, &IkParams, Budget) -> RunOutcome;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stall_tests_close_windows_at_their_length_and_ratio() {
        // Windows of 10 iterations, the cost must fall below 0.9 of the window's start.
        let mut t = StallTest::with(10, 0.9, 1.0);
        assert!(!t.stalled(5, 0.99)); // not a window's end
        assert!(!t.stalled(10, 0.85)); // 0.85 < 0.9: a new window starts at 0.85
        assert!(t.stalled(20, 0.8)); // 0.8 > 0.9 * 0.85 = 0.765
                                     // A window that does not count never stalls, and still restarts the window.
        let mut t = StallTest::with(10, 0.9, 1.0);
        assert!(!t.stalled_if(false, 10, 0.99));
        assert!(!t.stalled_if(true, 20, 0.8)); // 0.8 < 0.9 * 0.99
        assert!(t.stalled_if(true, 30, 0.75)); // 0.75 > 0.9 * 0.8 = 0.72
                                               // The default: 50 iterations to halve.
        let mut t = StallTest::new(1.0);
        assert!(!t.stalled(49, 0.9));
        assert!(t.stalled(50, 0.51));
    }
}
