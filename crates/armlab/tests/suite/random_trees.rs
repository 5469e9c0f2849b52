//! Identities on random trees (proptest): branched trees of revolute, prismatic and fixed
//! joints with arbitrary axes, placements and DH parameters.
//!
//! - the fast FK equals the product of each joint's `JointToParent * J(q) * ChildToJoint` along
//!   the path (an independent, straightforward evaluation), placements rotated about the
//!   joint's own principal axis included;
//! - `T(a <- b) * T(b <- c) = T(a <- c)` and `T(a <- b) = inv(T(b <- a))` for any frames;
//! - the Jacobian equals finite differences of FK.

use armlab::spatial::{pose_from_xyz_rpy, Pose};
use armlab::{DhParams, Joint, JointType, Mimic, Model, RigidBody, RigidBodyTree};
use proptest::prelude::*;

use crate::common;

#[derive(Debug, Clone)]
struct BodySpec {
    parent: usize,
    kind: u8,
    axis: [f64; 3],
    xyz: [f64; 3],
    rpy: [f64; 3],
    dh: Option<[f64; 4]>,
    mimic: bool,
}

fn body_spec() -> impl Strategy<Value = BodySpec> {
    let v3 = |r: f64| prop::array::uniform3(-r..r);
    (
        any::<prop::sample::Index>(),
        0u8..4,
        prop::array::uniform3(-1.0f64..1.0).prop_filter("non-zero axis", |a| {
            a.iter().map(|v| v * v).sum::<f64>() > 1e-3
        }),
        v3(1.0),
        v3(3.2),
        prop::option::of(prop::array::uniform4(-1.5f64..1.5)),
        prop::bool::weighted(0.15),
    )
        .prop_map(|(p, kind, axis, xyz, rpy, dh, mimic)| BodySpec {
            parent: p.index(usize::MAX),
            kind,
            axis,
            xyz,
            rpy,
            dh,
            mimic,
        })
}

fn build(specs: &[BodySpec]) -> RigidBodyTree {
    let mut tree = RigidBodyTree::new("base").unwrap();
    let mut moving: Vec<String> = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        let parent = if i == 0 {
            "base".to_string()
        } else {
            match s.parent % (i + 1) {
                0 => "base".to_string(),
                k => format!("b{}", k - 1),
            }
        };
        let kind = match s.kind {
            0 => JointType::Fixed,
            1 => JointType::Prismatic,
            _ => JointType::Revolute,
        };
        let mut j = Joint::new(format!("j{i}"), kind).unwrap();
        if kind != JointType::Fixed {
            // Principal axes half the time, to exercise both FK paths.
            let axis = if s.kind == 3 {
                let mut a = [0.0; 3];
                a[s.parent % 3] = if s.axis[0] < 0.0 { -1.0 } else { 1.0 };
                a
            } else {
                s.axis
            };
            j.set_axis(axis).unwrap();
        }
        match s.dh {
            Some(p) if s.xyz[0] < 0.0 => j.set_fixed_transform_dh(DhParams::new(p)).unwrap(),
            Some(p) => j.set_fixed_transform_mdh(DhParams::new(p)).unwrap(),
            // A placement rotated about the joint's own principal axis now and then, which
            // the compiled FK folds into the joint angle.
            None if s.kind == 3 && s.xyz[1] < 0.0 => {
                let mut rpy = [0.0; 3];
                rpy[s.parent % 3] = s.rpy[0];
                j.set_transforms(pose_from_xyz_rpy(s.xyz, rpy), Pose::identity())
            }
            None => j.set_transforms(pose_from_xyz_rpy(s.xyz, s.rpy), Pose::identity()),
        }
        if s.mimic && kind != JointType::Fixed && !moving.is_empty() {
            j.set_mimic(Some(Mimic {
                joint: moving[0].clone(),
                multiplier: s.axis[1] * 2.0,
                offset: s.axis[2],
            }))
            .unwrap();
        } else if kind != JointType::Fixed {
            moving.push(j.name().to_string());
        }
        let mut b = RigidBody::new(format!("b{i}")).unwrap();
        b.set_joint(j);
        tree.add_body(b, &parent).unwrap();
    }
    tree
}

