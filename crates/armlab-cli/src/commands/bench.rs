//! `armlab bench ROBOT [--body B] [--samples N] [--seed S] [--poses FILE]
//! [--initial-guess zero|home|random] [--json]`: a reliability and speed report of the IK
//! solvers on any robot.
//!
//! Draws N random configurations within the limits (ChaCha8 seeded by S), or reads them with
//! their targets from FILE (the peer-bench kit's `poses.json`: `{"q": [[..]], "T": [[[4x4]]]}`),
//! takes the body's pose at each as a target, solves each from the initial guess (default the
//! home configuration; the kit's protocol uses `zero`) with each solver (the toolbox's default
//! parameters, restart seed 0), and reports per solver the success rate, the median,
//! mean, 95th and 99th percentile wall time per solve, the worst pose error among the
//! successes and the false successes (a reported success whose configuration, by the model's
//! own FK, misses the target by more than [`FALSE_SUCCESS_TOLERANCE`] or leaves the limits);
//! plus the time per forward-kinematics and per Jacobian call. Every solver runs through the one
//! IK interface ([`armlab::ik::IkSolver`]) in one loop; the closed form where the chain has one.

use crate::common;
use anyhow::{bail, Result};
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
    /// Number of random reachable targets (1..=1000000, default 1000); with `--poses`, the
    /// first N of the file (default: all of it).
    #[arg(long, value_parser = common::in_range(1usize, MAX_SAMPLES))]
    pub samples: Option<usize>,
    /// Seed of the random configurations (and of `--initial-guess random`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Read the configurations and targets from FILE instead of drawing them: the peer-bench
    /// kit's format `{"q": [[q1,..,qn], ..], "T": [[[4 rows of 4]], ..]}` (radians, metres, the
    /// body's pose in the base frame), at most 1,000,000 poses and 256 MiB.
    #[arg(long, value_name = "FILE")]
    pub poses: Option<std::path::PathBuf>,
    /// Where every solve starts: the home configuration, all zeros, or a random configuration
    /// within the limits per target (seeded by `--seed`).
    #[arg(long, value_enum, default_value_t = InitialGuess::Home)]
    pub initial_guess: InitialGuess,
    /// Print JSON: `{"robot", "body", "samples", "seed", "poses", "initial_guess", "fk_ns",
    /// "jacobian_ns", "solvers": [{"solver": "bfgs"|"lm"|"analytic", "successes",
    /// "success_rate", "verified_rate", "median_us", "mean_us", "p95_us", "p99_us",
    /// "worst_success_error", "false_successes", "median_iterations", "random_restarts"}],
    /// "analytic_refused", "batch": {"threads", "fk_rows_per_s": [1 thread, threads],
    /// "ik_rows_per_s": [..], "fk_scaling", "ik_scaling"}}`.
    #[arg(long)]
    pub json: bool,
}

/// Where every solve of `armlab bench` starts (`--initial-guess`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InitialGuess {
    /// The home configuration (`homeConfiguration`).
    Home,
    /// Every joint at 0 (the peer-bench kit's protocol; a wrist singularity on the Mover6).
    Zero,
    /// A random configuration within the limits, a different one per target.
    Random,
}

impl InitialGuess {
    fn name(self) -> &'static str {
        match self {
            Self::Home => "home",
            Self::Zero => "zero",
            Self::Random => "random",
        }
    }
}

pub use super::bench_poses::{MAX_POSES, MAX_POSES_BYTES};

