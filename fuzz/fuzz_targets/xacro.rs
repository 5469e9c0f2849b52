//! Fuzz target: the xacro expander must never panic, hang or run away on any input (no file is
//! readable: the search path is empty and the base directory does not exist). When an input
//! expands, the output must be well-formed XML whose every line maps back to a source place,
//! and importing it must not panic.
//!
//! The check is `armlab_fuzz::xacro::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::xacro::check(data));
