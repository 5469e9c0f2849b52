//! Forward kinematics and Jacobians.

use super::{FrameId, JacAxis, Model, Op, Place, QSource, Step, Turn, Workspace};
use crate::spatial::trig::sin_cos_lanes;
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
fn rotate_columns<const I: usize>(r: &mut Matrix3<f64>, s: f64, c: f64) {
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

/// Writes `src * R_I(q)` into `dst` (`(s, c)` = sin and cos of `q`), reading each source column
/// once: the fused form of a copy followed by [`rotate_columns`].
#[inline(always)]
fn rotated_from<const I: usize>(dst: &mut Matrix3<f64>, src: &Matrix3<f64>, s: f64, c: f64) {
    let (u, v, w) = match I {
        0 => (1, 2, 0),
        1 => (2, 0, 1),
        _ => (0, 1, 2),
    };
    for row in 0..3 {
        let a = src[(row, u)];
        let b = src[(row, v)];
        dst[(row, u)] = c * a + s * b;
        dst[(row, v)] = c * b - s * a;
        dst[(row, w)] = src[(row, w)];
    }
}

/// `x = parent * Translation(d * e_M) * R_I(theta)`: the origin moved by `d` times column `M`
/// of the parent's rotation, that rotation turned about its axis `I` (`(s, c)` the sine and
/// cosine of the angle).
#[inline(always)]
fn shifted_rotated<const M: usize, const I: usize>(
    x: &mut Pose,
    parent: &Pose,
    d: f64,
    s: f64,
    c: f64,
) {
    let r = parent.rotation.matrix();
    x.translation.vector = parent.translation.vector + r.column(M) * d;
    rotated_from::<I>(x.rotation.matrix_mut_unchecked(), r, s, c);
}

/// `x = parent * Translation(d * e_M)`.
#[inline(always)]
fn shifted<const M: usize>(x: &mut Pose, parent: &Pose, d: f64) {
    x.translation.vector = parent.translation.vector + parent.rotation.matrix().column(M) * d;
    x.rotation = parent.rotation;
}

/// Writes the rotation of angle `(s, c)` about principal axis `I` into `dst`.
#[inline(always)]
fn rotation_about<const I: usize>(dst: &mut Matrix3<f64>, s: f64, c: f64) {
    let (u, v, w) = match I {
        0 => (1, 2, 0),
        1 => (2, 0, 1),
        _ => (0, 1, 2),
    };
    dst[(u, u)] = c;
    dst[(v, u)] = s;
    dst[(w, u)] = 0.0;
    dst[(u, v)] = -s;
    dst[(v, v)] = c;
    dst[(w, v)] = 0.0;
    dst[(u, w)] = 0.0;
    dst[(v, w)] = 0.0;
    dst[(w, w)] = 1.0;
}

/// `x = parent * jtp * R_I(theta)` for a revolute joint about principal axis `I`, `(s, c)` the
/// sine and cosine of its angle.
#[inline(always)]
fn place_rotated<const I: usize>(x: &mut Pose, parent: &Pose, st: &Step, s: f64, c: f64) {
    match st.place {
        Place::Origin => {
            x.translation = st.jtp.translation;
            rotation_about::<I>(x.rotation.matrix_mut_unchecked(), s, c);
        }
        Place::FromBase => {
            x.translation = st.jtp.translation;
            rotated_from::<I>(
                x.rotation.matrix_mut_unchecked(),
                st.jtp.rotation.matrix(),
                s,
                c,
            );
        }
        Place::ShiftX(d) => shifted_rotated::<0, I>(x, parent, d, s, c),
        Place::ShiftY(d) => shifted_rotated::<1, I>(x, parent, d, s, c),
        Place::ShiftZ(d) => shifted_rotated::<2, I>(x, parent, d, s, c),
        Place::Translation => {
            x.translation.vector =
                parent.translation.vector + parent.rotation * st.jtp.translation.vector;
            rotated_from::<I>(
                x.rotation.matrix_mut_unchecked(),
                parent.rotation.matrix(),
                s,
                c,
            );
        }
        Place::General => {
            *x = parent * st.jtp;
            rotate_columns::<I>(x.rotation.matrix_mut_unchecked(), s, c);
        }
    }
}

/// `x = parent * jtp`.
#[inline(always)]
fn place(x: &mut Pose, parent: &Pose, st: &Step) {
    match st.place {
        Place::Origin | Place::FromBase => *x = st.jtp,
        Place::ShiftX(d) => shifted::<0>(x, parent, d),
        Place::ShiftY(d) => shifted::<1>(x, parent, d),
        Place::ShiftZ(d) => shifted::<2>(x, parent, d),
        Place::Translation => {
            x.translation.vector =
                parent.translation.vector + parent.rotation * st.jtp.translation.vector;
            x.rotation = parent.rotation;
        }
        Place::General => *x = parent * st.jtp,
    }
}

/// One frame's forward-kinematics step, `x = parent * jtp * M(q) * ctj`, with the frame's
/// case (placement from the base, pure translation or general; motion about x, y, z, a
/// general axis, or prismatic; `ctj` identity or not) resolved when the model was compiled.
/// This is the one place where each joint type's motion is written: the model's FK of every
/// frame and the numeric IK's FK along one body's path ([`fk_steps`]) both run it. For a
/// revolute joint about a principal axis, `(s, c)` are the sine and cosine of its
/// [`principal_angle`](Step::principal_angle), computed beforehand; other steps ignore them.
#[inline(always)]
pub(crate) fn fk_step(x: &mut Pose, parent: &Pose, st: &Step, q: &[f64], (s, c): (f64, f64)) {
    match st.op {
        Op::Fixed => place(x, parent, st),
        Op::RevX(_) => place_rotated::<0>(x, parent, st, s, c),
        Op::RevY(_) => place_rotated::<1>(x, parent, st, s, c),
        Op::RevZ(_) => place_rotated::<2>(x, parent, st, s, c),
        Op::Rev(a) => {
            place(x, parent, st);
            let rot = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_unchecked(a),
                st.q.value(q),
            );
            x.rotation *= rot;
        }
        Op::Prismatic(a) => {
            place(x, parent, st);
            x.translation.vector += x.rotation * (a * st.q.value(q));
        }
    }
    if !st.ctj_identity {
        *x *= st.ctj;
    }
}

