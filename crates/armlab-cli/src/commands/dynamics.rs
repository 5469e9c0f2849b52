//! `armlab dynamics ROBOT --q .. [--qd ..] [--qdd .. | --tau ..] [--gravity X,Y,Z]
//! [--mass-matrix | --com] [--json]`: the toolbox's `inverseDynamics`, `forwardDynamics`,
//! `massMatrix` and `centerOfMass` at one state (armlab::dynamics; SI units, joint order the
//! model's, gravity default the tree's, `[0 0 0]` unless set here). `--time N` times the
//! inverse dynamics, mass matrix and forward dynamics over N calls at random states instead.

use crate::common;
use anyhow::{bail, Result};
use armlab::Model;
use serde_json::json;

/// Arguments of `armlab dynamics`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// Joint positions q1,...,qn (rad or m), or `home` (the default).
    #[arg(long, alias = "config", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Joint velocities (rad/s or m/s), default zero.
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Joint accelerations (rad/s^2 or m/s^2), default zero: prints the inverse dynamics.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "tau")]
    pub qdd: Option<String>,
    /// Joint torques (N m or N): prints the forward dynamics (accelerations) instead.
    #[arg(long, allow_hyphen_values = true)]
    pub tau: Option<String>,
    /// An external wrench `BODY=Tx,Ty,Tz,Fx,Fy,Fz` on a body, in the base frame with the
    /// moment about the base origin (the toolbox's `externalForce` without a configuration);
    /// repeatable.
    #[arg(long, value_name = "BODY=WRENCH", allow_hyphen_values = true)]
    pub fext: Vec<String>,
    /// Gravity X,Y,Z in the base frame (m/s^2, each within +-1000), replacing the robot's
    /// (default 0,0,0, as in MATLAB; Earth is 0,0,-9.81).
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Print the mass matrix at --q instead.
    #[arg(long, conflicts_with_all = ["com", "tau", "qdd"])]
    pub mass_matrix: bool,
    /// Print the centre of mass and its 3 x n Jacobian at --q instead.
    #[arg(long, conflicts_with_all = ["tau", "qdd"])]
    pub com: bool,
    /// Time the inverse dynamics, mass matrix and forward dynamics: N calls each (1 to
    /// 10,000,000) cycling through 1,000 random states (seed 7); prints ns per call.
    #[arg(long, value_name = "N", value_parser = common::in_range(1usize, 10_000_000))]
    pub time: Option<usize>,
    /// Print JSON (docs/cli-json.md).
    #[arg(long)]
    pub json: bool,
}

/// The largest gravity component `--gravity` takes (m/s^2).
pub const MAX_GRAVITY: f64 = 1000.0;

fn joint_vector(model: &Model, text: Option<&str>, what: &str) -> Result<Option<Vec<f64>>> {
    let Some(t) = text else { return Ok(None) };
    let v = common::parse_numbers(t, what)?;
    if v.len() != model.nq() {
        bail!(
            "{what}: {} values given but the robot has {} moving joints ({})",
            v.len(),
            model.nq(),
            model.config_joint_names().join(", ")
        );
    }
    Ok(Some(v))
}

fn load(a: &Args) -> Result<Model> {
    let mut tree = common::load_tree(&a.robot, &a.desc)?;
    if let Some(g) = &a.gravity {
        tree.set_gravity(parse_gravity(g)?)?;
    }
    Ok(tree.compile()?)
}

fn fext(model: &Model, items: &[String]) -> Result<Option<Vec<[f64; 6]>>> {
    if items.is_empty() {
        return Ok(None);
    }
    let mut ws = model.workspace();
    let mut out = vec![[0.0; 6]; model.num_bodies()];
    for item in items {
        let Some((body, w)) = item.split_once('=') else {
            bail!(
                "--fext: '{}' is not BODY=Tx,Ty,Tz,Fx,Fy,Fz",
                common::short_text(item)
            );
        };
        let w = common::parse_numbers(w, "--fext")?;
        if w.len() != 6 {
            bail!(
                "--fext {body}: expected 6 numbers Tx,Ty,Tz,Fx,Fy,Fz, got {}",
                w.len()
            );
        }
        let rows = model.external_force(&mut ws, body, &std::array::from_fn(|k| w[k]), None)?;
        for (o, r) in out.iter_mut().zip(rows) {
            for k in 0..6 {
                o[k] += r[k];
            }
        }
    }
    Ok(Some(out))
}

