//! Issue 30's classes on the command line: files through the one bounded reader (a FIFO, a
//! device, a folder never block or grow), `bench --poses` checked while it streams, no
//! non-finite number printed as a result, every number in a message short, and trajectory
//! files whose unknown fields are refused.

use crate::common;
use common::{armlab, fails};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-hardening-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A FIFO with no writer, or `None` where mkfifo is missing.
fn fifo(name: &str) -> Option<PathBuf> {
    let p = tmp(name);
    let _ = std::fs::remove_file(&p);
    let ok = std::process::Command::new("mkfifo")
        .arg(&p)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    ok.then_some(p)
}

/// Every command that reads a user's file refuses what is not a regular file, at once and in
/// one line: the class of "a path that is not a file", for every reader.
#[test]
fn every_file_reader_refuses_fifos_devices_and_folders() {
    let folder = tmp("a-folder");
    std::fs::create_dir_all(&folder).unwrap();
    let mut paths: Vec<(PathBuf, &str)> = vec![
        (PathBuf::from("/dev/zero"), "character device"),
        (PathBuf::from("/dev/urandom"), "character device"),
        (folder, "folder"),
    ];
    if let Some(f) = fifo("constraints.fifo") {
        paths.push((f, "FIFO"));
    }
    for (path, kind) in &paths {
        let p = path.to_str().unwrap();
        for args in [
            vec!["gik", "mover6", "--constraints", p],
            vec!["bench", "mover6", "--poses", p],
            vec!["robot", "--virtual-time", "follow", "--file", p],
        ] {
            let t0 = Instant::now();
            let e = fails(&args);
            assert!(e.contains(kind) && e.contains(p), "{args:?}: {e}");
            assert!(t0.elapsed() < Duration::from_secs(20), "{args:?} took long");
        }
    }
}

/// The issue's 250 MiB file in small: a list of short `T` entries is refused at its first
/// entry while streaming, and a `q` row of the wrong length names its index.
#[test]
fn bench_poses_is_checked_while_it_streams() {
    let p = tmp("short-rows.json");
    let mut text = String::from(r#"{"q":[],"T":[["#);
    text.push_str(&"[0],".repeat(2_000_000));
    text.push_str("[0]]]}");
    std::fs::write(&p, &text).unwrap();
    let t0 = Instant::now();
    let e = fails(&["bench", "mover6", "--poses", p.to_str().unwrap()]);
    assert!(e.contains("T[0] is not 4 rows of 4 numbers"), "{e}");
    assert!(e.len() < 400, "{e}");
    assert!(t0.elapsed() < Duration::from_secs(20));
    let p = tmp("extra-key.json");
    std::fs::write(&p, r#"{"q": [], "T": [], "Q": []}"#).unwrap();
    let e = fails(&["bench", "mover6", "--poses", p.to_str().unwrap()]);
    assert!(e.contains("unknown key 'Q'"), "{e}");
}

/// No generator prints a non-finite time or sample: hostile `--times` end in one line or in
/// a finite answer, for every kind (the class of "a result that overflowed").
#[test]
fn trajectories_never_print_inf_or_nan() {
    let wp = "0,0,0,0,0,0;0.5,0,0,0,0,0";
    let wp4 = "0,0,0,0,0,0;0.5,0,0,0,0,0;0.2,0,0,0,0,0;0,0,0,0,0,0";
    for kind in ["trapvel", "cubic", "quintic", "bspline"] {
        let w = if kind == "bspline" { wp4 } else { wp };
        for times in [
            "0,1e308", "0,1e300", "0,1e-320", "0,1e-300", "-1e308,0", "0,1e9", "0,2e9",
        ] {
            let out = armlab()
                .args(["traj", kind, "mover6", "--waypoints", w, "--times", times])
                .args(["--samples", "5", "--json"])
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            if out.status.success() {
                let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                for key in ["t", "q", "qd", "qdd"] {
                    let s = v[key].to_string();
                    assert!(!s.contains("null"), "{kind} {times}: {key} {s}");
                }
            } else {
                assert_eq!(err.trim_end().lines().count(), 1, "{kind} {times}: {err}");
                assert!(err.len() < 300, "{kind} {times}: {err}");
                let words: Vec<&str> = err.split(|c: char| !c.is_alphanumeric()).collect();
                assert!(
                    !words.iter().any(|w| *w == "inf" || *w == "NaN"),
                    "{kind} {times}: {err}"
                );
            }
        }
    }
    let e = fails(&[
        "traj",
        "trapvel",
        "mover6",
        "--waypoints",
        wp,
        "--times",
        "0,1e308",
    ]);
    assert!(
        e.contains("1e308 is outside -1000000000..=1000000000 s"),
        "{e}"
    );
}

/// Every number a message quotes is short: the issue's cases, each a few dozen characters.
#[test]
fn messages_quote_numbers_short() {
    for args in [
        vec![
            "traj",
            "cubic",
            "mover6",
            "--waypoints",
            "1e308,0,0,0,0,0;0,0,0,0,0,0",
        ],
        vec![
            "traj",
            "cubic",
            "mover6",
            "--waypoints",
            "0,0,0,0,0,0;0.1,0,0,0,0,0",
            "--times",
            "1e-320,0",
        ],
        vec![
            "ik",
            "mover6",
            "--target",
            "1e308,0,0,0,0,0",
            "--initial-guess",
            "1e308,0,0,0,0,0",
        ],
    ] {
        let out = armlab().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.len() < 300, "{args:?}: {} bytes: {err}", err.len());
        assert!(!err.contains("0000000000"), "{args:?}: {err}");
    }
}

/// `follow` with a velocity of 1e308 rad/s: its degrees overflow, and the message says so
/// in a few characters rather than "inf deg/s".
#[test]
fn follow_quotes_an_overflowing_speed_short() {
    let f = tmp("fast.json");
    std::fs::write(
        &f,
        r#"[{"time_s": 0.5, "q": [0, 0, 0, 0, 0, 0], "qd": [1e308, 0, 0, 0, 0, 0]},
            {"time_s": 1.0, "q": [0, 0, 0, 0, 0, 0], "qd": [0, 0, 0, 0, 0, 0]}]"#,
    )
    .unwrap();
    let e = fails(&[
        "robot",
        "--virtual-time",
        "follow",
        "--file",
        f.to_str().unwrap(),
    ]);
    let words: Vec<&str> = e.split(|c: char| !c.is_alphanumeric()).collect();
    assert!(!words.contains(&"inf") && e.len() < 300, "{e}");
}

