//! Compiling a tree into flat arrays.

use super::Model;
use crate::error::{join_names, Error, Result};
use crate::spatial::Pose;
use crate::tree::{JointType, RigidBodyTree};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A revolute joint's axis: principal axes get a fast path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Axis {
    /// `sign * e_i`, i = 0, 1, 2.
    Principal(usize, f64),
    /// Any other unit axis.
    General(Vector3<f64>),
}

impl Axis {
    fn from_unit(v: Vector3<f64>) -> Axis {
        for i in 0..3 {
            let others = (0..3).filter(|&j| j != i).all(|j| v[j] == 0.0);
            if others && v[i].abs() == 1.0 {
                return Axis::Principal(i, v[i]);
            }
        }
        Axis::General(v)
    }

    pub(crate) fn vector(self) -> Vector3<f64> {
        match self {
            Axis::Principal(i, s) => {
                let mut v = Vector3::zeros();
                v[i] = s;
                v
            }
            Axis::General(v) => v,
        }
    }
}

/// How a body moves relative to its joint frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Motion {
    Fixed,
    Revolute(Axis),
    Prismatic(Vector3<f64>),
}

/// Where a frame's joint frame sits: `x_base_joint = x_base_parent * jtp`, specialised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Place {
    /// The parent is the base and `jtp` a pure translation: `x_base_joint = jtp`, its rotation
    /// the identity.
    Origin,
    /// The parent is the base: `x_base_joint = jtp`.
    FromBase,
    /// `jtp` is a pure translation `d * e_x` along the x axis (or zero): the parent's rotation
    /// carries over and the origin moves by `d` times its first column. One variant per axis
    /// (see [`Place::shift`]), so that one jump per step picks both the case and the column.
    ShiftX(f64),
    /// `jtp` is `d * e_y`, as [`ShiftX`](Self::ShiftX).
    ShiftY(f64),
    /// `jtp` is `d * e_z`, as [`ShiftX`](Self::ShiftX).
    ShiftZ(f64),
    /// `jtp` is a pure translation: the parent's rotation carries over.
    Translation,
    /// Any other placement: the full product.
    General,
}

/// A frame's joint motion, flattened for the forward-kinematics loop (one `match`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Op {
    Fixed,
    /// Revolute about `sign * e_x`.
    RevX(f64),
    /// Revolute about `sign * e_y`.
    RevY(f64),
    /// Revolute about `sign * e_z`.
    RevZ(f64),
    /// Revolute about a general unit axis.
    Rev(Vector3<f64>),
    /// Prismatic along a unit axis.
    Prismatic(Vector3<f64>),
}

/// Where the angle of a step's revolute joint about a principal axis `sign * e_k` comes from,
/// resolved from its `Op` and `QSource` when the model is compiled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Turn {
    /// Not a revolute joint about a principal axis.
    None,
    /// Configuration entry `k`: the angle is `sign * q[k] + offset`.
    Entry { k: usize, sign: f64 },
    /// A mimic joint: `sign * value + offset`, `value` from its `QSource`.
    Mimic { sign: f64 },
}

impl Turn {
    fn new(op: Op, q: QSource) -> Turn {
        match (op.principal(), q) {
            (None, _) => Turn::None,
            (Some((_, sign)), QSource::Index(k)) => Turn::Entry { k, sign },
            (Some((_, sign)), _) => Turn::Mimic { sign },
        }
    }
}

impl Place {
    /// The placement by a pure translation `d * e_axis`.
    pub(crate) fn shift(axis: usize, d: f64) -> Place {
        match axis {
            0 => Place::ShiftX(d),
            1 => Place::ShiftY(d),
            _ => Place::ShiftZ(d),
        }
    }
}

impl Step {
    /// The angle of a revolute joint about a principal axis at configuration `q`,
    /// `sign * value + offset`; `None` for any other step.
    #[inline(always)]
    pub(crate) fn principal_angle(&self, q: &[f64]) -> Option<f64> {
        match self.turn {
            Turn::None => None,
            Turn::Entry { k, sign } => Some(sign * q[k] + self.offset),
            Turn::Mimic { sign } => Some(sign * self.q.value(q) + self.offset),
        }
    }
}

