//! `.control` ... `.endc` blocks (ngspice): the subset of commands Resona reads, each into a
//! typed [`ControlCommand`]. A command outside the subset (loops, `if`, `shell`, ...) is an
//! error naming it.
//!
//! ```text
//! op | run | quit | exit
//! tran tstep tstop [tstart [tmax]] [uic]      ac (DEC|OCT|LIN) n fstart fstop
//! dc sweep [sweep]                            meas ...            (as .meas)
//! ic v(node)=value ...                        save vector ...
//! set name[=value] ...                        option k=v flag ...
//! wrdata file expr ...                        write [file [expr ...]]
//! print expr ...                              plot expr ... [vs expr]
//! hardcopy file expr ... [vs expr]            let name = expr
//! linearize [vector ...]                      fft vector ...
//! echo text                                   rusage [keyword ...]
//! alter (name [param] | @name[param]) [=] value
//! altermod (model p=v ... | @model[p] = v)
//! ```
//! Expression lists (`print`, `plot`, `wrdata`, `write`) are split at blanks between
//! tokens at parenthesis depth 0 (`v(a) v(b)` is two, `v(a)-v(b)` one) and at commas.

use super::directive::{node_values_of, option_items, tran_args, vectors_of};
use super::measure::measure;
use super::stmt::{R, Stmt};
use super::sweep::{ac_sweep, dc_sweeps};
use super::token::{Kind, Token};
use super::toks::{any, end, kind, prefix, run, word};
use super::types::*;
use crate::circuit::edit_distance;
use crate::expr::Expr;
use nom::Parser;
use nom::combinator::opt;
use nom::multi::many0;

/// The commands of the subset, as listed in messages.
pub(crate) const SUBSET: &[&str] = &[
    "op",
    "tran",
    "ac",
    "dc",
    "run",
    "ic",
    "save",
    "set",
    "option",
    "options",
    "wrdata",
    "write",
    "print",
    "meas",
    "measure",
    "let",
    "linearize",
    "fft",
    "plot",
    "hardcopy",
    "echo",
    "rusage",
    "quit",
    "exit",
    "alter",
    "altermod",
    "unset",
    "setplot",
    "show",
];

/// Vector functions of the control language besides [`super::stmt::SIGNAL_FUNCS`]: each
/// takes one vector and gives a scalar.
pub(crate) const VECTOR_REDUCTIONS: &[&str] = &["length", "mean", "vecmax", "vecmin", "sum"];

/// The function name an indexed vector `x[k]` is parsed into: `Call(INDEX, [x, k])`.
pub(crate) const INDEX: &str = "[]";

/// Options of ngspice's `plot` that Resona does not read.
const PLOT_OPTIONS: &[&str] = &[
    "xlimit",
    "ylimit",
    "xlabel",
    "ylabel",
    "title",
    "xlog",
    "ylog",
    "loglog",
    "xindices",
    "xcompress",
    "xdelta",
    "ydelta",
    "linear",
    "combplot",
    "pointplot",
    "nogrid",
    "nointerp",
    "samep",
    "retraceplot",
    "polar",
    "smith",
    "smithgrid",
];

/// True for characters that join the tokens on either side into one expression.
fn is_operator(c: char) -> bool {
    "+-*/^<>=!&|?:".contains(c)
}

/// A control-language expression over the bytes `start..end` of the line: a waveform
/// expression ([`Stmt::signal_of`]) that may also call [`VECTOR_REDUCTIONS`] and end in
/// an index, `v(a)[16]` (0-based, as ngspice).
fn control_expr(st: &Stmt, start: usize, end: usize) -> R<Expr> {
    let text = &st.line.text[start..end];
    let trimmed = text.trim_end();
    if trimmed.ends_with(']') {
        let b = trimmed.as_bytes();
        let mut depth = 0i32;
        let mut open = None;
        for k in (0..b.len()).rev() {
            match b[k] {
                b']' => depth += 1,
                b'[' => {
                    depth -= 1;
                    if depth == 0 {
                        open = Some(k);
                        break;
                    }
                }
                _ => {}
            }
        }
        if let Some(k) = open.filter(|&k| k > 0) {
            let base = control_expr(st, start, start + k)?;
            let index = control_expr(st, start + k + 1, start + trimmed.len() - 1)?;
            return Ok(Expr::Call(INDEX.into(), vec![base, index]));
        }
    }
    if let Some(v) = crate::netlist::parse_number(trimmed) {
        return Ok(Expr::Number(v));
    }
    let funcs = st.funcs;
    st.expr_range_with(start, end, &|n| {
        funcs.get(n).copied().or_else(|| {
            (super::stmt::SIGNAL_FUNCS.contains(&n) || VECTOR_REDUCTIONS.contains(&n)).then_some(1)
        })
    })
}

