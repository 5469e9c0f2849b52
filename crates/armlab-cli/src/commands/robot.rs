//! `armlab robot [--transport ..] status|enable|disable|reference|jog|follow|move`: drive the
//! Mover6.

use crate::common;
use anyhow::{bail, Context, Result};
use armlab::robots::MOVER6_NUM_JOINTS;
use armlab_robot::driver::{
    ArmStatus, Driver, DriverConfig, Joints, MotionReport, Plan, Progress, TrajectoryPoint,
};
use armlab_robot::linear::{LineTarget, LinearOptions, LinearPlanner, LinearScaling};
use armlab_robot::spec::{DynDriver, OpenOptions, TransportSpec};
use std::io::Write;
use std::time::Duration;

/// Arguments of `armlab robot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// `sim` (an in-process simulated arm, referenced at home), `socketcan:IFACE` (Linux
    /// SocketCAN, e.g. `socketcan:can0`) or `socketcand:HOST:PORT` (e.g. an `armlab sim`);
    /// the grammar is armlab-robot's `spec` module's.
    #[arg(long, default_value = "sim", global = true)]
    pub transport: String,
    /// The socketcand bus name.
    #[arg(long, default_value = "can0", global = true)]
    pub channel: String,
    /// With `--transport sim`: run on a virtual clock (as fast as possible, no real time).
    #[arg(long, global = true)]
    pub virtual_time: bool,
    /// Control cycle, milliseconds (1..=50: the modules' watchdog trips after about 50 ms).
    #[arg(long, default_value_t = 20, global = true,
          value_parser = common::in_range(1u64, 50))]
    pub cycle_ms: u64,
    /// Fraction of the maximum joint speeds for `move` (0.001..=1). A motion may last at most
    /// 3600 s and 360000 cycles (armlab_robot's `Plan::MAX_DURATION_S` and `MAX_CYCLES`).
    #[arg(long, default_value_t = 0.5, global = true,
          value_parser = common::in_range(MIN_SPEED, 1.0))]
    pub speed: f64,
    /// Reply timeout, milliseconds (1..=60000).
    #[arg(long, default_value_t = 200, global = true,
          value_parser = common::in_range(1u64, 60_000))]
    pub timeout_ms: u64,
    /// Print JSON (schemas in `docs/robot.md`).
    #[arg(long, global = true)]
    pub json: bool,
    /// What to do.
    #[command(subcommand)]
    pub action: Action,
}

/// `armlab robot` sub-commands.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Read every joint's position, error bits and referenced flag.
    Status,
    /// Reset errors and enable the motors.
    Enable,
    /// Disable the motors.
    Disable,
    /// Reference every joint (drives each to its reference mark).
    Reference,
    /// Jog by joint velocities for a time, ramping up and down.
    Jog {
        /// Joint velocities v1,...,v6 (rad/s unless --degrees).
        #[arg(long, allow_hyphen_values = true)]
        velocity: String,
        /// Seconds (0.001..=3600).
        #[arg(long, value_parser = common::in_range(0.001, Plan::MAX_DURATION_S))]
        duration: f64,
        /// Read --velocity in deg/s.
        #[arg(long)]
        degrees: bool,
    },
    /// Follow a timed joint trajectory from a JSON file: `[{"time_s": t, "q": [q1,..,q6]}, ..]`
    /// (seconds from the start, radians; times increasing; optional `"qd"` velocities, rad/s),
    /// or the output of `armlab traj --json` (`{"t": [..], "q": [[..]], "qd": [[..]], ..}`).
    /// With velocities at every point the arm follows the cubic Hermite spline through the
    /// points; without, straight lines between them.
    Follow {
        /// The trajectory file.
        #[arg(long)]
        file: std::path::PathBuf,
    },
    /// Move to a configuration (--config) or to a flange pose solved by IK (--target); with
    /// --linear the flange moves to --target along a straight line (IK at every control cycle,
    /// all planned and checked before the arm moves: refused, with the reason, if the line
    /// passes a singularity, leaves the joint limits, needs a change of IK branch, leaves the
    /// reach of IK, or needs more than a joint's speed; see docs/robot.md).
    Move {
        /// Joint values q1,...,q6 (radians unless --degrees), or `home`.
        #[arg(long, allow_hyphen_values = true, conflicts_with = "target")]
        config: Option<String>,
        /// Flange (link6) pose `x,y,z` (position only) or `x,y,z,roll,pitch,yaw` (URDF rpy) in
        /// metres and radians (angles in degrees with --degrees), in base_link; solved with
        /// numeric IK seeded at the current joints.
        #[arg(long, allow_hyphen_values = true)]
        target: Option<String>,
        /// Read angles in degrees.
        #[arg(long)]
        degrees: bool,
        /// Move the flange along the straight line to --target (a position-only target keeps
        /// the current orientation); timed from the joint speeds and --speed.
        #[arg(long, requires = "target")]
        linear: bool,
        /// With --linear: the duration in seconds, (0, 600] (default: the shortest within
        /// --speed of every joint's maximum; a duration that needs more than a joint's maximum
        /// speed is refused).
        #[arg(long, requires = "linear")]
        duration: Option<f64>,
        /// With --linear: the time scaling along the line.
        #[arg(long, value_enum, default_value = "trapezoid")]
        time_scaling: TimeScalingArg,
    },
}

