//! Grammars of the sweeping and spectral directives: `.ac`, `.dc`, `.step`, `.four`
//! (their control-command forms share them).
//!
//! ```text
//! ac     := (DEC | OCT | LIN) points fstart fstop
//! dc     := sweep [sweep]
//! step   := sweep
//! sweep  := [LIN | DEC | OCT] var (start stop step_or_points | LIST value+)
//! var    := TEMP | PARAM name | vname | iname | rname | type model ( param )
//! four   := freq [nharm [nperiods]] vector+
//! ```
//! `value+` of `LIST` are literal values (numbers, `{expr}`, `'expr'`), so the list ends at
//! the next word (the second sweep's variable).

use super::directive::vectors_of;
use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use super::toks::{PResult, Toks, any, fail, kind, kw, kw_of, lift, literal, prefix, run, word};
use super::types::*;
use crate::expr::Expr;
use nom::Parser;
use nom::combinator::opt;
use nom::multi::{many0, many0_count, many1};

/// One value (any value token; commas before it are skipped).
fn arg<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| {
        let (i, _) = many0_count(kind(Kind::Comma)).parse(i)?;
        let (i, t) = any(i)?;
        if matches!(t.kind, Kind::Word | Kind::Brace | Kind::Quote) {
            lift(i, st.value(&t))
        } else {
            fail(st.err_tok(&t, format!("expected a value, found '{}'", st.text(&t))))
        }
    }
}

/// Exactly `n` values; `what` names the statement and `form` its syntax in messages.
fn args_n<'a>(
    st: &'a Stmt<'_>,
    n: usize,
    after: Token,
    what: &'a str,
    form: &'a str,
) -> impl Fn(Toks<'a>) -> PResult<'a, Vec<Expr>> {
    move |i| {
        let mut out = Vec::with_capacity(n);
        let mut i = i;
        for _ in 0..n {
            match arg(st)(i) {
                Ok((j, v)) => {
                    out.push(v);
                    i = j;
                }
                Err(nom::Err::Error(_)) => {
                    return fail(
                        st.err_end(format!(
                            "{what} needs {n} values after '{}', got {}",
                            st.text(&after),
                            out.len()
                        ))
                        .with_hint(form.to_string()),
                    );
                }
                Err(e) => return Err(e),
            }
        }
        Ok((i, out))
    }
}

const AC_FORM: &str = ".ac DEC|OCT|LIN N FSTART FSTOP (N points per decade, per octave, or in all)";

/// `(DEC|OCT|LIN) points fstart fstop` (the words after `.ac` / `ac`).
pub(crate) fn ac_sweep(st: &Stmt, toks: &[Token], what: &str) -> R<AcSweep> {
    let grammar = |i| {
        let (i, (t, w)) = kw_of(st, &["dec", "oct", "lin"])(i)?;
        let spacing = match w {
            "dec" => AcSpacing::Dec,
            "oct" => AcSpacing::Oct,
            _ => AcSpacing::Lin,
        };
        let (i, v) = args_n(st, 3, t, what, AC_FORM)(i)?;
        let mut v = v.into_iter();
        let mut next = || v.next().unwrap_or(Expr::Number(0.0));
        Ok((
            i,
            AcSweep {
                spacing,
                points: next(),
                fstart: next(),
                fstop: next(),
            },
        ))
    };
    run(grammar, toks, |t| {
        match t {
            Some(t) if toks.first() == Some(&t) => st.err_tok(
                &t,
                format!("{what} needs DEC, OCT or LIN, found '{}'", st.text(&t)),
            ),
            Some(t) => st.err_tok(&t, format!("too many values in {what}")),
            None => st.err_end(format!("{what} needs DEC, OCT or LIN and three values")),
        }
        .with_hint(AC_FORM)
    })
}

/// `.ac`.
pub(crate) fn ac(st: &Stmt) -> R<Directive> {
    Ok(Directive::Ac {
        sweep: ac_sweep(st, &st.toks[1..], ".ac")?,
        loc: st.loc(),
    })
}

const SWEEP_FORM: &str = "[LIN|DEC|OCT] (VNAME | INAME | RNAME | PARAM NAME | TYPE MODEL(PARAM) | TEMP) START STOP STEP, or NAME LIST V1 V2 ...";

/// One sweep: `[LIN|DEC|OCT] var (start stop step | LIST values...)`.
fn sweep<'a>(st: &'a Stmt<'_>, what: &'a str) -> impl Fn(Toks<'a>) -> PResult<'a, Sweep> {
    move |i| {
        let first = i.first();
        let (i, spacing) = opt(kw_of(st, &["lin", "dec", "oct"])).parse(i)?;
        let (i, var_tok) = word(i)?;
        let var_name = st.lower(&var_tok);
        // `TYPE MODEL(PARAM)`: a model parameter (LTspice).
        if let Ok((j, (m, _, p, _))) = (word, kind(Kind::LParen), word, kind(Kind::RParen)).parse(i)
        {
            let var = SweepVar::ModelParam {
                kind: var_name,
                model: st.lower(&m),
                param: st.lower(&p),
            };
            return sweep_values_of(st, what, j, first.unwrap_or(var_tok), spacing, var_tok, var);
        }
        let (i, var) = match var_name.as_str() {
            "temp" => (i, SweepVar::Temp),
            "param" => match word(i) {
                Ok((i, p)) => (i, SweepVar::Param(st.lower(&p))),
                Err(_) => {
                    return fail(
                        st.err_tok(&var_tok, format!("{what} param needs a parameter name"))
                            .with_hint(format!("{what} {SWEEP_FORM}")),
                    );
                }
            },
            n if n.starts_with('v') || n.starts_with('i') => (i, SweepVar::Source(n.to_string())),
            n if n.starts_with('r') => (i, SweepVar::Element(n.to_string())),
            n => {
                return fail(
                    st.err_tok(&var_tok, format!("{what} cannot sweep '{n}'"))
                        .with_hint(format!(
                            "{what} sweeps the DC value of a V or I source, a resistor, a parameter (PARAM NAME), a model parameter (TYPE MODEL(PARAM)) or TEMP: {what} {SWEEP_FORM}"
                        )),
                );
            }
        };
        sweep_values_of(st, what, i, first.unwrap_or(var_tok), spacing, var_tok, var)
    }
}

/// The values of a sweep of `var` (named by `var_tok`), after its variable.
fn sweep_values_of<'a>(
    st: &'a Stmt<'_>,
    what: &'a str,
    i: Toks<'a>,
    first: Token,
    spacing: Option<(Token, &'static str)>,
    var_tok: Token,
    var: SweepVar,
) -> PResult<'a, Sweep> {
    {
        let (i, list) = opt(kw(st, "list")).parse(i)?;
        let (i, values) = if let Some(l) = list {
            if let Some((t, _)) = spacing {
                return fail(st.err_tok(&t, format!("{what}: LIST takes no LIN/DEC/OCT")));
            }
            match many1(literal(st)).parse(i) {
                Ok((i, v)) => (i, SweepValues::List(v)),
                Err(nom::Err::Error(_)) => {
                    return fail(st.err_tok(&l, format!("{what}: LIST needs values")));
                }
                Err(e) => return Err(e),
            }
        } else {
            let (i, v) = args_n(st, 3, var_tok, what, SWEEP_FORM)(i)?;
            let mut v = v.into_iter();
            let mut next = || v.next().unwrap_or(Expr::Number(0.0));
            let (start, stop, third) = (next(), next(), next());
            let values = match spacing.map(|s| s.1) {
                Some("dec") => SweepValues::Dec {
                    start,
                    stop,
                    points: third,
                },
                Some("oct") => SweepValues::Oct {
                    start,
                    stop,
                    points: third,
                },
                _ => SweepValues::Linear {
                    start,
                    stop,
                    step: third,
                },
            };
            (i, values)
        };
        let loc = st.loc_tok(&first);
        Ok((i, Sweep { var, values, loc }))
    }
}

