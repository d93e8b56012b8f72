//! Source locations and diagnostics shared by every stage.

use std::fmt;
use std::sync::Arc;

/// A position in a netlist file: path, 1-based line and 1-based column.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Loc {
    /// The file as the user named it (or `<string>` for in-memory text).
    pub file: Arc<str>,
    /// 1-based line number in that file.
    pub line: u32,
    /// 1-based column (in bytes) of the offending text; 0 when unknown.
    pub col: u32,
}

impl Loc {
    /// A location with a known line and column.
    pub fn new(file: Arc<str>, line: u32, col: u32) -> Self {
        Loc { file, line, col }
    }
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.col > 0 {
            write!(f, "{}:{}:{}", self.file, self.line, self.col)
        } else {
            write!(f, "{}:{}", self.file, self.line)
        }
    }
}
