//! One statement being parsed: its tokens, location mapping and value helpers.

use super::error::{NetlistError, clip};
use super::source::{Line, SourceFile};
use super::token::{Kind, Token};
use super::toks::{PErr, PResult, Toks, fail, kind, lift, run, until, value, word};
use crate::diag::Loc;
use crate::expr::{Expr, parse_expr_with, parse_number};
use nom::Parser;
use nom::branch::alt;
use nom::combinator::opt;
use nom::multi::{fold_many0, many0, many0_count, separated_list1};
use nom::sequence::terminated;
use std::collections::HashMap;

/// Vector functions of one argument that waveform expressions may call: magnitude (`mag`,
/// `vm`), decibels 20·log10|x| (`db`, `vdb`), phase (`ph`, `phase`, `vp`; degrees in
/// ngspice's `.meas`), real and imaginary parts (`real`, `vr`, `imag`, `vi`), and
/// ngspice's `par('expr')`.
pub(crate) const SIGNAL_FUNCS: &[&str] = &[
    "mag", "vm", "db", "vdb", "ph", "phase", "vp", "real", "vr", "imag", "vi", "par",
];

/// A `key = value[, value ...]` group.
pub(crate) struct Kv {
    /// Lowercase key.
    pub key: String,
    /// The key token.
    pub tok: Token,
    /// Comma-separated values (at least one).
    pub values: Vec<Expr>,
}

/// A statement under parse.
pub(crate) struct Stmt<'a> {
    pub file: &'a SourceFile,
    pub line: &'a Line,
    pub toks: Vec<Token>,
    pub funcs: &'a HashMap<String, usize>,
}

pub(crate) type R<T> = Result<T, NetlistError>;

