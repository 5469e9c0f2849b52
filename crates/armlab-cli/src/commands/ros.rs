//! `armlab ros2 [OPTIONS]` and `armlab ros1 [OPTIONS]`: the Mover6 bridge node (docs/ros.md).
//!
//! Runs until interrupted (Ctrl-C / SIGTERM) or for `--duration` seconds. Log lines go to stderr
//! as `[armlab-ros] INFO|WARN text`; with `--json` each is one JSON object per line on stdout:
//! `{"level": "info"|"warn", "message": "..."}`.

use anyhow::{bail, Context as _, Result};
use armlab_ros::backend::{ArmBackend, DriverCommand};
use armlab_ros::bridge::Bridge;
use armlab_ros::fake::FakeArm;
use armlab_ros::{LogLevel, NodeOptions};
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Arguments of `armlab ros2` / `armlab ros1`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The arm behind the node: `fake` (armlab-ros's kinematic fake arm).
    #[arg(long, default_value = "fake")]
    pub backend: String,
    /// Send `connect` then `enable` to the arm at start-up.
    #[arg(long)]
    pub enable: bool,
    /// Node name (without namespace).
    #[arg(long, default_value = "armlab_mover6")]
    pub node_name: String,
    /// Cycle rate of the node and of /joint_states (Hz).
    #[arg(long, default_value_t = 20.0)]
    pub rate: f64,
    /// ROS 2 only: the DDS domain id (default: $ROS_DOMAIN_ID or 0).
    #[arg(long)]
    pub domain: Option<u16>,
    /// ROS 2 only: use only the network interface with this address (repeatable), e.g.
    /// `--only-network 127.0.0.1` to stay on loopback.
    #[arg(long = "only-network")]
    pub only_network: Vec<IpAddr>,
    /// Stop after this many seconds (default: run until interrupted).
    #[arg(long)]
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

fn backend(name: &str) -> Result<Box<dyn ArmBackend>> {
    match name {
        "fake" => Ok(Box::new(FakeArm::new())),
        other => bail!("unknown backend {other:?} (expected: fake)"),
    }
}

/// Runs `armlab ros2` or `armlab ros1`.
pub fn run(a: Args, flavour: Flavour) -> Result<()> {
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 1000.0) {
        bail!("--rate {} must be in (0, 1000] Hz", a.rate);
    }
    let mut opts = NodeOptions::mover6();
    opts.node_name = a.node_name.clone();
    opts.rate_hz = a.rate;
    opts.only_networks = a.only_network.clone();
    opts.domain_id = match a.domain {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(s) if !s.is_empty() => s
                .parse()
                .with_context(|| format!("ROS_DOMAIN_ID {s:?} is not a number"))?,
            _ => 0,
        },
    };
    let mut bridge = Bridge::new(backend(&a.backend)?);
    let json = a.json;
    let mut log = move |level: LogLevel, line: &str| {
        if json {
            let l = match level {
                LogLevel::Info => "info",
                LogLevel::Warn => "warn",
            };
            println!("{}", serde_json::json!({"level": l, "message": line}));
        } else {
            armlab_ros::stderr_logger(level, line);
        }
    };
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
        if !(d.is_finite() && d >= 0.0) {
            bail!("--duration {d} must be a non-negative number of seconds");
        }
        let s = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    match flavour {
        Flavour::Ros2 => armlab_ros::ros2::run(&mut bridge, &opts, &stop, &mut log)?,
        Flavour::Ros1 => armlab_ros::ros1::run(&mut bridge, &opts, &stop, &mut log)?,
    }
    Ok(())
}