/// `--time-scaling` of `move --linear`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TimeScalingArg {
    /// Trapezoidal speed along the line, ramping as `move` does.
    Trapezoid,
    /// The rest-to-rest quintic (smooth start and stop).
    Quintic,
}

type Dyn = DynDriver;

/// The lowest `--speed`: slower moves of any joint across its range would outlast the one
/// hour a plan may take.
pub const MIN_SPEED: f64 = 1e-3;

fn open(a: &Args) -> Result<Dyn> {
    let config = DriverConfig {
        cycle: Duration::from_millis(a.cycle_ms),
        speed_fraction: a.speed,
        reply_timeout: Duration::from_millis(a.timeout_ms),
        ..DriverConfig::mover6()
    };
    let spec: TransportSpec = a
        .transport
        .parse()
        .map_err(|e| anyhow::anyhow!("--transport: {e}"))?;
    if a.virtual_time && spec != TransportSpec::Sim {
        bail!("--virtual-time only applies to --transport sim");
    }
    let options = OpenOptions {
        channel: a.channel.clone(),
        virtual_time: a.virtual_time,
        ..OpenOptions::default()
    };
    let c = spec
        .open(&options)
        .with_context(|| format!("connecting to {}", spec.describe()))?;
    let desc = c.transport.describe();
    Driver::connect(c.transport, c.clock, config).with_context(|| format!("connecting to {desc}"))
}

fn status_json(s: &ArmStatus) -> serde_json::Value {
    serde_json::json!({
        "joints": s.joints.iter().map(|j| serde_json::json!({
            "joint": j.joint,
            "position_rad": j.position_rad,
            "position_deg": j.position_rad.to_degrees(),
            "raw_ticks": j.raw_ticks,
            "errors": j.errors.0,
            "error_names": j.errors.names(),
            "referenced": j.referenced,
            "enabled": j.enabled(),
            "inputs": j.inputs,
        })).collect::<Vec<_>>(),
        "status_flags": s.status_flags(),
    })
}

fn print_status(a: &Args, s: &ArmStatus) -> Result<()> {
    if a.json {
        let mut v = status_json(s);
        v["transport"] = a.transport.clone().into();
        return common::print_json(&v);
    }
    outln!("joint  position(deg)  raw ticks  enabled  referenced  errors");
    for j in &s.joints {
        outln!(
            "{:>5}  {:>13.3}  {:>9}  {:>7}  {:>10}  0x{:02X} {}",
            j.joint,
            j.position_rad.to_degrees(),
            j.raw_ticks,
            j.enabled(),
            j.referenced,
            j.errors.0,
            j.errors
        );
    }
    Ok(())
}

