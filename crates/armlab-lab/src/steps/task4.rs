//! Task 4 of the lab sheet: inverse kinematics of the Mover6. A random configuration and its
//! link6 pose (the target), IK from home, Task 4a (the same solve repeated) and Task 4b (other
//! initial guesses).
//!
//! Every inverse-kinematics call of the lab is in one function here, `solve_all`: the numeric
//! solves of this section and the closed-form branches that [`super::task4_branches`] reports,
//! all through the private `solvers` module; the rest of the file writes the report from their
//! answers.

use super::{deg, load_mover6::Mover6, yes_no};
use crate::doc::Block;
use crate::posture::{config_distance, distinct, inside_driver_limits, posture};
use crate::report::{rows, Report};
use crate::seeds::{task4_guess, task4_random, task4_restart_seed};
use crate::solvers::{self, Branch};
use crate::Result;
use armlab::ik::{pose_error_norm, IkParams, IkSolution, Weights};
use armlab::spatial::{pose_to_tform, Pose};
use armlab::Model;
use armlab_viz::{Layout, View};
use std::sync::Arc;

/// The lab's IK weights: orientation x y z, position x y z.
pub const LAB_WEIGHTS: [f64; 6] = [0.25, 0.25, 0.25, 1.0, 1.0, 1.0];
/// Repeated solves in Task 4a.
pub const REPEATS: usize = 5;
/// Other initial guesses in Task 4b.
pub const GUESSES: usize = 8;

/// The parameters of every Task 4 solve: the toolbox's BFGS defaults with the time budget
/// lifted (an hour), so only the iteration limit stops a solve and the report is reproducible;
/// `seed` seeds the random restarts.
pub fn task4_params(seed: u64) -> IkParams {
    IkParams {
        max_time: std::time::Duration::from_secs(3600),
        seed,
        ..IkParams::bfgs()
    }
}

/// What Task 4 found, for the closed-form branch section.
#[derive(Debug, Clone)]
pub struct Task4 {
    /// The IK target: link6's pose at the random configuration, in the base frame.
    pub target: Pose,
    /// Every closed-form branch for `target`.
    pub(crate) branches: Vec<Branch>,
}

/// The answers of every IK solve of Task 4.
struct Solves {
    /// The solve from home (restart seed 0).
    from_home: IkSolution,
    /// Task 4a: the solve from home with restart seeds `0..REPEATS` (the first is `from_home`
    /// again).
    repeats: Vec<IkSolution>,
    /// Task 4b: the initial guesses.
    guesses: Vec<Vec<f64>>,
    /// Task 4b: the solve from each guess (restart seed 0).
    from_guesses: Vec<IkSolution>,
    /// Every closed-form branch, the reference configuration being home.
    branches: Vec<Branch>,
}

/// Every inverse-kinematics solve of Task 4, for `target` on `model`, with the lab's weights
/// and seeds derived from `seed`.
fn solve_all(model: &Arc<Model>, target: &Pose, seed: u64) -> Result<Solves> {
    let weights = Weights::new(LAB_WEIGHTS)?;
    let home = model.home_configuration();
    let params = task4_params(task4_restart_seed(seed, 0));
    let from_home = solvers::numeric(model, "link6", target, &weights, &home, &params)?;
    let mut repeats = Vec::with_capacity(REPEATS);
    for k in 0..REPEATS {
        let p = task4_params(task4_restart_seed(seed, k));
        repeats.push(solvers::numeric(
            model, "link6", target, &weights, &home, &p,
        )?);
    }
    let guesses: Vec<Vec<f64>> = (0..GUESSES).map(|k| task4_guess(model, seed, k)).collect();
    let mut from_guesses = Vec::with_capacity(GUESSES);
    for g in &guesses {
        from_guesses.push(solvers::numeric(
            model, "link6", target, &weights, g, &params,
        )?);
    }
    let branches = solvers::closed_form(model, "link6", target, &home)?;
    Ok(Solves {
        from_home,
        repeats,
        guesses,
        from_guesses,
        branches,
    })
}

