//! Forward kinematics of one body's path only, with the joint axes the gradient needs.
//!
//! The same recursion as [`Model::forward_kinematics`] (`x_i = x_parent * JointToParent *
//! J(q_i) * ChildToJoint`), restricted to the frames from the base to the end effector, with
//! the identity parts of the fixed transforms skipped (most URDF joints have no rotation in
//! their origin) and nothing written for frames off the path. The unit tests check it against
//! the model's own FK and Jacobian.

use crate::model::{Axis, Model, Motion, QSource};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};

#[derive(Debug, Clone, Copy)]
enum StepMotion {
    Fixed,
    RevolutePrincipal(usize, f64),
    RevoluteGeneral(Vector3<f64>),
    Prismatic(Vector3<f64>),
}

#[derive(Debug, Clone, Copy)]
struct Step {
    /// `JointToParent` translation and rotation (`None` when the rotation is the identity).
    t: Vector3<f64>,
    r: Option<Matrix3<f64>>,
    motion: StepMotion,
    q: QSource,
    /// `ChildToJoint` when it is not the identity.
    ctj: Option<Pose>,
}

/// The path of one body, base first, and the result of the last FK along it.
#[derive(Debug, Clone)]
pub(crate) struct PathFk {
    steps: Vec<Step>,
    /// World axis and joint-frame origin of each step (meaningful for moving steps).
    axis: Vec<Vector3<f64>>,
    origin: Vec<Vector3<f64>>,
    /// End-effector rotation and position of the last [`run`](Self::run).
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
}

/// Rotation of `q` about principal axis `k`, applied on the right of `r` (the model's FK kernel).
#[inline(always)]
fn rotate_columns(r: &mut Matrix3<f64>, k: usize, q: f64) {
    let (s, c) = crate::spatial::trig::sin_cos(q);
    match k {
        0 => crate::model::rotate_columns::<0>(r, s, c),
        1 => crate::model::rotate_columns::<1>(r, s, c),
        _ => crate::model::rotate_columns::<2>(r, s, c),
    }
}

