//! The page in a real browser: headless Debian `chromium` driven by `playwright-core`
//! (`tests/browser/page.test.mjs`; both installed by `scripts/setup.d/80-browser.sh`). The
//! script works the page through its own handlers (a slider, the number boxes, marker drags,
//! a right-click, the stored-configuration buttons and the export download, a second page,
//! the arm's buttons) and takes a screenshot; this test checks what it reports against
//! armlab's FK, computed here, and against two simulated arms behind socketcand (one viewer
//! without `--allow-motion`, whose arm is killed mid-session, one with it). Without chromium,
//! node or playwright-core it prints why and passes (skipped).

use crate::common;

use armlab::Model;
use armlab_robot::clock::ManualClock;
use armlab_robot::driver::{Driver, DriverConfig, TrajectoryPoint};
use armlab_robot::sim::{SimArm, SimLink};
use armlab_view::{ViewOptions, Viewer};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};

/// Where the simulated arms start (away from zero).
const Q0: [f64; 6] = [0.1, -0.2, 0.3, 0.05, 0.2, -0.1];

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn fk(model: &Model, q: &[f64], body: &str) -> armlab::spatial::Pose {
    let mut ws = model.workspace();
    *model
        .forward_kinematics(&mut ws, q)
        .unwrap()
        .pose(model.frame(body).unwrap())
}

/// Checks a drag outcome: reached, and FK of the page's configuration is the marker pose the
/// page asked for, to 1e-6.
fn check_drag(model: &Model, d: &Value, what: &str) {
    assert_eq!(d["ik"]["reached"], true, "{what}: {}", d["ik"]);
    let q = nums(&d["q"]);
    let got = fk(model, &q, "link6");
    let p = nums(&d["ik"]["target"]["position"]);
    let gap = (got.translation.vector - nalgebra::Vector3::new(p[0], p[1], p[2])).norm();
    assert!(gap < 1e-6, "{what}: FK misses the marker by {gap} m");
    let m = &d["ik"]["target"]["matrix"];
    let h = got.to_homogeneous();
    for r in 0..3 {
        let row = nums(&m[r]);
        for c in 0..3 {
            assert!(
                (row[c] - h[(r, c)]).abs() < 1e-6,
                "{what}: rotation ({r},{c})"
            );
        }
    }
}

