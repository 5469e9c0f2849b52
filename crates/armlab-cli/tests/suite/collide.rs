//! `armlab collide`: a two-link URDF with box collisions, an SRDF and a PlanningScene.

use crate::common::{fails, json};

const URDF: &str = r#"<robot name="two">
  <link name="base"><collision><origin xyz="0 0 -0.1"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.1 0.1"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.1 0.1"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#;

const SCENE: &str = "world:\n  collision_objects:\n    - id: ball\n      primitives: [{type: 2, dimensions: [0.1]}]\n      primitive_poses: [{position: {x: 1.5, y: 0.5, z: 0}}]\n";

#[test]
fn collide_reports_matlab_pairs_in_json() {
    let dir = std::env::temp_dir().join(format!("armlab-cli-collide-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("two.urdf");
    std::fs::write(&urdf, URDF).unwrap();
    let scene = dir.join("scene.yaml");
    std::fs::write(&scene, SCENE).unwrap();
    let (u, s) = (urdf.to_str().unwrap(), scene.to_str().unwrap());
    // Straight: l2 spans x in [1, 2] at y = 0; the ball at (1.5, 0.5) is 0.5 - 0.05 - 0.1 away.
    let v = json(&[
        "collide",
        u,
        "--scene",
        s,
        "--q",
        "0,0",
        "--exhaustive",
        "--json",
    ]);
    assert_eq!(v["names"], serde_json::json!(["l1", "l2", "ball", "base"]));
    assert_eq!(v["self_colliding"], false);
    assert_eq!(v["world_colliding"], false);
    let pair = |v: &serde_json::Value, a: u64, b: u64| {
        v["pairs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["a"] == a && p["b"] == b)
            .cloned()
    };
    let d = pair(&v, 1, 2).unwrap()["distance"].as_f64().unwrap();
    assert!((d - 0.35).abs() < 1e-7, "{d}");
    // base (3) and l2 (1) are checked (not parent and child); l1-l2 and base-l1 are skipped.
    assert!(pair(&v, 1, 3).is_some() && pair(&v, 0, 1).is_none() && pair(&v, 0, 3).is_none());
    // Turned by 45 degrees l2 points from (1, 0) straight through the ball's centre, 0.71 m
    // along it: colliding, distance null.
    let v = json(&["collide", u, "--scene", s, "--q", "0,0.7853982", "--json"]);
    assert_eq!(v["world_colliding"], true);
    assert!(pair(&v, 1, 2).unwrap()["distance"].is_null());
    // An SRDF disabling base-l2 removes that pair.
    let srdf = dir.join("two.srdf");
    std::fs::write(
        &srdf,
        r#"<robot name="two"><disable_collisions link1="base" link2="l2"/></robot>"#,
    )
    .unwrap();
    let v = json(&[
        "collide",
        u,
        "--srdf",
        srdf.to_str().unwrap(),
        "--q",
        "0,0",
        "--json",
    ]);
    assert!(pair(&v, 1, 2).is_none());
    // Errors are one line.
    std::fs::write(
        &srdf,
        r#"<robot name="two"><disable_collisions link1="base" link2="l9"/></robot>"#,
    )
    .unwrap();
    let e = fails(&["collide", u, "--srdf", srdf.to_str().unwrap()]);
    assert!(e.contains("names link 'l9'"), "{e}");
    let e = fails(&["collide", u, "--q", "0"]);
    assert!(e.starts_with("error: "), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
