//! `armlab show` with meshes: `--visuals on|off`, the Mover6's compiled-in meshes from any
//! directory, and the file policy for a URDF's meshes (`--mesh-root`).

use std::path::PathBuf;

use crate::common;
use common::armlab;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `armlab` in `dir`; must succeed; returns stderr.
fn ok_in(dir: &std::path::Path, args: &[&str]) -> String {
    let out = armlab().current_dir(dir).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{args:?}: {err}");
    err
}

#[test]
fn mover6_meshes_from_any_directory_and_visuals_off() {
    let d = tmp("meshes-show");
    // The working directory has no robots/ folder: the meshes are in the program.
    let err = ok_in(&d, &["show", "mover6", "--out", "m.svg"]);
    assert!(err.is_empty(), "{err}");
    let svg = std::fs::read_to_string(d.join("m.svg")).unwrap();
    for body in ["base_link", "link1", "link6"] {
        assert!(svg.contains(&format!(
            r#"class="visual mesh" data-config="0" data-body="{body}""#
        )));
    }
    ok_in(&d, &["show", "mover6", "--out", "m.png"]);
    assert_eq!(&std::fs::read(d.join("m.png")).unwrap()[..4], b"\x89PNG");
    // Off: no visual at all, the stick figure only; the old --no-visuals says the same.
    ok_in(
        &d,
        &["show", "mover6", "--visuals", "off", "--out", "off.svg"],
    );
    ok_in(&d, &["show", "mover6", "--no-visuals", "--out", "old.svg"]);
    let off = std::fs::read_to_string(d.join("off.svg")).unwrap();
    assert!(!off.contains(r#"class="visual"#));
    assert_eq!(off.matches(r#"class="link""#).count(), 6);
    assert_eq!(off, std::fs::read_to_string(d.join("old.svg")).unwrap());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_urdf_reads_meshes_only_from_its_places() {
    let d = tmp("meshes-policy");
    std::fs::create_dir_all(d.join("robot/urdf")).unwrap();
    std::fs::create_dir_all(d.join("robot/meshes")).unwrap();
    std::fs::write(
        d.join("robot/meshes/tri.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    let outside = d.join("secret.stl");
    std::fs::write(&outside, "solid s\nendsolid s\n").unwrap();
    let names = [
        "/etc/passwd".to_string(),
        "/etc/shadow".into(),
        "/proc/self/environ".into(),
        "file:///etc/passwd".into(),
        "../../../../../../../../etc/passwd".into(),
        outside.display().to_string(),
        d.join("none.stl").display().to_string(),
        "../meshes/tri.stl".into(),
    ];
    let mut urdf = String::from(r#"<robot name="r"><link name="base">"#);
    for n in &names {
        urdf.push_str(&format!(
            r#"<visual><geometry><mesh filename="{n}"/></geometry></visual>"#
        ));
    }
    urdf.push_str("</link></robot>\n");
    std::fs::write(d.join("robot/urdf/r.urdf"), urdf).unwrap();
    let err = ok_in(&d, &["show", "robot/urdf/r.urdf", "--out", "r.svg"]);
    // One warning per mesh, each the same words whether the file exists or not.
    for n in &names {
        assert_eq!(
            err.matches(&format!("mesh '{n}' was not found on the search path"))
                .count(),
            // The importer's warning; the picture's note says it again.
            2,
            "{n}: {err}"
        );
    }
    let svg = std::fs::read_to_string(d.join("r.svg")).unwrap();
    assert!(!svg.contains(r#"class="visual"#));
    // Naming the meshes folder allows the relative one, and only it.
    let err = ok_in(
        &d,
        &[
            "show",
            "robot/urdf/r.urdf",
            "--mesh-root",
            "robot/meshes",
            "--out",
            "r2.svg",
        ],
    );
    assert!(!err.contains("tri.stl"), "{err}");
    assert!(err.contains("mesh '/etc/passwd' was not found on the search path"));
    let svg = std::fs::read_to_string(d.join("r2.svg")).unwrap();
    assert_eq!(svg.matches(r#"class="visual mesh""#).count(), 1);
    std::fs::remove_dir_all(&d).unwrap();
}
