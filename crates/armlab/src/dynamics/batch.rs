//! Inverse and forward dynamics of many rows on every core (rayon's current pool), as
//! [`crate::batch`] does for FK: the rows are cut into [`FK_PIECES_PER_THREAD`] pieces per
//! thread, each piece makes one workspace and writes its rows in place. Row-major flat buffers,
//! `rows x nq` each. A row's error carries its index; the first error in row order wins.

use crate::batch::{check_len, piece_len, RowError, FK_PIECES_PER_THREAD};
use crate::Model;
use rayon::prelude::*;

/// Runs `f(ws, q, a, b, out)` over the rows of four `rows x nq` inputs and one output.
fn rows(
    model: &Model,
    inputs: [(&str, &[f64]); 3],
    out: &mut [f64],
    f: impl Fn(&mut crate::Workspace, &[f64], &[f64], &[f64], &mut [f64]) -> crate::Result<()> + Sync,
) -> Result<(), RowError> {
    let n = model.nq();
    if n == 0 {
        return Ok(());
    }
    let rows = out.len() / n;
    check_len("out", out.len(), rows, n)?;
    for (what, v) in inputs {
        check_len(what, v.len(), rows, n)?;
    }
    if rows == 0 {
        return Ok(());
    }
    let c = piece_len(rows, FK_PIECES_PER_THREAD) * n;
    let [(_, q), (_, a), (_, b)] = inputs;
    out.par_chunks_mut(c)
        .zip(q.par_chunks(c))
        .zip(a.par_chunks(c))
        .zip(b.par_chunks(c))
        .enumerate()
        .try_for_each(|(k, (((o, q), a), b))| {
            let mut ws = model.workspace();
            for (i, (((oi, qi), ai), bi)) in o
                .chunks_exact_mut(n)
                .zip(q.chunks_exact(n))
                .zip(a.chunks_exact(n))
                .zip(b.chunks_exact(n))
                .enumerate()
            {
                f(&mut ws, qi, ai, bi, oi).map_err(|error| RowError {
                    row: k * (c / n) + i,
                    error,
                })?;
            }
            Ok(())
        })
}

/// [`Model::inverse_dynamics`] of every row: `qs`, `qds`, `qdds` and `out` all `rows x nq`,
/// no external wrenches.
pub fn inverse_dynamics_rows(
    model: &Model,
    qs: &[f64],
    qds: &[f64],
    qdds: &[f64],
    out: &mut [f64],
) -> Result<(), RowError> {
    rows(
        model,
        [("qs", qs), ("qds", qds), ("qdds", qdds)],
        out,
        |ws, q, qd, qdd, o| {
            o.copy_from_slice(model.inverse_dynamics(ws, q, Some(qd), Some(qdd), None)?);
            Ok(())
        },
    )
}

/// [`Model::forward_dynamics`] of every row: `qs`, `qds`, `taus` and `out` all `rows x nq`,
/// no external wrenches.
pub fn forward_dynamics_rows(
    model: &Model,
    qs: &[f64],
    qds: &[f64],
    taus: &[f64],
    out: &mut [f64],
) -> Result<(), RowError> {
    rows(
        model,
        [("qs", qs), ("qds", qds), ("taus", taus)],
        out,
        |ws, q, qd, tau, o| {
            o.copy_from_slice(model.forward_dynamics(ws, q, Some(qd), tau, None)?);
            Ok(())
        },
    )
}
