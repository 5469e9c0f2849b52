//! Trajectories from Python: the toolbox's generators (`armlab::traj`) as module functions,
//! numpy in and out.
//!
//! Shapes follow the toolbox: waypoints are (n, p), one row per joint (dimension) and one
//! column per waypoint; `q`, `qd`, `qdd` are (n, m), one column per sample. Stacks of matrices
//! put the sample first, as numpy does (`R` (m, 3, 3), `tforms` (m, 4, 4)); their velocities
//! keep one column per sample (`omega` (3, m), `vel` (6, m), angular rows first). Units: the
//! waypoints' (radians, metres) and seconds. Bad input raises `InputError` with the library's
//! message (the argument and the 1-based entry, as MATLAB counts).

use crate::arrays::{self, Dim};
use crate::errors;
use armlab::traj::{self, CubicOptions, QuinticOptions, TimeScaling, TrapParam, TrapvelOptions};
use nalgebra::{DMatrix, Matrix3, Matrix4};
use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

type Arr2<'py> = Bound<'py, PyArray2<f64>>;
type Arr3<'py> = Bound<'py, PyArray3<f64>>;

/// An (n, p) matrix argument.
fn matrix(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DMatrix<f64>> {
    arrays::with_f64(obj, what, &[&[Dim::Any("n"), Dim::Any("p")]], |d, s, _| {
        Ok(DMatrix::from_row_slice(s[0], s[1], d))
    })
}

/// An (n, p) matrix argument of a known shape.
fn matrix_of(obj: &Bound<'_, PyAny>, what: &str, n: usize, p: usize) -> PyResult<DMatrix<f64>> {
    arrays::with_f64(obj, what, &[&[Dim::Is(n), Dim::Is(p)]], |d, _, _| {
        Ok(DMatrix::from_row_slice(n, p, d))
    })
}

/// A (k,) vector argument of any length.
fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    arrays::with_f64(obj, what, &[&[Dim::Any("m")]], |d, _, _| Ok(d.to_vec()))
}

fn interval(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    let v = arrays::vec_n(obj, what, 2)?;
    Ok([v[0], v[1]])
}

/// A new (rows, cols) array from a matrix.
fn out_matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Arr2<'py> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn(m.shape(), |(r, c)| m[(r, c)]))
}

/// A (rows, m) array whose column `c` is `cols[c]`.
fn out_columns<'py, const R: usize>(
    py: Python<'py>,
    cols: &[nalgebra::SVector<f64, R>],
) -> Arr2<'py> {
    PyArray2::from_owned_array(
        py,
        Array2::from_shape_fn((R, cols.len()), |(r, c)| cols[c][r]),
    )
}

fn scaling_of(obj: Option<&Bound<'_, PyAny>>, m: usize) -> PyResult<TimeScaling> {
    match obj {
        None => Ok(TimeScaling::Linear),
        Some(o) => {
            let s = matrix_of(o, "time_scaling", 3, m)?;
            Ok(TimeScaling::Given(
                (0..m).map(|c| [s[(0, c)], s[(1, c)], s[(2, c)]]).collect(),
            ))
        }
    }
}

/// One trapezoid parameter: a number, (n,) one per row, or (n, p-1) one per row and segment.
fn trap_param(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    n: usize,
    segments: usize,
) -> PyResult<Option<TrapParam>> {
    let Some(o) = obj else {
        return Ok(None);
    };
    if o.is_instance_of::<pyo3::types::PyFloat>() || o.is_instance_of::<pyo3::types::PyInt>() {
        if o.is_instance_of::<pyo3::types::PyBool>() {
            return Err(errors::input(format!(
                "{what}: expected a number or an array, got a bool"
            )));
        }
        return Ok(Some(TrapParam::Scalar(o.extract()?)));
    }
    arrays::with_f64(
        o,
        what,
        &[&[Dim::Is(n)], &[Dim::Is(n), Dim::Is(segments)]],
        |d, _, k| {
            Ok(Some(if k == 0 {
                TrapParam::PerRow(d.to_vec())
            } else {
                TrapParam::PerSegment(DMatrix::from_row_slice(n, segments, d))
            }))
        },
    )
}

