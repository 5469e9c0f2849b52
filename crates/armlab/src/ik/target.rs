//! Targets and their errors: the weights, the toolbox's pose error and its norm, the target
//! check, and the independent check of an answer by forward kinematics.

use crate::error::{join_names, Error, Result};
use crate::model::{FrameId, Model, Workspace};
use crate::spatial::{rotm2axang, Pose};

/// The six weights `[orientation x y z, position x y z]`, non-negative and not all zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights(pub [f64; 6]);

impl Weights {
    /// All ones.
    pub const ONES: Weights = Weights([1.0; 6]);

    /// Checked weights: finite, non-negative, not all zero.
    pub fn new(w: [f64; 6]) -> Result<Self> {
        if let Some((index, &value)) = w
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite() || **v < 0.0)
        {
            return Err(Error::BadWeight { index, value });
        }
        if w.iter().all(|v| *v == 0.0) {
            return Err(Error::ZeroWeights);
        }
        Ok(Weights(w))
    }

    /// The lab's weights `[0.25 0.25 0.25 1 1 1]`: orientation errors count a quarter.
    pub const LAB: Weights = Weights([0.25, 0.25, 0.25, 1.0, 1.0, 1.0]);

    /// Position only `[0 0 0 1 1 1]`: the orientation is free.
    pub const POSITION_ONLY: Weights = Weights([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
}

impl Default for Weights {
    fn default() -> Self {
        Self::ONES
    }
}

/// The toolbox's pose error `e = [theta * k; p_d - p]` of `current` against `target`.
pub fn pose_error(target: &Pose, current: &Pose) -> [f64; 6] {
    let r = target.rotation.matrix() * current.rotation.matrix().transpose();
    let aa = rotm2axang(&r);
    let dp = target.translation.vector - current.translation.vector;
    [
        aa[0] * aa[3],
        aa[1] * aa[3],
        aa[2] * aa[3],
        dp.x,
        dp.y,
        dp.z,
    ]
}

/// `PoseErrorNorm = |W e|`.
pub fn pose_error_norm(target: &Pose, current: &Pose, w: &Weights) -> f64 {
    let e = pose_error(target, current);
    e.iter()
        .zip(w.0.iter())
        .map(|(e, w)| (w * e) * (w * e))
        .sum::<f64>()
        .sqrt()
}

/// The checks every solver makes of one solve's input before it starts: `body` is a frame of
/// `model` and not its base, `target` is finite and rigid ([`check_target`]), the weights are
/// valid ([`Weights::new`], returned) and `q0` is a configuration of `model`.
pub(crate) fn check_solve_input(
    model: &Model,
    body: FrameId,
    target: &Pose,
    weights: &Weights,
    q0: &[f64],
) -> Result<Weights> {
    if body.index() >= model.num_frames() {
        return Err(Error::UnknownBody {
            name: format!("frame #{}", body.index()),
            known: join_names(model.frame_names().iter().map(|s| s.as_str())),
        });
    }
    if body.index() == 0 {
        return Err(Error::BaseNotABody(
            model.base_name().to_string(),
            "it cannot be the end effector of inverse kinematics",
        ));
    }
    check_target(target)?;
    let weights = Weights::new(weights.0)?;
    model.check_config(q0)?;
    Ok(weights)
}

/// Checks that an IK target is finite and its rotation orthonormal (to 1e-6, det +1).
pub fn check_target(t: &Pose) -> Result<()> {
    let r = t.rotation.matrix();
    let p = t.translation.vector;
    // The common case first, in a few dozen operations (every solve of every solver calls
    // this): the six distinct entries of `R^T R - I` are the columns' dot products and the
    // determinant their triple product; a sum of the entries is finite only if each is (an
    // overflowing sum of finite ones just takes the full check). Anything else takes the full
    // check below, which names the fault.
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    let dev = [
        c0.dot(&c0) - 1.0,
        c1.dot(&c1) - 1.0,
        c2.dot(&c2) - 1.0,
        c0.dot(&c1),
        c0.dot(&c2),
        c1.dot(&c2),
    ]
    .iter()
    .fold(0.0f64, |m, v| m.max(v.abs()));
    let finite = (r.iter().sum::<f64>() + p.x + p.y + p.z).is_finite();
    if finite && dev <= 1e-6 && c0.dot(&c1.cross(&c2)) >= 0.0 {
        return Ok(());
    }
    if let Some(v) = r.iter().chain(p.iter()).find(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: "every entry of the IK target".into(),
            value: *v,
        });
    }
    let dev = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if dev > 1e-6 || r.determinant() < 0.0 {
        return Err(Error::NotRigid {
            context: "IK target".into(),
            reason: format!(
                "its rotation is not a rotation (|R'R - I| = {dev:.3e}, det {:.3})",
                r.determinant()
            ),
        });
    }
    Ok(())
}

