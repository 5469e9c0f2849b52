//! armlab's dynamics against Pinocchio (PyPI `pin`, in conformance/.venv, made by
//! scripts/setup.d/30-urdf.sh) on example-robot-data arms: inverse dynamics with external
//! wrenches, the mass matrix, the velocity product, the gravity torque, forward dynamics, the
//! centre of mass and its Jacobian, at seeded random states, to 1e-9 relative. The conventions
//! bridged are in dynamics_pinocchio.py, which computes Pinocchio's answers.

use armlab::Model;
use rand::{Rng, SeedableRng};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const TOL: f64 = 1e-9;
const SAMPLES: u64 = 8;

/// The arms: UR3, UR5, UR10, Panda (a mimic finger), xArm7, Unitree Z1, SO-100, and the
/// double pendulum with a continuous joint.
const ARMS: &[&str] = &[
    "ur_description/urdf/ur3_robot.urdf",
    "ur_description/urdf/ur5_robot.urdf",
    "ur_description/urdf/ur10_robot.urdf",
    "ur_description/urdf/ur5_gripper.urdf",
    "panda_description/urdf/panda.urdf",
    "xarm_description/urdf/xarm7.urdf",
    "z1_description/urdf/z1.urdf",
    "so_arm_description/urdf/so100.urdf",
    "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn erd_robots(venv: &Path) -> Option<PathBuf> {
    let lib = venv.join("lib");
    std::fs::read_dir(&lib).ok()?.flatten().find_map(|e| {
        let p = e
            .path()
            .join("site-packages/cmeel.prefix/share/example-robot-data/robots");
        p.is_dir().then_some(p)
    })
}

fn load(path: &Path) -> Model {
    let mut tree = armlab_urdf::import_file(path, &armlab_urdf::ImportOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .tree;
    tree.set_gravity([0.4, -0.3, -9.81]).unwrap();
    tree.compile().unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn check(arm: &str, what: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{arm} {what}");
    let scale = want.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale));
    assert!(
        err <= TOL,
        "{arm} {what}: armlab {got:?} vs Pinocchio {want:?} (relative error {err:e})"
    );
    err
}

#[test]
fn dynamics_agree_with_pinocchio_on_example_robot_data_arms() {
    let venv = root().join("conformance/.venv");
    let py = venv.join("bin/python");
    let robots = erd_robots(&venv);
    if !py.exists() || robots.is_none() {
        assert!(
            std::env::var_os("ARMLAB_REQUIRE_PEERS").is_none(),
            "{} with example-robot-data is missing (scripts/setup.d/30-urdf.sh failed?)",
            venv.display()
        );
        eprintln!(
            "\n\n*** SKIPPED: {} is missing, so armlab's dynamics were NOT compared with \
             Pinocchio: run scripts/setup.d/30-urdf.sh (scripts/test.sh does) ***\n",
            venv.display()
        );
        return;
    }
    let robots = robots.unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20261225);
    let mut cases = Vec::new();
    let mut states = Vec::new();
    for arm in ARMS {
        let path = robots.join(arm);
        let model = load(&path);
        let n = model.nq();
        let names: Vec<String> = model
            .config_joint_names()
            .into_iter()
            .map(String::from)
            .collect();
        let mut mimic = serde_json::Map::new();
        for name in model.frame_names()[1..].iter() {
            let fid = model.frame(name).unwrap();
            if let Some((k, mult, off)) = model.mimic_of(fid) {
                mimic.insert(
                    model.joint_name(fid).unwrap().to_string(),
                    json!([names[k], mult, off]),
                );
            }
        }
        let bodies: Vec<&str> = model.frame_names()[1..]
            .iter()
            .map(|s| s.as_str())
            .collect();
        let mut samples = Vec::new();
        let mut st = Vec::new();
        for s in 0..SAMPLES {
            let q = model.random_configuration(&mut rng);
            let r = |rng: &mut rand_chacha::ChaCha8Rng, a: f64| -> Vec<f64> {
                (0..n).map(|_| rng.random_range(-a..a)).collect()
            };
            let qd = r(&mut rng, 2.0);
            let qdd = r(&mut rng, 3.0);
            let tau = r(&mut rng, 20.0);
            // External wrenches on a few bodies (every other sample without any).
            let mut fext = vec![[0.0; 6]; model.num_bodies()];
            if s % 2 == 1 {
                for row in fext.iter_mut().skip(1).step_by(3) {
                    *row = std::array::from_fn(|_| rng.random_range(-5.0..5.0));
                }
            }
            let mut values = serde_json::Map::new();
            for (k, name) in names.iter().enumerate() {
                values.insert(name.clone(), json!(q[k]));
            }
            for (m, t) in &mimic {
                let t = t.as_array().unwrap();
                let k = names
                    .iter()
                    .position(|x| x == t[0].as_str().unwrap())
                    .unwrap();
                let v = t[1].as_f64().unwrap() * q[k] + t[2].as_f64().unwrap();
                values.insert(m.clone(), json!(v));
            }
            samples.push(json!({"values": values, "qd": qd, "qdd": qdd, "tau": tau, "fext": fext}));
            st.push((q, qd, qdd, tau, fext));
        }
        cases.push(json!({
            "urdf": path, "joints": names, "mimic": mimic,
            "gravity": model.gravity().as_slice(), "bodies": bodies, "samples": samples,
        }));
        states.push((arm, model, st));
    }
    let mut child = Command::new(&py)
        .arg(root().join("crates/armlab-cli/tests/suite/dynamics_pinocchio.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(serde_json::to_string(&cases).unwrap().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "dynamics_pinocchio.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let res: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let mut worst = 0.0f64;
    for ((arm, model, st), r) in states.iter().zip(&res) {
        let mut ws = model.workspace();
        for ((q, qd, qdd, tau, fext), p) in st.iter().zip(r["samples"].as_array().unwrap()) {
            let got = model
                .inverse_dynamics(&mut ws, q, Some(qd), Some(qdd), Some(fext))
                .unwrap()
                .to_vec();
            worst = worst.max(check(arm, "inverse dynamics", &got, &vecf(&p["rnea"])));
            let m = model.mass_matrix(&mut ws, q).unwrap();
            let want: Vec<f64> = p["crba"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(vecf)
                .collect();
            let got: Vec<f64> = m.transpose().iter().copied().collect();
            worst = worst.max(check(arm, "mass matrix", &got, &want));
            let got = model.velocity_product(&mut ws, q, qd).unwrap().to_vec();
            worst = worst.max(check(
                arm,
                "velocity product",
                &got,
                &vecf(&p["velocity_product"]),
            ));
            let got = model.gravity_torque(&mut ws, q).unwrap().to_vec();
            worst = worst.max(check(arm, "gravity torque", &got, &vecf(&p["gravity"])));
            let got = model
                .forward_dynamics(&mut ws, q, Some(qd), tau, Some(fext))
                .unwrap()
                .to_vec();
            worst = worst.max(check(arm, "forward dynamics", &got, &vecf(&p["aba"])));
            let (c, j) = model.center_of_mass(&mut ws, q).unwrap();
            worst = worst.max(check(arm, "center of mass", c.as_slice(), &vecf(&p["com"])));
            let want: Vec<f64> = p["com_jacobian"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(vecf)
                .collect();
            let got: Vec<f64> = j.transpose().iter().copied().collect();
            worst = worst.max(check(arm, "com jacobian", &got, &want));
        }
    }
    eprintln!(
        "dynamics vs Pinocchio {}: {} arms x {SAMPLES} states, worst relative error {worst:e}",
        res[0]["pinocchio"],
        ARMS.len()
    );
}
