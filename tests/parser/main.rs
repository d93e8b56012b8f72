//! The netlist reader and elaboration: syntax, directives, expressions, files, errors, unsupported input, property tests.
//!
//! One test binary; each module was one file of tests. Shared helpers are in `tests/common/`.

#[macro_use]
#[path = "../common/mod.rs"]
mod common;

mod errors_cut_sets;
mod errors_elaborate;
mod parser_directives;
mod parser_expr;
mod parser_files;
mod parser_props;
mod parser_syntax;
mod parser_vendor;
mod robust_props;
mod unsupported;
