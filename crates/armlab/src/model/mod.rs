//! The compiled, immutable model and its per-thread workspace.
//!
//! A [`Model`] is validated once from a [`RigidBodyTree`] and never changes. It stores the tree
//! as flat arrays indexed by [`FrameId`]: frame 0 is the base, frames `1..=N` are the bodies in the
//! tree's order (parents before children, so `parent[i] < i`). Each moving joint owns one entry of
//! the configuration vector `q`, in body order (the toolbox's order).
//!
//! A [`Workspace`] holds every buffer the algorithms write into. Make one per thread with
//! [`Model::workspace`]; forward kinematics, Jacobians and IK then never allocate.

mod compile;
mod kinematics;
mod workspace;

pub use kinematics::{JacobianFrame, Kinematics};

pub(crate) use kinematics::{fk_steps, jacobian_column, joint_axis_at};
pub use workspace::Workspace;

pub(crate) use compile::Step;
use compile::{JacAxis, Op, Place, Turn};
pub(crate) use compile::{Motion, QSource};

use crate::error::{join_names, Error, Result, Short};
use crate::spatial::{Pose, Tform};
use crate::tree::{JointType, RigidBodyTree};
use nalgebra::{Matrix6xX, Vector3};
use rand::Rng;
use rand::SeedableRng;

/// Index of a frame of a [`Model`]: 0 is the base, `i >= 1` the body `i` of the toolbox's
/// numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// The base frame.
    pub const BASE: FrameId = FrameId(0);

    /// The numeric index (0 = base).
    pub fn index(self) -> usize {
        self.0
    }
}

/// A joint value outside its limits (FK is still defined there; callers warn).
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// Joint name.
    pub joint: String,
    /// Configuration index.
    pub index: usize,
    /// The value.
    pub value: f64,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "joint '{}' value {} is outside its limits [{}, {}]",
            self.joint,
            Short(self.value),
            Short(self.lower),
            Short(self.upper)
        )
    }
}

/// A uniform sample of `[lo, hi]` (both finite): `rng.random_range(lo..=hi)` when the span
/// `hi - lo` is a finite number, as for every real joint; for a span past `f64::MAX` (limits
/// such as `[-9e307, 9e307]`, where `random_range` would panic) `lo (1 - u) + hi u` with `u`
/// uniform in `[0, 1)`, which stays finite and inside the limits. `lo` when `hi <= lo`.
pub(crate) fn uniform_in<R: Rng + ?Sized>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    if hi <= lo || hi.is_nan() || lo.is_nan() {
        return lo;
    }
    if (hi - lo).is_finite() {
        return rng.random_range(lo..=hi);
    }
    let u: f64 = rng.random();
    (lo * (1.0 - u) + hi * u).clamp(lo, hi)
}

/// The immutable compiled robot. `Send + Sync`: share it by reference between threads.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) id: u64,
    desc: RigidBodyTree,
    pub(crate) names: Vec<String>,
    pub(crate) parent: Vec<usize>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) joint_types: Vec<JointType>,
    pub(crate) jtp: Vec<Pose>,
    pub(crate) ctj: Vec<Pose>,
    pub(crate) ctj_identity: Vec<bool>,
    pub(crate) steps: Vec<compile::Step>,
    pub(crate) motion: Vec<Motion>,
    pub(crate) qsrc: Vec<QSource>,
    /// Whether any joint is a mimic joint (then two frames may write one Jacobian column).
    pub(crate) has_mimic: bool,
    /// Per frame: whether its path to the base holds every configuration entry and no mimic
    /// joint is in the model, so that its Jacobian writes every column exactly once (then the
    /// Jacobian buffer needs no zeroing first).
    pub(crate) path_has_every_q: Vec<bool>,
    // Per configuration index.
    pub(crate) q_frame: Vec<usize>,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) home: Vec<f64>,
    pub(crate) max_velocity: Vec<Option<f64>>,
    /// Per frame: mass properties for the dynamics (the base's are zero).
    pub(crate) inertia: Vec<crate::dynamics::BodyInertia>,
    /// Gravity in the base frame (m/s^2), the tree's property.
    pub(crate) gravity: Vector3<f64>,
}

impl Model {
    /// Validates and compiles a tree. Fails on a mimic joint whose target is missing or does not
    /// move; every other property was validated when it was set.
    pub fn new(tree: &RigidBodyTree) -> Result<Self> {
        compile::compile(tree)
    }

    /// The description this model was compiled from.
    pub fn description(&self) -> &RigidBodyTree {
        &self.desc
    }

