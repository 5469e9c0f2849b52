//! # armlab for Python
//!
//! The `armlab` Python module (pyo3 + maturin, abi3 wheels for CPython >= 3.9): rigid body
//! trees, forward kinematics, Jacobians, inverse kinematics (BFGS, Levenberg-Marquardt, the
//! closed form), generalized inverse kinematics, trajectories and batches on every core, numpy
//! in and out. `pip install ./crates/armlab-py`
//! from the repository root; docs/python.md describes the API, `armlab.pyi` types it.
//!
//! - `robot.rs`: `armlab.Robot` (a compiled `armlab::Model`, its workspace and IK solvers).
//! - `tree.rs`: `Joint`, `RigidBody`, `RigidBodyTree`.
//! - `dynamics.rs`: the dynamics methods of `Robot` (inverse and forward dynamics, mass matrix,
//!   centre of mass, `external_force`, the batches).
//! - `batch.rs`: the batches on rayon (`fk_many`, `ik_many`), free of Python.
//! - `collision.rs`: the world-object classes (`CollisionBox`, ...), `load_scene`, and the
//!   bodies of `Robot.check_collision` and `Robot.distances`.
//! - `gik.rs`: the generalized IK's constraint objects and dicts.
//! - `traj.rs`: the trajectory generators (`trapveltraj`, ..., `transformtraj`).
//! - `arrays.rs`: the numpy boundary (float64 only, shapes checked and named).
//! - `errors.rs`: the exception classes and how the library's errors map onto them.
//!
//! `unsafe_code` is allowed in this crate only because pyo3's macros expand to the FFI glue of
//! the CPython C API; the crate itself writes no `unsafe`.
#![allow(unsafe_code)]

mod arrays;
mod batch;
mod collision;
mod dynamics;
mod errors;
mod gik;
mod robot;
mod traj;
mod tree;

use armlab::spatial::{self, EulerSequence};
use armlab::RigidBodyTree;
use numpy::PyArray2;
use pyo3::prelude::*;
use robot::PyRobot;
use tree::{PyBody, PyJoint, PyTree};

/// Reports importer or exporter warnings with Python's `warnings.warn`.
fn warn_all(py: Python<'_>, messages: impl IntoIterator<Item = String>) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    for m in messages {
        warnings.call_method1("warn", (m,))?;
    }
    Ok(())
}

/// A tree as URDF text, the exporter's warnings passed to `warnings.warn`.
pub(crate) fn export(py: Python<'_>, tree: &RigidBodyTree, name: &str) -> PyResult<String> {
    let e = armlab_urdf::to_urdf_string(tree, name);
    warn_all(py, e.warnings)?;
    Ok(e.urdf)
}

/// The library's load options from Python's keyword arguments.
fn load_options(
    packages: Option<std::collections::BTreeMap<String, std::path::PathBuf>>,
    xacro_args: Option<std::collections::BTreeMap<String, String>>,
    mesh_roots: Option<Vec<std::path::PathBuf>>,
) -> PyResult<armlab_urdf::load::LoadOptions> {
    let mut o = armlab_urdf::load::LoadOptions::default();
    for (name, dir) in packages.unwrap_or_default() {
        o.add_package(name, dir).map_err(errors::load)?;
    }
    o.xacro_args = xacro_args.unwrap_or_default();
    o.mesh_roots = mesh_roots.unwrap_or_default();
    Ok(o)
}

/// Loads a robot's tree through the library's one loader (the CLI's ROBOT rules), with the
/// importer's warnings passed to `warnings.warn`; the GIL is released while files are read.
fn load_tree(
    py: Python<'_>,
    robot: &str,
    opts: &armlab_urdf::load::LoadOptions,
) -> PyResult<armlab_urdf::load::Loaded> {
    let loaded = py
        .detach(|| armlab_urdf::load::load_robot(robot, opts))
        .map_err(errors::load)?;
    warn_all(py, loaded.warning_lines())?;
    Ok(loaded)
}

