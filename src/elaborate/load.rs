//! Reading a netlist file all the way to an elaborated circuit, with error
//! messages that show the offending source line.

use crate::elaborate::{ElaborateOptions, Elaborated, elaborate_with};
use crate::netlist::{NetlistError, ParseOptions, parse_file, parse_str};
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

/// Parses and elaborates netlist text held in memory (`file_name` is used in
/// locations); elaboration errors quote the offending line of `text` (or of
/// the included file they point into) like parse errors do.
pub fn load_str(
    text: &str,
    file_name: &str,
    include_dirs: &[PathBuf],
) -> Result<Elaborated, NetlistError> {
    load_str_with(text, file_name, include_dirs, &ElaborateOptions::default())
}

/// As [`load_str`], with elaboration overrides.
pub fn load_str_with(
    text: &str,
    file_name: &str,
    include_dirs: &[PathBuf],
    eo: &ElaborateOptions,
) -> Result<Elaborated, NetlistError> {
    let opts = ParseOptions {
        include_dirs: include_dirs.to_vec(),
    };
    let deck = parse_str(text, file_name, &opts)?;
    elaborate_with(&deck, eo).map_err(|e| with_source_text(e, file_name, text))
}

/// Fills in the source line of an error that points into a readable file,
/// and places the caret under the offending name (see [`with_source_text`]).
pub fn with_source_line(e: NetlistError) -> NetlistError {
    if e.source_line.is_some() || e.loc.line == 0 {
        return e;
    }
    match std::fs::read(&*e.loc.file) {
        Ok(bytes) => {
            let file = e.loc.file.to_string();
            with_source_text(e, &file, &decode(&bytes))
        }
        Err(_) => e,
    }
}

/// Fills in the source line of an error whose location is in `file_name`,
/// whose text is `text` (errors in other files are read from disk). The
/// caret is widened to the whole token at the error's column (the element
/// name, for errors about an element); an error at a directive whose message
/// quotes a name found later on the line (`unknown option 'x'`,
/// `unknown node 'n3'`) points at that name instead. A location without a
/// column points at the start of the statement.
pub fn with_source_text(mut e: NetlistError, file_name: &str, text: &str) -> NetlistError {
    if e.source_line.is_some() || e.loc.line == 0 {
        return e;
    }
    if &*e.loc.file != file_name {
        return with_source_line(e);
    }
    let Some(line) = physical_line(text, e.loc.line as usize) else {
        return e;
    };
    place_caret(&mut e, &line);
    e.source_line = Some(line);
    e
}

/// Decodes file bytes as the reader does: UTF-8 where valid, other bytes as
/// Latin-1, a leading byte-order mark dropped, nothing from the first 0x1A on.
fn decode(bytes: &[u8]) -> String {
    let bytes = match bytes.iter().position(|&b| b == 0x1a) {
        Some(p) => &bytes[..p],
        None => bytes,
    };
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut out = String::with_capacity(bytes.len());
    for chunk in bytes.utf8_chunks() {
        out.push_str(chunk.valid());
        out.extend(chunk.invalid().iter().map(|&b| b as char));
    }
    out
}

/// Physical line `n` (1-based) of `text`; lines end at `\r\n`, `\n` or a lone `\r`.
fn physical_line(text: &str, n: usize) -> Option<String> {
    let mut line = 1;
    let mut start = 0;
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'\n' || b[i] == b'\r' {
            if line == n {
                return Some(text[start..i].to_string());
            }
            if b[i] == b'\r' && b.get(i + 1) == Some(&b'\n') {
                i += 1;
            }
            line += 1;
            start = i + 1;
        }
        i += 1;
    }
    (line == n && start < text.len()).then(|| text[start..].to_string())
}

/// Token boundaries in a netlist line (as the tokenizer splits words).
fn is_separator(c: char) -> bool {
    c.is_whitespace() || c.is_control() || "=(),{}".contains(c)
}

fn place_caret(e: &mut NetlistError, line: &str) {
    let mut col = e.loc.col as usize;
    if col == 0 || col > line.len() + 1 || !line.is_char_boundary(col - 1) {
        col = line.len() - line.trim_start().len() + 1;
    }
    let start = col - 1;
    let tok_len = |from: usize| {
        line[from..]
            .find(is_separator)
            .unwrap_or(line.len() - from)
            .max(1)
    };
    if line[start..].starts_with('.')
        && let Some(name) = quoted_name(&e.message)
        && let Some(at) = find_word(line, start + tok_len(start), name)
    {
        e.loc.col = u32::try_from(at + 1).unwrap_or(e.loc.col);
        e.span = u32::try_from(name.len()).unwrap_or(1);
        return;
    }
    e.loc.col = u32::try_from(col).unwrap_or(0);
    if e.span <= 1 {
        e.span = u32::try_from(tok_len(start)).unwrap_or(1);
    }
}

/// The first `'name'` quoted in a message, if it is a plain name.
fn quoted_name(msg: &str) -> Option<&str> {
    let a = msg.find('\'')?;
    let rest = &msg[a + 1..];
    let b = rest.find('\'')?;
    let name = &rest[..b];
    (!name.is_empty() && !name.contains(is_separator)).then_some(name)
}

/// Byte offset of `word` (case-insensitive) as a whole token in `line` at or after `from`.
fn find_word(line: &str, from: usize, word: &str) -> Option<usize> {
    let lower = line.to_ascii_lowercase();
    let word = word.to_ascii_lowercase();
    let mut at = from;
    while let Some(p) = lower.get(at..)?.find(&word) {
        let s = at + p;
        let e = s + word.len();
        let before = lower[..s].chars().next_back().is_none_or(is_separator);
        let after = lower[e..].chars().next().is_none_or(is_separator);
        if before && after {
            return Some(s);
        }
        at = s + 1;
        while !lower.is_char_boundary(at) {
            at += 1;
        }
    }
    None
}
