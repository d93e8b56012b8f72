//! Netlist errors, displayed like a compiler's diagnostics.

use crate::diag::Loc;
use std::fmt;

/// A fatal netlist error: where, what, the offending source line and an optional hint.
///
/// Display:
/// ```text
/// bad.cir:12:1: error: unknown element letter 'z' in "z1 a b 10k"
///    12 | z1 a b 10k
///       | ^^
///   hint: ...
/// ```
/// `loc.line` is 0 when the error concerns a whole file (for example an unreadable one);
/// then only `file: error: message` is printed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.render())]
pub struct NetlistError {
    /// Where (the column points at the offending token).
    pub loc: Loc,
    /// What went wrong.
    pub message: String,
    /// The physical source line `loc` points into, as read.
    pub source_line: Option<String>,
    /// A suggestion.
    pub hint: Option<String>,
    /// Width of the caret underline in columns (at least 1).
    pub span: u32,
}

impl NetlistError {
    /// An error without source line or hint.
    pub fn new(loc: Loc, message: impl Into<String>) -> Self {
        NetlistError {
            loc,
            message: message.into(),
            source_line: None,
            hint: None,
            span: 1,
        }
    }

    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    fn render(&self) -> String {
        let mut out = String::new();
        if self.loc.line == 0 {
            out.push_str(&format!("{}: error: {}", self.loc.file, self.message));
        } else {
            out.push_str(&format!("{}: error: {}", self.loc, self.message));
        }
        if let (Some(src), true) = (&self.source_line, self.loc.line > 0) {
            let num = self.loc.line.to_string();
            let w = num.len().max(5);
            out.push_str(&format!("\n{num:>w$} | {src}"));
            if self.loc.col > 0 {
                // Keep tabs so the caret lines up under the token.
                let mut upto = (self.loc.col as usize - 1).min(src.len());
                while !src.is_char_boundary(upto) {
                    upto -= 1;
                }
                let pad: String = src[..upto]
                    .chars()
                    .map(|c| if c == '\t' { '\t' } else { ' ' })
                    .collect();
                let carets = "^".repeat(self.span.clamp(1, 200) as usize);
                out.push_str(&format!("\n{:>w$} | {pad}{carets}", ""));
            }
        }
        if let Some(h) = &self.hint {
            out.push_str(&format!("\n  hint: {h}"));
        }
        out
    }
}

/// Shortens `s` to at most `max` characters for quoting in a message.
pub(crate) fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max).collect();
        t.push('…');
        t
    }
}

impl fmt::Display for crate::netlist::OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            crate::netlist::OptionValue::Number(e) => write!(f, "{e}"),
            crate::netlist::OptionValue::Word(w) => write!(f, "{w}"),
            crate::netlist::OptionValue::Flag => write!(f, "(flag)"),
        }
    }
}
