//! `resona mc`: Monte Carlo and worst-case tolerance analysis of a netlist.

use super::run::include_dirs;
use super::{Jobs, UnitTimeout, usage};
use rayon::prelude::*;
use resona::analysis::Cancel;
use resona::elaborate::ElaborateOptions;
use resona::elaborate::tolerance::{Draws, KindTolerance, PassiveKind};
use resona::expr::tolerance::Spread;
use resona::fresp::{Direction, parse_range};
use resona::mc::measure::parse_measure;
use resona::mc::stats::{Assertion, summarize};
use resona::mc::worst::Plan;
use resona::mc::{Analysis, Campaign, FrespSetup, Outcome};
use resona::netlist::{ParseOptions, parse_file};
use resona::output::format_number;
use resona::progress::Progress;
use resona::shard::Shard;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Exit code when an `--assert` bound is violated (1 is any other error).
pub const ASSERT_EXIT_CODE: i32 = 3;

/// Arguments of `resona mc`.
#[derive(clap::Args, Debug)]
pub struct McArgs {
    /// The netlist.
    pub netlist: PathBuf,
    /// Number of Monte Carlo samples (not with --worst-case).
    #[arg(long, required_unless_present = "worst_case")]
    pub runs: Option<usize>,
    /// Campaign seed: sample k's values depend only on (seed, k).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run sample K alone (0-based); its row is identical to that of the full run.
    #[arg(long, value_name = "K", conflicts_with_all = ["shard", "resume", "worst_case"])]
    pub sample: Option<usize>,
    /// Compute only shard I of N (units u with u % N = I − 1).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Continue an interrupted run from its journal (FILE.csv.partial); needs -o.
    #[arg(long, requires = "output")]
    pub resume: bool,
    /// Tolerance of every element of a kind, e.g. R=1%,C=5% (uniform), or
    /// R=1%,C=5%,dist=gauss:3sigma (Gaussian, the tolerance at 3 σ).
    #[arg(long, value_name = "SPEC")]
    pub tol: Option<String>,
    /// Worst case: corners of the tolerances instead of random samples.
    #[arg(long, conflicts_with = "runs")]
    pub worst_case: bool,
    /// Regression bound 'NAME in [LO, HI]' (repeatable); exit code 3 when violated.
    #[arg(long = "assert", value_name = "BOUND")]
    pub asserts: Vec<String>,
    /// Histogram of each measure (PNG or SVG by extension); with several measures,
    /// FILE_NAME.png per measure NAME.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Output CSV (default: standard output), written sorted at the end; finished
    /// units are journalled to FILE.partial as they come.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write the summary statistics to this CSV.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Directories searched for .include/.lib files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Print nothing but errors and assertion reports on standard error.
    #[arg(short, long)]
    pub quiet: bool,
    /// Time limit of each unit (sample or corner), seconds, or `none`: a unit
    /// still running after it fails (its row kept, the `error` column saying
    /// timeout) and the others go on.
    #[arg(long, value_name = "SECONDS", default_value = super::DEFAULT_UNIT_TIMEOUT,
          value_parser = super::parse_unit_timeout)]
    pub unit_timeout: UnitTimeout,
    #[command(flatten)]
    pub jobs: Jobs,
    /// The analysis each unit runs.
    #[command(subcommand)]
    pub analysis: McAnalysis,
}

/// The analysis of a campaign.
#[derive(clap::Subcommand, Debug)]
pub enum McAnalysis {
    /// The netlist's transient (.tran), measured .meas-style.
    Run(McRun),
    /// A frequency response (as resona fresp), measured at its extrema.
    Fresp(McFresp),
}

/// `mc … run`.
#[derive(clap::Args, Debug)]
pub struct McRun {
    /// NAME=FUNC(VECTOR, …): max, min, pp, rms, avg (VECTOR[, FROM, TO]),
    /// at(VECTOR, T), when(VECTOR, LEVEL[, rise|fall|cross[, N]]).
    #[arg(long = "measure", required = true)]
    pub measures: Vec<String>,
}

