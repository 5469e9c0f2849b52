//! Helpers shared by the CLI integration tests.

#![allow(dead_code)]

use assert_cmd::Command;
use serde_json::Value;

/// The `armlab` binary under test.
pub fn armlab() -> Command {
    Command::cargo_bin("armlab").unwrap()
}

/// Runs a command that must succeed and returns its stdout parsed as JSON.
pub fn json(args: &[&str]) -> Value {
    let out = armlab().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs a command that must fail with exactly one line on stderr, no panic, exit code 1 (bad
/// values) or 2 (usage errors found by the argument parser); returns that line.
pub fn fails(args: &[&str]) -> String {
    let out = armlab().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(matches!(out.status.code(), Some(1 | 2)), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line, got {err}"
    );
    assert!(err.starts_with("error: "), "{err}");
    err
}
