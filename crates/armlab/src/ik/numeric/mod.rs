//! Numeric inverse kinematics: the toolbox's `inverseKinematics` with BFGS gradient projection
//! (the default) and error-damped Levenberg-Marquardt.
//!
//! A [`NumericSolver`] owns a share of one [`Model`] (`Arc<Model>`) and every buffer it needs
//! (its own FK along the body's path, the inverse Hessian, the Jacobians, the random-restart
//! generator), so that [`IkSolver::solve_into`] allocates nothing. Robots with 6, 7 or 8
//! configuration entries (a 6- or 7-joint arm, the latter alone or with one gripper joint)
//! run on fixed-size matrices; other sizes on matrices of the model's size; all are allocated
//! once in [`NumericSolver::new`]. It answers through the one [`IkSolver`] trait.
//!
//! # What a solve does
//!
//! 1. Checks the input: the body (not the base, of this model), the target (finite, rigid),
//!    the weights (finite, non-negative, not all zero) and the initial guess (length, finite).
//! 2. Clamps an initial guess outside the limits into them when `enforce_joint_limits` is set,
//!    and says so in the solution's `warnings`.
//! 3. Runs the algorithm from the initial guess. Only joints on the path from the body to the
//!    base move; every other joint keeps its initial value. With limits enforced, a revolute
//!    joint whose limits span a full turn (at least `2 pi -` [`FULL_TURN_SLACK`]) is searched
//!    as continuous (armlab's addition: the toolbox holds it on its bound, where a run from
//!    q = 0 often ends at a KKT point of the bounds that is no minimum of the arm's error), and
//!    each run's answer is turned by whole turns to the equivalent within the limits nearest
//!    the initial guess (the same pose, and no jump of a turn where the limits span more than
//!    one; a value in the gap of limits a little short of a full turn is clamped, and its error
//!    re-computed).
//! 4. While the best `PoseErrorNorm` is not below `SolutionTolerance` and restarts are allowed,
//!    restarts from a random configuration: uniform within finite limits; for a joint with an
//!    infinite limit, uniform in a window of width `2 pi` centred on the initial guess (shifted
//!    against a finite bound), so continuous joints never overflow. The stream is ChaCha8 seeded
//!    by `params.seed` at the start of every solve: the same inputs give the same answer.
//!    Restarts share `max_iterations` and `max_time`; a run that hits either limit ends the solve.
//!    A run that stops (other than on a budget) with `PoseErrorNorm` below
//!    [`POLISH_BELOW`] but above the tolerance is first polished by at most
//!    [`POLISH_ITERATIONS`] error-damped Gauss-Newton iterations (LM with bias [`POLISH_BIAS`]),
//!    counted in `iterations`. This is armlab's addition to the toolbox's method: near a wrist
//!    singularity the toolbox's exits (`|H g| < GradientTolerance` for BFGS, a damping bias of
//!    0.0025 for LM) stop a few micro-radians short of a solution that exists, and every random
//!    restart would stop there again. A run on a problem that is not redundant (no more
//!    variables than non-zero weights) also hands over to the polish, for at most
//!    [`HANDOVER_ITERATIONS`], as soon as its `PoseErrorNorm` is below [`HANDOVER_BELOW`]
//!    (BFGS, no bound active) or [`LM_HANDOVER_BELOW`] (LM, no variable on a bound), and
//!    resumes, without a handover, from the polished point if the polish does not reach the
//!    tolerance: BFGS's local convergence from `H = I`, and LM's with its bias of 0.0025, are
//!    slow where Gauss-Newton's is quadratic. A BFGS run on a redundant problem hands over
//!    below [`REDUNDANT_HANDOVER_BELOW`], drops a bound as soon as the gradient points into
//!    the box ([`REDUNDANT_RELEASE`]) and starts with a step of at most
//!    [`REDUNDANT_FIRST_STEP`]; LM on a redundant problem does not hand over.
//! 5. Returns the best configuration seen, with `status` `success` only if its
//!    `PoseErrorNorm < SolutionTolerance`.
//!
//! The pose error, cost and gradient are in the private module `cost`
//! (`e = [log(R_d R^T); p_d - p]`, the exact gradient through the inverse right Jacobian of
//! SO(3)), an [`Objective`](crate::ik::optim::Objective) of the optimisation core (the private
//! module `core`); the algorithms and the restart loop are the core's, written once for every
//! solver ([`optim::bfgs`](crate::ik::optim::bfgs): the toolbox's method step by step, Armijo
//! constants [`ARMIJO_BETA`] and [`ARMIJO_SIGMA`]; [`optim::lm`](crate::ik::optim::lm);
//! [`optim::solve`](crate::ik::optim::solve)). This module sets them for the pose problem: the
//! bounds, the handover thresholds and BFGS's rules on a redundant problem. Besides the polish, LM differs from the
//! toolbox in three documented ways: the bias is divided by 2.5 after an accepted step (never
//! below `DampingBias`), a joint on a bound that the step pushes outwards is held for that
//! iteration, and a run whose cost does not halve within 50 iterations ends with flag 5. BFGS
//! has the same stall test (the toolbox's BFGS has none).
//!
//! ```
//! use armlab::ik::{Algorithm, IkParams, IkSolver, IkStatus, NumericSolver, Weights};
//! let model = std::sync::Arc::new(armlab::robots::mover6().unwrap().compile().unwrap());
//! let body = model.frame("link6").unwrap();
//! // A reachable target: the pose of a known configuration.
//! let q_true = [0.3, 0.2, -0.4, 0.5, 0.6, -0.7];
//! let mut ws = model.workspace();
//! let target = *model.forward_kinematics(&mut ws, &q_true).unwrap().pose(body);
//! let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs()).unwrap();
//! let home = model.home_configuration();
//! let sol = ik.solve(body, &target, &Weights::ONES, &home).unwrap();
//! assert_eq!(sol.report.status, IkStatus::Success);
//! assert!(sol.report.pose_error_norm < 1e-6);
//! ```

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

