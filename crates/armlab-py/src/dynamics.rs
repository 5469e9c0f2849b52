//! The dynamics methods of `armlab.Robot` (`inverse_dynamics`, `forward_dynamics`,
//! `mass_matrix`, `gravity_torque`, `velocity_product`, `center_of_mass`, `external_force` and
//! the batches), as functions over the robot's model and workspace; `robot.rs` declares the
//! methods and calls these. Conventions: `armlab::dynamics` (SI units, joint order `q`'s,
//! wrenches `[Tx Ty Tz Fx Fy Fz]` in the base frame about the base origin, one row per body in
//! `body_names` order).

use crate::arrays::{self, Dim};
use crate::batch;
use crate::errors;
use armlab::dynamics::WrenchRow;
use armlab::{Model, Workspace};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// `center_of_mass`'s answer: the centre of mass (3,) and its Jacobian (3, n).
pub type ComAndJacobian<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// `q` (n,), home when None.
fn config(model: &Model, q: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    match q {
        Some(q) => arrays::vec_n(q, "q", model.nq()),
        None => Ok(model.home_configuration()),
    }
}

/// A joint vector (n,), None when absent.
fn joint_vec(
    model: &Model,
    v: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Option<Vec<f64>>> {
    v.map(|v| arrays::vec_n(v, what, model.nq())).transpose()
}

/// `fext` (num_bodies, 6), None when absent.
fn fext_of(model: &Model, f: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<WrenchRow>>> {
    let Some(f) = f else { return Ok(None) };
    arrays::with_f64(
        f,
        "fext",
        &[&[Dim::Is(model.num_bodies()), Dim::Is(6)]],
        |d, _, _| {
            Ok(Some(
                d.chunks_exact(6)
                    .map(|r| std::array::from_fn(|k| r[k]))
                    .collect(),
            ))
        },
    )
}

fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    at: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((rows, cols), |(r, c)| at(r, c)))
}

/// `Robot.inverse_dynamics`.
pub fn inverse_dynamics<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
    qd: Option<&Bound<'py, PyAny>>,
    qdd: Option<&Bound<'py, PyAny>>,
    fext: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = config(model, q)?;
    let qd = joint_vec(model, qd, "qd")?;
    let qdd = joint_vec(model, qdd, "qdd")?;
    let fext = fext_of(model, fext)?;
    let tau = model
        .inverse_dynamics(ws, &q, qd.as_deref(), qdd.as_deref(), fext.as_deref())
        .map_err(errors::core)?;
    Ok(arrays::out_vec(py, tau))
}

/// `Robot.forward_dynamics`.
pub fn forward_dynamics<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
    qd: Option<&Bound<'py, PyAny>>,
    tau: Option<&Bound<'py, PyAny>>,
    fext: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = config(model, q)?;
    let qd = joint_vec(model, qd, "qd")?;
    let tau = joint_vec(model, tau, "tau")?.unwrap_or_else(|| vec![0.0; model.nq()]);
    let fext = fext_of(model, fext)?;
    let qdd = model
        .forward_dynamics(ws, &q, qd.as_deref(), &tau, fext.as_deref())
        .map_err(errors::core)?;
    Ok(arrays::out_vec(py, qdd))
}

/// `Robot.mass_matrix`.
pub fn mass_matrix<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = config(model, q)?;
    let m = model.mass_matrix(ws, &q).map_err(errors::core)?;
    Ok(matrix(py, m.nrows(), m.ncols(), |r, c| m[(r, c)]))
}

/// `Robot.gravity_torque`.
pub fn gravity_torque<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = config(model, q)?;
    let g = model.gravity_torque(ws, &q).map_err(errors::core)?;
    Ok(arrays::out_vec(py, g))
}

/// `Robot.velocity_product`.
pub fn velocity_product<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
    qd: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = config(model, q)?;
    let qd = joint_vec(model, qd, "qd")?.unwrap_or_else(|| vec![0.0; model.nq()]);
    let c = model.velocity_product(ws, &q, &qd).map_err(errors::core)?;
    Ok(arrays::out_vec(py, c))
}

/// `Robot.center_of_mass`: `(com (3,), jacobian (3, n))`.
pub fn center_of_mass<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<ComAndJacobian<'py>> {
    let q = config(model, q)?;
    let (c, j) = model.center_of_mass(ws, &q).map_err(errors::core)?;
    Ok((
        arrays::out_vec(py, c.as_slice()),
        matrix(py, 3, j.ncols(), |r, k| j[(r, k)]),
    ))
}

/// `Robot.external_force`: (num_bodies, 6).
pub fn external_force<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &mut Workspace,
    body: &str,
    wrench: &Bound<'py, PyAny>,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let w = arrays::vec_n(wrench, "wrench", 6)?;
    let q = joint_vec(model, q, "q")?;
    let rows = model
        .external_force(ws, body, &std::array::from_fn(|k| w[k]), q.as_deref())
        .map_err(errors::core)?;
    Ok(matrix(py, rows.len(), 6, |r, c| rows[r][c]))
}

/// Reads an (N, n) batch input.
fn batch_rows(model: &Model, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, usize)> {
    arrays::with_f64(
        obj,
        what,
        &[&[Dim::Any("N"), Dim::Is(model.nq())]],
        |d, s, _| Ok((d.to_vec(), s[0])),
    )
}

/// `Robot.inverse_dynamics_many` (`forward` false) and `Robot.forward_dynamics_many`: three
/// (N, n) inputs, (N, n) out, on every core with the GIL released.
#[allow(clippy::too_many_arguments)]
pub fn many<'py>(
    py: Python<'py>,
    model: &Model,
    forward: bool,
    names: [&str; 3],
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    c: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (qs, rows) = batch_rows(model, a, names[0])?;
    let (bs, rb) = batch_rows(model, b, names[1])?;
    let (cs, rc) = batch_rows(model, c, names[2])?;
    if rb != rows || rc != rows {
        return Err(errors::input(format!(
            "{}, {} and {} must have the same number of rows, got {rows}, {rb} and {rc}",
            names[0], names[1], names[2]
        )));
    }
    let n = model.nq();
    let pool = batch::pool(threads)?;
    let out = py.detach(|| {
        batch::install(pool.as_deref(), || {
            let mut out = vec![0.0; rows * n];
            let r = if forward {
                armlab::dynamics::forward_dynamics_rows(model, &qs, &bs, &cs, &mut out)
            } else {
                armlab::dynamics::inverse_dynamics_rows(model, &qs, &bs, &cs, &mut out)
            };
            r.map_err(|armlab::batch::RowError { row, error }| {
                errors::input(format!("{}[{row}]: {error}", names[0]))
            })?;
            Ok::<_, PyErr>(out)
        })
    })?;
    Ok(matrix(py, rows, n, |r, k| out[r * n + k]))
}
