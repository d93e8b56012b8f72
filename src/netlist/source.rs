//! Bytes to logical lines: decoding, line ends, comments and `+` continuations.
//!
//! A pre-pass that never fails: it keeps every physical line (for error display) and, for
//! each logical line, a map from byte offsets in the joined text back to physical
//! line:column.

use std::sync::Arc;

/// A contiguous piece of a logical line that comes from one physical line.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seg {
    /// Offset of the piece in the logical line's text.
    pub off: usize,
    /// 1-based physical line number.
    pub line: u32,
    /// 1-based byte column of the piece's first byte in that physical line.
    pub col: u32,
}

/// One statement: a physical line with its continuation lines joined by spaces, comments
/// removed.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub text: String,
    pub segs: Vec<Seg>,
    /// A `+` line with nothing to continue.
    pub orphan: bool,
}

impl Line {
    /// Physical (line, column) of byte `off` of the text.
    pub fn pos(&self, off: usize) -> (u32, u32) {
        let i = self
            .segs
            .partition_point(|s| s.off <= off)
            .saturating_sub(1);
        match self.segs.get(i) {
            Some(s) => {
                let delta = u32::try_from(off.saturating_sub(s.off)).unwrap_or(u32::MAX);
                (s.line, s.col.saturating_add(delta))
            }
            None => (0, 0),
        }
    }
}

/// A decoded file.
#[derive(Debug)]
pub(crate) struct SourceFile {
    /// The name used in locations.
    pub name: Arc<str>,
    /// Physical lines as decoded (line ends removed).
    pub phys: Vec<String>,
    /// Logical lines (the title line excluded).
    pub lines: Vec<Line>,
    /// The first line, if this file has a title line.
    pub title: Option<String>,
}

impl SourceFile {
    /// The physical line `n` (1-based), if it exists.
    pub fn phys_line(&self, n: u32) -> Option<&str> {
        let i = usize::try_from(n).ok()?.checked_sub(1)?;
        self.phys.get(i).map(String::as_str)
    }
}

/// Decodes bytes: valid UTF-8 stays, every other byte is read as Latin-1. A leading UTF-8
/// byte-order mark is dropped and everything from the first 0x1A (DOS end of file) on is
/// ignored.
pub(crate) fn decode(bytes: &[u8]) -> String {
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

/// Splits on `\r\n`, `\n` and lone `\r` (a final line end adds no empty line).
pub(crate) fn split_physical(text: &str) -> Vec<String> {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len() / 32 + 1);
    let (mut start, mut i) = (0, 0);
    // Line ends are ASCII, so byte offsets next to them are character boundaries.
    while i < b.len() {
        match b[i] {
            b'\r' => {
                out.push(text[start..i].to_string());
                i += if b.get(i + 1) == Some(&b'\n') { 2 } else { 1 };
                start = i;
            }
            b'\n' => {
                out.push(text[start..i].to_string());
                i += 1;
                start = i;
            }
            _ => i += 1,
        }
    }
    if start < b.len() {
        out.push(text[start..].to_string());
    }
    out
}

/// True for characters that separate tokens: whitespace and ASCII control characters.
pub(crate) fn is_space(c: char) -> bool {
    c.is_whitespace() || c.is_control()
}

/// The part of a physical line before an inline comment: `;` anywhere, `$` followed by a
/// space or tab, outside quoted strings that start a token.
fn strip_inline_comment(s: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut prev: Option<char> = None;
    let mut it = s.char_indices().peekable();
    while let Some((i, c)) = it.next() {
        match quote {
            Some(q) => {
                if c == q {
                    quote = None;
                }
            }
            None => match c {
                ';' => return &s[..i],
                '$' if matches!(it.peek(), Some((_, ' ' | '\t'))) => return &s[..i],
                '\'' | '"' if prev.is_none_or(|p| is_space(p) || "=(,{".contains(p)) => {
                    quote = Some(c)
                }
                _ => {}
            },
        }
        prev = Some(c);
    }
    s
}

