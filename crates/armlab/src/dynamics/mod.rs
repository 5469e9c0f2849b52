//! Rigid-body dynamics over the compiled [`Model`]: the toolbox's `inverseDynamics`,
//! `forwardDynamics`, `massMatrix`, `gravityTorque`, `velocityProduct`, `centerOfMass` and
//! `externalForce`.
//!
//! | armlab | MATLAB (`rigidBodyTree`) | algorithm |
//! |---|---|---|
//! | [`Model::inverse_dynamics`] | `inverseDynamics(r, q, qd, qdd, fext)` | recursive Newton-Euler ([`rnea`](self)) |
//! | [`Model::forward_dynamics`] | `forwardDynamics(r, q, qd, tau, fext)` | articulated body (ABA); Cholesky of the CRBA mass matrix with mimic joints |
//! | [`Model::mass_matrix`] | `massMatrix(r, q)` | composite rigid body (CRBA), full symmetric matrix |
//! | [`Model::gravity_torque`] | `gravityTorque(r, q)` | RNEA at rest |
//! | [`Model::velocity_product`] | `velocityProduct(r, q, qd)` | RNEA without gravity and acceleration |
//! | [`Model::center_of_mass`] | `centerOfMass(r, q)` | mass-weighted sum; Jacobian from subtree sums |
//! | [`Model::external_force`] | `externalForce(r, body, wrench, q)` | one row of `fext` |
//! | [`Model::trajectory_torques`], [`Model::effort_report`] | (none) | RNEA per sample; peaks against URDF `effort` |
//!
//! # Conventions
//!
//! - **Units**: SI. Metres, radians, kilograms, seconds; torques in N m (revolute joints) or
//!   forces in N (prismatic joints); gravity in m/s^2.
//! - **Joint order**: the model's configuration order (body order, moving joints only). A mimic
//!   joint `q_m = multiplier * q_k + offset` has no entry of its own: its velocity and
//!   acceleration are `multiplier` times those of joint `k`, and its torque is folded into entry
//!   `k` (`tau_k += multiplier * tau_m`), as its Jacobian column is.
//! - **Spatial vectors**: motions `[w; v]` (angular first, as the geometric Jacobian's rows),
//!   forces and wrenches `[n; f]` = `[Tx Ty Tz Fx Fy Fz]`, moment first (MATLAB's order).
//! - **External wrenches** (`fext`): one row per body in body order (`num_bodies` rows, bodies
//!   on fixed joints included), each the wrench the environment applies to that body,
//!   **in the base frame, the moment taken about the base origin** (not the body's origin).
//!   [`Model::external_force`] builds such a row from a wrench in the base frame, or, given a
//!   configuration, from a wrench in the body's frame about the body's origin.
//! - **Sign**: `tau = M(q) qdd + c(q, qd) + g(q) - sum_i J_i^T fext_i`: the torque that
//!   produces `qdd` while balancing the external wrenches.
//! - **Gravity** is the tree's property ([`RigidBodyTree::set_gravity`](crate::RigidBodyTree::set_gravity)),
//!   default `[0 0 0]` as in MATLAB, in the base frame. It acts as an acceleration `-g` of the
//!   fixed base.
//! - **Centre of mass**: every body counts, bodies welded to the base by fixed joints included
//!   (the base itself has no mass; a URDF root link's `<inertial>` is dropped on import). Its
//!   Jacobian is 3 x nq in the base frame: `com_dot = J_com qd`.
//! - **Not modelled**: URDF `<dynamics damping friction>`, joint armature and rotor inertia are
//!   not part of the inverse dynamics (nor of MATLAB's): add `damping * qd` and friction
//!   yourself if you need them.
//!
//! A robot without inertial data (the embedded Mover6) has inverse dynamics and a mass matrix
//! of exactly zero; forward dynamics then refuses with [`DynamicsError::Singular`], which names
//! the bodies that carry no mass.
//!
//! Every function computes forward kinematics first (into the workspace) and never allocates
//! beyond what [`Model::workspace`] allocated, except [`Model::external_force`], which returns
//! a new matrix.
//!
//! ```
//! use armlab::robots;
//! let mut tree = robots::mover6()?;
//! for b in tree.body_names().into_iter().map(String::from).collect::<Vec<_>>() {
//!     let mut body = tree.body_mut(&b)?;
//!     body.set_mass(1.0)?;
//!     body.set_inertia([0.01, 0.01, 0.01, 0.0, 0.0, 0.0])?; // about the body origin, kg m^2
//! }
//! tree.set_gravity([0.0, 0.0, -9.81])?;
//! let model = tree.compile()?;
//! let mut ws = model.workspace();
//! let q = model.home_configuration();
//! let g = model.gravity_torque(&mut ws, &q)?.to_vec();
//! let tau = model.inverse_dynamics(&mut ws, &q, None, None, None)?.to_vec();
//! assert_eq!(g, tau);
//! let qdd = model.forward_dynamics(&mut ws, &q, None, &g, None)?;
//! assert!(qdd.iter().all(|a| a.abs() < 1e-9)); // holding torque: no acceleration
//! # Ok::<(), armlab::Error>(())
//! ```

