//! `armlab traj trapvel|cubic|quintic|bspline ROBOT --waypoints "q1,..,qn;..." [--times ..]
//! [--samples N] [--degrees] [--json | --csv FILE] [--plot FILE.svg|png]`: joint trajectories
//! through waypoints (the toolbox's `trapveltraj`, `cubicpolytraj`, `quinticpolytraj`,
//! `bsplinepolytraj`).

use crate::common;
use anyhow::{bail, Context, Result};
use armlab::error::{Fixed, Short};
use armlab::traj::{
    bsplinepolytraj, cubicpolytraj, quinticpolytraj, trapveltraj, trapveltraj_limits, CubicOptions,
    QuinticOptions, Trajectory, TrapLimits, TrapParam, TrapvelOptions,
};
use armlab::Model;
use nalgebra::DMatrix;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Trapezoidal velocity, rest to rest at each waypoint (`trapveltraj`).
    Trapvel,
    /// Piecewise cubic, at rest at each waypoint (`cubicpolytraj`, default velocities).
    Cubic,
    /// Piecewise quintic, at rest at each waypoint (`quinticpolytraj`, default conditions).
    Quintic,
    /// Cubic B-spline with the waypoints as control points (`bsplinepolytraj`).
    Bspline,
}

/// Arguments of `armlab traj`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The generator: trapvel, cubic, quintic or bspline.
    #[arg(value_enum)]
    pub kind: Kind,
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// The waypoints (control points for bspline): configurations separated by `;`, each
    /// q1,...,qn (radians unless --degrees), at least two (four for bspline).
    #[arg(long, allow_hyphen_values = true)]
    pub waypoints: String,
    /// Times t1,..,tp of the waypoints, strictly increasing (default 0, 1, ..., p-1). For
    /// trapvel they set each segment's duration (EndTime) and cannot be combined with
    /// --max-acceleration; for bspline give the interval as two times t0,tf (default 0,p-1).
    #[arg(long, allow_hyphen_values = true)]
    pub times: Option<String>,
    /// Number of samples, evenly spaced from the first to the last time (2 to 1,000,000).
    #[arg(long, default_value_t = 101)]
    pub samples: usize,
    /// Read --waypoints (and --max-velocity / --max-acceleration) in degrees; the output stays
    /// in radians.
    #[arg(long)]
    pub degrees: bool,
    /// trapvel only: the fastest joint-synchronised profile under these acceleration limits,
    /// one per joint (rad/s^2, or deg/s^2 with --degrees), instead of the toolbox's timing.
    #[arg(long, allow_hyphen_values = true)]
    pub max_acceleration: Option<String>,
    /// trapvel with --max-acceleration: speed limits, one per joint (default: the robot's).
    #[arg(long, allow_hyphen_values = true, requires = "max_acceleration")]
    pub max_velocity: Option<String>,
    /// Print JSON: `{"t": [..], "q": [[..]], "qd": [[..]], "qdd": [[..]]}`, one inner list per
    /// sample (see docs/cli-json.md).
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Write the samples as CSV: `t,q_<joint>..,qd_<joint>..,qdd_<joint>..`, one row per sample.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw q, qd, qdd against t with the joint limits to an SVG or PNG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also report the joint torques along the trajectory (inverse dynamics, no external
    /// wrenches) and flag the joints whose torque exceeds the description's effort limit.
    #[arg(long)]
    pub torques: bool,
    /// Gravity X,Y,Z for --torques, m/s^2 (default the robot's: 0,0,0 as in MATLAB).
    #[arg(long, allow_hyphen_values = true, requires = "torques")]
    pub gravity: Option<String>,
}

/// Parses `"q1,..,qn;q1,..,qn;.."` into an `n x p` matrix (one column per waypoint).
pub fn parse_waypoints(text: &str, n: usize, degrees: bool) -> Result<DMatrix<f64>> {
    let groups: Vec<&str> = text
        .split(';')
        .map(str::trim)
        .filter(|g| !g.is_empty())
        .collect();
    if groups.is_empty() {
        bail!("--waypoints: no waypoints given");
    }
    let mut m = DMatrix::zeros(n, groups.len());
    for (k, g) in groups.iter().enumerate() {
        let what = format!("--waypoints, waypoint {}", k + 1);
        let v = common::parse_numbers(g, &what)?;
        if v.len() != n {
            bail!(
                "{what} has {} values but the robot has {n} moving joints",
                v.len()
            );
        }
        for (i, x) in v.into_iter().enumerate() {
            m[(i, k)] = if degrees { x.to_radians() } else { x };
        }
    }
    Ok(m)
}

/// Errors for waypoints outside the joint limits, naming the waypoint and joint.
fn check_limits(model: &Model, wpts: &DMatrix<f64>) -> Result<()> {
    let names = model.config_joint_names();
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    for k in 0..wpts.ncols() {
        for i in 0..wpts.nrows() {
            let v = wpts[(i, k)];
            if v < lo[i] || v > hi[i] {
                bail!(
                    "--waypoints, waypoint {}: joint '{}' = {} rad is outside its limits [{}, {}] rad",
                    k + 1,
                    names[i],
                    Short(v),
                    Short(lo[i]),
                    Short(hi[i])
                );
            }
        }
    }
    Ok(())
}

