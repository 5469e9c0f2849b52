//! Generalized inverse kinematics from Python: the toolbox's constraint objects
//! (`armlab.ConstraintAiming(...)`, ...) or dicts as in `armlab gik`'s JSON file, read into
//! `armlab::ik::gik::Constraint`s, and `Robot.generalized_inverse_kinematics`.
//!
//! A constraint is a dict with a `type` (`pose_target`, `position_target`,
//! `orientation_target`, `aiming`, `joint_bounds`, `cartesian_bounds`, `distance_bounds`) and
//! the toolbox's property names in snake case (docs/gik.md); an omitted property (or None)
//! takes the toolbox's default. A constraint object holds the same fields. Unknown fields are
//! refused; errors name the constraint's index (from 0), its type and the field, as the CLI's
//! do: `constraints[1] (distance_bounds), bounds: ...`.

use crate::arrays::{self, Dim};
use crate::errors;
use armlab::ik::gik::{
    Aiming, CartesianBounds, Constraint, DistanceBounds, JointBounds, OrientationTarget,
    PoseTarget, PositionTarget,
};
use armlab::spatial::{tform_to_pose, Pose, Tform};
use armlab::Model;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use pyo3::PyClassInitializer;

/// The most constraints in one solve (as the CLI's file).
pub const MAX_CONSTRAINTS: usize = 256;

/// Every `type` and the fields it takes.
const KINDS: &[(&str, &[&str])] = &[
    (
        "pose_target",
        &[
            "end_effector",
            "reference_body",
            "target_transform",
            "orientation_tolerance",
            "position_tolerance",
            "weights",
        ],
    ),
    (
        "position_target",
        &[
            "end_effector",
            "reference_body",
            "target_position",
            "position_tolerance",
            "weights",
        ],
    ),
    (
        "orientation_target",
        &[
            "end_effector",
            "reference_body",
            "target_orientation",
            "orientation_tolerance",
            "weights",
        ],
    ),
    (
        "aiming",
        &[
            "end_effector",
            "reference_body",
            "target_point",
            "angular_tolerance",
            "weights",
        ],
    ),
    ("joint_bounds", &["bounds", "weights"]),
    (
        "cartesian_bounds",
        &[
            "end_effector",
            "reference_body",
            "target_transform",
            "bounds",
            "weights",
        ],
    ),
    (
        "distance_bounds",
        &["end_effector", "reference_body", "bounds", "weights"],
    ),
];

const TYPES: &str = "pose_target, position_target, orientation_target, aiming, joint_bounds, cartesian_bounds, distance_bounds";

fn fields_of(kind: &str) -> Option<&'static [&'static str]> {
    KINDS.iter().find(|(k, _)| *k == kind).map(|(_, f)| *f)
}

/// The base class of the constraint objects: a type and its fields.
///
/// Read a field as an attribute (`c.target_point`; None when it takes the default), set it the
/// same way (`c.angular_tolerance = 0.01`; None restores the default), `c.type` is the type's
/// name and `c.to_dict()` the dict `generalized_inverse_kinematics` also accepts. A value's
/// type and shape are checked when it is set (`c.target_point = "abc"` raises at once); what
/// depends on the robot (body names, the joint count of `joint_bounds`) is checked when the
/// constraint is solved, with the constraint's index in the message.
#[pyclass(module = "armlab", name = "Constraint", subclass, frozen)]
pub struct PyConstraint {
    kind: &'static str,
    fields: Py<PyDict>,
}

