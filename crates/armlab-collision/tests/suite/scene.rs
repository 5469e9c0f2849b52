//! PlanningScene YAML to world objects.

use armlab_collision::{world_from_scene, CollisionError, CollisionShape as S, World};
use nalgebra::{Point3, Vector3};

const SCENE: &str = r#"
world:
  collision_objects:
    - id: shelf
      header: {frame_id: base}
      pose:
        position: {x: 1.0, y: 0.0, z: 0.0}
        orientation: {x: 0, y: 0, z: 0.7071067811865476, w: 0.7071067811865476}
      primitives:
        - {type: 1, dimensions: [0.2, 0.4, 0.6]}
        - {type: 3, dimensions: [0.5, 0.1]}
      primitive_poses:
        - position: {x: 0.5, y: 0, z: 0}
        - position: {x: 0, y: 0, z: 1}
    - id: cup
      header: {frame_id: world}
      meshes:
        - vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
          triangles: [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
"#;

#[test]
fn objects_shapes_and_composed_poses() {
    let s = armlab_urdf::scene::parse_scene(SCENE, "s.yaml").unwrap();
    let w = world_from_scene(&s, "base").unwrap();
    assert_eq!(w.len(), 3);
    assert_eq!(w[0].name.as_deref(), Some("shelf/0"));
    assert_eq!(w[2].name.as_deref(), Some("cup"));
    assert_eq!(
        w[0].shape,
        S::Box {
            x: 0.2,
            y: 0.4,
            z: 0.6
        }
    );
    // MoveIt's cylinder dimensions are [height, radius].
    assert_eq!(
        w[1].shape,
        S::Cylinder {
            radius: 0.1,
            length: 0.5
        }
    );
    // The object turned 90 degrees about z at (1, 0, 0): the box's offset 0.5 along x lands
    // at (1, 0.5, 0).
    let c = w[0].pose * Point3::origin();
    assert!(
        (c.coords - Vector3::new(1.0, 0.5, 0.0)).norm() < 1e-12,
        "{c}"
    );
    assert!((w[0].pose.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert!(matches!(w[2].shape, S::Mesh { ref vertices } if vertices.len() == 4));
    assert_eq!(World::new(&w).unwrap().name(0), "shelf/0");
}

#[test]
fn frames_quaternions_and_cones_are_checked() {
    let other = SCENE.replace("frame_id: base", "frame_id: panda_hand");
    let s = armlab_urdf::scene::parse_scene(&other, "s.yaml").unwrap();
    let e = world_from_scene(&s, "base").unwrap_err();
    assert!(e.to_string().contains("frame_id 'panda_hand'"), "{e}");
    let q = SCENE.replace("w: 0.7071067811865476", "w: 3");
    let s = armlab_urdf::scene::parse_scene(&q, "s.yaml").unwrap();
    assert!(matches!(
        world_from_scene(&s, "base"),
        Err(CollisionError::BadPose { .. })
    ));
    let cone = SCENE.replace("{type: 3,", "{type: 4,");
    let s = armlab_urdf::scene::parse_scene(&cone, "s.yaml").unwrap();
    let e = world_from_scene(&s, "base").unwrap_err();
    assert!(e.to_string().contains("cone"), "{e}");
}