/// Which sweep `mc … fresp` measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepDirection {
    /// Increasing frequency.
    Up,
    /// Decreasing frequency.
    Down,
}

/// `mc … fresp`.
#[derive(clap::Args, Debug)]
pub struct McFresp {
    /// The driving SIN source, e.g. VDRV.
    #[arg(long)]
    pub source: String,
    /// Frequencies LO:HI:N, linearly spaced; rad/s unless --hz.
    #[arg(long)]
    pub omega: String,
    /// Frequencies (of --omega and of the measures) in Hz instead of rad/s.
    #[arg(long)]
    pub hz: bool,
    /// The sweep measured.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: SweepDirection,
    /// Fixed trapezoidal steps per drive period.
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Periodicity tolerance of each steady state (relative); `resona fresp --tol`.
    #[arg(long, default_value_t = 1e-9)]
    pub pss_tol: f64,
    /// NAME=FUNC(VECTOR, …): res, resamp, antires, antiresamp (VECTOR, K),
    /// amp(VECTOR, FREQ).
    #[arg(long = "measure", required = true)]
    pub measures: Vec<String>,
}

/// Parses `R=1%,C=5%[,dist=uniform|gauss:3sigma]`.
pub fn parse_tol(s: &str) -> Result<Vec<KindTolerance>, String> {
    let bad = |why: String| {
        format!("bad --tol '{s}': {why} (expected e.g. R=1%,C=5% or R=1%,dist=gauss:3sigma)")
    };
    let mut spread = Spread::Uniform;
    let mut kinds = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| bad(format!("'{part}' is not KIND=VALUE")))?;
        let k = k.trim().to_ascii_lowercase();
        let v = v.trim().to_ascii_lowercase();
        if k == "dist" {
            spread = if v == "uniform" {
                Spread::Uniform
            } else if let Some(rest) = v.strip_prefix("gauss") {
                let n = rest.strip_prefix(':').unwrap_or(rest);
                let n = n.strip_suffix("sigma").unwrap_or(n);
                let sigmas = if n.is_empty() {
                    3.0
                } else {
                    n.parse::<f64>()
                        .ok()
                        .filter(|x| *x > 0.0 && x.is_finite())
                        .ok_or_else(|| bad(format!("'{v}': expected gauss:Nsigma, N > 0")))?
                };
                Spread::Gauss { sigmas }
            } else {
                return Err(bad(format!("unknown distribution '{v}'")));
            };
            continue;
        }
        let kind = match k.as_str() {
            "r" => PassiveKind::R,
            "c" => PassiveKind::C,
            "l" => PassiveKind::L,
            _ => return Err(bad(format!("unknown element kind '{k}' (R, C or L)"))),
        };
        let rel = resona::netlist::parse_number(&v)
            .filter(|x| (0.0..1.0).contains(x))
            .ok_or_else(|| bad(format!("'{v}' is not a tolerance in [0, 100%)")))?;
        if kinds.iter().any(|t: &KindTolerance| t.kind == kind) {
            return Err(bad(format!("{} given twice", kind.letter())));
        }
        kinds.push(KindTolerance {
            kind,
            rel,
            spread: Spread::Uniform,
        });
    }
    if kinds.is_empty() {
        return Err(bad("no element kind given".into()));
    }
    for k in &mut kinds {
        k.spread = spread;
    }
    Ok(kinds)
}

/// The journal next to the output file.
fn journal_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

fn csv_line(fields: &[String]) -> Result<String, Box<dyn std::error::Error>> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(fields)?;
    w.flush()?;
    Ok(String::from_utf8(
        w.into_inner().map_err(|e| e.to_string())?,
    )?)
}

fn cell(v: Option<f64>) -> String {
    v.map(format_number).unwrap_or_default()
}

