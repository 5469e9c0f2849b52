//! The data model of the expression language, in one file because its types contain each
//! other: a [`Value`] may be a [`Scope`] (a namespace) or a lambda (an [`Expr`]), a scope holds
//! values, an expression holds literal values. Only the types are here; their behaviour is in
//! the files above this layer: [`super::value`] (printing, equality), [`super::scope`] (lookup),
//! [`super::expr`] (parsing, evaluation). Imports only [`super::dom`].

use super::dom::{Elem, Src};
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

/// A value of a `${..}` expression or of a property.
#[derive(Debug, Clone)]
pub(crate) enum Value {
    /// `None`.
    None,
    /// `True` / `False`.
    Bool(bool),
    /// A Python `int`, bounded to 64 bits (overflow is an error, not a big integer).
    Int(i64),
    /// A Python `float`.
    Float(f64),
    /// A string.
    Str(Rc<str>),
    /// A list (also what `range`, `map`, `zip` give).
    List(Rc<Vec<Value>>),
    /// A tuple.
    Tuple(Rc<Vec<Value>>),
    /// A dict in insertion order (YAML maps; dict literals).
    Dict(Rc<Vec<(Value, Value)>>),
    /// An XML block (`*param` of a macro, a property block).
    Block(Rc<Elem>),
    /// A property namespace (`xacro:include ns=".."`).
    Scope(Rc<Scope>),
    /// A built-in function or module (`math`, `python`, `xacro`).
    Builtin(&'static str),
    /// A method bound to its receiver, e.g. `'a,b'.split`.
    Method(Rc<Value>, Rc<str>),
    /// A lambda: parameter names and body.
    Lambda(Rc<(Vec<String>, Expr)>),
}

/// A stored property.
#[derive(Debug, Clone)]
pub(crate) enum Slot {
    /// Text not evaluated yet, and where it was defined.
    Lazy(Rc<str>, Src),
    /// Being evaluated (a second request is a circular definition).
    Evaluating,
    /// The value.
    Val(Value),
}

/// One table of properties; `parent` is the enclosing scope (`None` at the top).
#[derive(Debug, Default)]
pub(crate) struct Scope {
    pub vars: RefCell<HashMap<String, Slot>>,
    pub parent: Option<Rc<Scope>>,
    /// A namespace made by `xacro:include ns=".."` (skipped by `scope="parent"` from macros).
    pub is_ns: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    FloorDiv,
    Mod,
    Pow,
    BitAnd,
    BitOr,
    BitXor,
    Shl,
    Shr,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    In,
    NotIn,
    Is,
    IsNot,
}

/// An expression's syntax tree.
#[derive(Debug, Clone)]
pub(crate) enum Expr {
    Lit(Value),
    Name(String),
    Attr(Box<Expr>, String),
    Index(Box<Expr>, Box<Expr>),
    Slice(Box<Expr>, [Option<Box<Expr>>; 3]),
    Call(Box<Expr>, Vec<Expr>, Vec<(String, Expr)>),
    Neg(Box<Expr>),
    Pos(Box<Expr>),
    Invert(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Cmp(Box<Expr>, Vec<(CmpOp, Expr)>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    IfElse(Box<Expr>, Box<Expr>, Box<Expr>),
    List(Vec<Expr>),
    Tuple(Vec<Expr>),
    Dict(Vec<(Expr, Expr)>),
    Comp(Box<Expr>, String, Box<Expr>, Option<Box<Expr>>),
    Lambda(Rc<(Vec<String>, Expr)>),
}
