//! A statement's tokens as nom input, and the primitive parsers the statement grammars
//! (element cards, directives, `.control` commands) are built from.
//!
//! The grammars run over [`Toks`], a slice of [`Token`]s whose spans point into the
//! statement's logical line, so every token keeps its file:line:col. A grammar that does
//! not match returns [`PErr::At`] (the token where it stopped, `None` at the end of the
//! statement); one that has matched far enough to know what is wrong fails with
//! [`PErr::Diag`], a finished [`NetlistError`] (nom's `Err::Failure`, which `alt` does not
//! try past). [`run`] turns either into the statement's error.

use super::error::NetlistError;
use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use crate::expr::{Expr, parse_number};
use nom::error::{ErrorKind, ParseError};
use nom::{IResult, Input, Needed, Parser};
use std::iter::{Copied, Enumerate};
use std::slice::Iter;

/// The remaining tokens of a statement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Toks<'a>(pub &'a [Token]);

impl<'a> Toks<'a> {
    /// The first token, if any.
    pub fn first(&self) -> Option<Token> {
        self.0.first().copied()
    }
}

impl<'a> Input for Toks<'a> {
    type Item = Token;
    type Iter = Copied<Iter<'a, Token>>;
    type IterIndices = Enumerate<Self::Iter>;

    fn input_len(&self) -> usize {
        self.0.len()
    }

    fn take(&self, index: usize) -> Self {
        Toks(&self.0[..index])
    }

    fn take_from(&self, index: usize) -> Self {
        Toks(&self.0[index..])
    }

    fn take_split(&self, index: usize) -> (Self, Self) {
        let (prefix, suffix) = self.0.split_at(index);
        (Toks(suffix), Toks(prefix))
    }

    fn position<P>(&self, predicate: P) -> Option<usize>
    where
        P: Fn(Self::Item) -> bool,
    {
        self.0.iter().position(|t| predicate(*t))
    }

    fn iter_elements(&self) -> Self::Iter {
        self.0.iter().copied()
    }

    fn iter_indices(&self) -> Self::IterIndices {
        self.iter_elements().enumerate()
    }

    fn slice_index(&self, count: usize) -> Result<usize, Needed> {
        if self.0.len() >= count {
            Ok(count)
        } else {
            Err(Needed::new(count - self.0.len()))
        }
    }
}

/// Why a statement grammar stopped.
#[derive(Debug)]
pub(crate) enum PErr {
    /// Nothing matched at this token (`None`: at the end of the statement).
    At(Option<Token>),
    /// A finished, located error.
    Diag(Box<NetlistError>),
}

impl<'a> ParseError<Toks<'a>> for PErr {
    fn from_error_kind(input: Toks<'a>, _: ErrorKind) -> Self {
        PErr::At(input.first())
    }

    fn append(_: Toks<'a>, _: ErrorKind, other: Self) -> Self {
        other
    }

    fn or(self, other: Self) -> Self {
        // A located diagnostic beats "nothing matched".
        match (&self, &other) {
            (PErr::Diag(_), _) => self,
            _ => other,
        }
    }
}

/// Result of a statement grammar.
pub(crate) type PResult<'a, O> = IResult<Toks<'a>, O, PErr>;

/// Fails hard with `e` (no alternative is tried after it).
pub(crate) fn fail<'a, O>(e: NetlistError) -> PResult<'a, O> {
    Err(nom::Err::Failure(PErr::Diag(Box::new(e))))
}

/// Lifts a statement helper's result into a grammar: its error is final.
pub(crate) fn lift<'a, O>(i: Toks<'a>, r: R<O>) -> PResult<'a, O> {
    match r {
        Ok(v) => Ok((i, v)),
        Err(e) => fail(e),
    }
}

fn mismatch<'a, O>(i: Toks<'a>) -> PResult<'a, O> {
    Err(nom::Err::Error(PErr::At(i.first())))
}

/// Runs `p` on `toks`, which it must consume entirely. A mismatch becomes the error
/// `on_mismatch` builds for the token where the grammar stopped (`None`: the end).
pub(crate) fn run<'a, O>(
    mut p: impl Parser<Toks<'a>, Output = O, Error = PErr>,
    toks: &'a [Token],
    on_mismatch: impl FnOnce(Option<Token>) -> NetlistError,
) -> R<O> {
    match p.parse(Toks(toks)) {
        Ok((rest, v)) if rest.0.is_empty() => Ok(v),
        Ok((rest, _)) => Err(on_mismatch(rest.first())),
        Err(nom::Err::Error(PErr::At(t)) | nom::Err::Failure(PErr::At(t))) => Err(on_mismatch(t)),
        Err(nom::Err::Error(PErr::Diag(e)) | nom::Err::Failure(PErr::Diag(e))) => Err(*e),
        Err(nom::Err::Incomplete(_)) => Err(on_mismatch(None)),
    }
}

/// Runs `p` on a prefix of `toks`: its value and the tokens left after it.
pub(crate) fn prefix<'a, O>(
    mut p: impl Parser<Toks<'a>, Output = O, Error = PErr>,
    toks: &'a [Token],
    on_mismatch: impl FnOnce(Option<Token>) -> NetlistError,
) -> R<(&'a [Token], O)> {
    match p.parse(Toks(toks)) {
        Ok((rest, v)) => Ok((rest.0, v)),
        Err(nom::Err::Error(PErr::At(t)) | nom::Err::Failure(PErr::At(t))) => Err(on_mismatch(t)),
        Err(nom::Err::Error(PErr::Diag(e)) | nom::Err::Failure(PErr::Diag(e))) => Err(*e),
        Err(nom::Err::Incomplete(_)) => Err(on_mismatch(None)),
    }
}