mod core;
pub(crate) mod cost;
mod path;

pub use crate::ik::optim::{
    ARMIJO_BETA, ARMIJO_SIGMA, POLISH_BELOW, POLISH_BIAS, POLISH_ITERATIONS, TOOLBOX_RELEASE,
};

use self::core::Core;
use self::cost::Evaluator;
use super::optim::{self, Evaluation, Method, Restarts};
use super::{
    check_solve_input, IkParams, IkReport, IkSolution, IkSolver, IkWarning, SolverChoice, Weights,
};
use crate::error::{Error, Result};
use crate::model::{FrameId, Model, QSource};
use crate::spatial::Pose;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, Dyn, U6, U7, U8};
use std::f64::consts::PI;
use std::sync::Arc;
use std::time::Instant;

/// A BFGS run hands over to the polish once `PoseErrorNorm` is below this with no bound
/// active, unless the problem is redundant (more variables than non-zero weights). Median and
/// mean BFGS iterations on the peer-bench kit's Mover6 poses from q = 0 (a polish of at most
/// [`HANDOVER_ITERATIONS`]): no handover 41 / 46.5, 0.2: 20 / 23.9, 0.4: 16 / 20.4; on the
/// UR5 34 / 44.6 without, 16 / 35.1 with 0.4. A redundant problem has its own threshold,
/// [`REDUNDANT_HANDOVER_BELOW`].
pub const HANDOVER_BELOW: f64 = 0.4;
/// Iterations the polish after a handover may take at most before the run resumes (the
/// Mover6's mean iterations with at most 10: 29.3, 20: 24.9, 40: 20.4, 200: 19.7; the UR5's
/// 34.0, 34.4, 35.1, 46.8).
pub const HANDOVER_ITERATIONS: usize = 40;
/// The handover threshold of a BFGS run on a redundant problem (more variables than non-zero
/// weights, e.g. a 7-joint arm and a full pose). With the toolbox's bound release every
/// threshold tried cost iterations and success on the Panda; with [`REDUNDANT_RELEASE`] (and
/// before [`REDUNDANT_FIRST_STEP`]), on the Panda (example-robot-data, the peer-bench kit's
/// protocol, first 3000 poses) median / mean iterations: none 60 / 94.2, 0.01 55 / 89.9, 0.05
/// 52 / 87.9, 0.2 49 / 86.3, 0.4 46 / 86.3 with a longer tail (mean time up by 15 %), 1.0 one
/// failure. With everything in place (10,000 poses, the best of 3 timings per pose), no
/// handover against 0.2: median 30.7 -> 25.3 us, the mean unchanged (46 us): the polish of
/// the handovers that fail (a quarter of them) costs what the others save.
pub const REDUNDANT_HANDOVER_BELOW: f64 = 0.2;
/// armlab's rule on a redundant problem: BFGS drops the active bound with the largest positive
/// multiplier (the gradient points into the box) at once, whatever `|H g|`. With the toolbox's
/// factor of 2 a bound reached early (a random start, or q = 0 clamped onto the Panda's joint 4
/// bound, where the arm is stretched out) is kept until the run has nearly converged on it:
/// on the Panda 58 % of BFGS's first runs ended at such a point of the bounds with
/// `PoseErrorNorm` 0.01 to 0.8, and 60 % of random restarts did. Factor 2 / 1 / 0.5 / 0: first
/// runs that succeed 42.5 / 48.2 / 54.7 / 57.5 % (first 3000 poses), median iterations of a
/// solve 84 / 75 / 63 / 60. On a problem that is not redundant (the Mover6 with its driver
/// limits) a factor of 0 lost 6 of 10,000 solves (99.99 -> 99.93 %), so those keep the
/// toolbox's rule.
pub const REDUNDANT_RELEASE: f64 = 0.0;
/// On a redundant problem, BFGS's first `H = I` is scaled so that its first step, `-H g`,
/// moves no free variable by more than this (radians for a revolute joint): from `H = I` a
/// gradient of 2 (the Panda at q = 0) is a first step of 2 rad, which lands joints on their
/// bounds. On the Panda's 10,000 poses (with [`REDUNDANT_RELEASE`] and
/// [`REDUNDANT_HANDOVER_BELOW`]): no cap: median / mean iterations 49 / 88.1, 10,307 random
/// restarts; 0.5: 41 / 79.6, 6502; 1.0: 39 / 76.8, 6731; 1.5: 37 / 74.7, 6729. On problems
/// that are not redundant a cap of 1 did not pay: mean iterations on the kit's Mover6 poses
/// 20.4 -> 21.4, UR5 35.1 -> 35.5, the Mover6 with its driver limits 54.5 -> 51.6 but 2 more
/// failures in 10,000 (99.99 -> 99.97 %); it is not applied there.
pub const REDUNDANT_FIRST_STEP: f64 = 1.5;
/// [`HANDOVER_BELOW`] for Levenberg-Marquardt (its own steps are Gauss-Newton's, damped by
/// `f + DampingBias`: only the bias of 0.0025 slows it near a solution). Median and mean LM
/// iterations without / with 0.05 (0.4): the kit's Mover6 poses from q = 0 27 / 60.5 -> 16 /
/// 21.8 (15 / 21.7); the UR5 24 / 60.8 -> 17 / 34.4 (16 / 37.2); the Mover6 with its driver
/// limits from home 34 / 99.8 -> 11 / 46.8 (11 / 50.9), success 99.90 -> 99.92 % (99.90 %).
pub const LM_HANDOVER_BELOW: f64 = 0.05;

