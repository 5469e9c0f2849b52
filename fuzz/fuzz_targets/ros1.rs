//! Fuzz target: the ROS 1 (TCPROS) message decoders must never panic, nor allocate more than
//! the input justifies, on any payload; a payload that decodes must re-encode to bytes that
//! decode and re-encode identically, and convert to the node's messages without panicking.
//!
//! Input: byte 0 picks the message type, the rest is the payload.
//!
//! The check is `armlab_fuzz::ros1::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::ros1::check(data));
