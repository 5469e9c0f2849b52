//! `armlab show` and `armlab lab` from a terminal: files written, their content, bad input.

use std::path::{Path, PathBuf};

use crate::common;
use common::armlab;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(args: &[&str]) -> String {
    let out = armlab().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// Must fail with one `error: ` line, exit code 1.
fn fails(args: &[&str]) -> String {
    let out = armlab().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn show_writes_svg_and_png_for_every_view() {
    let d = tmp("show");
    let svg = d.join("m6.svg");
    let out = ok(&["show", "mover6", "--out", svg.to_str().unwrap(), "--names"]);
    assert!(out.contains("wrote"));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(text.matches(r#"class="triad""#).count(), 7);
    assert_eq!(text.matches(r#"class="link""#).count(), 6);
    assert_eq!(text.matches(r#"class="name""#).count(), 7);
    for view in ["3d", "xy", "xz", "yz"] {
        let png = d.join(format!("t1-{view}.png"));
        ok(&[
            "show",
            "lab-task1",
            "--view",
            view,
            "--out",
            png.to_str().unwrap(),
        ]);
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{view}");
    }
    // Azimuth and elevation change the 3-D picture.
    let a = d.join("a.svg");
    let b = d.join("b.svg");
    ok(&["show", "mover6", "--out", a.to_str().unwrap()]);
    ok(&[
        "show",
        "mover6",
        "--out",
        b.to_str().unwrap(),
        "--azimuth",
        "60",
        "--elevation",
        "-10",
    ]);
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // No temporary files left.
    assert!(
        entries(&d).iter().all(|n| !n.starts_with('.')),
        "{:?}",
        entries(&d)
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn several_configs_overlay_or_side_by_side() {
    let d = tmp("multi");
    let f = d.join("two.svg");
    let args = |extra: &[&str]| {
        let mut v = vec![
            "show".to_string(),
            "mover6".into(),
            "--config".into(),
            "home".into(),
            "--config".into(),
            "10,20,-30,40,-50,60".into(),
            "--degrees".into(),
            "--out".into(),
            f.to_str().unwrap().into(),
            "--json".into(),
        ];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let out = armlab().args(args(&[])).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["format"], "svg");
    let q = v["configs"][1].as_array().unwrap();
    assert!((q[0].as_f64().unwrap() - 10f64.to_radians()).abs() < 1e-12);
    let text = std::fs::read_to_string(&f).unwrap();
    assert_eq!(text.matches(r#"class="panel""#).count(), 1);
    assert_eq!(text.matches(r#"class="link" data-config="1""#).count(), 6);
    let out = armlab().args(args(&["--side-by-side"])).output().unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&f).unwrap();
    assert_eq!(text.matches(r#"class="panel""#).count(), 2);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn show_bad_input_is_one_line_and_writes_nothing() {
    let d = tmp("bad");
    let f = d.join("x.svg");
    let fs = f.to_str().unwrap();
    let e = fails(&["show", "mover6", "--out", fs, "--view", "top"]);
    assert!(e.contains("unknown view 'top'"), "{e}");
    let e = fails(&[
        "show",
        "mover6",
        "--out",
        fs,
        "--view",
        "xy",
        "--azimuth",
        "3",
    ]);
    assert!(e.contains("3d view only"), "{e}");
    let e = fails(&["show", "mover6", "--out", fs, "--config", "1,2,3"]);
    assert!(e.contains("6") && e.contains("3"), "{e}");
    let e = fails(&[
        "show", "mover6", "--out", fs, "--config", "home", "--config", "1,2",
    ]);
    assert!(e.contains("--config number 2"), "{e}");
    let e = fails(&["show", "mover6", "--out", d.join("x.jpg").to_str().unwrap()]);
    assert!(e.contains(".svg or .png"), "{e}");
    // An unwritable place: a path under a regular file.
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let e = fails(&[
        "show",
        "mover6",
        "--out",
        blocker.join("x.png").to_str().unwrap(),
    ]);
    assert!(e.contains("cannot write"), "{e}");
    let e = fails(&["show", "no-such-robot", "--out", fs]);
    assert!(e.contains("no-such-robot"), "{e}");
    assert_eq!(entries(&d), vec!["file".to_string()]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn lab_writes_the_report_and_says_where() {
    let d = tmp("lab");
    let out_dir = d.join("report");
    let out = ok(&["lab", "--out", out_dir.to_str().unwrap(), "--seed", "5"]);
    assert!(out.contains(out_dir.to_str().unwrap()), "{out}");
    let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("armlab lab --seed 5"));
    for section in ["Task 1", "Task 2", "Task 3", "Task 4", "Task 4a", "Task 4b"] {
        assert!(md.contains(&format!("{section}:")), "{section}");
    }
    assert!(out_dir.join("report.html").exists());
    assert!(out_dir.join("figures/task1-xy.png").exists());
    assert!(out_dir.join("figures/task4-compare.svg").exists());
    // Same seed, same report.
    let again = d.join("again");
    ok(&["lab", "--out", again.to_str().unwrap(), "--seed", "5"]);
    assert_eq!(
        md,
        std::fs::read_to_string(again.join("report.md")).unwrap()
    );
    // An output folder that cannot be made.
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let e = fails(&["lab", "--out", blocker.to_str().unwrap()]);
    assert!(e.contains("cannot create the output folder"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}
