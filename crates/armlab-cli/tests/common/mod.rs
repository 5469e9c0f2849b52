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
