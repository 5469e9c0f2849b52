//! Inverse kinematics.
//!
//! - [`numeric`]: BFGS gradient projection and Levenberg-Marquardt (the toolbox's
//!   `inverseKinematics`).
//! - [`analytic`]: closed-form solutions with every branch for 6R arms with a spherical wrist.

pub mod analytic;
pub mod numeric;
