//! URDF values that parse but are not physical or not drawable are refused at import with the
//! file, line and body (issue #18); extreme but valid ones import and work.

use armlab_urdf::{import_str, ImportOptions};

fn urdf(link1_body: &str, joint_extra: &str) -> String {
    format!(
        "<robot name=\"r\">\n\
         <link name=\"base\"/>\n\
         <link name=\"l1\">{link1_body}</link>\n\
         <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/>{joint_extra}</joint>\n\
         </robot>"
    )
}

const LIMIT: &str = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

fn error(text: &str) -> String {
    let e = import_str(text, &ImportOptions::default()).expect_err("refused");
    let s = e.to_string();
    assert_eq!(s.lines().count(), 1, "{s}");
    s
}

#[test]
fn non_physical_inertia_is_a_warning_naming_the_link_and_line() {
    // Kept as written, as Pinocchio does (iCub, TIAGo and Romeo in example-robot-data have
    // such inertias), but said.
    let neg = urdf(
        "<inertial><mass value=\"1\"/><inertia ixx=\"-0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>",
        &format!("<axis xyz=\"0 0 1\"/>{LIMIT}"),
    );
    let imp = import_str(&neg, &ImportOptions::default()).unwrap();
    assert_eq!(imp.warnings.len(), 1, "{:?}", imp.warnings);
    let w = imp.warnings[0].to_string();
    assert!(w.starts_with("3:"), "{w}");
    assert!(
        w.contains(
            "link 'l1': the inertia [-0.1, 0, 0, 0.1, 0, 0.1] is not positive semi-definite"
        ),
        "{w}"
    );
    // Products larger than the moments allow: [[0.1, 0.5], [0.5, 0.1]] has eigenvalue -0.4.
    let prod = neg
        .replace("ixx=\"-0.1\"", "ixx=\"0.1\"")
        .replace("ixy=\"0\"", "ixy=\"0.5\"");
    let imp = import_str(&prod, &ImportOptions::default()).unwrap();
    assert_eq!(imp.warnings.len(), 1, "{:?}", imp.warnings);
    // A physical inertia: no warning. A negative mass: an error naming the body.
    let ok = neg.replace("ixx=\"-0.1\"", "ixx=\"0.1\"");
    assert!(import_str(&ok, &ImportOptions::default())
        .unwrap()
        .warnings
        .is_empty());
    let e = error(&ok.replace("<mass value=\"1\"/>", "<mass value=\"-1\"/>"));
    assert!(e.contains("mass"), "{e}");
}

#[test]
fn shapes_too_large_are_refused_and_short_in_the_message() {
    let e = error(&urdf(
        "<visual><geometry><sphere radius=\"1e308\"/></geometry></visual>",
        &format!("<axis xyz=\"0 0 1\"/>{LIMIT}"),
    ));
    assert!(
        e.contains("body 'l1': sphere radius 1e308 must be positive and at most 1000000 m"),
        "{e}"
    );
    let e = error(&urdf(
        "<collision><geometry><box size=\"1 1e9 1\"/></geometry></collision>",
        &format!("<axis xyz=\"0 0 1\"/>{LIMIT}"),
    ));
    assert!(e.contains("box size [1, 1000000000, 1]"), "{e}");
}

#[test]
fn a_tiny_axis_is_a_direction_and_huge_limits_work() {
    let text = urdf(
        "",
        "<axis xyz=\"0 1e-200 0\"/><limit lower=\"-9e307\" upper=\"9e307\" effort=\"1\" velocity=\"1\"/>",
    );
    let imp = import_str(&text, &ImportOptions::default()).unwrap();
    let j = imp.tree.body("l1").unwrap().joint();
    assert_eq!(j.axis().unwrap(), nalgebra::Vector3::new(0.0, 1.0, 0.0));
    let model = imp.tree.compile().unwrap();
    let q = model.random_configuration_seeded(7);
    assert!(q[0].is_finite() && q[0].abs() <= 9e307);
}

#[test]
fn limits_in_the_wrong_order_print_short() {
    let e = error(&urdf(
        "",
        "<axis xyz=\"0 0 1\"/><limit lower=\"1e300\" upper=\"-1e300\" effort=\"1\" velocity=\"1\"/>",
    ));
    assert!(e.contains("1e300") && !e.contains("00000000000"), "{e}");
}
