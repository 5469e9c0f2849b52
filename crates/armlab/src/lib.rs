//! # armlab
//!
//! Robot manipulator kinematics in Rust: rigid body trees, forward kinematics between any two
//! frames, geometric Jacobians, inverse kinematics. The API mirrors MATLAB's Robotics System
//! Toolbox where that helps lab users (each item names the toolbox function it mirrors).
//!
//! ## Architecture
//!
//! - [`tree`]: the editable *description*: [`RigidBody`], [`Joint`], [`RigidBodyTree`].
//! - [`model`]: the immutable compiled [`Model`] (flat arrays, parents before children) and the
//!   per-thread [`Workspace`] that every algorithm writes into, so that FK, Jacobians and IK never
//!   allocate in their loops.
//! - [`spatial`]: transforms, rotations, quaternions, Euler angles (conventions documented there).
//! - [`ik`]: inverse kinematics.
//! - [`dynamics`]: rigid-body dynamics (`inverseDynamics`, `forwardDynamics`, `massMatrix`,
//!   `gravityTorque`, `velocityProduct`, `centerOfMass`, `externalForce`) over the same model.
//! - [`batch`]: FK, Jacobians and IK over many configurations or targets, on every core.
//! - [`robots`]: built-in robots (`mover6`, `lab-task1`).
//! - [`traj`]: trajectories (`trapveltraj`, `cubicpolytraj`, `quinticpolytraj`,
//!   `bsplinepolytraj`, `rottraj`, `transformtraj`) and a jerk-limited streaming profile.
//!
//! ## Frames and conventions
//!
//! Units are metres and radians. A transform `T_a_b` is the pose of frame `b` expressed in frame
//! `a` and maps points from `b` to `a` (premultiply). Jacobians are 6 x n with angular rows first
//! (`[omega; v]`), in the base frame by default. Quaternions are `[w x y z]`.
//!
//! ```
//! use armlab::robots;
//! let model = robots::mover6().unwrap().compile().unwrap();
//! let mut ws = model.workspace();
//! let q = model.home_configuration();
//! let t = model.get_transform(&mut ws, &q, "link6", None).unwrap();
//! // At home the upper arm points up and the forearm forward: the flange is 0.345 m out along
//! // x and 0.4425 m up (0.130 + 0.0625 + 0.190 + 0.06).
//! assert!((t[(0, 3)] - 0.345).abs() < 1e-9);
//! assert!((t[(2, 3)] - 0.4425).abs() < 1e-9);
//! ```

pub mod batch;
pub mod dynamics;
pub mod error;
pub mod ik;
pub mod model;
pub mod robots;
pub mod seconds;
pub mod spatial;
pub mod traj;
pub mod tree;

pub use error::{Error, Result};
pub use model::{FrameId, JacobianFrame, Kinematics, LimitViolation, Model, Workspace};
pub use tree::{
    DhParams, Geometry, Joint, JointType, Material, Mimic, RigidBody, RigidBodyTree, Shape,
};
