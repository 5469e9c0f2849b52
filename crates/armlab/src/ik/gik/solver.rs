//! The generalized IK solver: weighted nonlinear least squares of every constraint's dead-zone
//! residual, by BFGS gradient projection or Levenberg-Marquardt inside box bounds, with seeded
//! random restarts.

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

use super::residuals::{resolve, Term};
use super::{Constraint, ConstraintKind, ConstraintViolation, ConstraintViolations};
use crate::error::{join_names, Error, Result};
use crate::ik::numeric::{
    restart_window, StallTest, ARMIJO_BETA, ARMIJO_SIGMA, POLISH_BELOW, POLISH_BIAS,
    POLISH_ITERATIONS,
};
use crate::ik::{
    check_target, Algorithm, ExitFlag, IkParams, IkReport, IkSolution, IkSolver, IkStatus,
    IkWarning, Weights,
};
use crate::model::{FrameId, JacobianFrame, Model, QSource, Workspace};
use crate::spatial::Pose;
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

/// Iterations between two clock reads.
const CLOCK_EVERY: usize = 4;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Var {
    Free,
    AtLower,
    AtUpper,
    Frozen,
}

/// Cost and norm at one configuration.
#[derive(Debug, Clone, Copy)]
struct Eval {
    /// `f = 1/2 sum w_i r_i^2`.
    f: f64,
    /// `|W r|`.
    norm: f64,
}

/// The resolved constraints and what evaluating them needs.
#[derive(Debug)]
struct Problem {
    model: Arc<Model>,
    ws: Workspace,
    terms: Vec<Term>,
    kinds: Vec<ConstraintKind>,
    offsets: Vec<usize>,
    /// Residual rows in use (`r`, `w`, `jm` have at least this many; the rest stay zero).
    m: usize,
    r: DVector<f64>,
    w: DVector<f64>,
    jm: DMatrix<f64>,
    je: Matrix6xX<f64>,
    jr: Matrix6xX<f64>,
    /// Intersection of every JointBounds (`+-inf` without one).
    jb_lo: Vec<f64>,
    jb_hi: Vec<f64>,
    /// Variables that move some constrained frame.
    movable: Vec<bool>,
}

impl Problem {
    /// Residuals (and with `jac` their Jacobian) at `x`.
    fn eval(&mut self, x: &[f64], jac: bool) -> Eval {
        let Problem {
            model,
            ws,
            terms,
            offsets,
            r,
            w,
            jm,
            je,
            jr,
            ..
        } = self;
        model.fk_unchecked(ws, x);
        let n = x.len();
        let (mut e_frame, mut r_frame) = (usize::MAX, usize::MAX);
        for (t, &off) in terms.iter().zip(offsets.iter()) {
            let k = t.rows();
            let Some((ee, rf)) = t.frames() else {
                continue;
            };
            let rs = &mut r.as_mut_slice()[off..off + k];
            let wsl = &mut w.as_mut_slice()[off..off + k];
            if !jac {
                t.eval(&ws.poses, rs, wsl, None);
                continue;
            }
            let (mut ae, mut ar) = (Matrix6::zeros(), Matrix6::zeros());
            t.eval(&ws.poses, rs, wsl, Some((&mut ae, &mut ar)));
            if ee != e_frame {
                model.jacobian_unchecked(ws, ee, JacobianFrame::Base);
                je.copy_from(&ws.jac);
                e_frame = ee;
            }
            let with_ref = rf != 0;
            if with_ref && rf != r_frame {
                model.jacobian_unchecked(ws, rf, JacobianFrame::Base);
                jr.copy_from(&ws.jac);
                r_frame = rf;
            }
            for i in 0..k {
                for j in 0..n {
                    let mut s = 0.0;
                    for l in 0..6 {
                        s += ae[(i, l)] * je[(l, j)];
                        if with_ref {
                            s += ar[(i, l)] * jr[(l, j)];
                        }
                    }
                    jm[(off + i, j)] = s;
                }
            }
        }
        let (mut f, mut n2) = (0.0, 0.0);
        for i in 0..self.m {
            let wr = self.w[i] * self.r[i];
            f += wr * self.r[i];
            n2 += wr * wr;
        }
        Eval {
            f: 0.5 * f,
            norm: n2.sqrt(),
        }
    }

