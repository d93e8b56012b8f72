//! SPICE netlist reader (SPICE3 / ngspice / PSpice / LTspice dialects).
//!
//! [`parse_file`] and [`parse_str`] turn a netlist into a [`Deck`]: typed elements,
//! `.param`/`.model`/`.subckt`/`.func` definitions, directives (also those Resona does not
//! run yet: `.step`, `.meas`, `.four`, `.temp` lists) and `.control` blocks,
//! with every value kept as an unevaluated [`Expr`](crate::expr::Expr) (values may depend
//! on subcircuit parameters).
//!
//! Structure: a plain pre-pass (`source`) decodes bytes, splits lines, strips comments and
//! joins `+` continuations while keeping a map back to physical line:column — it never
//! fails, and a plain loop is simplest for it. Everything after it is nom 8: the tokenizer
//! (`token`, parsers over `&str`) and the statement grammars — element cards, directives,
//! `.meas`, sweeps, `.control` commands — as parsers over the statement's token stream
//! (`toks::Toks`, a nom `Input` of tokens that keep their spans). The statement loop
//! (`reader`: includes, library sections, subcircuit nesting) dispatches each statement to
//! its grammar.
//!
//! Conventions:
//! - input is bytes: CRLF, lone CR, a trailing 0x1A and non-UTF-8 bytes (read as Latin-1)
//!   are accepted; the first line of the top file is the title, whatever it contains;
//! - `*` lines and `//` lines are comments, `;` and `$ ` start inline comments; `+` lines
//!   continue the previous statement (joined with a space);
//! - names (elements, nodes, models, subcircuits, parameters, keywords) are lowercased;
//!   `.include`/`.lib` file names and quoted strings keep their case;
//! - includes are expanded in place, so the locations of included statements point into
//!   the included file; statement locations are the first token of the statement's first
//!   line, error locations the offending token (on a continuation line if it is there);
//! - `.end` ends the file it appears in (the whole deck when in the top file);
//! - `.func` functions must be defined before they are used;
//! - errors are [`NetlistError`]s whose `Display` quotes the source line with a caret.

mod control;
pub mod diag;
mod directive;
mod element;
mod error;
mod measure;
mod reader;
mod source;
mod stmt;
mod sweep;
mod token;
mod toks;
mod types;

use crate::diag::Loc;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use crate::expr::parse_number;
pub(crate) use control::{INDEX as CONTROL_INDEX, VECTOR_REDUCTIONS};
pub use error::NetlistError;
pub use reader::{MAX_INCLUDE_DEPTH, MAX_STEP_DEPTH};
pub use types::*;

/// Options for reading a netlist.
#[derive(Debug, Clone, Default)]
pub struct ParseOptions {
    /// Directories searched for `.include` / `.lib` files after the including file's own
    /// directory.
    pub include_dirs: Vec<PathBuf>,
}

/// Reads the netlist file at `path` (the file name as given is used in locations).
pub fn parse_file(path: &Path, opts: &ParseOptions) -> Result<Deck, NetlistError> {
    let display = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        NetlistError::new(
            Loc::new(Arc::from(display.as_str()), 0, 0),
            format!("cannot read netlist: {e}"),
        )
    })?;
    let file = source::build(Arc::from(display.as_str()), &bytes, true);
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let canonical = std::fs::canonicalize(path).ok();
    let mut deck = reader::Reader::new(opts).read_top(&file, &dir, canonical)?;
    deck.inputs
        .insert(0, InputFile::new(path.to_path_buf(), &bytes));
    Ok(deck)
}

/// Reads a netlist from memory; `file_name` is used in locations. Relative includes are
/// resolved against the current directory, then `opts.include_dirs`.
pub fn parse_str(text: &str, file_name: &str, opts: &ParseOptions) -> Result<Deck, NetlistError> {
    parse_bytes(text.as_bytes(), file_name, opts)
}

/// Like [`parse_str`] for raw bytes (any encoding; invalid UTF-8 is read as Latin-1).
pub fn parse_bytes(
    bytes: &[u8],
    file_name: &str,
    opts: &ParseOptions,
) -> Result<Deck, NetlistError> {
    let file = source::build(Arc::from(file_name), bytes, true);
    reader::Reader::new(opts).read_top(&file, Path::new(""), None)
}

/// Inlines calls of the `.func` functions in `funcs` (the last definition of a name wins),
/// so that the expression can be evaluated or compiled without them. Errors: wrong argument
/// counts, and nesting deeper than 64 calls.
pub fn expand_funcs(
    expr: &crate::expr::Expr,
    funcs: &[FuncDef],
) -> Result<crate::expr::Expr, crate::expr::EvalError> {
    expr.inline_calls(&|name| {
        funcs
            .iter()
            .rev()
            .find(|f| f.name == name)
            .map(|f| (f.args.clone(), f.body.clone()))
    })
}