/// The solver's report of `s` as a table and as values `id`.
fn solution_table(r: &mut Report, id: &str, s: &IkSolution) {
    let rep = &s.report;
    r.block(Block::Table(
        vec!["solver report".into(), "value".into()],
        vec![
            vec!["Iterations".into(), rep.iterations.to_string()],
            vec![
                "NumRandomRestarts".into(),
                rep.num_random_restarts.to_string(),
            ],
            vec![
                "PoseErrorNorm".into(),
                format!("{:.3e}", rep.pose_error_norm),
            ],
            vec![
                "ExitFlag".into(),
                format!("{} ({:?})", rep.exit_flag.code(), rep.exit_flag),
            ],
            vec!["Status".into(), rep.status.to_string()],
        ],
    ));
    r.values(
        id,
        vec![vec![
            rep.iterations as f64,
            rep.num_random_restarts as f64,
            rep.pose_error_norm,
            rep.exit_flag.code() as f64,
        ]],
    );
}

/// Task 4: a random configuration of step 5's Mover6 (from `seed`), its pose, IK from home,
/// 4a and 4b.
pub fn run(r: &mut Report, mover6: &Mover6, seed: u64) -> Result<Task4> {
    r.heading(2, "Task 4: inverse kinematics", "task-4");
    let model = &mover6.model;
    let q_rand = task4_random(model, seed);
    r.para(&format!(
        "Task 4 uses the Mover6 imported from the URDF, as the lab does: every joint is \
         continuous, so `random_configuration_seeded({seed})` draws each joint from N(0, 1) (the \
         toolbox's rule for unbounded joints) and the solver's random restarts are uniform in a \
         2 pi window around the initial guess. Where a table says whether a configuration is \
         inside the driver's limits, it means the real arm's limits of CPR's driver (joint 1 \
         +-130 deg, joint 2 -50..60, joint 3 -110..75, joint 4 +-140, joint 5 -70..60, joint 6 \
         +-120), angles wrapped to (-180, 180] deg. The random configuration (values \
         `task4.random`, rad; `task4.random-deg`, deg):"
    ));
    r.values("task4.random", vec![q_rand.clone()]);
    r.values("task4.random-deg", vec![deg(&q_rand)]);
    let mut ws = model.workspace();
    let t = model.get_transform(&mut ws, &q_rand, "link6", None)?;
    r.para("Its link6 pose, the IK target (values `task4.target`):");
    r.values("task4.target", rows(&t));
    let target = armlab::spatial::tform_to_pose(&t, "task 4 target")?;
    let solves = solve_all(model, &target, seed)?;
    let weights = Weights::new(LAB_WEIGHTS)?;
    r.heading(3, "IK from home", "task-4-ik");
    r.para(&format!(
        "`inverseKinematics` with weights {} (orientation x y z, position x y z), initial \
         guess = home, the {} solver with the toolbox's defaults (1500 iterations, solution \
         tolerance 1e-6), random restarts seeded with {} (derived from the lab seed); the time \
         budget is lifted so that the report does not depend on the machine's speed. The lab's reference MATLAB solve \
         took 49 iterations.",
        format!("{LAB_WEIGHTS:?}").replace(".0,", ",").replace(".0]", "]"),
        solvers::NUMERIC_NAME,
        task4_restart_seed(seed, 0)
    ));
    let sol = &solves.from_home;
    r.para("The solution (values `task4.solution`, rad; `task4.solution-deg`, deg):");
    r.values("task4.solution", vec![sol.config.clone()]);
    r.values("task4.solution-deg", vec![deg(&sol.config)]);
    r.para(
        "The solver's report (values `task4.report`: iterations, restarts, pose error norm, \
         exit flag):",
    );
    solution_table(r, "task4.report", sol);
    let kin = model.forward_kinematics(&mut ws, &sol.config)?;
    let reached = *kin.pose(model.frame("link6")?);
    let err = pose_error_norm(&target, &reached, &weights);
    let joint_diff = config_distance(&sol.config, &q_rand);
    r.para(
        "Check: the solution's link6 pose (values `task4.solution-pose`); the weighted pose \
         error recomputed from it and the largest joint difference from the random \
         configuration in rad (values `task4.check`). The pose matches; the joints need not: \
         the arm can hold the same flange pose in several ways.",
    );
    r.values("task4.solution-pose", rows(&pose_to_tform(&reached)));
    r.small("task4.check", vec![vec![err, joint_diff]]);
    r.figure(
        "task4-compare",
        "Task 4: the random configuration (left) and the IK solution from home (right)",
        model,
        &[q_rand.clone(), sol.config.clone()],
        &[
            "random configuration".into(),
            "IK solution from home".into(),
        ],
        View::default(),
        Layout::SideBySide,
        false,
    )?;
    task4a(r, &solves.repeats);
    task4b(r, model, &solves.guesses, &solves.from_guesses)?;
    Ok(Task4 {
        target,
        branches: solves.branches,
    })
}

