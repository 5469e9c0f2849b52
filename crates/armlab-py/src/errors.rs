//! The Python exceptions and the mapping of armlab's typed errors onto them.
//!
//! | Python class | bases | raised for |
//! |---|---|---|
//! | `armlab.Error` | `Exception` | the base of everything below |
//! | `armlab.InputError` | `armlab.Error`, `ValueError` | bad input: a wrong shape, dtype or length, a non-finite value, an unknown body, joint or robot, a non-rigid transform, bad weights, a tree rule broken (duplicate name, home outside limits, ...) |
//! | `armlab.UrdfError` | `armlab.InputError` | a URDF file that cannot be read or imported (`FILE:LINE:COLUMN: <ELEMENT>: MESSAGE`) |
//! | `armlab.NoClosedFormError` | `armlab.Error` | `solver="analytic"` on a chain the analytic solver cannot take (not six revolute joints; any other 6R chain is solved, by the general search if it is of no closed-form family) |
//! | `armlab.OutputError` | `armlab.Error` | a figure that cannot be rasterised or written |
//!
//! The message is always the library's own one-line message.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use pyo3::PyTypeInfo;

pyo3::create_exception!(
    armlab,
    Error,
    PyException,
    "The base of every exception armlab raises."
);

pyo3::create_exception!(
    armlab,
    NoClosedFormError,
    Error,
    "solver=\"analytic\" asked of a chain that has no closed-form inverse kinematics."
);

pyo3::create_exception!(
    armlab,
    OutputError,
    Error,
    "A figure that could not be rasterised or written."
);

/// The classes with two bases (`InputError(Error, ValueError)`, `UrdfError(InputError)`),
/// made once at import with `type(name, bases, dict)` and kept in the module.
pub struct Classes {
    /// `armlab.InputError`.
    pub input: Py<PyAny>,
    /// `armlab.UrdfError`.
    pub urdf: Py<PyAny>,
}

static CLASSES: std::sync::OnceLock<Classes> = std::sync::OnceLock::new();

fn make_class<'py>(
    py: Python<'py>,
    name: &str,
    bases: Bound<'py, PyTuple>,
    doc: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let dict = pyo3::types::PyDict::new(py);
    dict.set_item("__doc__", doc)?;
    dict.set_item("__module__", "armlab")?;
    py.get_type::<pyo3::types::PyType>()
        .call1((name, bases, dict))
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    let input = make_class(
        py,
        "InputError",
        PyTuple::new(
            py,
            [
                py.get_type::<Error>().into_any(),
                PyValueError::type_object(py).into_any(),
            ],
        )?,
        "Bad input: a wrong shape, dtype or length, a non-finite value, an unknown name, a \
         non-rigid transform, bad weights, a tree rule broken. A ValueError and an armlab.Error.",
    )?;
    let urdf = make_class(
        py,
        "UrdfError",
        PyTuple::new(py, [input.clone()])?,
        "A URDF file that cannot be read or imported; the message is FILE:LINE:COLUMN: \
         <ELEMENT>: MESSAGE. An armlab.InputError.",
    )?;
    m.add("InputError", &input)?;
    m.add("UrdfError", &urdf)?;
    m.add("NoClosedFormError", py.get_type::<NoClosedFormError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    let _ = CLASSES.set(Classes {
        input: input.unbind(),
        urdf: urdf.unbind(),
    });
    Ok(())
}

fn raise(class: fn(&Classes) -> &Py<PyAny>, msg: String) -> PyErr {
    match CLASSES.get() {
        Some(c) => Python::attach(|py| match class(c).bind(py).call1((msg.clone(),)) {
            Ok(e) => PyErr::from_value(e),
            Err(e) => e,
        }),
        None => PyValueError::new_err(msg),
    }
}

/// `armlab.InputError(msg)`.
pub fn input(msg: impl Into<String>) -> PyErr {
    raise(|c| &c.input, msg.into())
}

/// `armlab.UrdfError(msg)`.
pub fn urdf(e: armlab_urdf::UrdfError) -> PyErr {
    raise(|c| &c.urdf, e.to_string())
}

/// A loader error: `UrdfError` for a bad file, `InputError` for an unknown name or a bad
/// option.
pub fn load(e: armlab_urdf::load::LoadError) -> PyErr {
    match e {
        armlab_urdf::load::LoadError::Urdf(e) => urdf(e),
        armlab_urdf::load::LoadError::Core(e) => core(e),
        other => input(other.to_string()),
    }
}

/// An armlab core error: `NoClosedFormError` for a chain without a closed form, `InputError`
/// for everything else (each core error is about the input it was given).
pub fn core(e: armlab::Error) -> PyErr {
    match e {
        armlab::Error::NoClosedForm { .. } => NoClosedFormError::new_err(e.to_string()),
        _ => input(e.to_string()),
    }
}

/// A drawing error: `OutputError` when rasterising or writing fails, `InputError` otherwise.
pub fn viz(e: armlab_viz::VizError) -> PyErr {
    match e {
        armlab_viz::VizError::Model(e) => core(e),
        armlab_viz::VizError::Raster(_) | armlab_viz::VizError::Write { .. } => {
            OutputError::new_err(e.to_string())
        }
        _ => input(e.to_string()),
    }
}
