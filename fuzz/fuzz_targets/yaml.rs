//! Fuzz target: the YAML reader of `load_yaml` must never panic, overflow the stack, hang or
//! run away; every refusal is one line, and a value read prints as Python's `str()`.
//!
//! The check is `armlab_fuzz::yaml::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::yaml::check(data));