fn line(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = load(&a)?;
    if let Some(n) = a.time {
        return time(&a, &model, n);
    }
    let q = common::parse_config_as(
        &model,
        a.q.as_deref(),
        false,
        common::option_used(&["--q", "--config"]),
    )?;
    let qd = joint_vector(&model, a.qd.as_deref(), "--qd")?;
    let qdd = joint_vector(&model, a.qdd.as_deref(), "--qdd")?;
    let tau = joint_vector(&model, a.tau.as_deref(), "--tau")?;
    let fext = fext(&model, &a.fext)?;
    let mut ws = model.workspace();
    let joints = model.config_joint_names();
    let g = model.gravity();
    let base = json!({
        "robot": a.robot, "gravity": g.as_slice(), "joints": joints, "q": q,
    });
    let mut out = base.as_object().cloned().unwrap_or_default();
    if a.mass_matrix {
        let m = model.mass_matrix(&mut ws, &q)?;
        let rows: Vec<Vec<f64>> = (0..m.nrows())
            .map(|r| m.row(r).iter().copied().collect())
            .collect();
        if a.json {
            out.insert("mass_matrix".into(), json!(rows));
            return common::print_json(&out.into());
        }
        outln!(
            "mass matrix (kg m^2, kg), rows and columns {}:",
            joints.join(" ")
        );
        common::print_matrix(m);
        return Ok(());
    }
    if a.com {
        let (c, j) = model.center_of_mass(&mut ws, &q)?;
        let rows: Vec<Vec<f64>> = (0..3).map(|r| j.row(r).iter().copied().collect()).collect();
        if a.json {
            out.insert("mass".into(), json!(model.total_mass()));
            out.insert("com".into(), json!(c.as_slice()));
            out.insert("com_jacobian".into(), json!(rows));
            return common::print_json(&out.into());
        }
        outln!(
            "centre of mass (m, base frame; total mass {} kg): {}",
            model.total_mass(),
            line(c.as_slice())
        );
        outln!("its Jacobian (rows x y z, columns {}):", joints.join(" "));
        common::print_matrix(j);
        return Ok(());
    }
    out.insert(
        "qd".into(),
        json!(qd.clone().unwrap_or_else(|| vec![0.0; model.nq()])),
    );
    if let Some(tau) = &tau {
        let qdd = model.forward_dynamics(&mut ws, &q, qd.as_deref(), tau, fext.as_deref())?;
        if a.json {
            out.insert("tau".into(), json!(tau));
            out.insert("qdd".into(), json!(qdd));
            return common::print_json(&out.into());
        }
        outln!(
            "joint accelerations (rad/s^2 or m/s^2), {}:",
            joints.join(" ")
        );
        outln!("{}", line(qdd));
        return Ok(());
    }
    let t = model.inverse_dynamics(&mut ws, &q, qd.as_deref(), qdd.as_deref(), fext.as_deref())?;
    if a.json {
        out.insert(
            "qdd".into(),
            json!(qdd.unwrap_or_else(|| vec![0.0; model.nq()])),
        );
        out.insert("tau".into(), json!(t));
        return common::print_json(&out.into());
    }
    outln!("joint torques (N m or N), {}:", joints.join(" "));
    outln!("{}", line(t));
    Ok(())
}

/// `--time N`.
fn time(a: &Args, model: &Model, calls: usize) -> Result<()> {
    use rand::{Rng, SeedableRng};
    let n = model.nq();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let states: Vec<[Vec<f64>; 3]> = (0..1000)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let mut r = || (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            [q, r(), r()]
        })
        .collect();
    let mut ws = model.workspace();
    // Refuse a robot whose forward dynamics is singular before timing anything.
    model.forward_dynamics(
        &mut ws,
        &states[0][0],
        Some(&states[0][1]),
        &states[0][2],
        None,
    )?;
    let mut sink = 0.0;
    let mut timed = |f: &mut dyn FnMut(&[Vec<f64>; 3]) -> f64| {
        let t0 = std::time::Instant::now();
        for i in 0..calls {
            sink += f(&states[i % states.len()]);
        }
        t0.elapsed().as_secs_f64() * 1e9 / calls as f64
    };
    let id = timed(&mut |s| {
        model
            .inverse_dynamics(&mut ws, &s[0], Some(&s[1]), Some(&s[2]), None)
            .map_or(0.0, |t| t[0])
    });
    let mut ws = model.workspace();
    let mm = timed(&mut |s| model.mass_matrix(&mut ws, &s[0]).map_or(0.0, |m| m[(0, 0)]));
    let mut ws = model.workspace();
    let fd = timed(&mut |s| {
        model
            .forward_dynamics(&mut ws, &s[0], Some(&s[1]), &s[2], None)
            .map_or(0.0, |t| t[0])
    });
    if a.json {
        return common::print_json(&json!({
            "robot": a.robot, "nq": n, "calls": calls,
            "inverse_dynamics_ns": id, "mass_matrix_ns": mm, "forward_dynamics_ns": fd,
        }));
    }
    outln!("{} ({n} joints), ns per call over {calls} calls:", a.robot);
    outln!("  inverse dynamics (RNEA) {id:.1}");
    outln!("  mass matrix (CRBA)      {mm:.1}");
    outln!("  forward dynamics (ABA)  {fd:.1}");
    std::hint::black_box(sink);
    Ok(())
}

