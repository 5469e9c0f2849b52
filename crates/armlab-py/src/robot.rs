//! `armlab.Robot`: a compiled model with its kinematics, inverse kinematics and batches.

use crate::arrays::{self, Dim};
use crate::batch;
use crate::errors;
use crate::tree::PyTree;
use armlab::ik::{
    new_solver, Algorithm, AnalyticSolver, IkParams, IkSolution, IkSolver, IkStatus, Weights,
};
use armlab::spatial::{tform_to_pose, Pose};
use armlab::{FrameId, Model, Workspace};
use nalgebra::Matrix4;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::{Arc, Mutex, MutexGuard};

/// A compiled robot: the toolbox's `rigidBodyTree` once it is complete, with forward
/// kinematics, Jacobians, inverse kinematics (BFGS, Levenberg-Marquardt, closed form),
/// generalized inverse kinematics (constraints) and batches on every core.
///
/// Make one with `armlab.load(name_or_urdf_path)` or `RigidBodyTree.compile()`. It is
/// immutable and thread-safe; each call uses its own workspace, and IK solvers are kept per
/// algorithm inside the robot.
///
/// Units: metres and radians. Transforms are 4x4 float64 arrays, `T_a_b` maps points in frame
/// `b` to frame `a`. Jacobians are 6 x n, angular rows first, in the base frame.
#[pyclass(module = "armlab", name = "Robot", frozen)]
pub struct PyRobot {
    pub(crate) model: Arc<Model>,
    name: String,
    ws: Mutex<Workspace>,
    solvers: Mutex<Vec<CachedSolver>>,
    analytic: Mutex<Vec<(usize, Arc<AnalyticSolver>)>>,
    collision: crate::collision::Cache,
}

/// A cached IK solver: its algorithm, the end-effector frame index it was made for (0 for the
/// numeric solvers, which serve any body) and the solver.
type CachedSolver = (Algorithm, usize, Box<dyn IkSolver>);

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Parses `solver=`: `bfgs`, `lm` (or `levenberg-marquardt`), `analytic`.
pub fn parse_algorithm(s: &str) -> PyResult<Algorithm> {
    match s.to_ascii_lowercase().as_str() {
        "bfgs" => Ok(Algorithm::Bfgs),
        "lm" | "levenberg-marquardt" | "levenbergmarquardt" => Ok(Algorithm::LevenbergMarquardt),
        "analytic" => Ok(Algorithm::Analytic),
        _ => Err(errors::input(format!(
            "unknown solver '{s}' (solvers: bfgs, lm, analytic)"
        ))),
    }
}

/// The keyword-only solver options (`**options`) of `inverse_kinematics`, `ik_many` and
/// `generalized_inverse_kinematics`, over the algorithm's defaults: the toolbox's
/// `SolverParameters` in snake case. Unknown names are refused.
#[derive(Debug, Clone, Copy, Default)]
pub struct ParamArgs {
    max_iterations: Option<usize>,
    max_time: Option<f64>,
    solution_tolerance: Option<f64>,
    enforce_joint_limits: Option<bool>,
    allow_random_restart: Option<bool>,
    seed: Option<u64>,
}

/// The most iterations `max_iterations` may ask for (ten thousand times the toolbox's 1500).
pub const MAX_ITERATIONS: usize = 15_000_000;

/// The range of `max_time`, seconds (positive, at most a day).
pub const MAX_TIME_RANGE_S: std::ops::RangeInclusive<f64> = 0.0..=86_400.0;

/// The names `**options` accepts.
const OPTION_NAMES: &str =
    "max_iterations, max_time, solution_tolerance, enforce_joint_limits, allow_random_restart, seed";

