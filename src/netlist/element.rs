//! Element statements: the first letter of the name selects the kind.

use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use super::toks::{
    PErr, PResult, Toks, any, end, fail, kind, kw_of, lift, literal, node, prefix, run, word,
};
use super::types::*;
use crate::expr::Expr;
use nom::branch::alt;
use nom::combinator::opt;
use nom::multi::{many0, many1};
use nom::{Input, Parser};

const SUPPORTED: &str = "supported elements: R C L K V I E F G H B D J Q M S W X";

/// Parses an element statement (the first token is its name).
pub(crate) fn parse_element(st: &Stmt) -> R<Element> {
    let Some(name_tok) = st.toks.first() else {
        return Err(st.err_at(0, 1, "empty statement"));
    };
    let name = st.lower(name_tok);
    let rest = &st.toks[1..];
    let letter = name.chars().next().unwrap_or(' ');
    if name_tok.kind != Kind::Word || !letter.is_ascii_alphabetic() {
        return Err(st
            .err_tok(name_tok, format!("cannot parse statement {}", st.quoted()))
            .with_hint(format!(
                "a statement starts with an element name or a '.' directive; {SUPPORTED}"
            )));
    }
    let kind = match letter {
        'r' => passive(st, rest, 'r')?,
        'c' => passive(st, rest, 'c')?,
        'l' => passive(st, rest, 'l')?,
        'k' => coupling(st, rest)?,
        'v' | 'i' => {
            let nodes = two_nodes(st, rest)?;
            let source = source_spec(st, &rest[2..], letter)?;
            if letter == 'v' {
                ElementKind::VoltageSource { nodes, source }
            } else {
                ElementKind::CurrentSource { nodes, source }
            }
        }
        'e' | 'g' => {
            let nodes = two_nodes(st, rest)?;
            let control = voltage_control(st, &rest[2..], letter)?;
            if letter == 'e' {
                ElementKind::Vcvs { nodes, control }
            } else {
                ElementKind::Vccs { nodes, control }
            }
        }
        'f' | 'h' => {
            let nodes = two_nodes(st, rest)?;
            let control = current_control(st, &rest[2..])?;
            if letter == 'f' {
                ElementKind::Cccs { nodes, control }
            } else {
                ElementKind::Ccvs { nodes, control }
            }
        }
        'b' => behavioral(st, rest)?,
        'd' | 'j' | 'q' => semiconductor(st, rest, letter)?,
        's' | 'w' => switch(st, rest, letter)?,
        'x' => instance(st, rest)?,
        'm' => mosfet(st, rest)?,
        other => {
            let known = match other {
                't' | 'o' | 'u' => Some("a transmission line"),
                'z' => Some("a MESFET"),
                'a' => Some("an XSPICE code model"),
                'n' | 'p' | 'y' => Some("a device Resona does not implement"),
                _ => None,
            };
            let e = st.err_tok(
                name_tok,
                format!("unknown element letter '{other}' in {}", st.quoted()),
            );
            return Err(match known {
                Some(what) => e.with_hint(format!(
                    "'{other}' is {what} in SPICE, which Resona does not support; {SUPPORTED}"
                )),
                None => e.with_hint(SUPPORTED),
            });
        }
    };
    Ok(Element {
        name,
        kind,
        loc: st.loc_tok(name_tok),
    })
}

fn two_nodes(st: &Stmt, toks: &[Token]) -> R<[String; 2]> {
    let (_, (a, b)) = prefix(
        (node(st, "first node"), node(st, "second node")),
        toks,
        |_| st.err_end("missing node"),
    )?;
    Ok([a, b])
}

/// A word that is not a value: a model name.
fn bare_word<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Token> {
    move |i| match i.first() {
        Some(t) if t.kind == Kind::Word && !st.is_value(&t) => Ok((i.take_from(1), t)),
        _ => word(Toks(&[])),
    }
}

/// PSpice's `model value` order: exactly a bare word and a literal value.
fn pspice_order<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, (Token, Expr)> {
    move |i| {
        if i.0.len() == 2 {
            (bare_word(st), literal(st)).parse(i)
        } else {
            Err(nom::Err::Error(PErr::At(i.first())))
        }
    }
}

/// Any token read as a value (a token that cannot be one is a final error).
fn any_value<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Expr> {
    move |i| {
        let (i, t) = any(i)?;
        lift(i, st.value(&t))
    }
}