/// How many principal-axis joint angles [`fk_steps`] takes the sines and cosines of at once
/// (in vectors of two or four lanes, [`sin_cos_lanes`]); a chain with more takes them in
/// batches.
const BATCH: usize = 8;

/// Forward kinematics of a list of steps, parents before children: `poses[i]` from
/// `poses[steps[i].parent]` ([`fk_step`]) for `i >= 1`, `steps[i].parent < i`. `poses[0]`
/// (the base) is not written; `poses` must be at least as long as `steps`.
///
/// The sines and cosines of the principal-axis revolute joints depend on `q` alone, not on the
/// chain, so they are computed first, up to [`BATCH`] joints at a time and two (four with AVX2)
/// per vector operation; the chain of products then only waits on its own multiplications.
///
/// On x86_64 CPUs with AVX2 (detected at run time; `is_x86_feature_detected!` caches the
/// answer) the same code runs compiled for AVX2: four lanes of `sin_cos` per vector, and
/// three-operand instructions, which spare the register copies of SSE2's two-operand forms.
/// Rust never fuses a multiplication and an addition on its own (no FMA contraction), so both
/// builds round every operation alike and give bit-identical poses (a unit test checks it).
#[inline(always)]
// The one unsafe call of the crate: a `#[target_feature]` function called after the feature
// check (see SAFETY below).
#[allow(unsafe_code)]
pub(crate) fn fk_steps(steps: &[Step], poses: &mut [Pose], q: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: `fk_steps_avx2` is safe Rust whose only requirement is that the CPU run
        // AVX2 instructions, which `is_x86_feature_detected!` has just confirmed.
        return unsafe { fk_steps_avx2(steps, poses, q) };
    }
    fk_steps_lanes::<2, false>(steps, poses, q);
}