/// FK by the plain definition, walking from the base, joint values resolved by name.
fn slow_fk(tree: &RigidBodyTree, model: &Model, q: &[f64]) -> Vec<Pose> {
    let mut out = vec![Pose::identity()];
    for (i, b) in tree.bodies().iter().enumerate() {
        let j = b.joint();
        let value = if let Some(m) = j.mimic() {
            m.multiplier * q[model.joint_index(&m.joint).unwrap()] + m.offset
        } else if j.joint_type() == JointType::Fixed {
            0.0
        } else {
            q[model.joint_index(j.name()).unwrap()]
        };
        let parent = tree.parent_index(i).map_or(0, |p| p + 1);
        let pose = out[parent] * j.transform(value);
        out.push(pose);
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn fk_matches_the_definition_and_transforms_compose(
        specs in prop::collection::vec(body_spec(), 1..9),
        seed in any::<u64>(),
    ) {
        let tree = build(&specs);
        let model = tree.compile().unwrap();
        let q = model.random_configuration_seeded(seed);
        let mut ws = model.workspace();
        let slow = slow_fk(&tree, &model, &q);
        let kin = model.forward_kinematics(&mut ws, &q).unwrap();
        for (f, want) in slow.iter().enumerate() {
            let got = kin.poses()[f];
            let d = (got.to_homogeneous() - want.to_homogeneous()).abs().max();
            prop_assert!(d < 1e-12, "frame {f}: {d}");
        }
        let n = model.num_frames();
        let fr = |i: usize| model.frame(&model.frame_names()[i % n]).unwrap();
        let (a, b, c) = (fr(seed as usize), fr((seed >> 8) as usize), fr((seed >> 16) as usize));
        let ab = kin.transform(b, a).to_homogeneous();
        let bc = kin.transform(c, b).to_homogeneous();
        let ac = kin.transform(c, a).to_homogeneous();
        prop_assert!((ab * bc - ac).abs().max() < 1e-12);
        let ba = kin.transform(a, b).to_homogeneous();
        prop_assert!((ab * ba - nalgebra::Matrix4::identity()).abs().max() < 1e-12);
        // Joint axes by the definition: the joint frame is parent * JointToParent, the axis is
        // fixed in it.
        for (i, body) in tree.bodies().iter().enumerate() {
            let j = body.joint();
            let parent = tree.parent_index(i).map_or(0, |p| p + 1);
            let joint_frame = slow[parent] * j.joint_to_parent();
            let (axis, origin) = kin.joint_axis_world(model.frame(body.name()).unwrap());
            let want = j.axis().map_or(nalgebra::Vector3::zeros(), |a| joint_frame.rotation * a);
            prop_assert!((axis - want).norm() < 1e-12, "{}: {axis} vs {want}", j.name());
            if j.axis().is_some() {
                // The origin moves along a prismatic axis; a revolute joint's does not move.
                let o0 = joint_frame.translation.vector;
                let off = (origin - o0).cross(&want).norm();
                prop_assert!(off < 1e-12, "{}: origin off the axis by {off}", j.name());
            }
        }
    }

    #[test]
    fn jacobian_matches_finite_differences_on_random_trees(
        specs in prop::collection::vec(body_spec(), 1..8),
        seed in any::<u64>(),
    ) {
        let tree = build(&specs);
        let model = tree.compile().unwrap();
        let q = model.random_configuration_seeded(seed);
        let last = model.frame_names().last().unwrap().clone();
        let fd = common::fd_jacobian(&model, &q, &last);
        let j = model.geometric_jacobian(&mut model.workspace(), &q, &last).unwrap();
        let d = (&j - &fd).abs().max();
        prop_assert!(d < 1e-6, "|J - FD| = {d}");
    }
}