/// R, C, L: `n+ n- [value] [model] [k=v ...]`; PSpice's `n+ n- model value` is accepted
/// too. Two bare words are read as value (a parameter name) then model.
fn passive(st: &Stmt, toks: &[Token], letter: char) -> R<ElementKind> {
    let nodes = two_nodes(st, toks)?;
    let tail = &toks[2..];
    let k = st.first_kv(tail);
    let pos = &tail[..k];
    if let Some(extra) = pos.get(2) {
        return Err(st.err_tok(extra, format!("unexpected '{}'", st.text(extra))));
    }
    // value model | model value (PSpice) | value | nothing.
    let positional = alt((
        pspice_order(st).map(|(m, v)| (Some(v), Some(st.lower(&m)))),
        (any_value(st), opt(bare_word(st))).map(|(v, m)| (Some(v), m.map(|m| st.lower(&m)))),
        end.map(|_| (None, None)),
    ));
    let (mut value, model) = run(positional, pos, |t| match t {
        Some(t) => st.err_tok(&t, format!("unexpected '{}'", st.text(&t))),
        None => st.err_end("unexpected end of statement"),
    })?;
    let mut ic = None;
    let mut params = Vec::new();
    let value_keys: &[&str] = match letter {
        'r' => &["r", "resistance"],
        'c' => &["c", "capacitance"],
        _ => &["l", "inductance"],
    };
    for (key, tok, v) in passive_params(st, &tail[k..])? {
        if value_keys.contains(&key.as_str()) {
            if value.is_some() {
                return Err(st.err_tok(&tok, format!("value given twice ('{key}=')")));
            }
            value = Some(v);
        } else if key == "ic" && letter != 'r' {
            ic = Some(v);
        } else {
            params.push((key, v));
        }
    }
    let what = match letter {
        'r' => "resistor",
        'c' => "capacitor",
        _ => "inductor",
    };
    Ok(match letter {
        'r' => {
            if value.is_none() && model.is_none() {
                return Err(st
                    .err_end(format!("{what} needs a value in {}", st.quoted()))
                    .with_hint("write e.g. 'r1 a b 10k' or 'r1 a b r=10k'"));
            }
            ElementKind::Resistor {
                nodes,
                value,
                model,
                params,
            }
        }
        _ => {
            let Some(value) = value else {
                return Err(st.err_end(format!("{what} needs a value in {}", st.quoted())));
            };
            if letter == 'c' {
                ElementKind::Capacitor {
                    nodes,
                    value,
                    model,
                    ic,
                    params,
                }
            } else {
                ElementKind::Inductor {
                    nodes,
                    value,
                    model,
                    ic,
                    params,
                }
            }
        }
    })
}

/// The `k=v` parameters of R, C, L, one value each, with the temperature coefficient pair
/// of ngspice and PSpice spelled out: `TC = a, b`, `TC=a,b` and `TC = a b` give `tc1` and
/// `tc2`, `TC = a` gives `tc1`.
fn passive_params(st: &Stmt, toks: &[Token]) -> R<Vec<(String, Token, Expr)>> {
    // `TC = a b` (blank-separated): the run after `=` is split into its value tokens,
    // which kv_groups would read as one expression.
    let mut rest: Vec<Token> = Vec::with_capacity(toks.len());
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i];
        if st.is_kv_at(toks, i) && st.lower(&t) == "tc" {
            let mut end = i + 2;
            while end < toks.len() && !st.is_kv_at(toks, end) {
                end += 1;
            }
            let run = &toks[i + 2..end];
            if run.len() == 2 && run.iter().all(|v| st.is_value(v)) {
                out.push(("tc1".to_string(), t, st.value(&run[0])?));
                out.push(("tc2".to_string(), t, st.value(&run[1])?));
                i = end;
                continue;
            }
        }
        rest.push(t);
        i += 1;
    }
    for kv in st.kv_groups(&rest)? {
        let n = kv.values.len();
        let mut values = kv.values.into_iter();
        match (kv.key.as_str(), n) {
            ("tc", 1 | 2) => {
                let names = ["tc1", "tc2"];
                for (name, v) in names.iter().zip(values) {
                    out.push((name.to_string(), kv.tok, v));
                }
            }
            ("tc", _) => {
                return Err(st.err_tok(
                    &kv.tok,
                    format!("'tc' takes one or two values (TC1, TC2), got {n}"),
                ));
            }
            (_, 1) => out.push((kv.key, kv.tok, values.next().unwrap_or(Expr::Number(0.0)))),
            _ => {
                return Err(st.err_tok(&kv.tok, format!("'{}' takes one value, got {n}", kv.key)));
            }
        }
    }
    Ok(out)
}

const SOURCE_WORDS: &[&str] = &[
    "dc", "ac", "sin", "sine", "pulse", "pwl", "exp", "sffm", "am", "distof1", "distof2",
    "trnoise", "trrandom",
];

fn is_source_word(st: &Stmt, t: &Token) -> bool {
    t.kind == Kind::Word
        && SOURCE_WORDS
            .iter()
            .any(|w| st.text(t).eq_ignore_ascii_case(w))
}

/// A token that can be a source's value here: a value that is not a source keyword nor
/// the key of a `k=v`.
fn source_value<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Token> {
    move |i| match i.first() {
        Some(t)
            if match t.kind {
                Kind::Word => !is_source_word(st, &t) && !st.is_kv_at(i.0, 0),
                Kind::Brace | Kind::Quote => true,
                _ => false,
            } =>
        {
            Ok((i.take_from(1), t))
        }
        _ => word(Toks(&[])),
    }
}

/// One part of a source specification.
enum SourcePart {
    /// `DC v`: the keyword and the value.
    Dc(Token, Expr),
    /// `AC [mag [phase]]`.
    Ac(Expr, Option<Expr>),
    /// A waveform keyword and its values.
    Wave(Token, String, Vec<Expr>),
    /// A bare value.
    Bare(Token),
    /// `k=v ...` to the end.
    Params(Vec<(String, Token, Expr)>),
}

