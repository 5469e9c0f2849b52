//! `armlab sim [--listen ADDR]`: a simulated Mover6 behind a socketcand server.
//!
//! Several clients are served at once, each on its own thread, all on the one arm (like
//! several masters on one CAN bus; each client gets the replies to its own frames). Bounds, so
//! that silent or hostile clients never lock the others out:
//!
//! - a client has [`HANDSHAKE_TIMEOUT`] to finish the socketcand handshake and is dropped
//!   otherwise; at most [`MAX_PENDING`] are in the handshake at a time, counted apart from the
//!   served ones, so clients that connect and never finish hold no served place;
//! - at most [`MAX_CLIENTS`] are served at a time (more are refused with `< error .. >`), and a
//!   served client that sends no frame for `--idle-timeout-ms` (default 10 s; a driver sends
//!   one every cycle) is dropped, giving its place up;
//! - a client that stops reading fails its writes after
//!   [`WRITE_TIMEOUT`](armlab_robot::transport::socketcand::WRITE_TIMEOUT) and is dropped.

use anyhow::{Context, Result};
use armlab::robots::MOVER6_NUM_JOINTS;
use armlab_robot::clock::RealClock;
use armlab_robot::sim::{self, ServeOutcome, SimArm, SimConfig};
use armlab_robot::transport::socketcand::SocketcandServer;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// Time a client has to finish the socketcand handshake.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(2);

/// Most clients served at once (after the handshake).
pub const MAX_CLIENTS: usize = 8;

/// Most clients in the handshake at once.
pub const MAX_PENDING: usize = 32;

/// Valid `--idle-timeout-ms` values.
pub const IDLE_TIMEOUT_MS_RANGE: std::ops::RangeInclusive<u64> = 100..=3_600_000;

/// Valid `--watchdog-ms` values.
pub const WATCHDOG_MS_RANGE: std::ops::RangeInclusive<u64> = 1..=60_000;

/// Arguments of `armlab sim`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address to serve socketcand on (port 0 picks a free port; the first line printed is
    /// `listening on HOST:PORT`).
    #[arg(long, default_value = "127.0.0.1:29536")]
    pub listen: String,
    /// The bus name clients open.
    #[arg(long, default_value = "can0")]
    pub channel: String,
    /// Start configuration q1,...,q6 (radians unless --degrees; default all zero), each
    /// finite and inside its joint's limits.
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Read --start in degrees.
    #[arg(long)]
    pub degrees: bool,
    /// Power on unreferenced (default: referenced, as after `armlab robot reference`).
    #[arg(long)]
    pub unreferenced: bool,
    /// Watchdog, milliseconds, 1..=60000.
    #[arg(long, default_value_t = 50)]
    pub watchdog_ms: u64,
    /// A served client that sends no frame for this long is dropped, milliseconds,
    /// 100..=3600000.
    #[arg(long, default_value_t = 10_000)]
    pub idle_timeout_ms: u64,
    /// Exit after the first client (that finished the handshake) disconnects.
    #[arg(long)]
    pub once: bool,
    /// Print JSON lines: `{"listening": ADDR}` first, then after each client the sim state
    /// `{"time_s", "joints": [{"joint", "position_rad", "setpoint_rad", "enabled", "errors",
    /// "referenced", "peak_speed_rad_s", "overspeed_commands", "limit_clamps", ...}],
    /// "frames_received", "frames_rejected", "recent_rejections"}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command (serves clients, several at once, until killed).
pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(
        WATCHDOG_MS_RANGE.contains(&a.watchdog_ms),
        "--watchdog-ms: {} is outside {}..={} ms",
        a.watchdog_ms,
        WATCHDOG_MS_RANGE.start(),
        WATCHDOG_MS_RANGE.end()
    );
    anyhow::ensure!(
        IDLE_TIMEOUT_MS_RANGE.contains(&a.idle_timeout_ms),
        "--idle-timeout-ms: {} is outside {}..={} ms",
        a.idle_timeout_ms,
        IDLE_TIMEOUT_MS_RANGE.start(),
        IDLE_TIMEOUT_MS_RANGE.end()
    );
    let idle = Duration::from_millis(a.idle_timeout_ms);
    let base = SimConfig::mover6();
    let mut q = [0.0; MOVER6_NUM_JOINTS];
    if let Some(s) = &a.start {
        let v = crate::common::parse_numbers(s, "--start")?;
        anyhow::ensure!(
            v.len() == MOVER6_NUM_JOINTS,
            "--start: the Mover6 has {MOVER6_NUM_JOINTS} joints, got {}",
            v.len()
        );
        for (i, x) in v.iter().enumerate() {
            q[i] = if a.degrees { x.to_radians() } else { *x };
            let [lo, hi] = base.limits_rad[i];
            if !(lo..=hi).contains(&q[i]) {
                let (unit, f): (&str, fn(f64) -> f64) = if a.degrees {
                    ("deg", f64::to_degrees)
                } else {
                    ("rad", |x| x)
                };
                anyhow::bail!(
                    "--start: joint {} = {} {unit} is outside its limits [{:.4}, {:.4}] {unit}",
                    i + 1,
                    x,
                    f(lo),
                    f(hi)
                );
            }
        }
    }
    let config = SimConfig {
        watchdog: Duration::from_millis(a.watchdog_ms),
        ..base
    };
    let arm = if a.unreferenced {
        SimArm::powered_on_at(q, config)
    } else {
        SimArm::referenced_with(q, config)
    };
    let server = SocketcandServer::bind(&a.listen, &a.channel)?;
    let addr = server.local_addr()?;
    {
        let mut out = std::io::stdout().lock();
        if a.json {
            writeln!(
                out,
                "{}",
                serde_json::json!({ "listening": addr.to_string() })
            )?;
        } else {
            writeln!(
                out,
                "listening on {addr} (socketcand, bus {}): a simulated Mover6",
                a.channel
            )?;
        }
        out.flush()?;
    }
    let arm = Arc::new(Mutex::new(arm));
    let clock = Arc::new(RealClock::new());
    let active = Arc::new(AtomicUsize::new(0));
    let pending_n = Arc::new(AtomicUsize::new(0));
    let (done_tx, done_rx) = mpsc::channel::<Result<()>>();
    let json = a.json;
    std::thread::spawn(move || loop {
        let pending = match server.accept_pending() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("warning: {e}");
                std::thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
        if active.load(Ordering::SeqCst) >= MAX_CLIENTS {
            eprintln!(
                "warning: client {} refused: {MAX_CLIENTS} clients are served",
                pending.peer()
            );
            pending.refuse("too many clients");
            continue;
        }
        if pending_n.load(Ordering::SeqCst) >= MAX_PENDING {
            eprintln!(
                "warning: client {} refused: {MAX_PENDING} clients are in the handshake",
                pending.peer()
            );
            pending.refuse("too many clients in the handshake");
            continue;
        }
        pending_n.fetch_add(1, Ordering::SeqCst);
        let (arm, clock, active, pending_n, done) = (
            arm.clone(),
            clock.clone(),
            active.clone(),
            pending_n.clone(),
            done_tx.clone(),
        );
        std::thread::spawn(move || {
            let r = serve_client(pending, &arm, &clock, json, idle, &pending_n, &active);
            if let Some(r) = r {
                let _ = done.send(r);
            }
        });
    });
    loop {
        let r = done_rx.recv().context("the accepting thread ended")?;
        r?;
        if a.once {
            return Ok(());
        }
    }
}

/// Handshake (counted in `pending`), serve (counted in `active`), then print the sim state.
/// `None` if the handshake failed or every served place was taken meanwhile (a warning is
/// printed and the client does not count as served).
fn serve_client(
    pending: armlab_robot::transport::socketcand::PendingClient,
    arm: &Mutex<SimArm>,
    clock: &RealClock,
    json: bool,
    idle: Duration,
    pending_n: &AtomicUsize,
    active: &AtomicUsize,
) -> Option<Result<()>> {
    let peer = pending.peer().to_string();
    let shaken = pending.handshake(HANDSHAKE_TIMEOUT);
    pending_n.fetch_sub(1, Ordering::SeqCst);
    let mut conn = match shaken {
        Ok(c) => c,
        Err(e) => {
            eprintln!("warning: {e}");
            return None;
        }
    };
    if active.fetch_add(1, Ordering::SeqCst) >= MAX_CLIENTS {
        active.fetch_sub(1, Ordering::SeqCst);
        eprintln!("warning: client {peer} dropped: {MAX_CLIENTS} clients are served");
        return None;
    }
    /// Gives the served place back however the session ends.
    struct Place<'a>(&'a AtomicUsize);
    impl Drop for Place<'_> {
        fn drop(&mut self) {
            self.0.fetch_sub(1, Ordering::SeqCst);
        }
    }
    let _place = Place(active);
    eprintln!("client {peer} connected");
    let stop = AtomicBool::new(false);
    let outcome = sim::serve_idle(arm, &mut conn, clock, &stop, idle);
    let state = {
        let mut g = arm.lock().unwrap_or_else(|e| e.into_inner());
        g.advance(armlab_robot::clock::Clock::now(clock));
        if json {
            serde_json::to_string(&g.state()).map_err(anyhow::Error::from)
        } else {
            Ok(g.dump())
        }
    };
    match outcome {
        Ok(ServeOutcome::Closed(_)) | Ok(ServeOutcome::Stopped) => {
            eprintln!("client {peer} disconnected")
        }
        Ok(ServeOutcome::Idle(d)) => {
            eprintln!("client {peer} dropped: no frame for {} ms", d.as_millis())
        }
        Err(e) => eprintln!("warning: client {peer}: {e}"),
    }
    Some(state.and_then(|state| {
        let mut out = std::io::stdout().lock();
        writeln!(out, "{}", state.trim_end()).context("writing the state")?;
        out.flush()?;
        Ok(())
    }))
}
