//! `resona compare`: a circuit's frequency response against the ideal coupled-Duffing
//! equations, on the same dimensionless grid `ω·RC`.

use super::duffing::EquationArgs;
use super::progress::Progress;
use super::run::include_dirs;
use resona::campaign::compare::{
    CompareSetup, Comparison, compare_with_progress, extrema, max_deviation, near_jumps,
};
use resona::campaign::fresp::Direction;
use resona::campaign::sweep::{Directions, LinearGrid};
use resona::duffing::DuffingChain;
use resona::plot::{CurveStyle, OverlayCurve, PlotOptions, overlay};
use resona::signal::response::{Extremum, ExtremumKind};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `resona compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The netlist (its drive must be a SIN source of amplitude --f volts).
    pub netlist: PathBuf,
    /// The driving SIN source, e.g. VDRV.
    #[arg(long)]
    pub source: String,
    /// DIMENSIONLESS frequencies ω·RC as LO:HI:N (linear); the circuit runs at ω/RC rad/s.
    #[arg(long, value_parser = LinearGrid::parse)]
    pub omega: LinearGrid,
    /// Probed vectors, one per oscillator in order, e.g. v(v1),v(v2).
    #[arg(long, value_delimiter = ',', required = true)]
    pub probe: Vec<String>,
    /// Number of oscillators.
    #[arg(long, default_value_t = 2)]
    pub n: usize,
    #[command(flatten)]
    pub eq: EquationArgs,
    /// Time scale RC in seconds (default: the netlist's parameters r·c).
    #[arg(long)]
    pub rc: Option<f64>,
    /// Sweep direction(s).
    #[arg(long, value_enum, default_value = "both")]
    pub direction: Directions,
    /// Trapezoidal steps per drive period in the circuit.
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Periodicity tolerance of the circuit's steady states.
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// Directories searched for .include/.lib files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Output CSV (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Plot Q_i of the circuit (lines) and the equations (markers) to this PNG/SVG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(short, long)]
    pub quiet: bool,
    #[command(flatten)]
    pub jobs: super::Jobs,
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.10}")
    } else {
        "NaN".into()
    }
}

fn write_csv(
    w: &mut dyn Write,
    c: &Comparison,
    n: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut wr = csv::Writer::from_writer(w);
    let mut h = vec!["sweep".to_string(), "omega".to_string()];
    for i in 1..=n {
        h.extend([
            format!("Q{i}_circuit"),
            format!("Q{i}_ode"),
            format!("rel_dev_{i}"),
        ]);
    }
    h.extend(["stable_circuit", "stable_ode"].map(String::from));
    wr.write_record(&h)?;
    for p in &c.points {
        let mut r = vec![p.sweep.as_str().to_string(), format!("{}", p.omega)];
        for i in 0..n {
            r.extend([num(p.q_circuit[i]), num(p.q_ode[i]), num(p.rel_dev(i))]);
        }
        r.push(p.stable_circuit.to_string());
        r.push(p.stable_ode.to_string());
        wr.write_record(&r)?;
    }
    wr.flush()?;
    Ok(())
}

fn list(ex: &[Extremum], k: ExtremumKind) -> String {
    let v: Vec<String> = ex
        .iter()
        .filter(|e| e.kind == k)
        .map(|e| format!("{:.4} (Q={:.4})", e.omega, e.value))
        .collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// Runs the comparison, writes the CSV (and plot) and the summary on stderr.
pub fn run(a: &CompareArgs) -> Result<(), Box<dyn std::error::Error>> {
    if a.probe.len() != a.n {
        return Err(super::usage(format!(
            "--probe lists {} vectors for --n {}",
            a.probe.len(),
            a.n
        )));
    }
    let t0 = std::time::Instant::now();
    let setup = CompareSetup {
        netlist: a.netlist.clone(),
        include: include_dirs(&a.include),
        source: a.source.clone(),
        probes: a.probe.clone(),
        model: DuffingChain::new(a.n, a.eq.d, a.eq.w0sq, a.eq.beta, a.eq.delta, a.eq.f),
        omegas: a.omega.values(),
        rc: a.rc,
        direction: a.direction,
        steps: a.steps,
        tol: a.tol,
        params: Vec::new(),
        cancel: resona::analysis::Cancel::new(),
    };
    let progress = Progress::new(
        (a.omega.values().len()
            * if a.direction == Directions::Both {
                2
            } else {
                1
            }) as u64,
        "compare",
        a.quiet,
    );
    let c = compare_with_progress(&setup, &|| progress.inc(1))?;
    progress.finish();
    match &a.output {
        Some(p) => write_csv(&mut std::fs::File::create(p)?, &c, a.n)?,
        None => write_csv(&mut std::io::stdout().lock(), &c, a.n)?,
    }
    let say = |line: String| {
        if !a.quiet {
            eprintln!("{line}");
        }
    };
    say(format!(
        "compare: RC = {:.6e} s, {} points in {:.2} s (ω below is ω·RC)",
        c.rc,
        c.points.len(),
        t0.elapsed().as_secs_f64()
    ));
    let mut curves = Vec::new();
    for d in [Direction::Up, Direction::Down] {
        let pts = c.sweep(d);
        if pts.is_empty() {
            continue;
        }
        for i in 0..a.n {
            let all = vec![false; pts.len()];
            let skip = near_jumps(&pts, i);
            let dev = |s: &[bool]| match max_deviation(&pts, i, s) {
                Some((v, w)) => format!("{v:.3e} at ω = {w:.4}"),
                None => "n/a".into(),
            };
            say(format!(
                "  {} Q{}: max rel. deviation {}; away from jumps {}",
                d.as_str(),
                i + 1,
                dev(&all),
                dev(&skip)
            ));
            let (ec, eo) = extrema(&pts, i);
            for (who, ex) in [("circuit", &ec), ("ode    ", &eo)] {
                say(format!(
                    "    {who}: resonances {}; anti-resonances {}",
                    list(ex, ExtremumKind::Max),
                    list(ex, ExtremumKind::Min)
                ));
            }
            let x: Vec<f64> = pts.iter().map(|p| p.omega).collect();
            curves.push(OverlayCurve {
                label: format!("Q{} circuit ({})", i + 1, d.as_str()),
                x: x.clone(),
                y: pts.iter().map(|p| p.q_circuit[i]).collect(),
                style: CurveStyle::Line,
                non_periodic: None,
            });
            curves.push(OverlayCurve {
                label: format!("Q{} equations ({})", i + 1, d.as_str()),
                x,
                y: pts.iter().map(|p| p.q_ode[i]).collect(),
                style: CurveStyle::Markers,
                non_periodic: None,
            });
        }
    }
    if let Some(p) = &a.plot {
        overlay(
            p,
            &format!("{}: circuit vs equations", a.netlist.display()),
            &curves,
            Some("ω·RC"),
            Some("Q = A/f"),
            &PlotOptions::default(),
        )?;
    }
    Ok(())
}
