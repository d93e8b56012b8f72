//! `resona plot`: plots of the CSV files that `resona` writes.

use resona::plot::PlotOptions;
use resona::plot::table::{CsvPlot, default_output, plot_csv};
use std::path::PathBuf;

/// Arguments of `resona plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// CSV files: one gives a frequency response (columns sweep, omega, …) or
    /// waveforms (column time); two or more give an overlay.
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
    /// Print nothing but errors on standard error.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(a: &PlotArgs) -> Result<(), Box<dyn std::error::Error>> {
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| default_output(&a.files[0]));
    let req = CsvPlot {
        x: a.x.clone(),
        y: a.y.clone(),
        title: a.title.clone(),
        opts: PlotOptions {
            width: a.width,
            height: a.height,
            log_y: a.logy,
        },
    };
    plot_csv(&a.files, &out, &req)?;
    if !a.quiet {
        eprintln!("plot: wrote {}", out.display());
    }
    Ok(())
}
