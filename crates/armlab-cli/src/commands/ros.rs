//! `armlab ros2 [OPTIONS]` and `armlab ros1 [OPTIONS]`: the Mover6 bridge node (docs/ros.md).
//!
//! Runs until interrupted (Ctrl-C / SIGTERM) or for `--duration` seconds. Log lines go to stderr
//! as `[armlab-ros] INFO|WARN text`; with `--json` each is one JSON object per line on stdout:
//! `{"level": "info"|"warn", "message": "..."}`.

use crate::common;
use anyhow::{bail, Context as _, Result};
use armlab_ros::backend::{ArmBackend, DriverCommand};
use armlab_ros::bridge::Bridge;
use armlab_ros::fake::FakeArm;
use armlab_ros::limits::JointLimits;
use armlab_ros::{LogLevel, NodeOptions};
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The largest DDS domain id: the RTPS port mapping (`7400 + 250 * domain` and up) leaves the
/// 16-bit port range past 232.
pub const MAX_DOMAIN_ID: u16 = 232;
/// The longest `--duration`, seconds (about 115 days).
pub const MAX_DURATION_S: f64 = 1e7;

/// Arguments of `armlab ros2` / `armlab ros1`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The arm behind the node: `sim` (the simulated Mover6 in-process, referenced at zero,
    /// through the CAN driver), `socketcand:HOST:PORT` (e.g. an `armlab sim --listen`),
    /// `socketcan:IFACE` (the real arm), or `fake` (armlab-ros's exact kinematic fake).
    #[arg(long, default_value = "sim")]
    pub backend: String,
    /// With `--backend sim`: the simulated joints' communication watchdog, milliseconds (50, as
    /// the real modules'). The node feeds it every 20 ms cycle, so a host that cannot run the
    /// node for more than about 30 ms (a debugger, a loaded 2-core VM) trips it, as it would
    /// trip the real arm; a longer watchdog keeps the simulation going there (1..=60000).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    pub sim_watchdog_ms: Option<u64>,
    /// The driver thread's real-time priority (`SCHED_FIFO`, 1..=99; 0: normal scheduling).
    /// Without it a busy machine can delay the 20 ms cycle past the joints' ~50 ms watchdog.
    /// Unprivileged users need `CAP_SYS_NICE` or an `rtprio` limit; if refused, the node says so
    /// and runs at normal priority. Not used with `--backend fake`.
    #[arg(long, default_value_t = armlab_ros::robot::DEFAULT_RT_PRIORITY,
          value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: u8,
    /// The socketcand bus name (with `--backend socketcand:..`).
    #[arg(long, default_value = "can0")]
    pub channel: String,
    /// Send `connect` then `enable` to the arm at start-up.
    #[arg(long)]
    pub enable: bool,
    /// Node name (without namespace).
    #[arg(long, default_value = "armlab_mover6")]
    pub node_name: String,
    /// Cycle rate of the node and of /joint_states (Hz, 0.1..=1000).
    #[arg(long, default_value_t = 20.0, value_parser = common::in_range(0.1, 1000.0))]
    pub rate: f64,
    /// ROS 2 only: the DDS domain id, 0..=232 (default: $ROS_DOMAIN_ID or 0).
    #[arg(long, value_parser = common::in_range(0u16, MAX_DOMAIN_ID))]
    pub domain: Option<u16>,
    /// ROS 2 only: use only the network interface with this address (repeatable), e.g.
    /// `--only-network 127.0.0.1` to stay on loopback.
    #[arg(long = "only-network")]
    pub only_network: Vec<IpAddr>,
    /// ROS 2 only: how services carry the request id on DDS, as the clients' rmw does:
    /// `cyclone` (rmw_cyclonedds) or `enhanced` (rmw_fastrtps, ROS 2's default rmw).
    #[arg(long, default_value = "cyclone", value_parser = ["cyclone", "enhanced"])]
    pub service_mapping: String,
    /// Stop after this many seconds, 0..=10000000 (default: run until interrupted).
    #[arg(long, value_parser = common::in_range(0.0, MAX_DURATION_S))]
    pub duration: Option<f64>,
    /// Print log lines as JSON objects on stdout: `{"level", "message"}`.
    #[arg(long)]
    pub json: bool,
}

/// Which ROS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flavour {
    /// ROS 2 (ros2-client over RustDDS).
    Ros2,
    /// ROS 1 (rosrust, needs a master).
    Ros1,
}

/// A line for the node's log.
type LogLine = (LogLevel, String);

