//! Extracting a chain from a model and deciding whether it has a closed form.

use crate::model::{FrameId, Model, QSource};
use crate::spatial::Pose;
use crate::tree::JointType;
use nalgebra::Vector3;

/// The largest model (moving joints in all) the analytic solver accepts: it checks every
/// solution by forward kinematics of the whole model from a configuration kept on the stack.
pub const MAX_NQ: usize = 32;

/// Why a chain has no closed form here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Unsupported {
    /// The path from the base to the body does not hold exactly six moving joints.
    #[error("the path from the base has {found} moving joints ({joints}); the closed form needs six revolute joints")]
    JointCount {
        /// How many moving joints the path has.
        found: usize,
        /// Their names, base first.
        joints: String,
    },
    /// A prismatic joint on the path.
    #[error("joint '{joint}' is prismatic; the closed form needs six revolute joints")]
    Prismatic {
        /// Joint name.
        joint: String,
    },
    /// A mimic joint on the path.
    #[error("joint '{joint}' is a mimic joint; the closed form needs six independent joints")]
    Mimic {
        /// Joint name.
        joint: String,
    },
    /// Axes 4 and 5, or 5 and 6, are parallel: no spherical wrist.
    #[error("the axes of '{a}' and '{b}' are parallel: no spherical wrist")]
    WristAxesParallel {
        /// First joint.
        a: String,
        /// Second joint.
        b: String,
    },
    /// The last three axes do not meet in one point.
    #[error("the axes of '{j4}', '{j5}' and '{j6}' do not meet in one point (they miss by {miss:.3e} m): no spherical wrist")]
    NotSphericalWrist {
        /// Joint 4.
        j4: String,
        /// Joint 5.
        j5: String,
        /// Joint 6.
        j6: String,
        /// The largest distance between the axes and their common point.
        miss: f64,
    },
    /// The wrist's middle axis is not perpendicular to the other two.
    #[error("the axis of '{j5}' is not perpendicular to the axis of '{other}' (cosine {cos:.3e}); only wrists with the middle axis perpendicular to both others are solved")]
    WristNotOrthogonal {
        /// Joint 5.
        j5: String,
        /// Joint 4 or 6.
        other: String,
        /// The cosine of the angle between the axes.
        cos: f64,
    },
    /// The first three joints are in none of the solved arrangements.
    #[error("the first three axes ('{j1}', '{j2}', '{j3}') are in no solved arrangement: {why}")]
    Arrangement {
        /// Joint 1.
        j1: String,
        /// Joint 2.
        j2: String,
        /// Joint 3.
        j3: String,
        /// What is missing.
        why: &'static str,
    },
    /// The model has more moving joints than [`MAX_NQ`].
    #[error(
        "the model has {nq} moving joints; the analytic solver handles models of at most {max}"
    )]
    TooManyJoints {
        /// Moving joints of the model.
        nq: usize,
        /// The limit.
        max: usize,
    },
}

/// Errors of the analytic solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalyticError {
    /// The chain to the body is outside the family armlab solves in closed form.
    #[error("no closed-form IK for body '{body}': {reason}")]
    Unsupported {
        /// The end-effector body.
        body: String,
        /// Why.
        reason: Unsupported,
    },
    /// A model error: an unknown body, a bad initial configuration, a workspace of another model.
    #[error(transparent)]
    Model(#[from] crate::Error),
    /// A target pose with a NaN or infinite entry.
    #[error("the target pose has a non-finite entry")]
    NonFiniteTarget,
}

/// How the first three axes are arranged (the position subproblem the solver uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Arrangement {
    /// Axes 2 and 3 parallel, axis 1 not parallel to them (any offsets): the Mover6, the Puma
    /// and most industrial arms. Up to 2 (shoulder) x 2 (elbow) wrist-centre solutions.
    TwoParallel,
    /// Axes 1 and 2 intersect and axis 3 is not parallel to axis 2: the distance from their
    /// common point fixes `q3`, then two rotations about intersecting axes give `q1` and `q2`.
    /// Up to 2 x 2 wrist-centre solutions; the elbow names the two roots of `q3` (up: the
    /// first, `phi + alpha`), since such arms have no common naming.
    TwoIntersecting,
}

