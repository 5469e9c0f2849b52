//! `armlab details ROBOT`.

use crate::common;
use anyhow::Result;

/// Arguments of `armlab details`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// Print JSON: `{"base": .., "num_bodies": .., "rows": [{"index", "body", "joint",
    /// "joint_type", "parent", "parent_index", "children": [[name, index], ..]}, ..]}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let tree = common::load_tree(&a.robot, &a.desc)?;
    let d = tree.details();
    if a.json {
        let mut v = serde_json::to_value(&d)?;
        v["base"] = tree.base_name().into();
        common::print_json(&v)
    } else {
        out!("{d}");
        Ok(())
    }
}