fn row_fields(unit: usize, o: &Outcome) -> Vec<String> {
    let mut r = vec![unit.to_string()];
    r.extend(o.values.iter().map(|v| cell(*v)));
    r.extend(o.measures.iter().map(|v| cell(*v)));
    r.push(o.error.clone().unwrap_or_default());
    r
}

/// Reads a row back (values are printed exactly, so this is lossless).
fn parse_row(fields: &[String], ncols: usize, nmeas: usize) -> Option<(usize, Outcome)> {
    if fields.len() != 2 + ncols + nmeas {
        return None;
    }
    let unit = fields[0].parse().ok()?;
    let num = |s: &String| -> Option<Option<f64>> {
        if s.is_empty() {
            Some(None)
        } else {
            s.parse::<f64>().ok().map(Some)
        }
    };
    let values = fields[1..1 + ncols]
        .iter()
        .map(num)
        .collect::<Option<Vec<_>>>()?;
    let measures = fields[1 + ncols..1 + ncols + nmeas]
        .iter()
        .map(num)
        .collect::<Option<Vec<_>>>()?;
    let e = &fields[1 + ncols + nmeas];
    Some((
        unit,
        Outcome {
            values,
            measures,
            error: (!e.is_empty()).then(|| e.clone()),
        },
    ))
}

/// The complete lines of a journal (a line cut by a kill is dropped): the fingerprint,
/// the header, then rows.
fn read_journal(path: &Path) -> Result<Vec<Vec<String>>, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read the journal {}: {e}", path.display()))?;
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut out = Vec::new();
    for line in complete.lines() {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(line.as_bytes());
        if let Some(rec) = r.records().next() {
            out.push(rec?.iter().map(String::from).collect());
        }
    }
    Ok(out)
}

