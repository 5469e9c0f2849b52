//! `armlab ik` and `armlab bench` end to end: FK -> IK -> FK round trips through the program
//! (built-in robot and the lab's URDF through the importer), the JSON schema, errors.

use serde_json::Value;

use crate::common;
use common::{armlab, json};

fn fails(args: &[&str]) -> String {
    let out = armlab().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    err
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn tform(robot: &str, q: &[f64]) -> Vec<f64> {
    let q: Vec<String> = q.iter().map(|v| v.to_string()).collect();
    let v = json(&[
        "fk",
        robot,
        "--body",
        "link6",
        "--config",
        &q.join(","),
        "--json",
    ]);
    v["tform"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(numbers)
        .collect()
}

fn urdf() -> String {
    format!("{}/../../robots/mover6.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn round_trip(robot: &str, q: &[f64], extra: &[&str]) {
    let t = tform(robot, q);
    let t_arg: Vec<String> = t.iter().map(|v| v.to_string()).collect();
    let t_arg = t_arg.join(",");
    let mut args = vec!["ik", robot, "--body", "link6", "--target", &t_arg, "--json"];
    args.extend_from_slice(extra);
    let v = json(&args);
    let info = &v["info"];
    assert_eq!(info["status"], "success", "{v}");
    assert_eq!(info["exit_flag"], 1);
    assert!(info["pose_error_norm"].as_f64().unwrap() < 1e-6);
    assert!(info["iterations"].as_u64().is_some());
    assert!(info["num_random_restarts"].as_u64().is_some());
    let sol = numbers(&v["config"]);
    assert_eq!(sol.len(), 6);
    // FK of the answer, computed by the program's own fk command, matches the target: a
    // weighted norm below 1e-6 with weights >= 0.25 bounds each error by 4e-6.
    let back = tform(robot, &sol);
    for (a, b) in t.iter().zip(&back) {
        assert!((a - b).abs() < 5e-6, "{t:?} vs {back:?}");
    }
}

#[test]
fn ik_round_trips_builtin_and_urdf() {
    let configs = [
        [0.3, 0.2, -0.4, 0.5, 0.6, -0.7],
        [-1.2, -0.5, 0.8, -2.0, -1.0, 1.5],
        [2.0, 0.9, -1.5, 1.0, 0.2, 2.0],
    ];
    for q in &configs {
        round_trip("mover6", q, &[]);
        round_trip("mover6", q, &["--solver", "lm", "--seed", "3"]);
        round_trip(&urdf(), q, &["--weights", "0.25,0.25,0.25,1,1,1"]);
    }
}

#[test]
fn ik_accepts_xyz_rpy_and_is_reproducible() {
    let args = [
        "ik",
        "mover6",
        "--target",
        "0.3,0.1,0.3,0,1.5707963267948966,0",
        "--initial-guess",
        "0,0.5,0,0,0,0",
        "--seed",
        "9",
        "--json",
    ];
    let a = json(&args);
    let b = json(&args);
    assert_eq!(a, b);
}

#[test]
fn ik_errors_are_one_line() {
    let e = fails(&["ik", "mover6", "--target", "0,0,0,0,0,0", "--all"]);
    assert!(e.contains("--solver analytic"), "{e}");
    let e = fails(&["ik", "mover6", "--target", "1,2,3"]);
    assert!(e.contains("--target"), "{e}");
    let e = fails(&[
        "ik",
        "mover6",
        "--target",
        "1,0,0,0, 0,2,0,0, 0,0,1,0, 0,0,0,1",
    ]);
    assert!(e.contains("not a rigid transform"), "{e}");
    let e = fails(&[
        "ik",
        "mover6",
        "--target",
        "0,0,0,0,0,0",
        "--weights",
        "1,1,1,1,1,-1",
    ]);
    assert!(e.contains("weights"), "{e}");
    let e = fails(&[
        "ik",
        "mover6",
        "--target",
        "0,0,0,0,0,0",
        "--body",
        "base_link",
    ]);
    assert!(e.contains("base"), "{e}");
    let e = fails(&["ik", "mover6", "--target", "0,0,0,0,0,0", "--body", "nope"]);
    assert!(e.contains("nope"), "{e}");
    let e = fails(&[
        "ik",
        "mover6",
        "--target",
        "0,0,0,0,0,0",
        "--initial-guess",
        "1,2",
    ]);
    assert!(e.contains("6 moving joints"), "{e}");
}

#[test]
fn analytic_solver_is_reached_through_ik() {
    // The closed form of a pose from FK: its answer maps back to the same pose.
    let q = [0.3, 0.2, -0.4, 0.5, 0.6, -0.7];
    let t = tform("mover6", &q);
    let t_arg: Vec<String> = t.iter().map(|v| v.to_string()).collect();
    let v = json(&[
        "ik",
        "mover6",
        "--body",
        "link6",
        "--target",
        &t_arg.join(","),
        "--solver",
        "analytic",
        "--json",
    ]);
    assert_eq!(v["solver"], "analytic");
    assert_eq!(v["status"], "success");
    let back = tform("mover6", &numbers(&v["config"]));
    for (a, b) in t.iter().zip(&back) {
        assert!((a - b).abs() < 1e-6, "{t:?} vs {back:?}");
    }
}

#[test]
fn unreachable_target_reports_best_available() {
    let v = json(&["ik", "mover6", "--target", "2,0,0.5,0,0,0", "--json"]);
    assert_eq!(v["info"]["status"], "best available");
    assert!(v["info"]["pose_error_norm"].as_f64().unwrap() > 1.0);
}

#[test]
fn bench_reports_every_solver() {
    let v = json(&[
        "bench",
        "mover6",
        "--samples",
        "30",
        "--seed",
        "2",
        "--json",
    ]);
    assert_eq!(v["samples"], 30);
    let solvers = v["solvers"].as_array().unwrap();
    // BFGS, LM and, since the Mover6 fits it, the closed form.
    let names: Vec<&str> = solvers
        .iter()
        .map(|s| s["solver"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["bfgs", "lm", "analytic"]);
    assert!(v["analytic_refused"].is_null());
    // Every target is the pose of a configuration within the limits, so the closed form always
    // has a solution within the limits.
    assert_eq!(solvers[2]["successes"], 30);
    for s in solvers {
        let rate = s["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&rate));
        assert_eq!(s["successes"].as_u64().unwrap() as f64 / 30.0, rate, "{s}");
        assert!(s["worst_success_error"].as_f64().unwrap() < 1e-6);
        let (med, p95) = (
            s["median_us"].as_f64().unwrap(),
            s["p95_us"].as_f64().unwrap(),
        );
        assert!(med > 0.0 && p95 >= med);
    }
    assert!(v["fk_ns"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_says_why_the_closed_form_does_not_apply() {
    let v = json(&["bench", "lab-task1", "--samples", "5", "--json"]);
    assert_eq!(v["solvers"].as_array().unwrap().len(), 2);
    assert!(
        v["analytic_refused"]
            .as_str()
            .unwrap()
            .contains("closed-form"),
        "{v}"
    );
}

/// A poses file in the peer-bench kit's format, written to a fresh temporary folder.
fn poses_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir =
        std::env::temp_dir().join(format!("armlab-bench-poses-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("poses.json");
    std::fs::write(&p, text).unwrap();
    p
}

// The Mover6's flange at q = 0, from its geometry (README, docs/lab.md): R = [0 0 1; 0 1 0;
// -1 0 0], t = (0.345, 0, 0.4425); joint 1 turns about -z through the base origin (docs/lab.md's
// table: axis 0 0 -1), so at +90 deg the same pose turned by Rz(-90): R = [0 1 0; 0 0 -1;
// -1 0 0], t = (0, -0.345, 0.4425).
const KIT_POSES: &str = r#"{"q": [[0, 0, 0, 0, 0, 0], [1.5707963267948966, 0, 0, 0, 0, 0]],
 "T": [[[0, 0, 1, 0.345], [0, 1, 0, 0], [-1, 0, 0, 0.4425], [0, 0, 0, 1]],
       [[0, 1, 0, 0], [0, 0, -1, -0.345], [-1, 0, 0, 0.4425], [0, 0, 0, 1]]]}"#;

#[test]
fn bench_runs_the_peer_kits_poses_from_zero() {
    let p = poses_file("kit", KIT_POSES);
    let out = armlab()
        .args(["bench", "mover6", "--poses"])
        .arg(&p)
        .args(["--initial-guess", "zero", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The hand-made targets are FK of their q: no warning.
    assert!(!String::from_utf8_lossy(&out.stderr).contains("misses"));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["samples"], 2);
    assert_eq!(v["initial_guess"], "zero");
    assert_eq!(v["poses"], p.display().to_string());
    let solvers = v["solvers"].as_array().unwrap();
    // Both poses lie within the limits: the closed form finds them.
    assert_eq!(solvers[2]["solver"], "analytic");
    assert_eq!(solvers[2]["successes"], 2);
    for s in solvers {
        let (ok, rate, verified) = (
            s["successes"].as_u64().unwrap(),
            s["success_rate"].as_f64().unwrap(),
            s["verified_rate"].as_f64().unwrap(),
        );
        let false_ok = s["false_successes"].as_u64().unwrap();
        assert_eq!(rate, ok as f64 / 2.0);
        assert_eq!(verified, (ok - false_ok) as f64 / 2.0, "{s}");
        assert_eq!(false_ok, 0, "{s}");
    }
    // --samples takes the first N of the file.
    let out = armlab()
        .args(["bench", "mover6", "--samples", "1", "--json", "--poses"])
        .arg(&p)
        .output()
        .unwrap();
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["samples"], 1);
    assert_eq!(v["initial_guess"], "home");
}

#[test]
fn bench_warns_when_the_poses_are_not_this_robots() {
    // The second target's position moved by 1 cm: FK of its q misses it.
    let p = poses_file("moved", &KIT_POSES.replace("-0.345]", "-0.355]"));
    let out = armlab()
        .args(["bench", "mover6", "--json", "--poses"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("misses its T by up to 1.000e-2"), "{err}");
}

#[test]
fn bench_refuses_a_bad_poses_file_in_one_line() {
    let cases = [
        (
            "count",
            KIT_POSES.replace(
                "[1.5707963267948966, 0, 0, 0, 0, 0]",
                "[0,0,0,0,0,0], [0,0,0,0,0,0]",
            ),
            "3 configurations but 2 targets",
        ),
        (
            "length",
            KIT_POSES.replace("[0, 0, 0, 0, 0, 0]", "[0, 0, 0]"),
            "q[0] has 3 values, the robot has 6 joints",
        ),
        (
            "shear",
            KIT_POSES.replace("[0, 1, 0, 0]", "[0, 2, 0, 0]"),
            "T[0]",
        ),
        (
            "shape",
            KIT_POSES.replace(", [0, 0, 0, 1]]]}", "]]}"),
            "T[1] is not 4 rows of 4 numbers",
        ),
        ("json", "{\"q\": [[0]]}".to_string(), "not a poses file"),
        ("empty", "{\"q\": [], \"T\": []}".to_string(), "no poses"),
    ];
    for (name, text, want) in cases {
        let p = poses_file(name, &text);
        let err = fails(&["bench", "mover6", "--poses", p.to_str().unwrap()]);
        assert!(err.contains(want), "{name}: {err}");
    }
}
