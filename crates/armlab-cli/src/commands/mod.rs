//! One module per subcommand: each has `Args` (clap) and `run(Args) -> anyhow::Result<()>`.

pub mod bench;
pub mod bench_poses;
pub mod collide;
pub mod details;
pub mod dynamics;
pub mod export;
pub mod fk;
pub mod gik;
pub mod ik;
pub mod ik_analytic;
pub mod import;
pub mod jacobian;
pub mod lab;
pub mod random;
pub mod robot;
pub mod ros;
pub mod show;
pub mod sim;
pub mod traj;
pub mod view;
