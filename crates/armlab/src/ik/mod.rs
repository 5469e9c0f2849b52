//! Inverse kinematics: one interface for every solver, and the parameters, targets and
//! reports they share.
//!
//! - [`IkSolver`]: the trait every solver answers through; [`new_solver`] builds every one at
//!   run time from a [`SolverChoice`]: the kind ([`SolverKind`]: numeric, generalized, the
//!   closed form) and the method ([`Method`]: BFGS, Levenberg-Marquardt) apart; the front
//!   ends' names `bfgs`, `lm`, `analytic` ([`Algorithm`]) convert into one.
//! - [`optim`]: the one optimisation core, BFGS gradient projection and Levenberg-Marquardt
//!   within box bounds over any least-squares [`optim::Objective`], with one budget and one
//!   restart loop; the numeric and the generalized solvers both run on it.
//! - [`numeric`]: BFGS gradient projection (the default) and Levenberg-Marquardt on the pose
//!   residual, the toolbox's `inverseKinematics` ([`NumericSolver`]).
//! - [`analytic`]: closed-form solutions with every branch for 6R arms with a spherical wrist
//!   ([`AnalyticSolver`]); through the trait, the nearest solution within the limits.
//! - [`gik`]: generalized IK with the toolbox's constraint objects ([`GikSolver`]); through the
//!   trait, one pose target.
//!
//! Every solver takes the one parameter struct [`IkParams`] and answers with the one
//! [`IkSolution`]: the configuration, the [`IkReport`] (the toolbox's `solutionInfo`) and the
//! [`IkWarning`]s of that solve. Errors are [`crate::Error`] variants.
//!
//! # Pose error (the toolbox's definition)
//!
//! With target `(R_d, p_d)` and current `(R, p)`, `(k, theta) = rotm2axang(R_d * R^T)` and the error
//! is `e = [theta * k; p_d - p]` (orientation first). With `W = diag(weights)` the cost is
//! `f = 1/2 e^T W e` and `PoseErrorNorm = |W e|`; a solve succeeds when
//! `PoseErrorNorm < SolutionTolerance`.

pub mod analytic;
pub mod gik;
pub mod numeric;
pub mod optim;
mod params;
mod report;
mod solver;
mod target;

pub use analytic::AnalyticSolver;
pub use gik::GikSolver;
pub use numeric::NumericSolver;
pub use params::{Algorithm, IkParams, Method, SolverChoice, SolverKind};
pub use report::{ExitFlag, IkReport, IkSolution, IkStatus, IkWarning};
pub use solver::{new_solver, IkSolver};
pub(crate) use target::check_solve_input;
pub use target::{check_target, pose_error, pose_error_norm, pose_miss, PoseMiss, Weights};
