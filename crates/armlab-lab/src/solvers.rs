//! The inverse kinematics Task 4 needs, behind one trait.

use armlab::ik::numeric::IkSolver;
use armlab::ik::{Algorithm, IkParams, IkSolution, Weights};
use armlab::spatial::Pose;
use armlab::Model;

/// One closed-form solution branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Joint values, configuration order.
    pub config: Vec<f64>,
    /// The solver's own name for the branch, if it has one.
    pub label: Option<String>,
}

/// Inverse kinematics for Task 4. `None` means "this solver is not available": the report then
/// marks that part as pending instead of inventing an answer.
pub trait Task4Solvers {
    /// The numeric solver's name for the report (`BFGS gradient projection`, say).
    fn numeric_name(&self) -> String;

    /// Numeric IK of `end_effector` to `target` (pose in the base frame) with `weights`
    /// (orientation xyz, position xyz) from `initial_guess`, with `params`.
    fn numeric(
        &self,
        model: &Model,
        end_effector: &str,
        target: &Pose,
        weights: &Weights,
        initial_guess: &[f64],
        params: &IkParams,
    ) -> Option<armlab::Result<IkSolution>>;

    /// Every closed-form branch for `target`, whether or not inside the joint limits, computed
    /// with `reference` as the reference configuration (free joints of a continuum keep its
    /// values). Errors are the solver's message.
    fn closed_form(
        &self,
        model: &Model,
        end_effector: &str,
        target: &Pose,
        reference: &[f64],
    ) -> Option<Result<Vec<Branch>, String>>;
}

/// No solver at all: every IK part of Task 4 is reported as pending.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pending;

impl Task4Solvers for Pending {
    fn numeric_name(&self) -> String {
        "none".into()
    }

    fn numeric(
        &self,
        _: &Model,
        _: &str,
        _: &Pose,
        _: &Weights,
        _: &[f64],
        _: &IkParams,
    ) -> Option<armlab::Result<IkSolution>> {
        None
    }

    fn closed_form(
        &self,
        _: &Model,
        _: &str,
        _: &Pose,
        _: &[f64],
    ) -> Option<Result<Vec<Branch>, String>> {
        None
    }
}

/// The solvers of the `armlab` library: `armlab::ik::numeric` (BFGS gradient projection) for
/// the numeric solves; the closed form (`armlab::ik::analytic`) answers `None` (pending) until it
/// is wired here.
#[derive(Debug, Clone, Copy, Default)]
pub struct LibrarySolvers;

impl Task4Solvers for LibrarySolvers {
    fn numeric_name(&self) -> String {
        "BFGS gradient projection (`armlab::ik::numeric`)".into()
    }

    fn numeric(
        &self,
        model: &Model,
        end_effector: &str,
        target: &Pose,
        weights: &Weights,
        initial_guess: &[f64],
        params: &IkParams,
    ) -> Option<armlab::Result<IkSolution>> {
        let solve = || {
            let body = model.body_frame(end_effector, "it cannot be the end effector of IK")?;
            let mut ik = IkSolver::new(model, Algorithm::Bfgs, params.clone())?;
            ik.solve(body, target, weights, initial_guess)
        };
        Some(solve())
    }

    fn closed_form(
        &self,
        model: &Model,
        end_effector: &str,
        target: &Pose,
        reference: &[f64],
    ) -> Option<Result<Vec<Branch>, String>> {
        Pending.closed_form(model, end_effector, target, reference)
    }
}
