//! Dot-statements that produce definitions or directives (not the ones that steer reading,
//! such as `.include`, `.lib`, `.subckt`/`.ends`, `.control`, `.end`).

use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use super::toks::{PErr, PResult, Toks, any, fail, kind, kw, kw_of, lift, run, word};
use super::types::*;
use crate::expr::{Expr, parse_number};
use nom::branch::alt;
use nom::combinator::not;
use nom::multi::{many0, many0_count};
use nom::sequence::terminated;
use nom::{Input, Parser};

/// `.param k=v [k2=v2 ...]`.
pub(crate) fn param(st: &Stmt) -> R<Vec<ParamDef>> {
    let toks = &st.toks[1..];
    if toks.is_empty() {
        return Err(st.err_end(".param needs name=value"));
    }
    Ok(st
        .kv_single(toks)?
        .into_iter()
        .map(|(name, tok, value)| ParamDef {
            name,
            value,
            loc: st.loc_tok(&tok),
        })
        .collect())
}

/// `.model NAME TYPE [(] k=v ... [)]`.
pub(crate) fn model(st: &Stmt) -> R<ModelDef> {
    let name = st.node(st.toks.get(1), "model name")?;
    let kind = st.node(st.toks.get(2), "model type")?;
    let mut rest = &st.toks[3.min(st.toks.len())..];
    if rest.first().is_some_and(|t| t.kind == Kind::LParen) {
        rest = &rest[1..];
        if rest.last().is_some_and(|t| t.kind == Kind::RParen) {
            rest = &rest[..rest.len() - 1];
        }
    }
    let params = st
        .kv_single(rest)?
        .into_iter()
        .map(|(k, _, v)| (k, v))
        .collect();
    Ok(ModelDef {
        name,
        kind,
        params,
        loc: st.loc(),
    })
}

/// `.func name(a, b) {body}` (also `= {body}` or an unbraced body).
pub(crate) fn func(st: &Stmt) -> R<FuncDef> {
    let name = st.node(st.toks.get(1), "function name")?;
    let toks = &st.toks;
    if toks.get(2).map(|t| t.kind) != Some(Kind::LParen) {
        return Err(st.err_end(format!(".func {name} needs an argument list: {name}(a, b)")));
    }
    let mut args = Vec::new();
    let mut i = 3;
    loop {
        match toks.get(i) {
            Some(t) if t.kind == Kind::RParen => break,
            Some(t) if t.kind == Kind::Comma => {}
            Some(t) if t.kind == Kind::Word => args.push(st.lower(t)),
            Some(t) => return Err(st.err_tok(t, "expected an argument name")),
            None => return Err(st.err_end("missing ')' in .func")),
        }
        i += 1;
    }
    i += 1;
    if toks.get(i).map(|t| t.kind) == Some(Kind::Eq) {
        i += 1;
    }
    let Some(first) = toks.get(i) else {
        return Err(st.err_end(format!(".func {name} needs a body")));
    };
    let body = if toks.len() == i + 1 {
        st.value(first)?
    } else {
        st.expr_range(first.start, st.line.text.len())?
    };
    Ok(FuncDef {
        name,
        args,
        body,
        loc: st.loc(),
    })
}

/// `.subckt NAME pins... [params:] [k=v ...]`: name, pins, defaults.
pub(crate) fn subckt_header(st: &Stmt) -> R<(String, Vec<String>, Vec<ParamDef>)> {
    let name = st.node(st.toks.get(1), "subcircuit name")?;
    let toks = &st.toks[2.min(st.toks.len())..];
    let kv = st.first_kv(toks);
    let params_at = toks
        .iter()
        .position(|t| t.kind == Kind::Word && st.lower(t).starts_with("params:"))
        .unwrap_or(toks.len());
    let cut = kv.min(params_at);
    let mut pins = Vec::new();
    for t in &toks[..cut] {
        pins.push(st.node(Some(t), "pin name")?);
    }
    let mut rest = &toks[cut..];
    if rest
        .first()
        .is_some_and(|t| t.kind == Kind::Word && st.lower(t) == "params:")
    {
        rest = &rest[1..];
    }
    let params = st
        .kv_single(rest)?
        .into_iter()
        .map(|(name, tok, value)| ParamDef {
            name,
            value,
            loc: st.loc_tok(&tok),
        })
        .collect();
    Ok((name, pins, params))
}

/// The arguments of `.tran` / the `tran` control command: tstep, tstop, tstart, tmax, uic.
pub(crate) type TranArgs = (Expr, Expr, Option<Expr>, Option<Expr>, bool);