/// Expressions separated by blanks at depth 0 or commas, each with its text as written
/// (lower case).
fn expr_list(st: &Stmt, toks: &[Token]) -> R<Vec<(String, Expr)>> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    let flush = |from: usize, to: usize, out: &mut Vec<(String, Expr)>| -> R<()> {
        if to > from {
            let (s, e) = (toks[from].start, toks[to - 1].end);
            let text = st.line.text[s..e].to_lowercase();
            out.push((text, control_expr(st, s, e)?));
        }
        Ok(())
    };
    for k in 0..toks.len() {
        let t = toks[k];
        if depth == 0 && k > start {
            let prev = toks[k - 1];
            let gap = t.start > prev.end;
            let joined = st.text(&prev).ends_with(is_operator)
                || (st.text(&t).starts_with(is_operator) && t.kind == Kind::Word);
            if t.kind == Kind::Comma || (gap && !joined) {
                flush(start, k, &mut out)?;
                start = if t.kind == Kind::Comma { k + 1 } else { k };
            }
        } else if depth == 0 && t.kind == Kind::Comma {
            start = k + 1;
        }
        match t.kind {
            Kind::LParen => depth += 1,
            Kind::RParen => depth -= 1,
            _ => {}
        }
    }
    flush(start, toks.len(), &mut out)?;
    Ok(out)
}

/// A file name token: a word as written, or a quoted string without its quotes.
fn file_name(st: &Stmt, t: &Token) -> String {
    let s = st.text(t);
    match t.kind {
        Kind::Quote => s[1..s.len() - 1].to_string(),
        _ => s.to_string(),
    }
}

/// `set name[=value] ...`.
fn set_items(st: &Stmt, toks: &[Token]) -> R<Vec<(String, Option<String>)>> {
    let item = |i| {
        let (i, n) = word(i)?;
        let (i, eq) = opt(kind(Kind::Eq)).parse(i)?;
        if eq.is_none() {
            return Ok((i, (st.lower(&n), None)));
        }
        let (i, v) = any(i)?;
        if v.kind == Kind::LParen {
            // `set x = ( a b c )`: the list as written.
            let (i, inner) = many0(|j| {
                let (j, t) = any(j)?;
                if t.kind == Kind::RParen {
                    Err(nom::Err::Error(super::toks::PErr::At(Some(t))))
                } else {
                    Ok((j, t))
                }
            })
            .parse(i)?;
            let (i, close) = kind(Kind::RParen)(i)?;
            let text = st.line.text[v.start..close.end].to_string();
            let _ = inner;
            return Ok((i, (st.lower(&n), Some(text))));
        }
        let value = match v.kind {
            Kind::Quote => file_name(st, &v),
            _ => st.text(&v).to_string(),
        };
        Ok((i, (st.lower(&n), Some(value))))
    };
    run(many0(item), toks, |t| match t {
        Some(t) => st.err_tok(&t, format!("unexpected '{}' in set", st.text(&t))),
        None => st.err_end("missing value in set"),
    })
}

/// `alter ...`.
fn alter(st: &Stmt, head: &Token, toks: &[Token]) -> R<ControlKind> {
    let form = "alter NAME [PARAM] = VALUE, or alter @NAME[PARAM] = VALUE";
    let Some(t) = toks.first().filter(|t| t.kind == Kind::Word) else {
        return Err(st
            .err_tok(head, "alter needs an element name")
            .with_hint(form));
    };
    let text = st.lower(t);
    let (element, mut param, rest) = if let Some(inner) = text.strip_prefix('@') {
        match inner.split_once('[') {
            Some((e, p)) if p.ends_with(']') && !e.is_empty() => (
                e.to_string(),
                Some(p[..p.len() - 1].to_string()),
                &toks[1..],
            ),
            _ => {
                return Err(st
                    .err_tok(t, format!("bad alter target '{text}'"))
                    .with_hint(form));
            }
        }
    } else {
        (text, None, &toks[1..])
    };
    let mut rest = rest;
    if param.is_none()
        && let [p, eq, ..] = rest
        && p.kind == Kind::Word
        && eq.kind == Kind::Eq
    {
        param = Some(st.lower(p));
        rest = &rest[1..];
    }
    if rest.first().is_some_and(|t| t.kind == Kind::Eq) {
        rest = &rest[1..];
    }
    if rest.is_empty() {
        return Err(st.err_end("alter needs a value").with_hint(form));
    }
    let value = st.expr_of(rest)?;
    Ok(ControlKind::Alter {
        target: AlterTarget::Element { element, param },
        value,
    })
}

