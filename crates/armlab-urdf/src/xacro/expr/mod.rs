//! The `${..}` expression language: a bounded subset of Python's expressions.
//!
//! A lexer, a recursive-descent parser to a small syntax tree (nesting depth at most
//! [`MAX_DEPTH`]) and an evaluator over [`Value`]s. Supported: `int`/`float`/`str`/`True`/
//! `False`/`None` literals, lists, tuples, dicts, list comprehensions (`[e for x in it if c]`),
//! `lambda`, `a if c else b`, `or`/`and`/`not`, chained comparisons with `in`/`not in`/`is`,
//! `| ^ & << >>`, `+ - * / // % **`, unary `- + ~`, calls with positional and keyword arguments,
//! subscripts and slices, attribute access (namespaces, YAML dicts, `math.pi`, string methods).
//! Names resolve to the caller's properties, then to the globals xacro exposes (Python's `math`
//! module, a few built-ins, the `python` and `xacro` namespaces).

use super::model::{BinOp, CmpOp, Expr, Scope};
use super::value::{format_value, py_float_repr, py_parse_float, py_parse_int, Spec, Value};
use std::rc::Rc;

/// Deepest nesting of an expression (brackets, operators, calls) and of lambda calls.
pub(crate) const MAX_DEPTH: usize = 64;
/// Longest string or list an expression may build.
pub(crate) const MAX_LEN: usize = 1 << 24;
/// Bytes of string read or built per work unit: every operation is charged by the size of what
/// it reads (strings at this rate, one unit per list or dict item) and by the size of what it
/// builds, before building it, so a string of 16 Mi bytes costs 4 Mi of the expansion's
/// 20 M units ([`crate::xacro::Limits::max_steps`]).
pub(crate) const BYTES_PER_STEP: usize = 4;

/// Why an expression failed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum EvalError {
    /// A name that is neither a property nor a global.
    Undefined(String),
    /// Any other failure (syntax, types, values, limits), as a message.
    Other(String),
    /// An error that already carries its position and kind (from a nested property evaluation
    /// or a file).
    Nested(Box<super::error::XacroError>),
}

pub(crate) type R<T> = Result<T, EvalError>;

/// A text quoted in a message: at most 60 characters (longer ones end in `...`), control
/// characters escaped (`\n`), so that an error quoting its input stays one short line.
pub(crate) fn cut(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars().take(60) {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    if s.chars().nth(60).is_some() {
        out.push_str("...");
    }
    out
}

pub(crate) fn err<T>(msg: impl Into<String>) -> R<T> {
    Err(EvalError::Other(msg.into()))
}

/// What the evaluator needs from the expander.
pub(crate) trait Host {
    /// Looks `name` up in `scope` and its parents (lazily evaluating a property); `None` when
    /// it is not defined there.
    fn get(&mut self, scope: &Rc<Scope>, name: &str) -> R<Option<Value>>;
    /// `load_yaml(file)`.
    fn load_yaml(&mut self, file: &str) -> R<Value>;
    /// The value of substitution argument `name` (`xacro.arg`, `arg()` in `$(eval)`).
    fn arg(&mut self, name: &str) -> R<String>;
    /// All substitution arguments (for names in `$(eval)`).
    fn arg_opt(&mut self, name: &str) -> Option<String>;
    /// `xacro.abs_filename(f)`: `f` relative to the current file's directory.
    fn abs_filename(&mut self, f: &str) -> String;
    /// The directory of package `name` (`find()` in `$(eval)`).
    fn find(&mut self, name: &str) -> R<String>;
    /// The current file's directory (`dirname()` in `$(eval)`).
    fn dirname(&mut self) -> String;
    /// `xacro.message/warning/error(..)`.
    fn message(&mut self, level: &str, text: String);
    /// Charges `n` units of work against the expansion's budget.
    fn tick(&mut self, n: usize) -> R<()>;
    /// Enters one level of the expansion's recursion (an expression node evaluated, a nested
    /// `${..}`, a property evaluation): an error past [`crate::xacro::MAX_NESTING`] levels in
    /// all, so no input can overflow the stack.
    fn enter(&mut self) -> R<()>;
    /// Leaves the level [`Host::enter`] entered.
    fn leave(&mut self);
}

mod builtins;
mod eval;
mod format;
mod lex;
mod methods;
mod ops;
mod parse;

pub(crate) use eval::*;
use format::*;
use lex::*;
use ops::*;
pub(crate) use parse::*;