impl PyConstraint {
    fn make(
        py: Python<'_>,
        kind: &'static str,
        first: Option<(&str, Bound<'_, PyAny>)>,
        rest: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let c = PyConstraint {
            kind,
            fields: PyDict::new(py).unbind(),
        };
        if let Some((name, v)) = first {
            c.set(py, name, v)?;
        }
        if let Some(rest) = rest {
            for (k, v) in rest.iter() {
                c.set(py, &k.extract::<String>()?, v)?;
            }
        }
        Ok(c)
    }

    fn set(&self, py: Python<'_>, name: &str, value: Bound<'_, PyAny>) -> PyResult<()> {
        let allowed = fields_of(self.kind).unwrap_or(&[]);
        if !allowed.contains(&name) {
            return Err(errors::input(format!(
                "{}: unknown field '{name}' (fields: {})",
                self.kind,
                allowed.join(", ")
            )));
        }
        if !value.is_none() {
            check_field(py, self.kind, name, &value)?;
        }
        let d = self.fields.bind(py);
        if value.is_none() {
            if d.contains(name)? {
                d.del_item(name)?;
            }
            Ok(())
        } else {
            d.set_item(name, value)
        }
    }
}

#[pymethods]
impl PyConstraint {
    /// The type's name, as in the CLI's JSON: "aiming", "pose_target", ...
    #[getter(r#type)]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The constraint as a dict with its `type` and the fields set (defaults left out).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("type", self.kind)?;
        for (k, v) in self.fields.bind(py).iter() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let allowed = fields_of(self.kind).unwrap_or(&[]);
        if !allowed.contains(&name) {
            return Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                "{}: no field '{name}' (fields: {})",
                self.kind,
                allowed.join(", ")
            )));
        }
        Ok(match self.fields.bind(py).get_item(name)? {
            Some(v) => v.unbind(),
            None => py.None(),
        })
    }

    fn __setattr__(&self, py: Python<'_>, name: &str, value: Bound<'_, PyAny>) -> PyResult<()> {
        self.set(py, name, value)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (k, v) in slf.get().fields.bind(slf.py()).iter() {
            parts.push(format!("{}={}", k, v.repr()?));
        }
        Ok(format!("{}({})", slf.get_type().name()?, parts.join(", ")))
    }
}

macro_rules! body_constraint {
    ($rust:ident, $py:literal, $kind:literal, $doc:literal) => {
        #[doc = $doc]
        ///
        /// `end_effector` (a body name) is required before a solve; the other fields are
        /// keyword arguments (docs/gik.md lists them and their defaults) or attributes.
        #[pyclass(module = "armlab", name = $py, extends = PyConstraint, frozen)]
        pub struct $rust;

        #[pymethods]
        impl $rust {
            #[new]
            #[pyo3(signature = (end_effector=None, **fields))]
            fn new<'py>(
                py: Python<'py>,
                end_effector: Option<Bound<'py, PyAny>>,
                fields: Option<&Bound<'py, PyDict>>,
            ) -> PyResult<PyClassInitializer<$rust>> {
                let first = end_effector.map(|e| ("end_effector", e));
                Ok(
                    PyClassInitializer::from(PyConstraint::make(py, $kind, first, fields)?)
                        .add_subclass($rust),
                )
            }
        }
    };
}

body_constraint!(
    PyPoseTarget,
    "ConstraintPoseTarget",
    "pose_target",
    "`constraintPoseTarget`: the pose of `end_effector` in `reference_body` (default the base) is `target_transform` (4, 4), within `orientation_tolerance` (rad) and `position_tolerance` (m); `weights` [orientation, position]."
);
body_constraint!(
    PyPositionTarget,
    "ConstraintPositionTarget",
    "position_target",
    "`constraintPositionTarget`: the origin of `end_effector` in `reference_body` is `target_position` (3,), within `position_tolerance` (m)."
);
body_constraint!(
    PyOrientationTarget,
    "ConstraintOrientationTarget",
    "orientation_target",
    "`constraintOrientationTarget`: the orientation of `end_effector` in `reference_body` is the quaternion `target_orientation` [w, x, y, z], within `orientation_tolerance` (rad)."
);
body_constraint!(
    PyAiming,
    "ConstraintAiming",
    "aiming",
    "`constraintAiming`: the z axis of `end_effector` points at `target_point` (3,) in `reference_body`, within `angular_tolerance` (rad)."
);
body_constraint!(
    PyCartesianBounds,
    "ConstraintCartesianBounds",
    "cartesian_bounds",
    "`constraintCartesianBounds`: the origin of `end_effector`, in the frame `target_transform` of `reference_body`, lies in the box `bounds` (3, 2) of [min, max] rows."
);
body_constraint!(
    PyDistanceBounds,
    "ConstraintDistanceBounds",
    "distance_bounds",
    "`constraintDistanceBounds`: the distance between the origins of `end_effector` and `reference_body` lies in `bounds` [min, max] (m)."
);

/// `constraintJointBounds`: configuration entry k stays in row k of `bounds` (n, 2), default
/// the robot's limits; box bounds of the solver (`weights` (n,) are accepted and unused).
#[pyclass(module = "armlab", name = "ConstraintJointBounds", extends = PyConstraint, frozen)]
pub struct PyJointBounds;

#[pymethods]
impl PyJointBounds {
    #[new]
    #[pyo3(signature = (bounds=None, **fields))]
    fn new<'py>(
        py: Python<'py>,
        bounds: Option<Bound<'py, PyAny>>,
        fields: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<PyClassInitializer<PyJointBounds>> {
        let first = bounds.map(|b| ("bounds", b));
        Ok(
            PyClassInitializer::from(PyConstraint::make(py, "joint_bounds", first, fields)?)
                .add_subclass(PyJointBounds),
        )
    }
}

