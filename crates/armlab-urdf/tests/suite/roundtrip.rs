//! Import/export round trips, the shipped Mover6 URDF against the built-in geometry, mimic
//! joints, inertia about the body origin, and mesh loading.

use armlab::spatial::{pose_from_xyz_rpy, Pose};
use armlab::{JacobianFrame, Joint, JointType, Model, RigidBody, RigidBodyTree, Shape};
use armlab_urdf::{import_file, import_str, load_shape, to_urdf_string, ImportOptions, SearchPath};
use std::path::PathBuf;

fn opts() -> ImportOptions {
    ImportOptions::default()
}

fn repo_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// Max difference of every frame's pose (matched by name) and of every body's base-frame
/// Jacobian over `n` seeded random configurations of `a`, fed to `b` by joint name.
fn fk_difference(a: &Model, b: &Model, n: u64) -> f64 {
    assert_eq!(a.config_joint_names(), b.config_joint_names());
    let mut wa = a.workspace();
    let mut wb = b.workspace();
    let mut worst: f64 = 0.0;
    for seed in 0..n {
        let q = a.random_configuration_seeded(seed);
        let mut ka = a.forward_kinematics(&mut wa, &q).unwrap();
        let mut kb = b.forward_kinematics(&mut wb, &q).unwrap();
        for name in a.frame_names() {
            let (fa, fb) = (a.frame(name).unwrap(), b.frame(name).unwrap());
            let d = (ka.pose(fa).to_homogeneous() - kb.pose(fb).to_homogeneous())
                .abs()
                .max();
            worst = worst.max(d);
            let ja = ka.jacobian(fa, JacobianFrame::Base).clone();
            let jb = kb.jacobian(fb, JacobianFrame::Base).clone();
            worst = worst.max((ja - jb).abs().max());
        }
    }
    worst
}

#[test]
fn shipped_mover6_urdf_is_the_builtin_geometry() {
    let imp = import_file(repo_file("robots/mover6.urdf"), &opts()).unwrap();
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    assert_eq!(imp.robot.name, "CPRMover6");
    let urdf = imp.tree.compile().unwrap();
    let desc = armlab::robots::mover6_description()
        .unwrap()
        .compile()
        .unwrap();
    // Same frames in the same order, same FK and Jacobians everywhere.
    assert_eq!(urdf.frame_names(), desc.frame_names());
    assert!(fk_difference(&desc, &urdf, 50) < 1e-15);
    // Continuous joints: unbounded, with the URDF's velocity and effort.
    assert!(urdf.lower_limits().iter().all(|v| *v == f64::NEG_INFINITY));
    assert!(urdf.upper_limits().iter().all(|v| *v == f64::INFINITY));
    assert!(urdf.max_velocities().iter().all(|v| *v == Some(30.0)));
    for b in imp.tree.bodies() {
        assert_eq!(b.joint().max_effort, Some(100.0));
    }
    // The built-in `mover6` has the same geometry but the driver's limits (joint 1: +-130 deg).
    let driver = armlab::robots::mover6().unwrap().compile().unwrap();
    assert!(fk_difference(&driver, &urdf, 50) < 1e-15);
    assert!((driver.upper_limits()[0] - 130f64.to_radians()).abs() < 1e-15);
}

#[test]
fn builtin_mover6_export_import_keeps_limits_and_fk() {
    let tree = armlab::robots::mover6().unwrap();
    let ex = to_urdf_string(&tree, "mover6");
    assert!(ex.warnings.is_empty());
    let back = import_str(&ex.urdf, &opts()).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    let (a, b) = (tree.compile().unwrap(), back.tree.compile().unwrap());
    assert_eq!(a.lower_limits(), b.lower_limits());
    assert_eq!(a.upper_limits(), b.upper_limits());
    assert_eq!(a.max_velocities(), b.max_velocities());
    assert!(fk_difference(&a, &b, 50) < 1e-14);
    // The description (continuous) exports as continuous.
    let ex = to_urdf_string(&armlab::robots::mover6_description().unwrap(), "m");
    assert_eq!(ex.urdf.matches("type=\"continuous\"").count(), 6);
}

