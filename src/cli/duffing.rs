//! `resona duffing`: frequency sweep of the ideal coupled-Duffing equations (paper Eq. 1).
//!
//! ω is dimensionless (time in units of the oscillator time scale); `Q_i = A_i/f` with `A_i`
//! the peak amplitude of the drive-frequency harmonic of `x_i` in the periodic steady state.

use resona::campaign::sweep::{Direction, Directions, LinearGrid};
use resona::duffing::{
    Coupling, DrivePhase, DuffingChain, Shooter, ShootingOptions, SweepPoint, sweep_with_callback,
};
use resona::signal::response::{
    ExtremumKind, find_extrema, find_extrema_refined, find_jumps, hysteresis_intervals,
};
use std::io::Write;

/// Coupling argument.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum CouplingArg {
    /// δ(x_i − x_{i−1}) + δ(x_i − x_{i+1}) (paper Eq. 1).
    Position,
    /// The same on velocities.
    Velocity,
    /// δ(x_i − x_{i−1}) only.
    Unidirectional,
}

/// Arguments of `resona duffing`.
#[derive(clap::Args, Debug)]
pub struct DuffingArgs {
    /// Number of oscillators.
    #[arg(long, default_value_t = 2)]
    pub n: usize,
    /// Damping d.
    #[arg(long, default_value_t = 0.1)]
    pub d: f64,
    /// ω0² (squared natural frequency).
    #[arg(long, default_value_t = 1.0)]
    pub w0sq: f64,
    /// Cubic stiffness β.
    #[arg(long, default_value_t = 1.0)]
    pub beta: f64,
    /// Coupling strength δ.
    #[arg(long, default_value_t = 1.0)]
    pub delta: f64,
    /// Drive amplitude f (peak).
    #[arg(long, default_value_t = 0.1)]
    pub f: f64,
    /// Frequency grid LO:HI:N (linear, N points, dimensionless ω).
    #[arg(long, value_parser = LinearGrid::parse)]
    pub omega: LinearGrid,
    /// Sweep direction.
    #[arg(long, value_enum, default_value = "both")]
    pub direction: Directions,
    /// Coupling type.
    #[arg(long, value_enum, default_value = "position")]
    pub coupling: CouplingArg,
    /// Drive every oscillator instead of oscillator 1 only.
    #[arg(long)]
    pub all_driven: bool,
    /// Drive with f sin(ωt) (paper Eq. 12) instead of f cos(ωt); amplitudes are unchanged.
    #[arg(long)]
    pub sine: bool,
    /// Output CSV file (default: standard output).
    #[arg(short, long)]
    pub output: Option<std::path::PathBuf>,
    /// Also plot Q1…Qn against ω (PNG or SVG by extension; at most the first
    /// six oscillators): up and down sweeps told apart, unstable points
    /// hollow, jumps drawn.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
    /// Print nothing but errors on standard error (no spinner, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print the model and the grid before the sweep.
    #[arg(short, long)]
    pub verbose: bool,
    #[command(flatten)]
    pub jobs: super::Jobs,
}

/// Run the sweep, write the CSV and print the summary on stderr.
pub fn run(args: &DuffingArgs) -> Result<(), Box<dyn std::error::Error>> {
    if args.n == 0 {
        return Err(super::usage("--n must be at least 1"));
    }
    let model = DuffingChain {
        n: args.n,
        d: args.d,
        w0sq: args.w0sq,
        beta: args.beta,
        delta: args.delta,
        f: args.f,
        coupling: match args.coupling {
            CouplingArg::Position => Coupling::Position,
            CouplingArg::Velocity => Coupling::Velocity,
            CouplingArg::Unidirectional => Coupling::Unidirectional,
        },
        all_driven: args.all_driven,
        drive: if args.sine {
            DrivePhase::Sin
        } else {
            DrivePhase::Cos
        },
    };
    let dir = args.direction;
    let omegas = args.omega.values();
    if args.verbose {
        eprintln!(
            "duffing: {model:?}\n  ω grid: {} points from {} to {}, {:?} sweep",
            omegas.len(),
            args.omega.lo,
            args.omega.hi,
            args.direction
        );
    }
    if let Some(p) = &args.plot {
        resona::plot::Format::from_path(p).map_err(|e| super::usage(format!("--plot: {e}")))?;
    }
    let t0 = std::time::Instant::now();
    let total = match dir {
        Directions::Both => 2 * omegas.len(),
        _ => omegas.len(),
    };
    let bar = super::progress::Progress::new(total as u64, "duffing sweep", args.quiet);
    let pts = sweep_with_callback(&model, &omegas, dir, &ShootingOptions::default(), &|_| {
        bar.inc(1)
    });
    bar.finish();
    let elapsed = t0.elapsed().as_secs_f64();
    let out: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(std::io::BufWriter::new(std::fs::File::create(p)?)),
        None => Box::new(std::io::BufWriter::new(std::io::stdout())),
    };
    write_csv(out, &pts, args.n)?;
    if let Some(p) = &args.plot {
        plot_sweep(p, &model, &pts)?;
    }
    if args.quiet {
        return Ok(());
    }
    eprintln!(
        "duffing: n={} d={} w0sq={} beta={} delta={} f={}: {} points in {:.2} s",
        args.n,
        args.d,
        args.w0sq,
        args.beta,
        args.delta,
        args.f,
        pts.len(),
        elapsed
    );
    summarize(&model, &pts);
    Ok(())
}

