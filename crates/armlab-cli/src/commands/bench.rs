//! `armlab bench ROBOT [--body B] [--samples N] [--seed S] [--json]`: a reliability and speed
//! report of the numeric IK solvers on any robot.
//!
//! Draws N random configurations within the limits (ChaCha8 seeded by S), takes the body's pose
//! at each as a target, solves each from the home configuration with each solver (the toolbox's
//! default parameters, restart seed 0), and reports per solver the success rate, the median,
//! mean, 95th and 99th percentile wall time per solve, the worst pose error among the
//! successes and the false successes (a reported success whose configuration, by the model's
//! own FK, misses the target by more than [`FALSE_SUCCESS_TOLERANCE`] or leaves the limits);
//! plus the time per forward-kinematics and per Jacobian call. Every solver runs through the one
//! IK interface ([`armlab::ik::IkSolver`]) in one loop; the closed form where the chain has one.

use crate::common;
use anyhow::Result;
use armlab::ik::{
    new_solver, pose_error_norm, pose_miss, Algorithm, IkParams, IkSolution, IkSolver, IkStatus,
    Weights,
};
use armlab::spatial::Pose;
use armlab::{FrameId, JacobianFrame, Model};
use rand::SeedableRng;
use std::sync::Arc;
use std::time::Instant;

/// A success whose configuration misses the target by more than this (metres, and radians of
/// orientation), by the model's FK, is a false success (the peers' protocol).
pub const FALSE_SUCCESS_TOLERANCE: f64 = 1e-4;

/// The most `--samples` (targets) one bench run takes.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Arguments of `armlab bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// The end-effector body (default: the last body).
    #[arg(long)]
    pub body: Option<String>,
    /// Number of random reachable targets (1..=1000000).
    #[arg(long, default_value_t = 1000, value_parser = common::in_range(1usize, MAX_SAMPLES))]
    pub samples: usize,
    /// Seed of the random configurations.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON: `{"robot", "body", "samples", "seed", "fk_ns", "jacobian_ns", "solvers":
    /// [{"solver": "bfgs"|"lm"|"analytic", "successes", "success_rate", "median_us", "mean_us",
    /// "p95_us", "p99_us", "worst_success_error", "false_successes", "median_iterations",
    /// "random_restarts"}], "analytic_refused"}`.
    #[arg(long)]
    pub json: bool,
}

/// One solver's figures.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SolverReport {
    /// `bfgs`, `lm` or `analytic`.
    pub solver: &'static str,
    /// Solves with status `success`.
    pub successes: usize,
    /// `successes / samples`.
    pub success_rate: f64,
    /// Median wall time per solve, microseconds.
    pub median_us: f64,
    /// Mean wall time per solve, microseconds.
    pub mean_us: f64,
    /// 95th percentile wall time per solve, microseconds.
    pub p95_us: f64,
    /// 99th percentile wall time per solve, microseconds.
    pub p99_us: f64,
    /// The largest pose error norm among the successes (re-computed from FK).
    pub worst_success_error: f64,
    /// Successes that miss the target by more than [`FALSE_SUCCESS_TOLERANCE`] by the
    /// model's FK, or leave the joint limits.
    pub false_successes: usize,
    /// Median iterations per solve.
    pub median_iterations: usize,
    /// Random restarts over all solves.
    pub random_restarts: usize,
}