/// How far a configuration puts a body from a target, by the model's own forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseMiss {
    /// `|p_d - p|`, metres.
    pub position: f64,
    /// The rotation angle of `R_d R^T`, radians (in `[0, pi]`).
    pub orientation: f64,
}

impl PoseMiss {
    /// Whether both misses are within their tolerances (metres, radians).
    pub fn within(&self, position: f64, orientation: f64) -> bool {
        self.position <= position && self.orientation <= orientation
    }
}

/// The miss of configuration `q` against `target` for `body`, by the model's forward
/// kinematics: the independent check of a solver's answer (the ROS node's acceptance test,
/// `armlab bench`'s false successes). Allocates nothing.
pub fn pose_miss(
    model: &Model,
    ws: &mut Workspace,
    body: FrameId,
    target: &Pose,
    q: &[f64],
) -> Result<PoseMiss> {
    let reached = *model.forward_kinematics(ws, q)?.pose(body);
    let e = pose_error(target, &reached);
    let n3 = |v: &[f64]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    Ok(PoseMiss {
        position: n3(&e[3..]),
        orientation: n3(&e[..3]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{rotm2tform, rotz, tform_to_pose, Tform};

    #[test]
    fn pose_error_of_a_pure_rotation_and_translation() {
        let target = tform_to_pose(&rotm2tform(&rotz(0.3)), "t").unwrap();
        let mut cur: Tform = Tform::identity();
        cur[(0, 3)] = 0.5;
        let cur = tform_to_pose(&cur, "c").unwrap();
        let e = pose_error(&target, &cur);
        // theta*k = 0.3 * z; p_d - p = -0.5 x.
        assert!((e[2] - 0.3).abs() < 1e-12 && e[0].abs() < 1e-12 && (e[3] + 0.5).abs() < 1e-15);
        let w = Weights::new([0.25, 0.25, 0.25, 1.0, 1.0, 1.0]).unwrap();
        let n = pose_error_norm(&target, &cur, &w);
        assert!((n - (0.075f64.powi(2) + 0.25).sqrt()).abs() < 1e-12);
    }

    /// The fast path accepts exactly what the full check accepts: rotations orthonormal to
    /// 1e-6 with det +1 and finite entries; everything else gets the full check's error.
    #[test]
    fn check_target_accepts_rotations_and_names_every_fault() {
        let pose = |r: nalgebra::Matrix3<f64>, p: [f64; 3]| {
            Pose::from_parts(
                nalgebra::Translation3::new(p[0], p[1], p[2]),
                nalgebra::Rotation3::from_matrix_unchecked(r),
            )
        };
        let r = *crate::spatial::pose_from_xyz_rpy([0.0; 3], [0.3, -1.2, 2.5])
            .rotation
            .matrix();
        assert!(check_target(&pose(r, [0.1, -0.2, 1e300])).is_ok());
        // A column 1 + 4e-7 long passes (|R'R - I| = 8e-7), one 1 + 6e-7 long does not
        // (1.2e-6).
        let mut scaled = r;
        scaled.set_column(0, &(r.column(0) * (1.0 + 4e-7)));
        assert!(check_target(&pose(scaled, [0.0; 3])).is_ok());
        scaled.set_column(0, &(r.column(0) * (1.0 + 6e-7)));
        assert!(matches!(
            check_target(&pose(scaled, [0.0; 3])),
            Err(Error::NotRigid { .. })
        ));
        // Two columns 2e-6 from perpendicular.
        let mut sheared = r;
        sheared.set_column(1, &(r.column(1) + r.column(0) * 2e-6));
        assert!(matches!(
            check_target(&pose(sheared, [0.0; 3])),
            Err(Error::NotRigid { .. })
        ));
        // A reflection: orthonormal, det -1.
        let mut mirrored = r;
        mirrored.set_column(2, &(-r.column(2)));
        let e = check_target(&pose(mirrored, [0.0; 3])).unwrap_err();
        assert!(
            matches!(&e, Error::NotRigid { reason, .. } if reason.contains("det -1")),
            "{e}"
        );
        // Non-finite entries, in the rotation or the position, are named as such.
        for (i, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
            .into_iter()
            .enumerate()
        {
            let mut rb = r;
            rb[(i, (i + 1) % 3)] = bad;
            let e = check_target(&pose(rb, [0.0; 3])).unwrap_err();
            assert!(matches!(e, Error::NonFinite { .. }), "{e}");
            let mut p = [0.0; 3];
            p[i] = bad;
            let e = check_target(&pose(r, p)).unwrap_err();
            assert!(
                matches!(e, Error::NonFinite { value, .. } if value.to_bits() == bad.to_bits() || value.is_nan()),
                "{e}"
            );
        }
    }

    #[test]
    fn weights_checked() {
        assert!(Weights::new([0.0; 6]).is_err());
        assert!(Weights::new([1.0, -1.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Weights::new([f64::NAN, 1.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Weights::new([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).is_ok());
    }
}