pub fn run(a: &McArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| usage(format!("--plot: {e}")))?;
    }
    let (texts, analysis) = match &a.analysis {
        McAnalysis::Run(r) => (&r.measures, Analysis::Transient),
        McAnalysis::Fresp(f) => {
            let mut omegas = parse_range(&f.omega).map_err(|e| usage(format!("--omega: {e}")))?;
            if f.hz {
                omegas
                    .iter_mut()
                    .for_each(|w| *w *= 2.0 * std::f64::consts::PI);
            }
            if f.steps < 8 {
                return Err(usage(format!(
                    "--steps must be at least 8, got {}",
                    f.steps
                )));
            }
            (
                &f.measures,
                Analysis::Fresp(FrespSetup {
                    source: f.source.to_ascii_lowercase(),
                    omegas,
                    steps: f.steps,
                    pss_tol: f.pss_tol,
                    direction: match f.direction {
                        SweepDirection::Up => Direction::Up,
                        SweepDirection::Down => Direction::Down,
                    },
                    hz: f.hz,
                }),
            )
        }
    };
    let measures = texts
        .iter()
        .map(|t| parse_measure(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| usage(format!("--measure: {e}")))?;
    let asserts = a
        .asserts
        .iter()
        .map(|t| Assertion::parse(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| usage(format!("--assert: {e}")))?;
    for s in &asserts {
        if !measures.iter().any(|m| m.name == s.name) {
            let names: Vec<&str> = measures.iter().map(|m| m.name.as_str()).collect();
            return Err(usage(format!(
                "--assert names '{}', which is not a measure (measures: {})",
                s.name,
                names.join(", ")
            )));
        }
    }
    let overrides = match &a.tol {
        Some(t) => parse_tol(t).map_err(usage)?,
        None => Vec::new(),
    };
    let deck = parse_file(
        &a.netlist,
        &ParseOptions {
            include_dirs: include_dirs(&a.include),
        },
    )
    .map_err(resona::load::with_source_line)?;
    let inputs = deck.input_hash();
    let campaign = Campaign::new(
        deck,
        ElaborateOptions::default(),
        overrides,
        analysis,
        measures,
    )
    .map_err(|e| format!("{}: {e}", a.netlist.display()))?;
    let keys: Vec<String> = campaign.variables.iter().map(|v| v.key.clone()).collect();
    if campaign.variables.is_empty() && !a.quiet {
        eprintln!(
            "mc: warning: {} has no tolerances (give --tol, DEV= in a model, or agauss/unif/… in values); every unit is nominal",
            a.netlist.display()
        );
    }
    let plan = a
        .worst_case
        .then(|| Plan::new(keys.len(), campaign.measures().len()));
    let total = match (&plan, a.runs) {
        (Some(p), _) => p.units(),
        (None, Some(n)) if n > 0 => n,
        _ => return Err(usage("--runs must be at least 1")),
    };
    if let Some(p) = &plan
        && matches!(p, Plan::Exhaustive { .. })
        && keys.len() > 20
    {
        return Err("too many corners".into());
    }
    let shard = a.shard.unwrap_or(Shard::WHOLE);
    let units: Vec<usize> = match a.sample {
        Some(k) if k >= total => {
            return Err(usage(format!(
                "--sample {k}: the campaign has samples 0..{}",
                total - 1
            )));
        }
        Some(k) => vec![k],
        None => shard.units(total).collect(),
    };
    let first_col = if a.worst_case { "corner" } else { "sample" };
    let mut header: Vec<String> = vec![first_col.into()];
    header.extend(campaign.columns.iter().cloned());
    header.extend(campaign.measures().iter().map(|m| m.name.clone()));
    header.push("error".into());
    let (ncols, nmeas) = (campaign.columns.len(), campaign.measures().len());
    // Identifies the campaign a journal belongs to.
    let fingerprint = vec![
        "# resona mc".to_string(),
        format!("netlist={}", a.netlist.display()),
        format!("inputs={inputs}"),
        format!("resona={}", env!("CARGO_PKG_VERSION")),
        format!("seed={}", a.seed),
        format!("units={total}"),
        format!("worst_case={}", a.worst_case),
        format!("shard={shard}"),
        format!("tol={}", a.tol.clone().unwrap_or_default()),
        format!("analysis={:?}", a.analysis),
    ];
    if !a.quiet {
        eprintln!(
            "mc: {} toleranced element(s), {} tolerance variable(s), {} {}(s){}",
            ncols,
            keys.len(),
            units.len(),
            first_col,
            if shard.is_whole() {
                String::new()
            } else {
                format!(" (shard {shard} of {total})")
            }
        );
    }

    // Finished units from an earlier run.
    let mut done: BTreeMap<usize, Outcome> = BTreeMap::new();
    let journal_file = match (&a.output, a.sample) {
        (Some(out), None) => {
            let jp = journal_path(out);
            if a.resume && jp.exists() {
                let lines = read_journal(&jp)?;
                if lines.len() < 2 || lines[0] != fingerprint || lines[1] != header {
                    return Err(format!(
                        "{} belongs to a different campaign ({}); delete it or rerun with the same options and files",
                        jp.display(),
                        campaign_difference(&lines, &fingerprint, &header)
                    )
                    .into());
                }
                for l in &lines[2..] {
                    if let Some((u, o)) = parse_row(l, ncols, nmeas)
                        && units.contains(&u)
                    {
                        done.insert(u, o);
                    }
                }
                // Rewrite the journal with only complete lines, then append.
                let mut text = csv_line(&fingerprint)? + &csv_line(&header)?;
                for (u, o) in &done {
                    text += &csv_line(&row_fields(*u, o))?;
                }
                std::fs::write(&jp, text)?;
                if !a.quiet {
                    eprintln!(
                        "mc: resuming: {} of {} unit(s) already done",
                        done.len(),
                        units.len()
                    );
                }
            } else {
                if jp.exists() {
                    return Err(format!(
                        "{} exists (an interrupted run): add --resume to continue it, or delete it",
                        jp.display()
                    )
                    .into());
                }
                std::fs::write(&jp, csv_line(&fingerprint)? + &csv_line(&header)?)
                    .map_err(|e| format!("cannot create {}: {e}", jp.display()))?;
            }
            Some(Mutex::new(
                std::fs::OpenOptions::new()
                    .append(true)
                    .open(&jp)
                    .map_err(|e| format!("cannot open {}: {e}", jp.display()))?,
            ))
        }
        _ => None,
    };

    let progress = Progress::new(units.len() as u64, "mc", a.quiet);
    progress.inc(done.len() as u64);
    let journal_error: Mutex<Option<String>> = Mutex::new(None);
    let record = |u: usize, o: &Outcome| {
        if let Some(j) = &journal_file {
            let line = csv_line(&row_fields(u, o)).map_err(|e| e.to_string());
            let r = line.and_then(|l| {
                let mut f = j.lock().expect("journal lock");
                f.write_all(l.as_bytes())
                    .and_then(|_| f.flush())
                    .map_err(|e| e.to_string())
            });
            if let Err(e) = r {
                journal_error
                    .lock()
                    .expect("lock")
                    .get_or_insert(format!("cannot write the journal: {e}"));
            }
        }
        progress.inc(1);
    };
    let draws_mc = |u: usize| Draws::Random {
        seed: a.seed,
        sample: u as u64,
    };
    // Each unit's own deadline starts when the unit does.
    let limit = a.unit_timeout.limit("unit");
    let unit_cancel = || match &limit {
        Some(l) => Cancel::new().limited(l),
        None => Cancel::new(),
    };
    // The sensitivity runs of a guided worst case are needed by every later corner.
    let mut first: Vec<Outcome> = Vec::new();
    if let Some(p) = &plan
        && p.first_phase() > 0
        && units.iter().any(|&u| u >= p.first_phase())
    {
        let computed: Vec<(usize, Outcome)> = (0..p.first_phase())
            .into_par_iter()
            .map(|u| {
                if let Some(o) = done.get(&u) {
                    return (u, o.clone());
                }
                let o = campaign
                    .evaluate_with(&Draws::Fixed(p.variates(u, &keys, &[])), &unit_cancel());
                if units.contains(&u) {
                    record(u, &o);
                }
                (u, o)
            })
            .collect();
        for (u, o) in &computed {
            if units.contains(u) {
                done.entry(*u).or_insert_with(|| o.clone());
            }
        }
        first = computed.into_iter().map(|(_, o)| o).collect();
    }
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|u| !done.contains_key(u))
        .collect();
    let fresh: Vec<(usize, Outcome)> = todo
        .par_iter()
        .map(|&u| {
            let draws = match &plan {
                Some(p) => Draws::Fixed(p.variates(u, &keys, &first)),
                None => draws_mc(u),
            };
            let o = campaign.evaluate_with(&draws, &unit_cancel());
            record(u, &o);
            (u, o)
        })
        .collect();
    progress.finish();
    done.extend(fresh);
    if let Some(e) = journal_error.lock().expect("lock").take() {
        return Err(e.into());
    }

    // The final file, sorted by unit.
    let mut text = csv_line(&header)?;
    for (u, o) in &done {
        text += &csv_line(&row_fields(*u, o))?;
    }
    match &a.output {
        Some(p) => {
            let mut tmp = p.as_os_str().to_owned();
            tmp.push(".tmp");
            let tmp = PathBuf::from(tmp);
            std::fs::write(&tmp, &text)
                .map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
            resona::output::replace_file(&tmp, p)
                .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
            drop(journal_file);
            std::fs::remove_file(journal_path(p)).ok();
        }
        None => std::io::stdout().lock().write_all(text.as_bytes())?,
    }

    let rows: Vec<(&usize, &Outcome)> = done.iter().collect();
    let failed: Vec<(&usize, &Outcome)> = rows
        .iter()
        .copied()
        .filter(|(_, o)| o.error.is_some())
        .collect();
    if !a.quiet {
        eprintln!(
            "mc: {} {}(s) in {:.2} s{}",
            rows.len(),
            first_col,
            started.elapsed().as_secs_f64(),
            if failed.is_empty() {
                String::new()
            } else {
                format!(", {} failed", failed.len())
            }
        );
        print_summary(&campaign, &rows, a.worst_case, first_col);
    }
    if let Some(p) = &a.summary {
        write_summary(p, &campaign, &rows)?;
    }
    if let Some(p) = &a.plot {
        plot_histograms(p, &a.netlist, &campaign, &rows, a.quiet)?;
    }
    // Missing measures are warned about; failed units are errors.
    for (k, m) in campaign.measures().iter().enumerate() {
        let missing: Vec<String> = rows
            .iter()
            .filter(|(_, o)| o.error.is_none() && o.measures[k].is_none())
            .map(|(u, _)| u.to_string())
            .collect();
        if !missing.is_empty() && !a.quiet {
            eprintln!(
                "mc: warning: '{}' could not be computed for {} {}(s): {}",
                m.name,
                missing.len(),
                first_col,
                abbreviate(&missing)
            );
        }
    }
    let mut violated = false;
    for s in &asserts {
        let k = campaign
            .measures()
            .iter()
            .position(|m| m.name == s.name)
            .expect("checked above");
        let bad: Vec<String> = rows
            .iter()
            .filter(|(_, o)| o.error.is_none() && !s.holds(o.measures[k]))
            .map(|(u, o)| format!("{first_col} {u}: {}", shown(o.measures[k])))
            .collect();
        if bad.is_empty() {
            if !a.quiet {
                eprintln!(
                    "mc: assert {} in [{}, {}]: holds for all {} {}(s)",
                    s.name,
                    s.lo,
                    s.hi,
                    rows.len() - failed.len(),
                    first_col
                );
            }
        } else {
            violated = true;
            eprintln!(
                "mc: ASSERTION FAILED: {} in [{}, {}] violated by {} of {} {}(s):",
                s.name,
                s.lo,
                s.hi,
                bad.len(),
                rows.len() - failed.len(),
                first_col
            );
            for b in bad.iter().take(50) {
                eprintln!("  {b}");
            }
            if bad.len() > 50 {
                eprintln!("  … and {} more", bad.len() - 50);
            }
        }
    }
    if !failed.is_empty() {
        let list: Vec<String> = failed
            .iter()
            .take(20)
            .map(|(u, o)| format!("  {first_col} {u}: {}", o.error.as_deref().unwrap_or("")))
            .collect();
        return Err(format!(
            "mc: {} {}(s) failed (their rows hold the error):\n{}",
            failed.len(),
            first_col,
            list.join("\n")
        )
        .into());
    }
    if violated {
        std::io::stdout().flush().ok();
        std::process::exit(ASSERT_EXIT_CODE);
    }
    Ok(())
}