/// [`fk_steps_lanes`] compiled for AVX2, four lanes of `sin_cos` per vector, the last pose
/// held in registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fk_steps_avx2(steps: &[Step], poses: &mut [Pose], q: &[f64]) {
    fk_steps_lanes::<4, true>(steps, poses, q);
}

/// [`fk_steps`] with the sines and cosines taken `W` at a time (`W` divides [`BATCH`]) and,
/// with `HOLD`, the last pose held in registers for the next step (see below).
#[inline(always)]
fn fk_steps_lanes<const W: usize, const HOLD: bool>(steps: &[Step], poses: &mut [Pose], q: &[f64]) {
    let n = steps.len();
    let poses = &mut poses[..n];
    let mut i = 1;
    while i < n {
        // The angles of the next steps, up to BATCH of them; `end` is the first step left
        // for the next batch.
        let mut angles = [0.0; BATCH];
        let mut m = 0;
        let mut end = i;
        while end < n {
            if let Some(a) = steps[end].principal_angle(q) {
                if m == BATCH {
                    break;
                }
                angles[m] = a;
                m += 1;
            }
            end += 1;
        }
        let mut sin = [0.0; BATCH];
        let mut cos = [0.0; BATCH];
        for ((a, s), c) in angles
            .chunks_exact(W)
            .zip(sin.chunks_exact_mut(W))
            .zip(cos.chunks_exact_mut(W))
            .take(m.div_ceil(W))
        {
            let (vs, vc) = sin_cos_lanes::<W>(a.try_into().expect("W lanes"));
            s.copy_from_slice(&vs);
            c.copy_from_slice(&vc);
        }
        let mut next = 0;
        // With `HOLD`, the pose last computed is held in registers: along a chain a step's
        // parent is the frame just before it, read from here rather than stored to `poses`
        // and loaded back (that round trip through memory was on the chain's critical path:
        // 92 -> 74 ns per Mover6 FK in the AVX2 build, instructions unchanged). Two calls of
        // `fk_step` so that each gets its parent by reference without taking the address of
        // `prev`. The SSE2 build does not hold it: with two-operand instructions the pose
        // does not fit beside the step's temporaries, and the spills cost more than they save
        // (1085 -> 1275 instructions, 97 -> 100 ns).
        let mut prev = poses[i - 1];
        // An index loop: the iterator forms cost some 20 to 60 more instructions per call
        // (measured with callgrind on the Mover6).
        #[allow(clippy::needless_range_loop)]
        for j in i..end {
            let st = &steps[j];
            let sc = if !matches!(st.turn, Turn::None) {
                next += 1;
                (sin[next - 1], cos[next - 1])
            } else {
                (0.0, 1.0)
            };
            if !HOLD {
                // `parent < j`: split the slice to read the parent while writing the child in
                // place.
                let (done, rest) = poses.split_at_mut(j);
                fk_step(&mut rest[0], &done[st.parent], st, q, sc);
                continue;
            }
            // Every case of `fk_step` writes all of `x`.
            let mut x = Pose::identity();
            if st.parent + 1 == j {
                fk_step(&mut x, &prev, st, q, sc);
            } else {
                fk_step(&mut x, &poses[st.parent], st, q, sc);
            }
            poses[j] = x;
            prev = x;
        }
        i = end;
    }
}