/// `( values )` after a waveform keyword: up to the matching `)`.
fn paren_values<'a>(
    st: &'a Stmt<'_>,
    word: &'a str,
) -> impl Fn(Toks<'a>) -> PResult<'a, Vec<Expr>> {
    move |i| {
        let (_, open) = kind(Kind::LParen)(i)?;
        let Some(close) = matching_paren(i.0, 0) else {
            return fail(st.err_tok(&open, format!("missing ')' after {}(", word.to_uppercase())));
        };
        let vals = lift(i, st.flat_values(&i.0[1..close]))?.1;
        Ok((i.take_from(close + 1), vals))
    }
}

/// One [`SourcePart`].
fn source_part<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, SourcePart> {
    move |i| {
        if st.is_kv_at(i.0, 0) {
            let kvs = lift(i, st.kv_single(i.0))?.1;
            return Ok((i.take_from(i.0.len()), SourcePart::Params(kvs)));
        }
        if let Ok((j, (t, w))) = kw_of(
            st,
            &[
                "dc", "ac", "sin", "sine", "pulse", "pwl", "exp", "sffm", "am", "distof1",
                "distof2", "trnoise", "trrandom",
            ],
        )(i)
        {
            return match w {
                "dc" => match source_value(st)(j) {
                    Ok((j, v)) => {
                        let (j, v) = lift(j, st.value(&v))?;
                        Ok((j, SourcePart::Dc(t, v)))
                    }
                    Err(_) => fail(st.err_tok(&t, "'DC' needs a value")),
                },
                "ac" => {
                    let one = |j| {
                        let (j, v) = source_value(st)(j)?;
                        lift(j, st.value(&v))
                    };
                    let (j, mag) = opt(one).parse(j)?;
                    let (j, phase) = match mag {
                        Some(_) => opt(one).parse(j)?,
                        None => (j, None),
                    };
                    Ok((j, SourcePart::Ac(mag.unwrap_or(Expr::Number(1.0)), phase)))
                }
                "sin" | "sine" | "pulse" | "pwl" | "exp" | "sffm" | "am" | "trnoise"
                | "trrandom" => {
                    let (j, args) = if w == "pwl" {
                        // One parenthesised list, or `(t1,v1) (t2,v2) ...`.
                        match many1(paren_values(st, w)).parse(j) {
                            Ok((j, groups)) => (j, groups.concat()),
                            Err(nom::Err::Error(_)) => bare_values(st)(j)?,
                            Err(e) => return Err(e),
                        }
                    } else {
                        match paren_values(st, w)(j) {
                            Ok(r) => r,
                            Err(nom::Err::Error(_)) => bare_values(st)(j)?,
                            Err(e) => return Err(e),
                        }
                    };
                    Ok((j, SourcePart::Wave(t, w.to_string(), args)))
                }
                _ => fail(st.err_tok(&t, format!("source function '{w}' is not supported"))),
            };
        }
        let (j, t) = source_value(st)(i)?;
        Ok((j, SourcePart::Bare(t)))
    }
}

/// Values without parentheses (commas allowed) up to the next non-value.
fn bare_values<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, Vec<Expr>> {
    move |i| {
        let item = alt((kind(Kind::Comma).map(|_| None), |j| {
            let (j, v) = source_value(st)(j)?;
            lift(j, st.value(&v).map(Some))
        }));
        let (i, v) = many0(item).parse(i)?;
        Ok((i, v.into_iter().flatten().collect()))
    }
}

/// V and I: `[[DC] v] [AC mag [phase]] [SIN(...) | PULSE(...) | PWL(...) [r=..] [td=..] |
/// EXP(...)]`, waveform parentheses optional, commas allowed.
fn source_spec(st: &Stmt, toks: &[Token], letter: char) -> R<SourceSpec> {
    let mut spec = SourceSpec::default();
    let mut rest = toks;
    while let Some(t) = rest.first().copied() {
        let (after, part) = prefix(source_part(st), rest, |_| {
            st.err_tok(
                &t,
                format!("unexpected '{}' in source {}", st.text(&t), st.quoted()),
            )
        })?;
        rest = after;
        match part {
            SourcePart::Params(kvs) => {
                for (key, tok, v) in kvs {
                    match (&mut spec.transient, key.as_str()) {
                        (Some(TransientSource::Pwl { options, .. }), "r" | "td") => {
                            options.push((key, v))
                        }
                        (_, "dc") if spec.dc.is_none() => spec.dc = Some(v),
                        (_, "rser") if letter == 'v' && spec.rser.is_none() => spec.rser = Some(v),
                        _ => {
                            return Err(st
                                .err_tok(&tok, format!("unexpected parameter '{key}=' on a source"))
                                .with_hint(
                                    "a source takes DC, AC and one waveform; PWL takes r= and td=; a V source takes LTspice's Rser= once",
                                ));
                        }
                    }
                }
            }
            SourcePart::Dc(t, v) => {
                if spec.dc.is_some() {
                    return Err(st.err_tok(&t, "DC value given twice"));
                }
                spec.dc = Some(v);
            }
            SourcePart::Ac(mag, phase) => spec.ac = Some((mag, phase)),
            SourcePart::Wave(t, word, args) => {
                if spec.transient.is_some() {
                    return Err(st.err_tok(&t, "a source has at most one transient waveform"));
                }
                spec.transient = Some(waveform(st, &t, &word, args)?);
            }
            SourcePart::Bare(v) => {
                if spec.dc.is_some() || spec.ac.is_some() || spec.transient.is_some() {
                    return Err(st.err_tok(
                        &v,
                        format!("unexpected '{}' in source {}", st.text(&v), st.quoted()),
                    ));
                }
                spec.dc = Some(st.value(&v)?);
            }
        }
    }
    Ok(spec)
}

fn waveform(st: &Stmt, t: &Token, word: &str, args: Vec<Expr>) -> R<TransientSource> {
    let n = args.len();
    let check = |lo: usize, hi: usize, form: &str| {
        if n < lo || n > hi {
            Err(st.err_tok(
                t,
                format!(
                    "{} takes {lo} to {hi} values ({form}), got {n}",
                    word.to_uppercase()
                ),
            ))
        } else {
            Ok(())
        }
    };
    Ok(match word {
        "sin" | "sine" => {
            check(2, 6, "VO VA FREQ TD THETA PHASE")?;
            TransientSource::Sin(args)
        }
        "am" => {
            check(4, 7, "VA VO MF FC TD PHASEC PHASES")?;
            TransientSource::Am(args)
        }
        "sffm" => {
            check(2, 7, "VO VA FC MDI FS PHASEC PHASES")?;
            TransientSource::Sffm(args)
        }
        "trnoise" => {
            check(2, 7, "NA NT NALPHA NAMP RTSAM RTSCAPT RTSEMT")?;
            TransientSource::Trnoise(args)
        }
        "trrandom" => {
            check(2, 5, "TYPE TS TD PARAM1 PARAM2")?;
            TransientSource::Trrandom(args)
        }
        "pulse" => {
            check(2, 8, "V1 V2 TD TR TF PW PER NP")?;
            TransientSource::Pulse(args)
        }
        "exp" => {
            check(2, 6, "V1 V2 TD1 TAU1 TD2 TAU2")?;
            TransientSource::Exp(args)
        }
        _ => {
            if n < 2 || !n.is_multiple_of(2) {
                return Err(st.err_tok(t, format!("PWL needs time/value pairs, got {n} value(s)")));
            }
            let mut it = args.into_iter();
            let mut points = Vec::with_capacity(n / 2);
            while let (Some(a), Some(b)) = (it.next(), it.next()) {
                points.push((a, b));
            }
            TransientSource::Pwl {
                points,
                options: Vec::new(),
            }
        }
    })
}

/// Index of the `)` matching the `(` at `open`.
fn matching_paren(toks: &[Token], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (j, t) in toks.iter().enumerate().skip(open) {
        match t.kind {
            Kind::LParen => depth += 1,
            Kind::RParen => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return Some(j);
                }
            }
            _ => {}
        }
    }
    None
}

