//! Errors and warnings, each with the file, line, column and element it concerns.

use std::fmt;

pub use crate::pos::Pos;

/// What went wrong. Every variant is reported inside an [`UrdfError`], which adds the file,
/// line, column and element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// The file is not UTF-8 text; the position is the first invalid byte's.
    #[error("not UTF-8 text: invalid byte sequence at byte offset {0}")]
    NotUtf8(usize),
    /// A size limit of the importer is exceeded (file bytes, nesting depth, XML nodes, entity
    /// expansion; the limits are listed in `docs/urdf.md` and in [`crate::parse`]).
    #[error("{what}: more than the limit of {limit}")]
    Limit {
        /// The quantity, e.g. `file size 70000000 bytes`.
        what: String,
        /// The limit.
        limit: u64,
    },
    /// The text is not well-formed XML.
    #[error("not well-formed XML: {0}")]
    Xml(String),
    /// The document's root element is not `<robot>`.
    #[error("the root element is <{0}>, expected <robot>")]
    NotARobot(String),
    /// A xacro element or expression: the file is a xacro template.
    #[error("{0} is a xacro construct, and xacro is not expanded: run `xacro` on the file first and import its output")]
    Xacro(String),
    /// A required attribute is missing.
    #[error("missing required attribute '{0}'")]
    MissingAttribute(&'static str),
    /// A required child element is missing.
    #[error("missing required element <{0}>")]
    MissingElement(&'static str),
    /// An attribute is not a number (or not the right count of numbers).
    #[error("attribute '{attribute}' = \"{value}\" is not {expected}")]
    NotANumber {
        /// The attribute.
        attribute: &'static str,
        /// Its text.
        value: String,
        /// What was expected, e.g. `a number` or `3 numbers`.
        expected: &'static str,
    },
    /// A number is out of its range (a negative mass, a zero radius, a non-finite value).
    #[error("attribute '{attribute}' = {} {reason}", armlab::error::Short(*.value))]
    BadValue {
        /// The attribute.
        attribute: &'static str,
        /// The value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// An unknown joint type.
    #[error("unknown joint type '{0}' (URDF has revolute, continuous, prismatic, fixed, floating, planar)")]
    UnknownJointType(String),
    /// A joint type armlab has no model for.
    #[error("joint '{joint}' is {kind}: armlab has only 1-DOF joints (revolute, continuous, prismatic) and fixed joints, so a {kind} joint cannot be imported (it is refused, not changed into another type)")]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// `floating` or `planar`.
        kind: String,
    },
    /// A joint's parent or child link does not exist.
    #[error("joint '{joint}' names {role} link '{link}', which is not defined")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// Two links or two joints share a name.
    #[error("duplicate {what} name '{name}' (first defined at line {first_line})")]
    Duplicate {
        /// `link` or `joint`.
        what: &'static str,
        /// The name.
        name: String,
        /// Line of the first definition.
        first_line: u32,
    },
    /// A link is the child of two joints.
    #[error("link '{link}' has two parents: it is the child of joint '{first}' (line {first_line}) and of joint '{second}'")]
    TwoParents {
        /// The link.
        link: String,
        /// The first joint.
        first: String,
        /// Line of the first joint.
        first_line: u32,
        /// The second joint (reported at this error's position).
        second: String,
    },
    /// The joints form a cycle.
    #[error("the joints form a cycle through links {0}")]
    Cycle(String),
    /// More than one link has no parent.
    #[error("several root links (links without a parent joint): {0}; a URDF tree has exactly one")]
    SeveralRoots(String),
    /// The robot has no links.
    #[error("the robot has no links")]
    NoLinks,
    /// A joint axis of zero length.
    #[error("joint '{0}' has a zero axis")]
    ZeroAxis(String),
    /// A lower limit above the upper limit.
    #[error("joint '{joint}' has lower limit {} above upper limit {}", armlab::error::Short(*.lower), armlab::error::Short(*.upper))]
    LowerAboveUpper {
        /// The joint.
        joint: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A mimic joint that cannot be honoured.
    #[error("joint '{joint}' mimics '{target}', which {reason}")]
    BadMimic {
        /// The mimicking joint.
        joint: String,
        /// The mimicked joint.
        target: String,
        /// Why.
        reason: &'static str,
    },
    /// The armlab core refused a value (the message says which).
    #[error("{0}")]
    Core(String),
    /// Expanding a xacro file failed (see [`crate::xacro::XacroErrorKind`]).
    #[error("{0}")]
    Expand(crate::xacro::error::XacroErrorKind),
}

/// An import error: the file, the position, the element and what went wrong.
///
/// Displays as `FILE:LINE:COLUMN: <ELEMENT>: MESSAGE`, on one line (`FILE: MESSAGE` when there
/// is no position, e.g. a file that cannot be read). An error inside an expanded xacro file adds
/// the chain that led there: ` (in macro 'arm' called at robot.urdf.xacro:12:3, included from
/// ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfError(Box<Inner>);

#[derive(Debug, Clone, PartialEq)]
struct Inner {
    file: String,
    pos: Pos,
    element: String,
    kind: ErrorKind,
    context: String,
}

impl UrdfError {
    pub(crate) fn new(file: &str, pos: Pos, element: impl Into<String>, kind: ErrorKind) -> Self {
        UrdfError(Box::new(Inner {
            file: file.to_string(),
            pos,
            element: element.into(),
            kind,
            context: String::new(),
        }))
    }

    /// The same error with the xacro context (macro calls and includes, innermost first).
    pub(crate) fn with_context(mut self, context: String) -> Self {
        self.0.context = context;
        self
    }

    /// Moves the error to another file and position (xacro: from the expanded text back to the
    /// xacro source).
    pub(crate) fn relocated(mut self, file: &str, pos: Pos) -> Self {
        self.0.file = file.to_string();
        self.0.pos = pos;
        self
    }

    pub(crate) fn kind_mut(&mut self) -> &mut ErrorKind {
        &mut self.0.kind
    }

    /// The file (or the name given to a string source, `<string>` by default).
    pub fn file(&self) -> &str {
        &self.0.file
    }

    /// Line, from 1 (0 when the error concerns no position, e.g. a file that cannot be read).
    pub fn line(&self) -> u32 {
        self.0.pos.line
    }

    /// Column, from 1.
    pub fn column(&self) -> u32 {
        self.0.pos.column
    }

    /// The position.
    pub fn pos(&self) -> Pos {
        self.0.pos
    }

    /// The element's tag, e.g. `joint`, `axis`, `limit`.
    pub fn element(&self) -> &str {
        &self.0.element
    }

    /// What went wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.0.kind
    }

    /// The message without the position prefix.
    pub fn message(&self) -> String {
        self.0.kind.to_string()
    }

    /// For errors in expanded xacro: the macro calls and includes that led to the place,
    /// innermost first (`in macro 'arm' called at robot.urdf.xacro:12:3, included from ..`);
    /// empty otherwise.
    pub fn context(&self) -> &str {
        &self.0.context
    }
}

impl fmt::Display for UrdfError {
    /// One line: line breaks inside quoted values (a xacro text, an attribute) are written `\n`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = if self.0.pos.line == 0 {
            format!("{}: {}", self.0.file, self.0.kind)
        } else if self.0.element.is_empty() {
            format!("{}:{}: {}", self.0.file, self.0.pos, self.0.kind)
        } else {
            format!(
                "{}:{}: <{}>: {}",
                self.0.file, self.0.pos, self.0.element, self.0.kind
            )
        };
        if !self.0.context.is_empty() {
            s.push_str(&format!(" ({})", self.0.context));
        }
        if s.contains(['\n', '\r']) {
            s = s.replace('\n', "\\n").replace('\r', "\\r");
        }
        f.write_str(&s)
    }
}

/// The kind is already part of the message, so there is no `source`: a cause chain printed by
/// `anyhow` stays one clean line.
impl std::error::Error for UrdfError {}

/// Something the importer accepted but a user should know about (for example a revolute joint
/// without `<limit>`, imported as unbounded).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    /// Position of the element.
    pub pos: Pos,
    /// The element's tag.
    pub element: String,
    /// What happened.
    pub message: String,
    /// The file, when it is not the one imported (an included xacro file); `None` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: <{}>: {}", self.pos, self.element, self.message)
    }
}

/// Result with an [`UrdfError`].
pub type Result<T> = std::result::Result<T, UrdfError>;
