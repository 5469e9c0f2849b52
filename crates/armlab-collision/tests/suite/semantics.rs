//! MATLAB's `checkCollision` layout and options, skipped pairs, SRDF pairs, attachment from
//! code, bad input.

use armlab::spatial::Pose;
use armlab::{Joint, JointType, RigidBody, RigidBodyTree};
use armlab_collision::{
    CollisionError, CollisionOptions, CollisionShape as S, GeometryModel, NoMeshes,
    SkippedSelfCollisions, Target, World, WorldObject,
};
use nalgebra::{Rotation3, Translation3};

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(Translation3::new(x, y, z), Rotation3::identity())
}

/// A planar 3R arm in the x-y plane: every link 1 m along x, joints about z, each link a bar
/// `[0, 1] x [-0.05, 0.05] x [-0.05, 0.05]` in its frame; the base a small box under the
/// first joint.
fn arm() -> (armlab::Model, GeometryModel) {
    let mut tree = RigidBodyTree::new("base").unwrap();
    let mut parent = "base".to_string();
    for i in 1..=3 {
        let mut b = RigidBody::new(format!("l{i}")).unwrap();
        let mut j = Joint::new(format!("j{i}"), JointType::Revolute).unwrap();
        let off = if i == 1 { 0.0 } else { 1.0 };
        j.set_fixed_transform(&armlab::spatial::trvec2tform([off, 0.0, 0.0]))
            .unwrap();
        b.set_joint(j);
        b.add_collision(armlab::Geometry::new(
            armlab::Shape::Box {
                size: [1.0, 0.1, 0.1],
            },
            at(0.5, 0.0, 0.0),
        ))
        .unwrap();
        tree.add_body(b, &parent).unwrap();
        parent = format!("l{i}");
    }
    tree.base_collisions.push(armlab::Geometry::new(
        armlab::Shape::Box {
            size: [0.2, 0.2, 0.2],
        },
        at(0.0, 0.0, -0.2),
    ));
    let model = tree.compile().unwrap();
    let gm = GeometryModel::new(&model, &NoMeshes).unwrap();
    (model, gm)
}

#[test]
fn parent_child_pairs_are_skipped_and_the_base_keeps_its_geometry() {
    let (_, gm) = arm();
    assert_eq!(gm.num_geometries(), 4);
    // Frames: 0 base, 1..3 links. Parent pairs (0,1), (1,2), (2,3) skipped.
    let pairs: Vec<_> = gm.self_pairs().collect();
    assert_eq!(pairs, vec![(0, 2), (0, 3), (1, 3)]);
    let mut gm2 = gm.clone();
    gm2.set_skipped_self_collisions(SkippedSelfCollisions::None);
    assert_eq!(gm2.self_pairs().count(), 6);
}