/// Parses `POLY(k)` at `toks[0..]`; returns k and the index after `)`.
fn poly_degree(st: &Stmt, toks: &[Token]) -> R<(usize, usize)> {
    let (Some(open), Some(k), Some(close)) = (toks.get(1), toks.get(2), toks.get(3)) else {
        return Err(st.err_tok(&toks[0], "POLY needs a dimension: POLY(k)"));
    };
    if open.kind != Kind::LParen || close.kind != Kind::RParen || k.kind != Kind::Word {
        return Err(st.err_tok(&toks[0], "POLY needs a dimension: POLY(k)"));
    }
    let n = st
        .text(k)
        .parse::<usize>()
        .ok()
        .filter(|n| (1..=20).contains(n))
        .ok_or_else(|| st.err_tok(k, format!("bad POLY dimension '{}'", st.text(k))))?;
    Ok((n, 4))
}

fn is_word(toks: &[Token], i: usize) -> bool {
    toks.get(i).is_some_and(|t| t.kind == Kind::Word)
}

/// E and G control laws after the two output nodes.
fn voltage_control(st: &Stmt, toks: &[Token], letter: char) -> R<VoltageControl> {
    let Some(first) = toks.first() else {
        return Err(st.err_end(format!(
            "missing controlling nodes and gain in {}",
            st.quoted()
        )));
    };
    let w = if first.kind == Kind::Word {
        st.lower(first)
    } else {
        String::new()
    };
    let next_kind = toks.get(1).map(|t| t.kind);
    let abm_word = w == "value" || (letter == 'e' && w == "vol") || (letter == 'g' && w == "cur");
    if w == "poly" && next_kind == Some(Kind::LParen) {
        let (k, mut i) = poly_degree(st, toks)?;
        let mut control = Vec::with_capacity(k);
        for _ in 0..k {
            let t = toks.get(i);
            if t.is_some_and(|t| t.kind == Kind::LParen) {
                let a = st.node(toks.get(i + 1), "controlling node")?;
                let mut j = i + 2;
                if toks.get(j).is_some_and(|t| t.kind == Kind::Comma) {
                    j += 1;
                }
                let b = st.node(toks.get(j), "controlling node")?;
                match toks.get(j + 1) {
                    Some(t) if t.kind == Kind::RParen => {}
                    Some(t) => return Err(st.err_tok(t, "expected ')' after a control node pair")),
                    None => return Err(st.err_end("expected ')' after a control node pair")),
                }
                control.push([a, b]);
                i = j + 2;
            } else {
                let a = st.node(t, "controlling node")?;
                let b = st.node(toks.get(i + 1), "controlling node")?;
                control.push([a, b]);
                i += 2;
            }
        }
        let coeffs = st.flat_values(&toks[i.min(toks.len())..])?;
        if coeffs.is_empty() {
            return Err(st.err_end(format!("POLY({k}) needs coefficients")));
        }
        return Ok(VoltageControl::Poly { control, coeffs });
    }
    if abm_word
        && matches!(
            next_kind,
            Some(Kind::Eq) | Some(Kind::Brace) | Some(Kind::Quote)
        )
    {
        let mut i = 1;
        if toks[i].kind == Kind::Eq {
            i += 1;
        }
        return Ok(VoltageControl::Value(rest_expr(st, toks, i, "VALUE")?));
    }
    if w == "table" && toks.len() > 1 {
        let input_tok = &toks[1];
        let input = st.value(input_tok)?;
        let mut i = 2;
        if toks.get(i).is_some_and(|t| t.kind == Kind::Eq) {
            i += 1;
        }
        let vals = st.flat_values(&toks[i.min(toks.len())..])?;
        if vals.len() < 2 || vals.len() % 2 != 0 {
            return Err(st.err_tok(
                first,
                format!("TABLE needs (x,y) pairs, got {} value(s)", vals.len()),
            ));
        }
        let mut it = vals.into_iter();
        let mut points = Vec::new();
        while let (Some(a), Some(b)) = (it.next(), it.next()) {
            points.push((a, b));
        }
        return Ok(VoltageControl::Table { input, points });
    }
    if matches!(w.as_str(), "and" | "nand" | "or" | "nor" | "xor" | "xnor")
        && next_kind == Some(Kind::LParen)
    {
        return gate(st, toks, &w);
    }
    if matches!(w.as_str(), "laplace" | "freq" | "chebyshev") {
        return Err(st.err_tok(
            first,
            format!("{} sources are not supported", w.to_uppercase()),
        ));
    }
    // `(nc+, nc-) gain` (PSpice) is accepted like `nc+ nc- gain`.
    let unwrapped: Vec<Token> = match toks {
        [o, a, c, b, cl, g]
            if o.kind == Kind::LParen && c.kind == Kind::Comma && cl.kind == Kind::RParen =>
        {
            vec![*a, *b, *g]
        }
        [o, a, b, cl, g] if o.kind == Kind::LParen && cl.kind == Kind::RParen => vec![*a, *b, *g],
        _ => toks.to_vec(),
    };
    let toks = &unwrapped[..];
    match toks {
        [a, b, g] if is_word(toks, 0) && is_word(toks, 1) => Ok(VoltageControl::Linear {
            control: [st.lower(a), st.lower(b)],
            gain: st.value(g)?,
        }),
        [_, _, _, extra, ..] => Err(st.err_tok(extra, format!("unexpected '{}'", st.text(extra)))),
        _ => Err(st
            .err_end(format!("expected 'nc+ nc- gain' in {}", st.quoted()))
            .with_hint("linear form: E/G name n+ n- nc+ nc- gain; or POLY(k), VALUE={..}, TABLE")),
    }
}

