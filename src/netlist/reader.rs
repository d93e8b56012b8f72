//! The statement loop: includes, library sections, subcircuit nesting, dispatch.

use super::ParseOptions;
use super::control;
use super::directive;
use super::element::parse_element;
use super::error::{NetlistError, clip};
use super::measure;
use super::source::{Line, SourceFile, build, is_space};
use super::stmt::{R, Stmt};
use super::sweep;
use super::token::{Kind, Token, tokenize};
use super::types::*;
use crate::diag::Loc;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Deepest `.include` / `.lib` nesting accepted.
pub const MAX_INCLUDE_DEPTH: usize = 64;

/// Directives read but not run, each reported with a warning (kept as
/// [`Directive::Other`]). Elaboration lists them as
/// unsupported too (`crate::elaborate::Elaborated::unsupported`): a directive that starts
/// to run comes out of both.
const NOT_RUN: &[&str] = &[
    ".noise",
    ".tf",
    ".sens",
    ".pz",
    ".disto",
    ".plot",
    ".width",
    ".backanno",
    ".csparam",
    ".save_all",
];

const KNOWN: &str = ".subckt .ends .param .func .include .inc .lib .endl .model .options \
                     .tran .op .ac .dc .ic .nodeset .save .print .probe .temp .global .title \
                     .control .end .four .meas .step .if .elseif .else .endif, and (not run) .noise .tf";

/// Most `.step` directives (nested sweeps) a deck may have, as in LTspice.
pub const MAX_STEP_DEPTH: usize = 3;

struct Scope {
    name: String,
    pins: Vec<String>,
    params: Vec<ParamDef>,
    body: Body,
    loc: Loc,
    source_line: Option<String>,
}

/// One file on the include chain.
struct Frame {
    canonical: Option<PathBuf>,
    section: Option<String>,
    display: String,
}

pub(crate) struct Reader<'o> {
    opts: &'o ParseOptions,
    warnings: Vec<Warning>,
    scopes: Vec<Scope>,
    funcs: HashMap<String, usize>,
    chain: Vec<Frame>,
    title: Option<String>,
    inputs: Vec<InputFile>,
    control: Vec<ControlBlock>,
    steps: usize,
    /// The open `.if` blocks, innermost last.
    conditions: Vec<Condition>,
    condition_params: Vec<(String, Loc)>,
}

/// An open `.if … .endif` block.
struct Condition {
    /// The lines of the current branch are read.
    active: bool,
    /// A branch before (or this one) was chosen.
    taken: bool,
    /// The enclosing block's lines are read.
    outer: bool,
    /// `.else` was seen.
    in_else: bool,
    loc: Loc,
}

/// The parameter values a `.if` condition reads.
struct ConditionEnv<'a>(&'a HashMap<String, f64>);

impl crate::expr::Env for ConditionEnv<'_> {
    fn param(&self, name: &str) -> Option<f64> {
        self.0.get(name).copied()
    }
}

/// Deepest nesting of `.if` blocks.
const MAX_IF_DEPTH: usize = 64;

impl<'o> Reader<'o> {
    pub fn new(opts: &'o ParseOptions) -> Self {
        Reader {
            opts,
            warnings: Vec::new(),
            scopes: vec![Scope {
                name: String::new(),
                pins: Vec::new(),
                params: Vec::new(),
                body: Body::default(),
                loc: Loc::new(Arc::from(""), 0, 0),
                source_line: None,
            }],
            funcs: HashMap::new(),
            chain: Vec::new(),
            title: None,
            inputs: Vec::new(),
            control: Vec::new(),
            steps: 0,
            conditions: Vec::new(),
            condition_params: Vec::new(),
        }
    }

