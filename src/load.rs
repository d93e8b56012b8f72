//! Reading a netlist file all the way to an elaborated circuit, with error
//! messages that show the offending source line.

use crate::elaborate::{ElaborateOptions, Elaborated, elaborate_with};
use crate::netlist::{NetlistError, ParseOptions, parse_file};
use std::path::{Path, PathBuf};

/// Parses and elaborates `path`, searching `include_dirs` for `.include` and
/// `.lib` files after the including file's own directory.
pub fn load_netlist(path: &Path, include_dirs: &[PathBuf]) -> Result<Elaborated, NetlistError> {
    load_netlist_with(path, include_dirs, &ElaborateOptions::default())
}

/// As [`load_netlist`], with elaboration overrides.
pub fn load_netlist_with(
    path: &Path,
    include_dirs: &[PathBuf],
    eo: &ElaborateOptions,
) -> Result<Elaborated, NetlistError> {
    let opts = ParseOptions {
        include_dirs: include_dirs.to_vec(),
    };
    let deck = parse_file(path, &opts)?;
    elaborate_with(&deck, eo).map_err(with_source_line)
}

/// Fills in the source line of an error that points into a readable file.
pub fn with_source_line(mut e: NetlistError) -> NetlistError {
    if e.source_line.is_none()
        && e.loc.line > 0
        && let Ok(bytes) = std::fs::read(&*e.loc.file)
    {
        let text: String = bytes.iter().map(|&b| b as char).collect();
        if let Some(line) = text.lines().nth(e.loc.line as usize - 1) {
            e.source_line = Some(line.trim_end_matches('\r').to_string());
        }
    }
    e
}