/// PSpice's analog gate forms `AND(n) in1+ in1- … inn+ inn- (x1,y1) (x2,y2) …` (also
/// `NAND`, `OR`, `NOR`): the table of the smallest control voltage (AND, NAND) or the
/// largest (OR, NOR), as ngspice 39 reads them (NAND and NOR invert only through the
/// table written). `XOR`/`XNOR` are refused.
fn gate(st: &Stmt, toks: &[Token], w: &str) -> R<VoltageControl> {
    let form = w.to_uppercase();
    let hint = format!(
        "write '{form}(n) in1+ in1- ... inn+ inn- (x1,y1) (x2,y2) ...': the table of the {} control voltage",
        if matches!(w, "and" | "nand") {
            "smallest"
        } else {
            "largest"
        }
    );
    if matches!(w, "xor" | "xnor") {
        return Err(st
            .err_tok(
                &toks[0],
                format!("the PSpice gate form {form}(n) is not supported"),
            )
            .with_hint("AND(n), NAND(n), OR(n) and NOR(n) are; write XOR as a B source or a VALUE expression"));
    }
    let (n, i) = match (toks.get(2), toks.get(3)) {
        (Some(k), Some(close)) if k.kind == Kind::Word && close.kind == Kind::RParen => {
            let n = st
                .text(k)
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=32).contains(n))
                .ok_or_else(|| {
                    st.err_tok(k, format!("bad {form} input count '{}'", st.text(k)))
                        .with_hint(hint.clone())
                })?;
            (n, 4)
        }
        _ => {
            return Err(st
                .err_tok(&toks[0], format!("{form} needs an input count: {form}(n)"))
                .with_hint(hint));
        }
    };
    let mut inputs: Vec<Expr> = Vec::with_capacity(n);
    for k in 0..n {
        let a = st.node(toks.get(i + 2 * k), "gate input node")?;
        let b = st.node(toks.get(i + 2 * k + 1), "gate input node")?;
        let ground = b == "0" || b == "gnd";
        inputs.push(Expr::Voltage(a, (!ground).then_some(b)));
    }
    let rest = &toks[(i + 2 * n).min(toks.len())..];
    let vals = st.flat_values(rest)?;
    if vals.len() < 4 || vals.len() % 2 != 0 {
        return Err(st
            .err_tok(
                &toks[0],
                format!(
                    "{form}({n}) needs a table of two or more (x,y) points after its {} input nodes, got {} value(s)",
                    2 * n,
                    vals.len()
                ),
            )
            .with_hint(hint));
    }
    let pick = if matches!(w, "and" | "nand") {
        "min"
    } else {
        "max"
    };
    let input = inputs
        .into_iter()
        .reduce(|acc, v| Expr::Call(pick.to_string(), vec![acc, v]))
        .expect("n >= 1 inputs");
    let mut it = vals.into_iter();
    let mut points = Vec::new();
    while let (Some(a), Some(b)) = (it.next(), it.next()) {
        points.push((a, b));
    }
    Ok(VoltageControl::Table { input, points })
}