mod aba;
mod batch;
mod com;
mod crba;
mod effort;
mod rnea;
mod spatial;

pub use batch::{forward_dynamics_rows, inverse_dynamics_rows};
pub use effort::EffortReport;
pub(crate) use spatial::BodyInertia;
use spatial::{Twist, WorldInertia, Wrench};

use crate::error::{join_names, Result, Short};
use crate::model::{Motion, QSource, Workspace};
use crate::Model;
use nalgebra::{DMatrix, Matrix3xX, Matrix6, Vector3, Vector6};
use thiserror::Error;

/// What can go wrong in a dynamics call.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A joint vector (`qd`, `qdd`, `tau`) of the wrong length.
    #[error("{what} has {got} values but the robot has {expected} moving joints")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Number of moving joints.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A NaN or infinite entry of a joint vector.
    #[error("{what}: joint '{joint}' has the non-finite value {}", Short(*.value))]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// The joint of that entry.
        joint: String,
        /// The value.
        value: f64,
    },
    /// `fext` with the wrong number of rows.
    #[error("fext has {got} rows but the robot has {expected} bodies (one [Tx Ty Tz Fx Fy Fz] row per body, in body order)")]
    WrenchRows {
        /// Number of bodies.
        expected: usize,
        /// Number of rows given.
        got: usize,
    },
    /// A NaN or infinite entry of a wrench.
    #[error("the wrench on body '{body}' has the non-finite value {}", Short(*.value))]
    NonFiniteWrench {
        /// The body.
        body: String,
        /// The value.
        value: f64,
    },
    /// Forward dynamics on a singular mass matrix (bodies without mass or inertia).
    #[error("forward dynamics: the mass matrix is singular at joint '{joint}' (it moves no mass or inertia); bodies without mass: {massless}")]
    Singular {
        /// The joint where the factorisation failed.
        joint: String,
        /// The bodies whose mass and inertia are zero, comma separated (or a note).
        massless: String,
    },
    /// Centre of mass of a robot whose bodies have no mass.
    #[error("center of mass: the robot's bodies have no mass (total mass 0 kg)")]
    NoMass,
    /// The result overflowed (finite inputs too large for `f64`).
    #[error("{what}: the result is not finite (the inputs are too large)")]
    Overflow {
        /// Which function.
        what: &'static str,
    },
}

/// The buffers of the dynamics algorithms, part of every [`Workspace`].
#[derive(Debug, Clone)]
pub(crate) struct Buffers {
    /// Per frame: the joint's motion subspace in the base frame (zero for a fixed joint).
    s: Vec<Twist>,
    /// Per frame: `(configuration index, scale)` of its joint (mimic joints: the followed
    /// index and the multiplier), `None` for fixed joints. Constant; copied from the model.
    qref: Vec<Option<(usize, f64)>>,
    /// Per frame: spatial velocity, acceleration and force.
    v: Vec<Twist>,
    a: Vec<Twist>,
    f: Vec<Wrench>,
    /// Per frame: the body's inertia in the base frame; composite inertias in the CRBA.
    inert: Vec<WorldInertia>,
    /// ABA: articulated inertias, bias forces, `U = IA S`, `1 / (S^T U)`, `u`, bias accelerations.
    ia: Vec<Matrix6<f64>>,
    pa: Vec<Vector6<f64>>,
    u: Vec<Vector6<f64>>,
    dinv: Vec<f64>,
    uu: Vec<f64>,
    c: Vec<Twist>,
    /// Per frame: whether a body of its subtree has mass or inertia. Constant.
    sub_massive: Vec<bool>,
    /// Subtree mass and first moment (centre of mass).
    msub: Vec<f64>,
    hsub: Vec<Vector3<f64>>,
    /// Joint-space outputs.
    tau: Vec<f64>,
    qdd: Vec<f64>,
    rhs: Vec<f64>,
    mass: DMatrix<f64>,
    chol: DMatrix<f64>,
    com_jac: Matrix3xX<f64>,
}

