//! The one optimisation core: BFGS gradient projection and error-damped Levenberg-Marquardt
//! inside box bounds, written once and generic over an [`Objective`], with one [`Budget`]
//! (iterations and wall time) and one restart loop ([`solve`]: seeded random restarts, the
//! Gauss-Newton polish, the handover).
//!
//! The numeric IK's pose residual ([`NumericSolver`](super::NumericSolver)) is one
//! objective, the generalized IK's constraint residuals ([`GikSolver`](super::GikSolver))
//! another; anything else that is a weighted least-squares problem in the joint variables
//! (distances to obstacles, say) is a third by implementing [`Objective`].
//!
//! # The problem
//!
//! Minimise `f(x) = 1/2 r(x)^T W r(x)` over `x` in the box `lo <= x <= hi` (a bound may be
//! infinite; a variable with `lo >= hi`, or one marked not movable, is *frozen*: it keeps its
//! value). A run succeeds once `|W r| < SolutionTolerance`. The objective supplies `f` and
//! `|W r|` at a point ([`Objective::eval`]), the gradient `g = J^T W r` at the point it
//! evaluated last ([`Objective::gradient`]), and for Levenberg-Marquardt the Jacobian
//! ([`Objective::linearize`]) and the Gauss-Newton matrix `J^T W J` ([`Objective::normal_matrix`]).
//!
//! # Static dispatch, no allocation
//!
//! Every function here is generic over the dimension `D` (`U6`, `U7`, `U8` give fixed-size
//! matrices; `Dyn` any size) and over the objective, so each solver gets its own
//! monomorphised loops; the buffers ([`Buffers`]) are allocated once, when a solver is built,
//! and nothing in a run or in the restart loop allocates.
//!
//! The methods step by step are in [`bfgs`] and [`lm`]; the restart loop in [`solve`].

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

pub mod bfgs;
pub mod lm;
mod restart;

pub use bfgs::{BETA as ARMIJO_BETA, SIGMA as ARMIJO_SIGMA};
pub use lm::cholesky_solve;
pub use restart::{restart_window, solve, Restarts, POLISH_BELOW, POLISH_BIAS, POLISH_ITERATIONS};

use super::params::IkParams;
pub use super::params::Method;
use super::report::ExitFlag;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OMatrix, OVector};
use std::time::Instant;

/// What a cost evaluation returns: at least the cost `f = 1/2 r^T W r` and the norm `|W r|`
/// (an objective may carry more, for its own gradient).
pub trait Evaluation: Copy {
    /// `f = 1/2 r^T W r`.
    fn f(&self) -> f64;
    /// `|W r|`, compared with `SolutionTolerance`.
    fn norm(&self) -> f64;
}

/// The cost and norm alone (an [`Evaluation`] for objectives that need nothing else).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// `f = 1/2 r^T W r`.
    pub f: f64,
    /// `|W r|`.
    pub norm: f64,
}

impl Evaluation for Cost {
    #[inline]
    fn f(&self) -> f64 {
        self.f
    }
    #[inline]
    fn norm(&self) -> f64 {
        self.norm
    }
}

/// A weighted least-squares objective `f(x) = 1/2 r(x)^T W r(x)` in `D` variables.
///
/// The methods call [`eval`](Self::eval) at every trial point and the derivatives only at the
/// point they evaluated last (an accepted point), so an objective may keep what the
/// derivatives need from its last evaluation (the numeric IK keeps its forward kinematics).
/// Nothing here may allocate: the methods call it in their loops.
pub trait Objective<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// What [`eval`](Self::eval) returns.
    type Eval: Evaluation;

    /// The cost at `x` (`D` values, finite, within the bounds of the run).
    fn eval(&mut self, x: &[f64]) -> Self::Eval;

    /// The gradient `g = J^T W r` at `x`, the point of the last [`eval`](Self::eval), which
    /// returned `at`. Entries of variables that do not move the residual are 0.
    fn gradient(&mut self, x: &[f64], at: &Self::Eval, g: &mut OVector<f64, D>);

    /// Keeps the Jacobian `J` at `x` (the point of the last [`eval`](Self::eval), which
    /// returned `at`) for [`normal_matrix`](Self::normal_matrix), and writes the gradient
    /// `J^T W r` into `g`.
    fn linearize(&mut self, x: &[f64], at: &Self::Eval, g: &mut OVector<f64, D>);

    /// The Gauss-Newton matrix `J^T W J` of the last [`linearize`](Self::linearize), into `h`
    /// (every entry written).
    fn normal_matrix(&self, h: &mut OMatrix<f64, D, D>);
}

