//! The integration tests of `armlab-urdf`, one module per file, in one test binary (one link
//! instead of one per file).

mod base_collisions;
mod hardening;
mod limits;
mod mover6_meshes;
mod roundtrip;
mod validation;
mod value_bounds;
mod xacro;
