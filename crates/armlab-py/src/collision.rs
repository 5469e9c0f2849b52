//! Collision checking from Python (`armlab-collision`): the world-object classes
//! (`CollisionBox`, `CollisionSphere`, `CollisionCylinder`, `CollisionCapsule`,
//! `CollisionMesh`), `armlab.load_scene`, and the bodies of `Robot.check_collision` and
//! `Robot.distances` (called from thin methods in `robot.rs`, since a class has one
//! `#[pymethods]` block). The robot's `GeometryModel` is built on the first query and kept.

use crate::arrays;
use crate::errors;
use armlab::spatial::{tform_to_pose, Pose};
use armlab::Model;
use armlab_collision::{
    CollisionError, CollisionOptions, CollisionShape, GeometryData, GeometryModel, Target,
    UrdfMeshes, World, WorldObject,
};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Mutex;

/// A collision error as `InputError` (every one is about the input it was given).
fn err(e: CollisionError) -> PyErr {
    match e {
        CollisionError::Core(e) => errors::core(e),
        other => errors::input(other.to_string()),
    }
}

/// A checked pose from a (4, 4) array: finite and rigid, else `InputError`.
fn pose_of(obj: &Bound<'_, PyAny>) -> PyResult<Pose> {
    let m = arrays::mat4(obj, "pose")?;
    if m.iter().any(|x| !x.is_finite()) {
        return Err(errors::input("pose: every entry must be a finite number"));
    }
    tform_to_pose(&m, "pose").map_err(errors::core)
}

/// A shape checked by the library, as `InputError` when refused.
fn checked(shape: CollisionShape, what: &str) -> PyResult<CollisionShape> {
    shape.validate(what).map_err(err)?;
    Ok(shape)
}

/// Generates the world object (the shape at its pose) of a shape class.
macro_rules! shape_class {
    ($ty:ident) => {
        impl $ty {
            /// The world object: the shape at its pose.
            fn object(&self) -> WorldObject {
                WorldObject::new(self.shape.clone(), self.pose)
            }
        }
    };
}

/// `collisionBox(x, y, z)`: a box of side lengths x, y, z (m, each in (0, 1e6]) centred on
/// its frame; `pose` (4, 4) places it in the robot's base frame (default identity).
#[pyclass(module = "armlab", name = "CollisionBox")]
pub struct PyBox {
    shape: CollisionShape,
    pose: Pose,
}

/// `collisionSphere(r)`: a sphere of radius r (m) centred on its frame; `pose` (4, 4).
#[pyclass(module = "armlab", name = "CollisionSphere")]
pub struct PySphere {
    shape: CollisionShape,
    pose: Pose,
}

/// `collisionCylinder(r, length)`: along its frame's z, centred (z in [-length/2,
/// length/2]); `pose` (4, 4).
#[pyclass(module = "armlab", name = "CollisionCylinder")]
pub struct PyCylinder {
    shape: CollisionShape,
    pose: Pose,
}

/// `collisionCapsule(r, length)`: the segment z in [-length/2, length/2] of its frame swept
/// by a ball of radius r (whole length `length + 2 r`); `pose` (4, 4).
#[pyclass(module = "armlab", name = "CollisionCapsule")]
pub struct PyCapsule {
    shape: CollisionShape,
    pose: Pose,
}

/// `collisionMesh(vertices)`: the convex hull of the (N, 3) points (N >= 4, not all in one
/// plane); `pose` (4, 4).
#[pyclass(module = "armlab", name = "CollisionMesh")]
pub struct PyMesh {
    shape: CollisionShape,
    pose: Pose,
}

shape_class!(PyBox);
shape_class!(PySphere);
shape_class!(PyCylinder);
shape_class!(PyCapsule);
shape_class!(PyMesh);

/// A primitive's sizes: box `[x, y, z]`, sphere `[r]`, cylinder and capsule `[r, length]`.
fn dims(s: &CollisionShape) -> [f64; 3] {
    match *s {
        CollisionShape::Box { x, y, z } => [x, y, z],
        CollisionShape::Sphere { radius } => [radius, 0.0, 0.0],
        CollisionShape::Cylinder { radius, length }
        | CollisionShape::Capsule { radius, length } => [radius, length, 0.0],
        CollisionShape::Mesh { .. } => [0.0; 3],
    }
}

fn get_pose<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    arrays::out_mat4(py, &p.to_homogeneous())
}