    /// Reads a top-level file (its first line is the title) and returns the deck.
    pub fn read_top(
        mut self,
        file: &SourceFile,
        dir: &Path,
        canonical: Option<PathBuf>,
    ) -> R<Deck> {
        self.chain.push(Frame {
            canonical,
            section: None,
            display: file.name.to_string(),
        });
        self.process(file, 0, file.lines.len(), dir)?;
        self.chain.pop();
        let top = self.scopes.pop().map(|s| s.body).unwrap_or_default();
        Ok(Deck {
            title: self
                .title
                .or_else(|| file.title.clone())
                .unwrap_or_default(),
            body: top,
            warnings: self.warnings,
            inputs: self.inputs,
            control: self.control,
            condition_params: self.condition_params,
        })
    }

    fn body(&mut self) -> &mut Body {
        // There is always the top scope.
        let n = self.scopes.len();
        &mut self.scopes[n - 1].body
    }

    fn warn(&mut self, loc: Loc, message: impl Into<String>) {
        self.warnings.push(Warning {
            loc,
            message: message.into(),
        });
    }

    /// Processes logical lines `from..to` of `file`; `dir` resolves relative includes.
    fn process(&mut self, file: &SourceFile, from: usize, to: usize, dir: &Path) -> R<()> {
        let entry_depth = self.scopes.len();
        let entry_conditions = self.conditions.len();
        let mut i = from;
        while i < to {
            let line = &file.lines[i];
            i += 1;
            let word = line.text.split_whitespace().next().unwrap_or("");
            let word = word.split('(').next().unwrap_or("").to_ascii_lowercase();
            if matches!(word.as_str(), ".if" | ".elseif" | ".else" | ".endif") {
                self.conditional(file, line, &word, entry_conditions)?;
                continue;
            }
            if self.conditions.last().is_some_and(|c| !c.active) {
                continue;
            }
            let toks = match tokenize(&line.text) {
                Ok(t) => t,
                Err((off, len, msg)) => {
                    let st = Stmt {
                        file,
                        line,
                        toks: Vec::new(),
                        funcs: &self.funcs,
                    };
                    return Err(st.err_at(off, len, msg));
                }
            };
            let st = Stmt {
                file,
                line,
                toks,
                funcs: &self.funcs,
            };
            if line.orphan {
                return Err(st
                    .err_at(0, 1, "continuation line '+' without a statement to continue")
                    .with_hint("a '+' line continues the previous statement; the title line cannot be continued"));
            }
            let Some(first) = st.toks.first().copied() else {
                continue;
            };
            let head = st.lower(&first);
            if first.kind != Kind::Word || !head.starts_with('.') {
                let el = parse_element(&st)?;
                self.body().elements.push(el);
                continue;
            }
            let loc = st.loc();
            match head.as_str() {
                ".end" => break,
                ".control" => {
                    let mut j = i;
                    while j < to && !first_word_is(&file.lines[j].text, ".endc") {
                        j += 1;
                    }
                    if j >= to {
                        return Err(st
                            .err_tok(&first, ".control block without .endc")
                            .with_hint("close the block with a .endc line"));
                    }
                    let mut commands = Vec::with_capacity(j - i);
                    for cline in &file.lines[i..j] {
                        commands.push(self.control_command(file, cline)?);
                    }
                    self.control.push(ControlBlock { commands, loc });
                    i = j + 1;
                }
                ".endc" => self.warn(loc, "stray .endc ignored"),
                ".endl" => self.warn(loc, "stray .endl ignored"),
                ".title" => {
                    let t = st.line.text[first.end..].trim().to_string();
                    self.title = Some(t);
                }
                ".include" | ".inc" => {
                    let (name, off, len) = path_arg(&st, first.end);
                    if name.is_empty() {
                        return Err(st.err_tok(&first, ".include needs a file name"));
                    }
                    self.include(file, line, &name, off, len, dir, None)?;
                }
                ".lib" => {
                    let (name, off, len) = path_arg(&st, first.end);
                    let quoted =
                        off > 0 && matches!(st.line.text.as_bytes()[off - 1], b'"' | b'\'');
                    let after = off + len + usize::from(quoted);
                    let section = st.line.text.get(after..).unwrap_or("").trim();
                    let section = section.trim_matches(['"', '\'']).to_lowercase();
                    if name.is_empty() {
                        return Err(st.err_tok(&first, ".lib needs a file name (and a section)"));
                    }
                    if !section.is_empty() {
                        self.include(file, line, &name, off, len, dir, Some(section))?;
                    } else {
                        // `.lib name` alone: a section definition here (skip it unless
                        // requested) or, without a matching `.endl`, PSpice's whole-file form.
                        let mut j = i;
                        while j < to && !first_word_is(&file.lines[j].text, ".endl") {
                            j += 1;
                        }
                        if j < to {
                            i = j + 1;
                        } else {
                            self.include(file, line, &name, off, len, dir, None)?;
                        }
                    }
                }
                ".subckt" => {
                    let (name, pins, params) = directive::subckt_header(&st)?;
                    let source_line = file.phys_line(loc.line).map(str::to_string);
                    self.scopes.push(Scope {
                        name,
                        pins,
                        params,
                        body: Body::default(),
                        loc,
                        source_line,
                    });
                }
                ".ends" => {
                    if self.scopes.len() <= entry_depth {
                        let msg = if self.scopes.len() > 1 {
                            ".ends closes a .subckt opened in another file"
                        } else {
                            ".ends without a matching .subckt"
                        };
                        return Err(st.err_tok(&first, msg));
                    }
                    let Some(scope) = self.scopes.pop() else {
                        return Err(st.err_tok(&first, ".ends without a matching .subckt"));
                    };
                    if let Some(t) = st.toks.get(1) {
                        let n = st.lower(t);
                        if n != scope.name {
                            self.warn(
                                st.loc_tok(t),
                                format!(".ends {n} closes .subckt {}", scope.name),
                            );
                        }
                    }
                    let sub = Subckt {
                        name: scope.name,
                        pins: scope.pins,
                        params: scope.params,
                        body: scope.body,
                        loc: scope.loc,
                    };
                    self.body().subckts.push(sub);
                }
                ".param" | ".params" => {
                    let defs = directive::param(&st)?;
                    self.body().params.extend(defs);
                }
                ".func" => {
                    let f = directive::func(&st)?;
                    drop(st);
                    self.funcs.insert(f.name.clone(), f.args.len());
                    self.body().funcs.push(f);
                }
                ".model" => {
                    let m = directive::model(&st)?;
                    self.body().models.push(m);
                }
                ".options" | ".option" | ".opt" | ".opts" => {
                    let d = directive::options(&st)?;
                    self.body().directives.push(d);
                }
                ".tran" => {
                    let d = directive::tran(&st)?;
                    self.body().directives.push(d);
                }
                ".op" => self.body().directives.push(Directive::Op { loc }),
                ".ic" => {
                    let items = directive::node_values(&st)?;
                    self.body().directives.push(Directive::Ic { items, loc });
                }
                ".nodeset" => {
                    let items = directive::node_values(&st)?;
                    self.body()
                        .directives
                        .push(Directive::Nodeset { items, loc });
                }
                ".save" | ".print" | ".probe" => {
                    let d = directive::save(&st)?;
                    self.body().directives.push(d);
                }
                ".temp" => {
                    let d = directive::temp(&st)?;
                    self.body().directives.push(d);
                }
                ".global" => {
                    let d = directive::global(&st)?;
                    self.body().directives.push(d);
                }
                ".ac" | ".dc" | ".step" | ".meas" | ".measure" | ".four" => {
                    let d = match head.as_str() {
                        ".ac" => sweep::ac(&st)?,
                        ".dc" => sweep::dc(&st)?,
                        ".step" => {
                            self.steps += 1;
                            if self.steps > MAX_STEP_DEPTH {
                                return Err(st
                                    .err_tok(
                                        &first,
                                        format!(
                                            "more than {MAX_STEP_DEPTH} .step directives (nested sweeps)"
                                        ),
                                    )
                                    .with_hint("LTspice nests at most three .step sweeps"));
                            }
                            sweep::step(&st)?
                        }
                        ".four" => sweep::four(&st)?,
                        _ => measure::meas(&st)?,
                    };
                    // `.ac`, `.dc`, `.step`, `.meas` and `.four` run (src/run).
                    if NOT_RUN.contains(&head.as_str()) {
                        self.warn(
                            loc,
                            format!(
                                "'{head}' is not run by Resona (kept as an unexecuted directive)"
                            ),
                        );
                    }
                    self.body().directives.push(d);
                }
                name if NOT_RUN.contains(&name) => {
                    let args = st.line.text[first.end..].trim().to_string();
                    let name = name.to_string();
                    self.warn(
                        loc.clone(),
                        format!("'{name}' is not run by Resona (kept as an unexecuted directive)"),
                    );
                    self.body()
                        .directives
                        .push(Directive::Other { name, args, loc });
                }
                other => {
                    return Err(st
                        .err_tok(&first, format!("unknown directive '{}'", clip(other, 40)))
                        .with_hint(format!("known directives: {KNOWN}")));
                }
            }
        }
        if self.conditions.len() > entry_conditions {
            let c = self.conditions.pop().expect("checked above");
            self.conditions.truncate(entry_conditions);
            return Err(
                NetlistError::new(c.loc, "missing .endif for this .if").with_hint(
                    "every .if needs a matching .endif in the same file (or .lib section)",
                ),
            );
        }
        if self.scopes.len() > entry_depth {
            let Some(s) = self.scopes.last() else {
                return Ok(());
            };
            let mut e = NetlistError::new(
                s.loc.clone(),
                format!("missing .ends for .subckt '{}'", s.name),
            )
            .with_hint("every .subckt needs a matching .ends in the same file");
            e.source_line = s.source_line.clone();
            e.span = 7;
            return Err(e);
        }
        Ok(())
    }