/// Loads a robot and compiles it: a built-in name ("mover6", "lab-task1"), a URDF file or a
/// xacro file, by the same rules as the CLI's ROBOT argument: any string that contains a path
/// separator or ends in ".urdf" or ".xacro" is a file, a xacro file when it ends in ".xacro".
///
/// >>> robot = armlab.load("mover6")
/// >>> robot.joint_names
/// ['joint1', 'joint2', 'joint3', 'joint4', 'joint5', 'joint6']
/// >>> T = robot.get_transform(robot.home_configuration(), "link6")   # (4, 4)
///
/// `packages` ({name: folder}, the CLI's `--package NAME=DIR`) are found before the xacro
/// file's own package and `ROS_PACKAGE_PATH`; `xacro_args` ({name: value}, `--xacro-arg`)
/// override `xacro:arg` defaults; `mesh_roots` (`--mesh-root`) are further folders meshes may
/// be read from. `srdf` (a path) gives the pairs `check_collision` and `distances` never
/// check (its `disable_collisions`); an SRDF naming unknown links raises `InputError` here.
/// Importer warnings go to `warnings.warn`. Raises `UrdfError`
/// (file:line:column) for a bad file and `InputError` for an unknown name or a bad option.
#[pyfunction]
#[pyo3(signature = (name_or_path, srdf=None, *, packages=None, xacro_args=None, mesh_roots=None))]
fn load(
    py: Python<'_>,
    name_or_path: std::path::PathBuf,
    srdf: Option<std::path::PathBuf>,
    packages: Option<std::collections::BTreeMap<String, std::path::PathBuf>>,
    xacro_args: Option<std::collections::BTreeMap<String, String>>,
    mesh_roots: Option<Vec<std::path::PathBuf>>,
) -> PyResult<PyRobot> {
    let opts = load_options(packages, xacro_args, mesh_roots)?;
    let loaded = load_tree(py, &name_or_path.to_string_lossy(), &opts)?;
    let model = loaded.tree.compile().map_err(errors::core)?;
    match srdf {
        Some(p) => {
            let c = collision::Cache::with_srdf(py, &model, &p)?;
            Ok(PyRobot::new(model, loaded.name).with_collision(c))
        }
        None => Ok(PyRobot::new(model, loaded.name)),
    }
}

/// Imports a URDF or xacro file as an editable `RigidBodyTree` (the toolbox's
/// `importrobot`); the options are `load`'s. Warnings go to `warnings.warn`, errors raise
/// `UrdfError` (file:line:column).
#[pyfunction]
#[pyo3(signature = (path, *, packages=None, xacro_args=None, mesh_roots=None))]
fn import_urdf(
    py: Python<'_>,
    path: std::path::PathBuf,
    packages: Option<std::collections::BTreeMap<String, std::path::PathBuf>>,
    xacro_args: Option<std::collections::BTreeMap<String, String>>,
    mesh_roots: Option<Vec<std::path::PathBuf>>,
) -> PyResult<PyTree> {
    let opts = load_options(packages, xacro_args, mesh_roots)?;
    let s = path.to_string_lossy();
    // A path, even one without a separator or an ending ("arm"): never a built-in name here.
    let s = if armlab_urdf::load::RobotSource::classify(&s).is_file() {
        s.into_owned()
    } else {
        format!("./{s}")
    };
    let loaded = load_tree(py, &s, &opts)?;
    let mut t = PyTree::from_tree(loaded.tree);
    t.name = loaded.name;
    Ok(t)
}

/// Imports URDF text as an editable `RigidBodyTree`; `source_name` names it in errors.
#[pyfunction]
#[pyo3(signature = (text, source_name="<string>"))]
fn import_urdf_string(py: Python<'_>, text: &str, source_name: &str) -> PyResult<PyTree> {
    let opts = armlab_urdf::ImportOptions {
        source_name: Some(source_name.to_string()),
        ..armlab_urdf::ImportOptions::from_env()
    };
    let imp = armlab_urdf::import_str(text, &opts).map_err(errors::urdf)?;
    warn_all(
        py,
        imp.warnings.iter().map(|w| format!("{source_name}:{w}")),
    )?;
    let mut t = PyTree::from_tree(imp.tree);
    t.name = imp.robot.name.clone();
    Ok(t)
}