#[pymethods]
impl PyBox {
    /// Side length along x (m), read-only.
    #[getter]
    fn x(&self) -> f64 {
        dims(&self.shape)[0]
    }
    /// Side length along y (m), read-only.
    #[getter]
    fn y(&self) -> f64 {
        dims(&self.shape)[1]
    }
    /// Side length along z (m), read-only.
    #[getter]
    fn z(&self) -> f64 {
        dims(&self.shape)[2]
    }
    #[new]
    fn new(x: f64, y: f64, z: f64) -> PyResult<Self> {
        Ok(PyBox {
            shape: checked(CollisionShape::Box { x, y, z }, "CollisionBox")?,
            pose: Pose::identity(),
        })
    }
    /// The box's frame in the base frame, (4, 4), read/write (finite and rigid).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        get_pose(py, &self.pose)
    }
    #[setter]
    fn set_pose(&mut self, t: &Bound<'_, PyAny>) -> PyResult<()> {
        self.pose = pose_of(t)?;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.shape)
    }
}

#[pymethods]
impl PySphere {
    /// The radius (m), read-only.
    #[getter]
    fn radius(&self) -> f64 {
        dims(&self.shape)[0]
    }
    #[new]
    fn new(r: f64) -> PyResult<Self> {
        Ok(PySphere {
            shape: checked(CollisionShape::Sphere { radius: r }, "CollisionSphere")?,
            pose: Pose::identity(),
        })
    }
    /// The sphere's frame in the base frame, (4, 4), read/write.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        get_pose(py, &self.pose)
    }
    #[setter]
    fn set_pose(&mut self, t: &Bound<'_, PyAny>) -> PyResult<()> {
        self.pose = pose_of(t)?;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.shape)
    }
}

#[pymethods]
impl PyCylinder {
    /// The radius (m), read-only.
    #[getter]
    fn radius(&self) -> f64 {
        dims(&self.shape)[0]
    }
    /// The length along z (m), read-only.
    #[getter]
    fn length(&self) -> f64 {
        dims(&self.shape)[1]
    }
    #[new]
    fn new(r: f64, length: f64) -> PyResult<Self> {
        Ok(PyCylinder {
            shape: checked(
                CollisionShape::Cylinder { radius: r, length },
                "CollisionCylinder",
            )?,
            pose: Pose::identity(),
        })
    }
    /// The cylinder's frame in the base frame, (4, 4), read/write.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        get_pose(py, &self.pose)
    }
    #[setter]
    fn set_pose(&mut self, t: &Bound<'_, PyAny>) -> PyResult<()> {
        self.pose = pose_of(t)?;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.shape)
    }
}

#[pymethods]
impl PyCapsule {
    /// The radius (m), read-only.
    #[getter]
    fn radius(&self) -> f64 {
        dims(&self.shape)[0]
    }
    /// The length along z (m), read-only.
    #[getter]
    fn length(&self) -> f64 {
        dims(&self.shape)[1]
    }
    #[new]
    fn new(r: f64, length: f64) -> PyResult<Self> {
        Ok(PyCapsule {
            shape: checked(
                CollisionShape::Capsule { radius: r, length },
                "CollisionCapsule",
            )?,
            pose: Pose::identity(),
        })
    }
    /// The capsule's frame in the base frame, (4, 4), read/write.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        get_pose(py, &self.pose)
    }
    #[setter]
    fn set_pose(&mut self, t: &Bound<'_, PyAny>) -> PyResult<()> {
        self.pose = pose_of(t)?;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.shape)
    }
}

#[pymethods]
impl PyMesh {
    #[new]
    fn new(vertices: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = arrays::with_f64(
            vertices,
            "vertices",
            &[&[arrays::Dim::Any("N"), arrays::Dim::Is(3)]],
            |d, _, _| Ok(d.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()),
        )?;
        Ok(PyMesh {
            shape: checked(CollisionShape::Mesh { vertices: v }, "CollisionMesh")?,
            pose: Pose::identity(),
        })
    }
    /// The mesh's frame in the base frame, (4, 4), read/write.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        get_pose(py, &self.pose)
    }
    #[setter]
    fn set_pose(&mut self, t: &Bound<'_, PyAny>) -> PyResult<()> {
        self.pose = pose_of(t)?;
        Ok(())
    }
    /// The points given (N, 3).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = match &self.shape {
            CollisionShape::Mesh { vertices } => vertices.clone(),
            _ => Vec::new(),
        };
        PyArray2::from_owned_array(py, Array2::from_shape_fn((v.len(), 3), |(r, c)| v[r][c]))
    }
    fn __repr__(&self) -> String {
        match &self.shape {
            CollisionShape::Mesh { vertices } => {
                format!("CollisionMesh({} vertices)", vertices.len())
            }
            s => format!("{s:?}"),
        }
    }
}