    /// Parses one line of a `.control` block.
    /// `.if (cond)`, `.elseif (cond)`, `.else`, `.endif`: chooses the branch whose lines are
    /// read. Conditions are read with the top-level `.param`s defined above them (as ngspice
    /// reads them before the circuit is built); `base` is the number of blocks open when the
    /// current file (or section) began, which `.endif` may not close.
    fn conditional(&mut self, file: &SourceFile, line: &Line, word: &str, base: usize) -> R<()> {
        let funcs = self.funcs.clone();
        let st = Stmt {
            file,
            line,
            toks: Vec::new(),
            funcs: &funcs,
        };
        let start = line.text.len() - line.text.trim_start().len();
        let after = start + word.len();
        let rest = &line.text[after..];
        let outer_active = self.conditions.last().is_none_or(|c| c.active);
        match word {
            ".if" => {
                if self.conditions.len() >= MAX_IF_DEPTH {
                    return Err(st.err_at(
                        start,
                        word.len(),
                        format!(".if blocks nested deeper than {MAX_IF_DEPTH}"),
                    ));
                }
                let value = if outer_active {
                    self.condition(&st, after, rest)?
                } else {
                    false
                };
                self.conditions.push(Condition {
                    active: outer_active && value,
                    taken: !outer_active || value,
                    outer: outer_active,
                    in_else: false,
                    loc: st.loc(),
                });
            }
            ".elseif" | ".else" | ".endif" => {
                if self.conditions.len() <= base {
                    return Err(st
                        .err_at(start, word.len(), format!("{word} without a matching .if"))
                        .with_hint("open the block with '.if (condition)' in the same file"));
                }
                let open = self.conditions.len() - 1;
                if word == ".endif" {
                    self.conditions.pop();
                    return Ok(());
                }
                if self.conditions[open].in_else {
                    return Err(st.err_at(
                        start,
                        word.len(),
                        format!("{word} after .else in the same .if block"),
                    ));
                }
                let (outer, taken) = (self.conditions[open].outer, self.conditions[open].taken);
                let value = match word {
                    ".else" => {
                        if !rest.trim().is_empty() {
                            return Err(st.err_at(
                                after,
                                rest.len(),
                                "'.else' takes no condition (use .elseif)",
                            ));
                        }
                        self.conditions[open].in_else = true;
                        true
                    }
                    _ if outer && !taken => self.condition(&st, after, rest)?,
                    _ => false,
                };
                let c = &mut self.conditions[open];
                c.active = outer && !taken && value;
                c.taken = taken || c.active;
            }
            _ => unreachable!("called for the four words only"),
        }
        Ok(())
    }