/// The expression from `toks[i]` on: one braced/quoted token, or the raw rest of the line.
fn rest_expr(st: &Stmt, toks: &[Token], i: usize, what: &str) -> R<Expr> {
    let Some(t) = toks.get(i) else {
        return Err(st.err_end(format!("{what} needs an expression")));
    };
    if toks.len() == i + 1 {
        return st.value(t);
    }
    st.expr_range(t.start, st.line.text.len())
}

/// F and H control laws after the two output nodes.
fn current_control(st: &Stmt, toks: &[Token]) -> R<CurrentControl> {
    let first_word = toks
        .first()
        .filter(|t| t.kind == Kind::Word)
        .map(|t| st.lower(t));
    if first_word.as_deref() == Some("poly") && toks.get(1).is_some_and(|t| t.kind == Kind::LParen)
    {
        let (k, mut i) = poly_degree(st, toks)?;
        let mut sources = Vec::with_capacity(k);
        while sources.len() < k {
            match toks.get(i) {
                Some(t) if matches!(t.kind, Kind::Comma | Kind::LParen | Kind::RParen) => {}
                t => sources.push(st.node(t, "controlling source name")?),
            }
            i += 1;
        }
        let coeffs = st.flat_values(&toks[i.min(toks.len())..])?;
        if coeffs.is_empty() {
            return Err(st.err_end(format!("POLY({k}) needs coefficients")));
        }
        return Ok(CurrentControl::Poly { sources, coeffs });
    }
    match toks {
        [s, g] if s.kind == Kind::Word => Ok(CurrentControl::Linear {
            source: st.lower(s),
            gain: st.value(g)?,
        }),
        [_, _, extra, ..] => Err(st.err_tok(extra, format!("unexpected '{}'", st.text(extra)))),
        _ => Err(st
            .err_end(format!("expected 'vsrc gain' in {}", st.quoted()))
            .with_hint("F/H name n+ n- vsrc gain, or POLY(k) v1 .. vk coefficients")),
    }
}

/// `B n+ n- V={expr}` / `I={expr}` (or the unbraced expression to the end of the line).
fn behavioral(st: &Stmt, toks: &[Token]) -> R<ElementKind> {
    let nodes = two_nodes(st, toks)?;
    let tail = &toks[2..];
    let Some(kw) = tail.first() else {
        return Err(st.err_end("B source needs V={expr} or I={expr}"));
    };
    let output = match st.lower(kw).as_str() {
        "v" if kw.kind == Kind::Word => BehavioralOutput::Voltage,
        "i" if kw.kind == Kind::Word => BehavioralOutput::Current,
        _ => {
            return Err(st.err_tok(kw, "B source needs V={expr} or I={expr}"));
        }
    };
    if tail.get(1).map(|t| t.kind) != Some(Kind::Eq) {
        return Err(st.err_tok(kw, "expected '=' after V or I"));
    }
    let Some(e) = tail.get(2) else {
        return Err(st.err_end("B source needs an expression"));
    };
    let braced = matches!(e.kind, Kind::Brace | Kind::Quote);
    if braced && st.first_kv(&tail[3..]) == 0 {
        let expr = st.value(e)?;
        let params = st
            .kv_single(&tail[3..])?
            .into_iter()
            .map(|(k, _, v)| (k, v))
            .collect();
        return Ok(ElementKind::Behavioral {
            nodes,
            output,
            expr,
            params,
        });
    }
    let expr = rest_expr(st, tail, 2, "B source")?;
    Ok(ElementKind::Behavioral {
        nodes,
        output,
        expr,
        params: Vec::new(),
    })
}

