//! The integration tests of `armlab`, one module per file, in one test binary (one link
//! instead of one per file).

mod alloc;
mod batch;
mod common;
mod description_bounds;
mod dynamics;
mod errors;
mod gik;
mod ik_analytic;
mod ik_families;
mod ik_general;
mod ik_interface;
mod ik_numeric;
mod ik_refusals;
mod jacobian;
mod lab_transforms;
mod model_queries;
mod no_alloc;
mod random_trees;
mod spatial_props;
mod traj_peers;
