//! Batches on every core: forward kinematics, Jacobians and inverse kinematics of many rows at
//! once, on rayon's current pool (the global one, sized by `RAYON_NUM_THREADS` or one thread per
//! core, or the pool a caller `install`s).
//!
//! The rows are cut into pieces, [`FK_PIECES_PER_THREAD`] per thread for FK and Jacobians (every
//! row costs the same) and [`IK_PIECES_PER_THREAD`] for IK, whose rows cost from microseconds to
//! milliseconds (restarts): with four pieces per thread, 10,000 targets on two threads made
//! pieces of about 0.1 s, and the last one ran alone while the other core waited. Each piece
//! makes its [`Workspace`](crate::Workspace) or solver once and then writes its rows in place:
//! nothing is allocated per row (FK into the piece's workspace, IK with
//! [`IkSolver::solve_into`](crate::ik::IkSolver::solve_into) into one [`IkSolution`]). Every row's answer is exactly what the one-row call gives (the solvers are
//! deterministic for a given seed), whatever the number of threads. A row's error carries the
//! row's index; the first error in row order wins and rayon stops the other pieces early.
//!
//! Layouts are row-major and flat, as numpy's C order: configurations `rows x nq`, poses
//! `rows x 16` (each a 4x4 row-major), Jacobians `rows x 6 x nq` (angular rows first, base
//! frame, as [`Model::geometric_jacobian`]).
//!
//! ```
//! use armlab::{batch, robots};
//! let model = robots::mover6()?.compile()?;
//! let link6 = model.frame("link6")?;
//! let qs: Vec<f64> = (0..100u64).flat_map(|s| model.random_configuration_seeded(s)).collect();
//! let mut poses = vec![0.0; 100 * 16];
//! batch::fk_rows(&model, &qs, link6, armlab::FrameId::BASE, &mut poses)?;
//! // Row 7 is the one-row FK of configuration 7.
//! let t = model.get_transform(&mut model.workspace(), &qs[42..48], "link6", None)?;
//! assert_eq!(poses[7 * 16 + 3], t[(0, 3)]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::ik::analytic::Branch;
use crate::ik::{new_solver, Algorithm, IkParams, IkSolution, IkStatus, Weights};
use crate::spatial::Pose;
use crate::{FrameId, JacobianFrame, Model};
use rayon::prelude::*;
use std::sync::Arc;

/// An error in one row of a batch (`row` from 0).
#[derive(Debug, thiserror::Error)]
#[error("row {row}: {error}")]
pub struct RowError {
    /// The row, from 0.
    pub row: usize,
    /// The library's error for that row.
    #[source]
    pub error: crate::Error,
}

/// Why [`ik_rows`] failed: before any row (the solver could not be made) or in a row.
#[derive(Debug, thiserror::Error)]
pub enum IkBatchError {
    /// Making the solver failed (no closed form, bad parameters, no moving joint to the body).
    #[error(transparent)]
    Setup(crate::Error),
    /// A row failed.
    #[error(transparent)]
    Row(RowError),
}

/// One row's IK report: the fields of [`IkReport`](crate::ik::IkReport) and the closed form's
/// branch.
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

/// Pieces per thread of the current pool for [`fk_rows`] and [`jacobian_rows`].
pub const FK_PIECES_PER_THREAD: usize = 4;
/// Pieces per thread for [`ik_rows`]: a piece makes one solver (microseconds), its rows take
/// tens of microseconds each, so 32 pieces keep the making negligible and the last piece short.
pub const IK_PIECES_PER_THREAD: usize = 32;

/// How many rows go in one piece: `rows` over `per_thread` pieces per thread of the current
/// pool.
pub(crate) fn piece_len(rows: usize, per_thread: usize) -> usize {
    let pieces = rayon::current_num_threads().max(1) * per_thread;
    rows.div_ceil(pieces).max(1)
}