fn samples<'py>(py: Python<'py>, tr: &traj::Trajectory) -> (Arr2<'py>, Arr2<'py>, Arr2<'py>) {
    (
        out_matrix(py, &tr.q),
        out_matrix(py, &tr.qd),
        out_matrix(py, &tr.qdd),
    )
}

/// `[q, qd, qdd, t] = trapveltraj(waypoints, num_samples, PeakVelocity=, Acceleration=,
/// EndTime=, AccelTime=)`: rest-to-rest trapezoidal velocity on each segment.
///
/// `waypoints` (n, p), p >= 2; `num_samples` >= 2 evenly spaced over the whole motion. Give at
/// most two of `peak_velocity`, `acceleration`, `end_time` (each segment's duration, s),
/// `accel_time` (s), each a positive number, (n,) one per row, or (n, p-1) one per row and
/// segment; with fewer than two the toolbox's default shape fills in (each segment 1 s, a
/// third of it accelerating). Returns `q`, `qd`, `qdd` (n, num_samples) and `t`
/// (num_samples,). Parameters that no trapezoid satisfies raise `InputError` naming the
/// segment and row.
#[pyfunction]
#[pyo3(signature = (waypoints, num_samples, *, peak_velocity=None, acceleration=None, end_time=None, accel_time=None))]
pub fn trapveltraj<'py>(
    py: Python<'py>,
    waypoints: &Bound<'py, PyAny>,
    num_samples: usize,
    peak_velocity: Option<&Bound<'py, PyAny>>,
    acceleration: Option<&Bound<'py, PyAny>>,
    end_time: Option<&Bound<'py, PyAny>>,
    accel_time: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>, Bound<'py, PyArray1<f64>>)> {
    let w = matrix(waypoints, "waypoints")?;
    let (n, segs) = (w.nrows(), w.ncols().saturating_sub(1));
    let opts = TrapvelOptions {
        peak_velocity: trap_param(peak_velocity, "peak_velocity", n, segs)?,
        acceleration: trap_param(acceleration, "acceleration", n, segs)?,
        end_time: trap_param(end_time, "end_time", n, segs)?,
        accel_time: trap_param(accel_time, "accel_time", n, segs)?,
    };
    let tr = traj::trapveltraj(&w, num_samples, &opts).map_err(errors::core)?;
    let (q, qd, qdd) = samples(py, &tr);
    Ok((q, qd, qdd, arrays::out_vec(py, &tr.t)))
}

/// `[q, qd, qdd] = cubicpolytraj(waypoints, time_points, t_samples,
/// VelocityBoundaryCondition=)`: piecewise cubic Hermite through the waypoints.
///
/// `waypoints` (n, p), p >= 2; `time_points` (p,) strictly increasing (s); `t_samples` (m,)
/// any times (outside the waypoints' times the end pieces extrapolate, as `ppval`);
/// `velocity_boundary_condition` (n, p), the velocity at every waypoint, default zeros (the
/// toolbox's: the motion comes to rest at each waypoint). Returns `q`, `qd`, `qdd` (n, m).
#[pyfunction]
#[pyo3(signature = (waypoints, time_points, t_samples, *, velocity_boundary_condition=None))]
pub fn cubicpolytraj<'py>(
    py: Python<'py>,
    waypoints: &Bound<'py, PyAny>,
    time_points: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
    velocity_boundary_condition: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let w = matrix(waypoints, "waypoints")?;
    let opts = CubicOptions {
        velocity_boundary_condition: velocity_boundary_condition
            .map(|v| matrix_of(v, "velocity_boundary_condition", w.nrows(), w.ncols()))
            .transpose()?,
    };
    let tr = traj::cubicpolytraj(
        &w,
        &vector(time_points, "time_points")?,
        &vector(t_samples, "t_samples")?,
        &opts,
    )
    .map_err(errors::core)?;
    Ok(samples(py, &tr))
}