    /// Evaluates the condition `text` (at byte `at` of the line) with the top-level
    /// parameters defined so far; non-zero is true.
    fn condition(&mut self, st: &Stmt, at: usize, text: &str) -> R<bool> {
        if text.trim().is_empty() {
            return Err(st.err_at(
                at.saturating_sub(1),
                1,
                "'.if' needs a condition, e.g. .if (MODE == 1)",
            ));
        }
        let funcs = &self.funcs;
        let expr = crate::expr::parse_expr_with(text, &|n| funcs.get(n).copied())
            .map_err(|e| st.err_at(at + e.offset, 1, format!("bad condition: {}", e.message)))?;
        // A subcircuit's parameters differ per instance: a condition may not read them.
        for scope in self.scopes.iter().skip(1) {
            let local = (scope.params.iter().map(|p| &p.name))
                .chain(scope.body.params.iter().map(|p| &p.name));
            for name in local {
                if expr.idents().iter().any(|i| i == name) {
                    return Err(st.err_at(at, text.len(), format!(
                        "'.if' reads '{name}', a parameter of subcircuit '{}': conditions are chosen when the netlist is read, with the top-level .params",
                        scope.name
                    )));
                }
            }
        }
        let mut values: HashMap<String, f64> = HashMap::new();
        for p in &self.scopes[0].body.params {
            if let Ok(v) = p.value.eval(&ConditionEnv(&values)) {
                values.insert(p.name.clone(), v);
            }
        }
        for name in expr.idents() {
            self.condition_params.push((name, st.loc()));
        }
        let v = expr.eval(&ConditionEnv(&values)).map_err(|e| {
            st.err_at(at, text.len(), format!("'.if' condition: {e}"))
                .with_hint("a condition reads the top-level .params defined above it")
        })?;
        Ok(v != 0.0)
    }

