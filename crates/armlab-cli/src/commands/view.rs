//! `armlab view ROBOT [--port 8080] [--host 127.0.0.1] [--backend ..] [--allow-motion]`: the
//! robot in the browser (MATLAB's `interactiveRigidBodyTree`), served by armlab-view.

use crate::common;
use anyhow::{bail, Context, Result};
use armlab_robot::spec::TransportSpec;
use armlab_view::{ViewOptions, Viewer};
use std::net::IpAddr;

/// Arguments of `armlab view`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1) or a URDF file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// TCP port, 0..=65535 (0 picks a free one).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to bind: an IP address. The default serves this machine only; another address
    /// lets other machines open the page (and, with --allow-motion, move the arm).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// The marker body (MATLAB's `MarkerBodyName`); default the last body.
    #[arg(long)]
    pub marker_body: Option<String>,
    /// The arm to show live: none, sim, socketcand:HOST:PORT or socketcan:IFACE (the grammar of
    /// armlab-robot's `spec` module). Needs a 6-joint robot (the Mover6).
    #[arg(long, default_value = "none")]
    pub backend: String,
    /// Let the page jog and move the arm (only with --backend).
    #[arg(long)]
    pub allow_motion: bool,
}

/// Runs the command: prints the URL on stdout, serves until Ctrl-C.
pub fn run(a: Args) -> Result<()> {
    let backend = match a.backend.as_str() {
        "none" => None,
        s => Some(
            s.parse::<TransportSpec>()
                .map_err(|e| anyhow::anyhow!("--backend: {e}"))?,
        ),
    };
    if a.allow_motion && backend.is_none() {
        bail!("--allow-motion needs --backend (there is no arm to move)");
    }
    let model = common::load_model(&a.robot, &a.desc)?;
    // The page shows a name, never a path: the file name of a URDF.
    let label = if common::is_urdf_path(&a.robot) {
        std::path::Path::new(&a.robot)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "robot".into())
    } else {
        a.robot.clone()
    };
    let opts = ViewOptions {
        host: a.host,
        port: a.port,
        label,
        marker_body: a.marker_body,
        backend,
        allow_motion: a.allow_motion,
        limits: armlab_view::ServerLimits::default(),
    };
    armlab_view::server::serve_until_ctrl_c(model, opts, |v: &Viewer| {
        outln!("{}", v.url());
        if !v.local_addr().ip().is_loopback() {
            eprintln!(
                "note: serving on {} (not loopback): other machines can open the page",
                v.local_addr()
            );
        }
        eprintln!("armlab view: serving {}; Ctrl-C stops", v.url());
    })
    .context("armlab view")
}