fn parse_per_joint(text: &str, what: &str, n: usize, degrees: bool) -> Result<Vec<f64>> {
    let mut v = common::parse_numbers(text, what)?;
    if v.len() != n {
        bail!(
            "{what} has {} values but the robot has {n} moving joints",
            v.len()
        );
    }
    if degrees {
        v.iter_mut().for_each(|x| *x = x.to_radians());
    }
    Ok(v)
}

/// `--times` must strictly increase (the library's check says `timePoints`; this names the
/// option).
fn check_increasing(t: &[f64]) -> Result<()> {
    for i in 1..t.len() {
        if t[i] <= t[i - 1] {
            bail!(
                "--times: time {} ({}) is not after time {} ({})",
                i + 1,
                Short(t[i]),
                i,
                Short(t[i - 1])
            );
        }
    }
    Ok(())
}

/// The largest `--times` magnitude, seconds (about 32 years): any larger span is no joint
/// trajectory, and sums of such times stay far from overflow.
pub const MAX_TIME_S: f64 = 1e9;

fn linspace(a: f64, b: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|k| a + (b - a) * k as f64 / (m - 1) as f64)
        .collect()
}

/// Computes the trajectory the arguments ask for.
fn compute(a: &Args, model: &Model, wpts: &DMatrix<f64>) -> Result<Trajectory> {
    let (n, p) = wpts.shape();
    if a.samples < 2 || a.samples > armlab::traj::MAX_SAMPLES {
        bail!(
            "--samples {} is out of range: 2 to {}",
            a.samples,
            armlab::traj::MAX_SAMPLES
        );
    }
    if a.kind != Kind::Trapvel && a.max_acceleration.is_some() {
        bail!("--max-acceleration applies to trapvel only");
    }
    let times = a
        .times
        .as_deref()
        .map(|t| common::parse_numbers(t, "--times"))
        .transpose()?;
    if let Some(t) = &times {
        if let Some(x) = t.iter().find(|x| x.abs() > MAX_TIME_S) {
            bail!(
                "--times: {} is outside {}..={} s",
                Short(*x),
                Short(-MAX_TIME_S),
                Short(MAX_TIME_S)
            );
        }
    }
    let default_times = || (0..p).map(|k| k as f64).collect::<Vec<f64>>();
    Ok(match a.kind {
        Kind::Trapvel => match (&a.max_acceleration, &times) {
            (Some(_), Some(_)) => bail!(
                "--times and --max-acceleration exclude each other: the limits set the timing"
            ),
            (Some(acc), None) => {
                let acc = parse_per_joint(acc, "--max-acceleration", n, a.degrees)?;
                let vel = a
                    .max_velocity
                    .as_deref()
                    .map(|v| parse_per_joint(v, "--max-velocity", n, a.degrees))
                    .transpose()?;
                let lim = TrapLimits::from_model(model, vel, acc)?;
                trapveltraj_limits(wpts, a.samples, &lim)?
            }
            (None, t) => {
                let end_time = match t {
                    None => None,
                    Some(t) => {
                        if t.len() != p {
                            bail!("--times has {} values but there are {p} waypoints", t.len());
                        }
                        check_increasing(t)?;
                        let d = DMatrix::from_fn(n, p - 1, |_, j| t[j + 1] - t[j]);
                        Some(TrapParam::PerSegment(d))
                    }
                };
                let mut tr = trapveltraj(
                    wpts,
                    a.samples,
                    &TrapvelOptions {
                        end_time,
                        ..Default::default()
                    },
                )?;
                if let Some(t) = t {
                    // Shift to the first waypoint's time (both within MAX_TIME_S: finite).
                    tr.t.iter_mut().for_each(|x| *x += t[0]);
                }
                tr
            }
        },
        Kind::Cubic | Kind::Quintic => {
            let tp = times.unwrap_or_else(default_times);
            check_increasing(&tp)?;
            let ts = linspace(tp[0], tp[tp.len() - 1], a.samples);
            if a.kind == Kind::Cubic {
                cubicpolytraj(wpts, &tp, &ts, &CubicOptions::default())?
            } else {
                quinticpolytraj(wpts, &tp, &ts, &QuinticOptions::default())?
            }
        }
        Kind::Bspline => {
            let ti = times.unwrap_or_else(|| vec![0.0, (p - 1) as f64]);
            if ti.len() != 2 {
                bail!(
                    "--times for bspline is the interval t0,tf: {} values given",
                    ti.len()
                );
            }
            check_increasing(&ti)?;
            let ts = linspace(ti[0], ti[1], a.samples);
            bsplinepolytraj(wpts, [ti[0], ti[1]], &ts)?
        }
    })
}

/// Writes `bytes` to `path` atomically (temporary file and rename).
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(armlab_io::write_atomic(path, bytes)?)
}

