//! No command-line argument string makes `armlab` panic (issue #18): a property test that
//! drives the binary with random and hostile strings for every numeric option and for
//! `--config`, `--target`, `--weights`, `--waypoints` and a followed trajectory's times. Each
//! run must exit 0, or 1 or 2 with exactly one line on stderr (`error: ...`); never status 101
//! (a panic), never a signal (an abort), never a hang.
//!
//! Bounded: a fixed seed (ChaCha), a few cases per option (about 200 runs in all), each run
//! killed after [`RUN_TIMEOUT`]; no shrinking budget is spent unless a case fails.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The longest a single run may take (the slowest valid case, a short virtual-time move,
/// takes well under a second).
const RUN_TIMEOUT: Duration = Duration::from_secs(60);

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Strings a hostile user would try for a number, and random ones.
fn hostile_number() -> BoxedStrategy<String> {
    let fixed = prop::sample::select(vec![
        "0",
        "-0",
        "1",
        "0.5",
        "-1",
        "1e308",
        "-1e308",
        "1.8e308",
        "1e-320",
        "4.9e-324",
        "NaN",
        "nan",
        "inf",
        "-inf",
        "infinity",
        "18446744073709551615",
        "18446744073709551616",
        "-9223372036854775809",
        "99999999999999999999999999999999",
        "2e19",
        "1e12",
        "1e-20",
        "0x10",
        "1_000",
        "+5",
        " 5",
        "5 ",
        "",
        " ",
        ",",
        ";",
        "1,",
        ",1",
        "--",
        "-",
        "e",
        "1e",
        "\u{663}",
        "\u{feff}1",
        "\n",
        "é",
        "home",
    ])
    .prop_map(str::to_string);
    prop_oneof![
        3 => fixed,
        1 => any::<f64>().prop_map(|x| x.to_string()),
        1 => any::<i64>().prop_map(|x| x.to_string()),
        1 => (any::<f64>(), -330i32..330).prop_map(|(m, e)| format!("{m}e{e}")),
        1 => "\\PC{0,16}",
    ]
    .boxed()
}

/// A comma list of hostile numbers, sometimes `;`-separated groups (waypoints).
fn hostile_list() -> BoxedStrategy<String> {
    prop_oneof![
        prop::collection::vec(hostile_number(), 0..18).prop_map(|v| v.join(",")),
        prop::collection::vec(
            prop::collection::vec(hostile_number(), 0..8).prop_map(|v| v.join(",")),
            0..5
        )
        .prop_map(|v| v.join(";")),
        hostile_number(),
    ]
    .boxed()
}

/// Runs `armlab args` and checks the outcome.
fn check(args: &[String]) -> Result<(), TestCaseError> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = stderr.read_to_end(&mut s);
        s
    });
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > RUN_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "{args:?}: still running after {RUN_TIMEOUT:?}"
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let err = String::from_utf8_lossy(&reader.join().unwrap()).to_string();
    prop_assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let code = status.code();
    prop_assert!(
        code.is_some(),
        "{args:?}: killed by a signal ({status:?}): {err}"
    );
    prop_assert!(
        matches!(code, Some(0..=2)),
        "{args:?}: status {code:?}: {err}"
    );
    if code != Some(0) {
        let lines = err.trim_end().lines().count();
        prop_assert_eq!(lines, 1, "{:?}: one line expected, got {}", args, err);
        prop_assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
    Ok(())
}

/// Runs `cases` hostile values of `strategy` through `make` (value -> arguments).
fn fuzz(cases: u32, strategy: BoxedStrategy<String>, make: impl Fn(&str) -> Vec<String>) {
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 32,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let result = runner.run(&strategy, |v| check(&make(&v)));
    if let Err(e) = result {
        panic!("{e}");
    }
}