impl<'a> Stmt<'a> {
    /// The text of a token.
    pub fn text(&self, t: &Token) -> &'a str {
        &self.line.text[t.start..t.end]
    }

    /// The lowercase text of a token.
    pub fn lower(&self, t: &Token) -> String {
        self.text(t).to_lowercase()
    }

    /// The location of byte `off` of the line text.
    pub fn loc_at(&self, off: usize) -> Loc {
        let (line, col) = self.line.pos(off);
        Loc::new(self.file.name.clone(), line, col)
    }

    /// The statement's location (its first token).
    pub fn loc(&self) -> Loc {
        self.loc_at(self.toks.first().map(|t| t.start).unwrap_or(0))
    }

    /// The location of a token.
    pub fn loc_tok(&self, t: &Token) -> Loc {
        self.loc_at(t.start)
    }

    /// An error at byte `off` underlining `len` bytes.
    pub fn err_at(&self, off: usize, len: usize, msg: impl Into<String>) -> NetlistError {
        let loc = self.loc_at(off);
        let source_line = self.file.phys_line(loc.line).map(str::to_string);
        NetlistError {
            loc,
            message: msg.into(),
            source_line,
            hint: None,
            span: u32::try_from(len.max(1)).unwrap_or(1),
        }
    }

    /// An error at a token.
    pub fn err_tok(&self, t: &Token, msg: impl Into<String>) -> NetlistError {
        self.err_at(t.start, t.end - t.start, msg)
    }

    /// An error just past the last token (for "missing ..." errors).
    pub fn err_end(&self, msg: impl Into<String>) -> NetlistError {
        let end = self.toks.last().map(|t| t.end).unwrap_or(0);
        let e = self.err_at(end.saturating_sub(1), 1, msg);
        NetlistError {
            loc: Loc {
                col: e.loc.col + 1,
                ..e.loc
            },
            ..e
        }
    }

    /// The statement text quoted for messages.
    pub fn quoted(&self) -> String {
        format!("\"{}\"", clip(self.line.text.trim(), 60))
    }

    /// Parses the text in byte range `start..end` of the line as an expression. A range
    /// that is exactly one `{...}` or quoted token is parsed without its delimiters.
    pub fn expr_range(&self, start: usize, end: usize) -> R<Expr> {
        let funcs = self.funcs;
        self.expr_range_with(start, end, &|n| funcs.get(n).copied())
    }

    /// Like [`expr_range`](Self::expr_range) with the functions `lookup` gives the arity of
    /// (besides the built-ins).
    pub fn expr_range_with(
        &self,
        start: usize,
        end: usize,
        lookup: &dyn Fn(&str) -> Option<usize>,
    ) -> R<Expr> {
        let raw = &self.line.text[start..end];
        let trimmed = raw.trim_end();
        let quoted = trimmed.len() >= 2
            && ((trimmed.starts_with('\'') && trimmed.ends_with('\''))
                || (trimmed.starts_with('"') && trimmed.ends_with('"')))
            && !trimmed[1..trimmed.len() - 1].contains(['\'', '"']);
        let (s, off) = if quoted || outer_braces(trimmed) {
            (&trimmed[1..trimmed.len() - 1], start + 1)
        } else {
            (trimmed, start)
        };
        parse_expr_with(s, lookup).map_err(|e| {
            let at = off + e.offset.min(s.len());
            let len = s[e.offset.min(s.len())..]
                .split(|c: char| c.is_whitespace())
                .next()
                .map(str::len)
                .unwrap_or(1);
            self.err_at(
                at,
                len,
                format!("bad expression '{}': {}", clip(s, 60), e.message),
            )
        })
    }

    /// A waveform expression over a run of tokens (`.meas`, `.control`): besides the
    /// built-ins and `.func`s it may call the vector functions of [`SIGNAL_FUNCS`]
    /// (`vdb(out)` is `Call("vdb", [Ident("out")])`).
    pub fn signal_of(&self, toks: &[Token]) -> R<Expr> {
        let (Some(a), Some(b)) = (toks.first(), toks.last()) else {
            return Err(self.err_end("missing expression"));
        };
        if let [t] = toks
            && t.kind == Kind::Word
            && let Some(v) = parse_number(self.text(t))
        {
            return Ok(Expr::Number(v));
        }
        let funcs = self.funcs;
        self.expr_range_with(a.start, b.end, &|n| {
            funcs
                .get(n)
                .copied()
                .or_else(|| SIGNAL_FUNCS.contains(&n).then_some(1))
        })
    }

    /// Parses one token as a value: a number, `{expr}`, `'expr'` or an unbraced expression
    /// word (a parameter name, `2*x`, ...).
    pub fn value(&self, t: &Token) -> R<Expr> {
        match t.kind {
            Kind::Word => {
                if let Some(v) = parse_number(self.text(t)) {
                    return Ok(Expr::Number(v));
                }
                self.expr_range(t.start, t.end)
            }
            Kind::Brace | Kind::Quote => self.expr_range(t.start, t.end),
            _ => Err(self.err_tok(t, format!("expected a value, found '{}'", self.text(t)))),
        }
    }

    /// True if a token can only be a value: a number, `{...}` or a quoted expression.
    pub fn is_value(&self, t: &Token) -> bool {
        match t.kind {
            Kind::Brace | Kind::Quote => true,
            Kind::Word => parse_number(self.text(t)).is_some(),
            _ => false,
        }
    }

    /// True if `toks[i]` is a word followed by `=`.
    pub fn is_kv_at(&self, toks: &[Token], i: usize) -> bool {
        toks.get(i).is_some_and(|t| t.kind == Kind::Word)
            && toks.get(i + 1).is_some_and(|t| t.kind == Kind::Eq)
    }

    /// Index of the first `word =` at parenthesis depth 0, or `toks.len()`.
    pub fn first_kv(&self, toks: &[Token]) -> usize {
        let mut depth = 0i32;
        for i in 0..toks.len() {
            match toks[i].kind {
                Kind::LParen => depth += 1,
                Kind::RParen => depth -= 1,
                _ => {}
            }
            if depth == 0 && self.is_kv_at(toks, i) {
                return i;
            }
        }
        toks.len()
    }

    /// A node name from a token (lowercase).
    pub fn node(&self, t: Option<&Token>, what: &str) -> R<String> {
        match t {
            Some(t) if t.kind == Kind::Word => Ok(self.lower(t)),
            Some(t) => Err(self.err_tok(t, format!("expected {what}, found '{}'", self.text(t)))),
            None => Err(self.err_end(format!("missing {what} in {}", self.quoted()))),
        }
    }

    /// Parses `key = value[, value...]` groups separated by spaces or commas. A value runs
    /// up to the next `word =` at parenthesis depth 0, so unbraced expressions may contain
    /// spaces (`.param a = b + 1`).
    pub fn kv_groups(&self, toks: &[Token]) -> R<Vec<Kv>> {
        let group = |i| {
            let (i, _) = many0_count(kind(Kind::Comma)).parse(i)?;
            if i.0.is_empty() {
                return Err(nom::Err::Error(PErr::At(None)));
            }
            match (word, kind(Kind::Eq)).parse(i) {
                Ok((i, (key_tok, _))) => self.kv_value(i, key_tok),
                Err(_) => {
                    let t = i.0[0];
                    fail(self.err_tok(
                        &t,
                        format!("expected name=value, found '{}'", self.text(&t)),
                    ))
                }
            }
        };
        run(
            terminated(many0(group), many0_count(kind(Kind::Comma))),
            toks,
            |t| match t {
                Some(t) => self.err_tok(&t, format!("unexpected '{}'", self.text(&t))),
                None => self.err_end("unexpected end of statement"),
            },
        )
    }

    /// The value run of a `key =` group (after the `=`): up to the next `word =` at depth
    /// 0, trailing commas dropped, split at depth-0 commas into values.
    fn kv_value<'t>(&self, i: Toks<'t>, key_tok: Token) -> PResult<'t, Kv> {
        let key = self.lower(&key_tok);
        let key = key.strip_prefix("params:").unwrap_or(&key).to_string();
        let (i, run_toks) = opt(until(|t, n| self.is_kv_at(t, n))).parse(i)?;
        let mut vals = run_toks.unwrap_or(&[]);
        while let [rest @ .., last] = vals
            && last.kind == Kind::Comma
        {
            vals = rest;
        }
        if vals.is_empty() {
            return fail(self.err_tok(&key_tok, format!("missing value for '{key}'")));
        }
        let one = |j| {
            let (j, g) = until(|t: &[Token], n| t[n].kind == Kind::Comma)(j)?;
            lift(j, self.expr_of(g))
        };
        let (rest, values) = separated_list1(kind(Kind::Comma), one)
            .parse(Toks(vals))
            .or_else(|e| match e {
                nom::Err::Error(_) => Ok((Toks(vals), Vec::new())),
                e => Err(e),
            })?;
        if let Some(first) = rest.first() {
            // An empty value: `a=,1` or `a=1,,2`.
            let at = if values.is_empty() { first } else { rest.0[1] };
            return fail(self.err_tok(&at, "empty value"));
        }
        Ok((
            i,
            Kv {
                key,
                tok: key_tok,
                values,
            },
        ))
    }

    /// The value of a run of tokens: one token as [`value`](Self::value), several as the
    /// expression spanning them.
    pub fn expr_of(&self, toks: &[Token]) -> R<Expr> {
        match toks {
            [] => Err(self.err_end("missing value")),
            [t] => self.value(t),
            [a, .., b] => self.expr_range(a.start, b.end),
        }
    }

    /// Like [`kv_groups`](Self::kv_groups) but every key must have exactly one value.
    pub fn kv_single(&self, toks: &[Token]) -> R<Vec<(String, Token, Expr)>> {
        let mut out = Vec::new();
        for kv in self.kv_groups(toks)? {
            if kv.values.len() != 1 {
                return Err(self.err_tok(
                    &kv.tok,
                    format!("'{}' takes one value, got {}", kv.key, kv.values.len()),
                ));
            }
            let v = kv.values.into_iter().next().unwrap_or(Expr::Number(0.0));
            out.push((kv.key, kv.tok, v));
        }
        Ok(out)
    }

    /// Values from a list of tokens, ignoring parentheses and commas (`(0,0.5,0.5)`).
    pub fn flat_values(&self, toks: &[Token]) -> R<Vec<Expr>> {
        let punct = alt((kind(Kind::LParen), kind(Kind::RParen), kind(Kind::Comma)));
        let item = alt((punct.map(|_| None), value(self).map(Some)));
        let collect = fold_many0(item, Vec::new, |mut acc, v| {
            acc.extend(v);
            acc
        });
        run(collect, toks, |t| match t {
            Some(t) => self.err_tok(&t, format!("expected a value, found '{}'", self.text(&t))),
            None => self.err_end("expected a value"),
        })
    }
}

/// True if `s` is one `{...}` group (the first `{` closes at the last byte).
fn outer_braces(s: &str) -> bool {
    if !s.starts_with('{') || !s.ends_with('}') {
        return false;
    }
    let mut depth = 0usize;
    for (i, c) in s.bytes().enumerate() {
        match c {
            b'{' => depth += 1,
            b'}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return i == s.len() - 1;
                }
            }
            _ => {}
        }
    }
    false
}