/// A robot that uses every URDF feature armlab keeps.
const RICH: &str = r#"<?xml version="1.0"?>
<robot name="rich">
  <material name="blue"><color rgba="0 0 0.8 1"/></material>
  <link name="base">
    <visual><geometry><cylinder radius="0.1" length="0.2"/></geometry><material name="blue"/></visual>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 -0.2 0.3" rpy="0.4 -0.5 0.6"/>
      <mass value="2.5"/>
      <inertia ixx="0.3" ixy="0.01" ixz="-0.02" iyy="0.4" iyz="0.03" izz="0.5"/>
    </inertial>
    <visual name="shell">
      <origin xyz="0 0 0.1" rpy="0 1 0"/>
      <geometry><box size="0.1 0.2 0.3"/></geometry>
      <material name="inline"><color rgba="0.1 0.2 0.3 0.4"/><texture filename="tex.png"/></material>
    </visual>
    <collision><origin xyz="0.05 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="l2">
    <visual><geometry><mesh filename="package://p/m.stl" scale="0.001 0.002 0.003"/></geometry></visual>
  </link>
  <link name="l3"/>
  <link name="l4"/>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/>
    <parent link="base"/><child link="l1"/>
    <axis xyz="1 1 0"/>
    <limit lower="-1.5" upper="2" effort="10" velocity="3"/>
  </joint>
  <joint name="j2" type="prismatic">
    <origin xyz="0.3 0 0" rpy="-1 0 2"/>
    <parent link="l1"/><child link="l2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" effort="5" velocity="0.5"/>
  </joint>
  <joint name="j3" type="continuous">
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <parent link="l2"/><child link="l3"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <joint name="j4" type="revolute">
    <origin xyz="0 0 0.1" rpy="3 0 0"/>
    <parent link="l3"/><child link="l4"/>
    <axis xyz="0.2 0.3 0.4"/>
    <limit upper="0.5" effort="1" velocity="1"/>
    <mimic joint="j3" multiplier="-0.5" offset="0.25"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0.05" rpy="0 1.5707963267948966 0"/>
    <parent link="l4"/><child link="tool"/>
  </joint>
</robot>
"#;

fn assert_same_trees(a: &RigidBodyTree, b: &RigidBodyTree) {
    assert_eq!(a.base_name(), b.base_name());
    assert_eq!(a.body_names(), b.body_names());
    assert_eq!(a.base_visuals, b.base_visuals);
    for (x, y) in a.bodies().iter().zip(b.bodies()) {
        let (jx, jy) = (x.joint(), y.joint());
        assert_eq!(jx.name(), jy.name());
        assert_eq!(jx.joint_type(), jy.joint_type());
        assert_eq!(jx.position_limits(), jy.position_limits());
        assert_eq!(jx.max_velocity, jy.max_velocity);
        assert_eq!(jx.max_effort, jy.max_effort);
        assert_eq!(jx.mimic(), jy.mimic());
        // The importer normalises the axis again: equal up to the last bit.
        match (jx.axis(), jy.axis()) {
            (Some(u), Some(v)) => assert!((u - v).abs().max() < 1e-15),
            (u, v) => assert_eq!(u, v),
        }
        assert_eq!(x.mass(), y.mass(), "{}", x.name());
        assert!((x.center_of_mass() - y.center_of_mass()).abs().max() < 1e-15);
        for (u, v) in x.inertia().iter().zip(y.inertia()) {
            assert!(
                (u - v).abs() < 1e-14,
                "{}: {:?} vs {:?}",
                x.name(),
                x.inertia(),
                y.inertia()
            );
        }
        for (gx, gy) in [(&x.visuals, &y.visuals), (&x.collisions, &y.collisions)] {
            assert_eq!(gx.len(), gy.len());
            for (g, h) in gx.iter().zip(gy.iter()) {
                assert_eq!(g.name, h.name);
                assert_eq!(g.shape, h.shape);
                assert_eq!(g.material, h.material);
                let d = (g.origin.to_homogeneous() - h.origin.to_homogeneous())
                    .abs()
                    .max();
                assert!(d < 1e-15);
            }
        }
    }
}

