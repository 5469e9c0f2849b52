//! Used by `conformance/run.sh`: imports a URDF, draws seeded random configurations and prints,
//! as JSON on stdout, every link's pose and base-frame Jacobian at each.
//!
//! ```text
//! cargo run --release -p armlab-urdf --example conformance_probe -- FILE.urdf PACKAGE_DIR SAMPLES SEED
//! ```
//!
//! Output: `{"ok": false, "error": MESSAGE}` for a refused file, else `{"ok": true, "nq": n,
//! "q_names": [..], "warnings": [..], "samples": [{"values": {joint: value, ..}, "links": {link:
//! {"T": 16 numbers row-major, "J": 6*nq numbers row-major, rows [wx wy wz vx vy vz]}}}]}`.
//! `mimic` maps each mimic joint to `[target, multiplier, offset]`; `values` holds every moving joint, mimic joints included (their value is
//! `multiplier * q[target] + offset`).

use armlab::JacobianFrame;
use armlab_urdf::{import_file, ImportOptions, SearchPath};
use serde_json::{json, Map, Value};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: conformance_probe FILE.urdf PACKAGE_DIR SAMPLES SEED");
        std::process::exit(2);
    }
    let samples: usize = args[3].parse().expect("SAMPLES is a count");
    let seed: u64 = args[4].parse().expect("SEED is an integer");
    let mut sp = SearchPath::new();
    sp.push(&args[2]);
    let opts = ImportOptions {
        search_path: sp,
        source_name: None,
    };
    let out = match run(&args[1], &opts, samples, seed) {
        Ok(v) => v,
        Err(e) => json!({"ok": false, "error": e}),
    };
    println!("{}", serde_json::to_string(&out).expect("JSON"));
}

fn run(path: &str, opts: &ImportOptions, samples: usize, seed: u64) -> Result<Value, String> {
    let imp = import_file(path, opts).map_err(|e| e.to_string())?;
    let model = imp.tree.compile().map_err(|e| e.to_string())?;
    let mut ws = model.workspace();
    let nq = model.nq();
    let frames: Vec<_> = (0..model.num_frames())
        .map(|i| model.frame(&model.frame_names()[i]).expect("own frame"))
        .collect();
    let mut mimic = Map::new();
    for &f in &frames[1..] {
        if let Some((k, m, o)) = model.mimic_of(f) {
            let target = model.config_joint_names()[k].to_string();
            mimic.insert(
                model.joint_name(f).unwrap_or("").to_string(),
                json!([target, m, o]),
            );
        }
    }
    let mut out_samples = Vec::new();
    for s in 0..samples {
        let q = model.random_configuration_seeded(seed.wrapping_add(s as u64));
        let mut values = Map::new();
        for &f in &frames[1..] {
            let v = if let Some(k) = model.q_index(f) {
                q[k]
            } else if let Some((k, m, o)) = model.mimic_of(f) {
                m * q[k] + o
            } else {
                continue;
            };
            values.insert(model.joint_name(f).unwrap_or("").to_string(), json!(v));
        }
        let mut kin = model
            .forward_kinematics(&mut ws, &q)
            .map_err(|e| e.to_string())?;
        let mut links = Map::new();
        for &f in &frames {
            let t = kin.pose(f).to_homogeneous();
            let tv: Vec<f64> = (0..4)
                .flat_map(|r| (0..4).map(move |c| (r, c)))
                .map(|(r, c)| t[(r, c)])
                .collect();
            let j = kin.jacobian(f, JacobianFrame::Base);
            let jv: Vec<f64> = (0..6)
                .flat_map(|r| (0..nq).map(move |c| (r, c)))
                .map(|(r, c)| j[(r, c)])
                .collect();
            links.insert(model.frame_name(f).to_string(), json!({"T": tv, "J": jv}));
        }
        out_samples.push(json!({"values": values, "links": links}));
    }
    Ok(json!({
        "ok": true,
        "nq": nq,
        "q_names": model.config_joint_names(),
        "mimic": mimic,
        "warnings": imp.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "samples": out_samples,
    }))
}