/// Plots Q_i against ω for the first (up to six) oscillators, one curve per
/// oscillator and sweep direction; points without a periodic response are
/// left out.
pub fn plot_sweep(
    path: &std::path::Path,
    model: &DuffingChain,
    pts: &[SweepPoint],
) -> Result<(), Box<dyn std::error::Error>> {
    use resona::plot::{
        Direction as PlotDirection, FreqAxis, PlotOptions, ResponseCurve, frequency_response,
    };
    let mut curves = Vec::new();
    for i in 0..model.n.min(6) {
        for (d, pd) in [
            (Direction::Up, PlotDirection::Up),
            (Direction::Down, PlotDirection::Down),
        ] {
            let mut v: Vec<&SweepPoint> = pts.iter().filter(|p| p.sweep == d).collect();
            if v.is_empty() {
                continue;
            }
            v.sort_by(|a, b| a.omega.total_cmp(&b.omega));
            if d == Direction::Down {
                v.reverse();
            }
            curves.push(ResponseCurve {
                label: format!("Q{} {}", i + 1, d.as_str()),
                direction: Some(pd),
                omega: v.iter().map(|p| p.omega).collect(),
                amplitude: v
                    .iter()
                    .map(|p| if p.periodic { p.q[i] } else { f64::NAN })
                    .collect(),
                stable: Some(v.iter().map(|p| p.stable).collect()),
                non_periodic: Some(v.iter().map(|p| !p.periodic).collect()),
            });
        }
    }
    let title = format!(
        "Duffing chain n = {}, d = {}, β = {}, δ = {}, f = {}",
        model.n, model.d, model.beta, model.delta, model.f
    );
    frequency_response(
        path,
        &title,
        &curves,
        FreqAxis::OmegaRc,
        Some("Q = A/f (peak amplitude / drive)"),
        &PlotOptions::default(),
    )?;
    Ok(())
}

/// Write sweep points as CSV: `sweep,omega,Q1,…,Qn,stable,periodic,floquet_max`.
pub fn write_csv<W: Write>(
    w: W,
    pts: &[SweepPoint],
    n: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut wr = csv::Writer::from_writer(w);
    let mut header = vec!["sweep".to_string(), "omega".to_string()];
    header.extend((1..=n).map(|i| format!("Q{i}")));
    header.extend(["stable", "periodic", "floquet_max"].map(String::from));
    wr.write_record(&header)?;
    for p in pts {
        let mut rec = vec![p.sweep.as_str().to_string(), format!("{}", p.omega)];
        rec.extend(p.q.iter().map(|q| format!("{q:.10}")));
        rec.push(p.stable.to_string());
        rec.push(p.periodic.to_string());
        rec.push(format!("{:.8}", p.floquet_max));
        wr.write_record(&rec)?;
    }
    wr.flush()?;
    Ok(())
}

fn summarize(model: &DuffingChain, pts: &[SweepPoint]) {
    let n = model.n;
    let show: Vec<usize> = if n <= 4 { (0..n).collect() } else { vec![0] };
    let mut curves: Vec<(Direction, Vec<&SweepPoint>)> = Vec::new();
    for d in [Direction::Up, Direction::Down] {
        let mut v: Vec<&SweepPoint> = pts.iter().filter(|p| p.sweep == d).collect();
        v.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        if v.len() >= 3 {
            curves.push((d, v));
        }
    }
    for (d, v) in &curves {
        let w: Vec<f64> = v.iter().map(|p| p.omega).collect();
        let np = v.iter().filter(|p| !p.periodic).count();
        let nu = v.iter().filter(|p| p.periodic && !p.stable).count();
        if np > 0 || nu > 0 {
            eprintln!(
                "  {} sweep: {np} non-periodic points, {nu} unstable periodic points",
                d.as_str()
            );
        }
        for &i in &show {
            let q: Vec<f64> = v.iter().map(|p| p.q[i]).collect();
            // Refine by solving at new ω from the nearest grid state when cheap enough.
            let ex = if n <= 8 {
                let refine = |om: f64| {
                    let k = w.partition_point(|&x| x < om).min(w.len() - 1);
                    let mut sh = Shooter::new(model, ShootingOptions::default());
                    let o = sh.solve(om, &v[k].state, false);
                    o.amplitudes[i] / model.f
                };
                find_extrema_refined(&w, &q, &refine, 1e-7)
            } else {
                find_extrema(&w, &q)
            };
            let fmt = |k: ExtremumKind| {
                ex.iter()
                    .filter(|e| e.kind == k)
                    .map(|e| format!("{:.5} (Q={:.5})", e.omega, e.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            eprintln!(
                "  {} sweep Q{}: {} resonances: {}",
                d.as_str(),
                i + 1,
                ex.iter().filter(|e| e.kind == ExtremumKind::Max).count(),
                fmt(ExtremumKind::Max)
            );
            eprintln!(
                "  {} sweep Q{}: {} anti-resonances: {}",
                d.as_str(),
                i + 1,
                ex.iter().filter(|e| e.kind == ExtremumKind::Min).count(),
                fmt(ExtremumKind::Min)
            );
            for j in find_jumps(&w, &q) {
                eprintln!(
                    "  {} sweep Q{}: jump between ω={:.5} (Q={:.5}) and ω={:.5} (Q={:.5})",
                    d.as_str(),
                    i + 1,
                    j.omega_from,
                    j.from,
                    j.omega_to,
                    j.to
                );
            }
        }
    }
    if curves.len() == 2 {
        for &i in &show {
            let c = |k: usize| -> Vec<(f64, f64)> {
                curves[k].1.iter().map(|p| (p.omega, p.q[i])).collect()
            };
            let iv = hysteresis_intervals(&c(0), &c(1), 1e-3);
            if !iv.is_empty() {
                let s: Vec<String> = iv
                    .iter()
                    .map(|(a, b)| format!("[{a:.5}, {b:.5}]"))
                    .collect();
                eprintln!(
                    "  Q{} hysteresis (up ≠ down by > 0.1%): {}",
                    i + 1,
                    s.join(", ")
                );
            }
        }
    }
}
