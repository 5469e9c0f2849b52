//! xacro files through the importer: the Mover6 written as xacro against the shipped URDF,
//! `$(arg)` values, and importer errors and warnings mapped back to the xacro source.

use armlab::Model;
use armlab_urdf::xacro::{XacroErrorKind, XacroOptions};
use armlab_urdf::{import_file, import_xacro_file, ErrorKind, ImportOptions};
use std::path::PathBuf;

fn repo_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-xacro-it-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Worst difference of every frame's pose (by name) over seeded random configurations.
fn fk_difference(a: &Model, b: &Model, n: u64) -> f64 {
    let mut wa = a.workspace();
    let mut wb = b.workspace();
    let mut worst: f64 = 0.0;
    for seed in 0..n {
        let q = a.random_configuration_seeded(seed);
        let ka = a.forward_kinematics(&mut wa, &q).unwrap();
        let kb = b.forward_kinematics(&mut wb, &q).unwrap();
        for name in a.frame_names() {
            let (fa, fb) = (a.frame(name).unwrap(), b.frame(name).unwrap());
            let d = (ka.pose(fa).to_homogeneous() - kb.pose(fb).to_homogeneous())
                .abs()
                .max();
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn mover6_xacro_is_the_mover6_urdf() {
    let opts = ImportOptions::default();
    let x = import_file(repo_file("robots/mover6.urdf.xacro"), &opts).unwrap();
    let u = import_file(repo_file("robots/mover6.urdf"), &opts).unwrap();
    assert!(x.warnings.is_empty(), "{:?}", x.warnings);
    assert_eq!(x.robot.name, "CPRMover6");
    let (mx, mu) = (x.tree.compile().unwrap(), u.tree.compile().unwrap());
    assert_eq!(mx.frame_names(), mu.frame_names());
    assert_eq!(mx.config_joint_names(), mu.config_joint_names());
    assert_eq!(mx.lower_limits(), mu.lower_limits());
    assert_eq!(mx.upper_limits(), mu.upper_limits());
    // The same numbers in both files: the poses agree exactly.
    assert_eq!(fk_difference(&mx, &mu, 20), 0.0);
}

#[test]
fn xacro_args_change_names_and_limits() {
    let mut x = XacroOptions::default();
    x.args.insert("prefix".into(), "arm_".into());
    x.args.insert("bounded".into(), "true".into());
    let imp = import_xacro_file(
        repo_file("robots/mover6.urdf.xacro"),
        &ImportOptions::default(),
        &x,
    )
    .unwrap();
    let m = imp.tree.compile().unwrap();
    assert_eq!(imp.tree.base_name(), "arm_base_link");
    assert_eq!(m.config_joint_names()[5], "arm_joint6");
    // bounded: revolute joints within [-pi, pi] (`${-pi}` / `${pi}`).
    assert!(m.lower_limits().iter().all(|l| *l == -std::f64::consts::PI));
    assert!(m.upper_limits().iter().all(|u| *u == std::f64::consts::PI));
}

#[test]
fn importer_errors_and_warnings_point_into_the_xacro_source() {
    let d = temp_dir("errors");
    let macros = d.join("parts.xacro");
    std::fs::write(
        &macros,
        [
            r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro">"#,
            r#"  <xacro:macro name="joint_to" params="name parent child">"#,
            r#"    <joint name="${name}" type="revolute">"#,
            r#"      <parent link="${parent}"/><child link="${child}"/>"#,
            r#"    </joint>"#,
            r#"  </xacro:macro>"#,
            r#"</robot>"#,
        ]
        .join("\n"),
    )
    .unwrap();
    let top = d.join("robot.urdf.xacro");
    let write_top = |parent: &str| {
        std::fs::write(
            &top,
            [
                r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">"#,
                r#"  <xacro:include filename="parts.xacro"/>"#,
                r#"  <link name="a"/>"#,
                r#"  <link name="b"/>"#,
                &format!(r#"  <xacro:joint_to name="j" parent="{parent}" child="b"/>"#),
                r#"</robot>"#,
            ]
            .join("\n"),
        )
        .unwrap();
    };
    // A joint to a link that does not exist: reported at the <parent> inside the macro, in
    // parts.xacro, with the call that produced it.
    write_top("nowhere");
    let e = import_file(&top, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e.kind(), ErrorKind::UnknownLink { .. }), "{e}");
    assert_eq!(e.file(), macros.display().to_string());
    // `      <parent` : the element starts at column 7 of line 4.
    assert_eq!((e.line(), e.column()), (4, 7));
    assert_eq!(
        e.context(),
        format!("in macro 'joint_to' called at {}:5:3", top.display())
    );
    assert!(!e.to_string().contains('\n'));
    // The revolute joint without <limit> is a warning, placed in parts.xacro line 3.
    write_top("a");
    let imp = import_file(&top, &ImportOptions::default()).unwrap();
    let w = imp
        .warnings
        .iter()
        .find(|w| w.element == "joint")
        .expect("a limit warning");
    assert_eq!((w.pos.line, w.pos.column), (3, 5));
    assert_eq!(
        w.file.as_deref(),
        Some(macros.display().to_string().as_str())
    );
    // An expansion error: an undefined property at its attribute.
    std::fs::write(&top, "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <link name=\"${nope}\"/>\n</robot>\n").unwrap();
    let e = import_file(&top, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::UndefinedProperty { .. })
        ),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (2, 9));
    assert_eq!(
        e.to_string(),
        format!(
            "{}:2:9: <link>: undefined property 'nope' in \"${{nope}}\"",
            top.display()
        )
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn own_package_and_named_packages_resolve_find_and_meshes() {
    let d = temp_dir("pkg");
    let pkg = d.join("my_arm");
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(
        pkg.join("package.xml"),
        "<package format=\"3\"><name>my_arm_description</name></package>",
    )
    .unwrap();
    std::fs::write(pkg.join("meshes/base.stl"), "solid a\nendsolid a\n").unwrap();
    std::fs::write(
        pkg.join("urdf/inc.xacro"),
        "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:property name=\"r\" value=\"0.2\"/></robot>",
    )
    .unwrap();
    let other = d.join("elsewhere/tools");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(
        other.join("t.xacro"),
        "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><link name=\"tool\"/></robot>",
    )
    .unwrap();
    let top = pkg.join("urdf/arm.urdf.xacro");
    std::fs::write(
        &top,
        r#"<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find my_arm_description)/urdf/inc.xacro"/>
  <xacro:include filename="$(find tools)/t.xacro"/>
  <link name="base"><visual><geometry><mesh filename="package://my_arm_description/meshes/base.stl"/></geometry></visual></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="tool"/><origin xyz="${r} 0 0"/></joint>
</robot>"#,
    )
    .unwrap();
    let mut opts = ImportOptions::default();
    opts.search_path.add_package("tools", &other);
    let imp = import_file(&top, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert!(imp.warnings.is_empty(), "{:?}", imp.warnings);
    match &imp.tree.base_visuals[0].shape {
        armlab::Shape::Mesh { resolved, .. } => assert_eq!(
            resolved
                .as_deref()
                .map(|p| std::fs::canonicalize(p).unwrap()),
            Some(std::fs::canonicalize(pkg.join("meshes/base.stl")).unwrap())
        ),
        other => panic!("{other:?}"),
    }
    // Without the named package, `$(find tools)` is refused with the package's name.
    let e = import_file(&top, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UnknownPackage { name, .. }) if name == "tools"),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (3, 18));
    std::fs::remove_dir_all(&d).unwrap();
}