/// The state of one variable with respect to its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarState {
    /// Strictly inside (or unbounded).
    Free,
    /// On its lower bound (the constraint `-x <= -lb` is active).
    AtLower,
    /// On its upper bound (the constraint `x <= ub` is active).
    AtUpper,
    /// Not a variable of this run: not movable, or `lb >= ub`.
    Frozen,
}

/// Every buffer a run needs, and the run's settings; `D` is the dimension (`U6`, `U7`, `U8`
/// or `Dyn`). Built once per solver ([`Buffers::new`]); a run starts from `x` within
/// `[lo, hi]` and leaves its result in `x`.
#[derive(Debug, Clone)]
pub struct Buffers<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// BFGS inverse Hessian, or LM normal matrix.
    pub h: OMatrix<f64, D, D>,
    /// The current point.
    pub x: OVector<f64, D>,
    /// The trial point.
    pub x_new: OVector<f64, D>,
    /// The gradient at `x`.
    pub g: OVector<f64, D>,
    /// The gradient at `x_new` (BFGS).
    pub g_new: OVector<f64, D>,
    /// The step (and scratch).
    pub s: OVector<f64, D>,
    /// The gradient change (BFGS), the clamped step (LM).
    pub y: OVector<f64, D>,
    /// `H y` (BFGS) and scratch.
    pub hy: OVector<f64, D>,
    /// Lower bounds of the run (`-inf` for none).
    pub lo: OVector<f64, D>,
    /// Upper bounds of the run (`+inf` for none).
    pub hi: OVector<f64, D>,
    /// Each variable's state, set at the start of a run.
    pub state: Vec<VarState>,
    /// Which variables may move (the others are frozen).
    pub movable: Vec<bool>,
    /// A run hands over to the caller's Gauss-Newton polish once `|W r|` is below this with
    /// no bound active (0: never).
    pub handover_below: f64,
    /// BFGS drops an active bound whose multiplier exceeds this times `|H g|` (the toolbox's
    /// [`TOOLBOX_RELEASE`]).
    pub release_factor: f64,
    /// BFGS scales `H = I` so that its first step moves no free variable by more than this
    /// (infinite: the toolbox's start).
    pub first_step_max: f64,
    /// BFGS runs armlab's stall tests ([`StallTest`]); the generalized IK's BFGS does not.
    pub bfgs_stall_tests: bool,
}

/// The toolbox's rule for dropping an active bound in BFGS: its multiplier exceeds twice
/// `|H g|`.
pub const TOOLBOX_RELEASE: f64 = 2.0;

impl<D: Dim> Buffers<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Buffers for `d` variables, none movable yet, with the toolbox's settings (no handover,
    /// release factor 2, no first-step cap) and the stall tests on.
    pub fn new(d: D) -> Self {
        let n = d.value();
        let v = || OVector::<f64, D>::zeros_generic(d, nalgebra::U1);
        Buffers {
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
            state: vec![VarState::Free; n],
            movable: vec![false; n],
            handover_below: 0.0,
            release_factor: TOOLBOX_RELEASE,
            first_step_max: f64::INFINITY,
            bfgs_stall_tests: true,
        }
    }

    /// Marks each variable free, at a bound or frozen, from `x`, the bounds and `movable`.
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

/// The budget of one run: what is left of a solve's iterations and time. The one budget type
/// of every solver (its `MaxIterations` and `MaxTime` are shared by all the runs of a solve).
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Iterations the run may take.
    pub max_iterations: usize,
    /// The wall-clock deadline, if any.
    pub deadline: Option<Instant>,
}