/// Resets and enables when a joint is faulted (a watchdog left by the previous session) or
/// not enabled, saying so on stderr.
fn prepare(d: &mut Dyn) -> Result<()> {
    let s = d.status()?;
    let faults = s.faults();
    if !faults.is_empty() {
        let list: Vec<String> = faults
            .iter()
            .map(|(j, b)| format!("joint {j}: {b}"))
            .collect();
        eprintln!(
            "note: resetting error bits left from before ({})",
            list.join("; ")
        );
    }
    if !faults.is_empty() || !s.all_enabled() {
        d.reset_and_enable()?;
    }
    Ok(())
}

fn progress_printer() -> impl FnMut(&Progress) {
    let mut last_print = -1.0f64;
    move |p: &Progress| {
        let t = p.sample.t_s;
        if t - last_print >= 0.1 || p.fraction >= 1.0 && last_print < p.total_s {
            last_print = if p.fraction >= 1.0 { f64::INFINITY } else { t };
            let q: Vec<String> = p
                .sample
                .measured
                .iter()
                .map(|x| format!("{:.2}", x.to_degrees()))
                .collect();
            let mut e = std::io::stderr().lock();
            let _ = writeln!(
                e,
                "progress {:5.1}%  t={:.2}s/{:.2}s  q=[{}] deg",
                100.0 * p.fraction,
                t,
                p.total_s,
                q.join(", ")
            );
        }
    }
}

fn flange(q: &Joints) -> Result<[f64; 3]> {
    let model = armlab::robots::mover6()?.compile()?;
    let mut ws = model.workspace();
    let t = model.get_transform(&mut ws, q, "link6", None)?;
    Ok([t[(0, 3)], t[(1, 3)], t[(2, 3)]])
}

fn print_motion(a: &Args, target: &Joints, r: &MotionReport) -> Result<()> {
    let p = flange(&r.final_position)?;
    let max_err = r
        .final_position
        .iter()
        .zip(target)
        .map(|(q, t)| (q - t).abs())
        .fold(0.0, f64::max);
    let duration = r.samples.last().map(|s| s.t_s).unwrap_or(0.0);
    if a.json {
        return common::print_json(&serde_json::json!({
            "transport": a.transport,
            "target_config": target,
            "final_config": r.final_position.map(|x| x + 0.0),
            "final_config_deg": r.final_position.map(|x| x.to_degrees() + 0.0),
            "max_joint_error_rad": max_err,
            "planned_s": r.planned_s,
            "duration_s": duration,
            "cycles": r.samples.len(),
            "peak_speed_deg_s": r.peak_measured_speed_rad_s.map(f64::to_degrees),
            "flange_position": p,
        }));
    }
    let q: Vec<String> = r
        .final_position
        .iter()
        .map(|x| format!("{:.3}", x.to_degrees()))
        .collect();
    outln!(
        "arrived after {duration:.2} s ({} cycles); q = [{}] deg; largest joint error {:.4} deg",
        r.samples.len(),
        q.join(", "),
        max_err.to_degrees()
    );
    outln!(
        "flange (link6) at [{:.4}, {:.4}, {:.4}] m",
        p[0],
        p[1],
        p[2]
    );
    Ok(())
}

/// Solves IK for a flange (`link6`) pose ([`armlab_robot::flange::FlangeIk`], BFGS with the
/// toolbox's defaults, checked by FK), seeded at the arm's current joints; position only when
/// `position_only`.
fn solve_target(
    pose: &armlab::spatial::Pose,
    seed: &[f64; 6],
    position_only: bool,
) -> Result<[f64; 6]> {
    use armlab::ik::{Algorithm, Weights};
    let weights = if position_only {
        Weights::POSITION_ONLY
    } else {
        Weights::ONES
    };
    let mut ik = armlab_robot::flange::FlangeIk::mover6(
        Algorithm::Bfgs,
        armlab::ik::IkParams::bfgs().max_time,
    )?;
    Ok(ik.solve(pose, seed, &weights)?)
}