/// `altermod ...`.
fn altermod(st: &Stmt, head: &Token, toks: &[Token]) -> R<ControlKind> {
    let form = "altermod MODEL PARAM = VALUE ..., or altermod @MODEL[PARAM] = VALUE";
    let Some(t) = toks.first().filter(|t| t.kind == Kind::Word) else {
        return Err(st
            .err_tok(head, "altermod needs a model name")
            .with_hint(form));
    };
    let text = st.lower(t);
    if let Some(inner) = text.strip_prefix('@') {
        let Some((m, p)) = inner
            .split_once('[')
            .filter(|(m, p)| p.ends_with(']') && !m.is_empty())
        else {
            return Err(st
                .err_tok(t, format!("bad altermod target '{text}'"))
                .with_hint(form));
        };
        let mut rest = &toks[1..];
        if rest.first().is_some_and(|t| t.kind == Kind::Eq) {
            rest = &rest[1..];
        }
        if rest.is_empty() {
            return Err(st.err_end("altermod needs a value").with_hint(form));
        }
        return Ok(ControlKind::Altermod {
            model: m.to_string(),
            params: vec![(p[..p.len() - 1].to_string(), st.expr_of(rest)?)],
        });
    }
    let params: Vec<(String, Expr)> = st
        .kv_single(&toks[1..])?
        .into_iter()
        .map(|(k, _, v)| (k, v))
        .collect();
    if params.is_empty() {
        return Err(st.err_end("altermod needs PARAM = VALUE").with_hint(form));
    }
    Ok(ControlKind::Altermod {
        model: text,
        params,
    })
}

/// `plot` / `hardcopy` curves with an optional `vs` abscissa; the curves' texts go to
/// `texts`.
fn plot(
    st: &Stmt,
    toks: &[Token],
    file: Option<String>,
    texts: &mut Vec<String>,
) -> R<ControlKind> {
    for t in toks {
        if t.kind == Kind::Word && PLOT_OPTIONS.contains(&st.lower(t).as_str()) {
            return Err(st
                .err_tok(t, format!("plot option '{}' is not supported", st.lower(t)))
                .with_hint("plot EXPR ... [vs EXPR]"));
        }
    }
    let vs_at = toks
        .iter()
        .position(|t| t.kind == Kind::Word && st.text(t).eq_ignore_ascii_case("vs"));
    let (curves, vs) = match vs_at {
        Some(k) => {
            if k + 1 >= toks.len() {
                return Err(st.err_tok(&toks[k], "'vs' needs an expression"));
            }
            let (a, b) = (toks[k + 1].start, toks[toks.len() - 1].end);
            (&toks[..k], Some(control_expr(st, a, b)?))
        }
        None => (toks, None),
    };
    let vectors = split(expr_list(st, curves)?, texts);
    if vectors.is_empty() {
        return Err(st.err_end("plot needs something to plot"));
    }
    Ok(ControlKind::Plot { file, vectors, vs })
}

/// The expressions of `items`, their texts appended to `texts`.
fn split(items: Vec<(String, Expr)>, texts: &mut Vec<String>) -> Vec<Expr> {
    items
        .into_iter()
        .map(|(t, e)| {
            texts.push(t);
            e
        })
        .collect()
}

/// The "did you mean" hint for an unknown command.
fn subset_hint(cmd: &str) -> String {
    let near = SUBSET
        .iter()
        .map(|s| (edit_distance(cmd, s), *s))
        .filter(|(d, s)| *d <= 2 && *d < s.len())
        .min();
    let list = format!("the .control commands Resona reads: {}", SUBSET.join(" "));
    match near {
        Some((_, s)) => format!("did you mean '{s}'? {list}"),
        None => list,
    }
}

