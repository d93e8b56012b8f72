//! `resona hb`: harmonic-balance solutions of two coupled Duffing oscillators (paper Eq. 7).
//!
//! One CSV row per solution: `omega,A1,A2,theta1,theta2,stable,lambda1_re,lambda1_im,…,
//! lambda4_im,branch`. Amplitudes are peak values; θ_i are phase lags in radians
//! (`x_i ≈ A_i cos(ωt − θ_i)`); λ are the slow-flow eigenvalues; `branch` numbers the
//! solutions at one ω by increasing A2. ω is dimensionless.

use resona::campaign::sweep::LinearGrid;
use resona::duffing::hb::HbParams;
use std::io::Write;

/// Arguments of `resona hb`.
#[derive(clap::Args, Debug)]
pub struct HbArgs {
    /// Damping d.
    #[arg(long, default_value_t = 0.1)]
    pub d: f64,
    /// ω0².
    #[arg(long, default_value_t = 1.0)]
    pub w0sq: f64,
    /// Cubic stiffness β.
    #[arg(long, default_value_t = 1.0)]
    pub beta: f64,
    /// Coupling δ.
    #[arg(long, default_value_t = 1.0)]
    pub delta: f64,
    /// Drive amplitude f (peak).
    #[arg(long, default_value_t = 0.1)]
    pub f: f64,
    /// Frequency grid LO:HI:N (linear, dimensionless ω).
    #[arg(long, value_parser = LinearGrid::parse)]
    pub omega: LinearGrid,
    /// Output CSV file (default: standard output).
    #[arg(short, long)]
    pub output: Option<std::path::PathBuf>,
}

/// Solve at every ω of the grid and write one row per solution.
pub fn run(args: &HbArgs) -> Result<(), Box<dyn std::error::Error>> {
    if !(args.d > 0.0 && args.delta != 0.0 && args.f != 0.0) {
        return Err(super::usage("hb needs d > 0, delta != 0 and f != 0"));
    }
    let p = HbParams {
        d: args.d,
        w0sq: args.w0sq,
        beta: args.beta,
        delta: args.delta,
        f: args.f,
    };
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(std::io::BufWriter::new(std::fs::File::create(path)?)),
        None => Box::new(std::io::BufWriter::new(std::io::stdout())),
    };
    let mut wr = csv::Writer::from_writer(out);
    let mut header: Vec<String> = ["omega", "A1", "A2", "theta1", "theta2", "stable"]
        .map(String::from)
        .to_vec();
    for k in 1..=4 {
        header.push(format!("lambda{k}_re"));
        header.push(format!("lambda{k}_im"));
    }
    header.push("branch".into());
    wr.write_record(&header)?;
    let mut multi = 0;
    for w in args.omega.values() {
        let sols = p.solve(w);
        if sols.len() > 1 {
            multi += 1;
        }
        for s in sols {
            let mut rec = vec![
                format!("{w}"),
                format!("{:.10}", s.a1),
                format!("{:.10}", s.a2),
                format!("{:.8}", s.theta1),
                format!("{:.8}", s.theta2),
                s.stable.to_string(),
            ];
            for e in s.eigenvalues {
                rec.push(format!("{:.8}", e.re));
                rec.push(format!("{:.8}", e.im));
            }
            rec.push(s.branch.to_string());
            wr.write_record(&rec)?;
        }
    }
    wr.flush()?;
    eprintln!(
        "hb: {} frequencies, {} with several solutions",
        args.omega.n, multi
    );
    Ok(())
}