    /// A new workspace sized for this model.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(self)
    }

    /// Number of configuration variables (moving joints, mimic joints excluded).
    pub fn nq(&self) -> usize {
        self.q_frame.len()
    }

    /// Number of frames: the base plus every body.
    pub fn num_frames(&self) -> usize {
        self.names.len()
    }

    /// Number of bodies (frames minus the base).
    pub fn num_bodies(&self) -> usize {
        self.names.len() - 1
    }

    /// The base's name.
    pub fn base_name(&self) -> &str {
        &self.names[0]
    }

    /// All frame names, base first.
    pub fn frame_names(&self) -> &[String] {
        &self.names
    }

    /// A frame's name.
    pub fn frame_name(&self, f: FrameId) -> &str {
        &self.names[f.0]
    }

    /// The frame called `name` (the base or a body).
    pub fn frame(&self, name: &str) -> Result<FrameId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(FrameId)
            .ok_or_else(|| Error::UnknownBody {
                name: name.to_string(),
                known: join_names(self.names.iter().map(|s| s.as_str())),
            })
    }

    /// The body called `name`; the base is an error (`what` says what the body is for).
    pub fn body_frame(&self, name: &str, what: &'static str) -> Result<FrameId> {
        let f = self.frame(name)?;
        if f.0 == 0 {
            return Err(Error::BaseNotABody(name.to_string(), what));
        }
        Ok(f)
    }

    /// The last body in the tree's order (the toolbox's usual end effector).
    pub fn last_body(&self) -> Option<FrameId> {
        (self.names.len() > 1).then(|| FrameId(self.names.len() - 1))
    }

    /// The tool end: the last body of the longest chain, i.e. the body with the most moving
    /// joints (revolute, prismatic, continuous or mimic) between it and the base; ties go to
    /// the deeper body, then to the later one in body order. A body welded to the base (a
    /// fixed `world` or `base` frame) is chosen only when no joint moves at all. `None` for a
    /// tree without bodies. The viewer's default marker body; one pass over the frames.
    pub fn tool_body(&self) -> Option<FrameId> {
        let n = self.names.len();
        if n < 2 {
            return None;
        }
        // Per frame: (moving joints on the path to the base, depth). Parents come first.
        let mut key = vec![(0usize, 0usize); n];
        let mut best = 1;
        for i in 1..n {
            let (m, d) = key[self.parent[i]];
            let moves = usize::from(self.joint_types[i] != JointType::Fixed);
            key[i] = (m + moves, d + 1);
            if key[i] >= key[best] {
                best = i;
            }
        }
        Some(FrameId(best))
    }

    /// The parent frame of a body (`None` for the base).
    pub fn parent(&self, f: FrameId) -> Option<FrameId> {
        (f.0 != 0).then(|| FrameId(self.parent[f.0]))
    }

    /// The frames from `f` up to (not including) the base, `f` first.
    pub fn path_to_base(&self, f: FrameId) -> impl Iterator<Item = FrameId> + '_ {
        let mut i = f.0;
        std::iter::from_fn(move || {
            if i == 0 {
                None
            } else {
                let out = FrameId(i);
                i = self.parent[i];
                Some(out)
            }
        })
    }

    /// The name of the joint that moves body `f` (`None` for the base).
    pub fn joint_name(&self, f: FrameId) -> Option<&str> {
        (f.0 != 0).then(|| self.joint_names[f.0].as_str())
    }

    /// The type of the joint of body `f` (`Fixed` for the base).
    pub fn joint_type(&self, f: FrameId) -> JointType {
        self.joint_types[f.0]
    }

    /// The joint's axis in its joint frame (`None` for fixed joints and the base).
    pub fn joint_axis(&self, f: FrameId) -> Option<Vector3<f64>> {
        match self.motion[f.0] {
            Motion::Fixed => None,
            Motion::Revolute(a) => Some(a.vector()),
            Motion::Prismatic(v) => Some(v),
        }
    }

    /// `JointToParentTransform` of body `f`'s joint.
    pub fn joint_to_parent(&self, f: FrameId) -> &Pose {
        &self.jtp[f.0]
    }

    /// `ChildToJointTransform` of body `f`'s joint.
    pub fn child_to_joint(&self, f: FrameId) -> &Pose {
        &self.ctj[f.0]
    }

    /// The configuration index of body `f`'s joint, if it is a moving joint.
    pub fn q_index(&self, f: FrameId) -> Option<usize> {
        match self.qsrc[f.0] {
            QSource::Index(k) => Some(k),
            _ => None,
        }
    }

    /// For a mimic joint: `(index, multiplier, offset)` of the joint it follows.
    pub fn mimic_of(&self, f: FrameId) -> Option<(usize, f64, f64)> {
        match self.qsrc[f.0] {
            QSource::Mimic {
                index,
                mult,
                offset,
            } => Some((index, mult, offset)),
            _ => None,
        }
    }

    /// The body moved by configuration entry `k`.
    pub fn q_frame(&self, k: usize) -> FrameId {
        FrameId(self.q_frame[k])
    }

    /// Joint names in configuration order.
    pub fn config_joint_names(&self) -> Vec<&str> {
        self.q_frame
            .iter()
            .map(|&f| self.joint_names[f].as_str())
            .collect()
    }

    /// The configuration index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.q_frame
            .iter()
            .position(|&f| self.joint_names[f] == name)
            .ok_or_else(|| {
                let moving = join_names(self.config_joint_names().into_iter());
                if self.joint_names.iter().any(|j| j == name) {
                    Error::NotAConfigJoint {
                        name: name.to_string(),
                        moving,
                    }
                } else {
                    Error::UnknownJoint {
                        name: name.to_string(),
                        known: moving,
                    }
                }
            })
    }

    /// Lower position limits, configuration order.
    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position limits, configuration order.
    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    /// Maximum joint speeds where known, configuration order.
    pub fn max_velocities(&self) -> &[Option<f64>] {
        &self.max_velocity
    }

    /// The joint type of configuration entry `k`.
    pub fn q_joint_type(&self, k: usize) -> JointType {
        self.joint_types[self.q_frame[k]]
    }

    /// `homeConfiguration`: every joint at its home position.
    pub fn home_configuration(&self) -> Vec<f64> {
        self.home.clone()
    }

    /// `randomConfiguration` with a seeded, reproducible generator (ChaCha8 seeded by `seed`).
    pub fn random_configuration_seeded(&self, seed: u64) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        self.random_configuration(&mut rng)
    }

    /// `randomConfiguration` from any generator. Finite limits: uniform in `[lower, upper]`.
    /// One infinite bound: `lower + |N(0,1)|` or `upper - |N(0,1)|`. Both infinite: `N(0,1)`.
    /// (The toolbox's rule.)
    pub fn random_configuration<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        let mut q = vec![0.0; self.nq()];
        self.random_configuration_into(rng, &mut q);
        q
    }

    /// [`random_configuration`](Self::random_configuration) into a given slice (no allocation).
    pub fn random_configuration_into<R: Rng + ?Sized>(&self, rng: &mut R, q: &mut [f64]) {
        use rand_distr::{Distribution, StandardNormal};
        for (k, v) in q.iter_mut().enumerate() {
            let (lo, hi) = (self.lower[k], self.upper[k]);
            *v = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => uniform_in(rng, lo, hi),
                (true, false) => {
                    let n: f64 = StandardNormal.sample(rng);
                    lo + n.abs()
                }
                (false, true) => {
                    let n: f64 = StandardNormal.sample(rng);
                    hi - n.abs()
                }
                (false, false) => StandardNormal.sample(rng),
            };
        }
    }

    /// Checks a configuration's length and that every value is finite.
    pub fn check_config(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.nq() {
            return Err(Error::ConfigLength {
                expected: self.nq(),
                got: q.len(),
            });
        }
        for (k, v) in q.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFiniteConfig {
                    joint: self.joint_names[self.q_frame[k]].clone(),
                    value: *v,
                });
            }
        }
        Ok(())
    }

    /// The joints whose values lie outside their limits.
    pub fn limit_violations(&self, q: &[f64]) -> Vec<LimitViolation> {
        q.iter()
            .enumerate()
            .filter(|(k, v)| **v < self.lower[*k] || **v > self.upper[*k])
            .map(|(k, v)| LimitViolation {
                joint: self.joint_names[self.q_frame[k]].clone(),
                index: k,
                value: *v,
                lower: self.lower[k],
                upper: self.upper[k],
            })
            .collect()
    }

    /// The configuration as `(joint name, value)` pairs (the toolbox's struct format).
    pub fn config_to_named(&self, q: &[f64]) -> Vec<(String, f64)> {
        self.config_joint_names()
            .into_iter()
            .map(String::from)
            .zip(q.iter().copied())
            .collect()
    }

    /// A configuration from `(joint name, value)` pairs; joints not named keep their home value.
    pub fn config_from_named(&self, pairs: &[(&str, f64)]) -> Result<Vec<f64>> {
        let mut q = self.home_configuration();
        for (name, v) in pairs {
            q[self.joint_index(name)?] = *v;
        }
        self.check_config(&q)?;
        Ok(q)
    }

    /// Forward kinematics of every frame at `q`, into `ws`. The returned [`Kinematics`] answers
    /// pose, transform and Jacobian queries for that configuration.
    pub fn forward_kinematics<'a>(
        &'a self,
        ws: &'a mut Workspace,
        q: &[f64],
    ) -> Result<Kinematics<'a>> {
        self.check_config(q)?;
        ws.check(self)?;
        self.fk_unchecked(ws, q);
        Ok(Kinematics::new(self, ws))
    }

    /// `getTransform(tree, q, source, target)`: the pose of `source` expressed in `target`
    /// (`inv(T_target) * T_source`), `target` defaulting to the base. Maps points given in
    /// `source` coordinates to `target` coordinates.
    pub fn get_transform(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        source: &str,
        target: Option<&str>,
    ) -> Result<Tform> {
        let s = self.frame(source)?;
        let t = match target {
            Some(t) => self.frame(t)?,
            None => FrameId::BASE,
        };
        let kin = self.forward_kinematics(ws, q)?;
        Ok(kin.transform(s, t).to_homogeneous())
    }

    /// `geometricJacobian(tree, q, body)`: the 6 x nq Jacobian of `body`, angular rows first,
    /// in the base frame, reference point at the body's origin. Allocates the result; for loops
    /// use [`Kinematics::jacobian`].
    pub fn geometric_jacobian(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        body: &str,
    ) -> Result<Matrix6xX<f64>> {
        let b = self.body_frame(body, "it has no Jacobian")?;
        let mut kin = self.forward_kinematics(ws, q)?;
        Ok(kin.jacobian(b, JacobianFrame::Base).clone())
    }
}
