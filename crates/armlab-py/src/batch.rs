//! Batches on every core: the rayon side of `Robot.fk_many` and `Robot.ik_many`, free of
//! Python (it runs with the GIL released).
//!
//! The rows are cut into pieces, four per thread so that a slow piece (an IK target that needs
//! restarts) does not leave a core idle. Each piece makes its workspace or solver once and then
//! writes its rows in place: nothing is allocated per row (FK into the piece's
//! [`Workspace`](armlab::Workspace), IK with [`IkSolver::solve_into`] into one
//! [`IkSolution`]). A row's error carries the row's index; the first error in row order wins
//! (rayon stops the other pieces early).

use armlab::ik::analytic::Branch;
use armlab::ik::{new_solver, Algorithm, IkParams, IkSolution, IkStatus, Weights};
use armlab::spatial::Pose;
use armlab::{FrameId, Model};
use rayon::prelude::*;
use std::sync::{Arc, Mutex, OnceLock};

/// The most threads `threads=` may ask for.
pub const MAX_THREADS: usize = 256;

/// An error in one row of a batch (`row` from 0).
#[derive(Debug)]
pub struct RowError {
    /// The row, from 0.
    pub row: usize,
    /// The library's error for that row.
    pub error: armlab::Error,
}

/// Why `ik_rows` failed: before any row (the solver could not be made) or in a row.
#[derive(Debug)]
pub enum IkBatchError {
    /// Making the solver failed (no closed form, bad parameters, no moving joint to the body).
    Setup(armlab::Error),
    /// A row failed.
    Row(RowError),
}

/// One row's IK report: the fields of [`armlab::ik::IkReport`] that `ik_many` returns, and
/// the closed form's branch.
#[derive(Debug, Clone, Copy)]
pub struct RowReport {
    /// `success` or `best available`.
    pub status: IkStatus,
    /// `PoseErrorNorm`, |W e|.
    pub pose_error_norm: f64,
    /// Iterations of the best run.
    pub iterations: usize,
    /// Random restarts used.
    pub num_random_restarts: usize,
    /// The toolbox's exit flag.
    pub exit_flag: i32,
    /// The closed form's branch (None for the numeric solvers).
    pub branch: Option<Branch>,
}

impl Default for RowReport {
    fn default() -> Self {
        RowReport {
            status: IkStatus::BestAvailable,
            pose_error_norm: f64::NAN,
            iterations: 0,
            num_random_restarts: 0,
            exit_flag: 0,
            branch: None,
        }
    }
}

/// How many rows go in one piece: `rows` over four pieces per thread of the current pool.
fn piece_len(rows: usize) -> usize {
    let pieces = rayon::current_num_threads().max(1) * 4;
    rows.div_ceil(pieces).max(1)
}

/// The pools made so far, by thread count.
type Pools = Vec<(usize, Arc<rayon::ThreadPool>)>;