#[test]
fn page_in_headless_chromium() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser");
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let have_node = Command::new("node").arg("--version").output().is_ok();
    if !Path::new(&chromium).exists()
        || !have_node
        || !dir
            .join("node_modules/playwright-core/package.json")
            .exists()
    {
        // scripts/test.sh runs the setup first and sets this: there the browser must be present.
        assert!(
            std::env::var_os("ARMLAB_REQUIRE_PEERS").is_none(),
            "needs {chromium}, node and playwright-core (scripts/setup.d/80-browser.sh failed?)"
        );
        eprintln!(
            "skipped: needs {chromium}, node and playwright-core (run scripts/setup.d/80-browser.sh)"
        );
        return;
    }
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let serve = |backend, allow_motion| {
        let viewer = rt
            .block_on(Viewer::bind(
                model.clone(),
                ViewOptions {
                    port: 0,
                    label: "mover6".into(),
                    backend,
                    allow_motion,
                    ..Default::default()
                },
            ))
            .unwrap();
        let url = viewer.url();
        rt.spawn(viewer.serve(std::future::pending()));
        url
    };
    let mut still_arm = common::SimServer::start(common::patient_arm(Q0));
    let moving_arm = common::SimServer::start(common::patient_arm(Q0));
    let main = serve(None, false);
    let no_motion = serve(Some(still_arm.spec.clone()), false);
    let motion = serve(Some(moving_arm.spec.clone()), true);
    // ARMLAB_VIEW_SCREENSHOT=FILE.png keeps the screenshot there.
    let keep = std::env::var_os("ARMLAB_VIEW_SCREENSHOT");
    let shot = keep
        .clone()
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::env::temp_dir().join(format!("armlab-view-{}.png", std::process::id()))
        });
    let cfg = serde_json::json!({
        "main": main, "noMotion": no_motion, "motion": motion, "shot": shot,
    });
    let mut child = Command::new("node")
        .arg(dir.join("page.test.mjs"))
        .arg(cfg.to_string())
        .env("CHROMIUM", &chromium)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let mut stdin = child.stdin.take().unwrap();
    let mut last = String::new();
    for line in BufReader::new(child.stdout.take().unwrap()).lines() {
        let line = line.unwrap();
        match serde_json::from_str::<Value>(&line) {
            Ok(v) if v["event"] == "kill-backend" => {
                // Before the kill: the arm behind the viewer without --allow-motion is
                // exactly where it started, though the page clicked jog and move.
                assert_eq!(still_arm.positions(), Q0, "moved without --allow-motion");
                still_arm.kill();
                writeln!(stdin, "done").unwrap();
            }
            _ => last = line,
        }
    }
    let status = child.wait().unwrap();
    let stderr = err_thread.join().unwrap();
    assert!(
        status.success(),
        "page.test.mjs failed: {stderr}\n{last:.2000}"
    );
    let r: Value = serde_json::from_str(&last).unwrap();
    eprintln!(
        "browser: first frame with meshes {:.0} ms after navigation start",
        r["firstFrameMs"].as_f64().unwrap()
    );
    assert!(r["firstFrameMs"].as_f64().unwrap() > 0.0);
    assert_eq!(r["errors"].as_array().unwrap().len(), 0, "{}", r["errors"]);

    // Joint names never run into their sliders; a long one ends in an ellipsis and the
    // label's title holds the whole name.
    let names = &r["names"];
    for (k, title) in names["titles"].as_array().unwrap().iter().enumerate() {
        let joint = model.config_joint_names()[k];
        assert!(
            title.as_str().unwrap().starts_with(joint),
            "joint {k}: title {title} does not hold '{joint}'"
        );
    }
    for g in names["gaps"].as_array().unwrap() {
        assert!(
            g.as_f64().unwrap() >= 0.0,
            "a name overlaps its slider: {names}"
        );
    }
    assert!(names["longGap"].as_f64().unwrap() >= 0.0, "{names}");
    assert_eq!(names["longClipped"], true, "{names}");
    assert_eq!(names["longOverflow"], "ellipsis", "{names}");

    // The slider set joint 2 to 20 degrees; the page's frames are FK of the server's q.
    let q = nums(&r["afterSlider"]["q"]);
    assert!((q[1] - 20f64.to_radians()).abs() < 1e-9);
    let mut ws = model.workspace();
    let kin = model.forward_kinematics(&mut ws, &q).unwrap();
    for (i, f) in r["afterSlider"]["frames"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let h = kin.poses()[i].to_homogeneous();
        for (a, b) in nums(f).iter().zip(h.as_slice()) {
            assert!((a - b).abs() < 1e-12, "frame {i}");
        }
    }

    check_drag(&model, &r["dragTranslate"], "translate drag");
    check_drag(&model, &r["dragRotate"], "rotate drag");
    // The translate drag moved the marker along its own x axis only.
    let t = &r["dragTranslate"]["ik"]["target"];
    let p1 = nums(&t["position"]);
    let p0 = fk(&model, &q, "link6");
    let d = nalgebra::Vector3::new(p1[0], p1[1], p1[2]) - p0.translation.vector;
    let x = p0.rotation.matrix().column(0).into_owned();
    assert!(d.norm() > 1e-3, "the marker did not move");
    assert!((d - x * d.dot(&x)).norm() < 1e-9, "off the x axis: {d}");

    // Screenshot: each body's projected origin is on the robot, the corner is background.
    let px = &r["pixels"];
    let corner = nums(&px["corner"]);
    let far = |p: &[f64]| {
        p.iter()
            .zip(&corner)
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
    };
    for (i, p) in px["points"].as_array().unwrap().iter().enumerate().skip(1) {
        let p = nums(p);
        assert!(
            far(&p) > 60.0,
            "frame {i} projects onto background-like {p:?} (corner {corner:?})"
        );
    }
    assert!(corner.iter().all(|&c| c > 200.0), "corner {corner:?}");

    // Number boxes: out of limits and not-a-number are refused and said so; nothing changes.
    for b in r["boxes"].as_array().unwrap() {
        assert_eq!(nums(&b["after"]), nums(&b["before"]), "{b}");
        let log = b["log"].as_str().unwrap();
        assert!(
            log.starts_with("joint1: ")
                && (log.contains("outside the limits") || log.contains("not a number")),
            "{b}"
        );
    }
    assert!((nums(&r["boxExact"])[2] - 10f64.to_radians()).abs() < 1e-9);

    // Radians: each slider spans its joint's limits in radians, and says so.
    for (k, r) in r["radians"].as_array().unwrap().iter().enumerate() {
        let lo = model.lower_limits()[k];
        let hi = model.upper_limits()[k];
        assert!((r[0].as_f64().unwrap() - lo).abs() < 1e-9, "{r}");
        assert!((r[1].as_f64().unwrap() - hi).abs() < 1e-9, "{r}");
        assert!(r[2].as_str().unwrap().ends_with(" rad"), "{r}");
    }

    // Unreachable: the best available pose, within limits, and the page says so.
    let u = &r["unreachable"];
    assert_eq!(u["ik"]["reached"], false, "{}", u["ik"]);
    assert_eq!(u["ik"]["status"], "best available");
    let text = u["text"].as_str().unwrap();
    assert!(
        text.contains("out of reach") && text.contains("best available"),
        "{text}"
    );
    model.check_config(&nums(&u["q"])).unwrap();
    let target = nums(&u["ik"]["target"]["position"]);
    let got = fk(&model, &nums(&u["q"]), "link6").translation.vector;
    let miss = (got - nalgebra::Vector3::new(target[0], target[1], target[2])).norm();
    assert!(
        (miss - u["ik"]["position_error"].as_f64().unwrap()).abs() < 1e-9,
        "reported miss {} vs FK {miss}",
        u["ik"]["position_error"]
    );
    assert!(miss > 0.05, "{miss} m: not out of reach");

    // The exported file: what `armlab robot follow --file` parses (a JSON list of
    // TrajectoryPoint), the stored configurations at 2 s steps, and it plays on the simulated
    // arm (on a virtual clock, as `armlab robot --transport sim --virtual-time follow`).
    assert_eq!(r["exportName"], "stored-configurations.json");
    let traj: Vec<TrajectoryPoint> = serde_json::from_str(r["exported"].as_str().unwrap()).unwrap();
    let stored: Vec<Vec<f64>> = r["stored"].as_array().unwrap().iter().map(nums).collect();
    assert_eq!(traj.len(), 2);
    for (k, (p, q)) in traj.iter().zip(&stored).enumerate() {
        assert_eq!(p.time_s, 2.0 * (k + 1) as f64);
        assert_eq!(p.q.to_vec(), *q);
    }
    assert_eq!(stored[0], model.home_configuration());
    assert!((stored[1][1] - 20f64.to_radians()).abs() < 1e-9);
    assert!((stored[1][2] + 15f64.to_radians()).abs() < 1e-9);
    let clock = ManualClock::new();
    let link = SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone());
    let mut d = Driver::connect(link, clock, DriverConfig::mover6()).unwrap();
    d.reset_and_enable().unwrap();
    let played = d.follow(&traj, &mut |_| {}).unwrap();
    for (a, b) in played.final_position.iter().zip(&stored[1]) {
        assert!(
            (a - b).abs() < 0.01,
            "played to {:?}",
            played.final_position
        );
    }

    // Right-click: the marker moves to the body under the pointer, at the same configuration.
    let rc = &r["rightClick"];
    let body = rc["candidate"]["body"]
        .as_str()
        .expect("no body to right-click");
    assert_ne!(body, "link6");
    assert_eq!(rc["marker"]["body"], body);
    assert_eq!(rc["tip"], body, "hover names the body");
    let p = fk(&model, &nums(&rc["q"]), body);
    let mp = nums(&rc["marker"]["position"]);
    assert!((p.translation.vector - nalgebra::Vector3::new(mp[0], mp[1], mp[2])).norm() < 1e-12);

    // A second page: busy, said in its banner; the first keeps working.
    let banner = r["secondPage"]["banner"].as_str().unwrap();
    assert!(banner.contains("one page at a time"), "{banner}");
    assert_eq!(r["secondPage"]["errors"][0]["code"], "busy");
    assert!((nums(&r["firstAfterSecond"])[0] - 15f64.to_radians()).abs() < 1e-9);

    // Without --allow-motion: no jog or move buttons (Stop stays), their requests refused,
    // the arm did not move (checked on the arm before it was killed, above).
    let n = &r["noMotion"];
    assert!(
        n["shown"]["motion"]
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v == false),
        "{n}"
    );
    assert_eq!(n["shown"]["stop"], true);
    assert!(n["shown"]["desc"]
        .as_str()
        .unwrap()
        .contains("--allow-motion"));
    for e in n["errors"].as_array().unwrap() {
        assert_eq!(e["code"], "motion_refused", "{e}");
    }
    assert!(close(&nums(&n["measured"]), &Q0, 5e-3), "{}", n["measured"]);
    // The arm died mid-session: the page says so, and keeps working against the server.
    assert_eq!(n["dead"]["q"], "not connected");
    let e = n["dead"]["error"].as_str().unwrap();
    assert!(
        e.starts_with("lost socketcand at 127.0.0.1:")
            || e.starts_with("cannot connect to socketcand"),
        "{e}"
    );
    assert!(
        n["dead"]["log"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l.as_str().unwrap().starts_with("arm lost: ")),
        "{}",
        n["dead"]["log"]
    );
    assert!((nums(&n["servedAfter"])[0] - 10f64.to_radians()).abs() < 1e-9);
    assert_eq!(still_arm.positions(), Q0);

    // With --allow-motion: the buttons are there; jog + moved joint 1 forward, "Move arm here"
    // took the arm to the page's configuration: on the simulated arm itself.
    let m = &r["motion"];
    assert!(
        m["shown"].as_array().unwrap().iter().all(|v| v == true),
        "{m}"
    );
    assert_eq!(m["errors"].as_array().unwrap().len(), 0, "{m}");
    // Stops the driver reported on the way (retried; on this loaded machine a lost reply).
    if !m["stops"].as_array().unwrap().is_empty() {
        eprintln!("browser: motion retried after {}", m["stops"]);
    }
    let (start, jog) = (nums(&m["start"]), nums(&m["afterJog"]));
    assert!(jog[0] - start[0] > 0.02, "jog: {start:?} -> {jog:?}");
    let target = nums(&m["target"]);
    assert!(
        close(&moving_arm.positions(), &target, 5e-3),
        "{:?} vs {target:?}",
        moving_arm.positions()
    );

    if keep.is_none() {
        let _ = std::fs::remove_file(&shot);
    }
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}