/// D, J, Q. For Q the substrate rule is: after the three terminal nodes, if the second
/// positional token is a bare word that is neither a number nor `off`, the first is the
/// substrate node and the second the model; otherwise the first is the model. (So an area
/// given as a bare parameter name must be braced: `q1 c b e qmod {a}`.)
fn semiconductor(st: &Stmt, toks: &[Token], letter: char) -> R<ElementKind> {
    let n_nodes = if letter == 'd' { 2 } else { 3 };
    let mut nodes = Vec::with_capacity(3);
    for i in 0..n_nodes {
        nodes.push(st.node(toks.get(i), "node")?);
    }
    let tail = &toks[n_nodes.min(toks.len())..];
    let k = st.first_kv(tail);
    let pos = &tail[..k];
    let is_flag = |t: &Token| t.kind == Kind::Word && st.lower(t) == "off";
    let bare = |t: &Token| t.kind == Kind::Word && !st.is_value(t) && !is_flag(t);
    let (substrate, model_idx) =
        if letter == 'q' && pos.len() >= 2 && bare(&pos[0]) && bare(&pos[1]) {
            (Some(st.lower(&pos[0])), 1)
        } else {
            (None, 0)
        };
    let Some(model_tok) = pos.get(model_idx) else {
        return Err(st.err_end(format!("missing model name in {}", st.quoted())));
    };
    if !bare(model_tok) {
        return Err(st.err_tok(
            model_tok,
            format!("expected a model name, found '{}'", st.text(model_tok)),
        ));
    }
    let model = st.lower(model_tok);
    let mut area = None;
    let mut off = false;
    for t in &pos[model_idx + 1..] {
        if is_flag(t) {
            off = true;
        } else if area.is_none() && t.kind != Kind::Eq {
            area = Some(st.value(t)?);
        } else {
            return Err(st.err_tok(t, format!("unexpected '{}'", st.text(t))));
        }
    }
    let mut ic = Vec::new();
    let mut params = Vec::new();
    for kv in st.kv_groups(&tail[k..])? {
        match kv.key.as_str() {
            "ic" => ic = kv.values,
            "area" if kv.values.len() == 1 => area = kv.values.into_iter().next(),
            _ if kv.values.len() == 1 => params.push((
                kv.key,
                kv.values.into_iter().next().unwrap_or(Expr::Number(0.0)),
            )),
            _ => return Err(st.err_tok(&kv.tok, format!("'{}' takes one value", kv.key))),
        }
    }
    let mut it = nodes.into_iter();
    let mut next = || it.next().unwrap_or_default();
    Ok(match letter {
        'd' => {
            if ic.len() > 1 {
                return Err(st.err_end("a diode takes one initial condition"));
            }
            ElementKind::Diode {
                nodes: [next(), next()],
                model,
                area,
                off,
                ic: ic.into_iter().next(),
                params,
            }
        }
        'j' => ElementKind::Jfet {
            nodes: [next(), next(), next()],
            model,
            area,
            off,
            ic,
            params,
        },
        _ => ElementKind::Bjt {
            nodes: [next(), next(), next()],
            substrate,
            model,
            area,
            off,
            ic,
            params,
        },
    })
}

/// M: `nd ng ns nb model [off] [l=.. w=.. ad=.. as=.. pd=.. ps=.. nrd=.. nrs=.. m=..]
/// [ic=vds,vgs,vbs]`.
fn mosfet(st: &Stmt, toks: &[Token]) -> R<ElementKind> {
    let mut nodes = Vec::with_capacity(4);
    for what in ["drain node", "gate node", "source node", "bulk node"] {
        nodes.push(st.node(toks.get(nodes.len()), what)?);
    }
    let tail = &toks[4.min(toks.len())..];
    let k = st.first_kv(tail);
    let pos = &tail[..k];
    let is_flag = |t: &Token| t.kind == Kind::Word && st.lower(t) == "off";
    let Some(model_tok) = pos.first() else {
        return Err(st
            .err_end(format!("missing model name in {}", st.quoted()))
            .with_hint("write 'M1 nd ng ns nb MODEL [L= W= ...]' (four nodes, then the model)"));
    };
    if model_tok.kind != Kind::Word || st.is_value(model_tok) || is_flag(model_tok) {
        return Err(st.err_tok(
            model_tok,
            format!("expected a model name, found '{}'", st.text(model_tok)),
        ));
    }
    let model = st.lower(model_tok);
    let mut off = false;
    for t in &pos[1..] {
        if is_flag(t) {
            off = true;
        } else {
            return Err(st
                .err_tok(t, format!("unexpected '{}'", st.text(t)))
                .with_hint("MOSFET geometry is given by name: L= W= AD= AS= PD= PS= NRD= NRS="));
        }
    }
    // SPICE writes OFF after the geometry (`L=1u W=2u OFF IC=...`): take it out of the
    // k=v list wherever it stands.
    let rest = &tail[k..];
    let mut kv_toks = Vec::with_capacity(rest.len());
    for (i, t) in rest.iter().enumerate() {
        let after_eq = i > 0 && rest[i - 1].kind == Kind::Eq;
        let before_eq = rest.get(i + 1).is_some_and(|n| n.kind == Kind::Eq);
        if is_flag(t) && !after_eq && !before_eq {
            off = true;
        } else {
            kv_toks.push(*t);
        }
    }
    let mut ic = Vec::new();
    let mut params = Vec::new();
    for kv in st.kv_groups(&kv_toks)? {
        match kv.key.as_str() {
            "ic" => ic = kv.values,
            _ if kv.values.len() == 1 => params.push((
                kv.key,
                kv.values.into_iter().next().unwrap_or(Expr::Number(0.0)),
            )),
            _ => return Err(st.err_tok(&kv.tok, format!("'{}' takes one value", kv.key))),
        }
    }
    if ic.len() > 3 {
        return Err(st.err_end("a MOSFET takes at most three initial conditions (vds, vgs, vbs)"));
    }
    let mut it = nodes.into_iter();
    let mut next = || it.next().unwrap_or_default();
    Ok(ElementKind::Mosfet {
        nodes: [next(), next(), next(), next()],
        model,
        off,
        ic,
        params,
    })
}