/// The joint axis of a step's joint in the base frame (a unit vector; zero for a fixed joint)
/// and the origin of its joint frame, from the frame's pose `x` (computed by [`fk_step`]).
/// The joint's own motion leaves its axis in place, so the axis is `R_joint * a` with
/// `x_base_joint = x * inv(ctj)`.
#[inline(always)]
pub(crate) fn joint_axis_at(st: &Step, x: &Pose) -> (Vector3<f64>, Vector3<f64>) {
    // A principal axis is a column of the frame's rotation: no product needed.
    let (k, sign) = match (st.op, st.op.principal()) {
        (_, Some(principal)) => principal,
        (Op::Rev(a) | Op::Prismatic(a), None) => return general_axis_at(st, x, a),
        _ => return (Vector3::zeros(), x.translation.vector),
    };
    if st.ctj_identity {
        (x.rotation.matrix().column(k) * sign, x.translation.vector)
    } else {
        let mut a = Vector3::zeros();
        a[k] = sign;
        general_axis_at(st, x, a)
    }
}

/// [`joint_axis_at`] for the joint axis `a` in the joint frame.
#[inline(always)]
fn general_axis_at(st: &Step, x: &Pose, a: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    if st.ctj_identity {
        (x.rotation * a, x.translation.vector)
    } else {
        let xj = x * st.ctj.inverse();
        (xj.rotation * a, xj.translation.vector)
    }
}

/// A step's contribution to the geometric Jacobian of a body whose origin is at `pb` (base
/// frame), from the frame's pose `x`: `(k, scale, angular, linear)`, to be added `scale`
/// times to column `k` (a mimic joint adds `multiplier` times its own motion to the column
/// of the joint it follows). Revolute: `(w, w x (pb - o))`; prismatic: `(0, w)`, with the
/// world axis `w` and joint origin `o` of [`joint_axis_at`]. `None` for a joint without a
/// configuration entry (fixed, or the base).
#[inline(always)]
pub(crate) fn jacobian_column(
    st: &Step,
    x: &Pose,
    pb: &Vector3<f64>,
) -> Option<(usize, f64, Vector3<f64>, Vector3<f64>)> {
    // The common case first: a configuration entry's revolute joint about a principal axis
    // (`JacAxis`, resolved when the model was compiled), its axis a column of the frame's
    // rotation.
    match st.jac {
        JacAxis::None => return None,
        JacAxis::Principal { q, k, sign } => {
            let c = x.rotation.matrix().column(k);
            let w = Vector3::new(c[0] * sign, c[1] * sign, c[2] * sign);
            return Some((q, 1.0, w, w.cross(&(pb - x.translation.vector))));
        }
        JacAxis::General => {}
    }
    let (k, scale) = match st.q {
        QSource::None => return None,
        QSource::Index(k) => (k, 1.0),
        QSource::Mimic { index, mult, .. } => (index, mult),
    };
    let (w, origin) = joint_axis_at(st, x);
    Some(match st.op {
        Op::Prismatic(_) => (k, scale, Vector3::zeros(), w),
        _ => (k, scale, w, w.cross(&(pb - origin))),
    })
}

impl Model {
    /// Forward kinematics of every frame into `ws`; `q` must already be checked.
    ///
    /// One pass, parents before children: `x_base_i = x_base_parent * jtp_i * M_i(q) * ctj_i`
    /// ([`fk_steps`]).
    pub(crate) fn fk_unchecked(&self, ws: &mut Workspace, q: &[f64]) {
        fk_steps(&self.steps, &mut ws.poses, q);
    }

    /// The joint axis of frame `f` in the base frame and the joint frame's origin, from the
    /// poses in `ws` (already computed); see [`joint_axis_at`].
    pub(crate) fn joint_axis_world_unchecked(
        &self,
        ws: &Workspace,
        f: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        joint_axis_at(&self.steps[f], &ws.poses[f])
    }