    fn control_command(&self, file: &SourceFile, line: &Line) -> R<ControlCommand> {
        // `echo` prints its text as written: only its first word is a token.
        let text = &line.text;
        let lead = text.len() - text.trim_start_matches(is_space).len();
        let word_end = text[lead..]
            .find(is_space)
            .map(|n| lead + n)
            .unwrap_or(text.len());
        let toks = if text[lead..word_end].eq_ignore_ascii_case("echo") {
            vec![Token {
                kind: Kind::Word,
                start: lead,
                end: word_end,
            }]
        } else {
            match tokenize(text) {
                Ok(t) => t,
                Err((off, len, msg)) => {
                    let st = Stmt {
                        file,
                        line,
                        toks: Vec::new(),
                        funcs: &self.funcs,
                    };
                    return Err(st.err_at(off, len, msg));
                }
            }
        };
        let st = Stmt {
            file,
            line,
            toks,
            funcs: &self.funcs,
        };
        control::command(&st)
    }

    /// Expands `.include name` (section `None`) or `.lib name section` in place.
    #[allow(clippy::too_many_arguments)]
    fn include(
        &mut self,
        file: &SourceFile,
        line: &Line,
        name: &str,
        off: usize,
        len: usize,
        dir: &Path,
        section: Option<String>,
    ) -> R<()> {
        let what = if section.is_some() {
            ".lib"
        } else {
            ".include"
        };
        let no_funcs = HashMap::new();
        let st = Stmt {
            file,
            line,
            toks: Vec::new(),
            funcs: &no_funcs,
        };
        if self.chain.len() >= MAX_INCLUDE_DEPTH {
            return Err(st.err_at(
                off,
                len,
                format!("{what} nested more than {MAX_INCLUDE_DEPTH} levels deep"),
            ));
        }
        let candidates = self.candidates(name, dir);
        let Some(path) = candidates.iter().find(|p| p.is_file()).cloned() else {
            let tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
            return Err(st
                .err_at(off, len, format!("cannot find {what} file '{name}'"))
                .with_hint(format!("tried: {}", tried.join(", "))));
        };
        let canonical = std::fs::canonicalize(&path).ok();
        let display = path.display().to_string();
        if let Some(c) = &canonical
            && self
                .chain
                .iter()
                .any(|f| f.canonical.as_ref() == Some(c) && f.section == section)
        {
            let mut names: Vec<&str> = self.chain.iter().map(|f| f.display.as_str()).collect();
            names.push(&display);
            return Err(st
                .err_at(
                    off,
                    len,
                    format!("recursive {what}: {}", names.join(" -> ")),
                )
                .with_hint("a file may not include itself, directly or indirectly"));
        }
        let bytes = std::fs::read(&path).map_err(|e| {
            st.err_at(
                off,
                len,
                format!("cannot read {what} file '{display}': {e}"),
            )
        })?;
        self.inputs.push(InputFile::new(path.clone(), &bytes));
        let inc = build(Arc::from(display.as_str()), &bytes, false);
        let (from, to) = match &section {
            None => (0, inc.lines.len()),
            Some(sec) => find_section(&inc, sec).ok_or_else(|| {
                st.err_at(
                    off,
                    len,
                    format!("section '{sec}' not found in library '{display}'"),
                )
                .with_hint("the file should contain '.lib SECTION' ... '.endl'")
            })?,
        };
        self.chain.push(Frame {
            canonical,
            section,
            display,
        });
        let sub_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let r = self.process(&inc, from, to, &sub_dir);
        self.chain.pop();
        r
    }