/// What differs between a journal's first lines and this campaign's
/// fingerprint and header, in words.
fn campaign_difference(lines: &[Vec<String>], fingerprint: &[String], header: &[String]) -> String {
    let Some(old) = lines.first() else {
        return "the journal is empty".into();
    };
    let key = |f: &str| f.split_once('=').map_or(f, |(k, _)| k).to_string();
    let mut what: Vec<String> = Vec::new();
    for f in fingerprint {
        let k = key(f);
        if !old.iter().any(|o| o == f) {
            what.push(match k.as_str() {
                "inputs" => "the content of the netlist or of a file it includes".into(),
                "resona" => "the version of resona".into(),
                "units" => "the number of runs".into(),
                "tol" => "the tolerances".into(),
                "analysis" => "the analysis or its measures".into(),
                other if other.starts_with('#') => "the journal's format".into(),
                other => format!("the {other}"),
            });
        }
    }
    if what.is_empty() && lines.get(1).map(Vec::as_slice) != Some(header) {
        what.push("the columns".into());
    }
    if what.is_empty() {
        "it differs".into()
    } else {
        format!("changed: {}", what.join(", "))
    }
}

fn shown(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.6e}"))
        .unwrap_or_else(|| "(not computed)".into())
}

fn abbreviate(list: &[String]) -> String {
    if list.len() <= 20 {
        list.join(", ")
    } else {
        format!("{}, … ({} more)", list[..20].join(", "), list.len() - 20)
    }
}