/// The dimension-specific buffers: fixed sizes for 6, 7 and 8 configuration entries (on the
/// Panda, 7 joints and a finger, fixed 8x8 matrices took the median solve from 24.6 to 20.9 us
/// and the mean from 47.0 to 39.2 us against dynamic ones, the same iterations), dynamic
/// otherwise.
#[derive(Debug)]
enum Engine {
    Six(Box<Core<U6>>),
    Seven(Box<Core<U7>>),
    Eight(Box<Core<U8>>),
    Any(Box<Core<Dyn>>),
}

/// `$body` with `$c` bound to the engine's core, whatever its dimension (the cores are generic
/// over it, so the code is the same for each).
macro_rules! with_core {
    ($engine:expr, $c:ident => $body:expr) => {
        match $engine {
            Engine::Six($c) => $body,
            Engine::Seven($c) => $body,
            Engine::Eight($c) => $body,
            Engine::Any($c) => $body,
        }
    };
}

/// A numeric IK solver for one model: the toolbox's `inverseKinematics` object with
/// `SolverAlgorithm` `BFGSGradientProjection` or `LevenbergMarquardt`.
///
/// Build once, solve many times through [`IkSolver`]: [`IkSolver::solve_into`] allocates
/// nothing.
#[derive(Debug)]
pub struct NumericSolver {
    model: Arc<Model>,
    method: Method,
    params: IkParams,
    eval: Evaluator,
    engine: Engine,
    q_init: Vec<f64>,
    best: Vec<f64>,
    path_body: usize,
}