    /// `g = J^T W r` of the last evaluation with `jac`; frozen variables get 0.
    fn gradient(&self, state: &[Var], g: &mut DVector<f64>) {
        for j in 0..g.len() {
            g[j] = if state[j] == Var::Frozen {
                0.0
            } else {
                (0..self.m)
                    .map(|i| self.jm[(i, j)] * self.w[i] * self.r[i])
                    .sum()
            };
        }
    }

    /// Marks the variables on the paths of every constrained frame.
    fn mark_movable(&mut self) {
        let model = &*self.model;
        self.movable.iter_mut().for_each(|m| *m = false);
        for t in &self.terms {
            let Some((ee, rf)) = t.frames() else { continue };
            for start in [ee, rf] {
                let mut i = start;
                while i != 0 {
                    match model.qsrc[i] {
                        QSource::Index(k) | QSource::Mimic { index: k, .. } => {
                            self.movable[k] = true
                        }
                        QSource::None => {}
                    }
                    i = model.parent[i];
                }
            }
        }
    }

    /// Row offsets and the row count; grows the buffers if needed (not in the solve loop).
    fn layout(&mut self) {
        self.offsets.clear();
        let mut m = 0;
        for t in &self.terms {
            self.offsets.push(m);
            m += t.rows();
        }
        let n = self.model.nq();
        if m > self.r.len() {
            self.r = DVector::zeros(m);
            self.w = DVector::zeros(m);
            self.jm = DMatrix::zeros(m, n);
        }
        self.r.fill(0.0);
        self.w.fill(0.0);
        self.jm.fill(0.0);
        self.m = m;
    }
}

/// The algorithm's buffers.
#[derive(Debug)]
struct State {
    h: DMatrix<f64>,
    x: DVector<f64>,
    x_new: DVector<f64>,
    g: DVector<f64>,
    g_new: DVector<f64>,
    s: DVector<f64>,
    y: DVector<f64>,
    hy: DVector<f64>,
    lo: DVector<f64>,
    hi: DVector<f64>,
    state: Vec<Var>,
}

impl State {
    fn new(n: usize) -> Self {
        let v = || DVector::zeros(n);
        State {
            h: DMatrix::identity(n, n),
            x: v(),
            x_new: v(),
            g: v(),
            g_new: v(),
            s: v(),
            y: v(),
            hy: v(),
            lo: v(),
            hi: v(),
            state: vec![Var::Free; n],
        }
    }

    fn classify(&mut self, movable: &[bool]) {
        for i in 0..self.x.len() {
            self.state[i] = if !movable[i] || self.lo[i] >= self.hi[i] {
                Var::Frozen
            } else if self.x[i] <= self.lo[i] {
                Var::AtLower
            } else if self.x[i] >= self.hi[i] {
                Var::AtUpper
            } else {
                Var::Free
            };
        }
    }