/// The angle `a` if `r` is exactly a rotation about principal axis `e_k`: row and column `k`
/// those of the identity, the other two rows and columns `[[c, -s], [s, c]]` (with equal
/// entries, not merely close ones); then `a = atan2(s, c)`.
fn angle_about(r: &Matrix3<f64>, k: usize) -> Option<f64> {
    let (u, v) = match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    for j in 0..3 {
        let e = if j == k { 1.0 } else { 0.0 };
        if r[(k, j)] != e || r[(j, k)] != e {
            return None;
        }
    }
    let (c, s) = (r[(u, u)], r[(v, u)]);
    (r[(v, v)] == c && r[(u, v)] == -s && c.is_finite() && s.is_finite()).then(|| s.atan2(c))
}

impl Op {
    /// `(k, sign)` for a revolute joint about `sign * e_k`, a principal axis.
    #[inline(always)]
    pub(crate) fn principal(self) -> Option<(usize, f64)> {
        match self {
            Op::RevX(sign) => Some((0, sign)),
            Op::RevY(sign) => Some((1, sign)),
            Op::RevZ(sign) => Some((2, sign)),
            _ => None,
        }
    }

    fn new(m: Motion) -> Op {
        match m {
            Motion::Fixed => Op::Fixed,
            Motion::Revolute(Axis::Principal(0, s)) => Op::RevX(s),
            Motion::Revolute(Axis::Principal(1, s)) => Op::RevY(s),
            Motion::Revolute(Axis::Principal(_, s)) => Op::RevZ(s),
            Motion::Revolute(Axis::General(a)) => Op::Rev(a),
            Motion::Prismatic(a) => Op::Prismatic(a),
        }
    }
}

/// Everything forward kinematics needs of one frame, packed together: what
/// [`fk_step`](super::kinematics::fk_step) runs, for the model's FK of every frame and for the
/// numeric IK's FK along one body's path (a copy of the path's steps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    pub(crate) parent: usize,
    pub(crate) place: Place,
    /// `JointToParent`, except for a revolute joint about a principal axis `e_k` whose
    /// `JointToParent` rotation is itself a rotation about `e_k` by an angle `a`: then
    /// `R_jtp * R_k(theta) = R_k(a + theta)`, so the rotation is dropped here (the identity)
    /// and `a` kept as [`offset`](Self::offset).
    pub(crate) jtp: Pose,
    pub(crate) op: Op,
    /// Added to a principal-axis revolute joint's angle (see [`jtp`](Self::jtp)); 0 otherwise.
    pub(crate) offset: f64,
    /// Where a principal-axis revolute joint's angle comes from (`op` and `q` read once).
    pub(crate) turn: Turn,
    pub(crate) q: QSource,
    /// `ChildToJoint`, applied last unless `ctj_identity`.
    pub(crate) ctj: Pose,
    pub(crate) ctj_identity: bool,
    /// How the frame's Jacobian column is read, resolved once.
    pub(crate) jac: JacAxis,
}

/// How a frame's joint contributes its Jacobian column: the common case, a configuration
/// entry's revolute joint about a principal axis with `ChildToJoint` the identity, reads the
/// axis straight off the frame's rotation; anything else (prismatic, general axis, mimic,
/// `ChildToJoint`) takes the general [`jacobian_column`](super::kinematics::jacobian_column).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum JacAxis {
    /// No configuration entry (fixed joint or the base).
    None,
    /// Column `q` of the Jacobian is `(w, w x (p_body - o))` with `w = sign * R[:, k]` and
    /// `o` the frame's origin.
    Principal { q: usize, k: usize, sign: f64 },
    /// The general case.
    General,
}

/// Where a joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum QSource {
    /// Fixed joint (or the base).
    None,
    /// Configuration entry `k`.
    Index(usize),
    /// `mult * q[index] + offset`.
    Mimic {
        index: usize,
        mult: f64,
        offset: f64,
    },
}

