//! Joints: the toolbox's `rigidBodyJoint`.

use crate::error::{Error, Result};
use crate::spatial::{rotx, rotz, tform_to_pose, Pose, Tform};
use nalgebra::{Rotation3, Translation3, Vector3};
use std::f64::consts::PI;

/// The kind of a joint.
///
/// URDF's `continuous` is [`JointType::Revolute`] with limits `[-inf, inf]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// No motion; the default.
    Fixed,
    /// Rotation about the joint axis, in radians.
    Revolute,
    /// Translation along the joint axis, in metres.
    Prismatic,
}

impl JointType {
    /// The toolbox's name: `fixed`, `revolute`, `prismatic`.
    pub fn name(self) -> &'static str {
        match self {
            JointType::Fixed => "fixed",
            JointType::Revolute => "revolute",
            JointType::Prismatic => "prismatic",
        }
    }

    /// The toolbox's default position limits: revolute `[-pi, pi]`, prismatic `[-0.5, 0.5]` m,
    /// fixed `[0, 0]`.
    pub fn default_limits(self) -> [f64; 2] {
        match self {
            JointType::Fixed => [0.0, 0.0],
            JointType::Revolute => [-PI, PI],
            JointType::Prismatic => [-0.5, 0.5],
        }
    }
}

impl std::fmt::Display for JointType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Denavit-Hartenberg parameters `[a alpha d theta]` (the toolbox's order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhParams {
    /// Link length along x, metres.
    pub a: f64,
    /// Link twist about x, radians.
    pub alpha: f64,
    /// Offset along z, metres.
    pub d: f64,
    /// Angle about z, radians.
    pub theta: f64,
}

impl DhParams {
    /// From the toolbox's row `[a alpha d theta]`.
    pub fn new(p: [f64; 4]) -> Self {
        DhParams {
            a: p[0],
            alpha: p[1],
            d: p[2],
            theta: p[3],
        }
    }
}

/// Elementary poses for the DH tables.
fn tz(d: f64) -> Pose {
    Pose::from_parts(Translation3::new(0.0, 0.0, d), Rotation3::identity())
}
fn tx(a: f64) -> Pose {
    Pose::from_parts(Translation3::new(a, 0.0, 0.0), Rotation3::identity())
}
fn rx(a: f64) -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_matrix_unchecked(rotx(a)),
    )
}
fn rz(a: f64) -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_matrix_unchecked(rotz(a)),
    )
}

/// A joint that copies another joint's value: `q = multiplier * q_other + offset` (URDF `<mimic>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The joint whose value is copied.
    pub joint: String,
    /// Factor on the other joint's value.
    pub multiplier: f64,
    /// Added offset (radians or metres).
    pub offset: f64,
}

/// A joint: the toolbox's `rigidBodyJoint`.
///
/// The transform from a body's frame to its parent's frame is
/// `T = JointToParent * J(q) * ChildToJoint`, where `J(q)` is a rotation of `q` about the axis
/// (revolute), a translation of `q * axis` (prismatic) or the identity (fixed). The axis is
/// expressed in the joint frame, which is the parent-side frame `JointToParent` places.
///
/// ```
/// use armlab::{Joint, JointType};
/// use armlab::spatial::trvec2tform;
/// let mut j = Joint::new("jnt1", JointType::Revolute).unwrap();
/// j.set_home_position(45f64.to_radians()).unwrap();
/// j.set_fixed_transform(&trvec2tform([0.25, 0.25, 0.0])).unwrap();
/// assert_eq!(j.axis().unwrap().z, 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    name: String,
    kind: JointType,
    axis: Vector3<f64>,
    limits: [f64; 2],
    home: f64,
    joint_to_parent: Pose,
    child_to_joint: Pose,
    mimic: Option<Mimic>,
    /// Maximum speed (rad/s or m/s), if known; informative (URDF `velocity`, driver tables).
    pub max_velocity: Option<f64>,
    /// Maximum effort (N m or N), if known; informative (URDF `effort`).
    pub max_effort: Option<f64>,
}

