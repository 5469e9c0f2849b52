//! armlab::traj against independent peers: SciPy (`CubicSpline` clamped, `CubicHermiteSpline`,
//! `BPoly.from_derivatives`, `BSpline`, `Slerp`, and a LAPACK solve of the quintic's boundary
//! conditions) and Robotics Toolbox for Python (`jtraj`, `quintic`, `trapezoidal`), to 1e-12.
//!
//! The test writes the inputs to a JSON file, runs `tests/peers/traj_peers.py` in the venv
//! `target/venv-traj` made by `scripts/setup.d/60-traj-peers.sh` (scripts/test.sh runs it), and
//! compares. The reference numbers are made fresh by the peers every run; none are stored.

use armlab::spatial::{axang2rotm, rotx, rotz};
use armlab::traj::{
    bsplinepolytraj, cubic_spline_traj, cubicpolytraj, quinticpolytraj, rottraj, trapveltraj,
    CubicOptions, QuinticOptions, TimeScaling, Trajectory, TrapParam, TrapvelOptions,
};
use nalgebra::{DMatrix, Matrix3};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::Command;

const TOL: f64 = 1e-12;

/// Which samples' accelerations to leave out of a comparison.
type Skip = Box<dyn Fn(usize) -> bool>;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

fn linspace(a: f64, b: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|k| a + (b - a) * k as f64 / (m - 1) as f64)
        .collect()
}

/// `|got - want| <= TOL * max(1, |want|)` for every entry; `skip(c)` leaves sample `c`'s
/// accelerations out (a sample exactly on an acceleration jump, where either side is right).
fn compare(
    name: &str,
    what: &str,
    got: &DMatrix<f64>,
    want: &Value,
    skip: &dyn Fn(usize) -> bool,
) -> f64 {
    let want = want
        .as_array()
        .unwrap_or_else(|| panic!("{name}: no {what}"));
    assert_eq!(want.len(), got.nrows(), "{name} {what}: rows");
    let mut worst: f64 = 0.0;
    for (r, row) in want.iter().enumerate() {
        let row = row.as_array().unwrap();
        assert_eq!(row.len(), got.ncols(), "{name} {what}: samples");
        for (c, w) in row.iter().enumerate() {
            if what == "qdd" && skip(c) {
                continue;
            }
            let w = w.as_f64().unwrap();
            let err = (got[(r, c)] - w).abs() / w.abs().max(1.0);
            worst = worst.max(err);
            assert!(
                err <= TOL,
                "{name} {what}[{r}][{c}]: armlab {} vs peer {w} (relative error {err:e})",
                got[(r, c)]
            );
        }
    }
    worst
}

fn compare_traj(name: &str, tr: &Trajectory, res: &Value, skip: &dyn Fn(usize) -> bool) -> f64 {
    let r = &res[name];
    ["q", "qd", "qdd"]
        .iter()
        .zip([&tr.q, &tr.qd, &tr.qdd])
        .map(|(k, m)| compare(name, k, m, &r[*k], skip))
        .fold(0.0, f64::max)
}

