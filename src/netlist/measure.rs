//! The `.meas` / `.measure` grammar (ngspice and LTspice forms; the `meas` control
//! command shares it).
//!
//! ```text
//! meas    := [TRAN | AC | DC] name kind
//! kind    := TRIG point TARG point
//!          | WHEN cross
//!          | (FIND | DERIV[ATIVE]) expr (WHEN cross | at)
//!          | (AVG | RMS | MIN | MAX | PP | INTEG[RAL] | MIN_AT | MAX_AT) expr window*
//!          | PARAM [=] expr
//! point   := at | cross
//! at      := AT [=] value
//! cross   := signal (VAL = level | = level) option*
//! option  := TD = v | FROM = v | TO = v | (RISE | FALL | CROSS) = (n | LAST)
//! window  := FROM [=] v | TO [=] v | TD = v | TRIG point | TARG point
//! ```
//! Expressions (`signal`, `level`, `expr`) run to the next clause keyword (or `=`, for a
//! signal) at parenthesis depth 0, so `V(out)*I(vout)` and `3*V(y)` need no braces.

use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use super::toks::{PResult, Toks, any, end, fail, kind, kw, kw_of, lift, run, until, word};
use super::types::*;
use crate::expr::{Expr, parse_number};
use nom::Parser;
use nom::branch::alt;
use nom::combinator::opt;

/// Words that end an expression in a `.meas` line.
const CLAUSE_WORDS: &[&str] = &[
    "trig", "targ", "when", "find", "at", "from", "to", "td", "val", "rise", "fall", "cross",
];

const KINDS: &str = "TRIG ... TARG ..., WHEN, FIND ... WHEN|AT, DERIV ... WHEN|AT, AVG, RMS, MIN, MAX, PP, INTEG, MIN_AT, MAX_AT, PARAM";

fn is_clause(st: &Stmt, t: &Token) -> bool {
    t.kind == Kind::Word
        && CLAUSE_WORDS
            .iter()
            .any(|w| st.text(t).eq_ignore_ascii_case(w))
}

/// An expression up to the next clause word (and, with `stop_at_eq`, `=`) at depth 0.
fn expr<'a>(st: &'a Stmt<'_>, stop_at_eq: bool) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| {
        let (i, toks) =
            until(|t: &[Token], n| is_clause(st, &t[n]) || (stop_at_eq && t[n].kind == Kind::Eq))(
                i,
            )?;
        if toks.len() == 1 && toks[0].kind == Kind::Eq {
            return Err(nom::Err::Error(super::toks::PErr::At(Some(toks[0]))));
        }
        lift(i, st.signal_of(toks))
    }
}

/// A value after `KEY` or `KEY =`.
fn keyed<'a>(
    st: &'a Stmt<'_>,
    key: Token,
    need_eq: bool,
) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| {
        let (i, eq) = opt(kind(Kind::Eq)).parse(i)?;
        if need_eq && eq.is_none() {
            return fail(st.err_tok(&key, format!("expected '=' after '{}'", st.text(&key))));
        }
        match expr(st, false)(i) {
            Ok(r) => Ok(r),
            Err(nom::Err::Error(_)) => fail(st.err_tok(
                &key,
                format!("missing value for '{}'", st.text(&key).to_lowercase()),
            )),
            Err(e) => Err(e),
        }
    }
}

fn count(st: &Stmt, key: &Token, t: Option<Token>) -> R<CrossingCount> {
    let Some(t) = t else {
        return Err(st.err_tok(key, format!("missing value for '{}'", st.lower(key))));
    };
    let text = st.text(&t);
    if text.eq_ignore_ascii_case("last") {
        return Ok(CrossingCount::Last);
    }
    match parse_number(text) {
        Some(n) if n >= 1.0 && n.fract() == 0.0 && n <= f64::from(u32::MAX) => {
            Ok(CrossingCount::Nth(n as u32))
        }
        _ => Err(st.err_tok(
            &t,
            format!(
                "{}= takes a count (1, 2, ...) or LAST, found '{text}'",
                st.text(key).to_uppercase()
            ),
        )),
    }
}