fn parse_pose(s: &str, degrees: bool) -> Result<armlab::spatial::Pose> {
    let v = common::parse_numbers(s, "--target")?;
    let (xyz, mut rpy) = match v.len() {
        3 => ([v[0], v[1], v[2]], [0.0; 3]),
        6 => ([v[0], v[1], v[2]], [v[3], v[4], v[5]]),
        n => bail!("--target: expected x,y,z or x,y,z,roll,pitch,yaw, got {n} numbers"),
    };
    if degrees {
        rpy.iter_mut().for_each(|x| *x = x.to_radians());
    }
    Ok(armlab::spatial::pose_from_xyz_rpy(xyz, rpy))
}

/// The largest trajectory file `robot follow --file` reads, bytes.
pub const MAX_TRAJECTORY_BYTES: u64 = 64 << 20;

/// A trajectory file in either of `armlab robot follow`'s JSON forms (armlab-robot's
/// `driver::parse_trajectory_json`), the error naming the file.
fn read_trajectory(file: &std::path::Path, text: &str) -> Result<Vec<TrajectoryPoint>> {
    armlab_robot::driver::parse_trajectory_json(text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))
}

/// `move --linear --target ..`: the target (position only keeps the current orientation) and
/// the options.
fn linear_request(
    target: &str,
    degrees: bool,
    duration: Option<f64>,
    scaling: TimeScalingArg,
) -> Result<(LineTarget, LinearOptions)> {
    let n = common::parse_numbers(target, "--target")?.len();
    let pose = parse_pose(target, degrees)?;
    let t = if n == 3 {
        let p = pose.translation.vector;
        LineTarget::Position([p.x, p.y, p.z])
    } else {
        LineTarget::Pose(pose)
    };
    let opts = LinearOptions {
        scaling: match scaling {
            TimeScalingArg::Trapezoid => LinearScaling::Trapezoid,
            TimeScalingArg::Quintic => LinearScaling::Quintic,
        },
        duration_s: duration,
        ..LinearOptions::default()
    };
    Ok((t, opts))
}

/// Plans the straight line in full (armlab-robot's `linear` module: refused before the arm
/// moves), runs it, and prints what `move` prints plus one summary line on stderr.
fn run_linear(a: &Args, d: &mut Dyn, target: &LineTarget, opts: &LinearOptions) -> Result<()> {
    let mut planner = LinearPlanner::mover6()?;
    prepare(d)?;
    let lp = d.plan_linear(&mut planner, target, opts)?;
    let length = (lp.target.translation.vector - lp.start.translation.vector).norm();
    eprintln!(
        "straight line: {length:.4} m in {:.2} s ({} cycles, {}); every setpoint within {:.3} mm of the line; smallest Jacobian singular value {:.3e}",
        lp.duration_s,
        lp.configs.len(),
        opts.scaling.name(),
        lp.max_line_error_m * 1e3,
        lp.min_singular_value
    );
    let r = d.execute(&lp.plan, &mut progress_printer())?;
    let last = lp.configs.last().copied().unwrap_or(r.final_position);
    print_motion(a, &last, &r)
}

