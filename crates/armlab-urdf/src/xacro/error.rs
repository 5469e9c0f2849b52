//! What can go wrong while expanding xacro. Each kind is reported inside a
//! [`crate::UrdfError`] (kind [`crate::ErrorKind::Expand`]) with the xacro file, line, column,
//! element and the chain of macro calls and includes that led there.

use crate::pos::Pos;

/// Why xacro expansion failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum XacroErrorKind {
    /// A `${..}` expression names a property that is not defined.
    #[error("undefined property '{name}' in \"{text}\"")]
    UndefinedProperty {
        /// The name.
        name: String,
        /// The text being evaluated.
        text: String,
    },
    /// An expression that does not parse or evaluate (syntax, types, division by zero, ...).
    #[error("bad expression \"{text}\": {reason}")]
    BadExpression {
        /// The text being evaluated.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A property whose value needs itself.
    #[error("circular property definition: {0}")]
    Circular(String),
    /// `<xacro:NAME>` where no macro `NAME` is defined.
    #[error("unknown macro <xacro:{0}> (no xacro:macro of that name is defined before this call)")]
    UnknownMacro(String),
    /// A macro call that does not match the macro's parameters.
    #[error("call of macro '{name}': {reason}")]
    MacroCall {
        /// The macro.
        name: String,
        /// What is wrong (an unknown parameter, a missing one, a missing or unused block).
        reason: String,
    },
    /// Macro calls nested deeper than the limit (a macro that calls itself without end).
    #[error(
        "macro calls nested deeper than {limit} (a macro that calls itself without end?): {chain}"
    )]
    MacroDepth {
        /// The limit.
        limit: usize,
        /// The innermost macros, innermost last.
        chain: String,
    },
    /// `$(find NAME)`, `package://NAME/..` or an include names a package that is not found.
    #[error("unknown package '{name}': not given with --package {name}=DIR, not the file's own package, not found along ROS_PACKAGE_PATH{looked}")]
    UnknownPackage {
        /// The package.
        name: String,
        /// Where it was looked for (empty, or `" (DIRS)"`).
        looked: String,
    },
    /// `$(arg NAME)` without a value or default.
    #[error("undefined substitution argument '{0}': give it with --xacro-arg {0}=VALUE or declare <xacro:arg name=\"{0}\" default=\"..\"/>")]
    UndefinedArg(String),
    /// A `$(..)` substitution that is not valid (unknown command, unset environment variable).
    #[error("{0}")]
    Substitution(String),
    /// A file (include or YAML) that cannot be read or is not allowed.
    #[error("cannot read '{path}': {reason}")]
    File {
        /// The file as named or resolved.
        path: String,
        /// Why.
        reason: String,
    },
    /// A YAML file that does not parse.
    #[error("YAML file '{path}': {reason}")]
    Yaml {
        /// The file.
        path: String,
        /// The parser's message.
        reason: String,
    },
    /// An `xacro:if` / `xacro:unless` value that is not a boolean.
    #[error(
        "condition \"{text}\" evaluated to \"{value}\", which is not a boolean (true/false/1/0)"
    )]
    NotBoolean {
        /// The condition's text.
        text: String,
        /// Its value.
        value: String,
    },
    /// An expansion limit was reached.
    #[error("{what} exceeds the limit of {limit} (see docs/urdf.md, xacro limits)")]
    Limit {
        /// What was counted.
        what: &'static str,
        /// The limit.
        limit: usize,
    },
    /// Malformed XML in a xacro file.
    #[error("{0}")]
    Xml(String),
    /// Any other misuse of a xacro element (a missing attribute, an invalid name, ...).
    #[error("{0}")]
    Invalid(String),
}

/// An expansion error with its place: file index, position, element, context index.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct XacroError {
    pub file: u32,
    pub pos: Pos,
    pub element: String,
    pub kind: XacroErrorKind,
    pub ctx: u32,
}