impl NumericSolver {
    /// A solver for `model` with `method` (a [`Method`], or an
    /// [`Algorithm`](crate::ik::Algorithm) other than `Analytic`) and `params` (use
    /// [`IkParams::for_algorithm`] for the toolbox's defaults). Fails on a model without moving
    /// joints, on a negative or non-finite tolerance, or on
    /// [`Algorithm::Analytic`](crate::ik::Algorithm::Analytic) (that is
    /// [`AnalyticSolver`](crate::ik::AnalyticSolver)). [`new_solver`](crate::ik::new_solver)
    /// builds this solver for [`SolverKind::Numeric`](crate::ik::SolverKind::Numeric).
    pub fn new<M>(model: impl Into<Arc<Model>>, method: M, params: IkParams) -> Result<Self>
    where
        M: TryInto<Method>,
        Error: From<M::Error>,
    {
        let model = model.into();
        let method = method.try_into()?;
        params.check()?;
        let n = model.nq();
        if n == 0 {
            return Err(Error::NoMovingJoints("inverse kinematics"));
        }
        let engine = match n {
            6 => Engine::Six(Box::new(Core::new(U6))),
            7 => Engine::Seven(Box::new(Core::new(U7))),
            8 => Engine::Eight(Box::new(Core::new(U8))),
            _ => Engine::Any(Box::new(Core::new(Dyn(n)))),
        };
        let path = path::PathFk::new(&model);
        Ok(NumericSolver {
            model,
            method,
            params,
            eval: Evaluator {
                path,
                body: usize::MAX,
                r_d: nalgebra::Matrix3::identity(),
                p_d: nalgebra::Vector3::zeros(),
                w: [1.0; 6],
            },
            engine,
            q_init: vec![0.0; n],
            best: vec![0.0; n],
            path_body: usize::MAX,
        })
    }

    /// A solver with the toolbox's defaults for `method` (a [`Method`], or an
    /// [`Algorithm`](crate::ik::Algorithm) other than `Analytic`).
    pub fn with_defaults<M>(model: impl Into<Arc<Model>>, method: M) -> Result<Self>
    where
        M: TryInto<Method>,
        Error: From<M::Error>,
    {
        let method = method.try_into()?;
        Self::new::<Method>(model, method, IkParams::for_algorithm(method))
    }