#[test]
fn matlab_layout_nan_inf_and_exhaustive() {
    let (_, mut gm) = arm();
    let mut gd = gm.data();
    // Folded back: link 3 lies on link 1 (q = [0, pi, pi]: l2 back along -x from x = 1, l3
    // forward again from x = 0).
    let pi = std::f64::consts::PI;
    let q = [0.0, pi, pi];
    // A ball at (0.5, 2, 0), 1.9 m from link 1's bar... and one far away at (10, 0, 0).
    let world = World::new(&[
        WorldObject::new(S::Sphere { radius: 0.1 }, at(0.5, 2.0, 0.0)),
        WorldObject::new(S::Sphere { radius: 0.1 }, at(0.5, 0.0, 0.0)),
    ])
    .unwrap();
    let opts = CollisionOptions {
        exhaustive: true,
        ..Default::default()
    };
    let st = gm.check_collision(&mut gd, &q, &world, &opts).unwrap();
    assert!(st.self_colliding && st.world_colliding);
    // Side: 3 bodies + 2 world + base = 6; base last.
    assert_eq!(gd.size(), 6);
    let n = 6;
    // Links 1 and 3 overlap: NaN, symmetric; NaN witness.
    assert!(gd.separation(0, 2).is_nan() && gd.separation(2, 0).is_nan());
    assert!(gd.witness(0, 2)[0].x.is_nan());
    // Parent-child and diagonal: infinite.
    assert_eq!(gd.separation(0, 1), f64::INFINITY);
    assert_eq!(gd.separation(1, 2), f64::INFINITY);
    assert_eq!(gd.separation(n - 1, 0), f64::INFINITY);
    for i in 0..n {
        assert_eq!(gd.separation(i, i), f64::INFINITY);
    }
    // World 0 (row 3) is 2 - 0.05 - 0.1 from links 1, 2, 3 (all lie along y = 0).
    for b in 0..3 {
        assert!(
            (gd.separation(b, 3) - 1.85).abs() < 1e-7,
            "{}",
            gd.separation(b, 3)
        );
    }
    // World 1 sits in links 1 and 3 (and in link 2, which lies on x in [0, 1] too).
    assert!(gd.separation(0, 4).is_nan());
    // The base (row 5) against world 1: base box [-0.1, 0.1]^2 x [-0.3, -0.1]; ball at
    // (0.5, 0, 0) r 0.1: the box corner edge (0.1, y, -0.1) is (0.4, 0.1) away -> sqrt 0.17 - 0.1.
    assert!((gd.separation(5, 4) - (0.17f64.sqrt() - 0.1)).abs() < 1e-7);
    // World objects are never checked against each other.
    assert_eq!(gd.separation(3, 4), f64::INFINITY);
    // The base against link 2 (0 and 2 are not parent and child): link 2 lies on y = 0 at
    // z in [-0.05, 0.05], the base box top at z = -0.1: 0.05.
    assert!((gd.separation(5, 1) - 0.05).abs() < 1e-7);

    // Exhaustive off: stops at the first collision (self pair (1, 3) comes after (0, 2) and
    // (0, 3)), so the world columns stay infinite and the world boolean false.
    let st = gm
        .check_collision(&mut gd, &q, &world, &CollisionOptions::default())
        .unwrap();
    assert!(st.self_colliding && !st.world_colliding);
    assert_eq!(st.first, Some((1, Target::Frame(3))));
    assert!(gd.separation(0, 2).is_nan());
    assert_eq!(gd.separation(0, 4), f64::INFINITY);

    // IgnoreSelfCollision: the self entries stay infinite.
    let st = gm
        .check_collision(
            &mut gd,
            &q,
            &world,
            &CollisionOptions {
                ignore_self: true,
                exhaustive: true,
                margin: 0.0,
            },
        )
        .unwrap();
    assert!(!st.self_colliding && st.world_colliding);
    assert_eq!(gd.separation(0, 2), f64::INFINITY);
    assert!(gd.separation(0, 4).is_nan());

    // The fast check agrees.
    assert!(
        gm.collides(&mut gd, &q, &world, &opts)
            .unwrap()
            .self_colliding
    );
    let straight = [0.0, 0.0, 0.0];
    let empty = World::empty();
    assert!(!gm
        .collides(&mut gd, &straight, &empty, &opts)
        .unwrap()
        .any());

    // An allowed pair is skipped.
    gm.allow_pair("l1", "l3", "test").unwrap();
    let st = gm.check_collision(&mut gd, &q, &empty, &opts).unwrap();
    assert!(!st.self_colliding);
    assert_eq!(gd.separation(0, 2), f64::INFINITY);
}

#[test]
fn srdf_pairs_and_unknown_links() {
    let (_, mut gm) = arm();
    let srdf = armlab_urdf::srdf::parse_srdf(
        r#"<robot name="a">
  <disable_collisions link1="l1" link2="l3" reason="Never"/>
  <disable_collisions link1="base" link2="l2" reason="Never"/>
  <enable_collisions link1="l2" link2="base"/>
</robot>"#,
        "a.srdf",
    )
    .unwrap();
    gm.apply_srdf(&srdf).unwrap();
    let pairs: Vec<_> = gm.self_pairs().collect();
    // (1, 3) disabled; (0, 2) re-enabled.
    assert_eq!(pairs, vec![(0, 2), (0, 3)]);
    let bad = armlab_urdf::srdf::parse_srdf(
        "<robot>\n <disable_collisions link1=\"l1\" link2=\"hand\"/>\n</robot>",
        "b.srdf",
    )
    .unwrap();
    let e = gm.apply_srdf(&bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "b.srdf:2:2: <disable_collisions> names link 'hand', which the robot does not have"
    );
}

