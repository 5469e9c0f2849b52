//! Fuzz target: the xacro expression language (`${..}` in an attribute, in a lazily evaluated
//! property, and `$(eval ..)`) must never panic, overflow the stack, hang or run away, from
//! a caller with a small stack; every refusal is one short line.
//!
//! The check is `armlab_fuzz::xacro_expr::check` (src/lib.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| armlab_fuzz::xacro_expr::check(data));