fn print_summary(campaign: &Campaign, rows: &[(&usize, &Outcome)], worst: bool, first_col: &str) {
    for (k, m) in campaign.measures().iter().enumerate() {
        let vals: Vec<f64> = rows.iter().filter_map(|(_, o)| o.measures[k]).collect();
        let Some(s) = summarize(&vals) else {
            eprintln!("  {}: no values", m.name);
            continue;
        };
        eprintln!(
            "  {}: n = {}, mean = {:.6e}, std = {:.4e}, min = {:.6e}, max = {:.6e}, p5 = {:.6e}, p50 = {:.6e}, p95 = {:.6e}",
            m.name, s.count, s.mean, s.std_dev, s.min, s.max, s.p5, s.p50, s.p95
        );
        if worst {
            for (what, want) in [("max", s.max), ("min", s.min)] {
                if let Some((u, o)) = rows.iter().find(|(_, o)| o.measures[k] == Some(want)) {
                    let settings: Vec<String> = campaign
                        .columns
                        .iter()
                        .zip(&o.values)
                        .map(|(c, v)| format!("{c}={}", v.map(format_number).unwrap_or_default()))
                        .collect();
                    eprintln!(
                        "    {what} {want:.6e} at {first_col} {u}: {}",
                        settings.join(" ")
                    );
                }
            }
        }
    }
}