fn six(v: Vec<f64>, what: &str) -> Result<Joints> {
    v.try_into().map_err(|v: Vec<f64>| {
        anyhow::anyhow!(
            "{what}: the Mover6 has {MOVER6_NUM_JOINTS} joints, got {} values",
            v.len()
        )
    })
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    // Parse everything before touching the arm.
    enum Plan {
        Status,
        Enable,
        Disable,
        Reference,
        Jog(Joints, f64),
        MoveConfig(Joints),
        MoveTarget(armlab::spatial::Pose, bool),
        Follow(Vec<TrajectoryPoint>),
        MoveLinear((LineTarget, LinearOptions)),
    }
    let plan = match &a.action {
        Action::Status => Plan::Status,
        Action::Enable => Plan::Enable,
        Action::Disable => Plan::Disable,
        Action::Reference => Plan::Reference,
        Action::Jog {
            velocity,
            duration,
            degrees,
        } => {
            let mut v = six(common::parse_numbers(velocity, "--velocity")?, "--velocity")?;
            if *degrees {
                v.iter_mut().for_each(|x| *x = x.to_radians());
            }
            if !(duration.is_finite() && *duration > 0.0) {
                bail!("--duration: {duration} is not a positive number of seconds");
            }
            Plan::Jog(v, *duration)
        }
        Action::Follow { file } => {
            // Bounded: a regular file of at most MAX_TRAJECTORY_BYTES (a 100,000-point list is
            // about 10 MB).
            let text = armlab_io::read_bounded_text(file, MAX_TRAJECTORY_BYTES)?;
            Plan::Follow(read_trajectory(file, &text)?)
        }
        Action::Move {
            target: Some(t),
            degrees,
            linear: true,
            duration,
            time_scaling,
            ..
        } => Plan::MoveLinear(linear_request(t, *degrees, *duration, *time_scaling)?),
        Action::Move {
            target,
            linear,
            duration,
            ..
        } if (*linear && target.is_none()) || (!*linear && duration.is_some()) => {
            bail!("move: --linear needs --target, and --duration needs --linear")
        }
        Action::Move {
            config,
            target,
            degrees,
            ..
        } => match (config, target) {
            (Some(c), None) => {
                let q = if c.trim() == "home" {
                    vec![0.0; MOVER6_NUM_JOINTS]
                } else {
                    let mut v = common::parse_numbers(c, "--config")?;
                    if *degrees {
                        v.iter_mut().for_each(|x| *x = x.to_radians());
                    }
                    v
                };
                Plan::MoveConfig(six(q, "--config")?)
            }
            (None, Some(t)) => {
                let position_only = common::parse_numbers(t, "--target")?.len() == 3;
                Plan::MoveTarget(parse_pose(t, *degrees)?, position_only)
            }
            _ => bail!("move: give --config or --target"),
        },
    };
    let mut d = open(&a)?;
    match plan {
        Plan::Status => print_status(&a, &d.status()?),
        Plan::Enable => print_status(&a, &d.reset_and_enable()?),
        Plan::Disable => print_status(&a, &d.disable()?),
        Plan::Reference => {
            let mut last = 0usize;
            let s = d.reference(&mut |s| {
                let n = s.joints.iter().filter(|j| j.referenced).count();
                if n != last {
                    last = n;
                    eprintln!("referencing: {n}/6 joints referenced");
                }
            })?;
            print_status(&a, &s)
        }
        Plan::Jog(v, secs) => {
            prepare(&mut d)?;
            let start = d.positions()?;
            let t = armlab::seconds::duration_from_secs(
                "--duration",
                secs,
                0.0..=armlab_robot::driver::Plan::MAX_DURATION_S,
            )?;
            let r = d.jog(&v, t, &mut progress_printer())?;
            // The jog's own end point: start + v * (duration - ramp).
            let ramp = d.config().ramp.as_secs_f64().min(secs / 2.0);
            let end: Joints = std::array::from_fn(|i| start[i] + v[i] * (secs - ramp));
            print_motion(&a, &end, &r)
        }
        Plan::MoveConfig(q) => {
            prepare(&mut d)?;
            let r = d.move_to(&q, &mut progress_printer())?;
            print_motion(&a, &q, &r)
        }
        Plan::Follow(traj) => {
            prepare(&mut d)?;
            let r = d.follow(&traj, &mut progress_printer())?;
            let last = traj.last().map(|p| p.q).unwrap_or([0.0; MOVER6_NUM_JOINTS]);
            print_motion(&a, &last, &r)
        }
        Plan::MoveLinear((target, opts)) => run_linear(&a, &mut d, &target, &opts),
        Plan::MoveTarget(pose, position_only) => {
            let seed = d.positions()?;
            let q = solve_target(&pose, &seed, position_only)?;
            eprintln!(
                "IK solution: q = [{}] deg",
                q.iter()
                    .map(|x| format!("{:.3}", x.to_degrees()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            prepare(&mut d)?;
            let r = d.move_to(&q, &mut progress_printer())?;
            print_motion(&a, &q, &r)
        }
    }
}
