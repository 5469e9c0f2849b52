//! Fuzz target: the URDF importer must never panic or hang on any input. When an input imports
//! and compiles, its export must import and compile again with the same joint variables.
//!
//! The check is `armlab_fuzz::import::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::import::check(data));