    /// Marks the variables that move `body` (its path to the base, mimic sources included).
    fn mark_path(&mut self, body: usize) -> Result<()> {
        let model = &*self.model;
        let (movable, periodic) =
            with_core!(&mut self.engine, c => (&mut c.b.movable, &mut c.periodic));
        movable.iter_mut().for_each(|m| *m = false);
        periodic.iter_mut().for_each(|m| *m = true);
        let mut i = body;
        while i != 0 {
            let revolute = matches!(model.motion[i], crate::model::Motion::Revolute(_));
            match model.qsrc[i] {
                QSource::Index(k) => {
                    movable[k] = true;
                    periodic[k] &= revolute;
                }
                QSource::Mimic { index: k, mult, .. } => {
                    movable[k] = true;
                    periodic[k] &= revolute && mult == mult.round();
                }
                QSource::None => {}
            }
            i = model.parent[i];
        }
        for (p, m) in periodic.iter_mut().zip(movable.iter()) {
            *p &= *m;
        }
        if !movable.iter().any(|m| *m) {
            return Err(Error::NoMovingJointToBody {
                body: model.names[body].clone(),
                base: model.base_name().to_string(),
            });
        }
        self.eval.path.build(model, body);
        self.path_body = body;
        Ok(())
    }
}

impl IkSolver for NumericSolver {
    fn model(&self) -> &Arc<Model> {
        &self.model
    }

    fn choice(&self) -> SolverChoice {
        SolverChoice::numeric(self.method)
    }

    fn params(&self) -> &IkParams {
        &self.params
    }

    fn set_params(&mut self, params: IkParams) -> Result<()> {
        params.check()?;
        self.params = params;
        Ok(())
    }

    /// Allocates nothing once `out` has its size (except for the message of an error).
    fn solve_into(
        &mut self,
        body: FrameId,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
        out: &mut IkSolution,
    ) -> Result<()> {
        let model = &*self.model;
        let n = model.nq();
        // --- input checks -------------------------------------------------------------
        let weights = check_solve_input(model, body, target, weights, q0)?;
        if self.path_body != body.0 {
            self.mark_path(body.0)?;
        }
        out.reset(n);

        // --- setup ----------------------------------------------------------------------
        let model = &*self.model;
        let enforce = self.params.enforce_joint_limits;
        for k in 0..n {
            let (lo, hi) = (model.lower[k], model.upper[k]);
            let v = q0[k];
            self.q_init[k] = if enforce && (v < lo || v > hi) {
                let c = v.clamp(lo, hi);
                out.warnings.push(IkWarning::InitialGuessClamped {
                    index: k,
                    given: v,
                    clamped: c,
                });
                c
            } else {
                v
            };
        }
        self.eval.body = body.0;
        self.eval.r_d = *target.rotation.matrix();
        self.eval.p_d = target.translation.vector;
        self.eval.w = weights.0;
        let start = Instant::now();
        out.report = with_core!(&mut self.engine, c => solve_generic(
            c,
            model,
            &mut self.eval,
            &self.params,
            self.method,
            &self.q_init,
            &mut self.best,
            start,
        ));
        out.config.copy_from_slice(&self.best);
        Ok(())
    }
}

/// How much less than a full turn the limits of a revolute joint may span for the search to
/// treat the joint as continuous (see the module's step 3): limits written `+-3.1416`,
/// `+-3.14159` or `+-3.1415` all count as a full turn.
pub const FULL_TURN_SLACK: f64 = 1e-3;