impl Joint {
    /// A new joint with the toolbox's defaults: axis `[0 0 1]` (none for fixed), the type's
    /// default limits, home 0, identity transforms.
    pub fn new(name: impl Into<String>, kind: JointType) -> Result<Self> {
        let name = name.into();
        if name.is_empty() {
            return Err(Error::EmptyName { what: "joint" });
        }
        Ok(Joint {
            name,
            kind,
            axis: Vector3::z(),
            limits: kind.default_limits(),
            home: 0.0,
            joint_to_parent: Pose::identity(),
            child_to_joint: Pose::identity(),
            mimic: None,
            max_velocity: None,
            max_effort: None,
        })
    }

    /// A fixed joint.
    pub fn fixed(name: impl Into<String>) -> Result<Self> {
        Self::new(name, JointType::Fixed)
    }

    /// A revolute joint about `axis`.
    pub fn revolute(name: impl Into<String>, axis: [f64; 3]) -> Result<Self> {
        let mut j = Self::new(name, JointType::Revolute)?;
        j.set_axis(axis)?;
        Ok(j)
    }

    /// A prismatic joint along `axis`.
    pub fn prismatic(name: impl Into<String>, axis: [f64; 3]) -> Result<Self> {
        let mut j = Self::new(name, JointType::Prismatic)?;
        j.set_axis(axis)?;
        Ok(j)
    }

    /// The joint's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Renames the joint (only before it is in a tree; the tree checks uniqueness on add).
    pub fn set_name(&mut self, name: impl Into<String>) -> Result<()> {
        let name = name.into();
        if name.is_empty() {
            return Err(Error::EmptyName { what: "joint" });
        }
        self.name = name;
        Ok(())
    }

    /// The joint type.
    pub fn joint_type(&self) -> JointType {
        self.kind
    }

    /// Whether the joint contributes a configuration variable (revolute or prismatic, not
    /// mimicking another joint).
    pub fn is_moving(&self) -> bool {
        self.kind != JointType::Fixed && self.mimic.is_none()
    }

    /// The unit axis in the joint frame; `None` for a fixed joint (the toolbox shows NaN).
    pub fn axis(&self) -> Option<Vector3<f64>> {
        (self.kind != JointType::Fixed).then_some(self.axis)
    }

    /// Sets the axis, normalised. Any finite non-zero vector is a direction, however short or
    /// long (`[1e-200, 0, 0]` is the x axis): it is scaled by its largest component before it is
    /// normalised, so its norm neither underflows nor overflows. An exactly zero or non-finite
    /// axis is an error; so is any axis on a fixed joint.
    pub fn set_axis(&mut self, axis: [f64; 3]) -> Result<()> {
        if self.kind == JointType::Fixed {
            return Err(Error::AxisOnFixedJoint {
                joint: self.name.clone(),
            });
        }
        let v = Vector3::from(axis);
        let m = v.amax();
        if !(axis.iter().all(|c| c.is_finite()) && m > 0.0) {
            return Err(Error::ZeroAxis {
                joint: self.name.clone(),
                x: axis[0],
                y: axis[1],
                z: axis[2],
            });
        }
        let n = v.norm();
        // Ordinary lengths as they are (bit for bit); tiny or huge ones scaled first.
        self.axis = if n > 1e-150 && n < 1e150 {
            v / n
        } else {
            let u = v / m;
            u / u.norm()
        };
        Ok(())
    }

    /// Position limits `[lower, upper]` (radians or metres). Either may be infinite.
    pub fn position_limits(&self) -> [f64; 2] {
        self.limits
    }