/// Reads a `--poses` file (streamed, shapes and counts checked as it is parsed:
/// [`super::bench_poses`]): its configurations and its targets (checked rigid), the first
/// `limit` of them.
fn read_poses(
    path: &std::path::Path,
    model: &Model,
    limit: Option<usize>,
) -> Result<(Vec<Vec<f64>>, Vec<Pose>)> {
    let shown = path.display();
    let nq = model.nq();
    let keep = limit.unwrap_or(MAX_POSES);
    let mut reader = std::io::BufReader::new(armlab_io::open_bounded(path, MAX_POSES_BYTES)?);
    let file = match super::bench_poses::parse(&mut reader, nq, keep) {
        Ok(f) => f,
        Err(e) => {
            if reader.get_ref().exceeded() {
                return Err(reader.get_ref().error(e.into()).into());
            }
            bail!("{shown}: not a poses file ({e}); expected {{\"q\": [[..]], \"T\": [[[4x4]]]}}")
        }
    };
    if file.count_q != file.count_t {
        bail!(
            "{shown}: {} configurations but {} targets",
            file.count_q,
            file.count_t
        );
    }
    if file.count_q == 0 {
        bail!("{shown}: no poses");
    }
    let n = keep.min(file.count_q);
    let mut targets = Vec::with_capacity(n);
    for (k, t) in file.t.chunks_exact(16).take(n).enumerate() {
        let m = nalgebra::Matrix4::from_row_slice(t);
        targets.push(armlab::spatial::tform_to_pose(
            &m,
            &format!("{shown}: T[{k}]"),
        )?);
    }
    let configs = (0..n)
        .map(|k| file.q[k * nq..(k + 1) * nq].to_vec())
        .collect();
    Ok((configs, targets))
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
    /// `(successes - false_successes) / samples`: the peer-bench kit's rate (the solver says
    /// success and FK of its answer is within [`FALSE_SUCCESS_TOLERANCE`], inside the limits).
    pub verified_rate: f64,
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

/// Solves every target `i` from `q0s[i % q0s.len()]` with `ik` and measures it: the one bench loop of every
/// solver. One untimed pass over the first 1000 targets first (warm caches and branch
/// predictors); then each solve timed with its own `Instant`. Success is the solver's own
/// status; each success is checked by the model's FK ([`pose_miss`]) and the limits.
fn bench_solver(
    ik: &mut dyn IkSolver,
    model: &Model,
    frame: FrameId,
    targets: &[Pose],
    q0s: &[Vec<f64>],
    mut progress: impl FnMut(usize),
) -> Result<SolverReport> {
    let w = Weights::ONES;
    let mut ws = model.workspace();
    let mut sol = IkSolution::new(model.nq());
    for (i, t) in targets.iter().enumerate().take(1000) {
        ik.solve_into(frame, t, &w, &q0s[i % q0s.len()], &mut sol)?;
    }
    let mut times = Vec::with_capacity(targets.len());
    let mut iters = Vec::with_capacity(targets.len());
    let (mut ok, mut worst, mut restarts, mut false_ok) = (0, 0.0f64, 0, 0);
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    for (i, t) in targets.iter().enumerate() {
        let q0 = &q0s[i % q0s.len()];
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
        verified_rate: (ok - false_ok) as f64 / n as f64,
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

/// Throughput of the library's batches ([`armlab::batch`]) on one thread and on every core.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BatchScaling {
    /// Threads of the second measurement (rayon's default: one per core).
    pub threads: usize,
    /// FK rows per second on 1 thread and on `threads`.
    pub fk_rows_per_s: [f64; 2],
    /// BFGS IK rows per second on 1 thread and on `threads`.
    pub ik_rows_per_s: [f64; 2],
    /// `fk_rows_per_s[1] / fk_rows_per_s[0]`.
    pub fk_scaling: f64,
    /// `ik_rows_per_s[1] / ik_rows_per_s[0]`.
    pub ik_scaling: f64,
}

/// Times `fk_rows` (at least 200,000 rows: the configurations repeated) and BFGS `ik_rows` (every
/// target, from `q0`) on a 1-thread pool and on one of rayon's default size, interleaved
/// three times; each figure is the best of three (the least disturbed on a shared machine).
fn batch_scaling(
    model: &Arc<Model>,
    frame: FrameId,
    configs: &[Vec<f64>],
    targets: &[Pose],
    q0: &[f64],
) -> Result<BatchScaling> {
    let threads = rayon::current_num_threads().max(1);
    let pools = [1, threads].map(|n| rayon::ThreadPoolBuilder::new().num_threads(n).build());
    let [Ok(one), Ok(all)] = pools else {
        bail!("could not start a thread pool for the batch figures");
    };
    let reps = 200_000usize.div_ceil(configs.len());
    let qs: Vec<f64> = (0..reps)
        .flat_map(|_| configs.iter().flatten().copied())
        .collect();
    let mut poses = vec![0.0; qs.len() / model.nq().max(1) * 16];
    let params = IkParams::for_algorithm(Algorithm::Bfgs);
    let job = armlab::batch::IkJob {
        algorithm: Algorithm::Bfgs,
        params: &params,
        body: frame,
        weights: &Weights::ONES,
        targets,
        guesses: q0,
    };
    let mut qout = vec![0.0; targets.len() * model.nq()];
    let mut reports = vec![armlab::batch::RowReport::default(); targets.len()];
    let (mut fk, mut ik) = ([0.0f64; 2], [0.0f64; 2]);
    for _ in 0..3 {
        for (k, pool) in [&one, &all].into_iter().enumerate() {
            let t0 = Instant::now();
            pool.install(|| armlab::batch::fk_rows(model, &qs, frame, FrameId::BASE, &mut poses))?;
            fk[k] = fk[k].max((poses.len() / 16) as f64 / t0.elapsed().as_secs_f64());
            let t0 = Instant::now();
            pool.install(|| armlab::batch::ik_rows(model, &job, &mut qout, &mut reports))?;
            ik[k] = ik[k].max(targets.len() as f64 / t0.elapsed().as_secs_f64());
        }
    }
    Ok(BatchScaling {
        threads,
        fk_rows_per_s: fk,
        ik_rows_per_s: ik,
        fk_scaling: fk[1] / fk[0],
        ik_scaling: ik[1] / ik[0],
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
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let mut ws = model.workspace();
    let (configs, targets) = match &a.poses {
        Some(path) => {
            let (configs, targets) = read_poses(path, &model, a.samples)?;
            // A file made for another robot or body: say so (the figures stay valid for
            // its targets, but the FK timing's configurations are not theirs).
            let mut worst = 0.0f64;
            for (q, t) in configs.iter().zip(&targets) {
                let got = *model.forward_kinematics(&mut ws, q)?.pose(frame);
                worst = worst.max(pose_error_norm(t, &got, &Weights::ONES));
            }
            if worst > 1e-6 {
                eprintln!(
                    "warning: {}: FK of its q misses its T by up to {worst:.3e} on '{body}' of {}",
                    path.display(),
                    a.robot
                );
            }
            (configs, targets)
        }
        None => {
            let configs: Vec<Vec<f64>> = (0..a.samples.unwrap_or(1000))
                .map(|_| model.random_configuration(&mut rng))
                .collect();
            let targets: Vec<_> = configs
                .iter()
                .map(|q| model.forward_kinematics(&mut ws, q).map(|k| *k.pose(frame)))
                .collect::<armlab::Result<_>>()?;
            (configs, targets)
        }
    };
    let samples = targets.len();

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

    let q0s: Vec<Vec<f64>> = match a.initial_guess {
        InitialGuess::Home => vec![model.home_configuration()],
        InitialGuess::Zero => vec![vec![0.0; model.nq()]],
        InitialGuess::Random => (0..samples)
            .map(|_| model.random_configuration(&mut rng))
            .collect(),
    };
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
            // The analytic solver takes 6R chains only (a closed-form family, or the general
            // search): say why not and go on.
            Err(e) if alg == Algorithm::Analytic => analytic_refused = Some(e.to_string()),
            Err(e) => return Err(e.into()),
        }
    }
    let bar = indicatif::ProgressBar::new((samples * solvers.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>8} [{bar:40}] {pos}/{len} solves ({eta} left)",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    for (k, ik) in solvers.iter_mut().enumerate() {
        bar.set_message(ik.algorithm().name());
        let r = bench_solver(ik.as_mut(), &model, frame, &targets, &q0s, |i| {
            if i % 64 == 0 {
                bar.set_position((k * samples + i) as u64);
            }
        })?;
        reports.push(r);
    }
    bar.finish_and_clear();
    let batch = batch_scaling(&model, frame, &configs, &targets, &q0s[0])?;

    if a.json {
        common::print_json(&serde_json::json!({
            "robot": a.robot,
            "body": body,
            "samples": samples,
            "seed": a.seed,
            "poses": a.poses.as_ref().map(|p| p.display().to_string()),
            "initial_guess": a.initial_guess.name(),
            "fk_ns": fk_ns,
            "jacobian_ns": jacobian_ns,
            "solvers": reports,
            "analytic_refused": analytic_refused,
            "batch": batch,
        }))
    } else {
        match &a.poses {
            Some(p) => outln!(
                "{samples} poses of '{body}' on {} from {}, solved from {}:",
                a.robot,
                p.display(),
                a.initial_guess.name()
            ),
            None => outln!(
                "{samples} random reachable poses of '{body}' on {} (seed {}), solved from {}:",
                a.robot,
                a.seed,
                a.initial_guess.name()
            ),
        }
        outln!(
            "{:<8} {:>9} {:>11} {:>11} {:>10} {:>10} {:>10} {:>10} {:>12} {:>6} {:>6} {:>9}",
            "solver",
            "success",
            "rate",
            "verified",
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
            outln!(
                "{:<8} {:>9} {:>10.3}% {:>10.3}% {:>8.2}us {:>8.2}us {:>8.2}us {:>8.2}us {:>12.3e} {:>6} {:>6} {:>9}",
                r.solver,
                r.successes,
                100.0 * r.success_rate,
                100.0 * r.verified_rate,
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
            outln!("analytic: not available for this chain ({why})");
        } else {
            outln!("analytic: all solutions per pose (time per pose), success = a solution within limits");
        }
        outln!("forward kinematics: {fk_ns:.1} ns per call; Jacobian (after FK): {jacobian_ns:.1} ns per call");
        outln!(
            "batches (armlab::batch) on {} threads against 1: FK {:.2}x ({:.0} rows/s on 1), BFGS IK {:.2}x ({:.0} rows/s on 1)",
            batch.threads,
            batch.fk_scaling,
            batch.fk_rows_per_s[0],
            batch.ik_scaling,
            batch.ik_rows_per_s[0]
        );
        Ok(())
    }
}
