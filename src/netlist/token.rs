//! Splitting a logical line into tokens with byte spans.
//!
//! Tokens: words (anything without whitespace, `=`, `(`, `)`, `,`, `{`, `}`), `=`, `(`,
//! `)`, `,`, braced expressions `{...}` (nesting allowed) and quoted strings `'...'` /
//! `"..."` (only where a token starts). Inside a word the comparison operators `==`, `<=`,
//! `>=`, `!=` are kept whole so unbraced expressions such as `a<=b` stay one word.

use super::source::is_space;

/// Token kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Word,
    Eq,
    LParen,
    RParen,
    Comma,
    /// `{...}`, braces included in the span.
    Brace,
    /// `'...'` or `"..."`, quotes included in the span.
    Quote,
}

/// A token: kind and byte span in the line text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Token {
    pub kind: Kind,
    pub start: usize,
    pub end: usize,
}

/// A tokenising error: byte offset, length and message.
pub(crate) type TokError = (usize, usize, String);

/// Tokenises `text`.
pub(crate) fn tokenize(text: &str) -> Result<Vec<Token>, TokError> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let tok = |kind, start, end| Token { kind, start, end };
    while i < b.len() {
        let Some(c) = text[i..].chars().next() else {
            break;
        };
        if is_space(c) {
            i += c.len_utf8();
            continue;
        }
        match c {
            '=' if b.get(i + 1) != Some(&b'=') => {
                out.push(tok(Kind::Eq, i, i + 1));
                i += 1;
            }
            '(' => {
                out.push(tok(Kind::LParen, i, i + 1));
                i += 1;
            }
            ')' => {
                out.push(tok(Kind::RParen, i, i + 1));
                i += 1;
            }
            ',' => {
                out.push(tok(Kind::Comma, i, i + 1));
                i += 1;
            }
            '}' => return Err((i, 1, "unmatched '}'".into())),
            '{' => {
                let mut depth = 0usize;
                let mut j = i;
                let mut end = None;
                while j < b.len() {
                    match b[j] {
                        b'{' => depth += 1,
                        b'}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = Some(j + 1);
                                break;
                            }
                        }
                        _ => {}
                    }
                    j += 1;
                }
                let Some(end) = end else {
                    return Err((i, 1, "unterminated '{' (missing '}')".into()));
                };
                out.push(tok(Kind::Brace, i, end));
                i = end;
            }
            '\'' | '"' => {
                let q = c as u8;
                let Some(close) = b[i + 1..].iter().position(|&x| x == q) else {
                    return Err((i, 1, format!("unterminated quote {c}")));
                };
                let end = i + 1 + close + 1;
                out.push(tok(Kind::Quote, i, end));
                i = end;
            }
            _ => {
                let start = i;
                let mut prev: Option<char> = None;
                while i < b.len() {
                    let Some(ch) = text[i..].chars().next() else {
                        break;
                    };
                    if is_space(ch) || "(),{}".contains(ch) {
                        break;
                    }
                    if ch == '=' {
                        let cmp_before = matches!(prev, Some('<' | '>' | '!' | '='));
                        let eq_after = b.get(i + 1) == Some(&b'=');
                        if !(cmp_before || eq_after || i == start) {
                            break;
                        }
                    }
                    prev = Some(ch);
                    i += ch.len_utf8();
                }
                out.push(tok(Kind::Word, start, i));
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(s: &str) -> Vec<(Kind, &str)> {
        tokenize(s)
            .unwrap()
            .into_iter()
            .map(|t| (t.kind, &s[t.start..t.end]))
            .collect()
    }

    /// Words, punctuation, braces and quotes, and comparison operators inside words.
    #[test]
    fn tokens() {
        use Kind::*;
        assert_eq!(
            kinds("EGND 99 0 POLY(2) (3,0) {a + {b}} 'x y' k=v a<=b c==d"),
            vec![
                (Word, "EGND"),
                (Word, "99"),
                (Word, "0"),
                (Word, "POLY"),
                (LParen, "("),
                (Word, "2"),
                (RParen, ")"),
                (LParen, "("),
                (Word, "3"),
                (Comma, ","),
                (Word, "0"),
                (RParen, ")"),
                (Brace, "{a + {b}}"),
                (Quote, "'x y'"),
                (Word, "k"),
                (Eq, "="),
                (Word, "v"),
                (Word, "a<=b"),
                (Word, "c==d"),
            ]
        );
        assert!(tokenize("r1 a b {1").is_err());
        assert!(tokenize("r1 a b '1").is_err());
        assert!(tokenize("r1 a b 1}").is_err());
    }
}