/// The CSV document: a header, then one row per sample, values in Rust's shortest round-trip
/// form.
pub fn csv(names: &[&str], tr: &Trajectory) -> String {
    let mut s = String::from("t");
    for pre in ["q", "qd", "qdd"] {
        for name in names {
            let _ = write!(s, ",{pre}_{name}");
        }
    }
    s.push('\n');
    for c in 0..tr.t.len() {
        let _ = write!(s, "{}", tr.t[c]);
        for m in [&tr.q, &tr.qd, &tr.qdd] {
            for i in 0..m.nrows() {
                let _ = write!(s, ",{}", m[(i, c)]);
            }
        }
        s.push('\n');
    }
    s
}

fn per_sample(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.ncols())
        .map(|c| m.column(c).iter().copied().collect())
        .collect()
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    if let Some(p) = &a.plot {
        armlab_viz::Format::from_path(p)?;
    }
    let model = common::load_model(&a.robot, &a.desc)?;
    let n = model.nq();
    let wpts = parse_waypoints(&a.waypoints, n, a.degrees)?;
    if a.kind != Kind::Bspline {
        check_limits(&model, &wpts)?;
    }
    let tr = compute(&a, &model, &wpts).context(match a.kind {
        Kind::Trapvel => "trapveltraj",
        Kind::Cubic => "cubicpolytraj",
        Kind::Quintic => "quinticpolytraj",
        Kind::Bspline => "bsplinepolytraj",
    })?;
    let names = model.config_joint_names();
    // Speeds above the robot's limits: a warning per joint (the toolbox forms do not know them).
    let mut peak = vec![(0.0f64, 0.0f64); n];
    for c in 0..tr.t.len() {
        for (i, pk) in peak.iter_mut().enumerate() {
            pk.0 = pk.0.max(tr.qd[(i, c)].abs());
            pk.1 = pk.1.max(tr.qdd[(i, c)].abs());
        }
    }
    for (i, v) in model.max_velocities().iter().enumerate() {
        if let Some(v) = v {
            if peak[i].0 > v * (1.0 + 1e-9) {
                eprintln!(
                    "warning: joint '{}' reaches {} rad/s, above its speed limit {} rad/s",
                    names[i],
                    Fixed(peak[i].0, 6),
                    Fixed(*v, 6)
                );
            }
        }
    }
    if let Some(path) = &a.plot {
        let plot = armlab_viz::TrajectoryPlot {
            t: tr.t.clone(),
            names: names.iter().map(|s| s.to_string()).collect(),
            q: (0..n)
                .map(|i| tr.q.row(i).iter().copied().collect())
                .collect(),
            qd: (0..n)
                .map(|i| tr.qd.row(i).iter().copied().collect())
                .collect(),
            qdd: (0..n)
                .map(|i| tr.qdd.row(i).iter().copied().collect())
                .collect(),
            position_limits: (0..n)
                .map(|i| [model.lower_limits()[i], model.upper_limits()[i]])
                .collect(),
            velocity_limits: model.max_velocities().to_vec(),
            acceleration_limits: match &a.max_acceleration {
                Some(acc) => parse_per_joint(acc, "--max-acceleration", n, a.degrees)?
                    .into_iter()
                    .map(Some)
                    .collect(),
                None => vec![None; n],
            },
            unit: "rad".into(),
            title: Some(format!("{} trajectory, {}", kind_name(a.kind), a.robot)),
        };
        armlab_viz::write_figure(path, &armlab_viz::render_trajectory_plot(&plot))?;
    }
    if let Some(path) = &a.csv {
        write_file(path, csv(&names, &tr).as_bytes())?;
    }
    let torques = super::dynamics::TrajTorques::new(&model, &tr, a.torques, a.gravity.as_deref())?;
    if a.json {
        let mut out = serde_json::json!({
            "t": tr.t,
            "q": per_sample(&tr.q),
            "qd": per_sample(&tr.qd),
            "qdd": per_sample(&tr.qdd),
        });
        if let Some(t) = &torques {
            t.add_json(&mut out, per_sample(&t.tau));
        }
        return common::print_json(&out);
    }
    let (t0, t1) = (tr.t[0], tr.t[tr.t.len() - 1]);
    outln!(
        "{} trajectory: {} waypoints, {} samples from {} s to {} s ({} s)",
        kind_name(a.kind),
        wpts.ncols(),
        tr.t.len(),
        Short(t0),
        Short(t1),
        Short(t1 - t0)
    );
    outln!("{:<12} {:>14} {:>14}", "joint", "peak |qd|", "peak |qdd|");
    for (i, name) in names.iter().enumerate() {
        outln!(
            "{name:<12} {:>14} {:>14}",
            Fixed(peak[i].0, 6).to_string(),
            Fixed(peak[i].1, 6).to_string()
        );
    }
    if let Some(t) = &torques {
        t.print();
    }
    for (what, p) in [("csv", &a.csv), ("plot", &a.plot)] {
        if let Some(p) = p {
            outln!("wrote {what} {}", p.display());
        }
    }
    Ok(())
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Trapvel => "trapvel",
        Kind::Cubic => "cubic",
        Kind::Quintic => "quintic",
        Kind::Bspline => "bspline",
    }
}
