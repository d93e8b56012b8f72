//! Dot-statements that produce definitions or directives (not the ones that steer reading,
//! such as `.include`, `.lib`, `.subckt`/`.ends`, `.control`, `.end`).

use super::stmt::{R, Stmt};
use super::token::{Kind, Token};
use super::types::*;
use crate::expr::{Expr, parse_number};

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

/// `.tran tstep tstop [tstart [tmax]] [uic]`.
pub(crate) fn tran(st: &Stmt) -> R<Directive> {
    let mut vals = Vec::new();
    let mut uic = false;
    for t in &st.toks[1..] {
        if t.kind == Kind::Word && st.lower(t) == "uic" {
            uic = true;
        } else if t.kind != Kind::Comma {
            vals.push((t, st.value(t)?));
        }
    }
    if vals.len() < 2 || vals.len() > 4 {
        let e = match vals.get(4) {
            Some((t, _)) => st.err_tok(t, "too many values in .tran"),
            None => st.err_end(format!(".tran needs 2 to 4 values, got {}", vals.len())),
        };
        return Err(e.with_hint(".tran tstep tstop [tstart [tmax]] [uic]"));
    }
    let mut it = vals.into_iter().map(|(_, v)| v);
    let tstep = it.next().unwrap_or(Expr::Number(0.0));
    let tstop = it.next().unwrap_or(Expr::Number(0.0));
    Ok(Directive::Tran {
        tstep,
        tstop,
        tstart: it.next(),
        tmax: it.next(),
        uic,
        loc: st.loc(),
    })
}

/// `.options k=v flag ...`.
pub(crate) fn options(st: &Stmt) -> R<Directive> {
    let toks = &st.toks[1..];
    let mut items = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        match t.kind {
            Kind::Comma => i += 1,
            Kind::Word if st.is_kv_at(toks, i) => {
                let key = st.lower(t);
                let Some(v) = toks.get(i + 2) else {
                    return Err(st.err_tok(t, format!("missing value for option '{key}'")));
                };
                let value = match v.kind {
                    Kind::Word => {
                        let s = st.text(v);
                        if let Some(x) = parse_number(s) {
                            OptionValue::Number(Expr::Number(x))
                        } else if s.chars().all(|c| c.is_alphanumeric() || c == '_') {
                            OptionValue::Word(s.to_lowercase())
                        } else {
                            OptionValue::Number(st.value(v)?)
                        }
                    }
                    Kind::Brace | Kind::Quote => OptionValue::Number(st.value(v)?),
                    _ => return Err(st.err_tok(v, format!("bad value for option '{key}'"))),
                };
                items.push((key, value));
                i += 3;
            }
            Kind::Word => {
                items.push((st.lower(t), OptionValue::Flag));
                i += 1;
            }
            _ => return Err(st.err_tok(t, format!("unexpected '{}' in .options", st.text(t)))),
        }
    }
    Ok(Directive::Options {
        items,
        loc: st.loc(),
    })
}

/// `.ic` / `.nodeset`: `v(node)=value ...`.
pub(crate) fn node_values(st: &Stmt) -> R<Vec<(String, Expr)>> {
    let toks = &st.toks[1..];
    let mut items = Vec::new();
    let mut i = 0;
    let shape = "expected v(node)=value";
    while i < toks.len() {
        let t = &toks[i];
        if t.kind == Kind::Comma {
            i += 1;
            continue;
        }
        let ok = t.kind == Kind::Word
            && st.lower(t) == "v"
            && toks.get(i + 1).map(|t| t.kind) == Some(Kind::LParen)
            && toks.get(i + 2).map(|t| t.kind) == Some(Kind::Word)
            && toks.get(i + 3).map(|t| t.kind) == Some(Kind::RParen)
            && toks.get(i + 4).map(|t| t.kind) == Some(Kind::Eq);
        if !ok {
            return Err(st.err_tok(t, format!("{shape}, found '{}'", st.text(t))));
        }
        let node = st.lower(&toks[i + 2]);
        let Some(v) = toks.get(i + 5) else {
            return Err(st.err_tok(t, format!("missing value for v({node})")));
        };
        items.push((node, st.value(v)?));
        i += 6;
    }
    if items.is_empty() {
        return Err(st.err_end(shape.to_string()));
    }
    Ok(items)
}

/// `.save` / `.print` / `.probe` vectors.
pub(crate) fn save(st: &Stmt) -> R<Directive> {
    let mut toks: &[Token] = &st.toks[1..];
    if let Some(t) = toks.first() {
        let w = st.lower(t);
        if t.kind == Kind::Word
            && matches!(
                w.as_str(),
                "tran" | "ac" | "dc" | "op" | "noise" | "tf" | "disto"
            )
            && toks.get(1).map(|t| t.kind) != Some(Kind::LParen)
        {
            toks = &toks[1..];
        }
    }
    let mut vectors = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        match t.kind {
            Kind::Comma => i += 1,
            Kind::Word if toks.get(i + 1).map(|t| t.kind) == Some(Kind::LParen) => {
                let f = st.lower(t);
                let mut args = Vec::new();
                let mut j = i + 2;
                loop {
                    match toks.get(j) {
                        Some(a) if a.kind == Kind::RParen => break,
                        Some(a) if a.kind == Kind::Comma => {}
                        Some(a) if a.kind == Kind::Word => args.push(st.lower(a)),
                        Some(a) => return Err(st.err_tok(a, "bad output vector")),
                        None => return Err(st.err_tok(t, "missing ')' in output vector")),
                    }
                    j += 1;
                }
                if args.is_empty() || args.len() > 2 {
                    return Err(st.err_tok(t, format!("bad output vector '{f}(...)'")));
                }
                vectors.push(format!("{f}({})", args.join(",")));
                i = j + 1;
            }
            Kind::Word => {
                let w = st.lower(t);
                if w == "all" || w.starts_with('@') {
                    vectors.push(w);
                } else {
                    vectors.push(format!("v({w})"));
                }
                i += 1;
            }
            _ => return Err(st.err_tok(t, format!("bad output vector '{}'", st.text(t)))),
        }
    }
    Ok(Directive::Save {
        vectors,
        loc: st.loc(),
    })
}

/// `.temp t`.
pub(crate) fn temp(st: &Stmt) -> R<Directive> {
    let Some(t) = st.toks.get(1) else {
        return Err(st.err_end(".temp needs a value"));
    };
    Ok(Directive::Temp {
        value: st.value(t)?,
        loc: st.loc(),
    })
}

/// `.global n ...`.
pub(crate) fn global(st: &Stmt) -> R<Directive> {
    let mut nodes = Vec::new();
    for t in &st.toks[1..] {
        if t.kind != Kind::Comma {
            nodes.push(st.node(Some(t), "node name")?);
        }
    }
    Ok(Directive::Global {
        nodes,
        loc: st.loc(),
    })
}
