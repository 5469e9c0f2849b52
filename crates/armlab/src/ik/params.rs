//! The solver choice (the kind of solver, [`SolverKind`], apart from the method, [`Method`];
//! the front ends' names, [`Algorithm`]) and the solver parameters (the toolbox's
//! `SolverAlgorithm` and `SolverParameters`), shared by every solver.

use crate::error::{Error, Result};
use std::time::Duration;

/// The optimisation method (the toolbox's `SolverAlgorithm` of the numeric and generalized
/// solvers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub enum Method {
    /// `BFGSGradientProjection`: quasi-Newton with an active set that keeps the variables
    /// inside their bounds at every step ([`optim::bfgs`](super::optim::bfgs)). The default.
    #[default]
    Bfgs,
    /// `LevenbergMarquardt`: error-damped LM (Sugihara 2011), bounds clamped after each step
    /// ([`optim::lm`](super::optim::lm)).
    LevenbergMarquardt,
}

impl Method {
    /// The name the CLI and the JSON use: `bfgs` or `lm`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Bfgs => "bfgs",
            Method::LevenbergMarquardt => "lm",
        }
    }
}

/// Which solver (apart from its [`Method`]): what [`new_solver`](super::new_solver) builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub enum SolverKind {
    /// [`NumericSolver`](super::NumericSolver): the toolbox's `inverseKinematics`, one body's
    /// pose. The default.
    #[default]
    Numeric,
    /// [`GikSolver`](super::GikSolver): the toolbox's `generalizedInverseKinematics`, a list of
    /// constraints (through [`IkSolver`](super::IkSolver), one pose target).
    Generalized,
    /// [`AnalyticSolver`](super::AnalyticSolver): armlab's closed form, every branch of a 6R
    /// arm (the method does not apply).
    Analytic,
}

/// A solver choice: the kind of solver and, for the numeric and generalized solvers, the
/// optimisation method (the closed form ignores it). [`Algorithm`] (the CLI's
/// `--solver bfgs|lm|analytic`) and [`Method`] (a numeric solver) convert into it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub struct SolverChoice {
    /// The kind of solver.
    pub kind: SolverKind,
    /// The method of a numeric or generalized solver.
    pub method: Method,
}

impl SolverChoice {
    /// The numeric solver with `method`.
    pub const fn numeric(method: Method) -> Self {
        SolverChoice {
            kind: SolverKind::Numeric,
            method,
        }
    }

    /// The generalized solver with `method`.
    pub const fn generalized(method: Method) -> Self {
        SolverChoice {
            kind: SolverKind::Generalized,
            method,
        }
    }

    /// The closed form.
    pub const fn analytic() -> Self {
        SolverChoice {
            kind: SolverKind::Analytic,
            method: Method::Bfgs,
        }
    }

    /// The front ends' name of this choice ([`Algorithm`]): the method of a numeric or
    /// generalized solver, or the closed form.
    pub fn algorithm(self) -> Algorithm {
        match (self.kind, self.method) {
            (SolverKind::Analytic, _) => Algorithm::Analytic,
            (_, Method::Bfgs) => Algorithm::Bfgs,
            (_, Method::LevenbergMarquardt) => Algorithm::LevenbergMarquardt,
        }
    }

    /// The name the CLI and the JSON use: `bfgs`, `lm` or `analytic` ([`Algorithm::name`]).
    pub fn name(self) -> &'static str {
        self.algorithm().name()
    }
}

impl From<Algorithm> for SolverChoice {
    /// `bfgs` and `lm` are the numeric solver with that method, `analytic` the closed form.
    fn from(a: Algorithm) -> Self {
        match a {
            Algorithm::Bfgs => SolverChoice::numeric(Method::Bfgs),
            Algorithm::LevenbergMarquardt => SolverChoice::numeric(Method::LevenbergMarquardt),
            Algorithm::Analytic => SolverChoice::analytic(),
        }
    }
}

impl From<Method> for SolverChoice {
    /// The numeric solver with that method.
    fn from(m: Method) -> Self {
        SolverChoice::numeric(m)
    }
}

impl TryFrom<Algorithm> for Method {
    type Error = Error;
    /// `bfgs` and `lm`; the closed form is not a method ([`Error::NotNumeric`]).
    fn try_from(a: Algorithm) -> Result<Self> {
        match a {
            Algorithm::Bfgs => Ok(Method::Bfgs),
            Algorithm::LevenbergMarquardt => Ok(Method::LevenbergMarquardt),
            Algorithm::Analytic => Err(Error::NotNumeric),
        }
    }
}

