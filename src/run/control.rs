//! Running a deck's `.control` blocks (ngspice's control language, the subset listed in
//! [`crate::netlist::ControlKind`]): the commands in order, each analysis on the deck
//! as altered so far, with a store of plots as ngspice keeps them.
//!
//! - **Plots.** Every analysis makes a new plot (`op1`, `tran1`, `ac1`, `dc1`; then
//!   `tran2`, ...; `linearize` makes a transient plot, `fft` a spectrum `sp1`) and makes it
//!   the current one; `setplot NAME` chooses another. A plot holds every node voltage and
//!   branch current (`v(out)`, `i(v1)`) over its scale; `let` adds vectors to the current
//!   plot, `meas` adds its result. The deck's dot analyses run only with `run`.
//! - **Vectors.** Expressions are the measurement expressions of [`crate::measure`]
//!   (complex arithmetic; `mag db ph real imag` and the `v*` forms), plus `length`,
//!   `mean`, `sum`, `vecmax`, `vecmin` and indexing `x[k]` (from 0). A vector of one point
//!   is a scalar. `ph()` is in radians, degrees under `set units=degrees`.
//! - **Changes between runs.** `alter` (an R, C or L value, a V or I source's DC value),
//!   `altermod` (a model parameter), `option`, `ic` and `save` change the deck that the
//!   next analysis elaborates.
//! - **Output.** `print`, `echo`, `meas` and `fft` print as ngspice prints (through
//!   [`RunObserver::control_output`]); `wrdata` and `write` write files relative to the
//!   working directory; `plot`/`hardcopy` draw SVG or PNG files.

use super::{
    AnalysisResult, CsvOutput, DeckReport, Plan, Redo, RunError, RunObserver, RunOptions,
    RunWarning, add_stats, run_once,
};
use crate::analysis::{Stats, TransientOptions};
use crate::elaborate::load::with_source_line;
use crate::elaborate::{ElaborateOptions, elaborate_with};
use crate::expr::{BinaryOp, Expr};
use crate::measure::signal::{Names, eval_complex};
use crate::netlist::{AlterTarget, ControlCommand, ControlKind, Deck, Directive, ElementKind};
use crate::output::cfmt::{c_e, c_g};
use crate::output::{Plot, PlotKind, RawFormat, Values, Vector};
use rustfft::num_complex::Complex64;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A value of the control language: one number or a vector over the current plot's scale.
#[derive(Clone, Debug)]
enum Val {
    Scalar(Complex64),
    Vector(Vec<Complex64>),
}

impl Val {
    fn points(&self) -> Vec<Complex64> {
        match self {
            Val::Scalar(c) => vec![*c],
            Val::Vector(v) => v.clone(),
        }
    }
}

/// One plot of the store.
struct StoredPlot {
    /// `tran1`, `ac2`, `const`, ...
    name: String,
    plot: Plot,
    /// Vectors of one point (`let` of a scalar, `meas` results), by lowercase name.
    scalars: Vec<(String, Complex64)>,
    /// A transient's TSTEP, TSTART and TSTOP (for `linearize`).
    tran: Option<(f64, f64, f64)>,
    /// The analysis result it came from (index into the report's results).
    result: Option<usize>,
}

struct Interp<'a> {
    path: &'a Path,
    /// The deck as altered so far, without its `.control` blocks and dot analyses.
    deck: Deck,
    /// The deck's dot analyses, for `run`.
    dot_analyses: Vec<Directive>,
    eo: &'a ElaborateOptions,
    opts: &'a RunOptions,
    vars: HashMap<String, Option<String>>,
    plots: Vec<StoredPlot>,
    current: usize,
    counts: HashMap<String, usize>,
    results: Vec<AnalysisResult>,
    stats: Stats,
    started: Instant,
    params: HashMap<String, f64>,
    /// The warnings given so far (each is given once).
    warned: std::collections::HashSet<String>,
    plot_files: usize,
    deck_info: Option<super::DeckInfo>,
}

/// Forwards what a run inside the interpreter reports, but not the deck summary nor the
/// operating point's table (the control block prints what it asks for).
struct Forward<'o>(&'o mut dyn RunObserver);

impl RunObserver for Forward<'_> {
    fn loaded(&mut self, deck: &super::DeckInfo) {
        // The analyses are the control block's: nothing of the deck's goes to standard
        // output but what the block prints.
        let mut d = deck.clone();
        d.analyses.clear();
        self.0.loaded(&d)
    }
    fn warning(&mut self, w: &RunWarning) {
        self.0.warning(w)
    }
    fn transient_started(&mut self, o: &TransientOptions, c: &super::CsvEstimate) {
        self.0.transient_started(o, c)
    }
    fn transient_progress(&mut self, f: f64) {
        self.0.transient_progress(f)
    }
    fn analysis_done(&mut self, r: &AnalysisResult, s: &Stats) {
        if !matches!(r, AnalysisResult::Op(_)) {
            self.0.analysis_done(r, s)
        }
    }
}