impl Buffers {
    pub(crate) fn new(model: &Model) -> Self {
        let n = model.num_frames();
        let nq = model.nq();
        Buffers {
            s: vec![Twist::ZERO; n],
            qref: model
                .steps
                .iter()
                .map(|st| match st.q {
                    QSource::None => None,
                    QSource::Index(k) => Some((k, 1.0)),
                    QSource::Mimic { index, mult, .. } => Some((index, mult)),
                })
                .collect(),
            sub_massive: {
                let mut m: Vec<bool> = model.inertia.iter().map(|b| b.massive).collect();
                for i in (1..n).rev() {
                    let p = model.parent[i];
                    m[p] |= m[i];
                }
                m
            },
            v: vec![Twist::ZERO; n],
            a: vec![Twist::ZERO; n],
            f: vec![Wrench::ZERO; n],
            inert: vec![WorldInertia::default(); n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u: vec![Vector6::zeros(); n],
            dinv: vec![0.0; n],
            uu: vec![0.0; n],
            c: vec![Twist::ZERO; n],
            msub: vec![0.0; n],
            hsub: vec![Vector3::zeros(); n],
            tau: vec![0.0; nq],
            qdd: vec![0.0; nq],
            rhs: vec![0.0; nq],
            mass: DMatrix::zeros(nq, nq),
            chol: DMatrix::zeros(nq, nq),
            com_jac: Matrix3xX::zeros(nq),
        }
    }
}

/// The external wrench on one body, as a row `[Tx Ty Tz Fx Fy Fz]` in the base frame about the
/// base origin (see the [module conventions](self)).
pub type WrenchRow = [f64; 6];

impl Model {
    /// Gravity in the base frame (m/s^2), from the tree ([`RigidBodyTree::gravity`](crate::RigidBodyTree::gravity)).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The total mass of the bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.inertia.iter().map(|b| b.m).sum()
    }

    /// The bodies without mass or inertia, in body order.
    pub fn massless_bodies(&self) -> Vec<&str> {
        (1..self.num_frames())
            .filter(|&i| !self.inertia[i].massive)
            .map(|i| self.names[i].as_str())
            .collect()
    }

    /// Checks a joint vector's length and values.
    fn check_joint_vector(&self, what: &'static str, v: &[f64]) -> Result<()> {
        if v.len() != self.nq() {
            return Err(DynamicsError::Length {
                what,
                expected: self.nq(),
                got: v.len(),
            }
            .into());
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(DynamicsError::NonFinite {
                what,
                joint: self.joint_names[self.q_frame[k]].clone(),
                value: v[k],
            }
            .into());
        }
        Ok(())
    }

    /// Checks `fext`: one finite row per body.
    fn check_fext(&self, fext: &[WrenchRow]) -> Result<()> {
        if fext.len() != self.num_bodies() {
            return Err(DynamicsError::WrenchRows {
                expected: self.num_bodies(),
                got: fext.len(),
            }
            .into());
        }
        for (b, row) in fext.iter().enumerate() {
            if let Some(v) = row.iter().find(|x| !x.is_finite()) {
                return Err(DynamicsError::NonFiniteWrench {
                    body: self.names[b + 1].clone(),
                    value: *v,
                }
                .into());
            }
        }
        Ok(())
    }

