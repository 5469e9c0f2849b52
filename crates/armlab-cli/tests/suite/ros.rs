//! `armlab ros2` and `armlab ros1` against independent peers, each inside a network namespace
//! that the test creates (so all traffic stays on that namespace's loopback):
//!
//! - ROS 2: Eclipse Cyclone DDS (PyPI `cyclonedds`, `tests/ros_peers/ros2_peer.py`) reads
//!   `rt/joint_states` as `sensor_msgs::msg::dds_::JointState_` and sees the arm move after it
//!   publishes a JointJog, and the node ignores bad jogs with a reason.
//! - ROS 1: Debian's `roscore` and `rostopic`: `rostopic echo /joint_states` sees the arm move
//!   after `rostopic pub /JointJog`.
//!
//! Needs root (network namespaces) and what `scripts/setup.d/50-ros.sh` installs. Every process
//! started here is killed and the namespace deleted when the test ends, pass or fail.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const ARMLAB: &str = env!("CARGO_BIN_EXE_armlab");

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A network namespace with loopback up (multicast on, multicast routed to lo) and the processes
/// started in it; dropping it kills the processes and deletes the namespace.
struct Netns {
    name: String,
    children: Vec<Child>,
}

impl Netns {
    fn new(tag: &str) -> Netns {
        let name = format!("armlab-{tag}-{}", std::process::id());
        let ip = |args: &[&str]| {
            let out = Command::new("ip").args(args).output().expect("run ip");
            assert!(
                out.status.success(),
                "ip {args:?}: {} (these tests need root and iproute2: scripts/setup.d/50-ros.sh)",
                String::from_utf8_lossy(&out.stderr)
            );
        };
        ip(&["netns", "add", &name]);
        let ns = Netns {
            name,
            children: Vec::new(),
        };
        let n = ns.name.clone();
        ip(&["netns", "exec", &n, "ip", "link", "set", "lo", "up"]);
        ip(&[
            "netns",
            "exec",
            &n,
            "ip",
            "link",
            "set",
            "lo",
            "multicast",
            "on",
        ]);
        ip(&[
            "netns",
            "exec",
            &n,
            "ip",
            "route",
            "add",
            "224.0.0.0/4",
            "dev",
            "lo",
        ]);
        ns
    }

    /// A command that runs `program` inside the namespace (`ip netns exec` execs it, so the
    /// child's pid is the program's).
    fn command(&self, program: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &self.name, program]);
        c
    }

    fn spawn(&mut self, mut c: Command) -> usize {
        let child = c.spawn().expect("spawn in netns");
        self.children.push(child);
        self.children.len() - 1
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        for c in self.children.iter_mut().rev() {
            let _ = c.kill();
            let _ = c.wait();
        }
        // Anything else still in the namespace (e.g. roscore's children rosmaster, rosout).
        if let Ok(out) = Command::new("ip")
            .args(["netns", "pids", &self.name])
            .output()
        {
            for pid in String::from_utf8_lossy(&out.stdout).split_whitespace() {
                let _ = Command::new("kill").args(["-9", pid]).status();
            }
        }
        let _ = Command::new("ip")
            .args(["netns", "del", &self.name])
            .status();
    }
}

/// A scratch directory removed when dropped (after the namespace's processes are gone).
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Collect a child's stderr lines in the background.
fn collect(r: impl Read + Send + 'static) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(r).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    rx
}

fn drain(rx: &mpsc::Receiver<String>, into: &mut Vec<String>) {
    while let Ok(l) = rx.try_recv() {
        into.push(l);
    }
}