/// Runs the `.control` blocks of `deck` (read from `path`, elaborated with `eo`).
pub(super) fn run_control(
    path: &Path,
    deck: &Deck,
    eo: &ElaborateOptions,
    opts: RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<DeckReport, RunError> {
    if let CsvOutput::File(p) = &opts.csv {
        observer.warning(&RunWarning::Output(format!(
            "{} is not written: the deck's .control block writes its own data (wrdata, write); its plots go to the raw file with -r",
            p.display()
        )));
    }
    if opts.plot.is_some() {
        observer.warning(&RunWarning::Output(
            "--plot is not drawn for a .control deck (its plot and hardcopy commands draw)".into(),
        ));
    }
    let mut base = deck.clone();
    let blocks = std::mem::take(&mut base.control);
    // The deck as the block finds it: refused before anything runs when it asks for
    // something unsupported, as any deck.
    let el = elaborate_with(&base, eo).map_err(with_source_line)?;
    el.check_supported(opts.unsupported)
        .map_err(with_source_line)?;
    if !el.steps.is_empty() {
        let loc = blocks
            .first()
            .map(|b| b.loc.to_string())
            .unwrap_or_default();
        return Err(RunError::Failed(format!(
            "{loc}: a deck with .step or a .temp list and a .control block is not run (the block's analyses would each be several runs); vary with alter or altermod in the block instead"
        )));
    }
    let mut warned = std::collections::HashSet::new();
    for w in &el.warnings {
        if warned.insert(w.to_string()) {
            observer.warning(&RunWarning::Netlist(w.clone()));
        }
    }
    let (dot_analyses, kept): (Vec<Directive>, Vec<Directive>) =
        (base.body.directives).drain(..).partition(|d| {
            matches!(
                d,
                Directive::Op { .. }
                    | Directive::Tran { .. }
                    | Directive::Ac { .. }
                    | Directive::Dc { .. }
            )
        });
    base.body.directives = kept;
    let mut it = Interp {
        path,
        deck: base,
        dot_analyses,
        eo,
        opts: &opts,
        vars: HashMap::new(),
        plots: vec![StoredPlot {
            name: "const".into(),
            plot: Plot::new(&deck.title, PlotKind::Other, ""),
            scalars: Vec::new(),
            tran: None,
            result: None,
        }],
        current: 0,
        counts: HashMap::new(),
        results: Vec::new(),
        stats: Stats::default(),
        started: Instant::now(),
        params: el.params.clone(),
        warned,
        plot_files: 0,
        deck_info: None,
    };
    'blocks: for block in &blocks {
        for c in &block.commands {
            let go = it
                .command(c, observer)
                .map_err(|e| RunError::Failed(format!("{}: {}: {e}", c.loc, name_of(&c.kind))))?;
            if !go {
                break 'blocks;
            }
        }
    }
    if let Some((raw, format)) = &opts.raw {
        let io = |e: std::io::Error| format!("cannot write {}: {e}", raw.display());
        let mut w = std::io::BufWriter::new(std::fs::File::create(raw).map_err(io)?);
        for p in it.plots.iter().filter(|p| p.result.is_some()) {
            crate::output::write_plot(&mut w, &raw_layout(p.plot.clone()), *format).map_err(io)?;
        }
        w.flush().map_err(io)?;
    }
    let deck_info = it.deck_info.clone().unwrap_or_else(|| super::DeckInfo {
        path: path.to_path_buf(),
        title: deck.title.clone(),
        unknowns: 0,
        vectors: Vec::new(),
        analyses: Vec::new(),
    });
    Ok(DeckReport {
        deck: deck_info,
        results: it.results,
        stats: it.stats,
        steps: Vec::new(),
    })
}

/// The command's name, for messages.
fn name_of(k: &ControlKind) -> &'static str {
    match k {
        ControlKind::Op => "op",
        ControlKind::Tran { .. } => "tran",
        ControlKind::Ac(_) => "ac",
        ControlKind::Dc(_) => "dc",
        ControlKind::Run => "run",
        ControlKind::Ic(_) => "ic",
        ControlKind::Save(_) => "save",
        ControlKind::Set(_) => "set",
        ControlKind::Option(_) => "option",
        ControlKind::Wrdata { .. } => "wrdata",
        ControlKind::Write { .. } => "write",
        ControlKind::Print(_) => "print",
        ControlKind::Meas(_) => "meas",
        ControlKind::Let { .. } => "let",
        ControlKind::Linearize(_) => "linearize",
        ControlKind::Fft(_) => "fft",
        ControlKind::Plot { .. } => "plot",
        ControlKind::Echo(_) => "echo",
        ControlKind::Rusage(_) => "rusage",
        ControlKind::Quit => "quit",
        ControlKind::Alter { .. } => "alter",
        ControlKind::Altermod { .. } => "altermod",
        ControlKind::Unset(_) => "unset",
        ControlKind::Setplot(_) => "setplot",
        ControlKind::Show { .. } => "show",
    }
}

/// The names an expression sees besides the plot's vectors: the plot's scalars, then the
/// `const` plot's, then the deck's parameters; and the temporaries of one evaluation.
struct Scope<'a> {
    scalars: &'a [(String, Complex64)],
    consts: &'a [(String, Complex64)],
    params: &'a HashMap<String, f64>,
    temps: &'a [Complex64],
}

const TEMP: &str = "\u{1}t";

impl Scope<'_> {
    fn find(&self, name: &str) -> Option<Complex64> {
        if let Some(k) = name.strip_prefix(TEMP) {
            return k
                .parse::<usize>()
                .ok()
                .and_then(|k| self.temps.get(k).copied());
        }
        (self.scalars.iter().chain(self.consts))
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
            .or_else(|| self.params.get(name).map(|&v| Complex64::new(v, 0.0)))
    }
}

impl Names for Scope<'_> {
    fn scalar(&self, name: &str) -> Option<Result<f64, String>> {
        self.find(name).map(|v| Ok(v.re))
    }
    fn complex(&self, name: &str) -> Option<Complex64> {
        self.find(name)
    }
}

/// C's `%.{d}e` with ngspice's `print` rule: one digit fewer for a negative number.
fn print_number(v: f64, digits: usize) -> String {
    if v < 0.0 {
        c_e(v, digits.saturating_sub(1))
    } else {
        c_e(v, digits)
    }
}

