//! The robot description published on `/robot_description`: a URDF string generated from an
//! armlab [`RigidBodyTree`] by armlab's URDF exporter ([`armlab_urdf::to_urdf_string`]), with
//! visuals added for RViz.
//!
//! The Mover6 model carries no geometry, so RViz's RobotModel display would draw nothing:
//! [`with_rviz_visuals`] gives every body without a visual a cylinder (radius 2.5 cm) from its
//! origin to its first child's joint origin. Everything else (joint origins as `xyz`/`rpy`,
//! axes, limits, velocities, `continuous` for unbounded joints, extra links for a
//! `ChildToJoint` offset) is the exporter's.

use armlab::spatial::Pose;
use armlab::tree::{Geometry, RigidBodyTree, Shape};

/// Why a tree cannot be written as the robot description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfExportError {
    /// A visual could not be added to a body.
    #[error("body {body:?}: visual not added: {why}")]
    Visual {
        /// The body.
        body: String,
        /// The reason.
        why: String,
    },
}

/// Roll and pitch (yaw 0) of a rotation taking the z axis onto the unit vector `d`: URDF
/// cylinders lie along z, and with `R = Rz(0) Ry(p) Rx(r)`,
/// `R z = (cos r sin p, -sin r, cos r cos p)`.
fn z_onto(d: &nalgebra::Vector3<f64>) -> (f64, f64) {
    ((-d.y).atan2(d.x.hypot(d.z)), d.x.atan2(d.z))
}

/// A cylinder (radius 0.025 m) from a frame's origin to the point `t` in it; `None` if `t` is
/// (nearly) the origin.
fn segment(t: nalgebra::Vector3<f64>) -> Option<Geometry> {
    let len = t.norm();
    if len <= 1e-6 {
        return None;
    }
    let (roll, pitch) = z_onto(&(t / len));
    let origin = Pose::from_parts(
        nalgebra::Translation3::from(t / 2.0),
        nalgebra::Rotation3::from_euler_angles(roll, pitch, 0.0),
    );
    Some(Geometry::new(
        Shape::Cylinder {
            radius: 0.025,
            length: len,
        },
        origin,
    ))
}

/// `tree` with a cylinder visual (radius 0.025 m) on the base and every body that has no
/// visual and a child at a distance: from its origin to its first child's joint origin.
pub fn with_rviz_visuals(tree: &RigidBodyTree) -> Result<RigidBodyTree, UrdfExportError> {
    let mut out = tree.clone();
    let bodies = tree.bodies();
    let first_child = |i: Option<usize>| {
        let c = *tree.children_of(i).first()?;
        segment(bodies[c].joint().joint_to_parent().translation.vector)
    };
    if out.base_visuals.is_empty() {
        out.base_visuals.extend(first_child(None));
    }
    for (i, body) in bodies.iter().enumerate() {
        if !body.visuals.is_empty() {
            continue;
        }
        let Some(g) = first_child(Some(i)) else {
            continue;
        };
        let visual_err = |e: armlab::Error| UrdfExportError::Visual {
            body: body.name().to_string(),
            why: e.to_string(),
        };
        out.body_mut(body.name())
            .map_err(visual_err)?
            .add_visual(g)
            .map_err(visual_err)?;
    }
    Ok(out)
}

/// URDF XML for `tree`, named `robot_name`, with [`with_rviz_visuals`].
///
/// ```
/// let tree = armlab::robots::mover6().unwrap();
/// let xml = armlab_ros::urdf::to_urdf(&tree, "mover6").unwrap();
/// assert!(xml.contains(r#"<joint name="joint3" type="revolute">"#));
/// assert!(xml.contains(r#"<parent link="link2"/>"#));
/// // base_link .. link5: a cylinder each (link6 has no child to reach).
/// assert_eq!(xml.matches("<cylinder ").count(), 6);
/// ```
pub fn to_urdf(tree: &RigidBodyTree, robot_name: &str) -> Result<String, UrdfExportError> {
    let t = with_rviz_visuals(tree)?;
    Ok(armlab_urdf::to_urdf_string(&t, robot_name).urdf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_rotation_takes_z_onto_the_segment() {
        for d in [
            [0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0],
            [0.3, -0.4, 0.5],
            [0.0, 1.0, 0.0],
        ] {
            let d = nalgebra::Vector3::from(d).normalize();
            let (r, p) = z_onto(&d);
            let got = nalgebra::Rotation3::from_euler_angles(r, p, 0.0) * nalgebra::Vector3::z();
            assert!((got - d).norm() < 1e-12, "{d:?} -> {got:?}");
        }
    }

    #[test]
    fn mover6_urdf_has_every_joint_with_the_lab_origins() {
        let tree = armlab::robots::mover6().unwrap();
        let xml = to_urdf(&tree, "mover6").unwrap();
        // From lab.md: joint3 at z 0.190 with rpy (0, pi/2, 0); joint1 axis 0 0 -1.
        assert!(xml.contains(r#"<joint name="joint3" type="revolute">"#));
        let j3 = xml.split(r#"<joint name="joint3""#).nth(1).unwrap();
        let origin = j3.lines().find(|l| l.contains("<origin")).unwrap();
        assert!(origin.contains(r#"xyz="0 0 0.19""#), "{origin}");
        assert!(origin.contains("1.5707963267"), "{origin}");
        assert!(xml.contains(r#"<axis xyz="0 0 -1"/>"#));
        // Driver limits of joint2: -50..60 deg.
        assert!(xml.contains(&format!(r#"lower="{}""#, (-50f64).to_radians())));
        assert_eq!(xml.matches("<joint ").count(), 6);
        assert_eq!(xml.matches("<link ").count(), 7);
        // RViz visuals: a cylinder per segment, e.g. link2 -> joint3 is 0.190 m (lab.md).
        assert_eq!(xml.matches("<visual>").count(), 6);
        assert!(
            xml.contains(r#"<cylinder radius="0.025" length="0.19"/>"#),
            "{xml}"
        );
        // Read back by armlab's URDF importer: the same kinematics (FK of link6 at a random
        // configuration), and the visual is where the next joint is.
        let back = armlab_urdf::import_str(&xml, &armlab_urdf::ImportOptions::default())
            .unwrap()
            .tree;
        let (m0, m1) = (tree.compile().unwrap(), back.compile().unwrap());
        let q = m0.random_configuration_seeded(7);
        let (mut w0, mut w1) = (m0.workspace(), m1.workspace());
        let a = m0.get_transform(&mut w0, &q, "link6", None).unwrap();
        let b = m1.get_transform(&mut w1, &q, "link6", None).unwrap();
        assert!((a - b).abs().max() < 1e-9, "{a} vs {b}");
        let v = &back.body("link2").unwrap().visuals[0];
        let tip = v.origin * nalgebra::Point3::new(0.0, 0.0, 0.095);
        assert!(
            (tip - nalgebra::Point3::new(0.0, 0.0, 0.19)).norm() < 1e-9,
            "{tip}"
        );
        // The description tree has unbounded joints: continuous.
        let d = to_urdf(&armlab::robots::mover6_description().unwrap(), "m").unwrap();
        assert_eq!(d.matches(r#"type="continuous""#).count(), 6);
    }
}
