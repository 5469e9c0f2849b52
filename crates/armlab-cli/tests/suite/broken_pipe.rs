//! Output to a closed stdout (`armlab ... | head -c1`): the CLI exits quietly, status 0, with
//! no panic message on stderr.

use std::process::{Command, Stdio};

/// Runs `armlab ARGS` with stdout a pipe whose read end this process closes right after the
/// spawn, before the child has loaded its robot, so its first write fails with a broken pipe
/// (`std::io::pipe`, which could close it before the spawn, is newer than the MSRV); returns
/// (status code, stderr).
fn run_into_closed_pipe(args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("armlab"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn closed_stdout_exits_quietly() {
    for args in [
        &["details", "mover6", "--json"][..],
        &["details", "mover6"],
        &["fk", "mover6"],
        &["fk", "mover6", "--json"],
        &["jacobian", "mover6"],
        &["dynamics", "mover6"],
        &["random", "mover6"],
        &["export", "mover6"],
    ] {
        let (code, err) = run_into_closed_pipe(args);
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(
            err.is_empty(),
            "{args:?}: stderr should be empty, got {err}"
        );
        assert_eq!(code, Some(0), "{args:?}: {err}");
    }
}
