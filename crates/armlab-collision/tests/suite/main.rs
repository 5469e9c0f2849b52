//! armlab-collision's integration tests (one binary; each file a module).

mod analytic;
mod panda;
mod scene;
mod semantics;
