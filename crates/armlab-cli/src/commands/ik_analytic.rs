//! `armlab ik ROBOT --solver analytic [--all]`: the closed form, called by the `ik` command. A
//! 6R chain of no closed-form family is solved by the general search
//! ([`Arrangement::GeneralSearch`]), which may miss solutions: the output says so (text: a
//! line naming the method and why no family applies; JSON: `"method": "general search"`,
//! `"may_miss_solutions": true`; the branch names read `search solution k of n found (the
//! search may miss others)`).
//!
//! JSON with `--all`:
//! `{"solver": "analytic", "method": "closed form"|"general search", "may_miss_solutions":
//! false, "joints": [6 names], "solutions": [{"config": [nq values], "branch":
//! "shoulder front, elbow up, wrist not flipped", "within_limits": true, "pose_error": e,
//! "distance": d, "singularities": ["wrist aligned", ...]}, ...]}`, within the limits first,
//! each group nearest the initial guess first; `pose_error` is the unweighted
//! `PoseErrorNorm` of the configuration by forward kinematics; `distance` is the joint-space
//! distance of the six chain joints from the initial guess.
//!
//! JSON without `--all`: the nearest solution within the limits, with the shared report fields:
//! `{"solver": "analytic", "config", "branch", "within_limits", "pose_error", "distance",
//! "singularities", "may_miss_solutions", "iterations": 0, "num_random_restarts": 0,
//! "pose_error_norm", "exit_flag": 0, "status": "success"}`. With no solution within the
//! limits (out of reach, or every branch outside them) it answers as the numeric solvers do, exit
//! status 0: a `warning:` line on stderr says why, and the answer is the best available one
//! (the initial guess, clamped into the limits): `{"solver": "analytic", "config", "branch":
//! null, "may_miss_solutions", "iterations", "num_random_restarts", "pose_error_norm",
//! "exit_flag", "status": "best available"}`.

use anyhow::{anyhow, Result};
use armlab::ik::analytic::{AnalyticSolver, Arrangement, Singularities, Solution, Solutions};
use armlab::ik::{new_solver, Algorithm, IkParams, IkSolution, IkWarning};
use armlab::spatial::Pose;
use armlab::Model;
use serde_json::{json, Value};
use std::sync::Arc;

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

fn solution_json(config: &[f64], s: &Solution) -> Value {
    json!({
        "config": config,
        "branch": s.branch.to_string(),
        "within_limits": s.within_limits,
        "pose_error": s.pose_error_norm(),
        "distance": s.distance,
        "singularities": singularity_names(&s.singular),
    })
}

/// The name of the method that solved the chain.
fn method(solver: &AnalyticSolver) -> &'static str {
    if solver.arrangement() == Arrangement::GeneralSearch {
        "general search"
    } else {
        "closed form"
    }
}

/// The `--all` JSON document.
pub fn all_json(solver: &AnalyticSolver, sols: &Solutions, q0: &[f64]) -> Value {
    json!({
        "solver": "analytic",
        "method": method(solver),
        "may_miss_solutions": sols.may_miss_solutions(),
        "joints": solver.joint_names(),
        "solutions": sols
            .as_slice()
            .iter()
            .map(|s| solution_json(&solver.config(s, q0), s))
            .collect::<Vec<_>>(),
    })
}

/// The single-solution JSON document: the closed form's answer through the one IK
/// interface (its branch and the shared report fields). `None` when the answer has no branch.
pub fn nearest_json(sol: &IkSolution) -> Option<Value> {
    let s = sol.branch.as_ref()?;
    let mut v = solution_json(&sol.config, s);
    let r = &sol.report;
    let o = v.as_object_mut()?;
    o.insert("solver".into(), json!("analytic"));
    o.insert("may_miss_solutions".into(), json!(searched(sol).is_some()));
    o.insert("iterations".into(), json!(r.iterations));
    o.insert("num_random_restarts".into(), json!(r.num_random_restarts));
    o.insert("pose_error_norm".into(), json!(r.pose_error_norm));
    o.insert("exit_flag".into(), json!(r.exit_flag.code()));
    o.insert("status".into(), json!(r.status.as_str()));
    Some(v)
}