fn sweep_error(st: &Stmt, t: Option<Token>, what: &str) -> crate::netlist::NetlistError {
    match t {
        Some(t) => st.err_tok(&t, format!("unexpected '{}' in {what}", st.text(&t))),
        None => st.err_end(format!("{what} needs a sweep")),
    }
    .with_hint(format!("{what} {SWEEP_FORM}"))
}

/// The sweeps of `.dc` / `dc`: one, or two (the second is the outer loop).
pub(crate) fn dc_sweeps(st: &Stmt, toks: &[Token], what: &str) -> R<Vec<Sweep>> {
    let grammar = (sweep(st, what), opt(sweep(st, what)));
    let (a, b) = run(grammar, toks, |t| sweep_error(st, t, what))?;
    Ok(std::iter::once(a).chain(b).collect())
}

/// `.dc`.
pub(crate) fn dc(st: &Stmt) -> R<Directive> {
    Ok(Directive::Dc {
        sweeps: dc_sweeps(st, &st.toks[1..], ".dc")?,
        loc: st.loc(),
    })
}

/// `.step` (one sweep per line).
pub(crate) fn step(st: &Stmt) -> R<Directive> {
    let sweep = run(sweep(st, ".step"), &st.toks[1..], |t| {
        sweep_error(st, t, ".step")
    })?;
    Ok(Directive::Step {
        sweep,
        loc: st.loc(),
    })
}

const FOUR_FORM: &str = ".four FREQ [NHARM [NPERIODS]] v(out) ...";

/// `.four freq [nharm [nperiods]] vectors...`.
pub(crate) fn four(st: &Stmt) -> R<Directive> {
    let toks = &st.toks[1..];
    let head = |i| {
        let (i, freq) = arg(st)(i)?;
        let (i, counts) = many0(literal(st)).parse(i)?;
        Ok((i, (freq, counts)))
    };
    let (rest, (freq, counts)) = prefix(head, toks, |_| {
        st.err_end(".four needs a frequency and output vectors")
            .with_hint(FOUR_FORM)
    })?;
    if counts.len() > 2 {
        let n = toks.len() - rest.len() - counts.len() + 2;
        return Err(st
            .err_tok(&toks[n], "too many values in .four")
            .with_hint(FOUR_FORM));
    }
    let vectors = vectors_of(st, rest)?;
    if vectors.is_empty() {
        return Err(st
            .err_end(".four needs output vectors")
            .with_hint(FOUR_FORM));
    }
    let mut counts = counts.into_iter();
    Ok(Directive::Four {
        freq,
        harmonics: counts.next(),
        periods: counts.next(),
        vectors,
        loc: st.loc(),
    })
}