/// `cubic_spline_traj(waypoints, time_points, t_samples, v_start=None, v_end=None)`: the C2
/// cubic spline through the waypoints with the given end velocities ((n,) each, default
/// zeros), interior velocities chosen so the acceleration is continuous; SciPy's
/// `CubicSpline(time_points, waypoints.T, bc_type=((1, v_start), (1, v_end)))`. No toolbox
/// counterpart. Shapes as `cubicpolytraj`; returns `q`, `qd`, `qdd` (n, m).
#[pyfunction]
#[pyo3(signature = (waypoints, time_points, t_samples, v_start=None, v_end=None))]
pub fn cubic_spline_traj<'py>(
    py: Python<'py>,
    waypoints: &Bound<'py, PyAny>,
    time_points: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
    v_start: Option<&Bound<'py, PyAny>>,
    v_end: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let w = matrix(waypoints, "waypoints")?;
    let n = w.nrows();
    let ends = |v: Option<&Bound<'py, PyAny>>, what| match v {
        None => Ok(vec![0.0; n]),
        Some(v) => arrays::vec_n(v, what, n),
    };
    let tr = traj::cubic_spline_traj(
        &w,
        &vector(time_points, "time_points")?,
        &vector(t_samples, "t_samples")?,
        &ends(v_start, "v_start")?,
        &ends(v_end, "v_end")?,
    )
    .map_err(errors::core)?;
    Ok(samples(py, &tr))
}

/// `[q, qd, qdd] = quinticpolytraj(waypoints, time_points, t_samples,
/// VelocityBoundaryCondition=, AccelerationBoundaryCondition=)`: piecewise quintic meeting
/// position, velocity and acceleration at every waypoint.
///
/// Shapes as `cubicpolytraj`; `velocity_boundary_condition` and
/// `acceleration_boundary_condition` (n, p) each, default zeros. Returns `q`, `qd`, `qdd`
/// (n, m).
#[pyfunction]
#[pyo3(signature = (waypoints, time_points, t_samples, *, velocity_boundary_condition=None, acceleration_boundary_condition=None))]
pub fn quinticpolytraj<'py>(
    py: Python<'py>,
    waypoints: &Bound<'py, PyAny>,
    time_points: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
    velocity_boundary_condition: Option<&Bound<'py, PyAny>>,
    acceleration_boundary_condition: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let w = matrix(waypoints, "waypoints")?;
    let (n, p) = w.shape();
    let opts = QuinticOptions {
        velocity_boundary_condition: velocity_boundary_condition
            .map(|v| matrix_of(v, "velocity_boundary_condition", n, p))
            .transpose()?,
        acceleration_boundary_condition: acceleration_boundary_condition
            .map(|v| matrix_of(v, "acceleration_boundary_condition", n, p))
            .transpose()?,
    };
    let tr = traj::quinticpolytraj(
        &w,
        &vector(time_points, "time_points")?,
        &vector(t_samples, "t_samples")?,
        &opts,
    )
    .map_err(errors::core)?;
    Ok(samples(py, &tr))
}

/// `[q, qd, qdd] = bsplinepolytraj(control_points, t_interval, t_samples)`: the clamped
/// uniform cubic B-spline of the control points (n, p), p >= 4, over `t_interval` [t0, tf]
/// (t0 < tf, s). It starts at the first control point and ends at the last. Returns `q`,
/// `qd`, `qdd` (n, m).
#[pyfunction]
pub fn bsplinepolytraj<'py>(
    py: Python<'py>,
    control_points: &Bound<'py, PyAny>,
    t_interval: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
    let tr = traj::bsplinepolytraj(
        &matrix(control_points, "control_points")?,
        interval(t_interval, "t_interval")?,
        &vector(t_samples, "t_samples")?,
    )
    .map_err(errors::core)?;
    Ok(samples(py, &tr))
}

