//! The integration tests of `armlab-cli`, one module per file, in one test binary (one link
//! instead of one per file).

mod broken_pipe;
mod cli_core;
mod collide;
mod common;
mod config_option;
mod dynamics_cli;
mod dynamics_pinocchio;
mod hardening;
mod hostile_args;
mod ik_cli;
mod limits;
mod meshes;
mod robot;
mod ros;
mod show_lab;
mod sim_clients;
mod traj_cli;
mod urdf;
mod view;
mod xacro;