/// A rayon pool of `threads` threads, made once per count and kept for the process; `None`
/// (the global pool, `RAYON_NUM_THREADS` or one per core) when `threads` is None.
pub fn pool(threads: Option<usize>) -> pyo3::PyResult<Option<Arc<rayon::ThreadPool>>> {
    static POOLS: OnceLock<Mutex<Pools>> = OnceLock::new();
    let Some(k) = threads else {
        return Ok(None);
    };
    if !(1..=MAX_THREADS).contains(&k) {
        return Err(crate::errors::input(format!(
            "threads: expected 1 to {MAX_THREADS}, got {k}"
        )));
    }
    let mut pools = POOLS
        .get_or_init(|| Mutex::new(Vec::new()))
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == k) {
        return Ok(Some(p.clone()));
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(k)
        .thread_name(move |i| format!("armlab-{k}-{i}"))
        .build()
        .map_err(|e| crate::errors::input(format!("threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((k, p.clone()));
    Ok(Some(p))
}

/// Runs `f` inside `pool` (or the global pool when None).
pub fn install<R: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// Forward kinematics of every row of `qs` (`rows x nq`, row-major): the pose of `source` in
/// `target`, row-major 4x4, into `out` (`rows x 16`). `out.len()` must be `16 * rows`.
pub fn fk_rows(
    model: &Model,
    qs: &[f64],
    source: FrameId,
    target: FrameId,
    out: &mut [f64],
) -> Result<(), RowError> {
    let n = model.nq();
    let rows = out.len() / 16;
    if rows == 0 {
        return Ok(());
    }
    if n == 0 {
        // No moving joint: every row is the same pose.
        let mut ws = model.workspace();
        let m = model
            .forward_kinematics(&mut ws, &[])
            .map_err(|error| RowError { row: 0, error })?
            .transform(source, target)
            .to_homogeneous();
        out.chunks_exact_mut(16).for_each(|o| write_rows(&m, o));
        return Ok(());
    }
    let c = piece_len(rows);
    out.par_chunks_mut(c * 16)
        .zip(qs.par_chunks(c * n))
        .enumerate()
        .try_for_each(|(k, (o, q))| {
            let mut ws = model.workspace();
            for (i, (oi, qi)) in o.chunks_exact_mut(16).zip(q.chunks_exact(n)).enumerate() {
                let kin = model
                    .forward_kinematics(&mut ws, qi)
                    .map_err(|error| RowError {
                        row: k * c + i,
                        error,
                    })?;
                write_rows(&kin.transform(source, target).to_homogeneous(), oi);
            }
            Ok(())
        })
}

/// What [`ik_rows`] solves: one solver setup, the targets, and the initial guesses (`nq`
/// values shared by every row, or `rows x nq` one per row).
#[derive(Debug, Clone, Copy)]
pub struct IkJob<'a> {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its parameters (checked).
    pub params: &'a IkParams,
    /// The end effector.
    pub body: FrameId,
    /// The pose error's weights.
    pub weights: &'a Weights,
    /// One target per row.
    pub targets: &'a [Pose],
    /// `nq` (shared) or `rows x nq` values.
    pub guesses: &'a [f64],
}

/// Inverse kinematics of every target of `job`: configurations into `qs` (`rows x nq`) and
/// reports into `reports` (`rows`). Row `i` is exactly what one
/// [`IkSolver::solve_into`](armlab::ik::IkSolver::solve_into) of a fresh solver with the same
/// algorithm and parameters answers (the solvers are deterministic for a given seed).
pub fn ik_rows(
    model: &Arc<Model>,
    job: &IkJob<'_>,
    qs: &mut [f64],
    reports: &mut [RowReport],
) -> Result<(), IkBatchError> {
    let n = model.nq();
    let rows = job.targets.len();
    // Make one solver first: a chain without a closed form or bad parameters fail here, once;
    // so does a body that nothing moves.
    new_solver(model.clone(), job.algorithm, job.params.clone(), job.body)
        .map_err(IkBatchError::Setup)?;
    if !model
        .path_to_base(job.body)
        .any(|g| model.q_index(g).is_some() || model.mimic_of(g).is_some())
    {
        return Err(IkBatchError::Setup(armlab::Error::NoMovingJointToBody {
            body: model.frame_names()[job.body.index()].to_string(),
            base: model.base_name().to_string(),
        }));
    }
    if rows == 0 {
        return Ok(());
    }
    let per_row = job.guesses.len() == rows * n && rows > 1;
    let c = piece_len(rows);
    qs.par_chunks_mut((c * n).max(1))
        .zip(reports.par_chunks_mut(c))
        .enumerate()
        .try_for_each(|(k, (qo, ro))| {
            let mut solver = new_solver(model.clone(), job.algorithm, job.params.clone(), job.body)
                .map_err(IkBatchError::Setup)?;
            let mut sol = IkSolution::new(n);
            for (i, r) in ro.iter_mut().enumerate() {
                let row = k * c + i;
                let q0 = if per_row {
                    &job.guesses[row * n..row * n + n]
                } else {
                    &job.guesses[..n]
                };
                solver
                    .solve_into(job.body, &job.targets[row], job.weights, q0, &mut sol)
                    .map_err(|error| IkBatchError::Row(RowError { row, error }))?;
                qo[i * n..i * n + n].copy_from_slice(&sol.config);
                let rep = &sol.report;
                *r = RowReport {
                    status: rep.status,
                    pose_error_norm: rep.pose_error_norm,
                    iterations: rep.iterations,
                    num_random_restarts: rep.num_random_restarts,
                    exit_flag: rep.exit_flag.code(),
                    branch: sol.branch.map(|b| b.branch),
                };
            }
            Ok(())
        })
}

/// Writes a matrix row-major into 16 values.
pub fn write_rows(m: &nalgebra::Matrix4<f64>, out: &mut [f64]) {
    for r in 0..4 {
        for c in 0..4 {
            out[r * 4 + c] = m[(r, c)];
        }
    }
}