/// Builds a [`SourceFile`] from raw bytes. With `has_title`, the first physical line is the
/// title whatever it contains.
pub(crate) fn build(name: Arc<str>, bytes: &[u8], has_title: bool) -> SourceFile {
    let text = decode(bytes);
    let phys = split_physical(&text);
    let mut lines: Vec<Line> = Vec::new();
    let mut title = None;
    for (idx, raw) in phys.iter().enumerate() {
        let lineno = u32::try_from(idx + 1).unwrap_or(u32::MAX);
        if idx == 0 && has_title {
            title = Some(raw.trim_end().to_string());
            continue;
        }
        let trimmed = raw.trim_start_matches(is_space);
        if trimmed.is_empty() || trimmed.starts_with('*') || trimmed.starts_with("//") {
            continue;
        }
        let lead = raw.len() - trimmed.len();
        let content = strip_inline_comment(trimmed).trim_end_matches(is_space);
        if content.is_empty() {
            continue;
        }
        if let Some(rest) = content.strip_prefix('+') {
            let col = u32::try_from(lead + 2).unwrap_or(u32::MAX);
            match lines.last_mut() {
                Some(last) if !last.orphan => {
                    last.text.push(' ');
                    last.segs.push(Seg {
                        off: last.text.len(),
                        line: lineno,
                        col,
                    });
                    last.text.push_str(rest);
                }
                _ => lines.push(Line {
                    text: rest.to_string(),
                    segs: vec![Seg {
                        off: 0,
                        line: lineno,
                        col,
                    }],
                    orphan: true,
                }),
            }
            continue;
        }
        lines.push(Line {
            text: content.to_string(),
            segs: vec![Seg {
                off: 0,
                line: lineno,
                col: u32::try_from(lead + 1).unwrap_or(u32::MAX),
            }],
            orphan: false,
        });
    }
    SourceFile {
        name,
        phys,
        lines,
        title,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(s: &[u8], title: bool) -> SourceFile {
        build(Arc::from("t.cir"), s, title)
    }

    /// CRLF, lone CR, trailing 0x1A and Latin-1 bytes are all accepted.
    #[test]
    fn line_ends_and_bytes() {
        let f = b(
            b"title\r\nr1 a b 1\rr2 a b 2\n* caf\xe9\nr3 a b 3\r\n\x1a",
            true,
        );
        assert_eq!(f.title.as_deref(), Some("title"));
        let texts: Vec<_> = f.lines.iter().map(|l| l.text.as_str()).collect();
        assert_eq!(texts, ["r1 a b 1", "r2 a b 2", "r3 a b 3"]);
        assert_eq!(f.phys[3], "* café");
        assert_eq!(
            split_physical("a\r\n\r\rb\n\nc"),
            ["a", "", "", "b", "", "c"]
        );
        assert_eq!(split_physical("a\n"), ["a"]);
        assert!(split_physical("").is_empty());
    }

    /// Continuations join with a space and keep a column map into each physical line.
    #[test]
    fn continuation_positions() {
        let f = b(b"t\nr1 a\n* c\n  + b 1k ; x\n", true);
        assert_eq!(f.lines.len(), 1);
        let l = &f.lines[0];
        assert_eq!(l.text, "r1 a  b 1k");
        assert_eq!(l.pos(0), (2, 1));
        let off = l.text.find("1k").unwrap();
        assert_eq!(l.pos(off), (4, 7));
    }

    /// `;` and `$ ` start comments, but not inside a quoted token.
    #[test]
    fn inline_comments() {
        assert_eq!(strip_inline_comment("r1 a b 1k ; c"), "r1 a b 1k ");
        assert_eq!(strip_inline_comment("r1 a b 1k $ c"), "r1 a b 1k ");
        assert_eq!(strip_inline_comment("r1 a$b c"), "r1 a$b c");
        assert_eq!(strip_inline_comment(".inc 'a;b' ; c"), ".inc 'a;b' ");
    }
}
