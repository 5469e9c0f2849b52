//! Every validation error on a small malformed file that the test writes, asserting the message,
//! the line, the column and the element; plus the warnings.
//!
//! Files are built from numbered lines (`lines[k]` is line `k + 1`) so that each expected
//! position can be read off the source; the column is 1-based and points at the `<` of the
//! element, or at the first letter of the attribute for attribute errors.

use armlab_urdf::{import_file, import_str, ErrorKind, ImportOptions, UrdfError};
use std::path::PathBuf;

fn write(name: &str, lines: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("armlab-urdf-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, lines.join("\n")).unwrap();
    p
}

/// Imports the file and returns its error, checking that the message names the file.
fn error_of(name: &str, lines: &[&str]) -> UrdfError {
    let p = write(name, lines);
    let e = import_file(&p, &ImportOptions::default()).expect_err("the file is malformed");
    assert_eq!(e.file(), p.display().to_string());
    assert!(e
        .to_string()
        .starts_with(&format!("{}:{}:{}: ", p.display(), e.line(), e.column())));
    e
}

fn at(e: &UrdfError) -> (u32, u32, &str) {
    (e.line(), e.column(), e.element())
}

const HEAD: &str = "<robot name=\"r\">";

#[test]
fn unknown_parent_link() {
    let e = error_of(
        "unknown_parent.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"fixed\">",
            "    <parent link=\"nowhere\"/>",
            "    <child link=\"b\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (5, 5, "parent"));
    assert_eq!(
        e.message(),
        "joint 'j' names parent link 'nowhere', which is not defined"
    );
}

#[test]
fn unknown_child_link() {
    let e = error_of(
        "unknown_child.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <joint name=\"j\" type=\"fixed\">",
            "    <parent link=\"a\"/>",
            "      <child link=\"ghost\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (5, 7, "child"));
    assert!(matches!(
        e.kind(),
        ErrorKind::UnknownLink { role: "child", .. }
    ));
    assert_eq!(
        e.message(),
        "joint 'j' names child link 'ghost', which is not defined"
    );
}

#[test]
fn several_roots() {
    let e = error_of(
        "roots.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <link name=\"c\"/>",
            "  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            "</robot>",
        ],
    );
    // Reported at the second root, naming both.
    assert_eq!(at(&e), (4, 3, "link"));
    assert_eq!(
        e.message(),
        "several root links (links without a parent joint): 'a' (line 2), 'c' (line 4); a URDF tree has exactly one"
    );
}

#[test]
fn cycle() {
    let e = error_of(
        "cycle.urdf",
        &[
            HEAD,
            "  <link name=\"root\"/>",
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"ja\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>",
            "  <joint name=\"jb\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            "</robot>",
        ],
    );
    // At the cycle's first joint in the file; the links in parent-to-child order.
    assert_eq!(at(&e), (5, 3, "joint"));
    assert_eq!(
        e.message(),
        "the joints form a cycle through links 'b' -> 'a'"
    );
    assert!(matches!(e.kind(), ErrorKind::Cycle(_)));
}

#[test]
fn self_loop_is_a_cycle() {
    let e = error_of(
        "selfloop.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"fixed\"><parent link=\"b\"/><child link=\"b\"/></joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (4, 3, "joint"));
    assert_eq!(e.message(), "the joints form a cycle through links 'b'");
}

#[test]
fn two_parents() {
    let e = error_of(
        "two_parents.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <link name=\"c\"/>",
            "  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>",
            "  <joint name=\"j2\" type=\"fixed\">",
            "    <parent link=\"b\"/>",
            "    <child link=\"c\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (8, 5, "child"));
    assert_eq!(
        e.message(),
        "link 'c' has two parents: it is the child of joint 'j1' (line 5) and of joint 'j2'"
    );
}

#[test]
fn duplicate_link_and_joint_names() {
    let e = error_of(
        "dup_link.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "   <link name=\"a\"/>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (3, 4, "link"));
    assert_eq!(
        e.message(),
        "duplicate link name 'a' (first defined at line 2)"
    );
    let e = error_of(
        "dup_joint.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>",
            "  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            "  <joint name=\"j\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (4, 3, "joint"));
    assert_eq!(
        e.message(),
        "duplicate joint name 'j' (first defined at line 3)"
    );
}

#[test]
fn missing_required_attribute_and_element() {
    let e = error_of(
        "missing_attr.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\">",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (4, 3, "joint"));
    assert_eq!(e.message(), "missing required attribute 'type'");
    let e = error_of(
        "missing_elem.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (4, 3, "joint"));
    assert_eq!(e.message(), "missing required element <child>");
    let e = error_of(
        "missing_mass.urdf",
        &[
            HEAD,
            "  <link name=\"a\">",
            "    <inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\"/></inertial>",
            "  </link>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (3, 32, "inertia"));
    assert_eq!(e.message(), "missing required attribute 'iyz'");
}

#[test]
fn value_that_is_not_a_number() {
    let e = error_of(
        "nan.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"revolute\">",
            "    <parent link=\"a\"/><child link=\"b\"/>",
            "    <origin rpy=\"0 0 0\" xyz=\"0 0.1 zero\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    // The column of the attribute, not of the element.
    assert_eq!(at(&e), (6, 25, "origin"));
    assert_eq!(
        e.message(),
        "attribute 'xyz' = \"0 0.1 zero\" is not 3 numbers"
    );
    let e = error_of(
        "count.urdf",
        &[
            HEAD,
            "  <link name=\"a\"><visual><geometry><box size=\"1 2\"/></geometry></visual></link>",
            "</robot>",
        ],
    );
    // `<link name="a">` is columns 3-17, `<visual>` 18-25, `<geometry>` 26-35, `<box ` 36-40.
    assert_eq!(at(&e), (2, 41, "box"));
    assert_eq!(e.message(), "attribute 'size' = \"1 2\" is not 3 numbers");
    let e = error_of(
        "mass.urdf",
        &[
            HEAD,
            "  <link name=\"a\"><inertial><mass value=\"heavy\"/></inertial></link>",
            "</robot>",
        ],
    );
    // `<link name="a">` is columns 3-17, `<inertial>` 18-27, `<mass ` 28-33.
    assert_eq!(at(&e), (2, 34, "mass"));
    assert_eq!(e.message(), "attribute 'value' = \"heavy\" is not a number");
}

#[test]
fn zero_axis() {
    let e = error_of(
        "zero_axis.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"revolute\">",
            "    <parent link=\"a\"/><child link=\"b\"/>",
            "    <axis xyz=\"0 0 0\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (6, 11, "axis"));
    assert_eq!(e.message(), "joint 'j' has a zero axis");
}

#[test]
fn lower_above_upper() {
    let e = error_of(
        "limits.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"/>",
            "  <joint name=\"j\" type=\"prismatic\">",
            "    <parent link=\"a\"/><child link=\"b\"/>",
            "    <limit lower=\"0.5\" upper=\"-0.5\" effort=\"1\" velocity=\"1\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (6, 5, "limit"));
    assert_eq!(
        e.message(),
        "joint 'j' has lower limit 0.5 above upper limit -0.5"
    );
}

#[test]
fn infinite_bounds_only_on_their_own_side() {
    let lines = |lim: &str| {
        vec![
            HEAD.to_string(),
            "  <link name=\"a\"/><link name=\"b\"/>".to_string(),
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
                .to_string(),
            format!("    <limit {lim}/>"),
            "  </joint>".to_string(),
            "</robot>".to_string(),
        ]
    };
    let ok = lines("lower=\"-inf\" upper=\"1\"");
    let imp = import_str(&ok.join("\n"), &ImportOptions::default()).unwrap();
    let j = imp.tree.body("b").unwrap().joint();
    assert_eq!(j.position_limits(), [f64::NEG_INFINITY, 1.0]);
    let bad = lines("upper=\"-inf\"");
    let refs: Vec<&str> = bad.iter().map(String::as_str).collect();
    let e = error_of("neg_inf_upper.urdf", &refs);
    // `    <limit ` is columns 1-11.
    assert_eq!(at(&e), (4, 12, "limit"));
    assert_eq!(
        e.message(),
        "attribute 'upper' = -inf leaves no position (a bound may be infinite only on its own side)"
    );
}

#[test]
fn unexpanded_xacro() {
    // A declared xacro namespace: the element is named.
    let e = error_of(
        "xacro_ns.urdf",
        &[
            "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">",
            "  <link name=\"a\"/>",
            "  <xacro:property name=\"len\" value=\"1\"/>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (3, 3, "property"));
    assert_eq!(
        e.message(),
        "element <xacro:property> is a xacro construct, and xacro is not expanded: run `xacro` on the file first and import its output"
    );
    // An undeclared prefix: the XML parser's position, the element's qualified name.
    let e = error_of(
        "xacro_undeclared.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <xacro:include filename=\"x.xacro\"/>",
            "</robot>",
        ],
    );
    assert_eq!((e.line(), e.column()), (3, 4));
    assert!(matches!(e.kind(), ErrorKind::Xacro(_)));
    assert!(e.message().contains("xacro is not expanded"));
    // An expression left in an attribute.
    let e = error_of(
        "xacro_expr.urdf",
        &[
            HEAD,
            "  <link name=\"a\"><visual><geometry><sphere radius=\"${r}\"/></geometry></visual></link>",
            "</robot>",
        ],
    );
    // `<link name="a">` is columns 3-17, `<visual>` 18-25, `<geometry>` 26-35, `<sphere ` 36-43.
    assert_eq!(at(&e), (2, 44, "sphere"));
    assert_eq!(
        e.message(),
        "attribute radius=\"${r}\" is a xacro construct, and xacro is not expanded: run `xacro` on the file first and import its output"
    );
}

#[test]
fn floating_and_planar_are_refused_not_changed() {
    for kind in ["floating", "planar"] {
        let e = error_of(
            &format!("{kind}.urdf"),
            &[
                HEAD,
                "  <link name=\"a\"/>",
                "  <link name=\"b\"/>",
                &format!("  <joint name=\"free\" type=\"{kind}\">"),
                "    <parent link=\"a\"/><child link=\"b\"/>",
                "  </joint>",
                "</robot>",
            ],
        );
        assert_eq!(at(&e), (4, 3, "joint"));
        assert!(matches!(e.kind(), ErrorKind::UnsupportedJointType { .. }));
        assert!(e.message().starts_with(&format!(
            "joint 'free' is {kind}: armlab has only 1-DOF joints"
        )));
    }
}

#[test]
fn other_errors_have_positions_too() {
    let e = error_of("xml.urdf", &[HEAD, "  <link name=\"a\">", "</robot>"]);
    assert_eq!((e.line(), e.column()), (3, 1));
    assert!(matches!(e.kind(), ErrorKind::Xml(_)));
    let e = error_of(
        "type.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/><link name=\"b\"/>",
            "  <joint name=\"j\" type=\"hinge\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (3, 19, "joint"));
    assert!(e.message().starts_with("unknown joint type 'hinge'"));
    let e = error_of(
        "mimic.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/><link name=\"b\"/>",
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>",
            "    <mimic joint=\"k\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    assert_eq!(at(&e), (4, 5, "mimic"));
    assert_eq!(e.message(), "joint 'j' mimics 'k', which is not defined");
    let e = error_of("empty.urdf", &[HEAD, "</robot>"]);
    assert_eq!(at(&e), (1, 1, "robot"));
    assert_eq!(e.message(), "the robot has no links");
    let e = error_of("notrobot.urdf", &["<sdf>", "</sdf>"]);
    assert_eq!(at(&e), (1, 1, "sdf"));
    let e = error_of(
        "radius.urdf",
        &[
            HEAD,
            "  <link name=\"a\"><collision><geometry><sphere radius=\"-1\"/></geometry></collision></link>",
            "</robot>",
        ],
    );
    // `<link name="a">` is columns 3-17, `<collision>` 18-28, `<geometry>` 29-38, `<sphere ` 39-46.
    assert_eq!(at(&e), (2, 47, "sphere"));
    assert_eq!(e.message(), "attribute 'radius' = -1 must be positive");
}

#[test]
fn a_string_source_is_named() {
    let e = import_str(
        "<robot name=\"r\">\n  <link/>\n</robot>",
        &ImportOptions {
            source_name: Some("mine.urdf".into()),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "mine.urdf:2:3: <link>: missing required attribute 'name'"
    );
}

#[test]
fn warnings_are_returned_not_swallowed() {
    let p = write(
        "warnings.urdf",
        &[
            HEAD,
            "  <link name=\"a\"/>",
            "  <link name=\"b\"><visual><geometry><mesh filename=\"package://nopkg/m.stl\"/></geometry></visual></link>",
            "  <link name=\"c\"/>",
            "  <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            "  <joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>",
            "    <limit lower=\"-1\" effort=\"1\" velocity=\"2\"/>",
            "  </joint>",
            "</robot>",
        ],
    );
    let imp = import_file(&p, &ImportOptions::default()).unwrap();
    let w: Vec<(u32, u32, &str, &str)> = imp
        .warnings
        .iter()
        .map(|w| {
            (
                w.pos.line,
                w.pos.column,
                w.element.as_str(),
                w.message.as_str(),
            )
        })
        .collect();
    assert_eq!(
        w,
        vec![
            (
                3,
                18,
                "visual",
                "mesh 'package://nopkg/m.stl' was not found on the search path"
            ),
            (
                5,
                3,
                "joint",
                "revolute joint 'j1' has no <limit>: imported as unbounded"
            ),
            (
                7,
                5,
                "limit",
                "joint 'j2' <limit> has no upper: that side is unbounded (not 0)"
            ),
        ]
    );
    // A missing bound is unbounded, never 0.
    let m = imp.tree.compile().unwrap();
    assert_eq!(m.lower_limits(), &[f64::NEG_INFINITY, -1.0]);
    assert_eq!(m.upper_limits(), &[f64::INFINITY, f64::INFINITY]);
    assert_eq!(m.max_velocities(), &[None, Some(2.0)]);
}

#[test]
fn lenient_where_urdfdom_is_lenient_but_said() {
    // A `<texture/>` without a file (as iCub's URDF has) and an unknown top-level element.
    let imp = import_str(
        &[
            HEAD,
            "  <link name=\"a\"><visual><geometry><sphere radius=\"1\"/></geometry>",
            "    <material name=\"m\"><texture/><color rgba=\"1 0 0 1\"/></material></visual></link>",
            "  <frame name=\"f\"/>",
            "</robot>",
        ]
        .join("\n"),
        &ImportOptions::default(),
    )
    .unwrap();
    let w: Vec<(u32, u32, &str)> = imp
        .warnings
        .iter()
        .map(|w| (w.pos.line, w.pos.column, w.message.as_str()))
        .collect();
    assert_eq!(
        w,
        vec![
            (3, 24, "<texture> without 'filename' is ignored"),
            (4, 3, "unknown element <frame> in <robot> is ignored"),
        ]
    );
    let m = imp.tree.base_visuals[0].material.as_ref().unwrap();
    assert_eq!(
        (m.rgba, m.texture.as_deref()),
        (Some([1.0, 0.0, 0.0, 1.0]), None)
    );
}
