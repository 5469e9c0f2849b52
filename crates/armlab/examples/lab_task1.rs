//! The lab's steps 1 to 4 in Rust: one body with a joint, a tree, the Task 1 arm built
//! iteratively, and the Task 2 transforms.
//!
//! Run with `cargo run -p armlab --example lab_task1`.

use armlab::spatial::{eul2tform, trvec2tform, EulerSequence};
use armlab::{Joint, JointType, RigidBody, RigidBodyTree};

fn main() -> Result<(), armlab::Error> {
    // Step 1: a body with a revolute joint at 45 degrees, placed 0.25 along x and y.
    let mut body1 = RigidBody::new("body1")?;
    let mut jnt1 = Joint::new("jnt1", JointType::Revolute)?;
    jnt1.set_home_position(45f64.to_radians())?;
    jnt1.set_fixed_transform(&trvec2tform([0.25, 0.25, 0.0]))?;
    body1.set_joint(jnt1);
    println!(
        "body1: mass {} kg, inertia {:?}, joint '{}' ({}), limits {:?}",
        body1.mass(),
        body1.inertia(),
        body1.joint().name(),
        body1.joint().joint_type(),
        body1.joint().position_limits()
    );

    // Step 2: a tree with base "base", gravity [0 0 0].
    let mut robot = RigidBodyTree::new("base")?;
    robot.add_body(body1, "base")?;

    // Task 1: three more revolute joints and a fixed end effector.
    let mut add = |name: &str, joint: &str, home_deg: f64, t, parent: &str| {
        let mut b = RigidBody::new(name)?;
        let mut j = Joint::new(joint, JointType::Revolute)?;
        j.set_home_position(f64::to_radians(home_deg))?;
        j.set_fixed_transform(&t)?;
        b.set_joint(j);
        robot.add_body(b, parent)
    };
    add("body2", "jnt2", 30.0, trvec2tform([1.0, 0.0, 0.0]), "body1")?;
    let t3 = trvec2tform([0.6, -0.1, 0.0])
        * eul2tform([(-90f64).to_radians(), 0.0, 0.0], EulerSequence::ZYX);
    add("body3", "jnt3", 0.0, t3, "body2")?;
    add("body4", "jnt4", 45.0, trvec2tform([1.0, 0.0, 0.0]), "body3")?;
    let mut ee = RigidBody::new("endeffector")?;
    ee.set_joint(Joint::fixed("endeffector_jnt")?);
    robot.add_body(ee, "body4")?;
    print!("{}", robot.details());
    // The same arm ships built in.
    assert_eq!(robot, armlab::robots::lab_task1()?);

    // Task 2: transforms at the home configuration.
    let model = robot.compile()?;
    let mut ws = model.workspace();
    let q = model.home_configuration();
    let a = model.get_transform(&mut ws, &q, "endeffector", None)?;
    let b = model.get_transform(&mut ws, &q, "endeffector", Some("body1"))?;
    println!("(a) base -> endeffector:{a}");
    println!("(b) body1 -> endeffector:{b}");

    // (d) the chain walked pair by pair.
    let names = ["base", "body1", "body2", "body3", "body4", "endeffector"];
    let mut walk = nalgebra::Matrix4::identity();
    for w in names.windows(2) {
        walk *= model.get_transform(&mut ws, &q, w[1], Some(w[0]))?;
    }
    println!(
        "(d) |product of pairwise - overall| = {:.2e}",
        (walk - a).abs().max()
    );
    Ok(())
}