impl PathFk {
    /// Buffers for any path of `model` (no allocation later).
    pub fn new(model: &Model) -> Self {
        let n = model.num_frames();
        PathFk {
            steps: Vec::with_capacity(n),
            axis: vec![Vector3::zeros(); n],
            origin: vec![Vector3::zeros(); n],
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    /// Sets the path to `body` (allocation-free: the capacity covers every frame).
    pub fn build(&mut self, model: &Model, body: usize) {
        self.steps.clear();
        let mut i = body;
        while i != 0 {
            let jtp = &model.jtp[i];
            let rm = *jtp.rotation.matrix();
            let motion = match model.motion[i] {
                Motion::Fixed => StepMotion::Fixed,
                Motion::Revolute(Axis::Principal(k, s)) => StepMotion::RevolutePrincipal(k, s),
                Motion::Revolute(Axis::General(a)) => StepMotion::RevoluteGeneral(a),
                Motion::Prismatic(a) => StepMotion::Prismatic(a),
            };
            self.steps.push(Step {
                t: jtp.translation.vector,
                r: (rm != Matrix3::identity()).then_some(rm),
                motion,
                q: model.qsrc[i],
                ctj: (!model.ctj_identity[i]).then_some(model.ctj[i]),
            });
            i = model.parent[i];
        }
        self.steps.reverse();
    }

    /// FK along the path at `q`: fills `r`, `p` and the axes and origins.
    #[inline]
    pub fn run(&mut self, q: &[f64]) {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        for (s, step) in self.steps.iter().enumerate() {
            p += r * step.t;
            if let Some(jr) = &step.r {
                r *= jr;
            }
            let v = step.q.value(q);
            match step.motion {
                StepMotion::Fixed => {}
                StepMotion::RevolutePrincipal(k, sign) => {
                    self.origin[s] = p;
                    self.axis[s] = r.column(k) * sign;
                    rotate_columns(&mut r, k, sign * v);
                }
                StepMotion::RevoluteGeneral(a) => {
                    self.origin[s] = p;
                    self.axis[s] = r * a;
                    r *= nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(a), v)
                        .matrix();
                }
                StepMotion::Prismatic(a) => {
                    let aw = r * a;
                    self.axis[s] = aw;
                    p += aw * v;
                    self.origin[s] = p;
                }
            }
            if let Some(c) = &step.ctj {
                p += r * c.translation.vector;
                r *= c.rotation.matrix();
            }
        }
        self.r = r;
        self.p = p;
    }

    /// Calls `f(k, scale, angular, linear)` for each moving joint of the path: the geometric
    /// Jacobian column contribution of configuration entry `k` (a mimic joint adds `scale`
    /// times its own motion to the entry it follows).
    #[inline]
    pub fn for_each_column(&self, mut f: impl FnMut(usize, f64, Vector3<f64>, Vector3<f64>)) {
        for (s, step) in self.steps.iter().enumerate() {
            let (k, scale) = match step.q {
                QSource::None => continue,
                QSource::Index(k) => (k, 1.0),
                QSource::Mimic { index, mult, .. } => (index, mult),
            };
            let w = self.axis[s];
            match step.motion {
                StepMotion::Fixed => {}
                StepMotion::Prismatic(_) => f(k, scale, Vector3::zeros(), w),
                _ => f(k, scale, w, w.cross(&(self.p - self.origin[s]))),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::pose_from_xyz_rpy;
    use crate::tree::{Joint, Mimic, RigidBody, RigidBodyTree};
    use crate::{FrameId, JacobianFrame};
    use rand::SeedableRng;

    /// Every kind of step: rotated and plain origins, a non-identity ChildToJoint, principal
    /// and general axes, a prismatic joint, a mimic joint, a fixed joint and a side branch.
    fn mixed_tree() -> crate::Model {
        let mut t = RigidBodyTree::new("base").unwrap();
        let mut add = |name: &str, parent: &str, mut j: Joint, jtp: Pose, ctj: Pose| {
            j.set_transforms(jtp, ctj);
            let mut b = RigidBody::new(name).unwrap();
            b.set_joint(j);
            t.add_body(b, parent).unwrap();
        };
        let id = Pose::identity();
        add(
            "a",
            "base",
            Joint::revolute("ja", [0.0, 0.0, 1.0]).unwrap(),
            pose_from_xyz_rpy([0.0, 0.0, 0.2], [0.0; 3]),
            id,
        );
        add(
            "side",
            "a",
            Joint::revolute("jside", [1.0, 0.0, 0.0]).unwrap(),
            pose_from_xyz_rpy([0.1, 0.0, 0.0], [0.0; 3]),
            id,
        );
        add(
            "b",
            "a",
            Joint::revolute("jb", [0.0, 0.6, 0.8]).unwrap(),
            pose_from_xyz_rpy([0.0, 0.1, 0.3], [0.3, -0.2, 0.1]),
            pose_from_xyz_rpy([0.05, 0.0, 0.0], [0.0, 0.4, 0.0]),
        );
        add(
            "c",
            "b",
            Joint::prismatic("jc", [1.0, 0.0, 0.0]).unwrap(),
            pose_from_xyz_rpy([0.2, 0.0, 0.0], [0.0; 3]),
            id,
        );
        let mut m = Joint::revolute("jm", [0.0, -1.0, 0.0]).unwrap();
        m.set_mimic(Some(Mimic {
            joint: "ja".into(),
            multiplier: -0.5,
            offset: 0.1,
        }))
        .unwrap();
        add(
            "d",
            "c",
            m,
            pose_from_xyz_rpy([0.0, 0.0, 0.1], [0.0; 3]),
            id,
        );
        add(
            "e",
            "d",
            Joint::revolute("je", [0.0, 0.0, -1.0]).unwrap(),
            pose_from_xyz_rpy([0.0, 0.0, 0.15], [0.0, 1.2, 0.0]),
            id,
        );
        add(
            "tool",
            "e",
            Joint::fixed("jt").unwrap(),
            pose_from_xyz_rpy([0.0, 0.03, 0.1], [0.2, 0.0, 0.5]),
            id,
        );
        t.compile().unwrap()
    }

    #[test]
    fn path_fk_and_columns_match_the_models_fk_and_jacobian() {
        for model in [
            mixed_tree(),
            crate::robots::mover6().unwrap().compile().unwrap(),
        ] {
            let body = model.last_body().unwrap();
            let mut path = PathFk::new(&model);
            path.build(&model, body.0);
            let mut ws = model.workspace();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
            for _ in 0..50 {
                let q = model.random_configuration(&mut rng);
                path.run(&q);
                let mut kin = model.forward_kinematics(&mut ws, &q).unwrap();
                let pose = *kin.pose(FrameId(body.0));
                assert!((pose.rotation.matrix() - path.r).abs().max() < 1e-12);
                assert!((pose.translation.vector - path.p).abs().max() < 1e-12);
                let j = kin.jacobian(body, JacobianFrame::Base).clone();
                let mut mine = nalgebra::Matrix6xX::<f64>::zeros(model.nq());
                path.for_each_column(|k, s, a, l| {
                    for r in 0..3 {
                        mine[(r, k)] += s * a[r];
                        mine[(r + 3, k)] += s * l[r];
                    }
                });
                assert!((j - mine).abs().max() < 1e-12);
            }
        }
    }
}