/// Any one token.
pub(crate) fn any(i: Toks<'_>) -> PResult<'_, Token> {
    match i.first() {
        Some(t) => Ok((i.take_from(1), t)),
        None => mismatch(i),
    }
}

/// One token of kind `k`.
pub(crate) fn kind<'a>(k: Kind) -> impl Fn(Toks<'a>) -> PResult<'a, Token> {
    move |i| match i.first() {
        Some(t) if t.kind == k => Ok((i.take_from(1), t)),
        _ => mismatch(i),
    }
}

/// A word token.
pub(crate) fn word(i: Toks<'_>) -> PResult<'_, Token> {
    kind(Kind::Word)(i)
}

/// The end of the statement.
pub(crate) fn end(i: Toks<'_>) -> PResult<'_, ()> {
    if i.0.is_empty() {
        Ok((i, ()))
    } else {
        mismatch(i)
    }
}

/// The word `w` (lowercase), in any case.
pub(crate) fn kw<'a>(st: &'a Stmt<'_>, w: &'static str) -> impl Fn(Toks<'a>) -> PResult<'a, Token> {
    move |i| match i.first() {
        Some(t) if t.kind == Kind::Word && st.text(&t).eq_ignore_ascii_case(w) => {
            Ok((i.take_from(1), t))
        }
        _ => mismatch(i),
    }
}

/// One of the words `ws` (lowercase), in any case: the token and the word matched.
pub(crate) fn kw_of<'a>(
    st: &'a Stmt<'_>,
    ws: &'static [&'static str],
) -> impl Fn(Toks<'a>) -> PResult<'a, (Token, &'static str)> {
    move |i| {
        if let Some(t) = i.first().filter(|t| t.kind == Kind::Word) {
            let text = st.text(&t);
            if let Some(w) = ws.iter().find(|w| text.eq_ignore_ascii_case(w)) {
                return Ok((i.take_from(1), (t, *w)));
            }
        }
        mismatch(i)
    }
}

/// A node name (a word, lowercase); anything else is a final error naming `what`.
pub(crate) fn node<'a>(
    st: &'a Stmt<'_>,
    what: &'static str,
) -> impl Fn(Toks<'a>) -> PResult<'a, String> {
    move |i| {
        let t = i.first();
        lift(i.take_from(t.map_or(0, |_| 1)), st.node(t.as_ref(), what))
    }
}

/// One value token (a number, `{expr}`, `'expr'` or an unbraced expression word) and its
/// value; a malformed expression is a final error.
pub(crate) fn value<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| match i.first() {
        Some(t) if matches!(t.kind, Kind::Word | Kind::Brace | Kind::Quote) => {
            lift(i.take_from(1), st.value(&t))
        }
        _ => mismatch(i),
    }
}

/// A token that can only be a value (a number, `{expr}` or `'expr'`) and its value.
pub(crate) fn literal<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| match i.first() {
        Some(t) if t.kind == Kind::Word => match parse_number(st.text(&t)) {
            Some(v) => Ok((i.take_from(1), Expr::Number(v))),
            None => mismatch(i),
        },
        Some(t) if matches!(t.kind, Kind::Brace | Kind::Quote) => {
            lift(i.take_from(1), st.value(&t))
        }
        _ => mismatch(i),
    }
}

/// A run of at least one token up to (not including) the first token at parenthesis
/// depth 0 for which `stop(tokens, index)` holds, or the end.
pub(crate) fn until<'a>(
    stop: impl Fn(&'a [Token], usize) -> bool,
) -> impl Fn(Toks<'a>) -> PResult<'a, &'a [Token]> {
    move |i| {
        let toks = i.0;
        let mut depth = 0i32;
        let mut n = 0;
        while n < toks.len() {
            if depth <= 0 && n > 0 && stop(toks, n) {
                break;
            }
            match toks[n].kind {
                Kind::LParen => depth += 1,
                Kind::RParen => depth -= 1,
                _ => {}
            }
            n += 1;
        }
        if n == 0 {
            return mismatch(i);
        }
        Ok((i.take_from(n), &toks[..n]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::netlist::source::build;
    use crate::netlist::token::tokenize;
    use nom::branch::alt;
    use nom::multi::many1;
    use std::collections::HashMap;
    use std::sync::Arc;

    /// The primitives over a real statement: keywords in any case, values, `k=v`, and the
    /// mismatch position reported by `run`.
    #[test]
    fn primitives() {
        let f = build(Arc::from("t.cir"), b"t\nAC 2 {x} td\n", true);
        let funcs = HashMap::new();
        let st = Stmt {
            file: &f,
            line: &f.lines[0],
            toks: tokenize(&f.lines[0].text).unwrap(),
            funcs: &funcs,
        };
        let r = run(
            (kw(&st, "ac"), many1(literal(&st)), kw(&st, "td")),
            &st.toks,
            |_| st.err_end("x"),
        )
        .unwrap();
        assert_eq!(r.1, vec![Expr::Number(2.0), Expr::Ident("x".into())]);
        assert_eq!(st.text(&r.2), "td");
        let e = run(
            (kw(&st, "ac"), alt((kw(&st, "dec"), kw(&st, "lin")))),
            &st.toks,
            |t| st.err_tok(&t.unwrap(), "expected DEC or LIN"),
        )
        .unwrap_err();
        assert_eq!(e.loc.to_string(), "t.cir:2:4");
    }
}
