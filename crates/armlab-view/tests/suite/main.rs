//! The integration tests of `armlab-view`, one module per file, in one test binary (one link
//! instead of one per file).

mod browser;
mod common;
mod protocol;
mod server_limits;
