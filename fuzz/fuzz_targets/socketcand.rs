//! Fuzz target: the socketcand framing (`ElementSplitter`) and the element parsers
//! (`parse_send`, `parse_frame`) must never panic on any byte stream in any chunking, must
//! keep their buffer bounded, and a frame they accept must format and parse back to itself.
//!
//! Input: byte 0 picks the chunk size (1..=64); the rest is the stream.
//!
//! The check is `armlab_fuzz::socketcand::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::socketcand::check(data));