impl QSource {
    /// The joint's value at configuration `q` (0 for a fixed joint).
    #[inline(always)]
    pub(crate) fn value(self, q: &[f64]) -> f64 {
        match self {
            QSource::None => 0.0,
            QSource::Index(k) => q[k],
            QSource::Mimic {
                index,
                mult,
                offset,
            } => mult * q[index] + offset,
        }
    }
}

pub(super) fn compile(tree: &RigidBodyTree) -> Result<Model> {
    let n = tree.num_bodies() + 1;
    let mut m = Model {
        id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        desc: tree.clone(),
        names: Vec::with_capacity(n),
        parent: Vec::with_capacity(n),
        joint_names: Vec::with_capacity(n),
        joint_types: Vec::with_capacity(n),
        jtp: Vec::with_capacity(n),
        ctj: Vec::with_capacity(n),
        ctj_identity: Vec::with_capacity(n),
        steps: Vec::with_capacity(n),
        motion: Vec::with_capacity(n),
        qsrc: Vec::with_capacity(n),
        has_mimic: false,
        path_has_every_q: Vec::new(),
        q_frame: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
        home: Vec::new(),
        max_velocity: Vec::new(),
        inertia: std::iter::once(crate::dynamics::BodyInertia::default())
            .chain(tree.bodies().iter().map(crate::dynamics::BodyInertia::of))
            .collect(),
        gravity: tree.gravity(),
    };
    m.names.push(tree.base_name().to_string());
    m.parent.push(0);
    m.joint_names.push(String::new());
    m.joint_types.push(JointType::Fixed);
    m.jtp.push(Pose::identity());
    m.ctj.push(Pose::identity());
    m.ctj_identity.push(true);
    m.motion.push(Motion::Fixed);
    m.qsrc.push(QSource::None);

    for (i, body) in tree.bodies().iter().enumerate() {
        let j = body.joint();
        let parent = tree.parent_index(i).map_or(0, |p| p + 1);
        debug_assert!(parent <= i, "tree order puts parents first");
        m.names.push(body.name().to_string());
        m.parent.push(parent);
        m.joint_names.push(j.name().to_string());
        m.joint_types.push(j.joint_type());
        m.jtp.push(*j.joint_to_parent());
        m.ctj.push(*j.child_to_joint());
        m.ctj_identity.push(*j.child_to_joint() == Pose::identity());
        m.motion.push(match j.joint_type() {
            JointType::Fixed => Motion::Fixed,
            JointType::Revolute => Motion::Revolute(Axis::from_unit(j.axis().expect("moving"))),
            JointType::Prismatic => Motion::Prismatic(j.axis().expect("moving")),
        });
        if j.is_moving() {
            let k = m.q_frame.len();
            m.q_frame.push(i + 1);
            let [lo, hi] = j.position_limits();
            m.lower.push(lo);
            m.upper.push(hi);
            m.home.push(j.home_position());
            m.max_velocity.push(j.max_velocity);
            m.qsrc.push(QSource::Index(k));
        } else {
            m.qsrc.push(QSource::None);
        }
    }
    // Mimic joints refer to moving joints by name; resolve them now that every index is known.
    for (i, body) in tree.bodies().iter().enumerate() {
        let j = body.joint();
        if let Some(mim) = j.mimic() {
            if j.joint_type() == JointType::Fixed {
                continue;
            }
            let target = m
                .q_frame
                .iter()
                .position(|&f| m.joint_names[f] == mim.joint)
                .ok_or_else(|| Error::BadMimic {
                    joint: j.name().to_string(),
                    target: mim.joint.clone(),
                    reason: if tree.joint_names().contains(&mim.joint.as_str()) {
                        "is fixed or itself a mimic joint".to_string()
                    } else {
                        format!(
                            "is not a joint of this tree (joints: {})",
                            join_names(tree.joint_names().into_iter())
                        )
                    },
                })?;
            if !(mim.multiplier.is_finite() && mim.offset.is_finite()) {
                return Err(Error::BadMimic {
                    joint: j.name().to_string(),
                    target: mim.joint.clone(),
                    reason: "has a non-finite multiplier or offset".into(),
                });
            }
            m.qsrc[i + 1] = QSource::Mimic {
                index: target,
                mult: mim.multiplier,
                offset: mim.offset,
            };
        }
    }
    m.steps = (0..n)
        .map(|i| {
            let op = Op::new(m.motion[i]);
            let mut jtp = m.jtp[i];
            let mut offset = 0.0;
            if let Some((k, _)) = op.principal() {
                if let Some(a) = angle_about(jtp.rotation.matrix(), k) {
                    jtp.rotation = Rotation3::identity();
                    offset = a;
                }
            }
            let pure_translation = jtp.rotation == Rotation3::identity();
            let t = jtp.translation.vector;
            let along = (0..3).find(|&k| t[k] != 0.0).unwrap_or(0);
            let on_one_axis = (0..3).all(|k| k == along || t[k] == 0.0);
            Step {
                parent: m.parent[i],
                place: match (m.parent[i] == 0, pure_translation) {
                    (true, true) => Place::Origin,
                    (true, false) => Place::FromBase,
                    (false, true) if on_one_axis => Place::shift(along, t[along]),
                    (false, true) => Place::Translation,
                    (false, false) => Place::General,
                },
                jtp,
                op,
                offset,
                turn: Turn::new(op, m.qsrc[i]),
                q: m.qsrc[i],
                ctj: m.ctj[i],
                ctj_identity: m.ctj_identity[i],
                jac: match (m.qsrc[i], op.principal()) {
                    (QSource::None, _) => JacAxis::None,
                    (QSource::Index(q), Some((k, sign))) if m.ctj_identity[i] => {
                        JacAxis::Principal { q, k, sign }
                    }
                    _ => JacAxis::General,
                },
            }
        })
        .collect();
    m.has_mimic = m.qsrc.iter().any(|s| matches!(s, QSource::Mimic { .. }));
    // Configuration entries on each frame's path, parents first.
    let mut on_path = vec![0usize; n];
    for i in 1..n {
        on_path[i] = on_path[m.parent[i]] + usize::from(matches!(m.qsrc[i], QSource::Index(_)));
    }
    let nq = m.q_frame.len();
    m.path_has_every_q = on_path.iter().map(|&c| c == nq && !m.has_mimic).collect();
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::pose_from_xyz_rpy;

    #[test]
    // 1.57079632679 is the URDF's pitch, not a misspelt pi / 2.
    #[allow(clippy::approx_constant)]
    fn a_placement_rotated_about_the_joint_axis_folds_into_the_angle() {
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let s = &model.steps;
        // joint1: from the base, no rotation; joint3: `rpy = (0, 1.57079632679, 0)` about its
        // own axis y; the others plain translations.
        assert_eq!((s[1].place, s[1].offset), (Place::Origin, 0.0));
        assert_eq!(s[3].place, Place::ShiftZ(0.19));
        assert_eq!(s[3].jtp.rotation, Rotation3::identity());
        assert!((s[3].offset - 1.570_796_326_79).abs() < 1e-15);
        for (i, axis, d) in [(2, 2, 0.0625), (4, 0, -0.06), (5, 2, 0.29), (6, 2, 0.055)] {
            assert_eq!(
                (s[i].place, s[i].offset),
                (Place::shift(axis, d), 0.0),
                "{i}"
            );
        }
    }

    #[test]
    fn angle_about_takes_exact_rotations_about_that_axis_only() {
        let r = |rpy| *pose_from_xyz_rpy([0.0; 3], rpy).rotation.matrix();
        for k in 0..3 {
            let mut rpy = [0.0; 3];
            rpy[k] = -2.5;
            let a = angle_about(&r(rpy), k).expect("about e_k");
            assert!((a + 2.5).abs() < 1e-15);
            assert_eq!(angle_about(&r(rpy), (k + 1) % 3), None);
            rpy[(k + 1) % 3] = 1e-9;
            assert_eq!(angle_about(&r(rpy), k), None);
        }
        assert_eq!(angle_about(&Matrix3::identity(), 2), Some(0.0));
        let mut m = r([0.0, 0.0, 0.7]);
        m[(0, 0)] += 1e-16;
        assert_eq!(angle_about(&m, 2), None);
    }
}