#[test]
fn rich_robot_imports_as_written() {
    let imp = import_str(RICH, &opts()).unwrap();
    let t = &imp.tree;
    assert_eq!(t.base_name(), "base");
    // The named material is resolved from the top-level definition.
    let bm = t.base_visuals[0].material.as_ref().unwrap();
    assert_eq!(
        (bm.name.as_str(), bm.rgba),
        ("blue", Some([0.0, 0.0, 0.8, 1.0]))
    );
    let l1 = t.body("l1").unwrap();
    assert_eq!(l1.visuals[0].name.as_deref(), Some("shell"));
    assert_eq!(
        l1.visuals[0].material.as_ref().unwrap().texture.as_deref(),
        Some("tex.png")
    );
    assert_eq!(l1.collisions[0].shape, Shape::Sphere { radius: 0.07 });
    // The axis is normalised.
    let a = l1.joint().axis().unwrap();
    let r = 0.5f64.sqrt();
    assert!((a - nalgebra::Vector3::new(r, r, 0.0)).norm() < 1e-15);
    let j2 = t.body("l2").unwrap().joint();
    assert_eq!(j2.position_limits(), [-0.1, f64::INFINITY]);
    assert_eq!(j2.joint_type(), JointType::Prismatic);
    let j3 = t.body("l3").unwrap().joint();
    assert_eq!(j3.position_limits(), [f64::NEG_INFINITY, f64::INFINITY]);
    let m = t.body("l4").unwrap().joint().mimic().unwrap();
    assert_eq!(
        (m.joint.as_str(), m.multiplier, m.offset),
        ("j3", -0.5, 0.25)
    );
    match &t.body("l2").unwrap().visuals[0].shape {
        Shape::Mesh {
            filename,
            resolved,
            scale,
        } => {
            assert_eq!(filename, "package://p/m.stl");
            assert!(resolved.is_none());
            assert_eq!(*scale, [0.001, 0.002, 0.003]);
        }
        s => panic!("{s:?}"),
    }
    // Mimic joints take no configuration entry.
    assert_eq!(
        t.compile().unwrap().config_joint_names(),
        vec!["j1", "j2", "j3"]
    );
}

#[test]
fn rich_robot_export_import_round_trip() {
    let first = import_str(RICH, &opts()).unwrap();
    let ex = to_urdf_string(&first.tree, "rich");
    assert!(ex.warnings.is_empty(), "{:?}", ex.warnings);
    let second = import_str(&ex.urdf, &opts()).unwrap();
    assert_same_trees(&first.tree, &second.tree);
    let (a, b) = (
        first.tree.compile().unwrap(),
        second.tree.compile().unwrap(),
    );
    assert!(fk_difference(&a, &b, 100) < 1e-14);
    // A second round trip stays as close (rpy and axis normalisation round in the last bit).
    let third = import_str(&to_urdf_string(&second.tree, "rich").urdf, &opts()).unwrap();
    assert_same_trees(&first.tree, &third.tree);
}

#[test]
fn inertia_is_shifted_to_the_body_origin() {
    // I_com = diag(1, 2, 3) in a frame turned by Ry(pi/2) (x -> -z, z -> x), so in body axes it
    // is diag(3, 2, 1); a mass of 2 at c = (0, 0, 1) adds m (|c|^2 I - c c^T) = diag(2, 2, 0).
    // About the body origin: diag(5, 4, 1), no products.
    let urdf = r#"<robot name="i"><link name="a"/><link name="b"><inertial>
        <origin xyz="0 0 1" rpy="0 1.5707963267948966 0"/><mass value="2"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let t = import_str(urdf, &opts()).unwrap().tree;
    let b = t.body("b").unwrap();
    let want = [5.0, 4.0, 1.0, 0.0, 0.0, 0.0];
    for (g, w) in b.inertia().iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{:?}", b.inertia());
    }
    assert_eq!(b.mass(), 2.0);
    assert_eq!(b.center_of_mass(), nalgebra::Vector3::new(0.0, 0.0, 1.0));
}

