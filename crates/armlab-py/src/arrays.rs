//! numpy in and out: float64 only, the shape checked and named, never reinterpreted.
//!
//! An input may be a numpy array or a (nested) Python list or tuple of numbers. An array must
//! already be float64 and C-contiguous: another dtype or a strided view is refused with a
//! message that says how to convert it, so no copy or cast happens behind the caller's back.
//! A list or tuple is converted with `numpy.asarray(x, dtype=float64)` (it has to be converted
//! anyway). Results are new float64 C-contiguous arrays.

use crate::errors;
use nalgebra::{Matrix4, Matrix6xX};
use numpy::ndarray::Array2;
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// One expected dimension: a fixed size or any (`N`).
#[derive(Debug, Clone, Copy)]
pub enum Dim {
    /// Exactly this size.
    Is(usize),
    /// Any size, printed as `name`.
    Any(&'static str),
}

fn shape_text(dims: &[Dim]) -> String {
    let parts: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Is(n) => n.to_string(),
            Dim::Any(s) => (*s).to_string(),
        })
        .collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

fn got_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// Calls `f` with the data (row-major) and shape of `obj`, checked against one of the
/// accepted shapes `shapes` (the index of the matching one is passed too). `what` names the
/// argument in errors.
pub fn with_f64<'py, R>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    shapes: &[&[Dim]],
    f: impl FnOnce(&[f64], &[usize], usize) -> PyResult<R>,
) -> PyResult<R> {
    let py = obj.py();
    let converted;
    let arr: &Bound<'py, PyUntypedArray> = if let Ok(a) = obj.cast::<PyUntypedArray>() {
        a
    } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let np = py.import("numpy")?;
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("dtype", np.getattr("float64")?)?;
        converted = np
            .call_method("asarray", (obj,), Some(&kwargs))
            .map_err(|e| errors::input(format!("{what}: cannot be read as numbers: {e}")))?;
        converted
            .cast::<PyUntypedArray>()
            .map_err(|_| errors::input(format!("{what}: cannot be read as an array")))?
    } else {
        let tn = obj
            .get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        return Err(errors::input(format!(
            "{what}: expected a float64 numpy array or a list of numbers, got {tn}"
        )));
    };
    // The name in the conversion hints: the argument itself, or `x` for a field of a
    // constraint ("constraints[0] (aiming), target_point").
    let var = if what.chars().all(|c| c.is_alphanumeric() || c == '_') {
        what
    } else {
        "x"
    };
    let dtype = arr.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(errors::input(format!(
            "{what}: expected dtype float64, got {} (convert explicitly, e.g. {var}.astype(numpy.float64))",
            dtype.str()?
        )));
    }
    let shape = arr.shape().to_vec();
    let matched = shapes.iter().position(|dims| {
        dims.len() == shape.len()
            && dims.iter().zip(&shape).all(|(d, s)| match d {
                Dim::Is(n) => n == s,
                Dim::Any(_) => true,
            })
    });
    let Some(k) = matched else {
        let expected: Vec<String> = shapes.iter().map(|d| shape_text(d)).collect();
        return Err(errors::input(format!(
            "{what}: expected shape {}, got {}",
            expected.join(" or "),
            got_text(&shape)
        )));
    };
    if !arr.is_c_contiguous() {
        return Err(errors::input(format!(
            "{what}: the array is not C-contiguous (pass numpy.ascontiguousarray({var}))"
        )));
    }
    let typed = arr
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| errors::input(format!("{what}: expected a float64 array")))?;
    let ro = typed
        .try_readonly()
        .map_err(|e| errors::input(format!("{what}: {e}")))?;
    let data = ro
        .as_slice()
        .map_err(|e| errors::input(format!("{what}: {e}")))?;
    f(data, &shape, k)
}

/// A vector of exactly `n` values (`q`, weights, ...).
pub fn vec_n(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    with_f64(obj, what, &[&[Dim::Is(n)]], |d, _, _| Ok(d.to_vec()))
}

/// A vector of exactly `n` finite floats: a NaN or infinite entry raises `InputError` naming
/// it (the transform helpers `trvec2tform`, `axang2tform`, `eul2tform` take theirs this way,
/// so none returns a matrix of NaN).
pub fn finite_vec_n(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let v = vec_n(obj, what, n)?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(crate::errors::input(format!(
            "{what}: entry {i} is {}, not a finite number",
            armlab::error::Short(v[i])
        )));
    }
    Ok(v)
}

/// A 4x4 matrix (row-major input) as a nalgebra matrix.
pub fn mat4(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix4<f64>> {
    with_f64(obj, what, &[&[Dim::Is(4), Dim::Is(4)]], |d, _, _| {
        Ok(Matrix4::from_row_slice(d))
    })
}

/// A new (n,) array.
pub fn out_vec<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new (4, 4) array from a matrix.
pub fn out_mat4<'py>(py: Python<'py>, m: &Matrix4<f64>) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((4, 4), |(r, c)| m[(r, c)]))
}

/// A new (6, n) array from a Jacobian.
pub fn out_jacobian<'py>(py: Python<'py>, j: &Matrix6xX<f64>) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(
        py,
        Array2::from_shape_fn((6, j.ncols()), |(r, c)| j[(r, c)]),
    )
}