/// `[R, omega, alpha] = rottraj(R0, RF, t_interval, t_samples, TimeScaling=)`: orientation
/// from rotation matrix `R0` (3, 3) to `RF` by SLERP along the time scaling.
///
/// `t_interval` [t0, tf] (t0 < tf, s); `t_samples` (m,); `time_scaling` (3, m) the toolbox's
/// `[s; sd; sdd]` per sample, default linear over `t_interval` (at rest outside it). Returns
/// `R` (m, 3, 3), and the angular velocity `omega` and acceleration `alpha` (3, m) in the base
/// frame.
#[pyfunction]
#[pyo3(signature = (R0, RF, t_interval, t_samples, *, time_scaling=None))]
#[allow(non_snake_case)]
pub fn rottraj<'py>(
    py: Python<'py>,
    R0: &Bound<'py, PyAny>,
    RF: &Bound<'py, PyAny>,
    t_interval: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
    time_scaling: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr3<'py>, Arr2<'py>, Arr2<'py>)> {
    let rot = |o: &Bound<'py, PyAny>, what| {
        arrays::with_f64(o, what, &[&[Dim::Is(3), Dim::Is(3)]], |d, _, _| {
            Ok(Matrix3::from_row_slice(d))
        })
    };
    let t = vector(t_samples, "t_samples")?;
    let tr = traj::rottraj(
        &rot(R0, "R0")?,
        &rot(RF, "RF")?,
        interval(t_interval, "t_interval")?,
        &t,
        &scaling_of(time_scaling, t.len())?,
    )
    .map_err(errors::core)?;
    let r = Array3::from_shape_fn((tr.r.len(), 3, 3), |(k, i, j)| tr.r[k][(i, j)]);
    Ok((
        PyArray3::from_owned_array(py, r),
        out_columns(py, &tr.omega),
        out_columns(py, &tr.alpha),
    ))
}

/// `[tforms, vel, acc] = transformtraj(T0, TF, t_interval, t_samples, TimeScaling=)`: pose
/// from `T0` (4, 4) to `TF`, the orientation by SLERP and the origin on the straight line,
/// along the same time scaling (arguments as `rottraj`). Returns `tforms` (m, 4, 4) and the
/// velocities `vel` and accelerations `acc` (6, m), `[omega; v]`, angular rows first, base
/// frame.
#[pyfunction]
#[pyo3(signature = (T0, TF, t_interval, t_samples, *, time_scaling=None))]
#[allow(non_snake_case)]
pub fn transformtraj<'py>(
    py: Python<'py>,
    T0: &Bound<'py, PyAny>,
    TF: &Bound<'py, PyAny>,
    t_interval: &Bound<'py, PyAny>,
    t_samples: &Bound<'py, PyAny>,
    time_scaling: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr3<'py>, Arr2<'py>, Arr2<'py>)> {
    let t = vector(t_samples, "t_samples")?;
    let a: Matrix4<f64> = arrays::mat4(T0, "T0")?;
    let b: Matrix4<f64> = arrays::mat4(TF, "TF")?;
    let tr = traj::transformtraj(
        &a,
        &b,
        interval(t_interval, "t_interval")?,
        &t,
        &scaling_of(time_scaling, t.len())?,
    )
    .map_err(errors::core)?;
    let m = Array3::from_shape_fn((tr.tforms.len(), 4, 4), |(k, i, j)| tr.tforms[k][(i, j)]);
    Ok((
        PyArray3::from_owned_array(py, m),
        out_columns(py, &tr.vel),
        out_columns(py, &tr.acc),
    ))
}

/// Adds the trajectory functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(trapveltraj, m)?)?;
    m.add_function(wrap_pyfunction!(cubicpolytraj, m)?)?;
    m.add_function(wrap_pyfunction!(cubic_spline_traj, m)?)?;
    m.add_function(wrap_pyfunction!(quinticpolytraj, m)?)?;
    m.add_function(wrap_pyfunction!(bsplinepolytraj, m)?)?;
    m.add_function(wrap_pyfunction!(rottraj, m)?)?;
    m.add_function(wrap_pyfunction!(transformtraj, m)?)?;
    Ok(())
}
