//! `armlab traj` from a terminal: the JSON schema against the library, CSV and plot files, the
//! limits-first trapezoid within the robot's speeds, and one-line errors.

use crate::common;
use common::{armlab, fails, json};

use armlab::robots::MOVER6_MAX_VELOCITY_DEG_S;
use armlab::traj::{quinticpolytraj, QuinticOptions};
use nalgebra::DMatrix;

const WPTS_DEG: &str = "0,0,0,0,0,0;30,20,-40,10,10,90;-10,5,-20,0,-30,0";

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-traj-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn quintic_json_is_the_library_trajectory_in_radians() {
    let v = json(&[
        "traj",
        "quintic",
        "mover6",
        "--waypoints",
        WPTS_DEG,
        "--degrees",
        "--times",
        "0,2,5",
        "--samples",
        "26",
        "--json",
    ]);
    let t: Vec<f64> = v["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(t.len(), 26);
    assert_eq!((t[0], t[25]), (0.0, 5.0));
    // The library on the same waypoints (converted to radians here).
    let deg = [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [30.0, 20.0, -40.0, 10.0, 10.0, 90.0],
        [-10.0, 5.0, -20.0, 0.0, -30.0, 0.0],
    ];
    let w = DMatrix::from_fn(6, 3, |r, c| f64::to_radians(deg[c][r]));
    let want = quinticpolytraj(&w, &[0.0, 2.0, 5.0], &t, &QuinticOptions::default()).unwrap();
    for (key, m) in [("q", &want.q), ("qd", &want.qd), ("qdd", &want.qdd)] {
        let rows = v[key].as_array().unwrap();
        assert_eq!(rows.len(), 26, "{key}: one list per sample");
        for (c, row) in rows.iter().enumerate() {
            let row = row.as_array().unwrap();
            assert_eq!(row.len(), 6);
            for i in 0..6 {
                // serde_json's float parsing may differ from the printed value in the last bit.
                let (got, want) = (row[i].as_f64().unwrap(), m[(i, c)]);
                assert!(
                    (got - want).abs() <= 1e-15 * want.abs().max(1e-3),
                    "{key}[{c}][{i}]"
                );
            }
        }
    }
    // The second waypoint at t = 2 (sample 10), in radians.
    assert!((v["q"][10][5].as_f64().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn limits_first_trapezoid_stays_within_the_mover6_speeds() {
    let v = json(&[
        "traj",
        "trapvel",
        "mover6",
        "--waypoints",
        WPTS_DEG,
        "--degrees",
        "--max-acceleration",
        "60,60,60,60,60,60",
        "--samples",
        "400",
        "--json",
    ]);
    let qd = v["qd"].as_array().unwrap();
    let qdd = v["qdd"].as_array().unwrap();
    let mut reached = [0.0f64; 6];
    for (row, arow) in qd.iter().zip(qdd) {
        for i in 0..6 {
            let s = row[i].as_f64().unwrap().abs();
            reached[i] = reached[i].max(s);
            assert!(s <= MOVER6_MAX_VELOCITY_DEG_S[i].to_radians() * (1.0 + 1e-12));
            assert!(arow[i].as_f64().unwrap().abs() <= 60f64.to_radians() * (1.0 + 1e-12));
        }
    }
    // Segment 1: joint 3 moves 40 deg at 30 deg/s at most, the slowest; it reaches its limit.
    assert!(
        (reached[2] - 30f64.to_radians()).abs() < 1e-9,
        "{reached:?}"
    );
    let q = v["q"].as_array().unwrap();
    assert!((q[399][4].as_f64().unwrap() - (-30f64).to_radians()).abs() < 1e-12);
}

#[test]
fn csv_and_plot_files() {
    let csv = tmp("t.csv");
    let svg = tmp("t.svg");
    let out = armlab()
        .args([
            "traj",
            "cubic",
            "lab-task1",
            "--waypoints",
            "0,0,0,0;1,0.5,-0.5,0.2",
        ])
        .args(["--samples", "11", "--csv"])
        .arg(&csv)
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 12);
    assert!(
        lines[0].starts_with("t,q_jnt1,q_jnt2,q_jnt3,q_jnt4,qd_jnt1,"),
        "{}",
        lines[0]
    );
    let last: Vec<f64> = lines[11].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last.len(), 13);
    for (got, want) in last[..5].iter().zip([1.0, 1.0, 0.5, -0.5, 0.2]) {
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(plot.matches(r#"class="plot-panel""#).count(), 3);
    assert_eq!(plot.matches(r#"class="series""#).count(), 12);
    let png = tmp("t.png");
    let out = armlab()
        .args([
            "traj",
            "trapvel",
            "mover6",
            "--waypoints",
            WPTS_DEG,
            "--degrees",
            "--plot",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    // The toolbox timing (1 s per segment) is faster than the Mover6 allows: warned.
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: joint 'joint6' reaches"), "{err}");
    std::fs::remove_dir_all(csv.parent().unwrap()).unwrap();
}

#[test]
fn bad_input_is_one_line() {
    let e = fails(&[
        "traj",
        "cubic",
        "mover6",
        "--waypoints",
        "0,0,0,0,0,0;200,0,0,0,0,0",
        "--degrees",
    ]);
    assert!(
        e.contains("waypoint 2: joint 'joint1'") && e.contains("outside its limits"),
        "{e}"
    );
    let e = fails(&["traj", "cubic", "mover6", "--waypoints", "0,0,0;1,1,1"]);
    assert!(
        e.contains("waypoint 1 has 3 values but the robot has 6"),
        "{e}"
    );
    let e = fails(&[
        "traj",
        "quintic",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0",
        "--times",
        "1,1",
    ]);
    assert!(
        e.contains("--times: time 2 (1) is not after time 1 (1)"),
        "{e}"
    );
    let e = fails(&[
        "traj",
        "cubic",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;nan,0,0,0",
    ]);
    assert!(e.contains("not a finite number"), "{e}");
    let e = fails(&["traj", "cubic", "lab-task1", "--waypoints", "0,0,0,0"]);
    assert!(
        e.contains("wayPoints (columns): 1 given but at least 2"),
        "{e}"
    );
    let e = fails(&[
        "traj",
        "bspline",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0;2,0,0,0",
    ]);
    assert!(e.contains("at least 4"), "{e}");
    let e = fails(&[
        "traj",
        "cubic",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0",
        "--samples",
        "2000000",
    ]);
    assert!(e.contains("--samples 2000000 is out of range"), "{e}");
    let e = fails(&[
        "traj",
        "trapvel",
        "mover6",
        "--waypoints",
        "0,0,0,0,0,0;0.1,0,0,0,0,0",
        "--times",
        "0,1",
        "--max-acceleration",
        "1,1,1,1,1,1",
    ]);
    assert!(e.contains("exclude each other"), "{e}");
    let e = fails(&[
        "traj",
        "trapvel",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0",
        "--max-acceleration",
        "1,1,1,1",
    ]);
    assert!(e.contains("has no speed limit"), "{e}");
    let e = fails(&[
        "traj",
        "trapvel",
        "mover6",
        "--waypoints",
        "0,0,0,0,0,0;0.1,0,0,0,0,0",
        "--max-acceleration",
        "1,1,1,0,1,1",
    ]);
    assert!(e.contains("max_acceleration: entry index 4 is 0"), "{e}");
    let e = fails(&[
        "traj",
        "cubic",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0",
        "--plot",
        "x.jpg",
    ]);
    assert!(e.contains("must end in .svg or .png"), "{e}");
    fails(&[
        "traj",
        "splines",
        "lab-task1",
        "--waypoints",
        "0,0,0,0;1,0,0,0",
    ]);
}