/// Gravity from `--gravity X,Y,Z` (each within +-[`MAX_GRAVITY`]).
fn parse_gravity(g: &str) -> Result<[f64; 3]> {
    let g = common::parse_numbers(g, "--gravity")?;
    if g.len() != 3 || g.iter().any(|v| v.abs() > MAX_GRAVITY) {
        bail!("--gravity: expected X,Y,Z, each within +-{MAX_GRAVITY} m/s^2");
    }
    Ok([g[0], g[1], g[2]])
}

/// `armlab traj --torques`: the joint torques along the trajectory and the effort report.
pub struct TrajTorques {
    /// The torques, `nq x m`.
    pub tau: nalgebra::DMatrix<f64>,
    /// Per joint: peak and samples over the effort limit.
    pub report: Vec<armlab::dynamics::EffortReport>,
    gravity: [f64; 3],
}

impl TrajTorques {
    /// The torques when `wanted` (`None` otherwise), with `gravity` replacing the robot's;
    /// prints a warning per joint that exceeds its effort limit.
    pub fn new(
        model: &Model,
        tr: &armlab::traj::Trajectory,
        wanted: bool,
        gravity: Option<&str>,
    ) -> Result<Option<Self>> {
        if !wanted {
            return Ok(None);
        }
        let with_g;
        let model = match gravity {
            Some(g) => {
                let mut tree = model.description().clone();
                tree.set_gravity(parse_gravity(g)?)?;
                with_g = tree.compile()?;
                &with_g
            }
            None => model,
        };
        let tau = model.trajectory_torques(&tr.q, &tr.qd, &tr.qdd)?;
        let report = model.effort_report(&tr.t, &tau);
        for r in &report {
            if let (Some(l), Some(t0), Some(t1)) = (r.limit, r.first_over_time, r.last_over_time) {
                eprintln!(
                    "warning: joint '{}' needs up to {:.6} (N m or N) at t = {} s, above its effort limit {l}: {} samples over, from t = {t0} s to {t1} s",
                    r.joint, r.peak, r.peak_time, r.samples_over
                );
            }
        }
        let g = model.gravity();
        Ok(Some(TrajTorques {
            tau,
            report,
            gravity: [g.x, g.y, g.z],
        }))
    }

    /// Adds `"gravity"`, `"tau"` (one list per sample) and `"effort"` (the report) to `out`.
    pub fn add_json(&self, out: &mut serde_json::Value, tau: Vec<Vec<f64>>) {
        if let Some(o) = out.as_object_mut() {
            o.insert("gravity".into(), json!(self.gravity));
            o.insert("tau".into(), json!(tau));
            o.insert("effort".into(), json!(self.report));
        }
    }

    /// Prints the torque table.
    pub fn print(&self) {
        outln!(
            "joint torques (inverse dynamics, gravity {:?} m/s^2):",
            self.gravity
        );
        outln!(
            "{:<12} {:>14} {:>12} {:>14}",
            "joint",
            "peak |tau|",
            "at t (s)",
            "effort limit"
        );
        for r in &self.report {
            let limit = r.limit.map_or("-".to_string(), |l| format!("{l}"));
            let flag = if r.samples_over > 0 { "  OVER" } else { "" };
            outln!(
                "{:<12} {:>14.6} {:>12.4} {:>14}{flag}",
                r.joint,
                r.peak,
                r.peak_time,
                limit
            );
        }
    }
}