/// A gik target 1e308 m away: its violation overflows, which is refused in one line rather
/// than printed as inf or written as JSON null.
#[test]
fn gik_refuses_a_violation_that_overflows() {
    let p = tmp("far.json");
    std::fs::write(
        &p,
        r#"[{"type": "position_target", "end_effector": "link6", "target_position": [1e308, 1e308, 0]}]"#,
    )
    .unwrap();
    for json in [false, true] {
        let mut args = vec!["gik", "mover6", "--constraints", p.to_str().unwrap()];
        if json {
            args.push("--json");
        }
        let out = armlab().args(&args).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let words: Vec<&str> = stdout.split(|c: char| !c.is_alphanumeric()).collect();
        assert!(
            !words
                .iter()
                .any(|w| *w == "inf" || *w == "null" || *w == "NaN"),
            "{stdout}"
        );
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(err.trim_end().lines().count(), 1, "{err}");
            assert!(err.contains("overflows"), "{err}");
        }
    }
}

/// `follow --file` refuses a field neither form has (a misspelt `qd` once made the motion
/// silently linear), in both forms; `armlab traj --json`'s own `qdd` is accepted.
#[test]
fn follow_refuses_unknown_fields() {
    let list = tmp("list.json");
    std::fs::write(
        &list,
        r#"[{"time_s": 0.5, "q": [0, 0, 0, 0, 0, 0], "qdot": [0, 0, 0, 0, 0, 0]}]"#,
    )
    .unwrap();
    let e = fails(&[
        "robot",
        "--virtual-time",
        "follow",
        "--file",
        list.to_str().unwrap(),
    ]);
    assert!(e.contains("unknown field `qdot`"), "{e}");
    let obj = tmp("obj.json");
    std::fs::write(
        &obj,
        r#"{"t": [0.5], "q": [[0, 0, 0, 0, 0, 0]], "qdd": [[0, 0, 0, 0, 0, 0]], "speed": 2}"#,
    )
    .unwrap();
    let e = fails(&[
        "robot",
        "--virtual-time",
        "follow",
        "--file",
        obj.to_str().unwrap(),
    ]);
    assert!(e.contains("unknown field `speed`"), "{e}");
    // What `armlab traj --json` writes is followed as it is.
    let out = armlab()
        .args([
            "traj",
            "cubic",
            "mover6",
            "--waypoints",
            "0,0,0,0,0,0;0.05,0,0,0,0,0",
            "--times",
            "0,1",
            "--samples",
            "11",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let traj = tmp("traj.json");
    std::fs::write(&traj, &out.stdout).unwrap();
    let out = armlab()
        .args(["robot", "--virtual-time", "follow", "--file"])
        .arg(&traj)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