/// Adds the constraint classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConstraint>()?;
    m.add_class::<PyPoseTarget>()?;
    m.add_class::<PyPositionTarget>()?;
    m.add_class::<PyOrientationTarget>()?;
    m.add_class::<PyAiming>()?;
    m.add_class::<PyJointBounds>()?;
    m.add_class::<PyCartesianBounds>()?;
    m.add_class::<PyDistanceBounds>()?;
    Ok(())
}

/// Checks one field's value as the solve will read it (type and shape, a rigid transform),
/// without the robot: `joint_bounds`' row count is checked at the solve.
fn check_field(py: Python<'_>, kind: &str, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
    let d = PyDict::new(py);
    d.set_item(name, value)?;
    let f = Fields {
        at: kind.to_string(),
        d,
    };
    match (kind, name) {
        (_, "end_effector" | "reference_body") => f.string(name).map(drop),
        (_, "target_transform") => f.transform(name).map(drop),
        (_, "target_position" | "target_point") => f.fixed(name, [0.0; 3]).map(drop),
        (_, "target_orientation") => f.fixed(name, [0.0; 4]).map(drop),
        ("pose_target", "weights") | ("distance_bounds", "bounds") => {
            f.fixed(name, [0.0; 2]).map(drop)
        }
        ("cartesian_bounds", "weights") => f.fixed(name, [0.0; 3]).map(drop),
        ("cartesian_bounds", "bounds") => f.array(name, &[Dim::Is(3), Dim::Is(2)]).map(drop),
        ("joint_bounds", "weights") => f.array(name, &[Dim::Any("n")]).map(drop),
        ("joint_bounds", "bounds") => f.array(name, &[Dim::Any("n"), Dim::Is(2)]).map(drop),
        _ => f.number(name, 0.0).map(drop),
    }
}

/// One constraint's fields, read one at a time with the constraint named in every error.
struct Fields<'py> {
    at: String,
    d: Bound<'py, PyDict>,
}

impl<'py> Fields<'py> {
    fn get(&self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.d.get_item(name)?.filter(|v| !v.is_none()))
    }

    fn what(&self, name: &str) -> String {
        format!("{}, {name}", self.at)
    }

    fn string(&self, name: &str) -> PyResult<Option<String>> {
        match self.get(name)? {
            None => Ok(None),
            Some(v) => v
                .extract::<String>()
                .map(Some)
                .map_err(|_| errors::input(format!("{}: expected a str", self.what(name)))),
        }
    }

    fn required(&self, name: &str) -> PyResult<String> {
        self.string(name)?
            .ok_or_else(|| errors::input(format!("{}: missing field `{name}`", self.at)))
    }

    fn number(&self, name: &str, default: f64) -> PyResult<f64> {
        match self.get(name)? {
            None => Ok(default),
            Some(v) => {
                if v.is_instance_of::<pyo3::types::PyBool>() {
                    return Err(errors::input(format!(
                        "{}: expected a number, got a bool",
                        self.what(name)
                    )));
                }
                v.extract::<f64>()
                    .map_err(|_| errors::input(format!("{}: expected a number", self.what(name))))
            }
        }
    }

    /// A float64 array of the given shape (a list or a float64 numpy array), row-major.
    fn array(&self, name: &str, dims: &[Dim]) -> PyResult<Option<Vec<f64>>> {
        match self.get(name)? {
            None => Ok(None),
            Some(v) => {
                arrays::with_f64(&v, &self.what(name), &[dims], |d, _, _| Ok(d.to_vec())).map(Some)
            }
        }
    }

    fn fixed<const N: usize>(&self, name: &str, default: [f64; N]) -> PyResult<[f64; N]> {
        Ok(match self.array(name, &[Dim::Is(N)])? {
            None => default,
            Some(v) => {
                let mut a = [0.0; N];
                a.copy_from_slice(&v);
                a
            }
        })
    }

    fn transform(&self, name: &str) -> PyResult<Pose> {
        match self.array(name, &[Dim::Is(4), Dim::Is(4)])? {
            None => Ok(Pose::identity()),
            Some(v) => {
                tform_to_pose(&Tform::from_row_slice(&v), &self.what(name)).map_err(errors::core)
            }
        }
    }
}