/// Solves every target from `q0` with `ik` and measures it: the one bench loop of every
/// solver. One untimed pass over the first 1000 targets first (warm caches and branch
/// predictors); then each solve timed with its own `Instant`. Success is the solver's own
/// status; each success is checked by the model's FK ([`pose_miss`]) and the limits.
fn bench_solver(
    ik: &mut dyn IkSolver,
    model: &Model,
    frame: FrameId,
    targets: &[Pose],
    q0: &[f64],
    mut progress: impl FnMut(usize),
) -> Result<SolverReport> {
    let w = Weights::ONES;
    let mut ws = model.workspace();
    let mut sol = IkSolution::new(model.nq());
    for t in targets.iter().take(1000) {
        ik.solve_into(frame, t, &w, q0, &mut sol)?;
    }
    let mut times = Vec::with_capacity(targets.len());
    let mut iters = Vec::with_capacity(targets.len());
    let (mut ok, mut worst, mut restarts, mut false_ok) = (0, 0.0f64, 0, 0);
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    for (i, t) in targets.iter().enumerate() {
        let t0 = Instant::now();
        ik.solve_into(frame, t, &w, q0, &mut sol)?;
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        let r = &sol.report;
        iters.push(r.iterations);
        restarts += r.num_random_restarts;
        if r.status == IkStatus::Success {
            ok += 1;
            let got = *model.forward_kinematics(&mut ws, &sol.config)?.pose(frame);
            worst = worst.max(pose_error_norm(t, &got, &w));
            let miss = pose_miss(model, &mut ws, frame, t, &sol.config)?;
            let inside = (0..lo.len()).all(|k| sol.config[k] >= lo[k] && sol.config[k] <= hi[k]);
            if !inside || !miss.within(FALSE_SUCCESS_TOLERANCE, FALSE_SUCCESS_TOLERANCE) {
                false_ok += 1;
            }
        }
        progress(i);
    }
    let n = targets.len();
    let mean = times.iter().sum::<f64>() / n as f64;
    times.sort_by(f64::total_cmp);
    iters.sort_unstable();
    Ok(SolverReport {
        solver: ik.algorithm().name(),
        successes: ok,
        success_rate: ok as f64 / n as f64,
        median_us: percentile(&times, 0.5),
        mean_us: mean,
        p95_us: percentile(&times, 0.95),
        p99_us: percentile(&times, 0.99),
        worst_success_error: worst,
        false_successes: false_ok,
        median_iterations: iters[iters.len() / 2],
        random_restarts: restarts,
    })
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.robot, &a.desc)?;
    let body = common::body_or_last(&model, a.body.as_deref())?;
    let frame = model.body_frame(&body, "it cannot be the end effector of inverse kinematics")?;
    if a.samples == 0 {
        anyhow::bail!("--samples must be at least 1");
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let mut ws = model.workspace();
    let configs: Vec<Vec<f64>> = (0..a.samples)
        .map(|_| model.random_configuration(&mut rng))
        .collect();
    let targets: Vec<_> = configs
        .iter()
        .map(|q| model.forward_kinematics(&mut ws, q).map(|k| *k.pose(frame)))
        .collect::<armlab::Result<_>>()?;

    // FK and Jacobian time per call: the median over batches of 1000 calls (robust to the
    // process being descheduled on a shared machine).
    let (fk_ns, fk_jac_ns) = {
        let mut sink = 0.0;
        let mut fk_batches = Vec::new();
        let mut jac_batches = Vec::new();
        for b in 0..200 {
            let t0 = Instant::now();
            for i in 0..1000 {
                let q = &configs[(b * 1000 + i) % configs.len()];
                let k = model.forward_kinematics(&mut ws, q)?;
                sink += k.pose(frame).translation.vector.x;
            }
            fk_batches.push(t0.elapsed().as_secs_f64());
            let t0 = Instant::now();
            for i in 0..1000 {
                let q = &configs[(b * 1000 + i) % configs.len()];
                let mut k = model.forward_kinematics(&mut ws, q)?;
                sink += k.jacobian(frame, JacobianFrame::Base)[(0, 0)];
            }
            jac_batches.push(t0.elapsed().as_secs_f64());
        }
        std::hint::black_box(sink);
        fk_batches.sort_by(f64::total_cmp);
        jac_batches.sort_by(f64::total_cmp);
        (fk_batches[100] * 1e6, jac_batches[100] * 1e6)
    };
    let jacobian_ns = (fk_jac_ns - fk_ns).max(0.0);

    let home = model.home_configuration();
    let model = Arc::new(model);
    let mut reports = Vec::new();
    let algorithms = [
        Algorithm::Bfgs,
        Algorithm::LevenbergMarquardt,
        Algorithm::Analytic,
    ];
    let mut solvers: Vec<Box<dyn IkSolver>> = Vec::new();
    let mut analytic_refused = None;
    for alg in algorithms {
        match new_solver(model.clone(), alg, IkParams::for_algorithm(alg), frame) {
            Ok(s) => solvers.push(s),
            // The closed form exists only for some chains: say why not and go on.
            Err(e) if alg == Algorithm::Analytic => analytic_refused = Some(e.to_string()),
            Err(e) => return Err(e.into()),
        }
    }
    let bar = indicatif::ProgressBar::new((a.samples * solvers.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>8} [{bar:40}] {pos}/{len} solves ({eta} left)",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    for (k, ik) in solvers.iter_mut().enumerate() {
        bar.set_message(ik.algorithm().name());
        let r = bench_solver(ik.as_mut(), &model, frame, &targets, &home, |i| {
            if i % 64 == 0 {
                bar.set_position((k * a.samples + i) as u64);
            }
        })?;
        reports.push(r);
    }
    bar.finish_and_clear();

    if a.json {
        common::print_json(&serde_json::json!({
            "robot": a.robot,
            "body": body,
            "samples": a.samples,
            "seed": a.seed,
            "fk_ns": fk_ns,
            "jacobian_ns": jacobian_ns,
            "solvers": reports,
            "analytic_refused": analytic_refused,
        }))
    } else {
        println!(
            "{} random reachable poses of '{body}' on {} (seed {}), solved from home:",
            a.samples, a.robot, a.seed
        );
        println!(
            "{:<8} {:>9} {:>11} {:>10} {:>10} {:>10} {:>10} {:>12} {:>6} {:>6} {:>9}",
            "solver",
            "success",
            "rate",
            "median",
            "mean",
            "p95",
            "p99",
            "worst err",
            "false",
            "iters",
            "restarts"
        );
        for r in &reports {
            println!(
                "{:<8} {:>9} {:>10.3}% {:>8.2}us {:>8.2}us {:>8.2}us {:>8.2}us {:>12.3e} {:>6} {:>6} {:>9}",
                r.solver,
                r.successes,
                100.0 * r.success_rate,
                r.median_us,
                r.mean_us,
                r.p95_us,
                r.p99_us,
                r.worst_success_error,
                r.false_successes,
                r.median_iterations,
                r.random_restarts
            );
        }
        if let Some(why) = &analytic_refused {
            println!("analytic: not available for this chain ({why})");
        } else {
            println!("analytic: all solutions per pose (time per pose), success = a solution within limits");
        }
        println!("forward kinematics: {fk_ns:.1} ns per call; Jacobian (after FK): {jacobian_ns:.1} ns per call");
        Ok(())
    }
}