#[test]
fn ros2_node_against_cyclone_dds() {
    let python = std::env::var("ARMLAB_ROS_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| workspace_root().join("target/venv-ros/bin/python"));
    assert!(
        python.exists(),
        "{} missing: run scripts/setup.d/50-ros.sh (PyPI cyclonedds)",
        python.display()
    );
    let peer = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ros_peers/ros2_peer.py");
    let domain = "42";
    let mut ns = Netns::new("ros2");

    let mut node = ns.command(ARMLAB);
    node.args([
        "ros2",
        "--backend",
        "fake",
        "--domain",
        domain,
        "--only-network",
        "127.0.0.1",
        "--duration",
        "120",
    ])
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    let i = ns.spawn(node);
    let node_log = collect(ns.children[i].stderr.take().unwrap());

    // Cyclone on loopback only, multicast allowed on it (Cyclone avoids multicast on lo by
    // default).
    let cyclone = r#"<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces><AllowMulticast>true</AllowMulticast></General></Domain></CycloneDDS>"#;
    // A reachable pose goal by construction: FK of a known configuration (within the limits).
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let ee = model.body_frame("link6", "test").unwrap();
    let mut ws = model.workspace();
    let q_goal = [0.3, 0.2, -0.4, 0.5, 0.6, -0.2];
    let goal = *model.forward_kinematics(&mut ws, &q_goal).unwrap().pose(ee);
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&goal.rotation);
    let t = goal.translation.vector;
    let pose_arg = format!(
        "{},{},{},{},{},{},{}",
        t.x, t.y, t.z, uq.i, uq.j, uq.k, uq.w
    );
    let mut py = ns.command(python.to_str().unwrap());
    py.arg(&peer)
        .arg(domain)
        .arg(&pose_arg)
        .env("CYCLONEDDS_URI", cyclone)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let j = ns.spawn(py);
    let py_out = collect(ns.children[j].stdout.take().unwrap());
    let py_err = collect(ns.children[j].stderr.take().unwrap());

    let deadline = Instant::now() + Duration::from_secs(90);
    let status = loop {
        if let Some(s) = ns.children[j].try_wait().unwrap() {
            break Some(s);
        }
        if Instant::now() > deadline {
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    std::thread::sleep(Duration::from_millis(200));
    let (mut out, mut err, mut nlog) = (Vec::new(), Vec::new(), Vec::new());
    drain(&py_out, &mut out);
    drain(&py_err, &mut err);
    drain(&node_log, &mut nlog);
    let report = format!(
        "peer stdout:\n{}\npeer stderr:\n{}\nnode log:\n{}",
        out.join("\n"),
        err.join("\n"),
        nlog.join("\n")
    );
    let status = status.unwrap_or_else(|| panic!("Cyclone peer timed out\n{report}"));
    assert!(status.success(), "Cyclone peer failed\n{report}");
    // The node is still up after the bad input.
    assert!(
        ns.children[i].try_wait().unwrap().is_none(),
        "node exited\n{report}"
    );
    // Each check the peer ran is in its output; all passed (exit 0), and the core ones ran.
    for check in [
        "joint_states_well_formed",
        "robot_description_latched",
        "enabled_by_command",
        "disable_service",
        "enable_service",
        "robot_command_service",
        "bad_jogs_ignored_with_reason",
        "jog_moves_joint1_by_7_5_deg",
        "jog_velocity_reported",
        "unreachable_pose_ignored",
        "pose_goal_accepted",
        "pose_goal_moved_and_settled",
        "tf_received",
    ] {
        assert!(
            out.iter()
                .any(|l| l.contains(&format!("\"check\": \"{check}\", \"ok\": true"))),
            "check {check} missing\n{report}"
        );
    }
    // After the pose goal the arm's link6 is on the goal: FK of the joints Cyclone saw last.
    let q_final: Vec<f64> = out
        .iter()
        .find_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            serde_json::from_value(v.get("q_after_pose")?.clone()).ok()
        })
        .unwrap_or_else(|| panic!("no q_after_pose\n{report}"));
    let reached = *model
        .forward_kinematics(&mut ws, &q_final)
        .unwrap()
        .pose(ee);
    let e = armlab::ik::pose_error(&goal, &reached);
    let pos = (e[3] * e[3] + e[4] * e[4] + e[5] * e[5]).sqrt();
    let rot = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    assert!(
        pos < 1e-3 && rot < 1e-2,
        "missed the goal by {pos} m, {rot} rad\n{report}"
    );
    // /tf as Cyclone read it (tf2_msgs::msg::dds_::TFMessage_) at that same rest position.
    let tf: Vec<Tf> = out
        .iter()
        .find_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            let rows: Vec<(String, String, Vec<f64>)> =
                serde_json::from_value(v.get("tf")?.clone()).ok()?;
            Some(
                rows.into_iter()
                    .map(|(p, c, v)| (p, c, std::array::from_fn(|i| v[i])))
                    .collect(),
            )
        })
        .unwrap_or_else(|| panic!("no tf\n{report}"));
    check_tf(&tf, &q_final, 1e-9).unwrap_or_else(|e| panic!("{e}\n{report}"));
    // The node logged the reasons too.
    assert!(
        nlog.iter()
            .any(|l| l.contains("WARN ignored: JointJog") && l.contains("unknown joint name")),
        "{report}"
    );
}

