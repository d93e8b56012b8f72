//! `resona fourier`: Fourier analysis of transient output stored as CSV or as a raw file.
//!
//! The CSV's first column is `time` (seconds, or dimensionless), the header row names the
//! vectors. A raw file (ngspice, LTspice, Xyce or Resona; ASCII or binary) is read by its
//! header: its transient plot's `time` scale and the named vectors. For each `--vector` the harmonics `k = 0..=K` of the fundamental are computed over
//! a whole number of periods by exact integration of a cubic spline through the (possibly
//! non-uniform) samples. Output columns: `vector,k,freq_hz,omega,amplitude,phase_deg,thd`,
//! where `freq_hz = kω/2π`, `omega = kω` (rad/s), `amplitude` is the **peak** value (k = 0:
//! the mean), `phase_deg` is the cosine phase in degrees relative to `t = 0`
//! (`y ≈ Σ A_k cos(kωt + φ_k)`), and `thd = sqrt(Σ_{k≥2} A_k²)/A_1` as a ratio.

use resona::signal::fourier::{fourier_coefficients, thd};
use std::f64::consts::PI;
use std::io::Write;

/// Arguments of `resona fourier`.
#[derive(clap::Args, Debug)]
pub struct FourierArgs {
    /// CSV file with a `time` column first and one column per vector, or a raw file
    /// (ngspice, LTspice, Xyce, Resona) with a transient plot.
    pub file: std::path::PathBuf,
    /// Vector (column name) to analyse; may be repeated.
    #[arg(long = "vector", required = true)]
    pub vectors: Vec<String>,
    /// Fundamental angular frequency in rad/s.
    #[arg(long, conflicts_with = "freq", required_unless_present = "freq")]
    pub omega: Option<f64>,
    /// Fundamental frequency in Hz.
    #[arg(long)]
    pub freq: Option<f64>,
    /// Number of whole periods to analyse.
    #[arg(long, default_value_t = 1)]
    pub periods: usize,
    /// Start of the window (same unit as `time`); default: the last periods of the data.
    #[arg(long, conflicts_with = "last")]
    pub from: Option<f64>,
    /// Analyse the last `--periods` periods of the data (the default).
    #[arg(long)]
    pub last: bool,
    /// Highest harmonic number.
    #[arg(long, default_value_t = 9)]
    pub harmonics: usize,
    /// Output CSV file (default: standard output).
    #[arg(short, long)]
    pub output: Option<std::path::PathBuf>,
}

/// Read the CSV, analyse each vector, write the table and print THD on stderr.
pub fn run(args: &FourierArgs) -> Result<(), Box<dyn std::error::Error>> {
    let omega = match (args.omega, args.freq) {
        (Some(w), _) => w,
        (None, Some(f)) => 2.0 * PI * f,
        (None, None) => return Err(super::usage("give --omega or --freq")),
    };
    let bytes = std::fs::read(&args.file)
        .map_err(|e| format!("cannot read {}: {e}", args.file.display()))?;
    let (t, data) = if resona::output::looks_like_raw(&bytes) {
        raw_columns(args, &bytes)?
    } else {
        csv_columns(args, &bytes)?
    };
    analyse(args, omega, &t, &data)
}

/// A time scale and one column per `--vector`.
type Columns = (Vec<f64>, Vec<Vec<f64>>);

