//! The one interface every inverse-kinematics solver answers through, and the run-time choice
//! of a solver.

use super::analytic::AnalyticSolver;
use super::gik::GikSolver;
use super::numeric::NumericSolver;
use super::{Algorithm, IkParams, IkSolution, SolverChoice, SolverKind, Weights};
use crate::error::Result;
use crate::model::{FrameId, Model};
use crate::spatial::{tform_to_pose, Pose, Tform};
use std::sync::Arc;

/// An inverse-kinematics solver: the toolbox's `inverseKinematics` object, whatever the
/// kind (numeric, generalized, the closed form) and the method (BFGS gradient projection,
/// Levenberg-Marquardt). [`new_solver`] builds every one.
///
/// A solver owns a share of its [`Model`] (`Arc<Model>`) and every buffer it needs, is
/// [`Send`], and can live in a struct for the life of a program. Each solve takes the
/// end-effector body, its target pose in the base frame, the weights
/// `[orientation xyz, position xyz]` and the initial guess (a full configuration), and answers
/// with one [`IkSolution`]: the configuration, the toolbox's report and the warnings of that
/// solve.
///
/// ```
/// use armlab::ik::{new_solver, Algorithm, IkParams, IkStatus, Weights};
/// use std::sync::Arc;
/// let model = Arc::new(armlab::robots::mover6()?.compile()?);
/// let body = model.frame("link6")?;
/// let mut ws = model.workspace();
/// let target = *model.forward_kinematics(&mut ws, &[0.3, 0.2, -0.4, 0.5, 0.6, -0.7])?.pose(body);
/// let home = model.home_configuration();
/// for algorithm in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt, Algorithm::Analytic] {
///     let mut ik = new_solver(model.clone(), algorithm, IkParams::for_algorithm(algorithm), body)?;
///     let sol = ik.solve(body, &target, &Weights::LAB, &home)?;
///     assert_eq!(sol.report.status, IkStatus::Success, "{algorithm:?}");
/// }
/// # Ok::<(), armlab::Error>(())
/// ```
pub trait IkSolver: Send + std::fmt::Debug {
    /// The model this solver solves for.
    fn model(&self) -> &Arc<Model>;

    /// The kind of solver and its method.
    fn choice(&self) -> SolverChoice;

    /// The front ends' name of the choice: `bfgs`, `lm` or `analytic`.
    fn algorithm(&self) -> Algorithm {
        self.choice().algorithm()
    }

    /// The closed-form solver, if this is one (for what only it answers: every branch,
    /// [`AnalyticSolver::solve_all`]).
    fn as_analytic(&self) -> Option<&AnalyticSolver> {
        None
    }

    /// The generalized solver, if this is one (for what only it answers: a list of
    /// constraints, [`GikSolver::solve_constraints`]).
    fn as_generalized_mut(&mut self) -> Option<&mut GikSolver> {
        None
    }

    /// The parameters.
    fn params(&self) -> &IkParams;

    /// Replaces the parameters (checked with [`IkParams::check`]).
    fn set_params(&mut self, params: IkParams) -> Result<()>;

    /// Solves for `body`'s pose `target` (base frame) with `weights` from the initial guess
    /// `q0` (`nq` values), writing the answer into `out`, whose buffers are reused.
    ///
    /// Errors (a typed [`Error`](crate::Error)) are for input that cannot be solved at all: an
    /// unknown body or the base, a non-finite or non-rigid target, bad weights, a guess of the
    /// wrong length or with a non-finite value, a body without moving joints, a chain with no
    /// closed form. An unreachable target is not an error: it is `best available`.
    fn solve_into(
        &mut self,
        body: FrameId,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
        out: &mut IkSolution,
    ) -> Result<()>;

    /// [`solve_into`](Self::solve_into) into a new [`IkSolution`].
    fn solve(
        &mut self,
        body: FrameId,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
    ) -> Result<IkSolution> {
        let mut out = IkSolution::new(self.model().nq());
        self.solve_into(body, target, weights, q0, &mut out)?;
        Ok(out)
    }

    /// [`solve`](Self::solve) for a body given by name and a 4x4 target, checked with
    /// [`tform_to_pose`] (the toolbox's `ik(endeffector, tform, weights, initialguess)`).
    fn solve_named(
        &mut self,
        body: &str,
        target: &Tform,
        weights: &[f64; 6],
        q0: &[f64],
    ) -> Result<IkSolution> {
        let f = self
            .model()
            .body_frame(body, "it cannot be the end effector of inverse kinematics")?;
        let pose = tform_to_pose(target, "IK target")?;
        let w = Weights::new(*weights)?;
        self.solve(f, &pose, &w, q0)
    }
}

/// The one constructor of every solver, chosen at run time by `choice` (a [`SolverChoice`],
/// or an [`Algorithm`] as the front ends name it: `bfgs` and `lm` are the numeric solver):
///
/// - [`SolverKind::Numeric`]: [`NumericSolver`] with the choice's method;
/// - [`SolverKind::Generalized`]: [`GikSolver`] with the choice's method (give it constraints
///   through [`IkSolver::as_generalized_mut`]; through the trait alone it solves one pose
///   target);
/// - [`SolverKind::Analytic`]: [`AnalyticSolver`] for `end_effector`'s chain (read now: a chain
///   outside the closed form's families is refused here, before any solve; its richer answers
///   through [`IkSolver::as_analytic`]).
///
/// `end_effector` is the body the solver will mostly solve for (the numeric and generalized
/// solvers do not read it, and any solve may name another body; each solve checks its body).
/// The solver shares `model` (an [`Arc`]: nothing is copied).
///
/// ```
/// use armlab::ik::{new_solver, Method, SolverChoice, IkParams, IkStatus, Weights};
/// use armlab::ik::gik::PositionTarget;
/// use std::sync::Arc;
/// let model = Arc::new(armlab::robots::mover6()?.compile()?);
/// let body = model.frame("link6")?;
/// let choice = SolverChoice::generalized(Method::LevenbergMarquardt);
/// let mut ik = new_solver(model.clone(), choice, IkParams::for_algorithm(choice), body)?;
/// let mut reach = PositionTarget::new("link6");
/// reach.target_position = [0.3, 0.1, 0.3];
/// let gik = ik.as_generalized_mut().expect("a generalized solver");
/// let (sol, _) = gik.solve_constraints(&[reach.into()], &model.home_configuration())?;
/// assert_eq!(sol.report.status, IkStatus::Success);
/// # Ok::<(), armlab::Error>(())
/// ```
pub fn new_solver(
    model: Arc<Model>,
    choice: impl Into<SolverChoice>,
    params: IkParams,
    end_effector: FrameId,
) -> Result<Box<dyn IkSolver>> {
    let choice = choice.into();
    Ok(match choice.kind {
        SolverKind::Numeric => Box::new(NumericSolver::new(model, choice.method, params)?),
        SolverKind::Generalized => Box::new(GikSolver::new(model, choice.method, params)?),
        SolverKind::Analytic => {
            Box::new(AnalyticSolver::for_frame(model, end_effector)?.with_params(params)?)
        }
    })
}