    /// `H -= H e_i e_i^T H / H_ii`, then exact zeros in row and column `i`.
    fn project_out(&mut self, i: usize) {
        let n = self.h.nrows();
        let hii = self.h[(i, i)];
        if hii > 0.0 {
            for k in 0..n {
                self.hy[k] = self.h[(k, i)];
            }
            self.h.ger(-1.0 / hii, &self.hy, &self.hy, 1.0);
        }
        for k in 0..n {
            self.h[(k, i)] = 0.0;
            self.h[(i, k)] = 0.0;
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Budget {
    max_iterations: usize,
    deadline: Option<Instant>,
}

impl Budget {
    fn stop_reason(&self, iterations: usize) -> Option<ExitFlag> {
        if iterations >= self.max_iterations {
            Some(ExitFlag::IterationLimitExceeded)
        } else if iterations % CLOCK_EVERY == 0
            && self.deadline.is_some_and(|d| Instant::now() >= d)
        {
            Some(ExitFlag::TimeLimitExceeded)
        } else {
            None
        }
    }
}

/// One BFGS gradient-projection run from `st.x` (the numeric solver's method on this cost).
fn run_bfgs(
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
fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    crate::ik::numeric::cholesky_solve(a, b)
}

/// One error-damped LM run from `st.x` (the numeric solver's method on this cost).
fn run_lm(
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

/// Generalized inverse kinematics for one model: the toolbox's
/// `generalizedInverseKinematics` object.
///
/// Build once with [`GikSolver::new`], give it constraints with
/// [`set_constraints`](Self::set_constraints) (checked, resolved and sized there), then solve as
/// often as needed with [`solve_constraints_into`](Self::solve_constraints_into), which
/// allocates nothing once its outputs have their size. It is also an [`IkSolver`]: a pose goal
/// through the trait is one [`PoseTarget`](super::PoseTarget) with the trait's six weights and
/// zero tolerances, so its cost and `PoseErrorNorm` are the numeric solver's (that call replaces
/// the constraints set before).
///
/// ```
/// use armlab::ik::gik::{Aiming, CartesianBounds, GikSolver};
/// use armlab::ik::{Algorithm, IkParams, IkStatus};
/// let model = std::sync::Arc::new(armlab::robots::mover6()?.compile()?);
/// let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs())?;
/// let mut aim = Aiming::new("link6");
/// aim.target_point = [0.6, 0.0, 0.1];
/// aim.angular_tolerance = 0.01;
/// let mut boxed = CartesianBounds::new("link6");
/// boxed.bounds = [[0.2, 0.3], [-0.1, 0.1], [0.3, 0.5]];
/// let (sol, violations) =
///     gik.solve_constraints(&[aim.into(), boxed.into()], &model.home_configuration())?;
/// assert_eq!(sol.report.status, IkStatus::Success);
/// assert!(violations.max() < 1e-6);
/// # Ok::<(), armlab::Error>(())
/// ```
#[derive(Debug)]
pub struct GikSolver {
    algorithm: Algorithm,
    params: IkParams,
    pb: Problem,
    st: State,
    q_init: Vec<f64>,
    best: Vec<f64>,
}

impl GikSolver {
    /// A solver for `model` with `algorithm` ([`Algorithm::Bfgs`] or
    /// [`Algorithm::LevenbergMarquardt`]) and `params` (the numeric solver's; use
    /// [`IkParams::for_algorithm`] for the toolbox's defaults). Fails on a model without moving
    /// joints, bad parameters or [`Algorithm::Analytic`].
    pub fn new(
        model: impl Into<Arc<Model>>,
        algorithm: Algorithm,
        params: IkParams,
    ) -> Result<Self> {
        let model = model.into();
        params.check()?;
        if algorithm == Algorithm::Analytic {
            return Err(Error::NotNumeric);
        }
        let n = model.nq();
        if n == 0 {
            return Err(Error::NoMovingJoints("generalized inverse kinematics"));
        }
        let ws = model.workspace();
        let pb = Problem {
            ws,
            terms: Vec::with_capacity(4),
            kinds: Vec::with_capacity(4),
            offsets: Vec::with_capacity(4),
            m: 0,
            r: DVector::zeros(6),
            w: DVector::zeros(6),
            jm: DMatrix::zeros(6, n),
            je: Matrix6xX::zeros(n),
            jr: Matrix6xX::zeros(n),
            jb_lo: vec![f64::NEG_INFINITY; n],
            jb_hi: vec![f64::INFINITY; n],
            movable: vec![false; n],
            model,
        };
        Ok(GikSolver {
            algorithm,
            params,
            pb,
            st: State::new(n),
            q_init: vec![0.0; n],
            best: vec![0.0; n],
        })
    }

    /// Checks `constraints` against the model, resolves their bodies and sizes the buffers
    /// (the toolbox's `ConstraintInputs` and the constraint objects, set at once).
    ///
    /// Errors name the constraint's index and field ([`Error::BadConstraint`]): an unknown
    /// body, the base as an end effector, a non-finite target, a non-rigid transform, a negative
    /// tolerance or weight, bounds with `min > max` or NaN, a joint-bounds table of the wrong
    /// shape or outside the model's limits; an empty list is [`Error::NoConstraints`].
    pub fn set_constraints(&mut self, constraints: &[Constraint]) -> Result<()> {
        if constraints.is_empty() {
            return Err(Error::NoConstraints);
        }
        let model = self.pb.model.clone();
        let n = model.nq();
        let mut terms = Vec::with_capacity(constraints.len());
        let mut jb_lo = vec![f64::NEG_INFINITY; n];
        let mut jb_hi = vec![f64::INFINITY; n];
        let names = model.config_joint_names();
        for (index, c) in constraints.iter().enumerate() {
            let t = resolve(&model, index, c)?;
            if let Term::Joints { lo, hi } = &t {
                for k in 0..n {
                    jb_lo[k] = jb_lo[k].max(lo[k]);
                    jb_hi[k] = jb_hi[k].min(hi[k]);
                    let (ml, mu) = (model.lower[k], model.upper[k]);
                    if jb_lo[k] > jb_hi[k] || jb_lo[k] > mu || jb_hi[k] < ml {
                        return Err(Error::BadConstraint {
                            index,
                            kind: c.kind().as_str(),
                            field: "bounds",
                            reason: format!(
                                "joint '{}': [{}, {}] leaves nothing of the other joint bounds and the joint's limits [{ml}, {mu}]",
                                names[k], lo[k], hi[k]
                            ),
                        });
                    }
                }
            }
            terms.push(t);
        }
        self.pb.kinds = constraints.iter().map(|c| c.kind()).collect();
        self.pb.terms = terms;
        self.pb.jb_lo = jb_lo;
        self.pb.jb_hi = jb_hi;
        self.pb.offsets = Vec::with_capacity(constraints.len());
        self.pb.layout();
        self.pb.mark_movable();
        Ok(())
    }

    /// [`set_constraints`](Self::set_constraints), then
    /// [`solve_constraints_into`](Self::solve_constraints_into) into new outputs: the toolbox's
    /// `[q, info] = gik(initialGuess, constraints...)`.
    pub fn solve_constraints(
        &mut self,
        constraints: &[Constraint],
        q0: &[f64],
    ) -> Result<(IkSolution, ConstraintViolations)> {
        self.set_constraints(constraints)?;
        let mut out = IkSolution::new(self.pb.model.nq());
        let mut v = ConstraintViolations::with_capacity(constraints.len());
        self.solve_constraints_into(q0, &mut out, &mut v)?;
        Ok((out, v))
    }

    /// Solves the constraints set last from the initial guess `q0` (`nq` finite values): the
    /// configuration and report into `out`, every constraint's violation into `violations`.
    ///
    /// The report's `pose_error_norm` is the **total weighted violation norm**
    /// `|W r| = sqrt(sum_i (w_i r_i)^2)` over every residual row of every constraint (for a
    /// single pose target with zero tolerances, the toolbox's `PoseErrorNorm`); `status` is
    /// `success` when it is below `SolutionTolerance`. Joint bounds are box bounds, met by
    /// construction. Allocates nothing once `out` and `violations` have their size.
    pub fn solve_constraints_into(
        &mut self,
        q0: &[f64],
        out: &mut IkSolution,
        violations: &mut ConstraintViolations,
    ) -> Result<()> {
        if self.pb.terms.is_empty() {
            return Err(Error::NoConstraints);
        }
        let model = self.pb.model.clone();
        model.check_config(q0)?;
        out.reset(model.nq());
        self.run(q0, out);
        // Violations at the answer.
        self.pb.eval(&self.best, false);
        violations.entries.clear();
        for ((t, &off), &kind) in self
            .pb
            .terms
            .iter()
            .zip(self.pb.offsets.iter())
            .zip(self.pb.kinds.iter())
        {
            let k = t.rows();
            violations.entries.push(ConstraintViolation {
                kind,
                violation: t.violation(&self.pb.r.as_slice()[off..off + k], &self.best),
            });
        }
        Ok(())
    }

    /// The box, the initial guess (clamped, with warnings), the restart loop.
    fn run(&mut self, q0: &[f64], out: &mut IkSolution) {
        let model = self.pb.model.clone();
        let n = model.nq();
        let p = &self.params;
        for k in 0..n {
            let (mut lo, mut hi) = (self.pb.jb_lo[k], self.pb.jb_hi[k]);
            if p.enforce_joint_limits {
                lo = lo.max(model.lower[k]);
                hi = hi.min(model.upper[k]);
            }
            self.st.lo[k] = lo;
            self.st.hi[k] = hi;
            let v = q0[k];
            self.q_init[k] = if v < lo || v > hi {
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
            self.st.x[k] = self.q_init[k];
        }
        let start = Instant::now();
        let deadline = start.checked_add(p.max_time);
        let polish = IkParams {
            gradient_tolerance: 0.0,
            error_change_tolerance: 0.0,
            damping_bias: POLISH_BIAS,
            use_error_damping: true,
            ..p.clone()
        };
        let run = match self.algorithm {
            Algorithm::LevenbergMarquardt => run_lm,
            Algorithm::Bfgs | Algorithm::Analytic => run_bfgs,
        };
        let mut rng: Option<ChaCha8Rng> = None;
        let (mut total, mut restarts) = (0usize, 0usize);
        let mut best_norm = f64::INFINITY;
        let mut best_flag = ExitFlag::IterationLimitExceeded;
        self.best.copy_from_slice(&self.q_init);
        loop {
            let budget = Budget {
                max_iterations: p.max_iterations - total,
                deadline,
            };
            let (mut flag, iterations, mut norm) = run(&mut self.pb, &mut self.st, p, budget);
            total += iterations;
            let budget_hit = matches!(
                flag,
                ExitFlag::IterationLimitExceeded | ExitFlag::TimeLimitExceeded
            );
            if norm >= p.solution_tolerance
                && norm < POLISH_BELOW
                && total < p.max_iterations
                && !budget_hit
            {
                let b = Budget {
                    max_iterations: (p.max_iterations - total).min(POLISH_ITERATIONS),
                    deadline,
                };
                let (_, it, nrm) = run_lm(&mut self.pb, &mut self.st, &polish, b);
                total += it;
                norm = nrm;
                if norm < p.solution_tolerance {
                    flag = ExitFlag::LocalMinimumFound;
                }
            }
            if norm < best_norm || best_norm.is_infinite() {
                best_norm = norm;
                best_flag = flag;
                self.best.copy_from_slice(self.st.x.as_slice());
            }
            let stop = best_norm < p.solution_tolerance
                || !p.allow_random_restart
                || budget_hit
                || total >= p.max_iterations
                || deadline.is_some_and(|d| Instant::now() >= d)
                || !self.pb.movable.iter().any(|m| *m);
            if stop {
                break;
            }
            restarts += 1;
            let rng = rng.get_or_insert_with(|| ChaCha8Rng::seed_from_u64(p.seed));
            for k in 0..n {
                self.st.x[k] = if self.pb.movable[k] {
                    let (a, b) = restart_window(self.st.lo[k], self.st.hi[k], self.q_init[k]);
                    crate::model::uniform_in(rng, a, b)
                } else {
                    self.q_init[k]
                };
            }
        }
        out.config.copy_from_slice(&self.best);
        out.report = IkReport {
            iterations: total,
            num_random_restarts: restarts,
            pose_error_norm: best_norm,
            exit_flag: best_flag,
            status: if best_norm < p.solution_tolerance {
                IkStatus::Success
            } else {
                IkStatus::BestAvailable
            },
        };
    }
}

impl IkSolver for GikSolver {
    fn model(&self) -> &Arc<Model> {
        &self.pb.model
    }

    fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    fn params(&self) -> &IkParams {
        &self.params
    }

    fn set_params(&mut self, params: IkParams) -> Result<()> {
        params.check()?;
        self.params = params;
        Ok(())
    }

    /// One [`PoseTarget`](super::PoseTarget) of `body` (base reference, zero tolerances) with
    /// the six `weights` per row; replaces the constraints set before. Allocates nothing once
    /// `out` has its size.
    fn solve_into(
        &mut self,
        body: FrameId,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
        out: &mut IkSolution,
    ) -> Result<()> {
        let model = self.pb.model.clone();
        if body.index() >= model.num_frames() {
            return Err(Error::UnknownBody {
                name: format!("frame #{}", body.index()),
                known: join_names(model.frame_names().iter().map(|s| s.as_str())),
            });
        }
        if body.index() == 0 {
            return Err(Error::BaseNotABody(
                model.base_name().to_string(),
                "it cannot be the end effector of inverse kinematics",
            ));
        }
        check_target(target)?;
        let weights = Weights::new(weights.0)?;
        model.check_config(q0)?;
        let pb = &mut self.pb;
        pb.terms.clear();
        pb.terms.push(Term::Pose {
            ee: body.index(),
            reference: 0,
            r_t: *target.rotation.matrix(),
            p_t: target.translation.vector,
            tol_o: 0.0,
            tol_p: 0.0,
            w: weights.0,
        });
        pb.kinds.clear();
        pb.kinds.push(ConstraintKind::PoseTarget);
        pb.jb_lo.fill(f64::NEG_INFINITY);
        pb.jb_hi.fill(f64::INFINITY);
        pb.layout();
        pb.mark_movable();
        if !pb.movable.iter().any(|m| *m) {
            return Err(Error::NoMovingJointToBody {
                body: model.frame_name(body).to_string(),
                base: model.base_name().to_string(),
            });
        }
        out.reset(model.nq());
        self.run(q0, out);
        Ok(())
    }
}