/// The dict of one entry: a dict as it is, or a constraint object's `to_dict()`.
fn entry_dict<'py>(i: usize, item: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    if let Ok(c) = item.cast::<PyConstraint>() {
        return c.get().to_dict(item.py());
    }
    if let Ok(d) = item.cast::<PyDict>() {
        return Ok(d.clone());
    }
    let tn = item
        .get_type()
        .name()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(errors::input(format!(
        "constraints[{i}]: expected a dict or an armlab.Constraint, got {tn}"
    )))
}

/// Reads `constraints` (a list or tuple of dicts or constraint objects) for `model`.
pub fn parse_constraints(
    model: &Model,
    constraints: &Bound<'_, PyAny>,
) -> PyResult<Vec<Constraint>> {
    let items: Vec<Bound<'_, PyAny>> = if let Ok(l) = constraints.cast::<PyList>() {
        l.iter().collect()
    } else if let Ok(t) = constraints.cast::<PyTuple>() {
        t.iter().collect()
    } else {
        return Err(errors::input(
            "constraints: expected a list of dicts or armlab.Constraint objects",
        ));
    };
    if items.len() > MAX_CONSTRAINTS {
        return Err(errors::input(format!(
            "constraints: {} constraints, at most {MAX_CONSTRAINTS} are accepted",
            items.len()
        )));
    }
    let n = model.nq();
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let d = entry_dict(i, item)?;
        let kind: String = match d.get_item("type")? {
            None => {
                return Err(errors::input(format!(
                    "constraints[{i}]: missing field `type` (one of {TYPES})"
                )))
            }
            Some(t) => t
                .extract()
                .map_err(|_| errors::input(format!("constraints[{i}], type: expected a str")))?,
        };
        let Some(allowed) = fields_of(&kind) else {
            return Err(errors::input(format!(
                "constraints[{i}], type: unknown type '{kind}' (one of {TYPES})"
            )));
        };
        let at = format!("constraints[{i}] ({kind})");
        for k in d.keys() {
            let k: String = k.extract()?;
            if k != "type" && !allowed.contains(&k.as_str()) {
                return Err(errors::input(format!(
                    "{at}: unknown field `{k}` (fields: {})",
                    allowed.join(", ")
                )));
            }
        }
        let f = Fields { at, d };
        let c: Constraint = match kind.as_str() {
            "pose_target" => {
                let mut c = PoseTarget::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.target_transform = f.transform("target_transform")?;
                c.orientation_tolerance = f.number("orientation_tolerance", 0.0)?;
                c.position_tolerance = f.number("position_tolerance", 0.0)?;
                c.weights = f.fixed("weights", [1.0, 1.0])?;
                c.into()
            }
            "position_target" => {
                let mut c = PositionTarget::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.target_position = f.fixed("target_position", [0.0; 3])?;
                c.position_tolerance = f.number("position_tolerance", 0.0)?;
                c.weights = f.number("weights", 1.0)?;
                c.into()
            }
            "orientation_target" => {
                let mut c = OrientationTarget::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.target_orientation = f.fixed("target_orientation", [1.0, 0.0, 0.0, 0.0])?;
                c.orientation_tolerance = f.number("orientation_tolerance", 0.0)?;
                c.weights = f.number("weights", 1.0)?;
                c.into()
            }
            "aiming" => {
                let mut c = Aiming::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.target_point = f.fixed("target_point", [0.0; 3])?;
                c.angular_tolerance = f.number("angular_tolerance", 0.0)?;
                c.weights = f.number("weights", 1.0)?;
                c.into()
            }
            "joint_bounds" => {
                let mut c = JointBounds::new(model);
                if let Some(b) = f.array("bounds", &[Dim::Is(n), Dim::Is(2)])? {
                    c.bounds = b.chunks_exact(2).map(|r| [r[0], r[1]]).collect();
                }
                if let Some(w) = f.array("weights", &[Dim::Is(n)])? {
                    c.weights = w;
                }
                c.into()
            }
            "cartesian_bounds" => {
                let mut c = CartesianBounds::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.target_transform = f.transform("target_transform")?;
                if let Some(b) = f.array("bounds", &[Dim::Is(3), Dim::Is(2)])? {
                    c.bounds = [[b[0], b[1]], [b[2], b[3]], [b[4], b[5]]];
                }
                c.weights = f.fixed("weights", [1.0; 3])?;
                c.into()
            }
            _ => {
                let mut c = DistanceBounds::new(f.required("end_effector")?);
                c.reference_body = f.string("reference_body")?;
                c.bounds = f.fixed("bounds", [0.0, 0.0])?;
                c.weights = f.number("weights", 1.0)?;
                c.into()
            }
        };
        out.push(c);
    }
    Ok(out)
}
