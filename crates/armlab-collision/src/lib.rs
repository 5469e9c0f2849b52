//! # armlab-collision
//!
//! Collision checking for [`armlab`] robots with the semantics of MATLAB's `checkCollision`:
//! the robot's collision geometry compiled once beside its [`armlab::Model`] into a
//! [`GeometryModel`], per-thread query buffers in a [`GeometryData`] (Pinocchio's
//! GeometryModel/GeometryData split), world objects compiled into a [`World`], and the exact
//! convex queries of parry3d-f64 behind a conservative bounding-sphere fast path.
//!
//! - Geometry: every URDF `<collision>` element (box, cylinder, sphere; a mesh as its convex
//!   hull), several per link, the root link's on the base (frame 0); shapes attached from code
//!   ([`GeometryModel::add_collision`]); world objects as boxes, spheres, cylinders, capsules and
//!   convex meshes with a pose in the base frame ([`WorldObject`]).
//! - Pairs: every pair of frames with geometry, less the parent-child pairs (MATLAB's
//!   `SkippedSelfCollisions = "parent"`, [`SkippedSelfCollisions`]) and the SRDF's
//!   `disable_collisions` pairs ([`GeometryModel::apply_srdf`]), kept as a bitset over frame
//!   indices.
//! - Queries: [`GeometryModel::collides`] (the fast boolean a planner calls),
//!   [`GeometryModel::check_collision`] (MATLAB's outputs: booleans, `sepDist` with NaN where
//!   colliding and infinity where skipped, witness points), [`GeometryModel::distances`]
//!   (every checked pair, signed, with points), [`GeometryModel::check_motion`] (a straight
//!   joint-space motion, certified against the travel between samples; see [`motion`]).
//!
//! Frames and units: metres, the robot's base frame for every world pose and result point;
//! cylinders and capsules along z, centred.
//!
//! ```
//! use armlab_collision::{CollisionOptions, CollisionShape, GeometryModel, NoMeshes, World, WorldObject};
//! use armlab::spatial::Pose;
//! use nalgebra::{Translation3, Rotation3};
//! let mut tree = armlab::RigidBodyTree::new("base").unwrap();
//! let mut body = armlab::RigidBody::new("arm").unwrap();
//! body.set_joint(armlab::Joint::new("j", armlab::JointType::Revolute).unwrap());
//! tree.add_body(body, "base").unwrap();
//! let model = tree.compile().unwrap();
//! let mut gm = GeometryModel::new(&model, &NoMeshes).unwrap();
//! // A 1 m long bar along x on the arm.
//! let at = Pose::from_parts(Translation3::new(0.5, 0.0, 0.0), Rotation3::identity());
//! gm.add_collision("arm", CollisionShape::Box { x: 1.0, y: 0.1, z: 0.1 }, at).unwrap();
//! // A ball 0.8 m out along y.
//! let ball = Pose::from_parts(Translation3::new(0.0, 0.8, 0.0), Rotation3::identity());
//! let world = World::new(&[WorldObject::new(CollisionShape::Sphere { radius: 0.1 }, ball)]).unwrap();
//! let mut gd = gm.data();
//! let opts = CollisionOptions::default();
//! assert!(!gm.collides(&mut gd, &[0.0], &world, &opts).unwrap().any());
//! // Turned by 90 degrees the bar sweeps into the ball.
//! assert!(gm.collides(&mut gd, &[std::f64::consts::FRAC_PI_2], &world, &opts).unwrap().world_colliding);
//! // At q = 0 the bar's side (y = 0.05) is 0.65 m from the ball's surface (y = 0.7)...
//! let d = gm.distances(&mut gd, &[0.0], &world, false).unwrap();
//! assert!((d[0].distance - 0.65).abs() < 1e-9);
//! ```

pub mod data;
pub mod error;
pub mod model;
pub mod motion;
pub mod query;
pub mod shape;
pub mod urdf;
pub mod world;

pub use data::{GeometryData, PairDistance, Target};
pub use error::{CollisionError, Result};
pub use model::{BodyGeometry, GeometryModel, MeshSource, NoMeshes, SkippedSelfCollisions};
pub use motion::{MotionOptions, MotionResult, MAX_MOTION_SAMPLES};
pub use query::{CollisionOptions, CollisionStatus};
pub use shape::{CollisionShape, MAX_MESH_POINTS, MAX_SHAPE_SIZE};
pub use urdf::{load, load_scene, world_from_scene, LoadedRobot, UrdfMeshes};
pub use world::{World, WorldObject};
