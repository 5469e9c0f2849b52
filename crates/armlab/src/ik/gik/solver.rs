//! The generalized IK solver: weighted nonlinear least squares of every constraint's dead-zone
//! residual, by BFGS gradient projection or Levenberg-Marquardt inside box bounds, with seeded
//! random restarts.

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

use super::problem::Problem;
use super::residuals::{resolve, Term};
use super::{Constraint, ConstraintKind, ConstraintViolation, ConstraintViolations};
use crate::error::{Error, Result};
use crate::ik::optim::{self, Buffers, Method, Restarts};
use crate::ik::{
    check_solve_input, IkParams, IkSolution, IkSolver, IkWarning, SolverChoice, Weights,
};
use crate::model::{FrameId, Model};
use crate::spatial::Pose;
use nalgebra::{DMatrix, DVector, Dyn, Matrix6xX};
use std::sync::Arc;
use std::time::Instant;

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
    method: Method,
    params: IkParams,
    pb: Problem,
    b: Buffers<Dyn>,
    q_init: Vec<f64>,
    best: Vec<f64>,
}

impl GikSolver {
    /// A solver for `model` with `method` (a [`Method`], or an
    /// [`Algorithm`](crate::ik::Algorithm) other than `Analytic`) and `params` (the numeric
    /// solver's; use [`IkParams::for_algorithm`] for the toolbox's defaults). Fails on a model
    /// without moving joints, bad parameters or
    /// [`Algorithm::Analytic`](crate::ik::Algorithm::Analytic).
    /// [`new_solver`](crate::ik::new_solver) builds this solver for
    /// [`SolverKind::Generalized`](crate::ik::SolverKind::Generalized).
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
            method,
            params,
            pb,
            b: {
                // The toolbox's BFGS (no stall tests, no handover, no first-step cap).
                let mut b = Buffers::new(Dyn(n));
                b.bfgs_stall_tests = false;
                b
            },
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
        self.pb.evaluate(&self.best, false);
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

    /// The box, the initial guess (clamped, with warnings), the optimisation core's restart
    /// loop.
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
            self.b.lo[k] = lo;
            self.b.hi[k] = hi;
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
        }
        self.b.movable.copy_from_slice(&self.pb.movable);
        let restarts = Restarts {
            method: self.method,
            start: &self.q_init,
            handover_below: 0.0,
            handover_iterations: 0,
            started: Instant::now(),
        };
        // Restarts within the box (or a 2 pi window about the guess).
        let q_init = &self.q_init;
        let window =
            |b: &Buffers<Dyn>, k: usize| optim::restart_window(b.lo[k], b.hi[k], q_init[k]);
        out.report = optim::solve(
            &mut self.b,
            &mut self.pb,
            p,
            &restarts,
            &mut self.best,
            window,
            |_, _| None,
        );
        out.config.copy_from_slice(&self.best);
    }
}

impl IkSolver for GikSolver {
    fn model(&self) -> &Arc<Model> {
        &self.pb.model
    }

    fn choice(&self) -> SolverChoice {
        SolverChoice::generalized(self.method)
    }

    fn as_generalized_mut(&mut self) -> Option<&mut GikSolver> {
        Some(self)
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
        let weights = check_solve_input(&model, body, target, weights, q0)?;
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