/// The chain of a model from its base to one body, read at the zero configuration.
///
/// The motion is the product of exponentials `T(q) = E1(q1) ... E6(q6) M`, where `Ei` turns
/// about the line through `o[i]` along `h[i]` (base frame, every joint at zero) and `M` is the
/// body's pose at the zero configuration. Fixed joints fold into `o`, `h` and `M`.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub(crate) body: FrameId,
    pub(crate) frames: [usize; 6],
    pub(crate) q_index: [usize; 6],
    pub(crate) h: [Vector3<f64>; 6],
    pub(crate) o: [Vector3<f64>; 6],
    pub(crate) m: Pose,
}

fn names(model: &Model, frames: &[usize]) -> String {
    frames
        .iter()
        .map(|&f| model.joint_names[f].as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

impl Chain {
    pub(crate) fn extract(model: &Model, body: FrameId) -> Result<Chain, AnalyticError> {
        let bname = model.frame_name(body).to_string();
        let unsupported = |reason| AnalyticError::Unsupported {
            body: bname.clone(),
            reason,
        };
        if model.nq() > MAX_NQ {
            return Err(unsupported(Unsupported::TooManyJoints {
                nq: model.nq(),
                max: MAX_NQ,
            }));
        }
        let mut path: Vec<usize> = model
            .path_to_base(body)
            .map(|f| f.index())
            .filter(|&f| model.joint_types[f] != JointType::Fixed)
            .collect();
        path.reverse();
        for &f in &path {
            if model.joint_types[f] == JointType::Prismatic {
                return Err(unsupported(Unsupported::Prismatic {
                    joint: model.joint_names[f].clone(),
                }));
            }
            if let QSource::Mimic { .. } = model.qsrc[f] {
                return Err(unsupported(Unsupported::Mimic {
                    joint: model.joint_names[f].clone(),
                }));
            }
        }
        if path.len() != 6 {
            return Err(unsupported(Unsupported::JointCount {
                found: path.len(),
                joints: names(model, &path),
            }));
        }
        let mut ws = model.workspace();
        let zeros = vec![0.0; model.nq()];
        model.fk_unchecked(&mut ws, &zeros);
        let mut frames = [0; 6];
        let mut q_index = [0; 6];
        let mut h = [Vector3::zeros(); 6];
        let mut o = [Vector3::zeros(); 6];
        for (k, &f) in path.iter().enumerate() {
            frames[k] = f;
            q_index[k] = match model.qsrc[f] {
                QSource::Index(i) => i,
                _ => unreachable!("moving, not mimic"),
            };
            let (axis, origin) = model.joint_axis_world_unchecked(&ws, f);
            h[k] = axis.normalize();
            o[k] = origin;
        }
        Ok(Chain {
            body,
            frames,
            q_index,
            h,
            o,
            m: ws.poses[body.index()],
        })
    }

    pub(crate) fn joint_name<'m>(&self, model: &'m Model, k: usize) -> &'m str {
        &model.joint_names[self.frames[k]]
    }
}

/// The closest points of two non-parallel lines `p + s u` and `q + t v`, and their midpoint.
pub(crate) fn closest_points(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let w0 = p - q;
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v));
    let (d, e) = (u.dot(&w0), v.dot(&w0));
    let den = a * c - b * b;
    let s = (b * e - c * d) / den;
    let t = (a * e - b * d) / den;
    (p + u * s, q + v * t)
}

/// Distance from point `x` to the line through `p` along the unit `u`.
pub(crate) fn line_distance(x: &Vector3<f64>, p: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
    let d = x - p;
    (d - u * u.dot(&d)).norm()
}