/// Turns every variable that the search treats as continuous (its bounds are infinite in `c`
/// but finite in the model) by whole turns to the equivalent within its limits nearest the
/// initial guess (`q_init`, taken within the limits): the same pose, and no jump of a turn
/// from the guess where the limits span more than one (a UR arm's `+-2 pi`). A value in the
/// gap of limits that span a little less than a full turn is clamped. True if any variable
/// moved.
fn wrap_into_limits<D: Dim>(
    c: &mut optim::Buffers<D>,
    periodic: &[bool],
    model: &Model,
    q_init: &[f64],
) -> bool
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let mut moved = false;
    for k in 0..c.x.nrows() {
        let (lo, hi) = (model.lower[k], model.upper[k]);
        let x = c.x[k];
        if periodic[k] && c.lo[k] == f64::NEG_INFINITY && lo.is_finite() && hi.is_finite() {
            // `fit_limits` rounds exactly for |x - reference| < 1e15; x comes from a run's
            // steps and the reference is within the (finite) limits.
            let reference = q_init[k].clamp(lo, hi);
            let v = if (x - reference).abs() < 1e15 {
                let (v, inside) = crate::ik::analytic::fit_limits(x, lo, hi, reference);
                if inside {
                    v
                } else {
                    v.clamp(lo, hi)
                }
            } else {
                x.clamp(lo, hi)
            };
            if v != x {
                c.x[k] = v;
                moved = true;
            }
        }
    }
    moved
}

/// One solve on the engine of dimension `D`: the bounds (continuous joints searched without
/// theirs), the handover and BFGS settings for this problem, then the optimisation core's
/// restart loop with the pose objective.
#[allow(clippy::too_many_arguments)]
fn solve_generic<D: Dim>(
    c: &mut Core<D>,
    model: &Model,
    ev: &mut Evaluator,
    p: &IkParams,
    method: Method,
    q_init: &[f64],
    best: &mut [f64],
    start: Instant,
) -> IkReport
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    let n = q_init.len();
    // Whether some joint is searched as continuous (a full turn of limits).
    let mut turns = false;
    {
        let b = &mut c.b;
        for k in 0..n {
            let (lo, hi) = (model.lower[k], model.upper[k]);
            if p.enforce_joint_limits && c.periodic[k] && hi - lo >= 2.0 * PI - FULL_TURN_SLACK {
                b.lo[k] = f64::NEG_INFINITY;
                b.hi[k] = f64::INFINITY;
                turns = true;
            } else if p.enforce_joint_limits {
                b.lo[k] = lo;
                b.hi[k] = hi;
            } else {
                b.lo[k] = f64::NEG_INFINITY;
                b.hi[k] = f64::INFINITY;
            }
        }
    }
    // The handover to the polish (a problem that is not redundant).
    let b = &mut c.b;
    let variables = (0..n)
        .filter(|&k| b.movable[k] && b.lo[k] < b.hi[k])
        .count();
    let weighted = ev.w.iter().filter(|w| **w > 0.0).count();
    let redundant = variables > weighted;
    let handover = match (redundant, method) {
        (true, Method::LevenbergMarquardt) => 0.0,
        (true, Method::Bfgs) => REDUNDANT_HANDOVER_BELOW,
        (false, Method::LevenbergMarquardt) => LM_HANDOVER_BELOW,
        (false, Method::Bfgs) => HANDOVER_BELOW,
    };
    // BFGS's active set and first step on a redundant problem (armlab's choices).
    if redundant {
        b.release_factor = REDUNDANT_RELEASE;
        b.first_step_max = REDUNDANT_FIRST_STEP;
    } else {
        b.release_factor = TOOLBOX_RELEASE;
        b.first_step_max = f64::INFINITY;
    }
    let (b, mut obj, periodic) = c.parts(ev);
    let restarts = Restarts {
        method,
        start: q_init,
        handover_below: handover,
        handover_iterations: HANDOVER_ITERATIONS,
        started: start,
    };
    // Restarts within the model's limits (or a 2 pi window about the guess).
    let window = |_: &optim::Buffers<D>, k: usize| {
        optim::restart_window(model.lower[k], model.upper[k], q_init[k])
    };
    // Continuous joints back into their limits: the same pose up to rounding, unless a joint
    // was clamped into its limits.
    let after_run = |b: &mut optim::Buffers<D>, obj: &mut core::PoseObjective<'_, D>| {
        (turns && wrap_into_limits(b, periodic, model, q_init))
            .then(|| obj.ev.eval(b.x.as_slice()).norm())
    };
    optim::solve(b, &mut obj, p, &restarts, best, window, after_run)
}
