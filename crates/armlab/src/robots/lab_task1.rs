//! The lab's Task 1 arm, built exactly as the lab sheet describes, through the public API.

use crate::error::Result;
use crate::spatial::{eul2tform, trvec2tform, EulerSequence};
use crate::tree::{Joint, JointType, RigidBody, RigidBodyTree};

/// The Task 1 planar arm: revolute joints `jnt1`..`jnt4` (about Z, default limits `[-pi, pi]`)
/// moving bodies `body1`..`body4`, and a body `endeffector` on a fixed joint with identity offset
/// under `body4`. Home positions 45, 30, 0 and 45 degrees.
///
/// | joint | fixed transform from the parent |
/// |---|---|
/// | jnt1 | translation [0.25, 0.25, 0] |
/// | jnt2 | translation [1, 0, 0] |
/// | jnt3 | translation [0.6, -0.1, 0] times a rotation of -90 deg about Z |
/// | jnt4 | translation [1, 0, 0] |
pub fn lab_task1() -> Result<RigidBodyTree> {
    let mut tree = RigidBodyTree::new("base")?;
    let links = [
        (
            "body1",
            "jnt1",
            45.0,
            trvec2tform([0.25, 0.25, 0.0]),
            "base",
        ),
        ("body2", "jnt2", 30.0, trvec2tform([1.0, 0.0, 0.0]), "body1"),
        (
            "body3",
            "jnt3",
            0.0,
            trvec2tform([0.6, -0.1, 0.0])
                * eul2tform([(-90f64).to_radians(), 0.0, 0.0], EulerSequence::ZYX),
            "body2",
        ),
        ("body4", "jnt4", 45.0, trvec2tform([1.0, 0.0, 0.0]), "body3"),
    ];
    for (body_name, joint_name, home_deg, tform, parent) in links {
        let mut body = RigidBody::new(body_name)?;
        let mut jnt = Joint::new(joint_name, JointType::Revolute)?;
        jnt.set_home_position(f64::to_radians(home_deg))?;
        jnt.set_fixed_transform(&tform)?;
        body.set_joint(jnt);
        tree.add_body(body, parent)?;
    }
    let mut ee = RigidBody::new("endeffector")?;
    let mut fixed = Joint::fixed("endeffector_jnt")?;
    fixed.set_fixed_transform(&trvec2tform([0.0, 0.0, 0.0]))?;
    ee.set_joint(fixed);
    tree.add_body(ee, "body4")?;
    Ok(tree)
}