    /// Fills `ws.jac` with the Jacobian of `body` (poses already computed): the
    /// [`jacobian_column`]s of the frames from `body` to the base, the common principal-axis
    /// case written out here. Without mimic joints each column has one contribution and is
    /// written once (stores only: reading back the zeros just written stalls on store
    /// forwarding); with them the contributions are summed. The buffer is zeroed first unless
    /// the body's path writes every column ([`Model::path_has_every_q`]).
    ///
    /// Like [`fk_steps`], compiled for AVX2 when the CPU has it (the same rounding, the same
    /// values).
    #[allow(unsafe_code)]
    pub(crate) fn jacobian_unchecked(&self, ws: &mut Workspace, body: usize, frame: JacobianFrame) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `jacobian_avx2` is safe Rust whose only requirement is that the CPU run
            // AVX2 instructions, which `is_x86_feature_detected!` has just confirmed.
            return unsafe { self.jacobian_avx2(ws, body, frame) };
        }
        self.jacobian_impl(ws, body, frame);
    }

    /// [`jacobian_impl`](Self::jacobian_impl) compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn jacobian_avx2(&self, ws: &mut Workspace, body: usize, frame: JacobianFrame) {
        self.jacobian_impl(ws, body, frame);
    }

    /// The body of [`jacobian_unchecked`](Self::jacobian_unchecked).
    #[inline(always)]
    fn jacobian_impl(&self, ws: &mut Workspace, body: usize, frame: JacobianFrame) {
        // Column-major 6 x nq: column `k` is `jac[6k..6k + 6]`.
        let jac = ws.jac.as_mut_slice();
        if !self.path_has_every_q[body] {
            jac.fill(0.0);
        }
        let poses = &ws.poses;
        let pb = poses[body].translation.vector;
        let mut write = |k: usize, scale: f64, ang: Vector3<f64>, lin: Vector3<f64>| {
            if let Some(col) = jac.get_mut(6 * k..6 * k + 6) {
                if self.has_mimic {
                    for r in 0..3 {
                        col[r] += scale * ang[r];
                        col[r + 3] += scale * lin[r];
                    }
                } else {
                    col[..3].copy_from_slice(ang.as_slice());
                    col[3..].copy_from_slice(lin.as_slice());
                }
            }
        };
        let mut i = body;
        while i != 0 {
            let st = &self.steps[i];
            let x = &poses[i];
            match st.jac {
                JacAxis::None => {}
                // As in `jacobian_column`, inlined by hand for the common case.
                JacAxis::Principal { q, k, sign } => {
                    let c = x.rotation.matrix().column(k);
                    let w = Vector3::new(c[0] * sign, c[1] * sign, c[2] * sign);
                    write(q, 1.0, w, w.cross(&(pb - x.translation.vector)));
                }
                JacAxis::General => {
                    if let Some((k, scale, ang, lin)) = jacobian_column(st, x, &pb) {
                        write(k, scale, ang, lin);
                    }
                }
            }
            i = st.parent;
        }
        if frame == JacobianFrame::Body {
            let rt = ws.poses[body].rotation.matrix().transpose();
            for mut col in ws.jac.column_iter_mut() {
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

    /// The joint axis of frame `f`'s joint in the base frame (a unit vector; zero for a fixed
    /// joint) and the origin of its joint frame, `x_base_f * inv(ChildToJoint)`. The joint's own
    /// motion leaves its axis in place, so this is also the axis before the motion.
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

// The test compares the x86_64 builds; elsewhere there is one build.
#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::spatial::pose_from_xyz_rpy;
    use crate::tree::{Joint, Mimic, RigidBody, RigidBodyTree};
    use rand::{Rng, SeedableRng};

    /// Every kind of step: each placement case, principal axes of both signs (one with a
    /// placement rotated about it), a general axis, a prismatic joint, a mimic joint, a
    /// non-identity ChildToJoint, a fixed joint and a side branch.
    fn mixed_tree() -> Model {
        let mut t = RigidBodyTree::new("base").unwrap();
        let mut add = |name: &str, parent: &str, mut j: Joint, jtp: Pose, ctj: Pose| {
            j.set_transforms(jtp, ctj);
            let mut b = RigidBody::new(name).unwrap();
            b.set_joint(j);
            t.add_body(b, parent).unwrap();
        };
        let id = Pose::identity();
        let p = pose_from_xyz_rpy;
        add(
            "a",
            "base",
            Joint::revolute("ja", [0.0, 0.0, 1.0]).unwrap(),
            p([0.0, 0.0, 0.2], [0.0; 3]),
            id,
        );
        add(
            "side",
            "a",
            Joint::revolute("js", [-1.0, 0.0, 0.0]).unwrap(),
            p([0.1, 0.2, 0.0], [0.0; 3]),
            id,
        );
        add(
            "b",
            "a",
            Joint::revolute("jb", [0.0, 0.6, 0.8]).unwrap(),
            p([0.0, 0.1, 0.3], [0.3, -0.2, 0.1]),
            p([0.05, 0.0, 0.0], [0.0, 0.4, 0.0]),
        );
        add(
            "c",
            "b",
            Joint::prismatic("jc", [1.0, 0.0, 0.0]).unwrap(),
            p([0.2, 0.0, 0.0], [0.0; 3]),
            id,
        );
        let mut m = Joint::revolute("jm", [0.0, -1.0, 0.0]).unwrap();
        m.set_mimic(Some(Mimic {
            joint: "ja".into(),
            multiplier: -0.5,
            offset: 0.1,
        }))
        .unwrap();
        add("d", "c", m, p([0.0, 0.0, 0.1], [0.0, 0.7, 0.0]), id);
        add(
            "e",
            "d",
            Joint::revolute("je", [0.0, 0.0, -1.0]).unwrap(),
            p([0.0, 0.0, 0.15], [0.0, 1.2, 0.0]),
            id,
        );
        add(
            "f",
            "e",
            Joint::revolute("jf", [0.0, 1.0, 0.0]).unwrap(),
            p([0.0; 3], [0.0, 0.0, 0.0]),
            p([0.0, 0.01, 0.0], [0.1, 0.0, 0.0]),
        );
        add(
            "tool",
            "f",
            Joint::fixed("jt").unwrap(),
            p([0.0, 0.03, 0.1], [0.2, 0.0, 0.5]),
            id,
        );
        t.compile().unwrap()
    }

    fn bits(p: &Pose) -> Vec<u64> {
        let r = p.rotation.matrix().iter();
        r.chain(p.translation.vector.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    /// The AVX2 build of FK and of the Jacobian gives the SSE2 build's values bit for bit,
    /// joint angles far outside a turn (the standard library's `sin_cos`) included.
    #[test]
    #[allow(unsafe_code)]
    fn the_avx2_build_gives_the_same_bits() {
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
            for model in [
                crate::robots::mover6().unwrap().compile().unwrap(),
                mixed_tree(),
            ] {
                let (mut a, mut b) = (model.workspace(), model.workspace());
                for draw in 0..500 {
                    let scale = [1.0, 10.0, 3e5][draw % 3];
                    let q: Vec<f64> = (0..model.nq())
                        .map(|_| scale * rng.random_range(-3.2..3.2))
                        .collect();
                    fk_steps_lanes::<2, false>(&model.steps, &mut a.poses, &q);
                    // SAFETY: AVX2 is present (checked above).
                    unsafe { fk_steps_avx2(&model.steps, &mut b.poses, &q) };
                    for (pa, pb) in a.poses.iter().zip(&b.poses) {
                        assert_eq!(bits(pa), bits(pb), "q = {q:?}");
                    }
                    let body = 1 + draw % model.num_bodies();
                    let frame = [JacobianFrame::Base, JacobianFrame::Body][draw % 2];
                    model.jacobian_impl(&mut a, body, frame);
                    // SAFETY: as above.
                    unsafe { model.jacobian_avx2(&mut b, body, frame) };
                    let ja: Vec<u64> = a.jac.iter().map(|v| v.to_bits()).collect();
                    let jb: Vec<u64> = b.jac.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(ja, jb, "q = {q:?}, body {body}");
                }
            }
        }
    }
}
