//! `armlab view`: argument errors are one line and exit 1; a started viewer prints its URL and
//! serves the page there (loopback, a free port).

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};

fn armlab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_armlab"))
}

#[test]
fn bad_options_are_one_line_errors() {
    for (args, needle) in [
        (vec!["view", "mover6", "--backend", "bogus"], "--backend"),
        (
            vec!["view", "mover6", "--allow-motion"],
            "--allow-motion needs --backend",
        ),
        (vec!["view", "lab-task1", "--backend", "sim"], "6 joints"),
    ] {
        let out = armlab().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
    }
}

#[test]
fn prints_its_url_and_serves_the_page() {
    let mut child = armlab()
        .args(["view", "mover6", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line.trim().to_string();
    let addr = url
        .strip_prefix("http://")
        .and_then(|s| s.strip_suffix('/'))
        .unwrap_or_else(|| panic!("not a URL: {url}"))
        .to_string();
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let mut s = std::net::TcpStream::connect(&addr).unwrap();
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut page = String::new();
    s.read_to_string(&mut page).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(page.starts_with("HTTP/1.1 200"), "{page:.80}");
    assert!(page.contains("<canvas id=\"view\""));
}
