//! Resona command-line entry point.

mod cli;

// Re-export the library modules at the crate root so `crate::…` paths in `cli` resolve the
// same way whether `cli` lives in the binary or the library.
use resona::{duffing, fourier, response};

use clap::{Parser, Subcommand};

/// Resona: a SPICE-compatible circuit simulator.
#[derive(Parser, Debug)]
#[command(name = "resona", version, about)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Frequency sweep of the ideal coupled-Duffing equations.
    Duffing(cli::duffing::DuffingArgs),
    /// Harmonic-balance solutions for two coupled Duffing oscillators.
    Hb(cli::hb::HbArgs),
    /// Fourier analysis of a CSV transient.
    Fourier(cli::fourier::FourierArgs),
}

fn main() {
    let cli = Cli::parse();
    let r = match &cli.cmd {
        Cmd::Duffing(a) => cli::duffing::run(a),
        Cmd::Hb(a) => cli::hb::run(a),
        Cmd::Fourier(a) => cli::fourier::run(a),
    };
    if let Err(e) = r {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