#[test]
fn attachment_from_code_and_clearing() {
    let (_, mut gm) = arm();
    let mut gd = gm.data();
    let q = [0.0, 0.0, 0.0];
    // A ball held 0.3 m above link 3's tip.
    let world = World::new(&[WorldObject::new(
        S::Sphere { radius: 0.1 },
        at(3.0, 0.0, 0.5),
    )])
    .unwrap();
    let opts = CollisionOptions::default();
    assert!(!gm.collides(&mut gd, &q, &world, &opts).unwrap().any());
    gm.add_collision(
        "l3",
        S::Capsule {
            radius: 0.05,
            length: 0.4,
        },
        at(1.0, 0.0, 0.2),
    )
    .unwrap();
    let mut gd = gm.data();
    let st = gm.collides(&mut gd, &q, &world, &opts).unwrap();
    assert_eq!(st.first, Some((3, Target::World(0))));
    gm.clear_collision("l3").unwrap();
    let mut gd = gm.data();
    assert!(!gm.collides(&mut gd, &q, &world, &opts).unwrap().any());
    assert!(matches!(
        gm.add_collision("nope", S::Sphere { radius: 1.0 }, at(0., 0., 0.)),
        Err(CollisionError::UnknownLink { .. })
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    let (_, mut gm) = arm();
    let nan_pose = at(f64::NAN, 0.0, 0.0);
    let e = World::new(&[WorldObject::new(S::Sphere { radius: 0.1 }, nan_pose)]).unwrap_err();
    assert!(matches!(e, CollisionError::BadPose { .. }), "{e}");
    assert!(e.to_string().starts_with("world object 0"), "{e}");
    let skew = Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
            1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        )),
    );
    assert!(matches!(
        gm.add_collision("l1", S::Sphere { radius: 0.1 }, skew),
        Err(CollisionError::BadPose { .. })
    ));
    let e = gm
        .add_collision(
            "l2",
            S::Box {
                x: 0.1,
                y: -1.0,
                z: 0.1,
            },
            at(0., 0., 0.),
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "body 'l2' collision 1: box sides [0.1 -1 0.1] must be positive and at most 1000000 m"
    );
    let e = World::new(&[WorldObject::new(
        S::Mesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]],
        },
        at(0., 0., 0.),
    )])
    .unwrap_err();
    assert!(matches!(e, CollisionError::BadMesh { .. }), "{e}");
    let mut gd = gm.data();
    let w = World::empty();
    let o = CollisionOptions::default();
    assert!(gm.collides(&mut gd, &[0.0], &w, &o).is_err());
    assert!(gm.collides(&mut gd, &[0.0, f64::NAN, 0.0], &w, &o).is_err());
    let neg = CollisionOptions { margin: -1.0, ..o };
    assert!(matches!(
        gm.collides(&mut gd, &[0.0; 3], &w, &neg),
        Err(CollisionError::BadArgument { .. })
    ));
    // A mesh without a loader names the body and the file.
    let mut tree = RigidBodyTree::new("base").unwrap();
    let mut b = RigidBody::new("m").unwrap();
    b.add_collision(armlab::Geometry::new(
        armlab::Shape::Mesh {
            filename: "package://x/m.stl".into(),
            resolved: None,
            scale: [1.0; 3],
        },
        at(0., 0., 0.),
    ))
    .unwrap();
    tree.add_body(b, "base").unwrap();
    let e = GeometryModel::new(&tree.compile().unwrap(), &NoMeshes).unwrap_err();
    assert!(
        e.to_string()
            .contains("body 'm' collision 0 (package://x/m.stl)"),
        "{e}"
    );
}

#[test]
fn margin_counts_near_pairs_as_colliding() {
    let (_, gm) = arm();
    let mut gd = gm.data();
    // 0.1 from link 1's top face (z = 0.05).
    let world = World::new(&[WorldObject::new(
        S::Sphere { radius: 0.1 },
        at(0.5, 0.0, 0.25),
    )])
    .unwrap();
    let q = [0.0, 0.0, 0.0];
    let m = |margin| CollisionOptions {
        margin,
        ..Default::default()
    };
    assert!(!gm.collides(&mut gd, &q, &world, &m(0.09)).unwrap().any());
    assert!(
        gm.collides(&mut gd, &q, &world, &m(0.11))
            .unwrap()
            .world_colliding
    );
}