impl ParamArgs {
    /// Reads `**options`: each value is checked for its type here and for its range by
    /// [`IkParams::check`] (in [`ParamArgs::params`]).
    pub fn from_kwargs(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut a = ParamArgs::default();
        let Some(options) = options else {
            return Ok(a);
        };
        for (k, v) in options.iter() {
            let name: String = k.extract()?;
            let bad = |what: &str| {
                errors::input(format!(
                    "{name}: expected {what}, got {}",
                    v.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            };
            match name.as_str() {
                "max_iterations" => {
                    a.max_iterations = Some(v.extract().map_err(|_| bad("an int >= 1"))?)
                }
                "max_time" => {
                    a.max_time = Some(v.extract().map_err(|_| bad("seconds in (0, 86400]"))?)
                }
                "solution_tolerance" => {
                    a.solution_tolerance = Some(v.extract().map_err(|_| bad("a number > 0"))?)
                }
                "enforce_joint_limits" => {
                    a.enforce_joint_limits = Some(v.extract().map_err(|_| bad("a bool"))?)
                }
                "allow_random_restart" => {
                    a.allow_random_restart = Some(v.extract().map_err(|_| bad("a bool"))?)
                }
                "seed" => a.seed = Some(v.extract().map_err(|_| bad("an int >= 0"))?),
                _ => {
                    return Err(errors::input(format!(
                        "unknown option '{name}' (options: {OPTION_NAMES})"
                    )))
                }
            }
        }
        Ok(a)
    }

    /// The parameters for `alg`: its defaults with these options over them, checked.
    pub fn params(&self, alg: Algorithm) -> PyResult<IkParams> {
        let mut p = IkParams::for_algorithm(alg);
        if let Some(v) = self.max_iterations {
            if !(1..=MAX_ITERATIONS).contains(&v) {
                return Err(errors::input(format!(
                    "max_iterations: expected an int in 1..={MAX_ITERATIONS}, got {v}"
                )));
            }
            p.max_iterations = v;
        }
        if let Some(v) = self.max_time {
            // Positive: a zero budget would end every solve before its first step.
            let d = armlab::seconds::duration_from_secs("max_time", v, MAX_TIME_RANGE_S)
                .ok()
                .filter(|d| !d.is_zero())
                .ok_or_else(|| {
                    errors::input(format!(
                        "max_time: expected seconds in (0, {}], got {}",
                        armlab::error::Short(*MAX_TIME_RANGE_S.end()),
                        armlab::error::Short(v)
                    ))
                })?;
            p.max_time = d;
        }
        if let Some(v) = self.solution_tolerance {
            p.solution_tolerance = v;
        }
        if let Some(v) = self.enforce_joint_limits {
            p.enforce_joint_limits = v;
        }
        if let Some(v) = self.allow_random_restart {
            p.allow_random_restart = v;
        }
        if let Some(v) = self.seed {
            p.seed = v;
        }
        p.check().map_err(errors::core)?;
        Ok(p)
    }
}

/// What `inverse_kinematics` and `ik_many` share: the algorithm, its parameters, the end
/// effector and the weights, read and checked once.
struct IkCall {
    alg: Algorithm,
    params: IkParams,
    frame: FrameId,
    weights: Weights,
}

fn weights_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Weights> {
    match obj {
        None => Ok(Weights::ONES),
        Some(o) => {
            let w = arrays::vec_n(o, "weights", 6)?;
            Weights::new([w[0], w[1], w[2], w[3], w[4], w[5]]).map_err(errors::core)
        }
    }
}

fn info_dict<'py>(py: Python<'py>, sol: &IkSolution) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let r = &sol.report;
    d.set_item("status", r.status.as_str())?;
    d.set_item("pose_error_norm", r.pose_error_norm)?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("num_random_restarts", r.num_random_restarts)?;
    d.set_item("exit_flag", r.exit_flag.code())?;
    let w: Vec<String> = sol.warnings.iter().map(|w| w.to_string()).collect();
    d.set_item("warnings", w)?;
    d.set_item("branch", sol.branch.map(|b| b.branch.to_string()))?;
    Ok(d)
}

impl PyRobot {
    /// Wraps a model.
    pub fn new(model: Model, name: String) -> Self {
        let ws = model.workspace();
        PyRobot {
            model: Arc::new(model),
            name,
            ws: Mutex::new(ws),
            solvers: Mutex::new(Vec::new()),
            analytic: Mutex::new(Vec::new()),
            collision: crate::collision::Cache::new(),
        }
    }

    /// The robot with this collision state (an SRDF's skipped pairs).
    pub fn with_collision(mut self, c: crate::collision::Cache) -> Self {
        self.collision = c;
        self
    }

    fn config(&self, q: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        arrays::vec_n(q, what, self.model.nq())
    }

    fn guess(&self, q: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        match q {
            Some(q) => self.config(q, "initial_guess"),
            None => Ok(self.model.home_configuration()),
        }
    }

    fn body(&self, name: &str, why: &'static str) -> PyResult<FrameId> {
        self.model.body_frame(name, why).map_err(errors::core)
    }