/// A Python object as a world object (one of the five classes).
fn world_object(obj: &Bound<'_, PyAny>, i: usize) -> PyResult<WorldObject> {
    if let Ok(s) = obj.cast::<PyBox>() {
        return Ok(s.borrow().object());
    }
    if let Ok(s) = obj.cast::<PySphere>() {
        return Ok(s.borrow().object());
    }
    if let Ok(s) = obj.cast::<PyCylinder>() {
        return Ok(s.borrow().object());
    }
    if let Ok(s) = obj.cast::<PyCapsule>() {
        return Ok(s.borrow().object());
    }
    if let Ok(s) = obj.cast::<PyMesh>() {
        return Ok(s.borrow().object());
    }
    Err(errors::input(format!(
        "world[{i}]: expected an armlab.CollisionBox, CollisionSphere, CollisionCylinder, \
         CollisionCapsule or CollisionMesh"
    )))
}

/// The world of a call: a sequence of shape objects (at most [`MAX_WORLD`]).
fn world_of(world: Option<&Bound<'_, PyAny>>) -> PyResult<World> {
    let mut objs = Vec::new();
    if let Some(w) = world {
        for (i, o) in w.try_iter()?.enumerate() {
            if i >= MAX_WORLD {
                return Err(errors::input(format!(
                    "world: more than {MAX_WORLD} objects"
                )));
            }
            objs.push(world_object(&o?, i)?);
        }
    }
    World::new(&objs).map_err(err)
}

/// The most world objects one call takes: 100,000.
pub const MAX_WORLD: usize = 100_000;

/// A robot's collision state: the SRDF it was loaded with and, once a query has asked for
/// it, its geometry model and query buffers.
pub struct Cache {
    srdf: Option<armlab_urdf::srdf::Srdf>,
    state: Mutex<Option<(GeometryModel, GeometryData)>>,
}

impl Cache {
    /// No SRDF: parent-child pairs skipped, every other pair checked.
    pub fn new() -> Self {
        Cache {
            srdf: None,
            state: Mutex::new(None),
        }
    }

    /// Reads an SRDF (its warnings to `warnings.warn`) and builds the geometry model with it
    /// at once, so an SRDF naming unknown links raises at `load`.
    pub fn with_srdf(py: Python<'_>, model: &Model, path: &std::path::Path) -> PyResult<Self> {
        let s = armlab_urdf::srdf::read_srdf(path).map_err(|e| errors::input(e.to_string()))?;
        crate::warn_all(py, s.warnings.iter().map(|w| format!("{}:{w}", s.file)))?;
        let c = Cache {
            srdf: Some(s),
            state: Mutex::new(None),
        };
        c.with(model, |_, _| Ok(()))?;
        Ok(c)
    }

    /// Runs `f` with the geometry model (built on first use) and its buffers.
    fn with<R>(
        &self,
        model: &Model,
        f: impl FnOnce(&GeometryModel, &mut GeometryData) -> PyResult<R>,
    ) -> PyResult<R> {
        let mut g = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if g.is_none() {
            let mut gm = GeometryModel::new(model, &UrdfMeshes).map_err(err)?;
            if let Some(s) = &self.srdf {
                gm.apply_srdf(s).map_err(err)?;
            }
            let gd = gm.data();
            *g = Some((gm, gd));
        }
        let (gm, gd) = g.as_mut().expect("built above");
        f(gm, gd)
    }
}

impl Default for Cache {
    fn default() -> Self {
        Cache::new()
    }
}

