//! `armlab ik ROBOT --body B --target T [--weights w1,...,w6] [--initial-guess home|q1,...]
//! [--solver bfgs|lm|analytic] [--seed N] [--json]`.

use crate::common;
use anyhow::{bail, Context, Result};
use armlab::ik::{new_solver, Algorithm, IkParams, IkWarning, Weights};
use armlab::spatial::{pose_from_xyz_rpy, tform_to_pose, Pose, Tform};
use armlab::Model;

/// Which solver `--solver` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Solver {
    /// BFGS gradient projection (the toolbox's default).
    Bfgs,
    /// Error-damped Levenberg-Marquardt.
    Lm,
    /// The closed-form solver (every branch with --all); a 6R chain of no closed-form family
    /// by the general search, which may miss solutions.
    Analytic,
}

/// Arguments of `armlab ik`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// The end-effector body (default: the last body).
    #[arg(long)]
    pub body: Option<String>,
    /// The target pose: 16 numbers of the 4x4 transform row-major, or x,y,z,roll,pitch,yaw
    /// (metres, radians; URDF roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll)).
    #[arg(long, allow_hyphen_values = true)]
    pub target: String,
    /// Weights [orientation x y z, position x y z], non-negative, not all zero.
    #[arg(long, allow_hyphen_values = true, default_value = "1,1,1,1,1,1")]
    pub weights: String,
    /// Initial guess: `home` or q1,...,qn (radians).
    #[arg(long, allow_hyphen_values = true, default_value = "home")]
    pub initial_guess: String,
    /// The solver.
    #[arg(long, value_enum, default_value = "bfgs")]
    pub solver: Solver,
    /// Seed of the random-restart stream (the same seed gives the same answer).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// With `--solver analytic`: print every closed-form solution, not just the one nearest the
    /// initial guess.
    #[arg(long)]
    pub all: bool,
    /// Print JSON: `{"config": [..], "info": {"iterations": n, "num_random_restarts": n,
    /// "pose_error_norm": x, "exit_flag": n, "status": "success"|"best available"}}`.
    #[arg(long)]
    pub json: bool,
}

/// Parses `--target`: 16 numbers (row-major 4x4) or 6 (`x,y,z,roll,pitch,yaw`).
pub fn parse_target(s: &str) -> Result<Pose> {
    let v = common::parse_numbers(s, "--target")?;
    match v.len() {
        16 => {
            let t = Tform::from_row_slice(&v);
            Ok(tform_to_pose(&t, "--target")?)
        }
        6 => Ok(pose_from_xyz_rpy([v[0], v[1], v[2]], [v[3], v[4], v[5]])),
        n => bail!(
            "--target: expected 16 numbers (a 4x4 transform, row-major) or 6 (x,y,z,roll,pitch,yaw), got {n}"
        ),
    }
}

/// Parses `--weights`: six non-negative numbers, not all zero.
pub fn parse_weights(s: &str) -> Result<Weights> {
    let v = common::parse_numbers(s, "--weights")?;
    let w: [f64; 6] = v.as_slice().try_into().map_err(|_| {
        anyhow::anyhow!(
            "--weights: expected 6 numbers [orientation x y z, position x y z], got {}",
            v.len()
        )
    })?;
    Weights::new(w).context("--weights")
}

/// Parses `--initial-guess`: `home` or `nq` finite numbers.
pub fn parse_initial_guess(model: &Model, s: &str) -> Result<Vec<f64>> {
    let q = if s.trim() == "home" {
        model.home_configuration()
    } else {
        common::parse_numbers(s, "--initial-guess")?
    };
    model.check_config(&q).context("--initial-guess")?;
    Ok(q)
}

impl Solver {
    /// The library's algorithm.
    pub fn algorithm(self) -> Algorithm {
        match self {
            Solver::Bfgs => Algorithm::Bfgs,
            Solver::Lm => Algorithm::LevenbergMarquardt,
            Solver::Analytic => Algorithm::Analytic,
        }
    }
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.robot, &a.desc)?;
    let body = common::body_or_last(&model, a.body.as_deref())?;
    let frame = model.body_frame(&body, "it cannot be the end effector of inverse kinematics")?;
    let target_pose = parse_target(&a.target)?;
    let weights = parse_weights(&a.weights)?;
    let initial_guess = parse_initial_guess(&model, &a.initial_guess)?;
    let algorithm = a.solver.algorithm();
    if a.all {
        if algorithm != Algorithm::Analytic {
            bail!("--all lists closed-form solutions: use it with --solver analytic");
        }
        return crate::commands::ik_analytic::run_all(
            model,
            &body,
            &target_pose,
            &initial_guess,
            a.json,
        );
    }
    let mut params = IkParams::for_algorithm(algorithm);
    params.seed = a.seed;
    let model = std::sync::Arc::new(model);
    let mut ik = new_solver(model.clone(), algorithm, params, frame)?;
    let sol = ik.solve(frame, &target_pose, &weights, &initial_guess)?;
    let names = model.config_joint_names();
    for w in &sol.warnings {
        if let IkWarning::InitialGuessClamped {
            index,
            given,
            clamped,
        } = w
        {
            eprintln!(
                "warning: initial guess of joint '{}' ({}) is outside its limits; clamped to {}",
                names[*index],
                armlab::error::Short(*given),
                armlab::error::Short(*clamped)
            );
        }
    }
    if algorithm == Algorithm::Analytic {
        return crate::commands::ik_analytic::print_nearest(&body, &sol, a.json);
    }
    let r = &sol.report;
    if a.json {
        common::print_json(&serde_json::json!({
            "config": sol.config,
            "info": {
                "iterations": r.iterations,
                "num_random_restarts": r.num_random_restarts,
                "pose_error_norm": r.pose_error_norm,
                "exit_flag": r.exit_flag.code(),
                "status": r.status.as_str(),
            }
        }))
    } else {
        outln!("configuration of '{body}' ({}):", names.join(" "));
        let vals: Vec<String> = sol.config.iter().map(|v| format!("{v:.6}")).collect();
        outln!("  {}", vals.join(" "));
        outln!("status: {}", r.status);
        outln!("pose error norm: {:.3e}", r.pose_error_norm);
        outln!(
            "iterations: {}  random restarts: {}  exit flag: {} ({:?})",
            r.iterations,
            r.num_random_restarts,
            r.exit_flag.code(),
            r.exit_flag
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse_both_forms() {
        let p = parse_target("0.1,0.2,0.3,0,0,1.5707963267948966").unwrap();
        // yaw 90 degrees: x maps to y.
        assert!((p.rotation.matrix()[(1, 0)] - 1.0).abs() < 1e-12);
        assert!((p.translation.vector.z - 0.3).abs() < 1e-15);
        let t = parse_target("1,0,0,0.5, 0,1,0,0, 0,0,1,0, 0,0,0,1").unwrap();
        assert_eq!(t.translation.vector.x, 0.5);
        assert!(parse_target("1,0,0,0.5, 0,2,0,0, 0,0,1,0, 0,0,0,1").is_err());
        assert!(parse_target("1,2,3").is_err());
        assert!(parse_target("1,2,3,nan,0,0").is_err());
    }

    #[test]
    fn weights_parse_and_check() {
        assert_eq!(
            parse_weights("0.25,0.25,0.25,1,1,1").unwrap().0,
            [0.25, 0.25, 0.25, 1.0, 1.0, 1.0]
        );
        assert!(parse_weights("1,1,1").is_err());
        assert!(parse_weights("0,0,0,0,0,0").is_err());
        assert!(parse_weights("1,1,1,1,1,-1").is_err());
    }
}
