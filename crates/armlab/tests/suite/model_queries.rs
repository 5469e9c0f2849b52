//! Model queries that front ends use to pick defaults: the tool end.

use armlab::{robots, Joint, JointType, RigidBody, RigidBodyTree};

fn body(tree: &mut RigidBodyTree, name: &str, jt: JointType, parent: &str) {
    let mut b = RigidBody::new(name).unwrap();
    b.set_joint(Joint::new(format!("j_{name}"), jt).unwrap());
    tree.add_body(b, parent).unwrap();
}

#[test]
fn the_tool_end_of_the_mover6_is_link6() {
    let m = robots::mover6().unwrap().compile().unwrap();
    let f = m.tool_body().unwrap();
    assert_eq!(m.frame_name(f), "link6");
}

#[test]
fn the_tool_end_is_the_end_of_the_longest_moving_chain_not_the_last_body() {
    // base -> a (rev) -> b (rev) -> tool (fixed); base -> side (prismatic);
    // base -> world_marker (fixed), added last: the last body, but no joint moves it.
    let mut t = RigidBodyTree::new("base").unwrap();
    body(&mut t, "a", JointType::Revolute, "base");
    body(&mut t, "b", JointType::Revolute, "a");
    body(&mut t, "side", JointType::Prismatic, "base");
    body(&mut t, "tool", JointType::Fixed, "b");
    body(&mut t, "world_marker", JointType::Fixed, "base");
    let m = t.compile().unwrap();
    assert_eq!(m.frame_name(m.last_body().unwrap()), "world_marker");
    // Two moving joints above "b" and "tool"; "tool" is one frame deeper.
    assert_eq!(m.frame_name(m.tool_body().unwrap()), "tool");
}

#[test]
fn with_no_moving_joint_the_tool_end_is_the_deepest_body() {
    let mut t = RigidBodyTree::new("base").unwrap();
    body(&mut t, "a", JointType::Fixed, "base");
    body(&mut t, "b", JointType::Fixed, "a");
    body(&mut t, "c", JointType::Fixed, "base");
    let m = t.compile().unwrap();
    assert_eq!(m.frame_name(m.tool_body().unwrap()), "b");
    let empty = RigidBodyTree::new("base").unwrap().compile().unwrap();
    assert!(empty.tool_body().is_none());
}