/// `tstep tstop [tstart [tmax]] [uic]` (`uic` anywhere, commas ignored); `what` names the
/// statement in messages (`.tran`).
pub(crate) fn tran_args(st: &Stmt, toks: &[Token], what: &str) -> R<TranArgs> {
    enum Item {
        Uic,
        Comma,
        Value(Token, Expr),
    }
    let item = alt((
        kw(st, "uic").map(|_| Item::Uic),
        kind(Kind::Comma).map(|_| Item::Comma),
        |i| {
            let (i, t) = any(i)?;
            let (i, v) = lift(i, st.value(&t))?;
            Ok((i, Item::Value(t, v)))
        },
    ));
    let items = run(many0(item), toks, |_| st.err_end("unexpected token"))?;
    let uic = items.iter().any(|x| matches!(x, Item::Uic));
    let vals: Vec<(Token, Expr)> = items
        .into_iter()
        .filter_map(|x| match x {
            Item::Value(t, v) => Some((t, v)),
            _ => None,
        })
        .collect();
    if vals.len() < 2 || vals.len() > 4 {
        let e = match vals.get(4) {
            Some((t, _)) => st.err_tok(t, format!("too many values in {what}")),
            None => st.err_end(format!("{what} needs 2 to 4 values, got {}", vals.len())),
        };
        return Err(e.with_hint(format!("{what} tstep tstop [tstart [tmax]] [uic]")));
    }
    let mut it = vals.into_iter().map(|(_, v)| v);
    let tstep = it.next().unwrap_or(Expr::Number(0.0));
    let tstop = it.next().unwrap_or(Expr::Number(0.0));
    Ok((tstep, tstop, it.next(), it.next(), uic))
}

/// `.tran tstep tstop [tstart [tmax]] [uic]`.
pub(crate) fn tran(st: &Stmt) -> R<Directive> {
    let (tstep, tstop, tstart, tmax, uic) = tran_args(st, &st.toks[1..], ".tran")?;
    Ok(Directive::Tran {
        tstep,
        tstop,
        tstart,
        tmax,
        uic,
        loc: st.loc(),
    })
}

/// `k=v flag ...` of `.options` (and of the `option` control command).
pub(crate) fn option_items(st: &Stmt, toks: &[Token]) -> R<Vec<(String, OptionValue)>> {
    let option_value = |key: String| {
        move |i| {
            let (i, v) = any(i)?;
            let value = match v.kind {
                Kind::Word => {
                    let s = st.text(&v);
                    if let Some(x) = parse_number(s) {
                        OptionValue::Number(Expr::Number(x))
                    } else if s.chars().all(|c| c.is_alphanumeric() || c == '_') {
                        OptionValue::Word(s.to_lowercase())
                    } else {
                        OptionValue::Number(lift(i, st.value(&v))?.1)
                    }
                }
                Kind::Brace | Kind::Quote => OptionValue::Number(lift(i, st.value(&v))?.1),
                _ => return fail(st.err_tok(&v, format!("bad value for option '{key}'"))),
            };
            Ok((i, (key.clone(), value)))
        }
    };
    let assignment = |i| {
        let (i, (k, _)) = (word, kind(Kind::Eq)).parse(i)?;
        let key = st.lower(&k);
        if i.0.is_empty() {
            return fail(st.err_tok(&k, format!("missing value for option '{key}'")));
        }
        option_value(key)(i)
    };
    let flag = |i| word(i).map(|(i, t)| (i, Some((st.lower(&t), OptionValue::Flag))));
    let item = alt((kind(Kind::Comma).map(|_| None), assignment.map(Some), flag));
    let items = run(many0(item), toks, |t| match t {
        Some(t) => st.err_tok(&t, format!("unexpected '{}' in .options", st.text(&t))),
        None => st.err_end("unexpected end of .options"),
    })?;
    Ok(items.into_iter().flatten().collect())
}

/// `.options k=v flag ...`.
pub(crate) fn options(st: &Stmt) -> R<Directive> {
    Ok(Directive::Options {
        items: option_items(st, &st.toks[1..])?,
        loc: st.loc(),
    })
}

/// `v(node)=value ...` of `.ic` / `.nodeset` (and the `ic` control command).
pub(crate) fn node_values_of(st: &Stmt, toks: &[Token]) -> R<Vec<(String, Expr)>> {
    let shape = "expected v(node)=value";
    let item = |i| {
        let (i, _) = many0_count(kind(Kind::Comma)).parse(i)?;
        let Some(head) = Toks::first(&i) else {
            return Err(nom::Err::Error(PErr::At(None)));
        };
        let (i, (_, _, node, _, _)) = (
            kw(st, "v"),
            kind(Kind::LParen),
            word,
            kind(Kind::RParen),
            kind(Kind::Eq),
        )
            .parse(i)
            .or_else(|_| fail(st.err_tok(&head, format!("{shape}, found '{}'", st.text(&head)))))?;
        let node = st.lower(&node);
        let Ok((i, v)) = any(i) else {
            return fail(st.err_tok(&head, format!("missing value for v({node})")));
        };
        let (i, v) = lift(i, st.value(&v))?;
        Ok((i, (node, v)))
    };
    let items = run(
        terminated(many0(item), many0_count(kind(Kind::Comma))),
        toks,
        |_| st.err_end(shape),
    )?;
    if items.is_empty() {
        return Err(st.err_end(shape.to_string()));
    }
    Ok(items)
}