fn write_summary(
    path: &Path,
    campaign: &Campaign,
    rows: &[(&usize, &Outcome)],
) -> Result<(), Box<dyn std::error::Error>> {
    let mut w = csv::Writer::from_path(path)
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    w.write_record([
        "measure", "count", "mean", "std", "min", "max", "p5", "p50", "p95",
    ])?;
    for (k, m) in campaign.measures().iter().enumerate() {
        let vals: Vec<f64> = rows.iter().filter_map(|(_, o)| o.measures[k]).collect();
        let mut r = vec![m.name.clone()];
        match summarize(&vals) {
            Some(s) => {
                r.push(s.count.to_string());
                r.extend([s.mean, s.std_dev, s.min, s.max, s.p5, s.p50, s.p95].map(format_number));
            }
            None => {
                r.push("0".into());
                r.extend(std::iter::repeat_n(String::new(), 7));
            }
        }
        w.write_record(&r)?;
    }
    w.flush()?;
    Ok(())
}

fn plot_histograms(
    path: &Path,
    netlist: &Path,
    campaign: &Campaign,
    rows: &[(&usize, &Outcome)],
    quiet: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let ms = campaign.measures();
    for (k, m) in ms.iter().enumerate() {
        let vals: Vec<f64> = rows.iter().filter_map(|(_, o)| o.measures[k]).collect();
        let file = if ms.len() == 1 {
            path.to_path_buf()
        } else {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mc");
            let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("png");
            path.with_file_name(format!("{stem}_{}.{ext}", m.name))
        };
        if vals.is_empty() {
            eprintln!("mc: no values of '{}' to plot", m.name);
            continue;
        }
        let bins = ((vals.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
        let title = format!(
            "{} over {} units of {}",
            m.name,
            vals.len(),
            netlist.display()
        );
        resona::plot::histogram(
            &file,
            &title,
            &vals,
            bins,
            &format!("{} = {}", m.name, m.vector),
            &resona::plot::PlotOptions::default(),
        )?;
        if !quiet {
            eprintln!("plot: wrote {}", file.display());
        }
    }
    Ok(())
}
