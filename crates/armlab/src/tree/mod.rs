//! The editable description of a robot: bodies, joints and the tree that connects them.
//!
//! This is what a user builds in code or what an importer produces; it mirrors the toolbox's
//! `rigidBody`, `rigidBodyJoint` and `rigidBodyTree`. It is compiled into an immutable
//! [`Model`](crate::Model) for computation.

mod body;
mod joint;
#[allow(clippy::module_inception)]
mod tree;

pub use body::{
    inertia_is_physical, Geometry, Material, RigidBody, Shape, INERTIA_TOLERANCE, MAX_SHAPE_SIZE,
};
pub use joint::{DhParams, Joint, JointType, Mimic};
pub use tree::{BodyMut, Details, DetailsRow, RigidBodyTree};