#[test]
fn mimic_joint_follows_in_fk_and_jacobian() {
    // j2 = 2 * j1 + 0.1. The same robot without <mimic>, fed q2 = 2 q1 + 0.1 by hand, is the
    // reference: poses equal, and the mimic robot's Jacobian column is J1 + 2 J2.
    let body = |mimic: &str| {
        format!(
            r#"<robot name="m"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
              <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
              <origin xyz="0.4 0 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-9" upper="9" effort="1" velocity="1"/>{mimic}</joint>
            </robot>"#
        )
    };
    let with = import_str(
        &body(r#"<mimic joint="j1" multiplier="2" offset="0.1"/>"#),
        &opts(),
    )
    .unwrap()
    .tree
    .compile()
    .unwrap();
    let without = import_str(&body(""), &opts())
        .unwrap()
        .tree
        .compile()
        .unwrap();
    assert_eq!(with.nq(), 1);
    assert_eq!(without.nq(), 2);
    let (mut w1, mut w2) = (with.workspace(), without.workspace());
    for k in 0..20 {
        let q1 = -1.9 + 0.2 * k as f64;
        let mut ka = with.forward_kinematics(&mut w1, &[q1]).unwrap();
        let mut kb = without
            .forward_kinematics(&mut w2, &[q1, 2.0 * q1 + 0.1])
            .unwrap();
        let c = with.frame("c").unwrap();
        let d = (ka.pose(c).to_homogeneous() - kb.pose(c).to_homogeneous())
            .abs()
            .max();
        assert!(d < 1e-15);
        let ja = ka.jacobian(c, JacobianFrame::Base).clone();
        let jb = kb.jacobian(c, JacobianFrame::Base).clone();
        let expect = jb.column(0) + jb.column(1) * 2.0;
        assert!((ja.column(0) - expect).abs().max() < 1e-15);
    }
}

#[test]
fn tree_with_child_to_joint_and_home_exports_with_an_extra_link() {
    // A DH-style joint: ChildToJoint is not the identity.
    let mut tree = RigidBodyTree::new("base").unwrap();
    let mut b = RigidBody::new("b1").unwrap();
    let mut j = Joint::revolute("j1", [0.0, 0.0, 1.0]).unwrap();
    j.set_transforms(
        pose_from_xyz_rpy([0.0, 0.0, 0.1], [0.0; 3]),
        pose_from_xyz_rpy([0.3, 0.0, 0.2], [0.5, 0.0, 0.0]),
    );
    j.set_home_position(0.5).unwrap();
    b.set_joint(j);
    tree.add_body(b, "base").unwrap();
    let mut b2 = RigidBody::new("b2").unwrap();
    b2.set_joint(Joint::prismatic("j2", [1.0, 0.0, 0.0]).unwrap());
    tree.add_body(b2, "b1").unwrap();
    let ex = to_urdf_string(&tree, "dh");
    assert_eq!(ex.warnings.len(), 2, "{:?}", ex.warnings);
    assert!(ex.warnings[0].contains("b1_joint_frame"));
    assert!(ex.warnings[1].contains("home position 0.5"));
    let back = import_str(&ex.urdf, &opts()).unwrap().tree;
    assert_eq!(back.body_names(), vec!["b1_joint_frame", "b1", "b2"]);
    let (a, b) = (tree.compile().unwrap(), back.compile().unwrap());
    assert_eq!(a.config_joint_names(), b.config_joint_names());
    let (mut wa, mut wb) = (a.workspace(), b.workspace());
    for seed in 0..20 {
        let q = a.random_configuration_seeded(seed);
        let ka = a.forward_kinematics(&mut wa, &q).unwrap();
        let kb = b.forward_kinematics(&mut wb, &q).unwrap();
        for name in ["b1", "b2"] {
            let d = ka.pose(a.frame(name).unwrap()).to_homogeneous()
                - kb.pose(b.frame(name).unwrap()).to_homogeneous();
            assert!(d.abs().max() < 1e-14);
        }
    }
}

#[test]
fn builtin_lab_task1_round_trip() {
    let tree = armlab::robots::lab_task1().unwrap();
    let ex = to_urdf_string(&tree, "lab-task1");
    let back = import_str(&ex.urdf, &opts()).unwrap().tree;
    let (a, b) = (tree.compile().unwrap(), back.compile().unwrap());
    assert_eq!(a.lower_limits(), b.lower_limits());
    assert!(fk_difference(&a, &b, 30) < 1e-14);
    assert_eq!(
        Pose::identity(),
        *back
            .body(back.body_names()[0])
            .unwrap()
            .joint()
            .child_to_joint()
    );
}

const TRI_DAE: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-pos">
          <float_array id="tri-pos-array" count="9">0 0 0 1 0 0 0 1 0</float_array>
          <technique_common>
            <accessor source="#tri-pos-array" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene">
      <node id="n"><instance_geometry url="#tri"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
"##;

#[test]
fn meshes_resolve_and_load_with_scale() {
    let dir = std::env::temp_dir().join(format!("armlab-urdf-mesh-{}", std::process::id()));
    let pkg = dir.join("share/tetra_pkg");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(pkg.join("package.xml"), "<package/>").unwrap();
    // An ASCII STL with one triangle (0,0,0) (1,0,0) (0,1,0).
    std::fs::write(
        pkg.join("meshes/tri.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    // An OBJ tetrahedron: 4 vertices, 4 faces; next to the URDF, referenced relatively.
    std::fs::create_dir_all(dir.join("urdf")).unwrap();
    std::fs::write(
        dir.join("urdf/tet.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    // A COLLADA file with one triangle, the same as the STL.
    std::fs::write(dir.join("urdf/tri.dae"), TRI_DAE).unwrap();
    let urdf = dir.join("urdf/r.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a">
        <visual><geometry><mesh filename="package://tetra_pkg/meshes/tri.stl" scale="2 3 4"/></geometry></visual>
        <visual><geometry><mesh filename="tet.obj" scale="0.5 0.5 0.5"/></geometry></visual>
        <visual><geometry><mesh filename="tri.dae" scale="1 2 1"/></geometry></visual>
        </link></robot>"#,
    )
    .unwrap();
    let mut sp = SearchPath::new();
    sp.push(dir.join("share"));
    let imp = import_file(
        &urdf,
        &ImportOptions {
            search_path: sp,
            source_name: None,
        },
    )
    .unwrap();
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    let tri = load_shape(&imp.tree.base_visuals[0].shape)
        .unwrap()
        .unwrap();
    assert_eq!(tri.triangles.len(), 1);
    let mut v = tri.vertices.clone();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(v, vec![[0.0, 0.0, 0.0], [0.0, 3.0, 0.0], [2.0, 0.0, 0.0]]);
    let tet = load_shape(&imp.tree.base_visuals[1].shape)
        .unwrap()
        .unwrap();
    assert_eq!(tet.triangles.len(), 4);
    assert_eq!(tet.bounds(), Some(([0.0; 3], [0.5; 3])));
    for t in &tet.triangles {
        assert!(t.iter().all(|&i| (i as usize) < tet.vertices.len()));
    }
    let dae = load_shape(&imp.tree.base_visuals[2].shape)
        .unwrap()
        .unwrap();
    assert_eq!(dae.triangles.len(), 1);
    let mut v = dae.vertices.clone();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(v, vec![[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [1.0, 0.0, 0.0]]);
    // Not a mesh: None; a mesh that is not found: an error naming it.
    assert!(load_shape(&Shape::Sphere { radius: 1.0 }).is_none());
    let missing = Shape::Mesh {
        filename: "x.stl".into(),
        resolved: None,
        scale: [1.0; 3],
    };
    assert_eq!(
        load_shape(&missing).unwrap().unwrap_err().to_string(),
        "mesh 'x.stl' was not found on the search path"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn names_with_xml_special_characters_survive_export() {
    let odd = "l\"1'<&>\n\tend";
    let mut tree = RigidBodyTree::new("base & co").unwrap();
    let mut b = RigidBody::new(odd).unwrap();
    b.set_joint(Joint::revolute("j<1>", [0.0, 1.0, 0.0]).unwrap());
    b.set_center_of_mass([0.0, 0.0, 0.5]).unwrap();
    b.set_mass(0.0).unwrap();
    b.set_inertia([0.0; 6]).unwrap();
    tree.add_body(b, "base & co").unwrap();
    let back = import_str(&to_urdf_string(&tree, "n").urdf, &opts())
        .unwrap()
        .tree;
    assert_eq!(back.base_name(), "base & co");
    assert_eq!(back.body_names(), vec![odd]);
    assert_eq!(back.joint_names(), vec!["j<1>"]);
    // A massless body's centre of mass is kept too.
    assert_eq!(back.body(odd).unwrap().center_of_mass().z, 0.5);
}