/// `.ic` / `.nodeset`: `v(node)=value ...`.
pub(crate) fn node_values(st: &Stmt) -> R<Vec<(String, Expr)>> {
    node_values_of(st, &st.toks[1..])
}

/// Functions of a complex vector an output may name: `mag(v(out))`, `db(i(v1))`.
const VECTOR_FUNCTIONS: &[&str] = &["mag", "ph", "db", "real", "imag"];

/// One output vector: `f(a[, b])` (lowercase, `v(a,b)`), a function of one (`mag(i(v1))`),
/// `all`, `@dev[param]`, or a bare node name (as `v(name)`).
pub(crate) fn output_vector<'a>(st: &'a Stmt<'_>) -> impl Fn(Toks<'a>) -> PResult<'a, String> {
    move |i| {
        let (i, f) = word(i)?;
        if let Ok((mut j, _)) = kind(Kind::LParen)(i) {
            let fname = st.lower(&f);
            let mut args = Vec::new();
            loop {
                match j.first() {
                    Some(a) if a.kind == Kind::RParen => break,
                    Some(a) if a.kind == Kind::Comma => {}
                    // A vector inside a function of it: `mag(i(v1))`, `db(v(out))`
                    // (one level: the inner vector is not a function again).
                    Some(a)
                        if a.kind == Kind::Word
                            && j.take_from(1).first().map(|t| t.kind) == Some(Kind::LParen)
                            && VECTOR_FUNCTIONS.contains(&fname.as_str())
                            && !VECTOR_FUNCTIONS.contains(&st.lower(&a).as_str()) =>
                    {
                        let (rest, inner) = output_vector(st)(j)?;
                        args.push(inner);
                        j = rest;
                        continue;
                    }
                    Some(a) if a.kind == Kind::Word => args.push(st.lower(&a)),
                    Some(a) => return fail(st.err_tok(&a, "bad output vector")),
                    None => return fail(st.err_tok(&f, "missing ')' in output vector")),
                }
                j = j.take_from(1);
            }
            if args.is_empty() || args.len() > 2 {
                return fail(st.err_tok(&f, format!("bad output vector '{fname}(...)'")));
            }
            return Ok((j.take_from(1), format!("{fname}({})", args.join(","))));
        }
        let w = st.lower(&f);
        if w == "all" || w.starts_with('@') {
            Ok((i, w))
        } else {
            Ok((i, format!("v({w})")))
        }
    }
}

/// Output vectors separated by blanks or commas.
pub(crate) fn vectors_of(st: &Stmt, toks: &[Token]) -> R<Vec<String>> {
    let item = alt((kind(Kind::Comma).map(|_| None), output_vector(st).map(Some)));
    let v = run(many0(item), toks, |t| match t {
        Some(t) => st.err_tok(&t, format!("bad output vector '{}'", st.text(&t))),
        None => st.err_end("missing output vector"),
    })?;
    Ok(v.into_iter().flatten().collect())
}

/// `.save` / `.print` / `.probe` vectors.
pub(crate) fn save(st: &Stmt) -> R<Directive> {
    let toks = &st.toks[1..];
    let analysis = kw_of(st, &["tran", "ac", "dc", "op", "noise", "tf", "disto"]);
    let skip = match (analysis, not(kind(Kind::LParen))).parse(Toks(toks)) {
        Ok(_) => 1,
        Err(_) => 0,
    };
    Ok(Directive::Save {
        vectors: vectors_of(st, &toks[skip..])?,
        loc: st.loc(),
    })
}

/// `.temp t [t2 ...]` (commas allowed).
pub(crate) fn temp(st: &Stmt) -> R<Directive> {
    let item = alt((kind(Kind::Comma).map(|_| None), |i| {
        let (i, t) = any(i)?;
        lift(i, st.value(&t).map(Some))
    }));
    let values: Vec<Expr> = run(many0(item), &st.toks[1..], |_| {
        st.err_end("unexpected token")
    })?
    .into_iter()
    .flatten()
    .collect();
    let mut it = values.into_iter();
    let Some(value) = it.next() else {
        return Err(st.err_end(".temp needs a value"));
    };
    Ok(Directive::Temp {
        value,
        more: it.collect(),
        loc: st.loc(),
    })
}

/// `.global n ...`.
pub(crate) fn global(st: &Stmt) -> R<Directive> {
    let item = alt((kind(Kind::Comma).map(|_| None), |i| {
        let (i, t) = any(i)?;
        lift(i, st.node(Some(&t), "node name").map(Some))
    }));
    let nodes = run(many0(item), &st.toks[1..], |_| {
        st.err_end("unexpected token")
    })?
    .into_iter()
    .flatten()
    .collect();
    Ok(Directive::Global {
        nodes,
        loc: st.loc(),
    })
}