/// `Some(found)` when the answer comes from the general search (its warning).
fn searched(sol: &IkSolution) -> Option<usize> {
    sol.warnings.iter().find_map(|w| match w {
        IkWarning::SearchMayMissSolutions { found } => Some(*found),
        _ => None,
    })
}

fn fmt_config(q: &[f64]) -> String {
    q.iter()
        .map(|v| format!("{v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Prints every closed-form solution of `target` for `body` (`--all`), within the limits first,
/// each group nearest `initial_guess` first, as text or JSON.
pub fn run_all(
    model: impl Into<Arc<Model>>,
    body: &str,
    target: &Pose,
    initial_guess: &[f64],
    json: bool,
) -> Result<()> {
    let model: Arc<Model> = model.into();
    let mut ws = model.workspace();
    let frame = model.body_frame(body, "it cannot be an end effector")?;
    let analytic = Algorithm::Analytic;
    let ik = new_solver(model, analytic, IkParams::for_algorithm(analytic), frame)?;
    let solver = ik
        .as_analytic()
        .ok_or_else(|| anyhow!("internal: no closed-form solver for '{body}'"))?;
    let sols = solver.solve_all(&mut ws, target, initial_guess)?;
    if json {
        return crate::common::print_json(&all_json(solver, &sols, initial_guess));
    }
    if let Some(why) = solver.closed_form_refusal() {
        outln!(
            "no closed-form family ({why}): solved by the general search, which may miss solutions"
        );
    }
    if sols.is_empty() {
        if sols.may_miss_solutions() {
            outln!("no solution found for '{body}' (the pose may be out of reach)");
        } else {
            outln!("no solution: the pose is out of reach of '{body}'");
        }
        return Ok(());
    }
    let inside = sols.within_limits().count();
    outln!(
        "{} solutions for '{body}' ({inside} within the joint limits, {} outside); joints {}",
        sols.len(),
        sols.len() - inside,
        solver.joint_names().join(", ")
    );
    for (k, s) in sols.as_slice().iter().enumerate() {
        let sing = singularity_names(&s.singular);
        outln!(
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
    Ok(())
}

/// Why the closed form has no answer within the limits (for an answer without a branch).
fn no_answer_reason(body: &str, sol: &IkSolution) -> String {
    let outside = sol.warnings.iter().find_map(|w| match w {
        IkWarning::NoClosedFormWithinLimits { outside_limits } => Some(*outside_limits),
        _ => None,
    });
    match outside {
        Some(0) | None if searched(sol) == Some(0) => format!(
            "the general search found no solution for '{body}' (the pose may be out of reach; the search may miss solutions)"
        ),
        Some(0) | None => format!("the pose is out of reach of '{body}': no closed-form solution"),
        Some(n) => format!(
            "none of the {n} closed-form solutions is within the joint limits (use --all to see them)"
        ),
    }
}

/// Prints the closed form's answer (the nearest solution within the limits) for `body`, as
/// text or JSON. Where there is none (out of reach, or every branch outside the limits) it
/// behaves as the numeric solvers do: the reason as a `warning:` line on stderr, then the best
/// available answer (the initial guess, clamped into the limits) with status `best available`
/// and its pose error norm, exit status 0 (JSON: the same keys with `"branch": null` and no
/// `within_limits`, `pose_error`, `distance`, `singularities`).
pub fn print_nearest(body: &str, sol: &IkSolution, json: bool) -> Result<()> {
    let found = searched(sol);
    let Some(s) = sol.branch.as_ref() else {
        let why = no_answer_reason(body, sol);
        eprintln!("warning: {why}");
        let r = &sol.report;
        if json {
            return crate::common::print_json(&json!({
                "solver": "analytic",
                "config": sol.config,
                "branch": Value::Null,
                "may_miss_solutions": found.is_some(),
                "iterations": r.iterations,
                "num_random_restarts": r.num_random_restarts,
                "pose_error_norm": r.pose_error_norm,
                "exit_flag": r.exit_flag.code(),
                "status": r.status.as_str(),
            }));
        }
        outln!("config: [{}]", fmt_config(&sol.config));
        outln!("branch: none ({why})");
        outln!(
            "status: {}  pose error norm: {:.3e}  exit flag: {}",
            r.status,
            r.pose_error_norm,
            r.exit_flag.code()
        );
        return Ok(());
    };
    if json {
        if let Some(v) = nearest_json(sol) {
            return crate::common::print_json(&v);
        }
    }
    let r = &sol.report;
    outln!("config: [{}]", fmt_config(&sol.config));
    outln!("branch: {}", s.branch);
    if let Some(found) = found {
        // The warning's own text.
        outln!("{}", IkWarning::SearchMayMissSolutions { found });
    }
    if s.singular.any() {
        outln!("singular: {}", singularity_names(&s.singular).join(", "));
    }
    outln!(
        "status: {}  pose error norm: {:.3e}  iterations: {}  restarts: {}  exit flag: {} ({})",
        r.status,
        r.pose_error_norm,
        r.iterations,
        r.num_random_restarts,
        r.exit_flag.code(),
        if found.is_some() {
            "closed form: the general search"
        } else {
            "closed form"
        }
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use armlab::ik::{new_solver, Algorithm, IkParams, Weights};
    use std::sync::Arc;

    fn mover6() -> Model {
        armlab::robots::mover6().unwrap().compile().unwrap()
    }

    fn nearest(model: &Model, target: &Pose, q0: &[f64]) -> IkSolution {
        let f = model.frame("link6").unwrap();
        let mut ik = new_solver(
            Arc::new(model.clone()),
            Algorithm::Analytic,
            IkParams::bfgs(),
            f,
        )
        .unwrap();
        ik.solve(f, target, &Weights::ONES, q0).unwrap()
    }

    #[test]
    fn json_documents_follow_the_schema() {
        let model = mover6();
        let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
        let mut ws = model.workspace();
        let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
        let target = *model
            .forward_kinematics(&mut ws, &q)
            .unwrap()
            .pose(solver.body());
        let home = model.home_configuration();
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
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
        let n = nearest_json(&nearest(&model, &target, &q)).unwrap();
        assert_eq!(n["exit_flag"], json!(0));
        assert_eq!(n["status"], json!("success"));
        assert_eq!(n["iterations"], json!(0));
        // From q itself, the nearest solution is q.
        let c: Vec<f64> = serde_json::from_value(n["config"].clone()).unwrap();
        let nearest_from_q = solver.solve_all(&mut ws, &target, &q).unwrap();
        let c_q = solver.config(nearest_from_q.nearest().unwrap(), &q);
        assert!(c_q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
        assert!(c.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
        assert_eq!(c.len(), 6);
    }

    #[test]
    fn every_output_mode_runs() {
        let model = mover6();
        let mut ws = model.workspace();
        let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
        let f = model.frame("link6").unwrap();
        let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(f);
        let home = model.home_configuration();
        for json in [false, true] {
            print_nearest("link6", &nearest(&model, &target, &home), json).unwrap();
            run_all(model.clone(), "link6", &target, &home, json).unwrap();
        }
        // Out of reach: the best available answer with its status (as the numeric solvers
        // give), not an error; an empty list with --all.
        let far = armlab::spatial::pose_from_xyz_rpy([3.0, 0.0, 0.0], [0.0; 3]);
        let sol = nearest(&model, &far, &home);
        assert!(no_answer_reason("link6", &sol).contains("out of reach"));
        assert_eq!(sol.report.status, armlab::ik::IkStatus::BestAvailable);
        // The best available answer is the initial guess (home is within the limits), and
        // its pose error norm is the distance from FK(home) to the target.
        assert_eq!(sol.config, home);
        for json in [false, true] {
            print_nearest("link6", &sol, json).unwrap();
        }
        run_all(model.clone(), "link6", &far, &home, true).unwrap();
    }

    /// A 6R chain of no closed-form family (axes tilted and offset every way): the general
    /// search answers, and every document says it may miss solutions.
    fn general_chain() -> Model {
        use armlab::{Joint, RigidBody, RigidBodyTree};
        let rows: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
            ([0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.05, 0.02, 0.2], [0.4, 0.1, 0.0], [0.0, 1.0, 0.2]),
            ([0.25, -0.03, 0.05], [-0.3, 0.2, 0.5], [0.1, 1.0, 0.0]),
            ([0.1, 0.04, 0.2], [0.2, -0.6, 0.1], [1.0, 0.0, 0.3]),
            ([0.02, 0.1, 0.08], [0.7, 0.0, -0.2], [0.0, 0.3, 1.0]),
            ([0.06, -0.02, 0.07], [0.0, 0.5, 0.3], [1.0, 0.2, 0.0]),
        ];
        let mut t = RigidBodyTree::new("base").unwrap();
        let mut parent = "base".to_string();
        for (k, (xyz, rpy, axis)) in rows.iter().enumerate() {
            let name = format!("l{}", k + 1);
            let mut b = RigidBody::new(&name).unwrap();
            let mut j = Joint::revolute(format!("j{}", k + 1), *axis).unwrap();
            j.set_position_limits(-3.0, 3.0).unwrap();
            j.set_transforms(
                armlab::spatial::pose_from_xyz_rpy(*xyz, *rpy),
                Pose::identity(),
            );
            b.set_joint(j);
            t.add_body(b, &parent).unwrap();
            parent = name;
        }
        t.compile().unwrap()
    }

    #[test]
    fn a_chain_of_no_family_is_searched_and_says_so() {
        let model = general_chain();
        let solver = AnalyticSolver::new(model.clone(), "l6").unwrap();
        assert_eq!(solver.arrangement(), Arrangement::GeneralSearch);
        let mut ws = model.workspace();
        let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
        let f = model.frame("l6").unwrap();
        let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(f);
        let home = model.home_configuration();
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        let v = all_json(&solver, &sols, &home);
        assert_eq!(v["method"], json!("general search"));
        assert_eq!(v["may_miss_solutions"], json!(true));
        let arr = v["solutions"].as_array().unwrap();
        assert!(!arr.is_empty());
        for s in arr {
            assert!(s["pose_error"].as_f64().unwrap() < 1e-9);
            assert!(s["branch"]
                .as_str()
                .unwrap()
                .starts_with("search solution "));
        }
        let mut ik = new_solver(
            Arc::new(model.clone()),
            Algorithm::Analytic,
            IkParams::bfgs(),
            f,
        )
        .unwrap();
        let sol = ik.solve(f, &target, &Weights::ONES, &home).unwrap();
        let n = nearest_json(&sol).unwrap();
        assert_eq!(n["may_miss_solutions"], json!(true));
        assert_eq!(n["status"], json!("success"));
        for json in [false, true] {
            print_nearest("l6", &sol, json).unwrap();
            run_all(model.clone(), "l6", &target, &home, json).unwrap();
        }
        // The families' documents say the opposite.
        let m6 = mover6();
        let s6 = AnalyticSolver::new(m6.clone(), "link6").unwrap();
        let t6 = *m6
            .forward_kinematics(&mut m6.workspace(), &q)
            .unwrap()
            .pose(s6.body());
        let sols6 = s6.solve_all(&mut m6.workspace(), &t6, &home).unwrap();
        let v6 = all_json(&s6, &sols6, &home);
        assert_eq!(v6["method"], json!("closed form"));
        assert_eq!(v6["may_miss_solutions"], json!(false));
        let n6 = nearest_json(&nearest(&m6, &t6, &home)).unwrap();
        assert_eq!(n6["may_miss_solutions"], json!(false));
    }

    #[test]
    fn refusal_is_an_error() {
        let model = mover6();
        let target = Pose::identity();
        let e = run_all(model, "link5", &target, &[0.0; 6], true).unwrap_err();
        assert!(e.to_string().contains("no closed-form IK for body 'link5'"));
    }
}