/// Task 4a: the same solve repeated, each with its own restart seed.
fn task4a(r: &mut Report, repeats: &[IkSolution]) {
    r.heading(3, "Task 4a: repeated solves", "task-4a");
    let sols_a: Vec<Vec<f64>> = repeats.iter().map(|s| s.config.clone()).collect();
    let (distinct_a, which_a) = distinct(&sols_a);
    r.para(&format!(
        "The same solve {REPEATS} times from home, each with its own restart seed (run 1 is the \
         solve above). armlab's solver is deterministic for a given seed (MATLAB's uses the \
         global random stream), so the runs can only differ where random restarts happened. \
         Distinct configurations found: {} (values `task4a.distinct`, one row each, rad).",
        distinct_a.len()
    ));
    let table_a: Vec<Vec<String>> = repeats
        .iter()
        .enumerate()
        .zip(&which_a)
        .map(|((k, sol), w)| {
            vec![
                (k + 1).to_string(),
                sol.report.status.to_string(),
                sol.report.iterations.to_string(),
                sol.report.num_random_restarts.to_string(),
                (w + 1).to_string(),
                yes_no(inside_driver_limits(&sol.config)),
            ]
        })
        .collect();
    r.block(Block::Table(
        vec![
            "run".into(),
            "status".into(),
            "iterations".into(),
            "restarts".into(),
            "distinct #".into(),
            "inside the driver's limits".into(),
        ],
        table_a,
    ));
    r.values("task4a.distinct", distinct_a);
}

/// Task 4b: the solves from other initial guesses, their postures and a picture.
fn task4b(
    r: &mut Report,
    model: &Model,
    guesses: &[Vec<f64>],
    from_guesses: &[IkSolution],
) -> Result<()> {
    r.heading(3, "Task 4b: other initial guesses", "task-4b");
    let sols_b: Vec<Vec<f64>> = from_guesses.iter().map(|s| s.config.clone()).collect();
    let (distinct_b, which_b) = distinct(&sols_b);
    r.para(&format!(
        "{GUESSES} random initial guesses (values `task4b.guesses`, one row each, rad), each \
         solved for the same target; the solutions (values `task4b.solutions`). Distinct \
         configurations: {} (values `task4b.distinct`). Posture: shoulder front/back (wrist \
         centre in front of or behind the turntable), elbow up/down (above or below the \
         shoulder-wrist line), wrist (sign of q5).",
        distinct_b.len()
    ));
    r.values("task4b.guesses", guesses.to_vec());
    r.values("task4b.solutions", sols_b.clone());
    let mut table_b = Vec::new();
    for (k, (s, sol)) in sols_b.iter().zip(from_guesses).enumerate() {
        let rep = &sol.report;
        let w = posture(model, s)?.words();
        table_b.push(vec![
            (k + 1).to_string(),
            rep.status.to_string(),
            rep.iterations.to_string(),
            (which_b[k] + 1).to_string(),
            w[0].into(),
            w[1].into(),
            w[2].into(),
            yes_no(inside_driver_limits(s)),
        ]);
    }
    r.block(Block::Table(
        vec![
            "guess".into(),
            "status".into(),
            "iterations".into(),
            "distinct #".into(),
            "shoulder".into(),
            "elbow".into(),
            "wrist".into(),
            "inside the driver's limits".into(),
        ],
        table_b,
    ));
    r.values("task4b.distinct", distinct_b.clone());
    let shown: Vec<Vec<f64>> = distinct_b.iter().take(6).cloned().collect();
    let labels: Vec<String> = (1..=shown.len())
        .map(|k| format!("distinct solution {k}"))
        .collect();
    r.figure(
        "task4b-distinct",
        "Task 4b: the distinct IK solutions overlaid (same flange pose)",
        model,
        &shown,
        &labels,
        View::default(),
        Layout::Overlay,
        false,
    )
}