impl Interp<'_> {
    fn var(&self, name: &str) -> Option<&str> {
        self.vars.get(name).map(|v| v.as_deref().unwrap_or(""))
    }

    fn numdgt(&self, default: usize) -> usize {
        self.var("numdgt")
            .and_then(|v| v.parse::<usize>().ok())
            .filter(|&d| (1..=17).contains(&d))
            .unwrap_or(default)
    }

    fn out(&self, observer: &mut dyn RunObserver, text: &str) {
        observer.control_output(text);
    }

    /// Runs one command; `false` after `quit`.
    fn command(
        &mut self,
        c: &ControlCommand,
        observer: &mut dyn RunObserver,
    ) -> Result<bool, String> {
        let loc = c.loc.clone();
        match &c.kind {
            ControlKind::Op => self.analyse(Directive::Op { loc }, observer)?,
            ControlKind::Tran {
                tstep,
                tstop,
                tstart,
                tmax,
                uic,
            } => self.analyse(
                Directive::Tran {
                    tstep: tstep.clone(),
                    tstop: tstop.clone(),
                    tstart: tstart.clone(),
                    tmax: tmax.clone(),
                    uic: *uic,
                    loc,
                },
                observer,
            )?,
            ControlKind::Ac(sweep) => self.analyse(
                Directive::Ac {
                    sweep: sweep.clone(),
                    loc,
                },
                observer,
            )?,
            ControlKind::Dc(sweeps) => self.analyse(
                Directive::Dc {
                    sweeps: sweeps.clone(),
                    loc,
                },
                observer,
            )?,
            ControlKind::Run => {
                if self.dot_analyses.is_empty() {
                    return Err(
                        "the deck has no analysis line (.op, .tran, .ac, .dc) to run".into(),
                    );
                }
                for d in self.dot_analyses.clone() {
                    self.analyse(d, observer)?;
                }
            }
            ControlKind::Ic(items) => self.deck.body.directives.push(Directive::Ic {
                items: items.clone(),
                loc,
            }),
            ControlKind::Save(vectors) => self.deck.body.directives.push(Directive::Save {
                vectors: vectors.clone(),
                loc,
            }),
            ControlKind::Option(items) => self.deck.body.directives.push(Directive::Options {
                items: items.clone(),
                loc,
            }),
            ControlKind::Set(items) => {
                for (k, v) in items {
                    self.vars.insert(k.clone(), v.clone());
                }
            }
            ControlKind::Unset(names) => {
                for n in names {
                    self.vars.remove(n);
                }
            }
            ControlKind::Setplot(name) => {
                let Some(k) = self.plots.iter().position(|p| &p.name == name) else {
                    let names: Vec<&str> = self.plots.iter().map(|p| p.name.as_str()).collect();
                    return Err(format!(
                        "no plot '{name}' (the plots: {})",
                        names.join(", ")
                    ));
                };
                self.current = k;
            }
            ControlKind::Print(exprs) => self.print(&c.texts, exprs, observer)?,
            ControlKind::Wrdata { file, vectors } => self.wrdata(file, &c.texts, vectors)?,
            ControlKind::Write { file, vectors } => {
                self.write(file.as_deref(), &c.texts, vectors)?
            }
            ControlKind::Let { name, value } => self.let_(name, value)?,
            ControlKind::Meas(m) => self.meas(m, observer)?,
            ControlKind::Linearize(names) => self.linearize(names)?,
            ControlKind::Fft(names) => self.fft(names, observer)?,
            ControlKind::Plot { file, vectors, vs } => {
                self.plot(file.as_deref(), &c.texts, vectors, vs.as_ref(), observer)?
            }
            ControlKind::Echo(text) => {
                let line = self.substitute(text)?;
                self.out(observer, &format!("{line}\n"));
            }
            ControlKind::Rusage(_) => {
                let s = &self.stats;
                let text = format!(
                    "Total elapsed time (seconds) = {:.3}\nNewton iterations = {}\nAccepted time points = {}\nRejected time points = {}\nLU factorisations = {}\n",
                    self.started.elapsed().as_secs_f64(),
                    s.newton_iterations,
                    s.accepted_steps,
                    s.rejected_steps,
                    s.factorisations
                );
                self.out(observer, &text);
            }
            ControlKind::Quit => return Ok(false),
            ControlKind::Alter { target, value } => self.alter(target, value)?,
            ControlKind::Altermod { model, params } => self.altermod(model, params)?,
            ControlKind::Show { element, params } => self.show(element, params, observer)?,
        }
        Ok(true)
    }

    /// Elaborates the deck as altered with the one analysis `d`, runs it and stores its
    /// plot as the current one.
    fn analyse(&mut self, d: Directive, observer: &mut dyn RunObserver) -> Result<(), String> {
        let mut deck = self.deck.clone();
        deck.body.directives.push(d);
        let el = elaborate_with(&deck, self.eo)
            .map_err(with_source_line)
            .map_err(|e| e.to_string())?;
        el.check_supported(self.opts.unsupported)
            .map_err(with_source_line)
            .map_err(|e| e.to_string())?;
        for w in &el.warnings {
            if self.warned.insert(w.to_string()) {
                observer.warning(&RunWarning::Netlist(w.clone()));
            }
        }
        self.params = el.params.clone();
        let tran = el.analyses.iter().find_map(|a| match a {
            crate::elaborate::AnalysisRequest::Tran(t) => Some((t.tstep, t.tstart, t.tstop)),
            _ => None,
        });
        let redo = Redo {
            deck: &deck,
            eo: self.eo,
        };
        let run_opts = RunOptions {
            unsupported: self.opts.unsupported,
            max_memory: self.opts.max_memory,
            cancel: self.opts.cancel.clone(),
            ..RunOptions::default()
        };
        let plan = Plan {
            csv: CsvOutput::None,
            per_analysis: Vec::new(),
            keep_plots: true,
        };
        let ran = run_once(
            self.path,
            &redo,
            el,
            plan,
            &run_opts,
            &mut Forward(observer),
        )
        .map_err(|e| e.to_string())?;
        add_stats(&mut self.stats, &ran.report.stats);
        self.deck_info = Some(ran.report.deck.clone());
        for r in ran.report.results {
            let (kind, plot) = match &r {
                AnalysisResult::Op(o) => {
                    let mut p = Plot::new(&ran.report.deck.title, PlotKind::Op, "");
                    p.scale = vec![0.0];
                    for (n, v) in &o.values {
                        let unit = if n.starts_with("i(") {
                            "current"
                        } else {
                            "voltage"
                        };
                        p = p.with_real(n, unit, vec![*v]);
                    }
                    ("op", Some(p))
                }
                AnalysisResult::Tran(t) => ("tran", t.data.clone()),
                AnalysisResult::Ac(a) => ("ac", a.data.clone()),
                AnalysisResult::Dc(d) => ("dc", d.data.clone()),
            };
            self.results.push(r);
            if let Some(p) = plot {
                let index = self.results.len() - 1;
                self.push_plot(kind, p, tran.filter(|_| kind == "tran"), Some(index));
            }
        }
        if let Some(e) = ran.error {
            return Err(e.to_string());
        }
        Ok(())
    }

    fn push_plot(
        &mut self,
        kind: &str,
        plot: Plot,
        tran: Option<(f64, f64, f64)>,
        result: Option<usize>,
    ) {
        let n = self.counts.entry(kind.to_string()).or_insert(0);
        *n += 1;
        self.plots.push(StoredPlot {
            name: format!("{kind}{n}"),
            plot,
            scalars: Vec::new(),
            tran,
            result,
        });
        self.current = self.plots.len() - 1;
    }

    /// Evaluates `e` on the current plot.
    fn eval(&self, e: &Expr) -> Result<Val, String> {
        let mut temps = Vec::new();
        let e = self.prepare(e, &mut temps, 0)?;
        let cur = &self.plots[self.current];
        let scope = Scope {
            scalars: &cur.scalars,
            consts: &self.plots[0].scalars,
            params: &self.params,
            temps: &temps,
        };
        let (v, points) = eval_complex(&e, &cur.plot, &scope)?;
        Ok(if points {
            Val::Vector(v)
        } else {
            Val::Scalar(v[0])
        })
    }

    /// `e` with its indexing and reductions evaluated into temporaries, and `ph()` in
    /// degrees under `set units=degrees`.
    fn prepare(&self, e: &Expr, temps: &mut Vec<Complex64>, depth: usize) -> Result<Expr, String> {
        if depth > 200 {
            return Err("expression nested too deeply".into());
        }
        let d = depth + 1;
        let temp = |v: Complex64, temps: &mut Vec<Complex64>| {
            temps.push(v);
            Expr::Ident(format!("{TEMP}{}", temps.len() - 1))
        };
        Ok(match e {
            Expr::Call(f, args) if f == crate::netlist::CONTROL_INDEX => {
                let base = self.eval(&args[0])?.points();
                let k = match self.eval(&args[1])? {
                    Val::Scalar(k) => k.re,
                    Val::Vector(_) => return Err("an index must be a number".into()),
                };
                let i = k.round();
                if !(i >= 0.0 && (i as usize) < base.len()) {
                    return Err(format!(
                        "index {k} is out of range (the vector has {} points, indices 0 to {})",
                        base.len(),
                        base.len().saturating_sub(1)
                    ));
                }
                temp(base[i as usize], temps)
            }
            Expr::Call(f, args) if crate::netlist::VECTOR_REDUCTIONS.contains(&f.as_str()) => {
                let [a] = args.as_slice() else {
                    return Err(format!("{f}() takes one vector"));
                };
                let v = self.eval(a)?.points();
                let n = v.len() as f64;
                let r = match f.as_str() {
                    "length" => Complex64::new(n, 0.0),
                    "sum" => v.iter().sum(),
                    "mean" => v.iter().sum::<Complex64>() / n,
                    "vecmax" => {
                        Complex64::new(v.iter().map(|z| z.re).fold(f64::NAN, f64::max), 0.0)
                    }
                    _ => Complex64::new(v.iter().map(|z| z.re).fold(f64::NAN, f64::min), 0.0),
                };
                temp(r, temps)
            }
            Expr::Call(f, args) => {
                let args = (args.iter())
                    .map(|a| self.prepare(a, temps, d))
                    .collect::<Result<Vec<_>, _>>()?;
                let call = Expr::Call(f.clone(), args);
                if matches!(f.as_str(), "ph" | "phase") && self.var("units") == Some("degrees") {
                    Expr::Binary(
                        BinaryOp::Mul,
                        Box::new(call),
                        Box::new(Expr::Number(180.0 / std::f64::consts::PI)),
                    )
                } else {
                    call
                }
            }
            Expr::Unary(op, a) => Expr::Unary(*op, Box::new(self.prepare(a, temps, d)?)),
            Expr::Binary(op, a, b) => Expr::Binary(
                *op,
                Box::new(self.prepare(a, temps, d)?),
                Box::new(self.prepare(b, temps, d)?),
            ),
            Expr::Ternary(c, a, b) => Expr::Ternary(
                Box::new(self.prepare(c, temps, d)?),
                Box::new(self.prepare(a, temps, d)?),
                Box::new(self.prepare(b, temps, d)?),
            ),
            other => other.clone(),
        })
    }

    /// The values of `exprs` (texts `texts`), `all` expanded to every vector.
    fn values(&self, texts: &[String], exprs: &[Expr]) -> Result<Vec<(String, Val)>, String> {
        let mut out = Vec::new();
        for (t, e) in texts.iter().zip(exprs) {
            if matches!(e, Expr::Ident(n) if n == "all") {
                let p = &self.plots[self.current];
                for v in &p.plot.vectors {
                    out.push((v.name.clone(), Val::Vector(points_of(&v.values))));
                }
                for (n, v) in &p.scalars {
                    out.push((n.clone(), Val::Scalar(*v)));
                }
                continue;
            }
            out.push((t.clone(), self.eval(e)?));
        }
        Ok(out)
    }

    fn print(
        &self,
        texts: &[String],
        exprs: &[Expr],
        observer: &mut dyn RunObserver,
    ) -> Result<(), String> {
        let values = self.values(texts, exprs)?;
        let digits = self.numdgt(6);
        let num = |z: Complex64| {
            if z.im == 0.0 {
                print_number(z.re, digits)
            } else {
                format!(
                    "{},\t{}",
                    print_number(z.re, digits),
                    print_number(z.im, digits)
                )
            }
        };
        let mut text = String::new();
        let (scalars, vectors): (Vec<_>, Vec<_>) = values.into_iter().partition(|(_, v)| {
            matches!(v, Val::Scalar(_)) || matches!(v, Val::Vector(p) if p.len() == 1)
        });
        for (n, v) in &scalars {
            text.push_str(&format!("{n} = {}\n", num(v.points()[0])));
        }
        if !vectors.is_empty() {
            let p = &self.plots[self.current].plot;
            let rule = "-".repeat(80);
            let scale_name = match p.kind {
                PlotKind::Tran => "time".to_string(),
                PlotKind::Ac => "frequency".to_string(),
                _ => p.scale_name.clone(),
            };
            let pages: Vec<&[(String, Val)]> = vectors.chunks(2).collect();
            for (k, page) in pages.iter().enumerate() {
                text.push_str(&format!("    {}\n{rule}\n", p.title));
                let mut head = format!("{:<8}{:<16}", "Index", scale_name);
                for (n, _) in page.iter() {
                    head.push_str(&format!("{n:<16}"));
                }
                text.push_str(head.trim_end());
                text.push_str(&format!("\n{rule}\n"));
                for (i, x) in p.scale.iter().enumerate() {
                    let mut row = format!("{i}\t{}", print_number(*x, digits));
                    for (_, v) in page.iter() {
                        let pts = v.points();
                        let z = pts.get(i).copied().unwrap_or(Complex64::new(f64::NAN, 0.0));
                        row.push('\t');
                        row.push_str(&num(z));
                    }
                    text.push_str(&row);
                    text.push('\n');
                }
                if k + 1 < pages.len() {
                    text.push_str("\u{c}\n");
                }
            }
        }
        self.out(observer, &text);
        Ok(())
    }

    /// `wrdata`: columns `scale value` per vector (`re im` for a complex one), one
    /// scale column only under `set wr_singlescale`, a line of names under `set
    /// wr_vecnames`; each number C's `% .Ne` and a blank (N = numdgt, 15 by default).
    fn wrdata(&self, file: &str, texts: &[String], exprs: &[Expr]) -> Result<(), String> {
        let values = self.values(texts, exprs)?;
        let p = &self.plots[self.current].plot;
        let single = self.var("wr_singlescale").is_some();
        let names = self.var("wr_vecnames").is_some();
        let digits = self.numdgt(15);
        let n = p.scale.len().max(1);
        let scale_name = match p.kind {
            PlotKind::Tran => "time".to_string(),
            PlotKind::Ac => "frequency".to_string(),
            _ => p.scale_name.clone(),
        };
        let cols: Vec<(String, Vec<Complex64>)> = values
            .into_iter()
            .map(|(name, v)| {
                let pts = v.points();
                let pts = if pts.len() == 1 { vec![pts[0]; n] } else { pts };
                (name, pts)
            })
            .collect();
        if let Some((name, c)) = cols.iter().find(|(_, c)| c.len() != n) {
            return Err(format!(
                "{name} has {} points, the plot's scale {n}",
                c.len()
            ));
        }
        let complex: Vec<bool> = cols
            .iter()
            .map(|(_, c)| c.iter().any(|z| z.im != 0.0))
            .collect();
        let field = |s: &str| format!(" {s:<22}");
        let number = |x: f64| {
            let s = c_e(x, digits);
            if x < 0.0 {
                format!("{s} ")
            } else {
                format!(" {s} ")
            }
        };
        let mut text = String::new();
        if names {
            for (k, (name, _)) in cols.iter().enumerate() {
                if k == 0 || !single {
                    text.push_str(&field(&scale_name));
                }
                text.push_str(&field(name));
                if complex[k] {
                    text.push_str(&field(name));
                }
            }
            text.push('\n');
        }
        for i in 0..n {
            let x = p.scale.get(i).copied().unwrap_or(0.0);
            for (k, (_, c)) in cols.iter().enumerate() {
                if k == 0 || !single {
                    text.push_str(&number(x));
                }
                text.push_str(&number(c[i].re));
                if complex[k] {
                    text.push_str(&number(c[i].im));
                }
            }
            text.push('\n');
        }
        std::fs::write(file, text).map_err(|e| format!("cannot write {file}: {e}"))
    }

    /// `write`: the current plot (or the vectors given) as a raw file, binary unless
    /// `set filetype=ascii`.
    fn write(&self, file: Option<&str>, texts: &[String], exprs: &[Expr]) -> Result<(), String> {
        let file = file.unwrap_or("rawspice.raw");
        let cur = &self.plots[self.current];
        let mut plot = cur.plot.clone();
        if cur.result.is_none() && plot.scale.is_empty() {
            return Err("there is no plot to write yet (run an analysis first)".into());
        }
        if !exprs.is_empty() {
            plot.vectors.clear();
            for (name, v) in self.values(texts, exprs)? {
                let pts = v.points();
                let pts = if pts.len() == 1 {
                    vec![pts[0]; plot.scale.len()]
                } else {
                    pts
                };
                plot.vectors.push(vector(&name, pts));
            }
        }
        let plot = raw_layout(plot);
        let format = match self.var("filetype") {
            Some(f) if f.eq_ignore_ascii_case("ascii") => RawFormat::Ascii,
            _ => RawFormat::Binary,
        };
        let append = self.var("appendwrite").is_some();
        let f = std::fs::OpenOptions::new()
            .create(true)
            .write(true)
            .append(append)
            .truncate(!append)
            .open(file)
            .map_err(|e| format!("cannot write {file}: {e}"))?;
        let mut w = std::io::BufWriter::new(f);
        crate::output::write_plot(&mut w, &plot, format)
            .and_then(|_| w.flush())
            .map_err(|e| format!("cannot write {file}: {e}"))
    }

    fn let_(&mut self, name: &str, value: &Expr) -> Result<(), String> {
        let v = self.eval(value)?;
        let cur = &mut self.plots[self.current];
        cur.plot.vectors.retain(|x| x.name != name);
        cur.scalars.retain(|(x, _)| x != name);
        match v {
            Val::Scalar(z) => cur.scalars.push((name.to_string(), z)),
            Val::Vector(p) if p.len() == cur.plot.scale.len() => {
                cur.plot.vectors.push(vector(name, p))
            }
            Val::Vector(p) => {
                return Err(format!(
                    "{name}: the value has {} points, the current plot {} has {}",
                    p.len(),
                    cur.name,
                    cur.plot.scale.len()
                ));
            }
        }
        Ok(())
    }

    fn meas(
        &mut self,
        m: &crate::netlist::Measure,
        observer: &mut dyn RunObserver,
    ) -> Result<(), String> {
        let cur = &self.plots[self.current];
        if !crate::measure::applies(m, cur.plot.kind) {
            return Err(format!(
                "'{}' measures {}, the current plot {} is {}",
                m.name,
                m.analysis.map_or("an analysis", |a| match a {
                    crate::netlist::MeasAnalysis::Tran => "a transient",
                    crate::netlist::MeasAnalysis::Ac => "an .ac",
                    crate::netlist::MeasAnalysis::Dc => "a .dc",
                }),
                cur.name,
                cur.plot.kind.plot_name()
            ));
        }
        let scope = Scope {
            scalars: &cur.scalars,
            consts: &self.plots[0].scalars,
            params: &self.params,
            temps: &[],
        };
        let lookup = |n: &str| scope.find(n).map(|z| z.re);
        let results = crate::measure::measure_plot(std::slice::from_ref(m), &cur.plot, &lookup);
        let result_index = cur.result;
        for r in results {
            match &r.outcome {
                Ok(v) => {
                    // The meas command prints WHEN and PARAM results with 7 digits (the
                    // .meas line with 6).
                    let line = match v {
                        crate::measure::Measured::When { at: x }
                        | crate::measure::Measured::Param { value: x } => {
                            let s = c_e(*x, 6);
                            let pad = if *x < 0.0 { " " } else { "  " };
                            format!("{:<20}={pad}{s}", r.name)
                        }
                        _ => crate::measure::report::line(&r),
                    };
                    self.out(observer, &format!("{line}\n"));
                    let value = Complex64::new(v.value(), 0.0);
                    let cur = &mut self.plots[self.current];
                    cur.scalars.retain(|(x, _)| x != &r.name);
                    cur.scalars.push((r.name.clone(), value));
                }
                Err(e) => {
                    observer.warning(&RunWarning::Output(format!(
                        "{}: meas {} failed: {e}",
                        m.loc, r.name
                    )));
                }
            }
            // The result joins its analysis's, so that a failed one sets the exit code.
            if let Some(k) = result_index {
                match &mut self.results[k] {
                    AnalysisResult::Tran(t) => t.measures.push(r),
                    AnalysisResult::Ac(a) => a.measures.push(r),
                    AnalysisResult::Dc(d) => d.measures.push(r),
                    AnalysisResult::Op(_) => {}
                }
            }
        }
        Ok(())
    }

    /// `linearize`: the current transient resampled on TSTART, TSTART + TSTEP, ..., TSTOP
    /// by linear interpolation, as a new transient plot.
    fn linearize(&mut self, names: &[String]) -> Result<(), String> {
        let cur = &self.plots[self.current];
        let Some((tstep, tstart, tstop)) = cur.tran else {
            return Err(format!("the current plot {} is not a transient", cur.name));
        };
        let p = &cur.plot;
        if p.scale.len() < 2 {
            return Err("the transient has fewer than 2 points".into());
        }
        let n = ((tstop - tstart) / tstep + 1.5).floor().max(1.0) as usize;
        if n > 100_000_000 {
            return Err(format!("{n} points are too many"));
        }
        let grid: Vec<f64> = (0..n).map(|k| tstart + k as f64 * tstep).collect();
        let chosen: Vec<&Vector> = if names.is_empty() {
            p.vectors.iter().collect()
        } else {
            let mut v = Vec::new();
            for name in names {
                let found = p.vector(name).or_else(|| {
                    // `v(a)` for a node vector is also found as `a`.
                    p.vector(&format!("v({name})"))
                });
                match found {
                    Some(x) => v.push(x),
                    None => return Err(format!("no vector {name} in {}", cur.name)),
                }
            }
            v
        };
        let mut out = Plot::new(&p.title, PlotKind::Tran, "time");
        out.scale = grid.clone();
        for v in chosen {
            let ys = v.values.real();
            let mut j = 0;
            let mut col = Vec::with_capacity(n);
            for &t in &grid {
                while j + 2 < p.scale.len() && p.scale[j + 1] < t {
                    j += 1;
                }
                let (t0, t1) = (p.scale[j], p.scale[j + 1]);
                let a = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
                col.push(ys[j] + a * (ys[j + 1] - ys[j]));
            }
            out = out.with_real(&v.name, &v.unit, col);
        }
        let result = cur.result;
        self.push_plot("tran", out, Some((tstep, tstart, tstop)), result);
        Ok(())
    }

    /// `fft`: the spectrum of the current transient's vectors as a new plot `spN`, scale
    /// `frequency` k/span (span = last time − first time), k = 0 … N/2 for N the number of
    /// points padded to a power of two; each bin (2/n)·Σ w(t)·x(t)·e^(−2πjki/N) with n the
    /// points given and w the window of `set specwindow` (hanning by default:
    /// 1 − cos(2π(t − t_last)/span)).
    fn fft(&mut self, names: &[String], observer: &mut dyn RunObserver) -> Result<(), String> {
        let cur = &self.plots[self.current];
        if cur.plot.kind != PlotKind::Tran {
            return Err(format!("the current plot {} is not a transient", cur.name));
        }
        let p = &cur.plot;
        let n = p.scale.len();
        if n < 2 {
            return Err("the transient has fewer than 2 points".into());
        }
        let (t0, t1) = (p.scale[0], p.scale[n - 1]);
        let span = t1 - t0;
        let window = self.var("specwindow").unwrap_or("hanning").to_lowercase();
        let w: Vec<f64> = match window.as_str() {
            "none" | "rectangular" => vec![1.0; n],
            "hanning" | "hann" | "cosine" => (p.scale.iter())
                .map(|t| 1.0 - (2.0 * std::f64::consts::PI * (t - t1) / span).cos())
                .collect(),
            "hamming" => (p.scale.iter())
                .map(|t| {
                    (0.54 - 0.46 * (2.0 * std::f64::consts::PI * (t - t1) / span).cos()) / 0.54
                })
                .collect(),
            other => {
                return Err(format!(
                    "specwindow '{other}' is not supported (none, rectangular, hanning, hamming)"
                ));
            }
        };
        let padded = n.next_power_of_two();
        let bins = padded / 2 + 1;
        self.out(
            observer,
            &format!(
                "FFT: Time span: {} s, input length: {n}, zero padding: {}\nFFT: Frequency resolution: {} Hz, output length: {bins}\n",
                c_g(span, 6),
                padded - n,
                c_g(1.0 / span, 6)
            ),
        );
        let mut planner = rustfft::FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(padded);
        let mut out = Plot::new(&p.title, PlotKind::Ac, "frequency");
        out.name = "Spectrum".into();
        out.scale = (0..bins).map(|k| k as f64 / span).collect();
        let chosen: Vec<&Vector> = if names.is_empty() {
            p.vectors.iter().collect()
        } else {
            let mut v = Vec::new();
            for name in names {
                match p.vector(name).or_else(|| p.vector(&format!("v({name})"))) {
                    Some(x) => v.push(x),
                    None => return Err(format!("no vector {name} in {}", cur.name)),
                }
            }
            v
        };
        for v in chosen {
            let ys = v.values.real();
            let mut buf: Vec<Complex64> = (0..padded)
                .map(|i| Complex64::new(if i < n { ys[i] * w[i] } else { 0.0 }, 0.0))
                .collect();
            fft.process(&mut buf);
            let scale = 2.0 / n as f64;
            let spec: Vec<Complex64> = buf[..bins].iter().map(|z| z * scale).collect();
            out = out.with_complex(&v.name, &v.unit, spec);
        }
        let result = cur.result;
        self.push_plot("sp", out, None, result);
        Ok(())
    }

    fn plot(
        &mut self,
        file: Option<&str>,
        texts: &[String],
        exprs: &[Expr],
        vs: Option<&Expr>,
        observer: &mut dyn RunObserver,
    ) -> Result<(), String> {
        let values = self.values(texts, exprs)?;
        let p = &self.plots[self.current].plot;
        let x: Vec<f64> = match vs {
            Some(e) => self.eval(e)?.points().iter().map(|z| z.re).collect(),
            None => p.scale.clone(),
        };
        let ys: Vec<(String, Vec<f64>)> = values
            .into_iter()
            .map(|(n, v)| {
                let pts = v.points();
                let real = pts.iter().all(|z| z.im == 0.0);
                let col = pts
                    .iter()
                    .map(|z| if real { z.re } else { z.norm() })
                    .collect();
                (n, col)
            })
            .collect();
        if let Some((n, _)) = ys.iter().find(|(_, c)| c.len() != x.len()) {
            return Err(format!(
                "{n} does not have as many points as the abscissa ({})",
                x.len()
            ));
        }
        let path: PathBuf = match file {
            Some(f) => PathBuf::from(f),
            None => {
                self.plot_files += 1;
                let stem = self.path.file_stem().unwrap_or_default().to_string_lossy();
                PathBuf::from(format!("{stem}.plot{}.svg", self.plot_files))
            }
        };
        let series: Vec<(&str, &[f64])> =
            ys.iter().map(|(n, c)| (n.as_str(), c.as_slice())).collect();
        let x_label = match vs {
            Some(_) => None,
            None => Some(p.scale_name.as_str()),
        };
        crate::plot::waveforms(
            &path,
            &p.title,
            &x,
            &series,
            x_label,
            None,
            &crate::plot::PlotOptions::default(),
        )
        .map_err(|e| e.to_string())?;
        observer.warning(&RunWarning::Output(format!(
            "plot: wrote {}",
            path.display()
        )));
        Ok(())
    }

    /// `echo`'s text: quotes removed, `$name` a variable's value, `$&name` a vector's
    /// (C's `%g`).
    fn substitute(&self, text: &str) -> Result<String, String> {
        let text: String = text.chars().filter(|&c| c != '"').collect();
        let mut out = String::new();
        let mut rest = text.as_str();
        while let Some(k) = rest.find('$') {
            out.push_str(&rest[..k]);
            rest = &rest[k + 1..];
            let vector = rest.starts_with('&');
            if vector {
                rest = &rest[1..];
            }
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || "_.()#[]".contains(c)))
                .unwrap_or(rest.len());
            let name = rest[..end].to_lowercase();
            rest = &rest[end..];
            if vector {
                let e = Expr::Ident(name.clone());
                let v = match self.eval(&e) {
                    Ok(v) => v,
                    Err(_) => return Err(format!("no vector '{name}' for $&{name}")),
                };
                let s: Vec<String> = v.points().iter().map(|z| c_g(z.re, 6)).collect();
                out.push_str(&s.join(" "));
            } else {
                match self.var(&name) {
                    Some(v) => out.push_str(v),
                    None => {
                        return Err(format!("no variable '{name}' for ${name} (set {name}=...)"));
                    }
                }
            }
        }
        out.push_str(rest);
        Ok(out)
    }

    fn constant(&self, e: &Expr) -> Result<f64, String> {
        match self.eval(e)? {
            Val::Scalar(z) if z.im == 0.0 && z.re.is_finite() => Ok(z.re),
            _ => Err("the value must be one real number".into()),
        }
    }

    fn alter(&mut self, target: &AlterTarget, value: &Expr) -> Result<(), String> {
        let AlterTarget::Element { element, param } = target;
        let v = Expr::Number(self.constant(value)?);
        let Some(el) = self
            .deck
            .body
            .elements
            .iter_mut()
            .find(|e| &e.name == element)
        else {
            return Err(format!("no top-level element '{element}'"));
        };
        let p = param.as_deref();
        let done = match (&mut el.kind, p) {
            (ElementKind::Resistor { value, .. }, None | Some("resistance" | "r")) => {
                *value = Some(v);
                true
            }
            (ElementKind::Capacitor { value, .. }, None | Some("capacitance" | "c")) => {
                *value = v;
                true
            }
            (ElementKind::Inductor { value, .. }, None | Some("inductance" | "l")) => {
                *value = v;
                true
            }
            (
                ElementKind::VoltageSource { source, .. }
                | ElementKind::CurrentSource { source, .. },
                None | Some("dc"),
            ) => {
                source.dc = Some(v);
                true
            }
            _ => false,
        };
        if !done {
            return Err(format!(
                "{} of '{element}' cannot be altered (alter changes an R, C or L value and a V or I source's dc)",
                p.map_or("the value".to_string(), |p| format!("parameter '{p}'"))
            ));
        }
        Ok(())
    }

    fn altermod(&mut self, model: &str, params: &[(String, Expr)]) -> Result<(), String> {
        let values = (params.iter())
            .map(|(k, e)| Ok((k.clone(), self.constant(e)?)))
            .collect::<Result<Vec<_>, String>>()?;
        let Some(m) = self.deck.body.models.iter_mut().find(|m| m.name == model) else {
            return Err(format!("no top-level .model '{model}'"));
        };
        for (k, v) in values {
            match m.params.iter_mut().find(|(p, _)| *p == k) {
                Some((_, e)) => *e = Expr::Number(v),
                None => m.params.push((k, Expr::Number(v))),
            }
        }
        Ok(())
    }

    /// `show`: an R, C or L value, a source's dc, as ngspice's table.
    fn show(
        &self,
        element: &str,
        params: &[String],
        observer: &mut dyn RunObserver,
    ) -> Result<(), String> {
        let Some(el) = self.deck.body.elements.iter().find(|e| e.name == element) else {
            return Err(format!("no top-level element '{element}'"));
        };
        let (kind, model, name, value) = match &el.kind {
            ElementKind::Resistor { value, .. } => (
                "Resistor: Simple linear resistor",
                "R",
                "resistance",
                value.clone(),
            ),
            ElementKind::Capacitor { value, .. } => (
                "Capacitor: Fixed capacitor",
                "C",
                "capacitance",
                Some(value.clone()),
            ),
            ElementKind::Inductor { value, .. } => (
                "Inductor: Inductors",
                "L",
                "inductance",
                Some(value.clone()),
            ),
            ElementKind::VoltageSource { source, .. } => (
                "Vsource: Independent voltage source",
                "V",
                "dc",
                source.dc.clone(),
            ),
            ElementKind::CurrentSource { source, .. } => (
                "Isource: Independent current source",
                "I",
                "dc",
                source.dc.clone(),
            ),
            _ => {
                return Err(format!(
                    "show reads R, C, L, V and I elements, not '{element}'"
                ));
            }
        };
        if let Some(p) = params.iter().find(|p| p.as_str() != name) {
            return Err(format!(
                "'{element}' has no parameter '{p}' that show reads ({name})"
            ));
        }
        let v = match value {
            Some(e) => self.constant(&e)?,
            None => 0.0,
        };
        let text = format!(
            " {kind}\n{:>11}{:>22}\n{:>11}{:>22}\n{:>11}{:>22}\n\n",
            "device",
            element,
            "model",
            model,
            name,
            c_g(v, 6)
        );
        self.out(observer, &text);
        Ok(())
    }
}

/// `plot` as a raw file holds it: an operating point has no scale, its first vector
/// stands in the scale's place (ngspice's layout).
fn raw_layout(mut plot: Plot) -> Plot {
    if plot.kind == PlotKind::Op && !plot.vectors.is_empty() {
        let first = plot.vectors.remove(0);
        plot.scale_name = first.name;
        plot.scale_unit = first.unit;
        plot.scale = first.values.real();
    }
    plot
}

fn points_of(v: &Values) -> Vec<Complex64> {
    match v {
        Values::Real(r) => r.iter().map(|&x| Complex64::new(x, 0.0)).collect(),
        Values::Complex(c) => c.clone(),
    }
}

/// A vector named `name`, real when every point is.
fn vector(name: &str, pts: Vec<Complex64>) -> Vector {
    let values = if pts.iter().all(|z| z.im == 0.0) {
        Values::Real(pts.iter().map(|z| z.re).collect())
    } else {
        Values::Complex(pts)
    };
    let unit = if name.starts_with("v(") {
        "voltage"
    } else if name.starts_with("i(") {
        "current"
    } else {
        "notype"
    };
    Vector {
        name: name.to_string(),
        unit: unit.to_string(),
        values,
    }
}