/// `signal (VAL=level | =level) option*`.
fn cross<'a>(st: &'a Stmt<'_>, at_word: Token) -> impl Fn(Toks<'a>) -> PResult<'a, MeasPoint> {
    move |i| {
        let (i, signal) = match expr(st, true)(i) {
            Ok(r) => r,
            Err(nom::Err::Error(_)) => {
                return fail(st.err_tok(
                    &at_word,
                    format!(
                        "{} needs a signal and a level",
                        st.text(&at_word).to_uppercase()
                    ),
                ));
            }
            Err(e) => return Err(e),
        };
        let (i, level) = match (kind(Kind::Eq), expr(st, false)).parse(i) {
            Ok((i, (_, level))) => (i, level),
            Err(nom::Err::Error(_)) => match kw(st, "val")(i) {
                Ok((i, v)) => keyed(st, v, true)(i)?,
                Err(_) => {
                    return fail(
                        match i.first() {
                            Some(t) => st.err_tok(&t, "expected VAL=level or =level"),
                            None => st.err_end("expected VAL=level or =level"),
                        }
                        .with_hint("e.g. WHEN v(out)=0.5, TRIG v(in) VAL=0.5 RISE=1"),
                    );
                }
            },
            Err(e) => return Err(e),
        };
        let mut td = None;
        let mut crossing = None;
        let mut from = None;
        let mut to = None;
        let mut i = i;
        while let Ok((j, (k, w))) =
            kw_of(st, &["td", "rise", "fall", "cross", "from", "to"]).parse(i)
        {
            match w {
                "td" | "from" | "to" => {
                    let (j, v) = keyed(st, k, true)(j)?;
                    let slot = match w {
                        "td" => &mut td,
                        "from" => &mut from,
                        _ => &mut to,
                    };
                    if slot.replace(v).is_some() {
                        return fail(st.err_tok(&k, format!("'{w}' given twice")));
                    }
                    i = j;
                }
                _ => {
                    let (j, _) = match kind(Kind::Eq)(j) {
                        Ok(r) => r,
                        Err(_) => {
                            return fail(
                                st.err_tok(&k, format!("expected '=' after '{}'", st.text(&k))),
                            );
                        }
                    };
                    let (j, t) = opt(any).parse(j)?;
                    let n = lift(j, count(st, &k, t))?.1;
                    let c = match w {
                        "rise" => Crossing::Rise(n),
                        "fall" => Crossing::Fall(n),
                        _ => Crossing::Cross(n),
                    };
                    if crossing.replace(c).is_some() {
                        return fail(st.err_tok(&k, "only one of RISE, FALL, CROSS may be given"));
                    }
                    i = j;
                }
            }
        }
        Ok((
            i,
            MeasPoint::Cross {
                signal,
                level,
                td,
                crossing,
                from,
                to,
            },
        ))
    }
}

/// `AT [=] value`.
fn at<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, MeasPoint> {
    move |i| {
        let (i, k) = kw(st, "at")(i)?;
        let (i, v) = keyed(st, k, false)(i)?;
        Ok((i, MeasPoint::At(v)))
    }
}

/// A TRIG/TARG point: `AT=x` or a crossing.
fn point<'a>(st: &'a Stmt<'_>, word_tok: Token) -> impl Fn(Toks<'a>) -> PResult<'a, MeasPoint> {
    move |i| alt((at(st), cross(st, word_tok))).parse(i)
}

/// `WHEN cross` or `AT=x` after FIND/DERIV.
fn find_point<'a>(st: &'a Stmt<'_>, head: Token) -> impl Fn(Toks<'a>) -> PResult<'a, MeasPoint> {
    move |i| {
        if let Ok((i, w)) = kw(st, "when")(i) {
            return cross(st, w)(i);
        }
        match at(st)(i) {
            Ok(r) => Ok(r),
            Err(nom::Err::Error(_)) => fail(
                match i.first() {
                    Some(t) => st.err_tok(&t, format!("unexpected '{}'", st.text(&t))),
                    None => st.err_end(format!(
                        "{} needs WHEN ... or AT=...",
                        st.text(&head).to_uppercase()
                    )),
                }
                .with_hint(format!(
                    "{} v(out) WHEN v(in)=0.5 RISE=1, or {} v(out) AT=1m",
                    st.text(&head).to_uppercase(),
                    st.text(&head).to_uppercase()
                )),
            ),
            Err(e) => Err(e),
        }
    }
}

/// The window clauses of a statistic.
fn window<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, MeasWindow> {
    move |i| {
        let mut w = MeasWindow::default();
        let mut i = i;
        while let Ok((j, (k, key))) = kw_of(st, &["from", "to", "td", "trig", "targ"]).parse(i) {
            let dup = match key {
                "from" | "to" | "td" => {
                    let (j, v) = keyed(st, k, key == "td")(j)?;
                    i = j;
                    match key {
                        "from" => w.from.replace(v).is_some(),
                        "to" => w.to.replace(v).is_some(),
                        _ => w.td.replace(v).is_some(),
                    }
                }
                _ => {
                    let (j, p) = point(st, k)(j)?;
                    i = j;
                    if key == "trig" {
                        w.trig.replace(p).is_some()
                    } else {
                        w.targ.replace(p).is_some()
                    }
                }
            };
            if dup {
                return fail(st.err_tok(&k, format!("'{key}' given twice")));
            }
        }
        Ok((i, w))
    }
}

