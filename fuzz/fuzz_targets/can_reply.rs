//! Fuzz target: the CAN decoders must never panic on any identifier and payload: the reply
//! decoder (`Reply::from_frame`, what the driver reads) and the command decoder
//! (`Command::decode`, what the simulated arm reads), and an accepted reply must encode back
//! to the same frame.
//!
//! Input: bytes 0-1 the identifier (big-endian, masked to 11 bits), the rest (at most 8
//! bytes) the payload.
//!
//! The check is `armlab_fuzz::can_reply::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::can_reply::check(data));
