//! Batches on every core: the thread pools of `Robot.fk_many` and `Robot.ik_many` (`threads=`).
//! The batches themselves are the library's ([`armlab::batch`]: `fk_rows`, `ik_rows`,
//! re-exported here), run with the GIL released.

pub use armlab::batch::{fk_rows, ik_rows, IkBatchError, IkJob, RowError, RowReport};
use std::sync::{Arc, Mutex, OnceLock};

/// The most threads `threads=` may ask for.
pub const MAX_THREADS: usize = 256;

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