/// Checks that a flat buffer holds `rows` rows of `width` values.
pub(crate) fn check_len(what: &str, len: usize, rows: usize, width: usize) -> Result<(), RowError> {
    if rows.checked_mul(width) == Some(len) {
        Ok(())
    } else {
        Err(RowError {
            row: 0,
            error: crate::Error::BatchShape {
                what: what.to_string(),
                len,
                rows,
                width,
            },
        })
    }
}

/// Forward kinematics of every row of `qs` (`rows x nq`): the pose of `source` in `target`
/// (`inv(T_target) T_source`, as [`Model::get_transform`]), row-major 4x4, into `out`
/// (`rows x 16`). `rows` is `out.len() / 16`; `qs` must hold exactly `rows x nq` values.
pub fn fk_rows(
    model: &Model,
    qs: &[f64],
    source: FrameId,
    target: FrameId,
    out: &mut [f64],
) -> Result<(), RowError> {
    let n = model.nq();
    let rows = out.len() / 16;
    check_len("out", out.len(), rows, 16)?;
    check_len("qs", qs.len(), rows, n)?;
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
    let c = piece_len(rows, FK_PIECES_PER_THREAD);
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

/// The geometric Jacobian of `body` (base frame, angular rows first, as
/// [`Model::geometric_jacobian`]) at every row of `qs` (`rows x nq`), each written row-major
/// (`6 x nq`) into `out` (`rows x 6 x nq`). `rows` is `qs.len() / nq`.
pub fn jacobian_rows(
    model: &Model,
    qs: &[f64],
    body: FrameId,
    out: &mut [f64],
) -> Result<(), RowError> {
    let n = model.nq();
    if n == 0 {
        return check_len("out", out.len(), 0, 1);
    }
    let rows = qs.len() / n;
    check_len("qs", qs.len(), rows, n)?;
    check_len("out", out.len(), rows, 6 * n)?;
    if rows == 0 {
        return Ok(());
    }
    let c = piece_len(rows, FK_PIECES_PER_THREAD);
    out.par_chunks_mut(c * 6 * n)
        .zip(qs.par_chunks(c * n))
        .enumerate()
        .try_for_each(|(k, (o, q))| {
            let mut ws = model.workspace();
            for (i, (oi, qi)) in o.chunks_exact_mut(6 * n).zip(q.chunks_exact(n)).enumerate() {
                let mut kin = model
                    .forward_kinematics(&mut ws, qi)
                    .map_err(|error| RowError {
                        row: k * c + i,
                        error,
                    })?;
                let j = kin.jacobian(body, JacobianFrame::Base);
                for r in 0..6 {
                    for col in 0..n {
                        oi[r * n + col] = j[(r, col)];
                    }
                }
            }
            Ok(())
        })
}

/// What [`ik_rows`] solves: one solver setup, the targets, and the initial guesses (`nq`
/// values shared by every row, or `rows x nq`, one per row).
#[derive(Debug, Clone, Copy)]
pub struct IkJob<'a> {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its parameters (checked when the solvers are made).
    pub params: &'a IkParams,
    /// The end effector.
    pub body: FrameId,
    /// The pose error's weights.
    pub weights: &'a Weights,
    /// One target per row (the body's pose in the base frame).
    pub targets: &'a [Pose],
    /// `nq` (shared) or `rows x nq` values.
    pub guesses: &'a [f64],
}