fn args(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// `template` with `@` replaced by the value (as one argument).
fn with(template: &[&str], value: &str) -> Vec<String> {
    let mut out = args(template);
    for a in &mut out {
        if a == "@" {
            *a = value.to_string();
        }
    }
    out
}

const CASES: u32 = 8;

#[test]
fn numeric_options_of_computing_commands() {
    for t in [
        &["bench", "lab-task1", "--samples", "@"][..],
        &["bench", "lab-task1", "--samples", "3", "--seed", "@"],
        &["random", "mover6", "--seed", "@"],
        &[
            "traj",
            "cubic",
            "lab-task1",
            "--waypoints",
            "0,0,0,0;1,0,0,0",
            "--samples",
            "@",
        ],
        &["ik", "lab-task1", "--target", "1,1,0,0,0,0", "--seed", "@"],
    ] {
        fuzz(CASES, hostile_number(), |v| with(t, v));
    }
}

#[test]
fn numeric_options_of_the_robot() {
    let move_cfg = ["move", "--config", "0.01,0,0,0,0,0"];
    for t in [
        &[
            "robot",
            "--virtual-time",
            "--speed",
            "@",
            move_cfg[0],
            move_cfg[1],
            move_cfg[2],
        ][..],
        &["robot", "--virtual-time", "--cycle-ms", "@", "status"],
        &["robot", "--virtual-time", "--timeout-ms", "@", "status"],
        &[
            "robot",
            "--virtual-time",
            "jog",
            "--velocity",
            "0.01,0,0,0,0,0",
            "--duration",
            "@",
        ],
        &[
            "robot",
            "--virtual-time",
            "jog",
            "--velocity",
            "@",
            "--duration",
            "0.1",
        ],
    ] {
        fuzz(CASES, hostile_number(), |v| with(t, v));
    }
    // A followed trajectory's time and joint values.
    let file = tmp("follow.json");
    let f = file.to_str().unwrap().to_string();
    fuzz(CASES, hostile_number(), |v| {
        std::fs::write(
            &file,
            format!(r#"[{{"time_s": {v}, "q": [0, 0, 0, 0, 0, 0]}}]"#),
        )
        .unwrap();
        with(&["robot", "--virtual-time", "follow", "--file", &f], v)
    });
    fuzz(CASES, hostile_list(), |v| {
        std::fs::write(&file, format!(r#"[{{"time_s": 1, "q": [{v}]}}]"#)).unwrap();
        with(&["robot", "--virtual-time", "follow", "--file", &f], v)
    });
}

#[test]
fn numeric_options_of_servers_refused_before_they_serve() {
    // `--backend nowhere` makes a valid value end in an error before anything is served.
    for t in [
        &["ros2", "--backend", "nowhere", "--domain", "@"][..],
        &["ros1", "--backend", "nowhere", "--rate", "@"],
        &["ros1", "--backend", "nowhere", "--duration", "@"],
        &["ros2", "--backend", "nowhere", "--sim-watchdog-ms", "@"],
        &["ros2", "--backend", "nowhere", "--rt-priority", "@"],
        &["view", "mover6", "--backend", "nowhere", "--port", "@"],
    ] {
        fuzz(CASES, hostile_number(), |v| with(t, v));
    }
}

#[test]
fn configurations_targets_and_waypoints() {
    let svg = tmp("h.svg");
    let svg = svg.to_str().unwrap().to_string();
    for t in [
        &["fk", "mover6", "--config", "@"][..],
        &["jacobian", "lab-task1", "--config", "@"],
        &["ik", "mover6", "--target", "@"],
        &[
            "ik",
            "lab-task1",
            "--target",
            "1,1,0,0,0,0",
            "--weights",
            "@",
        ],
        &[
            "ik",
            "lab-task1",
            "--target",
            "1,1,0,0,0,0",
            "--initial-guess",
            "@",
        ],
        &["traj", "cubic", "lab-task1", "--waypoints", "@"],
        &[
            "traj",
            "trapvel",
            "lab-task1",
            "--waypoints",
            "0,0,0,0;1,0,0,0",
            "--times",
            "@",
        ],
        &["robot", "--virtual-time", "move", "--target", "@"],
        &["robot", "--virtual-time", "move", "--config", "@"],
    ] {
        fuzz(CASES, hostile_list(), |v| with(t, v));
    }
    for t in [
        &[
            "show",
            "lab-task1",
            "--visuals",
            "off",
            "--out",
            &svg,
            "--config",
            "@",
        ][..],
        &[
            "show",
            "lab-task1",
            "--visuals",
            "off",
            "--out",
            &svg,
            "--azimuth",
            "@",
        ],
    ] {
        fuzz(4, hostile_list(), |v| with(t, v));
    }
}