/// The arm behind the node, and a line on how its driver thread is scheduled (none for `fake`).
fn backend(a: &Args) -> Result<(Box<dyn ArmBackend>, Option<LogLine>)> {
    use armlab_robot::driver::DriverConfig;
    use armlab_robot::spec::{OpenOptions, TransportSpec};
    use armlab_ros::robot::{DriverBackend, Scheduling};
    let name = a.backend.as_str();
    if name == "fake" {
        if a.sim_watchdog_ms.is_some() {
            bail!("--sim-watchdog-ms only applies to --backend sim");
        }
        return Ok((Box::new(FakeArm::new()), None));
    }
    let spec: TransportSpec = name.parse().map_err(|e| match e {
        armlab_robot::spec::SpecError::Unknown { .. } => anyhow::anyhow!(
            "--backend {name:?}: expected sim, socketcand:HOST:PORT, socketcan:IFACE or fake"
        ),
        e => anyhow::anyhow!("--backend: {e}"),
    })?;
    if a.sim_watchdog_ms.is_some() && spec != TransportSpec::Sim {
        bail!("--sim-watchdog-ms only applies to --backend sim");
    }
    let mut options = OpenOptions {
        channel: a.channel.clone(),
        ..OpenOptions::default()
    };
    if let Some(ms) = a.sim_watchdog_ms {
        options.sim_config.watchdog = std::time::Duration::from_millis(ms);
    }
    let config = DriverConfig::mover6();
    let cycle = config.cycle;
    // For `sim`: one simulated arm for the node's lifetime.
    let opener = spec.driver_opener(options, config);
    let priority = (a.rt_priority > 0).then_some(a.rt_priority);
    let b = DriverBackend::new(name, opener, cycle, priority);
    let line = match b.scheduling() {
        Scheduling::RealTime(p) => (
            LogLevel::Info,
            format!("driver thread: real-time (SCHED_FIFO {p})"),
        ),
        Scheduling::Normal(why) => (
            if priority.is_some() {
                LogLevel::Warn
            } else {
                LogLevel::Info
            },
            format!(
                "driver thread: normal scheduling ({why}); a busy machine can trip the joints' \
                 50 ms watchdog"
            ),
        ),
    };
    Ok((Box::new(b), Some(line)))
}

/// Runs `armlab ros2` or `armlab ros1`.
pub fn run(a: Args, flavour: Flavour) -> Result<()> {
    // The node's robot: its limits bound every request, its links are published on /tf.
    let robot = armlab::robots::mover6().context("building the built-in mover6")?;
    let limits = robot
        .compile()
        .map_err(anyhow::Error::from)
        .and_then(|m| JointLimits::from_model(&m).map_err(anyhow::Error::from))
        .context("the mover6's joint limits")?;
    let mut opts = NodeOptions::for_robot(robot, "mover6");
    opts.node_name = a.node_name.clone();
    opts.rate_hz = a.rate;
    opts.only_networks = a.only_network.clone();
    opts.service_mapping = match a.service_mapping.as_str() {
        "enhanced" => armlab_ros::ServiceMapping::Enhanced,
        _ => armlab_ros::ServiceMapping::Cyclone,
    };
    opts.domain_id = match a.domain {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(s) if !s.is_empty() => common::in_range(0u16, MAX_DOMAIN_ID)(&s)
                .map_err(|e| anyhow::anyhow!("ROS_DOMAIN_ID: {e}"))?,
            _ => 0,
        },
    };
    let (arm, scheduling) = backend(&a)?;
    let mut bridge = Bridge::with_limits(arm, limits);
    bridge.set_pose_solver(
        armlab_ros::ik::mover6_pose_solver()
            .map_err(|e| anyhow::anyhow!("building the IK solver: {e}"))?,
    );
    let json = a.json;
    let mut log = move |level: LogLevel, line: &str| {
        if json {
            let l = match level {
                LogLevel::Info => "info",
                LogLevel::Warn => "warn",
            };
            outln!("{}", serde_json::json!({"level": l, "message": line}));
        } else {
            armlab_ros::stderr_logger(level, line);
        }
    };
    if let Some((level, line)) = scheduling {
        log(level, &line);
    }
    if a.enable {
        for c in [DriverCommand::Connect, DriverCommand::Enable] {
            bridge
                .backend()
                .command(c)
                .with_context(|| format!("start-up command {c:?}"))?;
        }
        log(LogLevel::Info, "arm connected and enabled");
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let s = stop.clone();
        ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
    }
    if let Some(d) = a.duration {
        let d = armlab::seconds::duration_from_secs("--duration", d, 0.0..=MAX_DURATION_S)?;
        let s = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(d);
            s.store(true, Ordering::Relaxed);
        });
    }
    match flavour {
        Flavour::Ros2 => armlab_ros::ros2::run(&mut bridge, &opts, &stop, &mut log)?,
        Flavour::Ros1 => armlab_ros::ros1::run(&mut bridge, &opts, &stop, &mut log)?,
    }
    Ok(())
}