    /// Where to look for an include: the including file's directory, then `include_dirs`;
    /// backslashes are also tried as `/`.
    fn candidates(&self, name: &str, dir: &Path) -> Vec<PathBuf> {
        let mut names = vec![name.to_string()];
        if name.contains('\\') {
            names.push(name.replace('\\', "/"));
        }
        let mut out = Vec::new();
        for n in &names {
            let p = Path::new(n);
            if p.is_absolute() {
                out.push(p.to_path_buf());
                continue;
            }
            out.push(dir.join(p));
            for d in &self.opts.include_dirs {
                out.push(d.join(p));
            }
        }
        out.dedup();
        out
    }
}

/// The file-name argument starting after byte `from`: quoted (case and spaces kept) or the
/// next whitespace-free word. Returns the name, its offset and its length.
fn path_arg(st: &Stmt, from: usize) -> (String, usize, usize) {
    let text = &st.line.text;
    let rest = &text[from..];
    let lead = rest.len() - rest.trim_start().len();
    let start = from + lead;
    let r = &text[start..];
    if let Some(q) = r.chars().next().filter(|c| *c == '"' || *c == '\'')
        && let Some(end) = r[1..].find(q)
    {
        return (r[1..1 + end].to_string(), start + 1, end);
    }
    let end = r.find(|c: char| c.is_whitespace()).unwrap_or(r.len());
    (r[..end].to_string(), start, end)
}

fn first_word_is(text: &str, word: &str) -> bool {
    text.split_whitespace()
        .next()
        .is_some_and(|w| w.eq_ignore_ascii_case(word))
}

/// Lines strictly between `.lib SECTION` and the next `.endl`.
fn find_section(file: &SourceFile, section: &str) -> Option<(usize, usize)> {
    let start = file.lines.iter().position(|l| {
        let mut w = l.text.split_whitespace();
        w.next().is_some_and(|x| x.eq_ignore_ascii_case(".lib"))
            && w.next()
                .is_some_and(|x| x.trim_matches(['"', '\'']).eq_ignore_ascii_case(section))
            && w.next().is_none()
    })? + 1;
    let end = file.lines[start..]
        .iter()
        .position(|l| first_word_is(&l.text, ".endl"))
        .map(|p| p + start)
        .unwrap_or(file.lines.len());
    Some((start, end))
}