/// The front ends' names for a solver (the CLI's `--solver bfgs|lm|analytic`, the JSON's
/// `algorithm`): a numeric solver's method or the closed form. It converts into a
/// [`SolverChoice`], the kind and the method apart, which is what the solvers take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub enum Algorithm {
    /// `BFGSGradientProjection` ([`Method::Bfgs`]). The default.
    #[default]
    Bfgs,
    /// `LevenbergMarquardt` ([`Method::LevenbergMarquardt`]).
    LevenbergMarquardt,
    /// armlab's closed form ([`SolverKind::Analytic`],
    /// [`analytic::AnalyticSolver`](super::analytic::AnalyticSolver)): every branch of a 6R arm
    /// with a spherical wrist, the nearest within the limits returned (no toolbox counterpart;
    /// `analyticalInverseKinematics` is the nearest).
    Analytic,
}

impl Algorithm {
    /// The name the CLI and the JSON use: `bfgs`, `lm` or `analytic`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Bfgs => "bfgs",
            Algorithm::LevenbergMarquardt => "lm",
            Algorithm::Analytic => "analytic",
        }
    }
}

/// Solver parameters (the toolbox's `SolverParameters`), with its defaults per algorithm.
#[derive(Debug, Clone, PartialEq)]
pub struct IkParams {
    /// `MaxIterations`: iterations in all, shared by every random restart.
    pub max_iterations: usize,
    /// `MaxTime`: wall-clock budget of one solve, shared by every random restart.
    pub max_time: Duration,
    /// `GradientTolerance`.
    pub gradient_tolerance: f64,
    /// `SolutionTolerance`: success when `PoseErrorNorm` is below it.
    pub solution_tolerance: f64,
    /// `EnforceJointLimits`. The numeric solvers search a revolute joint whose limits span a
    /// full turn as continuous and turn its answer back into the limits (see
    /// [`NumericSolver`](crate::ik::NumericSolver)).
    pub enforce_joint_limits: bool,
    /// `AllowRandomRestart`.
    pub allow_random_restart: bool,
    /// `StepTolerance`.
    pub step_tolerance: f64,
    /// `ErrorChangeTolerance` (LM only).
    pub error_change_tolerance: f64,
    /// `DampingBias` (LM only).
    pub damping_bias: f64,
    /// `UseErrorDamping` (LM only).
    pub use_error_damping: bool,
    /// Seed of the random-restart stream. armlab differs from the toolbox here on purpose: the
    /// same seed gives the same answer, whatever else the program does.
    pub seed: u64,
}

impl IkParams {
    /// The toolbox's BFGS defaults: 1500 iterations, 10 s, gradient 1e-7, solution 1e-6,
    /// limits enforced, restarts allowed, step 1e-14.
    pub fn bfgs() -> Self {
        IkParams {
            max_iterations: 1500,
            max_time: Duration::from_secs(10),
            gradient_tolerance: 1e-7,
            solution_tolerance: 1e-6,
            enforce_joint_limits: true,
            allow_random_restart: true,
            step_tolerance: 1e-14,
            error_change_tolerance: 1e-12,
            damping_bias: 0.0025,
            use_error_damping: true,
            seed: 0,
        }
    }

    /// The toolbox's Levenberg-Marquardt defaults: 1500 iterations, 10 s, gradient 5e-9,
    /// solution 1e-6, limits enforced, restarts allowed, step 1e-12, error change 1e-12, damping
    /// bias 0.0025, error damping on.
    pub fn levenberg_marquardt() -> Self {
        IkParams {
            gradient_tolerance: 5e-9,
            step_tolerance: 1e-12,
            ..Self::bfgs()
        }
    }

    /// The defaults of `choice` (an [`Algorithm`], a [`Method`] or a [`SolverChoice`]): its
    /// method's (the closed form uses `SolutionTolerance` and `EnforceJointLimits` of the BFGS
    /// defaults and ignores the rest).
    pub fn for_algorithm(choice: impl Into<SolverChoice>) -> Self {
        let choice = choice.into();
        match (choice.kind, choice.method) {
            (SolverKind::Analytic, _) | (_, Method::Bfgs) => Self::bfgs(),
            (_, Method::LevenbergMarquardt) => Self::levenberg_marquardt(),
        }
    }

    /// Checks that every tolerance is a finite non-negative number.
    pub fn check(&self) -> Result<()> {
        let checks = [
            ("GradientTolerance", self.gradient_tolerance),
            ("SolutionTolerance", self.solution_tolerance),
            ("StepTolerance", self.step_tolerance),
            ("ErrorChangeTolerance", self.error_change_tolerance),
            ("DampingBias", self.damping_bias),
        ];
        for (what, v) in checks {
            if !v.is_finite() || v < 0.0 {
                return Err(Error::NonFinite {
                    what: format!("IK parameter {what} (a non-negative number)"),
                    value: v,
                });
            }
        }
        Ok(())
    }
}

impl Default for IkParams {
    fn default() -> Self {
        Self::bfgs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lm_defaults_differ_where_the_toolbox_says() {
        let b = IkParams::bfgs();
        let l = IkParams::levenberg_marquardt();
        assert_eq!((b.gradient_tolerance, l.gradient_tolerance), (1e-7, 5e-9));
        assert_eq!((b.step_tolerance, l.step_tolerance), (1e-14, 1e-12));
        assert_eq!(l.damping_bias, 0.0025);
    }
}
