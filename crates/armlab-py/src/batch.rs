//! Batches on every core: the thread pools of `Robot.fk_many` and `Robot.ik_many` (`threads=`).
//! The batches themselves are the library's ([`armlab::batch`]: `fk_rows`, `ik_rows`,
//! re-exported here), run with the GIL released.

pub use armlab::batch::{fk_rows, ik_rows, IkBatchError, IkJob, RowError, RowReport};
use std::sync::Arc;

/// The most threads `threads=` may ask for.
pub const MAX_THREADS: usize = 256;

/// A rayon pool of `threads` threads; `None` (the global pool, `RAYON_NUM_THREADS` or one per
/// core) when `threads` is None.
///
/// The pool is [`armlab::batch::shared_pool`]'s: one is kept between calls, of the last count
/// asked for, and another count replaces it (its threads end when no running call holds it),
/// so `threads=1..40` in turn leaves one pool alive, not forty.
pub fn pool(threads: Option<usize>) -> pyo3::PyResult<Option<Arc<rayon::ThreadPool>>> {
    let Some(k) = threads else {
        return Ok(None);
    };
    if !(1..=MAX_THREADS).contains(&k) {
        return Err(crate::errors::input(format!(
            "threads: expected 1 to {MAX_THREADS}, got {k}"
        )));
    }
    armlab::batch::shared_pool(k)
        .map(Some)
        .map_err(|e| crate::errors::input(format!("threads: {e}")))
}

/// Runs `f` inside `pool` (or the global pool when None).
pub fn install<R: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}
