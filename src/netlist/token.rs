//! Splitting a logical line into tokens with byte spans (nom parsers over `&str`).
//!
//! Tokens: words (anything without whitespace, `=`, `(`, `)`, `,`, `{`, `}`), `=`, `(`,
//! `)`, `,`, braced expressions `{...}` (nesting allowed) and quoted strings `'...'` /
//! `"..."` (only where a token starts). Inside a word the comparison operators `==`, `<=`,
//! `>=`, `!=` are kept whole so unbraced expressions such as `a<=b` stay one word.

use super::source::is_space;
use nom::branch::alt;
use nom::bytes::complete::{take_while, take_while1};
use nom::character::complete::{char, one_of};
use nom::combinator::{map, not, recognize, value};
use nom::error::{ErrorKind, ParseError};
use nom::multi::{fold_many0, many1_count};
use nom::sequence::{preceded, terminated};
use nom::{IResult, Offset, Parser};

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

/// The tokenizer's nom error: where (the unparsed rest of the line starts at the
/// offending character) and, for a hard failure, what.
#[derive(Debug)]
struct LexErr<'a> {
    at: &'a str,
    message: Option<String>,
}

impl<'a> ParseError<&'a str> for LexErr<'a> {
    fn from_error_kind(input: &'a str, _: ErrorKind) -> Self {
        LexErr {
            at: input,
            message: None,
        }
    }

    fn append(_: &'a str, _: ErrorKind, other: Self) -> Self {
        other
    }
}

type LResult<'a, O> = IResult<&'a str, O, LexErr<'a>>;

fn failure<'a, O>(at: &'a str, message: String) -> LResult<'a, O> {
    Err(nom::Err::Failure(LexErr {
        at,
        message: Some(message),
    }))
}

/// Separators: whitespace and control characters.
fn blanks(i: &str) -> LResult<'_, &str> {
    take_while(is_space).parse(i)
}

/// `{...}` with nesting. Scanned iteratively: nesting depth costs no stack.
fn brace(i: &str) -> LResult<'_, &str> {
    if !i.starts_with('{') {
        return Err(nom::Err::Error(LexErr::from_error_kind(i, ErrorKind::Char)));
    }
    let mut depth = 0usize;
    for (j, b) in i.bytes().enumerate() {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return Ok((&i[j + 1..], &i[..j + 1]));
                }
            }
            _ => {}
        }
    }
    failure(i, "unterminated '{' (missing '}')".into())
}

/// `'...'` or `"..."` (no escapes: the quote ends at the next same quote character).
fn quoted(i: &str) -> LResult<'_, &str> {
    let Some(q) = i.chars().next().filter(|c| *c == '\'' || *c == '"') else {
        return Err(nom::Err::Error(LexErr::from_error_kind(i, ErrorKind::Char)));
    };
    match i[1..].find(q) {
        Some(close) => Ok((&i[close + 2..], &i[..close + 2])),
        None => failure(i, format!("unterminated quote {q}")),
    }
}

/// True for the characters that end a word (`=`, `<`, `>`, `!` may continue one).
fn is_plain(c: char) -> bool {
    !matches!(c, '(' | ')' | ',' | '{' | '}' | '=' | '<' | '>' | '!') && !is_space(c)
}

/// One piece of a word: a run of ordinary characters, an `=` run of two or more (`==`),
/// or `<`, `>`, `!` with the `=` run after them (`<=`, `!=`). The next character picks
/// the parser.
fn word_piece(i: &str) -> LResult<'_, &str> {
    match i.chars().next() {
        Some('=') => recognize((char('='), take_while1(|c| c == '='))).parse(i),
        Some('<' | '>' | '!') => recognize((one_of("<>!"), take_while(|c| c == '='))).parse(i),
        Some(c) if is_plain(c) => take_while1(is_plain).parse(i),
        _ => Err(nom::Err::Error(LexErr::from_error_kind(i, ErrorKind::Char))),
    }
}

/// A word: one or more pieces. A single `=` after anything but `<`, `>`, `!` ends it.
fn word(i: &str) -> LResult<'_, &str> {
    // Most words are one run of ordinary characters: take it, and look for more pieces
    // only when a comparison character follows.
    let (rest, run) = take_while(is_plain).parse(i)?;
    match rest.as_bytes().first() {
        Some(b'=' | b'<' | b'>' | b'!') => recognize(many1_count(word_piece)).parse(i),
        _ if !run.is_empty() => Ok((rest, run)),
        _ => Err(nom::Err::Error(LexErr::from_error_kind(i, ErrorKind::Char))),
    }
}

