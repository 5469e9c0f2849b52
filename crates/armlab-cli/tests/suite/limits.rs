//! Every numeric option has a range, checked where it enters, refused in one line naming the
//! value and the range (docs/limits.md); the cases of issue #18 that once panicked, aborted or
//! ran for minutes.

use crate::common;
use common::{armlab, fails};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-limits-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `fails` and the line names the option, the value as given and the range.
fn refused(args: &[&str], option: &str, value: &str, range: &str) {
    let e = fails(args);
    assert!(e.contains(option), "{args:?}: {e}");
    assert!(e.contains(value), "{args:?}: {e}");
    assert!(e.contains(range), "{args:?}: {e}");
}

#[test]
fn numeric_options_are_refused_outside_their_range() {
    refused(
        &["bench", "lab-task1", "--samples", "1000000000000"],
        "--samples",
        "1000000000000",
        "1..=1000000",
    );
    refused(
        &["bench", "lab-task1", "--samples", "0"],
        "--samples",
        "0",
        "1..=1000000",
    );
    // Negative numbers reach the range check too (not clap's "unexpected argument '-5'").
    for (args, option, value, range) in [
        (
            &["bench", "lab-task1", "--samples", "-5"][..],
            "--samples",
            "-5",
            "1..=1000000",
        ),
        (
            &["robot", "--cycle-ms", "-1", "status"][..],
            "--cycle-ms",
            "-1",
            "1..=50",
        ),
        (
            &["robot", "--virtual-time", "--speed", "-0.5", "status"][..],
            "--speed",
            "-0.5",
            "0.001..=1",
        ),
        (&["ros2", "--domain", "-3"][..], "--domain", "-3", "0..=232"),
    ] {
        refused(args, option, value, range);
    }
    for speed in ["1e-20", "1e-12", "1e-7", "0", "1.5", "NaN", "inf"] {
        refused(
            &["robot", "--virtual-time", "--speed", speed, "status"],
            "--speed",
            speed,
            "0.001..=1",
        );
    }
    refused(
        &["robot", "--cycle-ms", "0", "status"],
        "--cycle-ms",
        "0",
        "1..=50",
    );
    refused(
        &["robot", "--cycle-ms", "18446744073709551615", "status"],
        "--cycle-ms",
        "18446744073709551615",
        "1..=50",
    );
    refused(
        &["robot", "--timeout-ms", "0", "status"],
        "--timeout-ms",
        "0",
        "1..=60000",
    );
    for d in ["2e19", "1e308", "3601", "0", "nan"] {
        refused(
            &[
                "robot",
                "--virtual-time",
                "jog",
                "--velocity",
                "0,0,0,0,0,0",
                "--duration",
                d,
            ],
            "--duration",
            d,
            "0.001..=3600",
        );
    }
    refused(&["ros2", "--domain", "233"], "--domain", "233", "0..=232");
    refused(
        &["ros1", "--rate", "1e-300"],
        "--rate",
        "1e-300",
        "0.1..=1000",
    );
    refused(
        &["ros1", "--duration", "2e19"],
        "--duration",
        "2e19",
        "0..=10000000",
    );
    // Not a number at all: still the range.
    refused(
        &["bench", "lab-task1", "--samples", "many"],
        "--samples",
        "'many' is not a number in 1..=1000000",
        "",
    );
}

#[test]
fn values_at_the_bounds_are_accepted() {
    let out = armlab()
        .args([
            "robot",
            "--virtual-time",
            "--speed",
            "0.001",
            "--cycle-ms",
            "20",
            "--timeout-ms",
            "60000",
            "--json",
            "move",
            "--config",
            "0.001,0,0,0,0,0",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 0.001 rad at 0.001 x 30 deg/s = 5.236e-4 rad/s: 1.91 s, plus the 0.25 s ramp.
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let planned = v["planned_s"].as_f64().unwrap();
    assert!(planned > 2.0 && planned < 2.3, "{planned}");
}

#[test]
fn a_slow_move_longer_than_the_plan_bound_is_refused_quickly() {
    // Joint 1 over 3 rad at 0.001 x 30 deg/s: 5730 s, past the hour a plan may take.
    let t0 = std::time::Instant::now();
    let e = fails(&[
        "robot",
        "--virtual-time",
        "--speed",
        "0.001",
        "move",
        "--config",
        "2,0,0,0,0,0",
    ]);
    assert!(
        e.contains("the move would last") && e.contains("at most 3600 s"),
        "{e}"
    );
    assert!(t0.elapsed().as_secs() < 20, "refused before planning");
}

#[test]
fn follow_refuses_trajectories_past_the_hour() {
    for (name, t) in [
        ("huge.json", "1e308"),
        ("long.json", "1e7"),
        ("hour.json", "3600.5"),
    ] {
        let f = tmp(name);
        std::fs::write(
            &f,
            format!(r#"[{{"time_s": {t}, "q": [0, 0, 0, 0, 0, 0]}}]"#),
        )
        .unwrap();
        let e = fails(&[
            "robot",
            "--virtual-time",
            "follow",
            "--file",
            f.to_str().unwrap(),
        ]);
        assert!(e.contains("is past the 3600 s a motion may last"), "{e}");
        assert!(!e.contains("000000000000"), "numbers short: {e}");
    }
}

#[test]
fn show_bounds_its_configurations_and_panels() {
    let out = tmp("many.svg");
    let out = out.to_str().unwrap();
    let mut args = vec!["show", "lab-task1", "--out", out];
    for _ in 0..65 {
        args.extend(["--config", "home"]);
    }
    let e = fails(&args);
    assert!(
        e.contains("65 configurations") && e.contains("at most 64"),
        "{e}"
    );
    let mut args = vec!["show", "lab-task1", "--out", out, "--side-by-side"];
    for _ in 0..17 {
        args.extend(["--config", "home"]);
    }
    let e = fails(&args);
    assert!(
        e.contains("17 side-by-side panels") && e.contains("at most 16"),
        "{e}"
    );
}

#[test]
fn messages_print_numbers_short_and_name_the_option_once() {
    // A limit violation warning on 1e308: short, and the JSON still computed.
    let out = armlab()
        .args(["fk", "mover6", "--config", "1e308,0,0,0,0,0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1e308") && !err.contains("0000000000"),
        "{err}"
    );
    // --config named once, with one configuration and with several.
    let svg = tmp("x.svg");
    let svg = svg.to_str().unwrap();
    let e = fails(&["show", "lab-task1", "--out", svg, "--config", "1,x,0,0"]);
    assert_eq!(e.matches("--config").count(), 1, "{e}");
    let e = fails(&[
        "show",
        "lab-task1",
        "--out",
        svg,
        "--config",
        "home",
        "--config",
        "1,x,0,0",
    ]);
    assert!(
        e.starts_with("error: --config number 2: 'x' is not a number"),
        "{e}"
    );
    // A configuration of the wrong length names --config.
    let e = fails(&["fk", "lab-task1", "--config", "1,2"]);
    assert!(e.contains("--config: configuration has 2 values"), "{e}");
}

#[test]
fn follow_reads_only_a_bounded_regular_file() {
    // /dev/zero never ends: it must be refused at once, not read.
    let out = armlab()
        .args(["robot", "--virtual-time", "follow", "--file", "/dev/zero"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("/dev/zero"), "{err}");
}
