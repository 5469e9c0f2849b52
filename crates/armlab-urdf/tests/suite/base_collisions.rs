//! The root link's collision elements (`RigidBodyTree::base_collisions`) survive an
//! import -> export -> import round trip.

use armlab::{Geometry, Shape};
use armlab_urdf::{import_str, to_urdf_string, ImportOptions};
use nalgebra::Matrix4;

const URDF: &str = r#"<robot name="rb">
  <link name="base">
    <collision name="plate">
      <origin xyz="0.1 -0.2 0.05" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.4 0.3 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.25"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="arm"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1"/>
  </joint>
</robot>"#;

/// The two collision elements as written above, by hand: a box turned by Rz(pi/2) (x -> y,
/// y -> -x) at (0.1, -0.2, 0.05), and an unturned cylinder at (0, 0, 0.25).
fn expected() -> Vec<(Option<&'static str>, Shape, Matrix4<f64>)> {
    #[rustfmt::skip]
    let box_pose = Matrix4::new(
        0.0, -1.0, 0.0, 0.1,
        1.0, 0.0, 0.0, -0.2,
        0.0, 0.0, 1.0, 0.05,
        0.0, 0.0, 0.0, 1.0,
    );
    let mut cyl_pose = Matrix4::identity();
    cyl_pose[(2, 3)] = 0.25;
    vec![
        (
            Some("plate"),
            Shape::Box {
                size: [0.4, 0.3, 0.1],
            },
            box_pose,
        ),
        (
            None,
            Shape::Cylinder {
                radius: 0.05,
                length: 0.5,
            },
            cyl_pose,
        ),
    ]
}

fn assert_matches(got: &[Geometry], what: &str) {
    let want = expected();
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for (g, (name, shape, pose)) in got.iter().zip(&want) {
        assert_eq!(g.name.as_deref(), *name, "{what}");
        assert_eq!(&g.shape, shape, "{what}");
        let d = (g.origin.to_homogeneous() - pose).abs().max();
        assert!(d < 1e-15, "{what}: origin off by {d}: {:?}", g.origin);
        assert!(g.material.is_none(), "{what}");
    }
}

#[test]
fn root_link_collisions_round_trip() {
    let opts = ImportOptions::default();
    let first = import_str(URDF, &opts).unwrap();
    assert_matches(&first.tree.base_collisions, "import");
    let ex = to_urdf_string(&first.tree, "rb");
    assert!(ex.warnings.is_empty(), "{:?}", ex.warnings);
    let second = import_str(&ex.urdf, &opts).unwrap();
    assert_matches(&second.tree.base_collisions, "import of the export");
    assert_eq!(second.tree.base_collisions, first.tree.base_collisions);
    // The child link's (empty) collisions are not given the base's.
    assert!(second.tree.bodies().iter().all(|b| b.collisions.is_empty()));
}