/// Parses one `.control` line (a statement whose first token is the command).
pub(crate) fn command(st: &Stmt) -> R<ControlCommand> {
    let Some(head) = st.toks.first().copied() else {
        return Err(st.err_at(0, 1, "empty control command"));
    };
    let loc = st.loc();
    let cmd = st.lower(&head);
    let args = &st.toks[1..];
    let mut texts = Vec::new();
    let none = |kind: ControlKind| -> R<ControlKind> {
        run(end, args, |t| match t {
            Some(t) => st.err_tok(&t, format!("'{cmd}' takes no arguments")),
            None => st.err_end(format!("'{cmd}' takes no arguments")),
        })?;
        Ok(kind)
    };
    let kind = match cmd.as_str() {
        "op" => none(ControlKind::Op)?,
        "run" => none(ControlKind::Run)?,
        "quit" | "exit" => none(ControlKind::Quit)?,
        "tran" => {
            let (tstep, tstop, tstart, tmax, uic) = tran_args(st, args, "tran")?;
            ControlKind::Tran {
                tstep,
                tstop,
                tstart,
                tmax,
                uic,
            }
        }
        "ac" => ControlKind::Ac(ac_sweep(st, args, "ac")?),
        "dc" => ControlKind::Dc(dc_sweeps(st, args, "dc")?),
        "ic" => ControlKind::Ic(node_values_of(st, args)?),
        "save" => ControlKind::Save(vectors_of(st, args)?),
        "set" => ControlKind::Set(set_items(st, args)?),
        "option" | "options" => ControlKind::Option(option_items(st, args)?),
        "meas" | "measure" => ControlKind::Meas(measure(st, args, "meas")?),
        "print" => {
            let v = split(expr_list(st, args)?, &mut texts);
            if v.is_empty() {
                return Err(st.err_end("print needs something to print"));
            }
            ControlKind::Print(v)
        }
        "wrdata" | "write" | "hardcopy" => {
            let file = args
                .first()
                .filter(|t| matches!(t.kind, Kind::Word | Kind::Quote));
            match (cmd.as_str(), file) {
                ("write", None) => ControlKind::Write {
                    file: None,
                    vectors: Vec::new(),
                },
                (_, None) => return Err(st.err_end(format!("{cmd} needs a file name"))),
                ("write", Some(f)) => ControlKind::Write {
                    file: Some(file_name(st, f)),
                    vectors: split(expr_list(st, &args[1..])?, &mut texts),
                },
                ("wrdata", Some(f)) => {
                    let vectors = split(expr_list(st, &args[1..])?, &mut texts);
                    if vectors.is_empty() {
                        return Err(st.err_end("wrdata needs vectors to write"));
                    }
                    ControlKind::Wrdata {
                        file: file_name(st, f),
                        vectors,
                    }
                }
                (_, Some(f)) => plot(st, &args[1..], Some(file_name(st, f)), &mut texts)?,
            }
        }
        "plot" => plot(st, args, None, &mut texts)?,
        "let" => {
            let grammar = (word, kind(Kind::Eq));
            let (rest, (n, _)) = prefix(grammar, args, |_| {
                st.err_end("let needs NAME = EXPRESSION")
                    .with_hint("let gain = db(v(out)/v(in))")
            })?;
            if rest.is_empty() {
                return Err(st.err_end("let needs an expression after '='"));
            }
            ControlKind::Let {
                name: st.lower(&n),
                value: control_expr(st, rest[0].start, rest[rest.len() - 1].end)?,
            }
        }
        "linearize" => ControlKind::Linearize(vectors_of(st, args)?),
        "fft" => {
            let v = vectors_of(st, args)?;
            if v.is_empty() {
                return Err(st.err_end("fft needs vectors"));
            }
            ControlKind::Fft(v)
        }
        "rusage" => ControlKind::Rusage(
            run(many0(word), args, |t| match t {
                Some(t) => st.err_tok(&t, format!("unexpected '{}' in rusage", st.text(&t))),
                None => st.err_end("bad rusage"),
            })?
            .iter()
            .map(|t| st.lower(t))
            .collect(),
        ),
        "echo" => ControlKind::Echo(st.line.text[head.end..].trim().to_string()),
        "unset" => ControlKind::Unset(
            run(many0(word), args, |t| match t {
                Some(t) => st.err_tok(&t, format!("unexpected '{}' in unset", st.text(&t))),
                None => st.err_end("bad unset"),
            })?
            .iter()
            .map(|t| st.lower(t))
            .collect(),
        ),
        "setplot" => match args {
            [t] if t.kind == Kind::Word => ControlKind::Setplot(st.lower(t)),
            _ => {
                return Err(st
                    .err_tok(&head, "setplot needs one plot name")
                    .with_hint("setplot tran1 (the plots are named tran1, ac1, op1, dc1, ...)"));
            }
        },
        "show" => {
            let form = "show ELEMENT [: PARAM ...]";
            let Some(t) = args.first().filter(|t| t.kind == Kind::Word) else {
                return Err(st
                    .err_tok(&head, "show needs an element name")
                    .with_hint(form));
            };
            let rest = &args[1..];
            let params = match rest.first() {
                None => Vec::new(),
                Some(c) if st.text(c) == ":" => rest[1..].iter().map(|p| st.lower(p)).collect(),
                Some(c) => {
                    return Err(st
                        .err_tok(c, format!("unexpected '{}' in show", st.text(c)))
                        .with_hint(form));
                }
            };
            ControlKind::Show {
                element: st.lower(t),
                params,
            }
        }
        "alter" => alter(st, &head, args)?,
        "altermod" => altermod(st, &head, args)?,
        other => {
            return Err(st
                .err_tok(
                    &head,
                    format!(
                        "'{}' is not a .control command Resona supports",
                        clip(other)
                    ),
                )
                .with_hint(subset_hint(other)));
        }
    };
    Ok(ControlCommand { kind, loc, texts })
}

fn clip(s: &str) -> String {
    super::error::clip(s, 40)
}