/// Iterations between two clock reads (a read costs about as much as a tenth of an iteration).
pub const CLOCK_EVERY: usize = 4;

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
pub const STALL_WINDOW: usize = 50;

/// Iterations of BFGS's bound stall test: with a bound active at the end of a window of this
/// many iterations, the cost must have fallen below [`BOUND_STALL_RATIO`] times its value at
/// the window's start, or the run ends with flag 5 (armlab's addition; see [`bfgs`]).
pub const BOUND_STALL_WINDOW: usize = 10;

/// The cost ratio of [`BOUND_STALL_WINDOW`].
pub const BOUND_STALL_RATIO: f64 = 0.9;

/// armlab's stall test, shared by BFGS and LM (the toolbox has none): a run whose cost does
/// not at least halve over [`STALL_WINDOW`] iterations is crawling along a valley or a bound,
/// and ends with flag 5, leaving the budget to a restart. BFGS also runs one with
/// [`BOUND_STALL_WINDOW`] and [`BOUND_STALL_RATIO`] that only counts while a bound is active.
#[derive(Debug, Clone, Copy)]
pub struct StallTest {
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
pub struct RunOutcome {
    /// The toolbox's exit flag.
    pub exit_flag: ExitFlag,
    /// Iterations the run took.
    pub iterations: usize,
    /// `|W r|` at the run's final `x`.
    pub norm: f64,
    /// The run stopped to hand over to the polish (below [`Buffers::handover_below`]), not on
    /// one of its exits: `exit_flag` means nothing.
    pub handed_over: bool,
}

impl RunOutcome {
    /// A run that ended with `exit_flag` after `iterations`, at norm `norm`.
    pub fn new(exit_flag: ExitFlag, iterations: usize, norm: f64) -> Self {
        RunOutcome {
            exit_flag,
            iterations,
            norm,
            handed_over: false,
        }
    }
}

/// One run of `method` from `b.x` on `obj` within `budget`, its result left in `b.x`.
#[inline]
pub fn run<D: Dim, O: Objective<D>>(
    method: Method,
    b: &mut Buffers<D>,
    obj: &mut O,
    p: &IkParams,
    budget: Budget,
) -> RunOutcome
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    match method {
        Method::Bfgs => bfgs::run(b, obj, p, budget),
        Method::LevenbergMarquardt => lm::run(b, obj, p, budget),
    }
}

/// `g = J^T W r` over the first `m` rows of a residual `r`, weights `w` and Jacobian `j`
/// (`m x n` in use): the gradient of a least-squares objective that keeps its Jacobian as a
/// matrix (the generalized IK's). Entries of variables not `movable` are 0.
pub fn least_squares_gradient<D: Dim>(
    j: &nalgebra::DMatrix<f64>,
    w: &[f64],
    r: &[f64],
    m: usize,
    movable: &[bool],
    g: &mut OVector<f64, D>,
) where
    DefaultAllocator: Allocator<D>,
{
    for c in 0..g.nrows() {
        g[c] = if movable[c] {
            (0..m).map(|i| j[(i, c)] * w[i] * r[i]).sum()
        } else {
            0.0
        };
    }
}

/// `H = J^T W J` over the first `m` rows of a Jacobian `j` and weights `w` (the normal matrix
/// of a least-squares objective that keeps its Jacobian as a matrix).
pub fn least_squares_normal_matrix<D: Dim>(
    j: &nalgebra::DMatrix<f64>,
    w: &[f64],
    m: usize,
    h: &mut OMatrix<f64, D, D>,
) where
    DefaultAllocator: Allocator<D, D>,
{
    let n = h.nrows();
    for a in 0..n {
        for b in a..n {
            let mut s = 0.0;
            for i in 0..m {
                s += j[(i, a)] * w[i] * j[(i, b)];
            }
            h[(a, b)] = s;
            h[(b, a)] = s;
        }
    }
}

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