/// Python code for the message and service types Debian does not package, generated with
/// Debian's genpy from their definitions: `control_msgs/JointJog` (control_msgs' `JointJog.msg`,
/// comments dropped) and armlab's own `armlab_msgs/RobotState` and `armlab_msgs/RobotCommand`
/// (as docs/ros.md defines them). rostopic and rosservice check the MD5 sums genpy computes
/// from these against the node's.
fn generate_python_types(dir: &Path) -> PathBuf {
    let genpy = |script: &str, args: &[&str]| {
        let o = Command::new("/usr/bin/python3")
            .arg(format!("/usr/lib/genpy/{script}"))
            .args(args)
            .output()
            .expect("genpy (python3-genpy, scripts/setup.d/50-ros.sh)");
        assert!(
            o.status.success(),
            "genpy: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    // (package, kind, file, definition)
    let types = [
        (
            "control_msgs",
            "msg",
            "JointJog.msg",
            "Header header\nstring[] joint_names\nfloat64[] displacements\nfloat64[] velocities\nfloat64 duration\n",
        ),
        (
            "armlab_msgs",
            "msg",
            "RobotState.msg",
            "Header header\nfloat64 Override\nuint32 StatusFlags\n",
        ),
        (
            "armlab_msgs",
            "srv",
            "RobotCommand.srv",
            "string command\n---\nbool success\nstring message\n",
        ),
    ];
    for (pkg, kind, file, def) in types {
        let src = dir.join(format!("src/{pkg}/{kind}"));
        let out = dir.join(format!("py/{pkg}/{kind}"));
        std::fs::create_dir_all(&src).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        let f = src.join(file);
        std::fs::write(&f, def).unwrap();
        let inc = format!("-I{pkg}:{}", dir.join(format!("src/{pkg}/msg")).display());
        let script = if kind == "msg" {
            "genmsg_py.py"
        } else {
            "gensrv_py.py"
        };
        genpy(
            script,
            &[
                "-p",
                pkg,
                "-o",
                out.to_str().unwrap(),
                &inc,
                "-Istd_msgs:/usr/share/std_msgs/msg",
                f.to_str().unwrap(),
            ],
        );
        genpy(
            script,
            &["--initpy", "-p", pkg, "-o", out.to_str().unwrap()],
        );
        std::fs::write(dir.join(format!("py/{pkg}/__init__.py")), "").unwrap();
    }
    dir.join("py")
}

/// One transform of a `/tf` message: parent, child, translation xyz, quaternion xyzw.
type Tf = (String, String, [f64; 7]);

/// Checks `/tf` against armlab's FK at `q`, computed here: each link's pose in its parent
/// (`inv(x_base_parent) * x_base_child`), the quaternion up to sign; and the chain
/// base_link -> ... -> link6 composed from the message is FK's pose of link6.
fn check_tf(tf: &[Tf], q: &[f64], tol: f64) -> Result<(), String> {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    let kin = model.forward_kinematics(&mut ws, q).unwrap();
    let mut names = Vec::new();
    let mut chain = armlab::spatial::Pose::identity();
    for (parent, child, v) in tf {
        names.push(format!("{parent}->{child}"));
        let (p, c) = (model.frame(parent).unwrap(), model.frame(child).unwrap());
        let want = kin.transform(c, p);
        let t = want.translation.vector;
        let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&want.rotation);
        let dt = ((t.x - v[0]).powi(2) + (t.y - v[1]).powi(2) + (t.z - v[2]).powi(2)).sqrt();
        let dot = uq.i * v[3] + uq.j * v[4] + uq.k * v[5] + uq.w * v[6];
        if dt > tol || 1.0 - dot.abs() > tol {
            return Err(format!(
                "{parent}->{child}: got {v:?}, FK {t:?} {uq:?} (|dt| {dt}, dot {dot})"
            ));
        }
        let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            v[6], v[3], v[4], v[5],
        ));
        chain *= armlab::spatial::Pose::from_parts(
            nalgebra::Translation3::new(v[0], v[1], v[2]),
            r.to_rotation_matrix(),
        );
    }
    let want: Vec<String> = (1..=6)
        .map(|i| {
            let p = if i == 1 {
                "base_link".to_string()
            } else {
                format!("link{}", i - 1)
            };
            format!("{p}->link{i}")
        })
        .collect();
    if names != want {
        return Err(format!("links {names:?}, expected {want:?}"));
    }
    let ee = kin.pose(model.frame("link6").unwrap());
    let d = (chain.to_homogeneous() - ee.to_homogeneous()).abs().max();
    if d > 10.0 * tol {
        return Err(format!("chain to link6 off FK by {d}"));
    }
    Ok(())
}

