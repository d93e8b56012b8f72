//! `resona plot`: plots of the CSV files that `resona` writes, and of SPICE raw files
//! (ngspice, LTspice, Xyce, Resona; told from CSV by their header).

use resona::plot::PlotOptions;
use resona::plot::table::{CsvPlot, TimeWindow, default_output, plot_csv};
use std::path::PathBuf;

/// Arguments of `resona plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// CSV or raw files: one gives a frequency response (columns sweep, omega, …), a
    /// Bode plot of an .ac (column frequency: magnitude in dB and phase in
    /// degrees against log frequency) or waveforms (column time); two or more
    /// give an overlay. A raw file (ngspice, LTspice, Xyce, Resona; ASCII or binary)
    /// is told by its header; its vectors are named as in the file (v(out), V(out),
    /// time, frequency; any case), a stepped plot draws one trace per run.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The plot file, .png or .svg (default: the first CSV with .png).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// The x column (default: omega for frequency responses, time for waveforms).
    #[arg(long = "x", value_name = "COLUMN")]
    pub x: Option<String>,
    /// The y columns (default: every A(...) or Q... column of a frequency
    /// response, every other column of a transient).
    #[arg(long = "y", value_name = "COLUMN", num_args = 1..)]
    pub y: Vec<String>,
    /// Of a raw file holding plots of several analyses (op, tran, ac), draw plot N
    /// (1-based, in file order).
    #[arg(long, value_name = "N")]
    pub raw_plot: Option<usize>,
    /// The plot title (default: the file names).
    #[arg(long)]
    pub title: Option<String>,
    /// Logarithmic y axis.
    #[arg(long)]
    pub logy: bool,
    /// Image width (pixels).
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
    /// Image height (pixels).
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Waveforms: plot from this time on (seconds).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Waveforms: plot up to this time (seconds).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Waveforms: plot only the last K drive periods (the steady state); the
    /// period comes from --omega or --period.
    #[arg(long, value_name = "K", conflicts_with_all = ["from", "to"],
          requires = "drive")]
    pub last_periods: Option<f64>,
    /// The drive's angular frequency, rad/s (for --last-periods).
    #[arg(
        long,
        value_name = "RAD_PER_S",
        group = "drive",
        requires = "last_periods"
    )]
    pub omega: Option<f64>,
    /// The drive's period, seconds (for --last-periods).
    #[arg(
        long,
        value_name = "SECONDS",
        group = "drive",
        requires = "last_periods"
    )]
    pub period: Option<f64>,
    /// Print nothing but errors on standard error.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The time window of `a`.
fn window(a: &PlotArgs) -> Result<TimeWindow, Box<dyn std::error::Error>> {
    for (name, v) in [("--from", a.from), ("--to", a.to)] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return Err(super::usage(format!(
                "{name} must be a finite time, got {v}"
            )));
        }
    }
    if let (Some(f), Some(t)) = (a.from, a.to)
        && f >= t
    {
        return Err(super::usage(format!("--from {f} must be below --to {t}")));
    }
    let last = match a.last_periods {
        None => None,
        Some(k) if !(k > 0.0 && k.is_finite()) => {
            return Err(super::usage(format!(
                "--last-periods must be positive, got {k}"
            )));
        }
        Some(k) => {
            let period = match (a.omega, a.period) {
                (Some(w), _) if w > 0.0 && w.is_finite() => 2.0 * std::f64::consts::PI / w,
                (_, Some(t)) if t > 0.0 && t.is_finite() => t,
                _ => {
                    return Err(super::usage(
                        "--last-periods needs a positive --omega (rad/s) or --period (s)",
                    ));
                }
            };
            Some(k * period)
        }
    };
    Ok(TimeWindow {
        from: a.from,
        to: a.to,
        last,
    })
}

pub fn run(a: &PlotArgs) -> Result<(), Box<dyn std::error::Error>> {
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| default_output(&a.files[0]));
    resona::plot::Format::from_path(&out).map_err(|e| super::usage(format!("-o: {e}")))?;
    let req = CsvPlot {
        x: a.x.clone(),
        y: a.y.clone(),
        title: a.title.clone(),
        opts: PlotOptions {
            width: a.width,
            height: a.height,
            log_y: a.logy,
        },
        window: window(a)?,
        raw_plot: a.raw_plot,
    };
    plot_csv(&a.files, &out, &req)?;
    if !a.quiet {
        eprintln!("plot: wrote {}", out.display());
    }
    Ok(())
}
