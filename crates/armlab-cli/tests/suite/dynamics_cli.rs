//! `armlab dynamics` and `armlab traj --torques` on a pendulum URDF whose answers are known by
//! hand: a point mass m at distance l on a massless rod, a revolute joint about y, so
//! at angle q the mass is at l (sin q, 0, cos q) and under gravity -g z the torque is
//! `m l^2 qdd - m g l sin q`, the mass matrix `m l^2`, the centre of mass `l (sin q, 0, cos q)`.

use crate::common::{fails, json};
use std::path::PathBuf;

const M: f64 = 2.0;
const L: f64 = 0.5;
const G: f64 = 9.81;

fn pendulum(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-dynamics-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(format!("pendulum-{test}.urdf"));
    std::fs::write(
        &p,
        format!(
            r#"<robot name="pendulum">
  <link name="base"/>
  <link name="bob"><inertial><origin xyz="0 0 {L}"/><mass value="{M}"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="bob"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="2"/></joint>
</robot>"#
        ),
    )
    .unwrap();
    p
}

#[test]
fn torques_accelerations_mass_matrix_and_centre_of_mass_by_hand() {
    let p = pendulum("by-hand");
    let p = p.to_str().unwrap();
    let g = format!("0,0,-{G}");
    let (q, qd, qdd) = (0.4f64, 1.5, -2.0);
    let v = json(&[
        "dynamics",
        p,
        "--q",
        &q.to_string(),
        "--qd",
        &qd.to_string(),
        "--qdd",
        &qdd.to_string(),
        "--gravity",
        &g,
        "--json",
    ]);
    let tau = v["tau"][0].as_f64().unwrap();
    let want = M * L * L * qdd - M * G * L * q.sin();
    assert!((tau - want).abs() < 1e-12, "{tau} vs {want}");
    // Gravity defaults to zero (MATLAB's default): only M qdd is left.
    let v = json(&["dynamics", p, "--q", "0.4", "--qdd", "1", "--json"]);
    assert!((v["tau"][0].as_f64().unwrap() - M * L * L).abs() < 1e-12);
    assert_eq!(v["gravity"], serde_json::json!([0.0, 0.0, 0.0]));
    let v = json(&[
        "dynamics",
        p,
        "--q",
        "0.4",
        "--tau",
        "0",
        "--gravity",
        &g,
        "--json",
    ]);
    let a = v["qdd"][0].as_f64().unwrap();
    assert!((a - G / L * 0.4f64.sin()).abs() < 1e-12, "{a}");
    let v = json(&["dynamics", p, "--q", "0.4", "--mass-matrix", "--json"]);
    assert!((v["mass_matrix"][0][0].as_f64().unwrap() - M * L * L).abs() < 1e-12);
    let v = json(&["dynamics", p, "--q", "0.4", "--com", "--json"]);
    assert!((v["com"][0].as_f64().unwrap() - L * 0.4f64.sin()).abs() < 1e-12);
    assert!((v["com_jacobian"][2][0].as_f64().unwrap() + L * 0.4f64.sin()).abs() < 1e-12);
    // A force of 3 N along x through the base origin (externalForce without q): its line meets
    // the joint axis, so no torque.
    let v = json(&[
        "dynamics",
        p,
        "--q",
        "0.4",
        "--fext",
        "bob=0,0,0,3,0,0",
        "--json",
    ]);
    assert!(v["tau"][0].as_f64().unwrap().abs() < 1e-12);
    // A moment of 2 N m about y on the bob is balanced by -2 N m at the joint.
    let v = json(&[
        "dynamics",
        p,
        "--q",
        "0.4",
        "--fext",
        "bob=0,2,0,0,0,0",
        "--json",
    ]);
    assert!((v["tau"][0].as_f64().unwrap() + 2.0).abs() < 1e-12);
}

#[test]
fn refusals_are_one_line() {
    let p = pendulum("refusals");
    let p = p.to_str().unwrap();
    let e = fails(&["dynamics", "mover6", "--tau", "0,0,0,0,0,0"]);
    assert!(e.contains("singular") && e.contains("link1"), "{e}");
    let e = fails(&["dynamics", p, "--qd", "1,2"]);
    assert!(e.contains("--qd") && e.contains("2 values"), "{e}");
    let e = fails(&["dynamics", p, "--gravity", "0,0"]);
    assert!(e.contains("--gravity"), "{e}");
    let e = fails(&["dynamics", p, "--gravity", "0,0,1e9"]);
    assert!(e.contains("--gravity"), "{e}");
    let e = fails(&["dynamics", p, "--fext", "nobody=0,0,0,0,0,0"]);
    assert!(e.contains("nobody"), "{e}");
    let e = fails(&["dynamics", p, "--time", "0"]);
    assert!(e.contains("--time"), "{e}");
    fails(&["dynamics", p, "--qdd", "1", "--tau", "1"]);
}

#[test]
fn traj_torques_flag_the_effort_limit() {
    let p = pendulum("traj");
    let p = p.to_str().unwrap();
    // From 0 to 1.5 rad in 0.5 s: the peak acceleration needs well over the 5 N m limit.
    let v = json(&[
        "traj",
        "trapvel",
        p,
        "--waypoints",
        "0;1.5",
        "--samples",
        "51",
        "--torques",
        "--gravity",
        "0,0,-9.81",
        "--json",
    ]);
    let t = v["t"].as_array().unwrap();
    let tau = v["tau"].as_array().unwrap();
    assert_eq!(t.len(), tau.len());
    for (c, row) in tau.iter().enumerate() {
        let q = v["q"][c][0].as_f64().unwrap();
        let qdd = v["qdd"][c][0].as_f64().unwrap();
        let want = M * L * L * qdd - M * G * L * q.sin();
        assert!((row[0].as_f64().unwrap() - want).abs() < 1e-9, "sample {c}");
    }
    let e = &v["effort"][0];
    assert_eq!(e["joint"], "j");
    assert_eq!(e["limit"], 5.0);
    let peak = tau
        .iter()
        .map(|r| r[0].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert_eq!(e["peak"].as_f64().unwrap(), peak);
    let over = tau
        .iter()
        .filter(|r| r[0].as_f64().unwrap().abs() > 5.0)
        .count();
    assert_eq!(e["samples_over"].as_u64().unwrap() as usize, over);
    assert!(over > 0, "the test trajectory must exceed the limit");
}
