//! `armlab ik ROBOT --solver analytic [--all]`: the closed form, called by the `ik` command.
//!
//! JSON with `--all`:
//! `{"solver": "analytic", "joints": [6 names], "solutions": [{"config": [nq values], "branch":
//! "shoulder front, elbow up, wrist not flipped", "within_limits": true, "pose_error": e,
//! "distance": d, "singularities": ["wrist aligned", ...]}, ...]}`, within the limits first,
//! each group nearest the initial guess first; `pose_error` is the unweighted
//! `PoseErrorNorm` of the configuration by forward kinematics; `distance` is the joint-space
//! distance of the six chain joints from the initial guess.
//!
//! JSON without `--all`: the nearest solution within the limits, with the shared report fields:
//! `{"solver": "analytic", "config", "branch", "within_limits", "pose_error", "distance",
//! "singularities", "iterations": 0, "num_random_restarts": 0, "pose_error_norm",
//! "exit_flag": 0, "status": "success"}`.

// `commands/ik.rs` calls `run` for `--solver analytic`; until that is merged nothing else does.
#![allow(dead_code)]

use anyhow::{bail, Result};
use armlab::ik::analytic::{AnalyticSolver, Singularities, Solution, Solutions};
use armlab::ik::{ExitFlag, IkReport, IkStatus};
use armlab::spatial::Pose;
use armlab::Model;
use serde_json::{json, Value};

/// The default `SolutionTolerance`: a closed-form solution is a success below it.
const SOLUTION_TOLERANCE: f64 = 1e-6;

fn singularity_names(s: &Singularities) -> Vec<&'static str> {
    let mut v = Vec::new();
    if s.wrist_aligned {
        v.push("wrist aligned");
    }
    if s.shoulder_on_axis {
        v.push("wrist centre on axis 1");
    }
    if s.shoulder_boundary {
        v.push("shoulder boundary");
    }
    if s.elbow_stretched {
        v.push("elbow stretched");
    }
    v
}

fn solution_json(solver: &AnalyticSolver, s: &Solution, q0: &[f64]) -> Value {
    json!({
        "config": solver.config(s, q0),
        "branch": s.branch.to_string(),
        "within_limits": s.within_limits,
        "pose_error": s.pose_error_norm(),
        "distance": s.distance,
        "singularities": singularity_names(&s.singular),
    })
}

/// The report of a closed-form solution, in the shared fields of every solver.
pub fn report(s: &Solution) -> IkReport {
    let e = s.pose_error_norm();
    IkReport {
        iterations: 0,
        num_random_restarts: 0,
        pose_error_norm: e,
        exit_flag: ExitFlag::ClosedForm,
        status: if e < SOLUTION_TOLERANCE {
            IkStatus::Success
        } else {
            IkStatus::BestAvailable
        },
    }
}

/// The `--all` JSON document.
pub fn all_json(solver: &AnalyticSolver, sols: &Solutions, q0: &[f64]) -> Value {
    json!({
        "solver": "analytic",
        "joints": solver.joint_names(),
        "solutions": sols
            .as_slice()
            .iter()
            .map(|s| solution_json(solver, s, q0))
            .collect::<Vec<_>>(),
    })
}

/// The single-solution JSON document (the nearest within the limits).
pub fn nearest_json(solver: &AnalyticSolver, s: &Solution, q0: &[f64]) -> Value {
    let mut v = solution_json(solver, s, q0);
    let r = report(s);
    let o = v.as_object_mut().expect("an object");
    o.insert("solver".into(), json!("analytic"));
    o.insert("iterations".into(), json!(r.iterations));
    o.insert("num_random_restarts".into(), json!(r.num_random_restarts));
    o.insert("pose_error_norm".into(), json!(r.pose_error_norm));
    o.insert("exit_flag".into(), json!(r.exit_flag.code()));
    o.insert("status".into(), json!(r.status.as_str()));
    v
}