    /// Checks every input, then computes forward kinematics, every joint's motion subspace and
    /// every body's inertia in the base frame.
    fn prepare(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        vectors: [(&'static str, Option<&[f64]>); 2],
        fext: Option<&[WrenchRow]>,
    ) -> Result<()> {
        self.check_config(q)?;
        ws.check(self)?;
        for (what, v) in vectors.into_iter().filter_map(|(w, v)| v.map(|v| (w, v))) {
            self.check_joint_vector(what, v)?;
        }
        if let Some(f) = fext {
            self.check_fext(f)?;
        }
        self.fk_unchecked(ws, q);
        let b = &mut ws.dynamics;
        for i in 1..self.num_frames() {
            let st = &self.steps[i];
            let x = &ws.poses[i];
            b.s[i] = match (b.qref[i], self.motion[i]) {
                (None, _) => Twist::ZERO,
                (Some(_), Motion::Prismatic(_)) => {
                    let (w, _) = crate::model::joint_axis_at(st, x);
                    Twist {
                        w: Vector3::zeros(),
                        v: w,
                    }
                }
                (Some(_), _) => {
                    let (w, o) = crate::model::joint_axis_at(st, x);
                    Twist { w, v: o.cross(&w) }
                }
            };
            b.inert[i] = if self.inertia[i].massive {
                self.inertia[i].world(x)
            } else {
                WorldInertia::default()
            };
        }
        Ok(())
    }

    /// `inverseDynamics(robot, q, qd, qdd, fext)`: the joint torques (forces for prismatic
    /// joints) that give acceleration `qdd` at `(q, qd)` under gravity while balancing the
    /// external wrenches `fext`:
    /// `tau = M(q) qdd + c(q, qd) + g(q) - sum_i J_i^T fext_i`. `qd`, `qdd` and `fext` default to
    /// zero. Recursive Newton-Euler in base coordinates, O(n). URDF damping and friction are
    /// not included (see the [module conventions](self)).
    ///
    /// The result lives in the workspace until the next dynamics call.
    pub fn inverse_dynamics<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        fext: Option<&[WrenchRow]>,
    ) -> Result<&'w [f64]> {
        self.prepare(ws, q, [("qd", qd), ("qdd", qdd)], fext)?;
        rnea::rnea(self, &mut ws.dynamics, qd, qdd, true, fext);
        finite(&ws.dynamics.tau, "inverse dynamics")?;
        Ok(&ws.dynamics.tau)
    }