/// The transient plot of a raw file: its time scale and the `--vector`s (real parts).
fn raw_columns(args: &FourierArgs, bytes: &[u8]) -> Result<Columns, Box<dyn std::error::Error>> {
    let file = args.file.display();
    let plots = resona::output::read_raw(bytes).map_err(|e| format!("{file}: {e}"))?;
    let tran: Vec<_> = (plots.iter())
        .filter(|p| p.kind == resona::output::PlotKind::Tran)
        .collect();
    let plot = match tran.as_slice() {
        [p] => *p,
        [] => {
            return Err(format!(
                "{file}: no transient plot (the raw file has {} plot(s))",
                plots.len()
            )
            .into());
        }
        _ => {
            return Err(format!(
                "{file}: {} transient plots; give a file with one",
                tran.len()
            )
            .into());
        }
    };
    if plot.step_ranges().len() > 1 {
        return Err(format!(
            "{file}: a stepped plot ({} runs); give a file with one run",
            plot.step_ranges().len()
        )
        .into());
    }
    let mut data = Vec::new();
    for v in &args.vectors {
        let vector = plot.vector(v).ok_or_else(|| {
            let names: Vec<&str> = plot.vectors.iter().map(|x| x.name.as_str()).collect();
            format!(
                "{file}: vector '{v}' not found; vectors: {}",
                names.join(", ")
            )
        })?;
        data.push(vector.values.real());
    }
    Ok((plot.scale.clone(), data))
}

/// The `time` column and the `--vector` columns of a CSV.
fn csv_columns(args: &FourierArgs, bytes: &[u8]) -> Result<Columns, Box<dyn std::error::Error>> {
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let headers: Vec<String> = rd.headers()?.iter().map(|s| s.to_string()).collect();
    if headers.is_empty() || !headers[0].eq_ignore_ascii_case("time") {
        return Err(format!(
            "{}: first column must be 'time', found '{}'",
            args.file.display(),
            headers.first().map(String::as_str).unwrap_or("")
        )
        .into());
    }
    let mut cols = Vec::new();
    for v in &args.vectors {
        let idx = headers
            .iter()
            .position(|h| h == v)
            .or_else(|| headers.iter().position(|h| h.eq_ignore_ascii_case(v)))
            .ok_or_else(|| format!("vector '{v}' not found; columns: {}", headers.join(", ")))?;
        cols.push(idx);
    }
    let mut t = Vec::new();
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    for (line, rec) in rd.records().enumerate() {
        let rec = rec?;
        let parse = |i: usize| -> Result<f64, String> {
            rec.get(i)
                .ok_or_else(|| format!("row {}: missing column {}", line + 2, i + 1))?
                .parse::<f64>()
                .map_err(|e| format!("row {}: {e}", line + 2))
        };
        t.push(parse(0)?);
        for (k, &c) in cols.iter().enumerate() {
            data[k].push(parse(c)?);
        }
    }
    Ok((t, data))
}

/// Analyses each vector and writes the table.
fn analyse(
    args: &FourierArgs,
    omega: f64,
    t: &[f64],
    data: &[Vec<f64>],
) -> Result<(), Box<dyn std::error::Error>> {
    if t.is_empty() {
        return Err("no data rows".into());
    }
    let span = args.periods as f64 * 2.0 * PI / omega;
    let t_start = match args.from {
        Some(t0) => t0,
        None => t[t.len() - 1] - span,
    };
    let out: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(std::io::BufWriter::new(std::fs::File::create(p)?)),
        None => Box::new(std::io::BufWriter::new(std::io::stdout())),
    };
    let mut wr = csv::Writer::from_writer(out);
    wr.write_record([
        "vector",
        "k",
        "freq_hz",
        "omega",
        "amplitude",
        "phase_deg",
        "thd",
    ])?;
    for (k, v) in args.vectors.iter().enumerate() {
        let h = fourier_coefficients(t, &data[k], omega, t_start, args.periods, args.harmonics)
            .map_err(|e| format!("{v}: {e}"))?;
        let d = thd(&h);
        for c in &h {
            let w = c.k as f64 * omega;
            wr.write_record([
                v.clone(),
                c.k.to_string(),
                format!("{:.9e}", w / (2.0 * PI)),
                format!("{w:.9e}"),
                format!("{:.9e}", c.amplitude),
                format!("{:.6}", c.phase.to_degrees()),
                format!("{d:.6e}"),
            ])?;
        }
        eprintln!(
            "{v}: fundamental {:.6e} (peak), THD {:.4}% over [{t_start}, {}]",
            h.get(1).map(|x| x.amplitude).unwrap_or(f64::NAN),
            100.0 * d,
            t_start + span
        );
    }
    wr.flush()?;
    Ok(())
}