fn fmt_config(q: &[f64]) -> String {
    q.iter()
        .map(|v| format!("{v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Solves `target` for `body` in closed form and prints every solution (`all`) or the nearest
/// within the joint limits to `initial_guess`, as text or JSON.
pub fn run(
    model: &Model,
    body: &str,
    target: &Pose,
    initial_guess: &[f64],
    all: bool,
    json: bool,
) -> Result<()> {
    let solver = AnalyticSolver::new(model, body)?;
    let mut ws = model.workspace();
    let sols = solver.solve(&mut ws, target, initial_guess)?;
    if all {
        if json {
            return crate::common::print_json(&all_json(&solver, &sols, initial_guess));
        }
        if sols.is_empty() {
            println!("no solution: the pose is out of reach of '{body}'");
            return Ok(());
        }
        let inside = sols.within_limits().count();
        println!(
            "{} solutions for '{body}' ({inside} within the joint limits, {} outside); joints {}",
            sols.len(),
            sols.len() - inside,
            solver.joint_names().join(", ")
        );
        for (k, s) in sols.as_slice().iter().enumerate() {
            let sing = singularity_names(&s.singular);
            println!(
                "{:>2}. {}{}{}\n    config [{}]  pose error {:.2e}  distance {:.4}",
                k + 1,
                s.branch,
                if s.within_limits {
                    ""
                } else {
                    "  (outside the limits)"
                },
                if sing.is_empty() {
                    String::new()
                } else {
                    format!("  singular: {}", sing.join(", "))
                },
                fmt_config(&solver.config(s, initial_guess)),
                s.pose_error_norm(),
                s.distance
            );
        }
        return Ok(());
    }
    let Some(s) = sols.nearest() else {
        if sols.is_empty() {
            bail!("the pose is out of reach of '{body}': no closed-form solution");
        }
        bail!(
            "none of the {} closed-form solutions is within the joint limits (use --all to see them)",
            sols.len()
        );
    };
    if json {
        return crate::common::print_json(&nearest_json(&solver, s, initial_guess));
    }
    let r = report(s);
    println!("config: [{}]", fmt_config(&solver.config(s, initial_guess)));
    println!("branch: {}", s.branch);
    if s.singular.any() {
        println!("singular: {}", singularity_names(&s.singular).join(", "));
    }
    println!(
        "status: {}  pose error norm: {:.3e}  iterations: {}  restarts: {}  exit flag: {} (closed form)",
        r.status,
        r.pose_error_norm,
        r.iterations,
        r.num_random_restarts,
        r.exit_flag.code()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_documents_follow_the_schema() {
        let model = armlab::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(&model, "link6").unwrap();
        let mut ws = model.workspace();
        let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
        let target = *model
            .forward_kinematics(&mut ws, &q)
            .unwrap()
            .pose(solver.body());
        let home = model.home_configuration();
        let sols = solver.solve(&mut ws, &target, &home).unwrap();
        let v = all_json(&solver, &sols, &home);
        let arr = v["solutions"].as_array().unwrap();
        assert_eq!(arr.len(), sols.len());
        // q itself is inside the Mover6 limits, so at least one is within them and it
        // reproduces the pose.
        assert!(arr.iter().any(|s| s["within_limits"] == json!(true)));
        for s in arr {
            assert_eq!(s["config"].as_array().unwrap().len(), 6);
            assert!(s["pose_error"].as_f64().unwrap() < 1e-9);
            assert!(s["branch"].as_str().unwrap().starts_with("shoulder "));
        }
        let n = nearest_json(&solver, sols.nearest().unwrap(), &q);
        assert_eq!(n["exit_flag"], json!(0));
        assert_eq!(n["status"], json!("success"));
        assert_eq!(n["iterations"], json!(0));
        // From q itself, the nearest solution is q.
        let c: Vec<f64> = serde_json::from_value(n["config"].clone()).unwrap();
        let nearest_from_q = solver.solve(&mut ws, &target, &q).unwrap();
        let c_q = solver.config(nearest_from_q.nearest().unwrap(), &q);
        assert!(c_q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
        assert_eq!(c.len(), 6);
    }

    #[test]
    fn every_output_mode_runs() {
        let model = armlab::robots::mover6().unwrap().compile().unwrap();
        let mut ws = model.workspace();
        let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
        let f = model.frame("link6").unwrap();
        let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(f);
        let home = model.home_configuration();
        for (all, json) in [(false, false), (false, true), (true, false), (true, true)] {
            run(&model, "link6", &target, &home, all, json).unwrap();
        }
        // Out of reach: an error without --all, an empty list with it.
        let far = armlab::spatial::pose_from_xyz_rpy([3.0, 0.0, 0.0], [0.0; 3]);
        let e = run(&model, "link6", &far, &home, false, false).unwrap_err();
        assert!(e.to_string().contains("out of reach"), "{e}");
        run(&model, "link6", &far, &home, true, true).unwrap();
    }

    #[test]
    fn refusal_is_an_error() {
        let model = armlab::robots::mover6().unwrap().compile().unwrap();
        let target = Pose::identity();
        let e = run(&model, "link5", &target, &[0.0; 6], false, true).unwrap_err();
        assert!(e.to_string().contains("no closed-form IK for body 'link5'"));
    }
}