    /// Reads the arguments every IK call shares (`body`, `weights`, `solver`, `**options`).
    fn ik_call(
        &self,
        body: &str,
        weights: Option<&Bound<'_, PyAny>>,
        solver: &str,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<IkCall> {
        let alg = parse_algorithm(solver)?;
        Ok(IkCall {
            alg,
            params: ParamArgs::from_kwargs(options)?.params(alg)?,
            frame: self.body(body, "it cannot be the end effector of inverse kinematics")?,
            weights: weights_of(weights)?,
        })
    }

    fn analytic_for(&self, body: FrameId) -> PyResult<Arc<AnalyticSolver>> {
        let mut cache = lock(&self.analytic);
        if let Some((_, s)) = cache.iter().find(|(f, _)| *f == body.index()) {
            return Ok(s.clone());
        }
        // Built by the one constructor of every solver, kept as the closed form itself (its
        // every-branch solve is shared between threads).
        let built = armlab::ik::new_solver(
            self.model.clone(),
            armlab::ik::SolverChoice::analytic(),
            armlab::ik::IkParams::for_algorithm(Algorithm::Analytic),
            body,
        )
        .map_err(errors::core)?;
        let s = Arc::new(
            built
                .as_analytic()
                .cloned()
                .ok_or_else(|| errors::input("no closed-form solver for this body"))?,
        );
        cache.push((body.index(), s.clone()));
        Ok(s)
    }

    /// Runs `f` with the cached solver for `alg` (and for the closed form, `body`), made on
    /// first use, its parameters set to `params`.
    fn with_solver<R>(
        &self,
        alg: Algorithm,
        body: FrameId,
        params: &IkParams,
        f: impl FnOnce(&mut dyn IkSolver) -> armlab::Result<R>,
    ) -> PyResult<R> {
        let key = if alg == Algorithm::Analytic {
            body.index()
        } else {
            0
        };
        let mut cache = lock(&self.solvers);
        let pos = match cache.iter().position(|(a, k, _)| *a == alg && *k == key) {
            Some(p) => p,
            None => {
                let s = new_solver(self.model.clone(), alg, params.clone(), body)
                    .map_err(errors::core)?;
                cache.push((alg, key, s));
                cache.len() - 1
            }
        };
        let solver = &mut cache[pos].2;
        if solver.params() != params {
            solver.set_params(params.clone()).map_err(errors::core)?;
        }
        f(solver.as_mut()).map_err(errors::core)
    }
}

#[pymethods]
impl PyRobot {
    /// The robot's name (the built-in name or the URDF's `<robot name>`).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The base frame's name.
    #[getter]
    fn base_name(&self) -> &str {
        self.model.base_name()
    }

    /// The moving joints' names, in configuration order (the order of `q`).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .config_joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The bodies' names (the base excluded), parents before children.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model.frame_names()[1..].to_vec()
    }

    /// Number of configuration entries `n` (moving joints, mimic joints excluded).
    #[getter]
    fn num_joints(&self) -> usize {
        self.model.nq()
    }

