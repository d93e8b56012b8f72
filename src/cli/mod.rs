//! Subcommands of the `resona` binary; each lives in its own file.

mod fresp;
mod generate;
mod plot;
pub mod run;

use clap::{Parser, Subcommand};

/// Resona: a SPICE-compatible circuit simulator for nonlinear analog circuits.
#[derive(Parser, Debug)]
#[command(name = "resona", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a netlist's analyses (.op, .tran) and write the waveforms.
    #[command(
        after_help = "Examples:\n  resona run netlists/duffing_pair.cir -o pair.csv\n  resona run amp.cir -r amp.raw -I ../models"
    )]
    Run(run::RunArgs),
    /// Frequency response: periodic steady state at each drive frequency,
    /// swept up and down (both in parallel) so hysteresis shows.
    #[command(
        after_help = "Examples:\n  resona fresp netlists/duffing_pair.cir --source VDRV --omega 500:2800:47 --probe 'v(v1),v(v2)' -o fresp.csv\n  resona fresp amp.cir --source V1 --omega 100:10k:50 --hz --probe 'v(out)' --direction up"
    )]
    Fresp(fresp::FrespArgs),
    /// Generate netlists (the chain of n coupled Duffing cells).
    #[command(subcommand)]
    Gen(generate::GenWhat),
    /// Plot CSV results (frequency responses, waveforms, overlays) as PNG or SVG.
    #[command(
        after_help = "Examples:\n  resona plot sweep.csv -o sweep.svg\n  resona plot pair.csv --y 'v(v1)' --title 'oscillator 1'\n  resona plot circuit.csv ode.csv -o overlay.png"
    )]
    Plot(plot::PlotArgs),
}

/// Runs the chosen subcommand.
pub fn dispatch(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Fresp(a) => fresp::run(&a),
        Command::Gen(w) => generate::run(&w),
        Command::Plot(a) => plot::run(&a),
    }
}
