//! Forward kinematics and Jacobians.

use super::{Axis, FrameId, Model, Motion, QSource, Workspace};
use crate::spatial::trig::sin_cos;
use crate::spatial::Pose;
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// The frame a Jacobian is expressed in. Either way, the linear rows are the velocity of the
/// body's origin; only the coordinates differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianFrame {
    /// Base-frame coordinates (the toolbox's `geometricJacobian`).
    #[default]
    Base,
    /// Body-frame coordinates: `blockdiag(R^T, R^T) * J_base`, `R` the body's orientation.
    Body,
}

/// Right-multiplies `r` by the rotation of angle `(s, c)` about principal axis `I`, in place:
/// `R * Rx(q)` mixes columns y and z, `R * Ry(q)` columns z and x, `R * Rz(q)` columns x and y.
#[inline(always)]
pub(crate) fn rotate_columns<const I: usize>(r: &mut Matrix3<f64>, s: f64, c: f64) {
    let (u, v) = match I {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    for row in 0..3 {
        let a = r[(row, u)];
        let b = r[(row, v)];
        r[(row, u)] = c * a + s * b;
        r[(row, v)] = c * b - s * a;
    }
}

impl Model {
    /// Forward kinematics of every frame into `ws`; `q` must already be checked.
    pub(crate) fn fk_unchecked(&self, ws: &mut Workspace, q: &[f64]) {
        let poses = &mut ws.poses[..self.steps.len()];
        let joints = &mut ws.joint_w[..self.steps.len()];
        poses[0] = Pose::identity();
        for (i, st) in self.steps.iter().enumerate().skip(1) {
            // `parent < i`: split the slice to read the parent while writing the child in place.
            let (done, rest) = poses.split_at_mut(i);
            let x = &mut rest[0];
            let parent = &done[st.parent];
            // Most joint placements are pure translations: skip the rotation product then.
            if st.parent == 0 {
                *x = st.jtp;
            } else if st.pure_translation {
                x.translation.vector =
                    parent.translation.vector + parent.rotation * st.jtp.translation.vector;
                x.rotation = parent.rotation;
            } else {
                *x = parent * st.jtp;
            }
            let qi = match st.q {
                QSource::None => 0.0,
                QSource::Index(k) => q[k],
                QSource::Mimic {
                    index,
                    mult,
                    offset,
                } => mult * q[index] + offset,
            };
            match st.motion {
                Motion::Fixed => {}
                Motion::Revolute(Axis::Principal(k, sign)) => {
                    joints[i] = [x.rotation.matrix().column(k) * sign, x.translation.vector];
                    let (s, c) = sin_cos(sign * qi);
                    let r = x.rotation.matrix_mut_unchecked();
                    match k {
                        0 => rotate_columns::<0>(r, s, c),
                        1 => rotate_columns::<1>(r, s, c),
                        _ => rotate_columns::<2>(r, s, c),
                    }
                }
                Motion::Revolute(Axis::General(a)) => {
                    joints[i] = [x.rotation * a, x.translation.vector];
                    let rot =
                        nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(a), qi);
                    x.rotation *= rot;
                }
                Motion::Prismatic(a) => {
                    let aw = x.rotation * a;
                    x.translation.vector += aw * qi;
                    joints[i] = [aw, x.translation.vector];
                }
            }
            if !st.ctj_identity {
                *x *= self.ctj[i];
            }
        }
    }

    /// The joint axis of frame `f` in the base frame and the joint frame's origin, from the
    /// poses in `ws` (already computed).
    pub(crate) fn joint_axis_world_unchecked(
        &self,
        ws: &Workspace,
        f: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        (ws.joint_w[f][0], ws.joint_w[f][1])
    }

    /// Fills `ws.jac` with the Jacobian of `body` (poses already computed).
    pub(crate) fn jacobian_unchecked(&self, ws: &mut Workspace, body: usize, frame: JacobianFrame) {
        let Workspace {
            poses,
            joint_w,
            jac,
            ..
        } = ws;
        jac.fill(0.0);
        let pb = poses[body].translation.vector;
        let mut i = body;
        while i != 0 {
            let (k, scale) = match self.qsrc[i] {
                QSource::None => {
                    i = self.parent[i];
                    continue;
                }
                QSource::Index(k) => (k, 1.0),
                QSource::Mimic { index, mult, .. } => (index, mult),
            };
            let [w, origin] = joint_w[i];
            let (ang, lin) = match self.motion[i] {
                Motion::Revolute(_) => (w, w.cross(&(pb - origin))),
                Motion::Prismatic(_) => (Vector3::zeros(), w),
                Motion::Fixed => unreachable!("fixed joints have no configuration entry"),
            };
            let mut col = jac.column_mut(k);
            for r in 0..3 {
                col[r] += scale * ang[r];
                col[r + 3] += scale * lin[r];
            }
            i = self.parent[i];
        }
        if frame == JacobianFrame::Body {
            let rt = poses[body].rotation.matrix().transpose();
            for mut col in jac.column_iter_mut() {
                let a = rt * Vector3::new(col[0], col[1], col[2]);
                let l = rt * Vector3::new(col[3], col[4], col[5]);
                for r in 0..3 {
                    col[r] = a[r];
                    col[r + 3] = l[r];
                }
            }
        }
    }
}

/// The result of [`Model::forward_kinematics`]: every frame's pose at one configuration.
/// Borrowing the workspace makes "FK before Jacobian" a type rule, not a convention.
#[derive(Debug)]
pub struct Kinematics<'a> {
    model: &'a Model,
    ws: &'a mut Workspace,
}

impl<'a> Kinematics<'a> {
    pub(crate) fn new(model: &'a Model, ws: &'a mut Workspace) -> Self {
        Kinematics { model, ws }
    }

    /// The pose of frame `f` in the base frame (`x_base_f`).
    pub fn pose(&self, f: FrameId) -> &Pose {
        &self.ws.poses[f.0]
    }

    /// The poses of all frames, base first.
    pub fn poses(&self) -> &[Pose] {
        &self.ws.poses
    }

    /// The pose of `source` expressed in `target`: `inv(x_base_target) * x_base_source`.
    pub fn transform(&self, source: FrameId, target: FrameId) -> Pose {
        if target.0 == 0 {
            self.ws.poses[source.0]
        } else {
            self.ws.poses[target.0].inv_mul(&self.ws.poses[source.0])
        }
    }

    /// The joint axis of frame `f`'s joint in the base frame and the joint frame's origin
    /// (meaningful for moving joints only).
    pub fn joint_axis_world(&self, f: FrameId) -> (Vector3<f64>, Vector3<f64>) {
        self.model.joint_axis_world_unchecked(self.ws, f.0)
    }

    /// The geometric Jacobian (6 x nq, angular rows first) of body `body`'s origin. Columns of
    /// joints off the body's path are zero; a mimic joint adds `multiplier` times its own column
    /// to the column of the joint it follows. For the base it is all zeros.
    ///
    /// Satisfies `[omega; v] = J * dq`, with `omega` the body's angular velocity and `v` the
    /// velocity of its origin.
    pub fn jacobian(&mut self, body: FrameId, frame: JacobianFrame) -> &Matrix6xX<f64> {
        self.model.jacobian_unchecked(self.ws, body.0, frame);
        &self.ws.jac
    }
}