#[test]
fn trajectories_agree_with_scipy_and_robotics_toolbox() {
    let py = root().join("target/venv-traj/bin/python");
    if !py.exists() {
        // scripts/test.sh runs the setup first and sets this: there the peers must be present.
        assert!(
            std::env::var_os("ARMLAB_REQUIRE_PEERS").is_none(),
            "{} is missing (scripts/setup.d/60-traj-peers.sh failed?)",
            py.display()
        );
        eprintln!(
            "\n\n*** SKIPPED: {} is missing, so armlab::traj was NOT compared with SciPy and \
             Robotics Toolbox for Python: run scripts/setup.d/60-traj-peers.sh (scripts/test.sh does) ***\n",
            py.display()
        );
        return;
    }
    let mut cases = Vec::new();
    let mut checks: Vec<(String, Trajectory, Skip)> = Vec::new();
    let never = || -> Skip { Box::new(|_| false) };

    // --- Cubic: C2 spline with clamped ends vs SciPy CubicSpline, uneven times, 3 rows.
    let w = DMatrix::from_row_slice(
        3,
        5,
        &[
            0.0, 0.8, -0.4, 1.3, 0.2, 1.0, 1.2, 0.9, 0.0, -0.5, -2.0, -1.0, 0.5, 0.5, 3.0,
        ],
    );
    let tp = [0.0, 0.6, 1.9, 2.5, 4.0];
    let t = linspace(-0.0, 4.0, 57);
    let (v0, vf) = ([0.3, 0.0, -1.0], [0.0, 0.7, 2.0]);
    let tr = cubic_spline_traj(&w, &tp, &t, &v0, &vf).unwrap();
    cases.push(
        json!({"name": "cubic_clamped", "kind": "cubic_clamped", "wpts": rows(&w),
        "tpts": tp, "v_start": v0, "v_end": vf, "t": t}),
    );
    checks.push(("cubic_clamped".into(), tr, never()));

    // --- cubicpolytraj, toolbox defaults (zero velocity at every waypoint) and given
    // velocities, vs SciPy CubicHermiteSpline.
    let tr = cubicpolytraj(&w, &tp, &t, &CubicOptions::default()).unwrap();
    cases.push(
        json!({"name": "cubic_default", "kind": "cubic_hermite", "wpts": rows(&w),
        "tpts": tp, "vel": rows(&DMatrix::<f64>::zeros(3, 5)), "t": t}),
    );
    checks.push(("cubic_default".into(), tr, never()));
    let vel = DMatrix::from_row_slice(
        3,
        5,
        &[
            0.1, 0.5, -0.2, 0.0, 1.0, 0.0, 0.0, 0.3, -0.3, 0.0, 2.0, 1.0, 0.0, -1.0, 0.5,
        ],
    );
    let o = CubicOptions {
        velocity_boundary_condition: Some(vel.clone()),
    };
    let tr = cubicpolytraj(&w, &tp, &t, &o).unwrap();
    cases.push(
        json!({"name": "cubic_velocities", "kind": "cubic_hermite", "wpts": rows(&w),
        "tpts": tp, "vel": rows(&vel), "t": t}),
    );
    checks.push(("cubic_velocities".into(), tr, never()));

    // --- One segment: cubicpolytraj's default is SciPy's clamped CubicSpline with zero ends.
    let w2 = DMatrix::from_row_slice(2, 2, &[0.5, -1.0, 0.0, 2.0]);
    let t2 = linspace(0.0, 1.5, 31);
    let tr = cubicpolytraj(&w2, &[0.0, 1.5], &t2, &CubicOptions::default()).unwrap();
    cases.push(
        json!({"name": "cubic_one_segment", "kind": "cubic_clamped", "wpts": rows(&w2),
        "tpts": [0.0, 1.5], "v_start": [0.0, 0.0], "v_end": [0.0, 0.0], "t": t2}),
    );
    checks.push(("cubic_one_segment".into(), tr, never()));

    // --- Quintic with velocities and accelerations at every waypoint vs SciPy BPoly and a
    // LAPACK solve of the boundary conditions; defaults too.
    let acc = DMatrix::from_row_slice(
        3,
        5,
        &[
            0.0, 1.0, -2.0, 0.5, 0.0, 0.3, 0.0, 0.0, 1.0, -1.0, 0.0, -3.0, 2.0, 0.0, 0.0,
        ],
    );
    let o = QuinticOptions {
        velocity_boundary_condition: Some(vel.clone()),
        acceleration_boundary_condition: Some(acc.clone()),
    };
    let tr = quinticpolytraj(&w, &tp, &t, &o).unwrap();
    for kind in ["quintic_bpoly", "quintic_closed_form"] {
        let name = format!("{kind}_given");
        cases.push(
            json!({"name": name, "kind": kind, "wpts": rows(&w), "tpts": tp,
            "vel": rows(&vel), "acc": rows(&acc), "t": t}),
        );
        checks.push((name, tr.clone(), never()));
    }
    let tr = quinticpolytraj(&w, &tp, &t, &QuinticOptions::default()).unwrap();
    let z = rows(&DMatrix::<f64>::zeros(3, 5));
    cases.push(
        json!({"name": "quintic_default", "kind": "quintic_bpoly", "wpts": rows(&w),
        "tpts": tp, "vel": z, "acc": z, "t": t}),
    );
    checks.push(("quintic_default".into(), tr, never()));

    // --- RTB jtraj (multi-joint quintic, zero end accelerations) and quintic (scalar).
    let (q0, qf) = ([0.1, -0.4, 1.2, 0.0], [1.0, 0.3, -0.5, 2.0]);
    let (qd0, qd1) = ([0.0, 0.5, 0.0, -1.0], [0.2, 0.0, 0.0, 0.0]);
    let tf = 2.5;
    let t3 = linspace(0.0, tf, 51);
    let w4 = DMatrix::from_fn(4, 2, |r, c| if c == 0 { q0[r] } else { qf[r] });
    let v4 = DMatrix::from_fn(4, 2, |r, c| if c == 0 { qd0[r] } else { qd1[r] });
    let o = QuinticOptions {
        velocity_boundary_condition: Some(v4),
        ..Default::default()
    };
    let tr = quinticpolytraj(&w4, &[0.0, tf], &t3, &o).unwrap();
    cases.push(
        json!({"name": "rtb_jtraj", "kind": "rtb_jtraj", "q0": q0, "qf": qf,
        "qd0": qd0, "qd1": qd1, "t": t3}),
    );
    checks.push(("rtb_jtraj".into(), tr, never()));
    let w1 = DMatrix::from_row_slice(1, 2, &[2.0, -1.0]);
    let v1 = DMatrix::from_row_slice(1, 2, &[0.5, -0.25]);
    let o = QuinticOptions {
        velocity_boundary_condition: Some(v1),
        ..Default::default()
    };
    let tr = quinticpolytraj(&w1, &[0.0, tf], &t3, &o).unwrap();
    cases.push(
        json!({"name": "rtb_quintic", "kind": "rtb_quintic", "q0": 2.0, "qf": -1.0,
        "qd0": 0.5, "qdf": -0.25, "t": t3}),
    );
    checks.push(("rtb_quintic".into(), tr, never()));

    // --- RTB trapezoidal: the toolbox-default shape (EndTime alone: a third accelerating,
    // RTB's default V = 1.5 d / T) and EndTime with PeakVelocity.
    for (name, q0, qf, v, m) in [
        ("rtb_trapezoidal_default", 0.5, 2.0, None, 40usize),
        ("rtb_trapezoidal_v", 1.0, -2.0, Some(2.0), 61),
        ("rtb_trapezoidal_triangle", 0.0, 1.0, Some(2.0 / 1.8), 37),
    ] {
        let w = DMatrix::from_row_slice(1, 2, &[q0, qf]);
        let o = TrapvelOptions {
            end_time: Some(TrapParam::Scalar(1.8)),
            peak_velocity: v.map(TrapParam::Scalar),
            ..Default::default()
        };
        let tr = trapveltraj(&w, m, &o).unwrap();
        // Phase boundaries of the profile, from its definition (d = V (T - Ta)).
        let d = (qf - q0).abs();
        let vv = v.unwrap_or(1.5 * d / 1.8);
        let ta = 1.8 - d / vv;
        let ts = tr.t.clone();
        let skip = move |c: usize| [ta, 1.8 - ta, 1.8].iter().any(|b| (ts[c] - b).abs() < 1e-9);
        cases.push(
            json!({"name": name, "kind": "rtb_trapezoidal", "q0": q0, "qf": qf, "V": v,
            "t": tr.t}),
        );
        checks.push((name.into(), tr, Box::new(skip)));
    }

    // --- B-spline vs SciPy BSpline on the same clamped uniform knots.
    let ctrl = DMatrix::from_row_slice(
        2,
        7,
        &[
            0.0, 1.0, 3.0, 2.0, 5.0, 4.0, 6.0, 0.0, 2.0, -1.0, 1.0, 0.0, 3.0, 2.0,
        ],
    );
    let tb = linspace(1.0, 5.0, 45);
    let tr = bsplinepolytraj(&ctrl, [1.0, 5.0], &tb).unwrap();
    cases.push(
        json!({"name": "bspline", "kind": "bspline", "ctrl": rows(&ctrl),
        "t_interval": [1.0, 5.0], "t": tb}),
    );
    checks.push(("bspline".into(), tr, never()));

    // --- SLERP vs SciPy's Slerp.
    let r0 = rotz(0.4) * rotx(-1.0);
    let rf = axang2rotm([1.0, 2.0, -0.5, 2.9]) * r0;
    let ts = linspace(0.5, 2.0, 16);
    let rt = rottraj(&r0, &rf, [0.5, 2.0], &ts, &TimeScaling::Linear).unwrap();
    let m3 = |m: &Matrix3<f64>| {
        (0..3)
            .map(|r| (0..3).map(|c| m[(r, c)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    cases.push(
        json!({"name": "slerp", "kind": "slerp", "r0": m3(&r0), "rf": m3(&rf),
        "t_interval": [0.5, 2.0], "t": ts}),
    );

    // --- Run the peers.
    let dir = std::env::temp_dir().join(format!("armlab-traj-peers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (inp, out) = (dir.join("cases.json"), dir.join("peers.json"));
    std::fs::write(&inp, serde_json::to_vec(&json!({"cases": cases})).unwrap()).unwrap();
    let script = root().join("crates/armlab/tests/peers/traj_peers.py");
    let run = Command::new(&py)
        .arg(&script)
        .arg(&inp)
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "the peer script failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let peers: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let res = &peers["results"];
    eprintln!("peers: {}", peers["versions"]);

    for (name, tr, skip) in &checks {
        let worst = compare_traj(name, tr, res, skip.as_ref());
        eprintln!("{name}: worst relative difference {worst:e}");
    }
    let want = res["slerp"]["r"].as_array().unwrap();
    assert_eq!(want.len(), ts.len());
    for (c, m) in want.iter().enumerate() {
        for r in 0..3 {
            for k in 0..3 {
                let w = m[r][k].as_f64().unwrap();
                assert!(
                    (rt.r[c][(r, k)] - w).abs() <= TOL,
                    "slerp sample {c} ({r},{k})"
                );
            }
        }
    }
}
