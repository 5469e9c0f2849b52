//! The bounds of an expansion ([`Limits`], [`MAX_NESTING`]) and the stack it runs on: the
//! lowest layer of the xacro reader, which every part of it may import.

/// Most levels of recursion open at once in one expansion, counted together: elements inside
/// elements (plain ones, `xacro:if`/`unless`, macro calls and the blocks passed to them,
/// includes), nested `${..}` texts, property evaluations and expression nodes. Every recursive
/// walk of the expansion passes through this count, so its stack use is bounded
/// ([`EXPANSION_STACK_BYTES`] holds the deepest); deeper input is refused with a
/// [`XacroErrorKind::Limit`](crate::xacro::XacroErrorKind::Limit) error. PyPI xacro (Python's recursion limit of 1,000 frames, several
/// per level) stops at a few hundred levels.
pub const MAX_NESTING: usize = 1_000;

/// The stack of the thread every expansion runs on (64 MiB, reserved, not committed: only the
/// pages used are touched). [`expand_file`](crate::xacro::expand_file) and [`expand_str`](crate::xacro::expand_str) run on a thread of their own with
/// this stack, so a deep expansion never depends on the caller's stack (Python's threads, a
/// 2 MiB Rust thread); the test `the_deepest_expansion_fits_its_stack` runs the deepest input
/// [`MAX_NESTING`] allows.
pub const EXPANSION_STACK_BYTES: usize = 64 << 20;

/// Bounds on one expansion. Each is checked as the expansion goes; reaching one is an error
/// ([`XacroErrorKind::Limit`](crate::xacro::XacroErrorKind::Limit), [`XacroErrorKind::MacroDepth`](crate::xacro::XacroErrorKind::MacroDepth)), never a hang or an abort.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Deepest nesting of macro calls (and of property evaluations). Default 100.
    pub max_macro_depth: usize,
    /// Deepest nesting of includes. Default 32.
    pub max_include_depth: usize,
    /// Most includes in one expansion. Default 1,000.
    pub max_includes: usize,
    /// Largest file read (xacro or YAML), in bytes. Default 16 MiB.
    pub max_file_bytes: u64,
    /// Most bytes read over all files. Default 64 MiB.
    pub max_total_bytes: usize,
    /// Most elements in the expanded document. Default 1,000,000.
    pub max_elements: usize,
    /// Largest expanded document, in bytes (about). Default 64 MiB.
    pub max_output_bytes: usize,
    /// Most work units (elements visited, expression nodes evaluated, list items built). Default
    /// 20,000,000 (about a second or two of work).
    pub max_steps: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_macro_depth: 100,
            max_include_depth: 32,
            max_includes: 1_000,
            max_file_bytes: 16 << 20,
            max_total_bytes: 64 << 20,
            max_elements: 1_000_000,
            max_output_bytes: 64 << 20,
            max_steps: 20_000_000,
        }
    }
}