    /// Sets the position limits. They must be non-decreasing and not NaN; either may be infinite.
    /// As in the toolbox, if the current home position falls outside the new limits it is reset,
    /// to the midpoint when both bounds are finite, else to the finite bound, else 0; the old
    /// home is returned in that case so a caller can warn.
    pub fn set_position_limits(&mut self, lower: f64, upper: f64) -> Result<Option<f64>> {
        if self.kind == JointType::Fixed {
            return Err(Error::LimitsOnFixedJoint {
                joint: self.name.clone(),
            });
        }
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(Error::BadLimits {
                joint: self.name.clone(),
                lower,
                upper,
            });
        }
        self.limits = [lower, upper];
        if self.home < lower || self.home > upper {
            let old = self.home;
            self.home = match (lower.is_finite(), upper.is_finite()) {
                // Halves first: `lower + upper` overflows for limits near f64::MAX.
                (true, true) => 0.5 * lower + 0.5 * upper,
                (true, false) => lower,
                (false, true) => upper,
                (false, false) => 0.0,
            };
            return Ok(Some(old));
        }
        Ok(None)
    }

    /// Makes the joint continuous (revolute with limits `[-inf, inf]`).
    pub fn set_unbounded(&mut self) -> Result<()> {
        self.set_position_limits(f64::NEG_INFINITY, f64::INFINITY)
            .map(|_| ())
    }

    /// The home position.
    pub fn home_position(&self) -> f64 {
        self.home
    }

    /// Sets the home position; a value outside the limits (or non-finite) is an error.
    pub fn set_home_position(&mut self, home: f64) -> Result<()> {
        let [lo, hi] = self.limits;
        if !home.is_finite() || home < lo || home > hi {
            return Err(Error::HomeOutsideLimits {
                joint: self.name.clone(),
                home,
                lower: lo,
                upper: hi,
            });
        }
        self.home = home;
        Ok(())
    }

    /// `JointToParentTransform`: joint frame expressed in the parent body's frame.
    pub fn joint_to_parent(&self) -> &Pose {
        &self.joint_to_parent
    }

    /// `ChildToJointTransform`: child body frame expressed in the joint's successor frame.
    pub fn child_to_joint(&self) -> &Pose {
        &self.child_to_joint
    }

    /// `setFixedTransform(jnt, T)`: `JointToParent = T`, `ChildToJoint = I`. `T` must be rigid.
    pub fn set_fixed_transform(&mut self, t: &Tform) -> Result<()> {
        self.joint_to_parent = tform_to_pose(t, &format!("joint '{}'", self.name))?;
        self.child_to_joint = Pose::identity();
        Ok(())
    }

    /// Sets both fixed transforms directly (for importers).
    pub fn set_transforms(&mut self, joint_to_parent: Pose, child_to_joint: Pose) {
        self.joint_to_parent = joint_to_parent;
        self.child_to_joint = child_to_joint;
    }

    /// `setFixedTransform(jnt, [a alpha d theta], "dh")`: `JointToParent = I` and `ChildToJoint`
    /// from standard DH, leaving out the joint variable (theta for revolute, d for prismatic):
    ///
    /// | revolute | prismatic | fixed |
    /// |---|---|---|
    /// | `Tz(d) Tx(a) Rx(alpha)` | `Rz(theta) Tx(a) Rx(alpha)` | `Rz(theta) Tz(d) Tx(a) Rx(alpha)` |
    ///
    /// With a z axis this gives the standard `Rz(q) Tz(d) Tx(a) Rx(alpha)` per link.
    pub fn set_fixed_transform_dh(&mut self, p: DhParams) -> Result<()> {
        self.check_dh(&p)?;
        let ctj = match self.kind {
            JointType::Revolute => tz(p.d) * tx(p.a) * rx(p.alpha),
            JointType::Prismatic => rz(p.theta) * tx(p.a) * rx(p.alpha),
            JointType::Fixed => rz(p.theta) * tz(p.d) * tx(p.a) * rx(p.alpha),
        };
        self.joint_to_parent = Pose::identity();
        self.child_to_joint = ctj;
        Ok(())
    }

    /// `setFixedTransform(jnt, [a alpha d theta], "mdh")`: `ChildToJoint = I` and `JointToParent`
    /// from Craig's modified DH, leaving out the joint variable:
    ///
    /// | revolute | prismatic | fixed |
    /// |---|---|---|
    /// | `Tx(a) Rx(alpha) Tz(d)` | `Tx(a) Rx(alpha) Rz(theta)` | `Tx(a) Rx(alpha) Rz(theta) Tz(d)` |
    ///
    /// With a z axis this gives `Tx(a) Rx(alpha) Tz(d) Rz(q)` per link.
    pub fn set_fixed_transform_mdh(&mut self, p: DhParams) -> Result<()> {
        self.check_dh(&p)?;
        let jtp = match self.kind {
            JointType::Revolute => tx(p.a) * rx(p.alpha) * tz(p.d),
            JointType::Prismatic => tx(p.a) * rx(p.alpha) * rz(p.theta),
            JointType::Fixed => tx(p.a) * rx(p.alpha) * rz(p.theta) * tz(p.d),
        };
        self.joint_to_parent = jtp;
        self.child_to_joint = Pose::identity();
        Ok(())
    }

    fn check_dh(&self, p: &DhParams) -> Result<()> {
        for (what, v) in [
            ("a", p.a),
            ("alpha", p.alpha),
            ("d", p.d),
            ("theta", p.theta),
        ] {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("DH parameter {what} of joint '{}'", self.name),
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// The mimic relation, if any.
    pub fn mimic(&self) -> Option<&Mimic> {
        self.mimic.as_ref()
    }

    /// Makes this joint follow another: `q = multiplier * q_other + offset`. The other joint must
    /// be a moving joint of the same tree (checked when the tree is compiled).
    pub fn set_mimic(&mut self, mimic: Option<Mimic>) -> Result<()> {
        if mimic.is_some() && self.kind == JointType::Fixed {
            return Err(Error::BadMimic {
                joint: self.name.clone(),
                target: mimic.map(|m| m.joint).unwrap_or_default(),
                reason: "cannot be followed by a fixed joint".into(),
            });
        }
        self.mimic = mimic;
        Ok(())
    }

    /// The joint's motion `J(q)` (rotation about or translation along the axis).
    pub fn motion(&self, q: f64) -> Pose {
        match self.kind {
            JointType::Fixed => Pose::identity(),
            JointType::Revolute => Pose::from_parts(
                Translation3::identity(),
                Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(self.axis), q),
            ),
            JointType::Prismatic => {
                Pose::from_parts(Translation3::from(self.axis * q), Rotation3::identity())
            }
        }
    }

    /// The body-to-parent transform at joint value `q`:
    /// `JointToParent * J(q) * ChildToJoint`.
    pub fn transform(&self, q: f64) -> Pose {
        self.joint_to_parent * self.motion(q) * self.child_to_joint
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_toolbox() {
        let r = Joint::new("r", JointType::Revolute).unwrap();
        assert_eq!(r.position_limits(), [-PI, PI]);
        assert_eq!(r.axis().unwrap(), Vector3::z());
        let p = Joint::new("p", JointType::Prismatic).unwrap();
        assert_eq!(p.position_limits(), [-0.5, 0.5]);
        let f = Joint::fixed("f").unwrap();
        assert_eq!(f.position_limits(), [0.0, 0.0]);
        assert!(f.axis().is_none());
    }

    #[test]
    fn axis_rules() {
        let mut r = Joint::new("r", JointType::Revolute).unwrap();
        r.set_axis([0.0, 3.0, 4.0]).unwrap();
        assert!((r.axis().unwrap() - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
        assert!(matches!(r.set_axis([0.0; 3]), Err(Error::ZeroAxis { .. })));
        assert!(r.set_axis([f64::NAN, 0.0, 1.0]).is_err());
        let mut f = Joint::fixed("f").unwrap();
        assert!(matches!(
            f.set_axis([1.0, 0.0, 0.0]),
            Err(Error::AxisOnFixedJoint { .. })
        ));
    }

    #[test]
    fn home_and_limits() {
        let mut r = Joint::new("r", JointType::Revolute).unwrap();
        assert!(r.set_home_position(4.0).is_err());
        r.set_home_position(1.0).unwrap();
        // New limits exclude the home: reset to the midpoint, old value reported.
        assert_eq!(r.set_position_limits(-0.5, 0.3).unwrap(), Some(1.0));
        assert!((r.home_position() + 0.1).abs() < 1e-15);
        // One-sided: the finite bound.
        assert_eq!(
            r.set_position_limits(2.0, f64::INFINITY).unwrap(),
            Some(-0.1)
        );
        assert_eq!(r.home_position(), 2.0);
        assert!(r.set_position_limits(1.0, 0.0).is_err());
        assert!(r.set_position_limits(f64::NAN, 0.0).is_err());
    }

    #[test]
    fn dh_revolute_matches_explicit_product() {
        // Standard DH for a revolute joint: body-to-parent = Rz(q) Tz(d) Tx(a) Rx(alpha).
        let (a, alpha, d, q) = (0.3, 0.7, -0.2, 1.1);
        let mut j = Joint::new("j", JointType::Revolute).unwrap();
        j.set_fixed_transform_dh(DhParams::new([a, alpha, d, 9.0]))
            .unwrap();
        let t = j.transform(q).to_homogeneous();
        let (sq, cq) = q.sin_cos();
        let (sa, ca) = f64::sin_cos(alpha);
        // The classic DH matrix written out by hand.
        #[rustfmt::skip]
        let hand = Tform::new(
            cq, -sq * ca,  sq * sa, a * cq,
            sq,  cq * ca, -cq * sa, a * sq,
            0.0,      sa,       ca,      d,
            0.0,     0.0,      0.0,    1.0);
        assert!((t - hand).abs().max() < 1e-14);
    }

    #[test]
    fn mdh_revolute_matches_explicit_product() {
        // Craig's modified DH: Tx(a) Rx(alpha) Rz(q) Tz(d) (Rz and Tz commute).
        let (a, alpha, d, q) = (0.3, 0.7, -0.2, 1.1);
        let mut j = Joint::new("j", JointType::Revolute).unwrap();
        j.set_fixed_transform_mdh(DhParams::new([a, alpha, d, 9.0]))
            .unwrap();
        let t = j.transform(q).to_homogeneous();
        let (sq, cq) = q.sin_cos();
        let (sa, ca) = f64::sin_cos(alpha);
        #[rustfmt::skip]
        let hand = Tform::new(
            cq,      -sq,      0.0,       a,
            sq * ca,  cq * ca, -sa, -sa * d,
            sq * sa,  cq * sa,  ca,  ca * d,
            0.0,      0.0,     0.0,     1.0);
        assert!((t - hand).abs().max() < 1e-14);
    }

    #[test]
    fn dh_prismatic_and_fixed() {
        let (a, alpha, theta, q) = (0.3, -0.4, 0.9, 0.25);
        let mut p = Joint::new("p", JointType::Prismatic).unwrap();
        p.set_fixed_transform_dh(DhParams::new([a, alpha, 123.0, theta]))
            .unwrap();
        // Tz(q) Rz(theta) Tx(a) Rx(alpha): the joint variable replaces d.
        let mut f = Joint::fixed("f").unwrap();
        f.set_fixed_transform_dh(DhParams::new([a, alpha, q, theta]))
            .unwrap();
        let tp = p.transform(q).to_homogeneous();
        let tf = f.transform(0.0).to_homogeneous();
        assert!((tp - tf).abs().max() < 1e-14);
    }
}