/// S: `n+ n- nc+ nc- model [on|off]`; W: `n+ n- vctrl model [on|off]`.
fn switch(st: &Stmt, toks: &[Token], letter: char) -> R<ElementKind> {
    let nodes = two_nodes(st, toks)?;
    let rest = &toks[2..];
    let (control, used) = if letter == 's' {
        let p = st.node(rest.first(), "positive controlling node")?;
        let n = st.node(rest.get(1), "negative controlling node")?;
        (SwitchInput::Voltage([p, n]), 2)
    } else {
        let v = st.node(rest.first(), "controlling voltage source")?;
        (SwitchInput::Current(v), 1)
    };
    let Some(model_tok) = rest.get(used) else {
        return Err(st
            .err_end(format!("missing model name in {}", st.quoted()))
            .with_hint(if letter == 's' {
                "write 'S1 n+ n- nc+ nc- MODEL [ON|OFF]' with '.model MODEL SW(VT= VH= RON= ROFF=)'"
            } else {
                "write 'W1 n+ n- VCTRL MODEL [ON|OFF]' with '.model MODEL CSW(IT= IH= RON= ROFF=)'"
            }));
    };
    if model_tok.kind != Kind::Word || st.is_value(model_tok) {
        return Err(st.err_tok(
            model_tok,
            format!("expected a model name, found '{}'", st.text(model_tok)),
        ));
    }
    let model = st.lower(model_tok);
    let mut on = false;
    for t in &rest[used + 1..] {
        match (t.kind == Kind::Word).then(|| st.lower(t)).as_deref() {
            Some("on") => on = true,
            Some("off") => on = false,
            _ => {
                return Err(st
                    .err_tok(t, format!("unexpected '{}'", st.text(t)))
                    .with_hint("a switch takes only ON or OFF after its model name"));
            }
        }
    }
    Ok(ElementKind::Switch {
        nodes,
        control,
        model,
        on,
    })
}

/// `K name L1 L2 [L3 ...] coefficient`: the inductors named, every pair coupled with the one
/// coefficient (two inductors as SPICE, more as LTspice). PSpice's magnetic-core form (a
/// model name after the coefficient) is refused.
fn coupling(st: &Stmt, toks: &[Token]) -> R<ElementKind> {
    let hint = "write 'K1 L1 L2 k' (or 'K1 L1 L2 L3 k': every pair coupled by k), |k| <= 1";
    for t in toks {
        if !matches!(t.kind, Kind::Word | Kind::Brace | Kind::Quote) {
            return Err(st
                .err_tok(t, format!("unexpected '{}' in a K element", st.text(t)))
                .with_hint(hint));
        }
    }
    // The coefficient is the first token that can only be a value, or else the last one.
    let at = toks
        .iter()
        .position(|t| st.is_value(t))
        .unwrap_or(toks.len().saturating_sub(1));
    if let Some(extra) = toks.get(at + 1) {
        return Err(st
            .err_tok(
                extra,
                format!(
                    "'{}' after the coupling coefficient: magnetic core models (PSpice's 'K … k MODEL') are not supported",
                    st.text(extra)
                ),
            )
            .with_hint(hint));
    }
    if at < 2 {
        return Err(st
            .err_end(format!(
                "a K element needs two or more inductors and a coupling coefficient: {}",
                st.quoted()
            ))
            .with_hint(hint));
    }
    let mut inductors: Vec<String> = Vec::with_capacity(at);
    for t in &toks[..at] {
        let name = st.lower(t);
        if !name.starts_with('l') {
            return Err(st
                .err_tok(t, format!("'{}' is not an inductor name (L…)", st.text(t)))
                .with_hint(hint));
        }
        if inductors.contains(&name) {
            return Err(st
                .err_tok(t, format!("inductor '{}' is named twice", st.text(t)))
                .with_hint(hint));
        }
        inductors.push(name);
    }
    Ok(ElementKind::Coupling {
        inductors,
        coefficient: st.value(&toks[at])?,
    })
}

/// `X n1 ... nk subckt [params:] [k=v ...]`: the subcircuit is the last word before the
/// first `k=v` or `params:`.
fn instance(st: &Stmt, toks: &[Token]) -> R<ElementKind> {
    let kv = st.first_kv(toks);
    let params_at = toks
        .iter()
        .position(|t| t.kind == Kind::Word && st.lower(t).starts_with("params:"))
        .unwrap_or(toks.len());
    let cut = kv.min(params_at);
    let pos = &toks[..cut];
    let Some((sub, node_toks)) = pos.split_last() else {
        return Err(st.err_end(format!("missing subcircuit name in {}", st.quoted())));
    };
    let mut nodes = Vec::with_capacity(node_toks.len());
    for t in node_toks {
        nodes.push(st.node(Some(t), "node")?);
    }
    let subckt = st.node(Some(sub), "subcircuit name")?;
    let mut rest = &toks[cut..];
    if let Some(t) = rest.first()
        && t.kind == Kind::Word
        && st.lower(t) == "params:"
    {
        rest = &rest[1..];
    }
    let params = st
        .kv_single(rest)?
        .into_iter()
        .map(|(k, _, v)| (k, v))
        .collect();
    Ok(ElementKind::Instance {
        nodes,
        subckt,
        params,
    })
}
