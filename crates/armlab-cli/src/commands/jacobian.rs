//! `armlab jacobian ROBOT [--config ..] [--body B]`.

use crate::common;
use anyhow::Result;

/// Arguments of `armlab jacobian`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The robot and its configuration.
    #[command(flatten)]
    pub at: common::RobotAt,
    /// The body (default: the last body).
    #[arg(long)]
    pub body: Option<String>,
    /// Express the Jacobian in the body's frame instead of the base frame.
    #[arg(long)]
    pub body_frame: bool,
    /// Print JSON: `{"robot", "body", "frame": "base"|"body", "config": [..], "joints": [names],
    /// "jacobian": [[n numbers] x 6]}` (rows: wx wy wz vx vy vz).
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.at.robot, &a.at.desc)?;
    let q = a.at.config(&model)?;
    let body = common::body_or_last(&model, a.body.as_deref())?;
    let f = model.body_frame(&body, "it has no Jacobian")?;
    let frame = if a.body_frame {
        armlab::JacobianFrame::Body
    } else {
        armlab::JacobianFrame::Base
    };
    let mut ws = model.workspace();
    let mut kin = model.forward_kinematics(&mut ws, &q)?;
    let j = kin.jacobian(f, frame).clone();
    if a.json {
        let rows: Vec<Vec<f64>> = (0..6)
            .map(|r| (0..j.ncols()).map(|c| j[(r, c)]).collect())
            .collect();
        common::print_json(&serde_json::json!({
            "robot": a.at.robot,
            "body": body,
            "frame": if a.body_frame { "body" } else { "base" },
            "config": q,
            "joints": model.config_joint_names(),
            "jacobian": rows,
        }))
    } else {
        outln!(
            "Jacobian of '{body}' ({} frame), rows wx wy wz vx vy vz, columns {}:",
            if a.body_frame { "body" } else { "base" },
            model.config_joint_names().join(" ")
        );
        common::print_matrix(&j);
        Ok(())
    }
}
