//! The core commands from a terminal: JSON schemas, values against the library, bad input.

use crate::common;
use common::{armlab, fails, json};

#[test]
fn fk_json_has_the_documented_tform() {
    let v = json(&["fk", "mover6", "--json"]);
    let t = v["tform"].as_array().unwrap();
    assert_eq!(t.len(), 4);
    assert!(t.iter().all(|r| r.as_array().unwrap().len() == 4));
    // The library's own answer.
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let want = model
        .get_transform(
            &mut model.workspace(),
            &model.home_configuration(),
            "link6",
            None,
        )
        .unwrap();
    for r in 0..4 {
        for c in 0..4 {
            assert!((t[r][c].as_f64().unwrap() - want[(r, c)]).abs() < 1e-15);
        }
    }
    assert_eq!(v["body"], "link6");
    assert_eq!(v["relative_to"], "base_link");
}

#[test]
fn fk_relative_degrees_and_body() {
    let v = json(&[
        "fk",
        "lab-task1",
        "--config",
        "45,30,0,45",
        "--degrees",
        "--body",
        "endeffector",
        "--relative-to",
        "body1",
        "--json",
    ]);
    let model = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let want = model
        .get_transform(
            &mut model.workspace(),
            &model.home_configuration(),
            "endeffector",
            Some("body1"),
        )
        .unwrap();
    assert!((v["tform"][0][3].as_f64().unwrap() - want[(0, 3)]).abs() < 1e-12);
}

#[test]
fn jacobian_and_random_and_details() {
    let v = json(&[
        "jacobian",
        "mover6",
        "--config",
        "0.1,0.2,0.3,0.4,0.5,0.6",
        "--json",
    ]);
    assert_eq!(v["jacobian"].as_array().unwrap().len(), 6);
    assert_eq!(v["jacobian"][0].as_array().unwrap().len(), 6);
    let r1 = json(&["random", "mover6", "--seed", "5", "--json"]);
    let r2 = json(&["random", "mover6", "--seed", "5", "--json"]);
    assert_eq!(r1, r2);
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let q: Vec<f64> = r1["config"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(q, model.random_configuration_seeded(5));
    let d = json(&["details", "lab-task1", "--json"]);
    assert_eq!(d["num_bodies"], 5);
    assert_eq!(d["rows"][4]["joint_type"], "fixed");
    let text = armlab().args(["details", "mover6"]).output().unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("base_link(0)"));
}

#[test]
fn bad_input_is_one_clear_line() {
    assert!(fails(&["fk", "nosuchrobot"]).contains("nosuchrobot"));
    assert!(fails(&["fk", "mover6", "--body", "link9"]).contains("link9"));
    assert!(fails(&["fk", "mover6", "--relative-to", "nowhere"]).contains("nowhere"));
    assert!(fails(&["fk", "mover6", "--config", "1,2,3"]).contains("3 values"));
    assert!(fails(&["fk", "mover6", "--config", "1,2,x,4,5,6"]).contains("'x'"));
    assert!(fails(&["fk", "mover6", "--config", "1,2,NaN,4,5,6"]).contains("finite"));
    assert!(fails(&["fk", "mover6", "--config", "1,2,inf,4,5,6"]).contains("finite"));
    assert!(fails(&["jacobian", "mover6", "--body", "base_link"]).contains("base"));
    fails(&["random", "mover6", "--seed", "-3"]);
    assert!(fails(&["random", "mover6", "--seed", "abc"]).contains("'abc'"));
    assert!(fails(&["fk"]).contains("<ROBOT>"));
    assert!(fails(&["fk", "mover6", "--no-such-flag"]).contains("--no-such-flag"));
}

#[test]
fn out_of_limit_values_are_computed_with_a_warning() {
    let out = armlab()
        .args(["fk", "mover6", "--config", "0,2,0,0,0,0", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning") && err.contains("joint2"), "{err}");
}

#[test]
fn ros_node_options_are_checked_before_it_starts() {
    // No ROS master and no DDS needed: these are refused before the node starts.
    assert!(fails(&["ros1", "--rate", "0"]).contains("--rate"));
    let err = fails(&["ros1", "--backend", "fake", "--sim-watchdog-ms", "200"]);
    assert!(err.contains("only applies to --backend sim"), "{err}");
    assert!(fails(&["ros2", "--sim-watchdog-ms", "0"]).contains("--sim-watchdog-ms"));
    assert!(fails(&["ros1", "--rt-priority", "100"]).contains("--rt-priority"));
    assert!(fails(&["ros2", "--backend", "nowhere"]).contains("nowhere"));
}