/// The transforms of a `rostopic echo -n 1 /tf` YAML document.
fn parse_tf_yaml(text: &str) -> Vec<Tf> {
    let unquote = |s: &str| s.trim().trim_matches('"').to_string();
    let mut out = Vec::new();
    let mut parent = String::new();
    let mut cur: Option<(String, Vec<f64>)> = None;
    for line in text.lines() {
        let l = line.trim();
        if let Some(p) = l.strip_prefix("frame_id:") {
            parent = unquote(p);
        } else if let Some(c) = l.strip_prefix("child_frame_id:") {
            cur = Some((unquote(c), Vec::new()));
        } else if let Some((child, vals)) = cur.as_mut() {
            for key in ["x:", "y:", "z:", "w:"] {
                if let Some(v) = l.strip_prefix(key) {
                    vals.push(v.trim().parse().unwrap());
                }
            }
            if vals.len() == 7 {
                let v: [f64; 7] = std::array::from_fn(|i| vals[i]);
                out.push((parent.clone(), child.clone(), v));
                cur = None;
            }
        }
    }
    out
}

/// The JointStates in `rostopic echo` output: (header stamp in seconds, positions).
fn stamped_positions(lines: &[String]) -> Vec<(f64, Vec<f64>)> {
    let (mut secs, mut nsecs) = (None, None);
    let mut out = Vec::new();
    for l in lines {
        let t = l.trim();
        if let Some(v) = t.strip_prefix("secs:") {
            secs = v.trim().parse::<f64>().ok();
        } else if let Some(v) = t.strip_prefix("nsecs:") {
            nsecs = v.trim().parse::<f64>().ok();
        } else if let Some(q) = parse_positions(l) {
            if let (Some(s), Some(n)) = (secs, nsecs) {
                out.push((s + n * 1e-9, q));
            }
            (secs, nsecs) = (None, None);
        }
    }
    out
}

/// `position: [a, b, ...]` of a `rostopic echo` YAML document.
fn parse_positions(line: &str) -> Option<Vec<f64>> {
    let rest = line.trim().strip_prefix("position: [")?.strip_suffix(']')?;
    rest.split(',').map(|s| s.trim().parse().ok()).collect()
}

