//! Subcommands of the `resona` binary; each lives in its own file.

mod plot;
mod run;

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
        Command::Plot(a) => plot::run(&a),
    }
}
