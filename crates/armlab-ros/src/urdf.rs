//! The robot description published on `/robot_description`: a URDF string generated from an
//! armlab [`RigidBodyTree`].
//!
//! This is a minimal exporter for RViz (links, joints with origin, axis and limits, and a
//! cylinder per link along the segment to its first child, so RViz's RobotModel display draws
//! the arm). A complete URDF exporter is the job of the URDF crate; this one only needs what
//! `robot_state_publisher` and RViz read.
//!
//! Origins are written as `xyz` and `rpy` (URDF's fixed-axis roll-pitch-yaw: `R = Rz(y) Ry(p)
//! Rx(r)`), from each joint's `joint_to_parent` pose; joints with `child_to_joint` other than
//! identity cannot be expressed in URDF and are rejected.

use armlab::tree::{JointType, RigidBodyTree};
use std::fmt::Write;

/// Why a tree cannot be written as URDF.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfExportError {
    /// URDF places the child link at the joint frame; this joint has a child-to-joint offset.
    #[error("joint {joint:?}: a child-to-joint transform other than identity has no URDF form")]
    ChildOffset {
        /// The joint.
        joint: String,
    },
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Roll and pitch (yaw 0) of a rotation taking the z axis onto the unit vector `d`: URDF
/// cylinders lie along z, and with `R = Rz(0) Ry(p) Rx(r)`,
/// `R z = (cos r sin p, -sin r, cos r cos p)`.
fn z_onto(d: &nalgebra::Vector3<f64>) -> (f64, f64) {
    ((-d.y).atan2(d.x.hypot(d.z)), d.x.atan2(d.z))
}

/// URDF XML for `tree`, named `robot_name`.
///
/// ```
/// let tree = armlab::robots::mover6().unwrap();
/// let xml = armlab_ros::urdf::to_urdf(&tree, "mover6").unwrap();
/// assert!(xml.contains(r#"<joint name="joint3" type="revolute">"#));
/// assert!(xml.contains(r#"<parent link="link2"/>"#));
/// ```
pub fn to_urdf(tree: &RigidBodyTree, robot_name: &str) -> Result<String, UrdfExportError> {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(out, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(out, r#"<robot name="{}">"#, xml_escape(robot_name));
    let _ = writeln!(out, r#"  <link name="{}"/>"#, xml_escape(tree.base_name()));
    let bodies = tree.bodies();
    for (i, body) in bodies.iter().enumerate() {
        let j = body.joint();
        if *j.child_to_joint() != armlab::spatial::Pose::identity() {
            return Err(UrdfExportError::ChildOffset {
                joint: j.name().to_string(),
            });
        }
        // A cylinder from this link's origin to its first child's joint origin.
        let children = tree.children_of(Some(i));
        let mut visual = String::new();
        if let Some(&c) = children.first() {
            let t = bodies[c].joint().joint_to_parent().translation.vector;
            let len = t.norm();
            if len > 1e-6 {
                let mid = t / 2.0;
                let (roll, pitch) = z_onto(&(t / len));
                let _ = write!(
                    visual,
                    "\n    <visual>\n      <origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} 0\"/>\n      <geometry><cylinder radius=\"0.025\" length=\"{len}\"/></geometry>\n    </visual>\n  ",
                    mid.x, mid.y, mid.z
                );
            }
        }
        if visual.is_empty() {
            let _ = writeln!(out, r#"  <link name="{}"/>"#, xml_escape(body.name()));
        } else {
            let _ = writeln!(
                out,
                r#"  <link name="{}">{visual}</link>"#,
                xml_escape(body.name())
            );
        }
        let kind = match j.joint_type() {
            JointType::Revolute if j.position_limits().iter().all(|l| l.is_infinite()) => {
                "continuous"
            }
            other => other.name(),
        };
        let parent = tree.parent_name(i);
        let p = j.joint_to_parent();
        let (r, pi, y) = p.rotation.euler_angles();
        let t = p.translation.vector;
        let _ = writeln!(
            out,
            r#"  <joint name="{}" type="{kind}">"#,
            xml_escape(j.name())
        );
        let _ = writeln!(out, r#"    <parent link="{}"/>"#, xml_escape(parent));
        let _ = writeln!(out, r#"    <child link="{}"/>"#, xml_escape(body.name()));
        let _ = writeln!(
            out,
            r#"    <origin xyz="{} {} {}" rpy="{r} {pi} {y}"/>"#,
            t.x, t.y, t.z
        );
        if let Some(a) = j.axis() {
            let _ = writeln!(out, r#"    <axis xyz="{} {} {}"/>"#, a.x, a.y, a.z);
        }
        if kind == "revolute" || kind == "prismatic" || kind == "continuous" {
            let [lo, hi] = j.position_limits();
            let vel = j.max_velocity.unwrap_or(0.0);
            let eff = j.max_effort.unwrap_or(0.0);
            if kind == "continuous" {
                let _ = writeln!(out, r#"    <limit effort="{eff}" velocity="{vel}"/>"#);
            } else {
                let _ = writeln!(
                    out,
                    r#"    <limit lower="{lo}" upper="{hi}" effort="{eff}" velocity="{vel}"/>"#
                );
            }
        }
        let _ = writeln!(out, "  </joint>");
    }
    let _ = writeln!(out, "</robot>");
    Ok(out)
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
        // The description tree has unbounded joints: continuous.
        let d = to_urdf(&armlab::robots::mover6_description().unwrap(), "m").unwrap();
        assert_eq!(d.matches(r#"type="continuous""#).count(), 6);
    }
}
