//! The algorithm choice and the solver parameters (the toolbox's `SolverAlgorithm` and
//! `SolverParameters`), shared by every solver.

use crate::error::{Error, Result};
use std::time::Duration;

/// The solver algorithm (the toolbox's `SolverAlgorithm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub enum Algorithm {
    /// `BFGSGradientProjection`: quasi-Newton with an active set that keeps the joints inside
    /// their limits at every step. The default.
    #[default]
    Bfgs,
    /// `LevenbergMarquardt`: error-damped LM (Sugihara 2011), limits clamped after each step.
    LevenbergMarquardt,
    /// armlab's closed form ([`analytic::AnalyticSolver`](super::analytic::AnalyticSolver)):
    /// every branch of a 6R arm with a spherical wrist, the nearest within the limits returned
    /// (no toolbox counterpart; `analyticalInverseKinematics` is the nearest).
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

    /// The defaults of `algorithm` (the closed form uses `SolutionTolerance` and
    /// `EnforceJointLimits` of the BFGS defaults and ignores the rest).
    pub fn for_algorithm(algorithm: Algorithm) -> Self {
        match algorithm {
            Algorithm::Bfgs | Algorithm::Analytic => Self::bfgs(),
            Algorithm::LevenbergMarquardt => Self::levenberg_marquardt(),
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