/// The result of `Robot.check_collision`.
pub type CheckResult<'py> = (
    (bool, bool),
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// `Robot.check_collision`: MATLAB's `checkCollision`.
pub fn check_collision<'py>(
    py: Python<'py>,
    model: &Model,
    cache: &Cache,
    q: &Bound<'py, PyAny>,
    world: Option<&Bound<'py, PyAny>>,
    ignore_self: bool,
    exhaustive: bool,
) -> PyResult<CheckResult<'py>> {
    let q = arrays::vec_n(q, "q", model.nq())?;
    let world = world_of(world)?;
    let opts = CollisionOptions {
        ignore_self,
        exhaustive,
        margin: 0.0,
    };
    cache.with(model, |gm, gd| {
        let st = gm.check_collision(gd, &q, &world, &opts).map_err(err)?;
        let n = gd.size();
        let sep = Array2::from_shape_fn((n, n), |(i, j)| gd.separation(i, j));
        let wit = Array2::from_shape_fn((3 * n, 2 * n), |(r, c)| {
            gd.witness(r / 3, c / 2)[c % 2][r % 3]
        });
        Ok((
            (st.self_colliding, st.world_colliding),
            PyArray2::from_owned_array(py, sep),
            PyArray2::from_owned_array(py, wit),
        ))
    })
}

/// `Robot.distances`: every checked pair's distance and witness points.
pub fn distances<'py>(
    py: Python<'py>,
    model: &Model,
    cache: &Cache,
    q: &Bound<'py, PyAny>,
    world: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let q = arrays::vec_n(q, "q", model.nq())?;
    let world = world_of(world)?;
    cache.with(model, |gm, gd| {
        let names = gm.frame_names().to_vec();
        let list = PyList::empty(py);
        for p in gm.distances(gd, &q, &world, false).map_err(err)? {
            let d = PyDict::new(py);
            d.set_item("a", &names[p.a])?;
            match p.b {
                Target::Frame(j) => d.set_item("b", &names[j])?,
                Target::World(k) => d.set_item("b", format!("world:{k}"))?,
            }
            d.set_item("distance", p.distance)?;
            d.set_item("point_a", PyArray1::from_slice(py, p.point_a.as_slice()))?;
            d.set_item("point_b", PyArray1::from_slice(py, p.point_b.as_slice()))?;
            list.append(d)?;
        }
        Ok(list)
    })
}

/// A world object as a new Python shape object.
fn to_python<'py>(py: Python<'py>, o: WorldObject) -> PyResult<Bound<'py, PyAny>> {
    let pose = o.pose;
    let shape = o.shape;
    Ok(match shape {
        CollisionShape::Box { .. } => Bound::new(py, PyBox { shape, pose })?.into_any(),
        CollisionShape::Sphere { .. } => Bound::new(py, PySphere { shape, pose })?.into_any(),
        CollisionShape::Cylinder { .. } => Bound::new(py, PyCylinder { shape, pose })?.into_any(),
        CollisionShape::Capsule { .. } => Bound::new(py, PyCapsule { shape, pose })?.into_any(),
        CollisionShape::Mesh { .. } => Bound::new(py, PyMesh { shape, pose })?.into_any(),
    })
}

/// Reads a MoveIt PlanningScene YAML file: the world objects of its
/// `world.collision_objects` (boxes, spheres, cylinders; a mesh as the convex hull of its
/// vertices), each at the object's pose times the shape's, in the robot's base frame.
///
/// An object's `header.frame_id` must be empty, `world`, or `base` (default: the first other
/// frame the file names, taken as the robot's base, so one file names at most one base).
/// The reader's notes go to `warnings.warn`. Raises `InputError` naming the file and entry.
#[pyfunction]
#[pyo3(signature = (path, *, base=None))]
pub fn load_scene<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    base: Option<String>,
) -> PyResult<Bound<'py, PyList>> {
    let s = armlab_urdf::scene::read_scene(&path).map_err(|e| errors::input(e.to_string()))?;
    crate::warn_all(py, s.warnings.iter().cloned())?;
    let base = base.unwrap_or_else(|| {
        s.objects
            .iter()
            .map(|o| o.frame_id.trim_start_matches('/'))
            .find(|f| !f.is_empty() && *f != "world")
            .unwrap_or("")
            .to_string()
    });
    let objs = armlab_collision::world_from_scene(&s, &base).map_err(err)?;
    let out: Vec<Bound<'py, PyAny>> = objs
        .into_iter()
        .map(|o| to_python(py, o))
        .collect::<PyResult<_>>()?;
    PyList::new(py, out)
}

/// Adds the classes and `load_scene` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBox>()?;
    m.add_class::<PySphere>()?;
    m.add_class::<PyCylinder>()?;
    m.add_class::<PyCapsule>()?;
    m.add_class::<PyMesh>()?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    Ok(())
}
