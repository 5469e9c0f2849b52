//! Fuzz target: the viewer's WebSocket message decoder (`armlab_view::protocol::parse`) must
//! never panic on any text, refuse oversize messages, and answer every refusal with a
//! one-line error.
//!
//! The check is `armlab_fuzz::view_message::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::view_message::check(data));
