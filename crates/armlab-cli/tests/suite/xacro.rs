//! The CLI with xacro files: ROBOT as a `.urdf.xacro` path, `--xacro-arg`, `--package`, and
//! one-line errors with the xacro file, line and column.

use crate::common;
use common::{armlab, json};

fn repo(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-xacro-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn details_of_a_xacro_file_is_the_urdf_files() {
    let x = json(&["details", &repo("robots/mover6.urdf.xacro"), "--json"]);
    let u = json(&["details", &repo("robots/mover6.urdf"), "--json"]);
    assert_eq!(x, u);
    // The plain text form works too and prints the same table.
    let out = armlab()
        .args(["details", &repo("robots/mover6.urdf.xacro")])
        .assert()
        .success()
        .get_output()
        .clone();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("Robot: (6 bodies)"), "{text}");
}

#[test]
fn xacro_args_and_packages_reach_the_expansion() {
    let v = json(&[
        "fk",
        &repo("robots/mover6.urdf.xacro"),
        "--xacro-arg",
        "prefix=arm_",
        "--body",
        "arm_link6",
        "--json",
    ]);
    assert_eq!(v["body"], "arm_link6");
    let d = temp_dir("pkg");
    let pkg = d.join("parts");
    std::fs::create_dir_all(&pkg).unwrap();
    std::fs::write(
        pkg.join("tool.xacro"),
        "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><link name=\"tool\"/></robot>",
    )
    .unwrap();
    let top = d.join("r.urdf.xacro");
    std::fs::write(
        &top,
        "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <link name=\"base\"/>\n  <xacro:include filename=\"$(find parts)/tool.xacro\"/>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"base\"/><child link=\"tool\"/></joint>\n</robot>\n",
    )
    .unwrap();
    let top_s = top.display().to_string();
    let v = json(&[
        "details",
        &top_s,
        "--package",
        &format!("parts={}", pkg.display()),
        "--json",
    ]);
    assert_eq!(v["num_bodies"], 1);
    // Without --package: one line, the xacro file, line and column of the include's filename.
    let out = armlab()
        .args(["details", &top_s])
        .assert()
        .failure()
        .code(1)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with(&format!(
            "error: {top_s}:3:18: <xacro:include>: unknown package 'parts'"
        )),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    // A malformed --package is a one-line error too.
    let out = armlab()
        .args(["details", &top_s, "--package", "parts"])
        .assert()
        .failure()
        .code(1)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err, "error: --package: 'parts' is not NAME=DIR\n");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn xacro_errors_are_one_line_with_file_line_column() {
    let d = temp_dir("err");
    let top = d.join("bad.urdf.xacro");
    std::fs::write(
        &top,
        "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <xacro:macro name=\"m\" params=\"x\">\n    <link name=\"${x + y}\"/>\n  </xacro:macro>\n  <xacro:m x=\"1\"/>\n</robot>\n",
    )
    .unwrap();
    let top_s = top.display().to_string();
    let out = armlab()
        .args(["import", &top_s])
        .assert()
        .failure()
        .code(1)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err,
        format!("error: {top_s}:3:11: <link>: undefined property 'y' in \"${{x + y}}\" (in macro 'm' called at {top_s}:5:3)\n")
    );
    std::fs::remove_dir_all(&d).unwrap();
}
