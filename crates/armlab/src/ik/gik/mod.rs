//! Generalized inverse kinematics: the toolbox's `generalizedInverseKinematics` and its
//! constraint objects.
//!
//! A [`GikSolver`] finds a configuration that meets a list of [`Constraint`]s at once: pose,
//! position and orientation targets, aiming, Cartesian and distance bounds, and joint bounds.
//!
//! # What a solve minimises
//!
//! Each constraint (except joint bounds) gives residual rows `r_c` with weights `w_c`: the
//! error of its target passed through a **dead zone** (0 within the tolerance or bounds, the
//! excess beyond them); see [`residuals`](self#residuals) below and
//! [`ConstraintViolation::violation`] for each kind. The solver minimises
//! `f = 1/2 sum_i w_i r_i^2` over the configuration inside the **box** made of every
//! [`JointBounds`] intersected with the model's limits (the latter when `enforce_joint_limits`
//! is set), by BFGS gradient projection or error-damped Levenberg-Marquardt of the optimisation core
//! ([`optim`](crate::ik::optim), the numeric solver's methods: the same parameters, exit flags,
//! polish and seeded random restarts within the box; BFGS without the numeric solver's stall
//! tests, handover and first-step cap). The Jacobian of every residual is exact, from
//! the model's geometric Jacobians of the end effector and the reference body.
//!
//! # Residuals
//!
//! Written out in the private module `residuals`: `e = [log(R_t R_rel^T); p_t - p_rel]` for
//! targets relative to the reference body (the toolbox's pose error), the angle between the z
//! axis and the line to the point for aiming, the distance to the box or interval for bounds.
//!
//! # Output
//!
//! The one [`IkSolution`](crate::ik::IkSolution) (configuration; report with iterations,
//! restarts, exit flag and status) plus a companion [`ConstraintViolations`] (each constraint's
//! type and violation, the toolbox's `info.ConstraintViolations`). The report's
//! `pose_error_norm` is the total weighted violation norm `|W r|`; `status` is `success` when
//! it is below `SolutionTolerance`, `best available` otherwise.
//!
//! [`GikSolver`] also implements [`IkSolver`](crate::ik::IkSolver): a pose goal through the
//! trait is one pose target.

mod constraints;
mod problem;
mod report;
mod residuals;
mod solver;

pub use constraints::{
    Aiming, CartesianBounds, Constraint, ConstraintKind, DistanceBounds, JointBounds,
    OrientationTarget, PoseTarget, PositionTarget,
};
pub use report::{ConstraintViolation, ConstraintViolations};
pub use solver::GikSolver;
