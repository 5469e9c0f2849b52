//! Inverse kinematics: shared parameters, targets and reports.
//!
//! - [`numeric`]: BFGS gradient projection (the default) and Levenberg-Marquardt, the toolbox's
//!   `inverseKinematics`.
//! - [`analytic`]: closed-form solutions with every branch for 6R arms with a spherical wrist.
//!
//! Every solver takes the one parameter struct [`IkParams`] and reports with the one
//! [`IkReport`], whose fields are the toolbox's `solutionInfo`.
//!
//! # Pose error (the toolbox's definition)
//!
//! With target `(R_d, p_d)` and current `(R, p)`, `(k, theta) = rotm2axang(R_d * R^T)` and the error
//! is `e = [theta * k; p_d - p]` (orientation first). With `W = diag(weights)` the cost is
//! `f = 1/2 e^T W e` and `PoseErrorNorm = |W e|`; a solve succeeds when
//! `PoseErrorNorm < SolutionTolerance`.

pub mod analytic;
pub mod numeric;

pub use numeric::IkSolver;

use crate::error::{Error, Result};
use crate::spatial::{rotm2axang, Pose};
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
    /// `EnforceJointLimits`.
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

    /// The defaults of `algorithm`.
    pub fn for_algorithm(algorithm: Algorithm) -> Self {
        match algorithm {
            Algorithm::Bfgs => Self::bfgs(),
            Algorithm::LevenbergMarquardt => Self::levenberg_marquardt(),
        }
    }
}

impl Default for IkParams {
    fn default() -> Self {
        Self::bfgs()
    }
}

/// Why the (best) run stopped: the toolbox's exit flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum ExitFlag {
    /// 1: local minimum found (gradient below tolerance, or the pose reached).
    LocalMinimumFound = 1,
    /// 2: iteration limit.
    IterationLimitExceeded = 2,
    /// 3: time limit.
    TimeLimitExceeded = 3,
    /// 4: step below `StepTolerance`.
    StepSizeBelowMinimum = 4,
    /// 5: error change below `ErrorChangeTolerance` (LM).
    ChangeInErrorBelowMinimum = 5,
    /// 6: invalid search direction.
    SearchDirectionInvalid = 6,
    /// 7: Hessian approximation not positive semi-definite (BFGS).
    HessianNotPositiveSemidefinite = 7,
    /// 8: trust-region radius below minimum (unused by these solvers; kept for the enum).
    TrustRegionRadiusBelowMinimum = 8,
    /// 0: closed form: the solution was computed, not iterated.
    ClosedForm = 0,
}

impl ExitFlag {
    /// The toolbox's integer.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// `success` or `best available`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkStatus {
    /// `PoseErrorNorm < SolutionTolerance`.
    Success,
    /// The best configuration found misses the tolerance.
    BestAvailable,
}

impl IkStatus {
    /// The toolbox's string: `"success"` or `"best available"`.
    pub fn as_str(self) -> &'static str {
        match self {
            IkStatus::Success => "success",
            IkStatus::BestAvailable => "best available",
        }
    }
}

impl std::fmt::Display for IkStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The solver's report (the toolbox's `solutionInfo`), shared by every solver.
#[derive(Debug, Clone, PartialEq)]
pub struct IkReport {
    /// `Iterations`: in all, over every restart.
    pub iterations: usize,
    /// `NumRandomRestarts`.
    pub num_random_restarts: usize,
    /// `PoseErrorNorm`: `|W e|` of the returned configuration.
    pub pose_error_norm: f64,
    /// `ExitFlag` of the best run.
    pub exit_flag: ExitFlag,
    /// `Status`.
    pub status: IkStatus,
}

/// A configuration and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint values, configuration order.
    pub config: Vec<f64>,
    /// How the solver got there.
    pub report: IkReport,
}

/// Something a solver did to its input that the caller should know about (the toolbox warns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkWarning {
    /// The initial guess of configuration entry `index` was outside the joint's limits and was
    /// clamped into them.
    InitialGuessClamped {
        /// Configuration index (see [`crate::Model::config_joint_names`]).
        index: usize,
        /// The value given.
        given: f64,
        /// The value used.
        clamped: f64,
    },
}

impl std::fmt::Display for IkWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IkWarning::InitialGuessClamped {
                index,
                given,
                clamped,
            } => write!(
                f,
                "initial guess of joint #{index} ({given}) is outside its limits; clamped to {clamped}"
            ),
        }
    }
}

/// The six weights `[orientation x y z, position x y z]`, non-negative and not all zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights(pub [f64; 6]);

impl Weights {
    /// All ones.
    pub const ONES: Weights = Weights([1.0; 6]);

    /// Checked weights: finite, non-negative, not all zero.
    pub fn new(w: [f64; 6]) -> Result<Self> {
        if let Some(v) = w.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(Error::Invalid(format!(
                "weights must be finite and non-negative, got {v} in {w:?}"
            )));
        }
        if w.iter().all(|v| *v == 0.0) {
            return Err(Error::Invalid(
                "weights are all zero: nothing to solve".into(),
            ));
        }
        Ok(Weights(w))
    }
}

impl Default for Weights {
    fn default() -> Self {
        Self::ONES
    }
}

/// The toolbox's pose error `e = [theta * k; p_d - p]` of `current` against `target`.
pub fn pose_error(target: &Pose, current: &Pose) -> [f64; 6] {
    let r = target.rotation.matrix() * current.rotation.matrix().transpose();
    let aa = rotm2axang(&r);
    let dp = target.translation.vector - current.translation.vector;
    [
        aa[0] * aa[3],
        aa[1] * aa[3],
        aa[2] * aa[3],
        dp.x,
        dp.y,
        dp.z,
    ]
}

/// `PoseErrorNorm = |W e|`.
pub fn pose_error_norm(target: &Pose, current: &Pose, w: &Weights) -> f64 {
    let e = pose_error(target, current);
    e.iter()
        .zip(w.0.iter())
        .map(|(e, w)| (w * e) * (w * e))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{rotm2tform, rotz, tform_to_pose, Tform};

    #[test]
    fn pose_error_of_a_pure_rotation_and_translation() {
        let target = tform_to_pose(&rotm2tform(&rotz(0.3)), "t").unwrap();
        let mut cur: Tform = Tform::identity();
        cur[(0, 3)] = 0.5;
        let cur = tform_to_pose(&cur, "c").unwrap();
        let e = pose_error(&target, &cur);
        // theta*k = 0.3 * z; p_d - p = -0.5 x.
        assert!((e[2] - 0.3).abs() < 1e-12 && e[0].abs() < 1e-12 && (e[3] + 0.5).abs() < 1e-15);
        let w = Weights::new([0.25, 0.25, 0.25, 1.0, 1.0, 1.0]).unwrap();
        let n = pose_error_norm(&target, &cur, &w);
        assert!((n - (0.075f64.powi(2) + 0.25).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn weights_checked() {
        assert!(Weights::new([0.0; 6]).is_err());
        assert!(Weights::new([1.0, -1.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Weights::new([f64::NAN, 1.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Weights::new([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).is_ok());
    }

    #[test]
    fn lm_defaults_differ_where_the_toolbox_says() {
        let b = IkParams::bfgs();
        let l = IkParams::levenberg_marquardt();
        assert_eq!((b.gradient_tolerance, l.gradient_tolerance), (1e-7, 5e-9));
        assert_eq!((b.step_tolerance, l.step_tolerance), (1e-14, 1e-12));
        assert_eq!(l.damping_bias, 0.0025);
    }
}