    /// `gravityTorque(robot, q)`: the torques that hold the robot still at `q` against gravity,
    /// `inverse_dynamics(q, 0, 0)`.
    pub fn gravity_torque<'w>(&self, ws: &'w mut Workspace, q: &[f64]) -> Result<&'w [f64]> {
        self.inverse_dynamics(ws, q, None, None, None)
    }

    /// `velocityProduct(robot, q, qd)`: the Coriolis and centrifugal torques
    /// `c(q, qd) = inverse_dynamics(q, qd, 0) - inverse_dynamics(q, 0, 0)`, independent of
    /// gravity.
    pub fn velocity_product<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
        qd: &[f64],
    ) -> Result<&'w [f64]> {
        self.prepare(ws, q, [("qd", Some(qd)), ("qdd", None)], None)?;
        rnea::rnea(self, &mut ws.dynamics, Some(qd), None, false, None);
        finite(&ws.dynamics.tau, "velocity product")?;
        Ok(&ws.dynamics.tau)
    }

    /// `massMatrix(robot, q)`: the joint-space mass matrix `M(q)` (nq x nq, symmetric positive
    /// semi-definite, definite when every joint moves some mass), both triangles filled.
    /// Composite rigid body algorithm in base coordinates.
    pub fn mass_matrix<'w>(&self, ws: &'w mut Workspace, q: &[f64]) -> Result<&'w DMatrix<f64>> {
        self.prepare(ws, q, [("qd", None), ("qdd", None)], None)?;
        crba::crba(self, &mut ws.dynamics);
        finite(ws.dynamics.mass.as_slice(), "mass matrix")?;
        Ok(&ws.dynamics.mass)
    }

    /// `forwardDynamics(robot, q, qd, tau, fext)`: the joint accelerations under torques `tau`,
    /// gravity and external wrenches, `qdd = M(q)^-1 (tau - c(q, qd) - g(q) + sum_i J_i^T fext_i)`.
    /// `qd` and `fext` default to zero. The articulated body algorithm, O(n); with mimic joints
    /// a Cholesky factorisation of the mass matrix. A singular mass matrix (bodies without mass)
    /// is [`DynamicsError::Singular`], naming the bodies without mass; never NaN.
    pub fn forward_dynamics<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
        qd: Option<&[f64]>,
        tau: &[f64],
        fext: Option<&[WrenchRow]>,
    ) -> Result<&'w [f64]> {
        self.prepare(ws, q, [("qd", qd), ("tau", Some(tau))], fext)?;
        let bad = if self.has_mimic {
            // The RNEA first: the CRBA turns the inertias into composite ones.
            rnea::rnea(self, &mut ws.dynamics, qd, None, true, fext);
            crba::crba(self, &mut ws.dynamics);
            crba::solve(&mut ws.dynamics, tau).map(|k| self.q_frame[k])
        } else {
            aba::aba(self, &mut ws.dynamics, qd, tau, fext)
        };
        if let Some(frame) = bad {
            let massless = self.massless_bodies();
            return Err(DynamicsError::Singular {
                joint: self.joint_names[frame].clone(),
                massless: if massless.is_empty() {
                    "none (the joint's axis passes through its subtree's centre of mass, with no inertia about it)".into()
                } else {
                    join_names(massless.into_iter())
                },
            }
            .into());
        }
        finite(&ws.dynamics.qdd, "forward dynamics")?;
        Ok(&ws.dynamics.qdd)
    }

    /// `centerOfMass(robot, q)`: the centre of mass of all bodies in the base frame (m) and its
    /// Jacobian (3 x nq, base frame, `com_dot = J qd`). Bodies welded to the base count; the
    /// base has no mass. A robot without mass is [`DynamicsError::NoMass`].
    pub fn center_of_mass<'w>(
        &self,
        ws: &'w mut Workspace,
        q: &[f64],
    ) -> Result<(Vector3<f64>, &'w Matrix3xX<f64>)> {
        self.prepare(ws, q, [("qd", None), ("qdd", None)], None)?;
        let c = com::com(self, &mut ws.dynamics).ok_or(DynamicsError::NoMass)?;
        finite(ws.dynamics.com_jac.as_slice(), "center of mass")?;
        if !c.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::Overflow {
                what: "center of mass",
            }
            .into());
        }
        Ok((c, &ws.dynamics.com_jac))
    }

    /// `externalForce(robot, body, wrench, q)`: the `fext` matrix (one row per body, in body
    /// order) that applies `wrench = [Tx Ty Tz Fx Fy Fz]` to `body` and nothing elsewhere.
    ///
    /// Without `q` the wrench is in the base frame with its moment about the **base origin**
    /// (a force `F` applied at a point `p` needs the moment `p x F` added). With `q` it is in
    /// the body's frame with its moment about the body's origin, converted once to the base
    /// frame at that configuration: `f_0 = R f_b`, `n_0 = R n_b + p x f_0` for the body's pose
    /// `(R, p)`. The base, an unknown body or a non-finite wrench is an error.
    pub fn external_force(
        &self,
        ws: &mut Workspace,
        body: &str,
        wrench: &WrenchRow,
        q: Option<&[f64]>,
    ) -> Result<Vec<WrenchRow>> {
        let f = self.body_frame(body, "it cannot carry an external wrench")?;
        if let Some(v) = wrench.iter().find(|x| !x.is_finite()) {
            return Err(DynamicsError::NonFiniteWrench {
                body: body.to_string(),
                value: *v,
            }
            .into());
        }
        let mut row = *wrench;
        if let Some(q) = q {
            let kin = self.forward_kinematics(ws, q)?;
            let x = kin.pose(f);
            let w = Wrench::from_row(wrench);
            let f0 = x.rotation * w.f;
            let n0 = x.rotation * w.n + x.translation.vector.cross(&f0);
            row = [n0.x, n0.y, n0.z, f0.x, f0.y, f0.z];
            if let Some(v) = row.iter().find(|x| !x.is_finite()) {
                return Err(DynamicsError::NonFiniteWrench {
                    body: body.to_string(),
                    value: *v,
                }
                .into());
            }
        }
        let mut out = vec![[0.0; 6]; self.num_bodies()];
        out[f.index() - 1] = row;
        Ok(out)
    }
}

/// [`DynamicsError::Overflow`] unless every value is finite.
fn finite(v: &[f64], what: &'static str) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::Overflow { what }.into())
    }
}