/// Inverse kinematics of every target of `job`: configurations into `qs` (`rows x nq`) and
/// reports into `reports` (`rows`). Row `i` is exactly what one
/// [`IkSolver::solve_into`](crate::ik::IkSolver::solve_into) of a fresh solver with the same
/// algorithm and parameters answers.
pub fn ik_rows(
    model: &Arc<Model>,
    job: &IkJob<'_>,
    qs: &mut [f64],
    reports: &mut [RowReport],
) -> Result<(), IkBatchError> {
    let n = model.nq();
    let rows = job.targets.len();
    // Make one solver first: a chain without a closed form, bad parameters or a body that
    // nothing moves fail here, once.
    new_solver(model.clone(), job.algorithm, job.params.clone(), job.body)
        .map_err(IkBatchError::Setup)?;
    if !model
        .path_to_base(job.body)
        .any(|g| model.q_index(g).is_some() || model.mimic_of(g).is_some())
    {
        return Err(IkBatchError::Setup(crate::Error::NoMovingJointToBody {
            body: model.frame_names()[job.body.index()].to_string(),
            base: model.base_name().to_string(),
        }));
    }
    check_len("qs", qs.len(), rows, n).map_err(IkBatchError::Row)?;
    check_len("reports", reports.len(), rows, 1).map_err(IkBatchError::Row)?;
    let per_row = job.guesses.len() == rows * n && rows > 1;
    if !per_row {
        check_len("guesses", job.guesses.len(), 1, n).map_err(IkBatchError::Row)?;
    }
    if rows == 0 {
        return Ok(());
    }
    let c = piece_len(rows, IK_PIECES_PER_THREAD);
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
fn write_rows(m: &nalgebra::Matrix4<f64>, out: &mut [f64]) {
    for r in 0..4 {
        for c in 0..4 {
            out[r * 4 + c] = m[(r, c)];
        }
    }
}

/// The pool kept by [`shared_pool`]: one, of the last thread count asked for.
type KeptPool = Option<(usize, Arc<rayon::ThreadPool>)>;

/// The process's kept pool.
static KEPT_POOL: std::sync::Mutex<KeptPool> = std::sync::Mutex::new(None);

/// A rayon pool of `threads` threads for a front end's `threads=` option, shared: one pool is
/// kept between calls, of the last count asked for, so that calls with the same count share
/// it; asking for another count replaces it, and the old pool's threads end as soon as no
/// running call holds it (a pool is freed with its last `Arc`). However many distinct counts a
/// program asks for, the threads alive are those of the kept pool and of the calls running at
/// that moment: never one pool per count ever asked for (`threads=1..40` in turn once left
/// 820 threads alive).
pub fn shared_pool(threads: usize) -> Result<Arc<rayon::ThreadPool>, rayon::ThreadPoolBuildError> {
    pool_in(&KEPT_POOL, threads)
}

/// [`shared_pool`] over a given cache (the tests use their own).
fn pool_in(
    kept: &std::sync::Mutex<KeptPool>,
    k: usize,
) -> Result<Arc<rayon::ThreadPool>, rayon::ThreadPoolBuildError> {
    let mut kept = kept.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((n, p)) = kept.as_ref() {
        if *n == k {
            return Ok(p.clone());
        }
    }
    // Drop the old pool before building the new one, so the two are never both kept.
    *kept = None;
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .thread_name(move |i| format!("armlab-{k}-{i}"))
            .build()?,
    );
    *kept = Some((k, p.clone()));
    Ok(p)
}

#[cfg(test)]
mod pool_tests {
    use super::*;

    /// Forty distinct counts leave one pool alive: every pool replaced is freed (its last
    /// `Arc` gone), and the same count is served by the same pool.
    #[test]
    fn one_pool_is_kept_whatever_the_counts_asked_for() {
        let kept = std::sync::Mutex::new(None);
        let mut old = Vec::new();
        for k in 1..=40 {
            let p = pool_in(&kept, k).unwrap();
            assert_eq!(p.current_num_threads(), k);
            assert!(Arc::ptr_eq(&p, &pool_in(&kept, k).unwrap()));
            old.push(Arc::downgrade(&p));
        }
        let alive = old.iter().filter(|w| w.strong_count() > 0).count();
        assert_eq!(alive, 1, "only the kept pool is alive");
        assert_eq!(old[39].strong_count(), 1);
        // A pool held by a running call outlives its replacement, then goes with the call.
        let held = pool_in(&kept, 7).unwrap();
        let w = Arc::downgrade(&held);
        pool_in(&kept, 8).unwrap();
        assert_eq!(w.strong_count(), 1);
        drop(held);
        assert_eq!(w.strong_count(), 0);
    }
}
