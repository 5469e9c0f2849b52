//! `armlab fk ROBOT [--config ..] [--body B] [--relative-to F]`.

use crate::common;
use anyhow::Result;
use armlab::spatial::{rotm2quat, tform2rotm, tform2trvec};

/// Arguments of `armlab fk`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot and its configuration.
    #[command(flatten)]
    pub at: common::RobotAt,
    /// The body whose pose is wanted (default: the last body).
    #[arg(long)]
    pub body: Option<String>,
    /// Express the pose in this frame (default: the base).
    #[arg(long)]
    pub relative_to: Option<String>,
    /// Print JSON: `{"robot", "body", "relative_to", "config": [..], "tform": [[4 numbers] x 4],
    /// "position": [x, y, z], "quaternion": [w, x, y, z]}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.at.robot, &a.at.desc)?;
    let q = a.at.config(&model)?;
    let body = common::body_or_last(&model, a.body.as_deref())?;
    let target = a
        .relative_to
        .clone()
        .unwrap_or_else(|| model.base_name().to_string());
    let mut ws = model.workspace();
    let t = model.get_transform(&mut ws, &q, &body, Some(&target))?;
    if a.json {
        let p = tform2trvec(&t);
        let quat = rotm2quat(&tform2rotm(&t));
        common::print_json(&serde_json::json!({
            "robot": a.at.robot,
            "body": body,
            "relative_to": target,
            "config": q,
            "tform": common::tform_rows(&t),
            "position": [p.x, p.y, p.z],
            "quaternion": quat,
        }))
    } else {
        outln!("pose of '{body}' in '{target}':");
        common::print_matrix(&t);
        Ok(())
    }
}