/// Writes a `Robot` or `RigidBodyTree` to a URDF file (the toolbox's `exportrobot`).
#[pyfunction]
#[pyo3(signature = (robot, path, robot_name=None))]
fn export_urdf(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    path: std::path::PathBuf,
    robot_name: Option<&str>,
) -> PyResult<()> {
    let text = if let Ok(r) = robot.cast::<PyRobot>() {
        let r = r.get();
        export(py, r.model.description(), robot_name.unwrap_or("robot"))?
    } else if let Ok(t) = robot.cast::<PyTree>() {
        let t = t.borrow();
        export(py, &t.inner, robot_name.unwrap_or(&t.name))?
    } else {
        return Err(errors::input(
            "robot: expected an armlab.Robot or armlab.RigidBodyTree",
        ));
    };
    armlab_io::write_atomic(&path, text.as_bytes())
        .map_err(|e| errors::OutputError::new_err(e.to_string()))
}

/// `trvec2tform([x, y, z])`: the (4, 4) transform of a translation (metres).
#[pyfunction]
fn trvec2tform<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = arrays::finite_vec_n(t, "t", 3)?;
    Ok(arrays::out_mat4(
        py,
        &spatial::trvec2tform([v[0], v[1], v[2]]),
    ))
}

/// `axang2tform([x, y, z, theta])`: the (4, 4) rotation of `theta` radians about an axis.
#[pyfunction]
fn axang2tform<'py>(
    py: Python<'py>,
    axang: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = arrays::finite_vec_n(axang, "axang", 4)?;
    if v[..3].iter().all(|x| *x == 0.0) || v.iter().any(|x| !x.is_finite()) {
        return Err(errors::input(
            "axang: the axis must be a non-zero finite vector and theta finite",
        ));
    }
    Ok(arrays::out_mat4(
        py,
        &spatial::axang2tform([v[0], v[1], v[2], v[3]]),
    ))
}

/// `eul2tform([a, b, c], sequence="ZYX")`: the (4, 4) rotation of intrinsic Euler angles
/// (radians), e.g. ZYX gives `Rz(a) @ Ry(b) @ Rx(c)`; all 12 sequences.
#[pyfunction]
#[pyo3(signature = (angles, sequence="ZYX"))]
fn eul2tform<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    sequence: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = arrays::finite_vec_n(angles, "angles", 3)?;
    let seq: EulerSequence = sequence.parse().map_err(errors::core)?;
    Ok(arrays::out_mat4(
        py,
        &spatial::eul2tform([v[0], v[1], v[2]], seq),
    ))
}

/// armlab: robot manipulator kinematics from Rust. `armlab.load("mover6")` or a URDF path
/// gives a `Robot`; see `help(armlab.Robot)` and docs/python.md. Generalized IK takes
/// `armlab.Constraint*` objects or dicts; `armlab.trapveltraj`, `cubicpolytraj`,
/// `quinticpolytraj`, `bsplinepolytraj`, `rottraj` and `transformtraj` make trajectories.
#[pymodule(name = "armlab")]
fn armlab_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("BUILTIN_ROBOTS", armlab::robots::BUILTIN_NAMES.to_vec())?;
    errors::register(m)?;
    gik::register(m)?;
    collision::register(m)?;
    traj::register(m)?;
    m.add_class::<PyRobot>()?;
    m.add_class::<PyJoint>()?;
    m.add_class::<PyBody>()?;
    m.add_class::<PyTree>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(import_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(import_urdf_string, m)?)?;
    m.add_function(wrap_pyfunction!(export_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(trvec2tform, m)?)?;
    m.add_function(wrap_pyfunction!(axang2tform, m)?)?;
    m.add_function(wrap_pyfunction!(eul2tform, m)?)?;
    Ok(())
}