/// The measurement after its name.
fn kind_of<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, MeasKind> {
    move |i| {
        let words = &[
            "trig",
            "when",
            "find",
            "deriv",
            "derivative",
            "avg",
            "rms",
            "min",
            "max",
            "pp",
            "integ",
            "integral",
            "min_at",
            "max_at",
            "param",
        ];
        let (i, (k, w)) = match kw_of(st, words)(i) {
            Ok(r) => r,
            Err(_) => {
                return fail(
                    match i.first() {
                        Some(t) => st.err_tok(&t, format!("unknown measurement '{}'", st.text(&t))),
                        None => st.err_end("missing measurement after the name"),
                    }
                    .with_hint(format!("measurements: {KINDS}")),
                );
            }
        };
        let need_expr = |i| match expr(st, false)(i) {
            Err(nom::Err::Error(_)) => fail(st.err_tok(
                &k,
                format!("{} needs an expression", st.text(&k).to_uppercase()),
            )),
            r => r,
        };
        match w {
            "trig" => {
                let (i, trig) = point(st, k)(i)?;
                let (i, t) = match kw(st, "targ")(i) {
                    Ok(r) => r,
                    Err(_) => {
                        return fail(match i.first() {
                            Some(t) => st.err_tok(&t, format!("unexpected '{}'", st.text(&t))),
                            None => st.err_end("TRIG needs a TARG"),
                        });
                    }
                };
                let (i, targ) = point(st, t)(i)?;
                Ok((i, MeasKind::TrigTarg { trig, targ }))
            }
            "when" => {
                let (i, p) = cross(st, k)(i)?;
                Ok((i, MeasKind::When(p)))
            }
            "find" | "deriv" | "derivative" => {
                let (i, e) = need_expr(i)?;
                let (i, at) = find_point(st, k)(i)?;
                Ok((
                    i,
                    if w == "find" {
                        MeasKind::Find { expr: e, at }
                    } else {
                        MeasKind::Deriv { expr: e, at }
                    },
                ))
            }
            "param" => {
                let (i, _) = opt(kind(Kind::Eq)).parse(i)?;
                let (i, e) = need_expr(i)?;
                Ok((i, MeasKind::Param(e)))
            }
            _ => {
                let stat = match w {
                    "avg" => MeasStat::Avg,
                    "rms" => MeasStat::Rms,
                    "min" => MeasStat::Min,
                    "max" => MeasStat::Max,
                    "pp" => MeasStat::Pp,
                    "min_at" => MeasStat::MinAt,
                    "max_at" => MeasStat::MaxAt,
                    _ => MeasStat::Integ,
                };
                let (i, e) = need_expr(i)?;
                let (i, window) = window(st)(i)?;
                Ok((
                    i,
                    MeasKind::Stat {
                        stat,
                        expr: e,
                        window,
                    },
                ))
            }
        }
    }
}

/// The words after `.meas` / `meas`; `what` names the statement in messages.
pub(crate) fn measure(st: &Stmt, toks: &[Token], what: &str) -> R<Measure> {
    let head = |i| {
        let (i, analysis) = opt(kw_of(st, &["tran", "ac", "dc"])).parse(i)?;
        if analysis.is_none()
            && let Ok((_, ((t, _), _))) =
                (kw_of(st, &["op", "tf", "noise", "sp", "disto", "pz"]), word).parse(i)
        {
            return fail(
                st.err_tok(
                    &t,
                    format!(
                        "{what} of {} analyses is not supported",
                        st.text(&t).to_uppercase()
                    ),
                )
                .with_hint(format!("{what} applies to TRAN, AC or DC")),
            );
        }
        let (i, name) = match word(i) {
            Ok(r) => r,
            Err(_) => return fail(st.err_end(format!("{what} needs a result name"))),
        };
        let (i, kind) = kind_of(st)(i)?;
        let (i, _) = end(i).or_else(|_| {
            let t = i.0[0];
            fail(st.err_tok(&t, format!("unexpected '{}' in {what}", st.text(&t))))
        })?;
        let analysis = analysis.map(|(_, a)| match a {
            "tran" => MeasAnalysis::Tran,
            "ac" => MeasAnalysis::Ac,
            _ => MeasAnalysis::Dc,
        });
        Ok((
            i,
            Measure {
                analysis,
                name: st.lower(&name),
                kind,
                loc: st.loc(),
            },
        ))
    };
    run(head, toks, |_| st.err_end(format!("bad {what}")))
}

/// `.meas` / `.measure`.
pub(crate) fn meas(st: &Stmt) -> R<Directive> {
    Ok(Directive::Meas(measure(st, &st.toks[1..], ".meas")?))
}