fn unmatched_close(i: &str) -> LResult<'_, Kind> {
    let (_, _) = char('}').parse(i)?;
    failure(i, "unmatched '}'".into())
}

/// One token and its kind; the first character picks the parser.
fn token(i: &str) -> LResult<'_, (Kind, &str)> {
    fn one<'a>(k: Kind) -> impl Fn(&'a str) -> (Kind, &'a str) {
        move |s| (k, s)
    }
    match i.as_bytes().first() {
        Some(b'=') => alt((
            map(
                recognize(terminated(char('='), not(char('=')))),
                one(Kind::Eq),
            ),
            map(word, one(Kind::Word)),
        ))
        .parse(i),
        Some(b'(') => map(recognize(char('(')), one(Kind::LParen)).parse(i),
        Some(b')') => map(recognize(char(')')), one(Kind::RParen)).parse(i),
        Some(b',') => map(recognize(char(',')), one(Kind::Comma)).parse(i),
        Some(b'}') => map(unmatched_close, |k| (k, "")).parse(i),
        Some(b'{') => map(brace, one(Kind::Brace)).parse(i),
        Some(b'\'' | b'"') => map(quoted, one(Kind::Quote)).parse(i),
        _ => map(word, one(Kind::Word)).parse(i),
    }
}

/// Tokenises `text`.
pub(crate) fn tokenize(text: &str) -> Result<Vec<Token>, TokError> {
    let spanned = |i| {
        let (rest, (kind, s)) = token(i)?;
        let start = text.offset(s);
        Ok((
            rest,
            Token {
                kind,
                start,
                end: start + s.len(),
            },
        ))
    };
    let push = |mut v: Vec<Token>, t| {
        v.push(t);
        v
    };
    let start = || Vec::with_capacity(16);
    let mut line = terminated(
        fold_many0(preceded(blanks, spanned), start, push),
        value((), blanks),
    );
    match line.parse_complete(text) {
        Ok(("", toks)) => Ok(toks),
        Ok((rest, _)) => {
            // Every non-blank character starts some token, so this is not reached; report
            // it as a stray character all the same.
            let off = text.offset(rest);
            Err((
                off,
                1,
                format!("unexpected '{}'", rest.chars().next().unwrap_or(' ')),
            ))
        }
        Err(nom::Err::Error(e) | nom::Err::Failure(e)) => {
            let off = text.offset(e.at);
            Err((off, 1, e.message.unwrap_or_else(|| "bad token".into())))
        }
        Err(nom::Err::Incomplete(_)) => Err((text.len(), 1, "incomplete line".into())),
    }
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

    /// `=` runs and comparison characters: `a===b` and `x!==y` stay one word, `a<b=c`
    /// splits at the single `=`, `==` may start a word; quotes inside a word are ordinary.
    #[test]
    fn equals_signs_and_quotes_in_words() {
        use Kind::*;
        assert_eq!(kinds("a===b x!==y"), vec![(Word, "a===b"), (Word, "x!==y")]);
        assert_eq!(
            kinds("a<b=c ==d it's"),
            vec![
                (Word, "a<b"),
                (Eq, "="),
                (Word, "c"),
                (Word, "==d"),
                (Word, "it's")
            ]
        );
        assert_eq!(kinds("\t=\x01(\u{a0}"), vec![(Eq, "="), (LParen, "(")]);
    }

    /// Errors carry the offset of the offending character and the documented message.
    #[test]
    fn error_offsets_and_messages() {
        assert_eq!(
            tokenize("r1 a b {1+"),
            Err((7, 1, "unterminated '{' (missing '}')".into()))
        );
        assert_eq!(
            tokenize("r1 a \"b"),
            Err((5, 1, "unterminated quote \"".into()))
        );
        assert_eq!(tokenize("r1 a}"), Err((4, 1, "unmatched '}'".into())));
        // Deep nesting is scanned without recursion.
        let deep = format!("{}1{}", "{".repeat(100_000), "}".repeat(100_000));
        assert_eq!(tokenize(&deep).map(|t| t.len()), Ok(1));
    }
}
