//! `armlab view`: the robot in the browser, on armlab's own page (HTML, CSS and JavaScript on
//! WebGL 2, embedded in the binary, no third-party script), talking to this server over one
//! WebSocket.
//!
//! The server keeps the state (configuration, marker body, IK weights, stored
//! configurations), computes forward kinematics and solves the dragged marker by IK (the one
//! IK interface, [`armlab::ik::new_solver`]); the page draws what it is told. The MATLAB names
//! it mirrors: `interactiveRigidBodyTree`'s `MarkerBodyName`, `SolverPoseWeights`,
//! `addConfiguration` / `StoredConfigurations`, and `show(robot)`.
//!
//! One job per module: [`server`] (routes, `Host` and `Origin` checks), [`session`] (one
//! page's WebSocket), [`protocol`] (the requests and the limits on them), [`state`] (what each
//! request does), [`scene`] (meshes and their binary form), [`drag`] (IK for the marker),
//! [`backend`] (the live arm). The messages are documented in `docs/view.md`.
//!
//! ```no_run
//! # async fn f() -> armlab_view::error::Result<()> {
//! use armlab_view::server::{ViewOptions, Viewer};
//! let model = armlab::robots::mover6()?.compile()?;
//! let v = Viewer::bind(model, ViewOptions { port: 0, ..Default::default() }).await?;
//! println!("{}", v.url());
//! v.serve(async { let _ = tokio::signal::ctrl_c().await; }).await
//! # }
//! ```

pub mod backend;
pub mod drag;
pub mod error;
pub mod protocol;
pub mod scene;
pub mod server;
pub mod session;
pub mod state;

pub use server::{ServerLimits, ViewOptions, Viewer, MAX_HEADER_BYTES};

/// The frame with index `i` (0 = base), if the model has one.
pub(crate) fn frame_at(model: &armlab::Model, i: usize) -> Option<armlab::FrameId> {
    model.frame_names().get(i).and_then(|n| model.frame(n).ok())
}