    /// Lower position limits, shape (n,) (radians or metres; `-inf` for a continuous joint).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::out_vec(py, self.model.lower_limits())
    }

    /// Upper position limits, shape (n,) (`inf` for a continuous joint).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::out_vec(py, self.model.upper_limits())
    }

    /// `homeConfiguration`: every joint at its home position, shape (n,).
    fn home_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::out_vec(py, &self.model.home_configuration())
    }

    /// `randomConfiguration`: a random configuration, shape (n,). Finite limits: uniform
    /// between them; one infinite bound: the finite one plus or minus |N(0,1)|; both: N(0,1).
    /// `seed` (an int >= 0) makes it reproducible (ChaCha8, the same numbers as the Rust
    /// library and the CLI); without it the numbers come from the operating system.
    #[pyo3(signature = (seed=None))]
    fn random_configuration<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let q = match seed {
            Some(s) => self.model.random_configuration_seeded(s),
            None => self.model.random_configuration(&mut rand::rng()),
        };
        arrays::out_vec(py, &q)
    }

    /// `getTransform(robot, q, body, target)`: the pose of frame `body` expressed in frame
    /// `target` (the base when None), a (4, 4) float64 array. `q` has shape (n,); any frame
    /// name, base included, is accepted for both.
    #[pyo3(signature = (q, body, target=None))]
    fn get_transform<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        body: &str,
        target: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.nq();
        let t = arrays::with_f64(q, "q", &[&[Dim::Is(n)]], |q, _, _| {
            let mut ws = lock(&self.ws);
            self.model
                .get_transform(&mut ws, q, body, target)
                .map_err(errors::core)
        })?;
        Ok(arrays::out_mat4(py, &t))
    }

    /// `geometricJacobian(robot, q, body)`: the (6, n) Jacobian of `body`, angular rows first
    /// (`[omega; v] = J @ qdot`), in the base frame, reference point at the body's origin.
    fn geometric_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        body: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.nq();
        let j = arrays::with_f64(q, "q", &[&[Dim::Is(n)]], |q, _, _| {
            let mut ws = lock(&self.ws);
            self.model
                .geometric_jacobian(&mut ws, q, body)
                .map_err(errors::core)
        })?;
        Ok(arrays::out_jacobian(py, &j))
    }

    /// `ik(body, T, weights, initial_guess)`: inverse kinematics of `body` for the target
    /// pose `T` (4, 4) in the base frame. Returns `(q, info)`: the configuration (n,) and the
    /// solver's report, a dict with `status` ("success" or "best available"),
    /// `pose_error_norm` (|W e|), `iterations`, `num_random_restarts`, `exit_flag` (the
    /// toolbox's code), `warnings` (list of str) and `branch` (the closed form's branch name,
    /// else None).
    ///
    /// - `weights`: 6 non-negative numbers `[orientation xyz, position xyz]` (default ones;
    ///   the lab uses `[0.25, 0.25, 0.25, 1, 1, 1]`).
    /// - `initial_guess`: (n,), default the home configuration.
    /// - `solver`: "bfgs" (default, BFGS gradient projection), "lm" (Levenberg-Marquardt) or
    ///   "analytic" (closed form for 6R arms with a spherical wrist: the solution within the
    ///   limits nearest the guess).
    /// - `**options` (keyword only): the toolbox's solver parameters, default the algorithm's:
    ///   `max_iterations` (int in 1..=15,000,000), `max_time` (seconds in (0, 86400]), `solution_tolerance` (> 0),
    ///   `enforce_joint_limits` (bool), `allow_random_restart` (bool), `seed` (int >= 0, the
    ///   random restarts' stream). Any other name raises `InputError`.
    ///
    /// An unreachable target is not an error: its status is "best available". Releases the
    /// GIL while it solves.
    #[pyo3(signature = (body, T, weights=None, initial_guess=None, solver="bfgs", **options))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        body: &str,
        T: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
        initial_guess: Option<&Bound<'py, PyAny>>,
        solver: &str,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let c = self.ik_call(body, weights, solver, options)?;
        let target = tform_to_pose(&arrays::mat4(T, "T")?, "IK target").map_err(errors::core)?;
        let q0 = self.guess(initial_guess)?;
        let f = c.frame;
        let sol = py.detach(|| {
            self.with_solver(c.alg, f, &c.params, |s| {
                s.solve(f, &target, &c.weights, &q0)
            })
        })?;
        Ok((arrays::out_vec(py, &sol.config), info_dict(py, &sol)?))
    }

    /// Every closed-form solution for `body` at pose `T` (4, 4): a list of `(q, branch)`
    /// pairs, `q` of shape (n,) (the joints off the chain keep `initial_guess`'s values) and
    /// `branch` a name such as "shoulder front, elbow up, wrist not flipped". Solutions within
    /// the joint limits come first, each group sorted by distance from `initial_guess`
    /// (default home); those outside the limits are left out unless
    /// `include_outside_limits=True`. Every solution is checked by forward kinematics. An
    /// unreachable pose gives an empty list. A 6R chain of no closed-form family is solved
    /// by the general search, which may miss solutions (its branches read "search solution
    /// k of n found (the search may miss others)"); a chain that is not 6R raises
    /// `NoClosedFormError`.
    #[pyo3(signature = (body, T, initial_guess=None, include_outside_limits=false))]
    #[allow(non_snake_case)]
    fn inverse_kinematics_all<'py>(
        &self,
        py: Python<'py>,
        body: &str,
        T: &Bound<'py, PyAny>,
        initial_guess: Option<&Bound<'py, PyAny>>,
        include_outside_limits: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let f = self.body(body, "it cannot be the end effector of inverse kinematics")?;
        let target = tform_to_pose(&arrays::mat4(T, "T")?, "IK target").map_err(errors::core)?;
        let q0 = self.guess(initial_guess)?;
        let solver = self.analytic_for(f)?;
        let sols = {
            let mut ws = lock(&self.ws);
            solver
                .solve_all(&mut ws, &target, &q0)
                .map_err(errors::core)?
        };
        let out = PyList::empty(py);
        for s in sols.as_slice() {
            if !s.within_limits && !include_outside_limits {
                continue;
            }
            let q = solver.config(s, &q0);
            out.append((arrays::out_vec(py, &q), s.branch.to_string()))?;
        }
        Ok(out)
    }

    /// Forward kinematics of many configurations: `Q` of shape (N, n) gives the poses of
    /// `body` in `target` (default the base), shape (N, 4, 4); row `i` equals
    /// `get_transform(Q[i], body, target)`. Runs on every core with the GIL released:
    /// `threads` (keyword, >= 1) sets how many threads, default rayon's global pool
    /// (`RAYON_NUM_THREADS`, else one per core). `Q` is copied once first, so another Python
    /// thread cannot change it during the call; nothing is allocated per row.
    #[pyo3(signature = (Q, body, target=None, *, threads=None))]
    #[allow(non_snake_case)]
    fn fk_many<'py>(
        &self,
        py: Python<'py>,
        Q: &Bound<'py, PyAny>,
        body: &str,
        target: Option<&str>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let n = self.model.nq();
        let (qs, rows) =
            arrays::with_f64(Q, "Q", &[&[Dim::Any("N"), Dim::Is(n)]], |d, shape, _| {
                Ok((d.to_vec(), shape[0]))
            })?;
        let s = self.model.frame(body).map_err(errors::core)?;
        let t = match target {
            Some(t) => self.model.frame(t).map_err(errors::core)?,
            None => FrameId::BASE,
        };
        let pool = batch::pool(threads)?;
        let model = &self.model;
        let out = py.detach(|| {
            batch::install(pool.as_deref(), || {
                let mut out = vec![0.0; rows * 16];
                batch::fk_rows(model, &qs, s, t, &mut out).map_err(
                    |batch::RowError { row, error }| errors::input(format!("Q[{row}]: {error}")),
                )?;
                Ok::<_, PyErr>(out)
            })
        })?;
        let arr = Array3::from_shape_vec((rows, 4, 4), out)
            .map_err(|e| errors::input(format!("Q: {e}")))?;
        Ok(PyArray3::from_owned_array(py, arr))
    }

    /// Inverse kinematics of many targets: `Ts` of shape (N, 4, 4), `initial_guess` of shape
    /// (n,) (shared, default home) or (N, n) (one per target); `weights`, `solver` and
    /// `**options` as `inverse_kinematics`, `threads` as `fk_many`.
    ///
    /// Returns `(Qs, infos)`: `Qs` of shape (N, n), row `i` what
    /// `inverse_kinematics(body, Ts[i], ...)` answers with the same arguments, and `infos` a
    /// dict of columns of length N, one entry per target: `status` (list of str),
    /// `pose_error_norm` (float64 array), `iterations`, `num_random_restarts`, `exit_flag`
    /// (int64 arrays), `success` (bool array, `status == "success"`) and `branch` (list of
    /// str or None: the closed form's branch). So `Qs[infos["success"]]` are the solved
    /// rows and `{k: v[i] for k, v in infos.items()}` is row `i`'s info.
    ///
    /// Runs on every core with the GIL released, one solver per piece of work (four pieces
    /// per thread); nothing is allocated per target.
    #[pyo3(signature = (body, Ts, weights=None, initial_guess=None, solver="bfgs", *, threads=None, **options))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn ik_many<'py>(
        &self,
        py: Python<'py>,
        body: &str,
        Ts: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
        initial_guess: Option<&Bound<'py, PyAny>>,
        solver: &str,
        threads: Option<usize>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>)> {
        let c = self.ik_call(body, weights, solver, options)?;
        let n = self.model.nq();
        let targets = arrays::with_f64(
            Ts,
            "Ts",
            &[&[Dim::Any("N"), Dim::Is(4), Dim::Is(4)]],
            |d, _, _| {
                d.chunks_exact(16)
                    .enumerate()
                    .map(|(row, m)| {
                        let m = Matrix4::from_row_slice(m);
                        // The row's name is formatted only for an error.
                        tform_to_pose(&m, "Ts")
                            .or_else(|_| tform_to_pose(&m, &format!("Ts[{row}]")))
                            .map_err(errors::core)
                    })
                    .collect::<PyResult<Vec<Pose>>>()
            },
        )?;
        let rows = targets.len();
        let guesses = match initial_guess {
            None => self.model.home_configuration(),
            Some(g) => arrays::with_f64(
                g,
                "initial_guess",
                &[&[Dim::Is(n)], &[Dim::Is(rows), Dim::Is(n)]],
                |d, _, _| Ok(d.to_vec()),
            )?,
        };
        let pool = batch::pool(threads)?;
        let model = &self.model;
        let (qs, reports) = py.detach(|| {
            batch::install(pool.as_deref(), || {
                let mut qs = vec![0.0; rows * n];
                let mut reports = vec![batch::RowReport::default(); rows];
                let job = batch::IkJob {
                    algorithm: c.alg,
                    params: &c.params,
                    body: c.frame,
                    weights: &c.weights,
                    targets: &targets,
                    guesses: &guesses,
                };
                batch::ik_rows(model, &job, &mut qs, &mut reports).map_err(|e| match e {
                    batch::IkBatchError::Setup(e) => errors::core(e),
                    batch::IkBatchError::Row(batch::RowError { row, error }) => {
                        errors::input(format!("Ts[{row}]: {error}"))
                    }
                })?;
                Ok::<_, PyErr>((qs, reports))
            })
        })?;
        let infos = PyDict::new(py);
        let statuses: Vec<&str> = reports.iter().map(|r| r.status.as_str()).collect();
        infos.set_item("status", statuses)?;
        let col_f = |g: fn(&batch::RowReport) -> f64| {
            PyArray1::from_owned_array(py, Array1::from_iter(reports.iter().map(g)))
        };
        let col_i = |g: fn(&batch::RowReport) -> i64| {
            PyArray1::from_owned_array(py, Array1::from_iter(reports.iter().map(g)))
        };
        infos.set_item("pose_error_norm", col_f(|r| r.pose_error_norm))?;
        infos.set_item("iterations", col_i(|r| r.iterations as i64))?;
        infos.set_item(
            "num_random_restarts",
            col_i(|r| r.num_random_restarts as i64),
        )?;
        infos.set_item("exit_flag", col_i(|r| i64::from(r.exit_flag)))?;
        infos.set_item(
            "success",
            PyArray1::from_owned_array(
                py,
                Array1::from_iter(reports.iter().map(|r| r.status == IkStatus::Success)),
            ),
        )?;
        let branches: Vec<Option<String>> = reports
            .iter()
            .map(|r| r.branch.map(|b| b.to_string()))
            .collect();
        infos.set_item("branch", branches)?;
        let qs = Array2::from_shape_vec((rows, n), qs).map_err(|e| errors::input(e.to_string()))?;
        Ok((PyArray2::from_owned_array(py, qs), infos))
    }

    /// The toolbox's `generalizedInverseKinematics`: a configuration that meets every
    /// constraint at once. Returns `(q, info)`.
    ///
    /// - `constraints`: a list of constraint objects (`armlab.ConstraintPoseTarget`,
    ///   `ConstraintPositionTarget`, `ConstraintOrientationTarget`, `ConstraintAiming`,
    ///   `ConstraintJointBounds`, `ConstraintCartesianBounds`, `ConstraintDistanceBounds`) or
    ///   dicts as in `armlab gik`'s JSON file (`{"type": "aiming", "end_effector": "link6",
    ///   "target_point": [0.5, 0.2, 0.05]}`), 1 to 256 of them. Fields, defaults and ranges:
    ///   docs/gik.md; lengths in metres, angles in radians, poses in the reference body's frame.
    /// - `initial_guess`: (n,), default the home configuration.
    /// - `solver`: "bfgs" (default) or "lm".
    /// - `**options`: as `inverse_kinematics` (`max_iterations`, `max_time`, `seed`, ...).
    ///
    /// `info` has `status` ("success" when the total weighted violation norm is below
    /// `solution_tolerance`, else "best available"), `pose_error_norm` (that norm),
    /// `iterations`, `num_random_restarts`, `exit_flag`, `warnings` and
    /// `constraint_violations`: one `{"type": str, "violation": float}` per constraint, in
    /// order (the norm of its unweighted dead-zone residual; 0 when it holds). Releases the GIL
    /// while it solves.
    #[pyo3(signature = (constraints, initial_guess=None, solver="bfgs", **options))]
    fn generalized_inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        constraints: &Bound<'py, PyAny>,
        initial_guess: Option<&Bound<'py, PyAny>>,
        solver: &str,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let alg = parse_algorithm(solver)?;
        let params = ParamArgs::from_kwargs(options)?.params(alg)?;
        let cs = crate::gik::parse_constraints(&self.model, constraints)?;
        let q0 = self.guess(initial_guess)?;
        let model = self.model.clone();
        let (sol, violations) = py
            .detach(|| {
                // The one constructor of every solver (the end effector only matters to
                // the closed form).
                let ee = model.tool_body().unwrap_or(FrameId::BASE);
                let choice = armlab::ik::SolverChoice::generalized(alg.try_into()?);
                let mut solver = armlab::ik::new_solver(model, choice, params, ee)?;
                match solver.as_generalized_mut() {
                    Some(gik) => gik.solve_constraints(&cs, &q0),
                    None => unreachable!("new_solver builds the kind it is asked for"),
                }
            })
            .map_err(errors::core)?;
        let info = info_dict(py, &sol)?;
        info.del_item("branch")?;
        let list = PyList::empty(py);
        for v in violations.as_slice() {
            let d = PyDict::new(py);
            d.set_item("type", v.kind.as_str())?;
            d.set_item("violation", v.violation)?;
            list.append(d)?;
        }
        info.set_item("constraint_violations", list)?;
        Ok((arrays::out_vec(py, &sol.config), info))
    }

    /// The toolbox's `show`: draws the robot at one or more configurations into an image
    /// file, SVG or PNG by the name's extension, and returns the path. `q` is None (home),
    /// shape (n,), or shape (k, n) for k configurations overlaid in distinct colours (side by
    /// side panels with `side_by_side=True`). `view`: "3d" (default; `azimuth` and `elevation`
    /// in degrees, default -37.5 and 30), "xy", "xz" or "yz". `frames` draws each frame's
    /// triad, `visuals` the visual geometry, `names` the body names, `title` a title.
    #[pyo3(signature = (path, q=None, *, view="3d", azimuth=None, elevation=None, side_by_side=false, names=false, frames=true, visuals=true, title=None))]
    #[allow(clippy::too_many_arguments)]
    fn show(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        q: Option<&Bound<'_, PyAny>>,
        view: &str,
        azimuth: Option<f64>,
        elevation: Option<f64>,
        side_by_side: bool,
        names: bool,
        frames: bool,
        visuals: bool,
        title: Option<String>,
    ) -> PyResult<String> {
        use armlab_viz::{
            build_scene, render_svg, write_figure, Format, Layout, SceneOptions, Style, View,
        };
        Format::from_path(&path).map_err(errors::viz)?;
        let view = View::parse(view, azimuth, elevation).map_err(errors::viz)?;
        let n = self.model.nq();
        let configs: Vec<Vec<f64>> = match q {
            None => vec![self.model.home_configuration()],
            Some(q) => arrays::with_f64(
                q,
                "q",
                &[&[Dim::Is(n)], &[Dim::Any("k"), Dim::Is(n)]],
                |d, shape, k| {
                    Ok(if k == 0 {
                        vec![d.to_vec()]
                    } else {
                        (0..shape[0])
                            .map(|i| d[i * n..i * n + n].to_vec())
                            .collect()
                    })
                },
            )?,
        };
        let labels: Vec<String> = (1..=configs.len())
            .map(|i| format!("configuration {i}"))
            .collect();
        let options = SceneOptions {
            frames,
            visuals,
            names,
            ..SceneOptions::default()
        };
        let model = &self.model;
        py.detach(|| {
            let scene = build_scene(model, &configs, &labels, &options)?;
            let layout = if side_by_side {
                Layout::SideBySide
            } else {
                Layout::Overlay
            };
            let style = Style {
                title,
                ..Style::default()
            };
            let svg = render_svg(&scene, &view, layout, &style);
            write_figure(&path, &svg)
        })
        .map_err(errors::viz)?;
        Ok(path.display().to_string())
    }

    /// The description this robot was compiled from, as an editable `RigidBodyTree` (a copy).
    #[getter]
    fn tree(&self) -> PyTree {
        PyTree::from_tree(self.model.description().clone())
    }

    /// The toolbox's `showdetails`: the table of bodies, joints, parents and children.
    fn details(&self) -> String {
        self.model.description().details().to_string()
    }

    /// The robot as a URDF document (the toolbox's `exportrobot`), named `robot_name`
    /// (default the robot's name).
    #[pyo3(signature = (robot_name=None))]
    fn to_urdf(&self, py: Python<'_>, robot_name: Option<&str>) -> PyResult<String> {
        crate::export(
            py,
            self.model.description(),
            robot_name.unwrap_or(&self.name),
        )
    }

    // --- Dynamics (`crate::dynamics`; conventions there and in docs/python.md). ---

    /// Gravity in the base frame (m/s^2), shape (3,), read-only: set it on the tree
    /// (`tree.gravity = [0, 0, -9.81]; robot = tree.compile()`). Default [0, 0, 0].
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::out_vec(py, self.model.gravity().as_slice())
    }

    /// The joints' effort limits (URDF `<limit effort>`, N m or N), shape (n,), `inf` where the
    /// description gives none: `np.abs(tau) > robot.effort_limits[:, None]` flags a trajectory's
    /// torques (n, m).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e: Vec<f64> = self
            .model
            .max_efforts()
            .into_iter()
            .map(|e| e.unwrap_or(f64::INFINITY))
            .collect();
        arrays::out_vec(py, &e)
    }

    /// `inverseDynamics`: the torques (n,) giving `qdd` at `(q, qd)` under gravity while
    /// balancing `fext` (num_bodies, 6), `tau = M qdd + c + g - sum J^T fext`. `q` defaults to
    /// home, the rest to zero. Rows of `fext` are `[Tx Ty Tz Fx Fy Fz]` in the base frame about
    /// the base origin (`external_force` makes them). URDF damping and friction are not included.
    #[pyo3(signature = (q=None, qd=None, qdd=None, fext=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        qd: Option<&Bound<'py, PyAny>>,
        qdd: Option<&Bound<'py, PyAny>>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::dynamics::inverse_dynamics(py, &self.model, &mut lock(&self.ws), q, qd, qdd, fext)
    }

    /// `forwardDynamics`: the accelerations (n,) under torques `tau`, gravity and `fext`
    /// (`qd`, `tau`, `fext` zero when None). Raises `InputError` (a ValueError) naming the
    /// bodies without mass when the mass matrix is singular; never returns NaN.
    #[pyo3(signature = (q, qd, tau, fext=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        qd: Option<&Bound<'py, PyAny>>,
        tau: Option<&Bound<'py, PyAny>>,
        fext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::dynamics::forward_dynamics(py, &self.model, &mut lock(&self.ws), q, qd, tau, fext)
    }

    /// `massMatrix`: the joint-space mass matrix (n, n), symmetric, both triangles filled.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::dynamics::mass_matrix(py, &self.model, &mut lock(&self.ws), q)
    }

    /// `gravityTorque`: the torques (n,) holding `q` against gravity.
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::dynamics::gravity_torque(py, &self.model, &mut lock(&self.ws), q)
    }

    /// `velocityProduct`: the Coriolis and centrifugal torques (n,), independent of gravity.
    fn velocity_product<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        qd: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::dynamics::velocity_product(py, &self.model, &mut lock(&self.ws), q, qd)
    }

    /// `centerOfMass`: `(com (3,), jacobian (3, n))` in the base frame; bodies welded to the
    /// base count. Raises `InputError` when the bodies have no mass.
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<crate::dynamics::ComAndJacobian<'py>> {
        crate::dynamics::center_of_mass(py, &self.model, &mut lock(&self.ws), q)
    }

    /// `externalForce`: the `fext` (num_bodies, 6) applying `wrench` `[Tx Ty Tz Fx Fy Fz]` to
    /// `body` (rows in `body_names` order). Without `q` the wrench is in the base frame about
    /// the base origin; with `q` in the body's frame about its origin.
    #[pyo3(signature = (body, wrench, q=None))]
    fn external_force<'py>(
        &self,
        py: Python<'py>,
        body: &str,
        wrench: &Bound<'py, PyAny>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::dynamics::external_force(py, &self.model, &mut lock(&self.ws), body, wrench, q)
    }

    /// `inverse_dynamics` of every row of `Q`, `QD`, `QDD` (each (N, n)) -> (N, n), on every
    /// core with the GIL released (`threads` as `fk_many`).
    #[pyo3(signature = (Q, QD, QDD, threads=None))]
    #[allow(non_snake_case)]
    fn inverse_dynamics_many<'py>(
        &self,
        py: Python<'py>,
        Q: &Bound<'py, PyAny>,
        QD: &Bound<'py, PyAny>,
        QDD: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let names = ["Q", "QD", "QDD"];
        crate::dynamics::many(py, &self.model, false, names, Q, QD, QDD, threads)
    }

    /// `forward_dynamics` of every row of `Q`, `QD`, `TAU` (each (N, n)) -> (N, n), on every
    /// core with the GIL released.
    #[pyo3(signature = (Q, QD, TAU, threads=None))]
    #[allow(non_snake_case)]
    fn forward_dynamics_many<'py>(
        &self,
        py: Python<'py>,
        Q: &Bound<'py, PyAny>,
        QD: &Bound<'py, PyAny>,
        TAU: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let names = ["Q", "QD", "TAU"];
        crate::dynamics::many(py, &self.model, true, names, Q, QD, TAU, threads)
    }

    // --- Collision checking (`crate::collision`; docs/collision.md). ---

    /// MATLAB's `checkCollision(robot, q, world, IgnoreSelfCollision, Exhaustive)`:
    /// `((self_colliding, world_colliding), sep_dist, witness)`. `sep_dist` is square of side
    /// m + w + 1 over `body_names`, the w world objects, then the base, symmetric: the
    /// distance of each checked pair (m), NaN where colliding, inf where skipped (adjacent
    /// bodies, SRDF pairs, world-world, no geometry, or unchecked after the first collision
    /// without `exhaustive`). `witness` (3K, 2K): block (i, j) holds the closest point on i
    /// (column 0) and on j (column 1), base frame. `world` a sequence of `Collision*` objects.
    #[pyo3(
        signature = (q, world=None, *, ignore_self=false, exhaustive=false),
        text_signature = "($self, q, world=(), *, ignore_self=False, exhaustive=False)"
    )]
    fn check_collision<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        world: Option<&Bound<'py, PyAny>>,
        ignore_self: bool,
        exhaustive: bool,
    ) -> PyResult<crate::collision::CheckResult<'py>> {
        let c = &self.collision;
        crate::collision::check_collision(py, &self.model, c, q, world, ignore_self, exhaustive)
    }

    /// The distance of every checked pair at `q` (self pairs, then each body with geometry
    /// against each world object): a list of dicts `a`, `b` (a body name or "world:<i>"),
    /// `distance` (m, negative = minus the penetration depth), `point_a`, `point_b` (3,).
    #[pyo3(signature = (q, world=None), text_signature = "($self, q, world=())")]
    fn distances<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        world: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyList>> {
        crate::collision::distances(py, &self.model, &self.collision, q, world)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', {} bodies, {} joints)",
            self.name,
            self.model.num_bodies(),
            self.model.nq()
        )
    }
}
