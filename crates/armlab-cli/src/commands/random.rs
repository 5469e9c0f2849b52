//! `armlab random ROBOT [--seed N]`.

use crate::common;
use anyhow::Result;

/// Arguments of `armlab random`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// Seed of the generator (ChaCha8); the same seed gives the same configuration.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print in degrees.
    #[arg(long)]
    pub degrees: bool,
    /// Print JSON: `{"robot", "seed", "joints": [names], "config": [radians]}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.robot, &a.desc)?;
    let q = model.random_configuration_seeded(a.seed);
    if a.json {
        return common::print_json(&serde_json::json!({
            "robot": a.robot,
            "seed": a.seed,
            "joints": model.config_joint_names(),
            "config": q,
        }));
    }
    let unit = if a.degrees { "deg" } else { "rad" };
    for (name, v) in model.config_joint_names().iter().zip(&q) {
        let v = if a.degrees { v.to_degrees() } else { *v };
        outln!("{name:>12} {v:>12.6} {unit}");
    }
    let csv: Vec<String> = q.iter().map(|v| format!("{v}")).collect();
    outln!("--config {}", csv.join(","));
    Ok(())
}