#[test]
fn ros1_node_against_roscore_and_rostopic() {
    for tool in [
        "/usr/bin/roscore",
        "/usr/bin/rostopic",
        "/usr/bin/rosservice",
        "/usr/lib/genpy/genmsg_py.py",
        "/usr/share/std_srvs/srv/Trigger.srv",
    ] {
        assert!(
            Path::new(tool).exists(),
            "{tool} missing: run scripts/setup.d/50-ros.sh (Debian ros-core, python3-rosservice, ros-std-srvs, python3-genpy)"
        );
    }
    let tmp = std::env::temp_dir().join(format!("armlab-ros1-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let _scratch = Scratch(tmp.clone()); // dropped after `ns` (declared first, dropped last)
    let pypath = generate_python_types(&tmp);
    let mut ns = Netns::new("ros1");
    let env = |c: &mut Command| {
        c.env("ROS_MASTER_URI", "http://127.0.0.1:11311")
            .env("ROS_IP", "127.0.0.1")
            .env("ROS_HOSTNAME", "127.0.0.1")
            .env("ROS_HOME", &tmp)
            .env("PYTHONPATH", &pypath);
    };

    let mut core = ns.command("/usr/bin/roscore");
    core.args(["-p", "11311"])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    env(&mut core);
    ns.spawn(core);
    // Wait for the master: `rostopic list` succeeds once it is up.
    let up = (0..100).any(|_| {
        std::thread::sleep(Duration::from_millis(200));
        let mut c = ns.command("/usr/bin/rostopic");
        c.arg("list").stdout(Stdio::null()).stderr(Stdio::null());
        env(&mut c);
        c.status().map(|s| s.success()).unwrap_or(false)
    });
    assert!(up, "roscore did not come up");

    let mut node = ns.command(ARMLAB);
    // The simulated Mover6 behind the CAN driver (armlab-robot), referenced at zero. Its
    // watchdog is 1 s, not the modules' 50 ms: the node feeds it every 20 ms, but on a shared
    // 2-core VM under this test's load (roscore, Python tools starting, a debug build) the node
    // was measured not running for 50-70 ms about once a run in six, which trips a 50 ms
    // watchdog exactly as it would trip the real arm. This test is about the ROS interface; the
    // watchdog and the feed cadence are tested in armlab-robot and armlab-ros. A node that did
    // not feed the watchdog while idle still fails here: the test idles for seconds between
    // its steps.
    node.args([
        "ros1",
        "--backend",
        "sim",
        "--sim-watchdog-ms",
        "1000",
        "--enable",
        "--duration",
        "120",
    ])
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    env(&mut node);
    let i = ns.spawn(node);
    let node_log = collect(ns.children[i].stderr.take().unwrap());

    // `rostopic echo /joint_states`, running throughout.
    let mut echo = ns.command("/usr/bin/rostopic");
    echo.args(["echo", "/joint_states"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    env(&mut echo);
    let e = ns.spawn(echo);
    let echo_out = collect(ns.children[e].stdout.take().unwrap());

    let mut nlog = Vec::new();
    let mut echoed = Vec::new();
    let latest = |echoed: &Vec<String>| echoed.iter().rev().find_map(|l| parse_positions(l));
    let wait_echo = |echoed: &mut Vec<String>, pred: &dyn Fn(&[f64]) -> bool, secs: u64| {
        let end = Instant::now() + Duration::from_secs(secs);
        while Instant::now() < end {
            drain(&echo_out, echoed);
            if latest(echoed).is_some_and(|q| pred(&q)) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        false
    };
    let got = wait_echo(&mut echoed, &|q| q.len() == 6, 30);
    drain(&node_log, &mut nlog);
    assert!(
        got,
        "no /joint_states from rostopic echo\nnode log:\n{}",
        nlog.join("\n")
    );
    let q0 = latest(&echoed).unwrap();
    // rostopic prints the names as a YAML block list after `name: `.
    let names: Vec<&str> = echoed
        .iter()
        .skip_while(|l| l.trim() != "name:")
        .skip(1)
        .take(6)
        .map(|l| l.trim())
        .collect();
    assert_eq!(
        names,
        ["- joint1", "- joint2", "- joint3", "- joint4", "- joint5", "- joint6"],
        "{echoed:?}"
    );
    assert!(
        !echoed.iter().any(|l| l.trim() == "name: []"),
        "an empty JointState was published"
    );

    let publish = |topic: &str, ty: &str, yaml: &str| {
        let mut c = ns.command("/usr/bin/rostopic");
        c.args(["pub", "-1", topic, ty, yaml])
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        env(&mut c);
        let o = c.output().expect("rostopic pub");
        assert!(
            o.status.success(),
            "rostopic pub {topic}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    // The override through the command topic, then bad jogs: ignored, no motion.
    publish("/robot_command", "std_msgs/String", "data: 'override 0.5'");
    publish(
        "/JointJog",
        "control_msgs/JointJog",
        "{joint_names: [joint1, wrist], velocities: [1.0, 1.0], duration: 1.0}",
    );
    publish(
        "/JointJog",
        "control_msgs/JointJog",
        "{joint_names: [joint1], velocities: [.nan], duration: 1.0}",
    );
    std::thread::sleep(Duration::from_millis(500));
    drain(&echo_out, &mut echoed);
    drain(&node_log, &mut nlog);
    let log = nlog.join("\n");
    assert!(log.contains("command Override(0.5) done"), "{log}");
    assert!(
        log.contains("ignored: JointJog: unknown joint name \"wrist\""),
        "{log}"
    );
    assert!(
        log.contains("ignored: JointJog: velocities is not finite"),
        "{log}"
    );
    let q_bad = latest(&echoed).unwrap();
    for (a, b) in q_bad.iter().zip(&q0) {
        assert!(
            (a - b).abs() < 1e-4,
            "a bad jog moved the arm: {q_bad:?} vs {q0:?}"
        );
    }

    // A good jog: joint1 at full stick for 1 s with override 0.5: 1.0 * 30 deg/s * 0.5 =
    // 15 deg/s. The driver ramps up and down within the jog (mover6-wire-independent: its
    // documented trapezoid, ramp t_a = min(ramp, T/2)), so joint1 travels 15 deg/s * (T - t_a).
    publish(
        "/JointJog",
        "control_msgs/JointJog",
        "{joint_names: [joint1], velocities: [1.0], duration: 1.0}",
    );
    let ramp = armlab_robot::driver::DriverConfig::mover6()
        .ramp
        .as_secs_f64();
    let want = q0[0] + 15f64.to_radians() * (1.0 - ramp.min(0.5));
    // Within a few encoder ticks (joint1: 528.2 * 1440 ticks per turn, ~8e-6 rad each).
    let moved = wait_echo(&mut echoed, &|q| (q[0] - want).abs() < 1e-4, 10);
    drain(&node_log, &mut nlog);
    assert!(
        moved,
        "joint1 did not reach {want}: last {:?}\nnode log:\n{}",
        latest(&echoed),
        nlog.join("\n")
    );
    for (a, b) in latest(&echoed).unwrap()[1..].iter().zip(&q0[1..]) {
        assert!((a - b).abs() < 1e-4, "another joint moved: {a} vs {b}");
    }

    // Services (rosservice, which checks the service type's MD5 against the node's).
    let call = |service: &str, args: &[&str]| -> String {
        let mut c = ns.command("/usr/bin/rosservice");
        c.args(["call", service]).args(args);
        env(&mut c);
        let o = c.output().expect("rosservice call");
        assert!(
            o.status.success(),
            "rosservice call {service}: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    // /robot_state's `Override` and `StatusFlags` (rostopic echo -n 1, the generated
    // armlab_msgs/RobotState decodes it).
    let robot_state = || -> (f64, u32) {
        let mut c = ns.command("/usr/bin/rostopic");
        c.args(["echo", "-n", "1", "/robot_state"]);
        env(&mut c);
        let o = c.output().expect("rostopic echo /robot_state");
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let field = |name: &str| {
            text.lines()
                .find_map(|l| l.trim().strip_prefix(name))
                .unwrap_or_else(|| panic!("no {name} in {text}"))
                .trim()
                .to_string()
        };
        (
            field("Override:").parse().unwrap(),
            field("StatusFlags:").parse().unwrap(),
        )
    };
    let (ovr, flags) = robot_state();
    assert_eq!(ovr, 0.5);
    assert_ne!(flags & 0x200, 0, "enabled at start-up: {flags:#x}");
    let out = call("/disable", &[]);
    assert!(
        out.contains("success: True") && out.contains("command Disable done"),
        "{out}"
    );
    let (_, flags) = robot_state();
    assert_eq!(flags & 0x200, 0, "still enabled after /disable: {flags:#x}");
    // All six joints report "motor not enabled" (0x04) in the low byte, as the wire says.
    assert_ne!(flags & 0x04, 0, "{flags:#x}");
    let out = call("/enable", &[]);
    assert!(out.contains("success: True"), "{out}");
    let (_, flags) = robot_state();
    assert_ne!(flags & 0x200, 0, "not enabled after /enable: {flags:#x}");
    assert_eq!(flags & 0xFF, 0, "error bits after /enable: {flags:#x}");
    // The command service: CPR's numeric id 5 = override, and a refused one with its reason.
    let out = call("/RobotCommand", &["command: '5 0.75'"]);
    assert!(out.contains("success: True"), "{out}");
    assert_eq!(robot_state().0, 0.75);
    let out = call("/RobotCommand", &["command: 'override 2'"]);
    assert!(
        out.contains("success: False") && out.contains("override must be in 0..1"),
        "{out}"
    );
    assert_eq!(robot_state().0, 0.75);
    let out = call("/RobotCommand", &["command: 'dout 2 on'"]);
    assert!(out.contains("success: True"), "{out}");

    // Interruptible motions: a long move (joint1 to 2 rad = 114.6 deg at the driver's
    // 15 deg/s: about 7 s), stopped by the /stop service once joint1 passes 20 deg. The arm
    // stops well short of the target and stays; /joint_states flows throughout the move.
    drain(&echo_out, &mut echoed);
    let q_start = latest(&echoed).unwrap();
    let mark = echoed.len();
    let target = 2.0;
    let yaml = format!(
        "{{joint_names: [joint1, joint2, joint3, joint4, joint5, joint6], points: [{{positions: [{target}, {}, {}, {}, {}, {}], time_from_start: {{secs: 0, nsecs: 0}}}}]}}",
        q_start[1], q_start[2], q_start[3], q_start[4], q_start[5]
    );
    publish(
        "/joint_trajectory",
        "trajectory_msgs/JointTrajectory",
        &yaml,
    );
    let passed = wait_echo(&mut echoed, &|q| q[0] > 20f64.to_radians(), 10);
    drain(&node_log, &mut nlog);
    assert!(
        passed,
        "the move did not start: {:?}; node log:\n{}",
        latest(&echoed),
        nlog.join("\n")
    );
    let out = call("/stop", &[]);
    assert!(out.contains("success: True"), "{out}");
    // Where the arm is 0.3 s and 1 s after the stop, by the JointStates' own stamps (the node
    // stamps with the wall clock; `rostopic echo` can print well behind under load).
    let t_stop = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    let at = |echoed: &mut Vec<String>, t: f64| -> Vec<f64> {
        let end = Instant::now() + Duration::from_secs(10);
        loop {
            drain(&echo_out, echoed);
            let found = stamped_positions(&echoed[mark..])
                .into_iter()
                .find(|(s, _)| *s >= t);
            if let Some((_, q)) = found {
                return q;
            }
            assert!(Instant::now() < end, "no JointState stamped after {t}");
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let q_stopped = at(&mut echoed, t_stop + 0.3);
    let q_after = at(&mut echoed, t_stop + 1.0);
    assert!(
        q_stopped[0] > 20f64.to_radians() && q_stopped[0] < target - 0.5,
        "stopped at {} rad (target {target})",
        q_stopped[0]
    );
    assert!(
        (q_after[0] - q_stopped[0]).abs() < 1e-4,
        "still moving after /stop: {} -> {}",
        q_stopped[0],
        q_after[0]
    );
    // During the move every cycle's JointState arrived: joint1 rose in many small steps
    // (20 Hz at <= 15 deg/s: at most 0.75 deg apart, allowing a late sample or two).
    let during: Vec<f64> = echoed[mark..]
        .iter()
        .filter_map(|l| parse_positions(l))
        .map(|q| q[0])
        .filter(|q| *q > q_start[0] + 1e-4 && *q < q_stopped[0] - 1e-4)
        .collect();
    assert!(
        during.len() >= 10,
        "only {} joint states during the move",
        during.len()
    );
    for w in during.windows(2) {
        assert!(
            w[1] >= w[0] && w[1] - w[0] < 2f64.to_radians(),
            "gap in /joint_states: {} -> {}",
            w[0],
            w[1]
        );
    }
    drain(&node_log, &mut nlog);
    assert!(
        nlog.iter().any(|l| l.contains("command Stop done")),
        "{}",
        nlog.join("\n")
    );

    // TF, with the arm at rest: every link's transform in its parent equals armlab's FK at the
    // joint positions /joint_states reports (within what one encoder tick of jitter allows).
    let mut c = ns.command("/usr/bin/rostopic");
    c.args(["echo", "-n", "1", "/tf"]);
    env(&mut c);
    let o = c.output().expect("rostopic echo /tf");
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let tf = parse_tf_yaml(&text);
    drain(&echo_out, &mut echoed);
    let q_now = latest(&echoed).unwrap();
    check_tf(&tf, &q_now, 1e-5).unwrap_or_else(|e| panic!("{e}\n{text}"));

    assert!(ns.children[i].try_wait().unwrap().is_none(), "node exited");
}
