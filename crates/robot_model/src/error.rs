//! The one error type of this crate.

use std::fmt;

/// Where in a URDF file an element sits, when the XML scanner could tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Position {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// A reference to the offending URDF element, e.g. `joint "joint3"` at line 40.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// `link`, `joint`, `robot`, ...
    pub tag: &'static str,
    /// The element's `name` attribute (empty when it has none).
    pub name: String,
    /// Where the element starts, when known.
    pub position: Option<Position>,
}

impl fmt::Display for Element {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = self.position {
            write!(f, "{p}: ")?;
        }
        if self.name.is_empty() {
            write!(f, "<{}>", self.tag)
        } else {
            write!(f, "{} \"{}\"", self.tag, self.name.escape_debug())
        }
    }
}

/// Everything that can go wrong while compiling a URDF into a [`crate::RobotModel`].
///
/// Every variant names the file (`source`) and, where one exists, the element. Display prints
/// one line: `file:line:col: element: what is wrong`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The file could not be read.
    #[error("{source_name}: cannot read file: {message}")]
    Io {
        /// File name.
        source_name: String,
        /// The OS message.
        message: String,
    },
    /// The XML is malformed or does not have the URDF shape urdf-rs expects.
    #[error("{source_name}{}: malformed URDF: {message}", fmt_pos(position))]
    Malformed {
        /// File name.
        source_name: String,
        /// Where the XML parser stopped, when it knows.
        position: Option<Position>,
        /// The parser's message.
        message: String,
    },
    /// A structural problem with one element (missing link, cycle, unsupported joint, bad number).
    #[error("{source_name}:{element}: {message}")]
    Invalid {
        /// File name.
        source_name: String,
        /// The offending element.
        element: Element,
        /// What is wrong, with the offending values.
        message: String,
    },
    /// The kinematic tree branches and no tip link was named.
    #[error("{source_name}: the tree branches and no tip link was given; candidate tips: {}", candidates.join(", "))]
    AmbiguousTip {
        /// File name.
        source_name: String,
        /// The leaf links that could be tips.
        candidates: Vec<String>,
    },
    /// The file exceeds a size limit ([`crate::MAX_URDF_BYTES`]); refused before it is read.
    #[error("{source_name}: {message}")]
    Limit {
        /// File name.
        source_name: String,
        /// Which limit, the value found and the limit.
        message: String,
    },
    /// The requested tip link does not exist.
    #[error("{source_name}: unknown tip link \"{tip}\"; links are: {}", known.join(", "))]
    UnknownTip {
        /// File name.
        source_name: String,
        /// The requested tip.
        tip: String,
        /// The links that exist.
        known: Vec<String>,
    },
}

fn fmt_pos(p: &Option<Position>) -> String {
    match p {
        Some(p) => format!(":{p}"),
        None => String::new(),
    }
}
