//! The integration tests of `armlab-robot`, one module per file, in one test binary (one link
//! instead of one per file).

mod driver_sim;
mod garbage_server;
mod linear_sim;
mod plan_bounds;
mod python_can;
mod watchdog_recovery;
