//! `resona gen`: netlist generators.

use resona::duffing::generate::{ChainModel, ChainSpec, chain_netlist};
use std::path::PathBuf;

/// What to generate.
#[derive(clap::Subcommand, Debug)]
pub enum GenWhat {
    /// The chain of n coupled Duffing cells, only cell 1 driven.
    #[command(
        after_help = "Examples:\n  resona gen chain --n 60 --d 0.05 -o chain60.cir\n  resona gen chain --n 10 --d 0.05 --model vendor -o chain10_vendor.cir\n  resona gen chain --n 60 --d 0.05 --model vendor --method gear --maxord 4 -o chain60_vendor.cir"
    )]
    Chain(ChainArgs),
}

/// Op-amp/multiplier models of a generated chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Ideal op-amps (VCVS) and behavioural multipliers.
    Ideal,
    /// Resona's TL082-like/AD633-like models (`.include models/*.lib`), ±15 V.
    Behavioral,
    /// The vendors' TL082/AD633 macromodels (`.include TL082.mod`, `AD633.sub`;
    /// run with `-I DIR` or `RESONA_VENDOR_MODELS`), ±15 V.
    Vendor,
}

/// Integration method of a generated netlist.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The trapezoidal rule.
    Trap,
    /// Variable-step BDF (Gear) up to `--maxord`.
    Gear,
}

/// Arguments of `resona gen chain`.
#[derive(clap::Args, Debug)]
pub struct ChainArgs {
    /// Number of cells.
    #[arg(long)]
    pub n: usize,
    /// Damping d (R1 = R/d).
    #[arg(long, default_value_t = 0.1)]
    pub d: f64,
    /// ω0² (restoring resistor R/(ω0² + δ) at the ends, R/(ω0² + 2δ) inside).
    #[arg(long, default_value_t = 1.0)]
    pub w0sq: f64,
    /// Cubic stiffness β (R3 = R/β).
    #[arg(long, default_value_t = 1.0)]
    pub beta: f64,
    /// Coupling δ (RC = R/δ).
    #[arg(long, default_value_t = 1.0)]
    pub delta: f64,
    /// Drive amplitude f, volts peak.
    #[arg(long, default_value_t = 0.1)]
    pub f: f64,
    /// Drive frequency ω·RC (dimensionless).
    #[arg(long, default_value_t = 1.08)]
    pub omega: f64,
    /// Transient length in drive periods (0: no .tran line).
    #[arg(long, default_value_t = 200)]
    pub periods: usize,
    /// TMAX = T/steps.
    #[arg(long, default_value_t = 100)]
    pub steps: usize,
    /// Op-amp and multiplier models.
    #[arg(long, value_enum, default_value = "ideal")]
    pub model: ModelArg,
    /// Integration method written into the netlist (`.options method=`):
    /// trap (SPICE's default) or gear.
    #[arg(long, value_enum, default_value = "trap")]
    pub method: MethodArg,
    /// Highest Gear order, 1 to 6 (`.options maxord=`; with `--method gear`,
    /// default 2). Order 4 removes most of the trapezoidal rule's phase
    /// error at TMAX = T/100 (docs/analyses.md).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=6))]
    pub maxord: Option<u8>,
    /// Output netlist (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

pub fn run(w: &GenWhat) -> Result<(), Box<dyn std::error::Error>> {
    match w {
        GenWhat::Chain(a) => {
            let gear_order = match (a.method, a.maxord) {
                (MethodArg::Gear, k) => Some(k.map_or(2, usize::from)),
                (MethodArg::Trap, None) => None,
                (MethodArg::Trap, Some(_)) => {
                    return Err(super::usage("--maxord applies to --method gear"));
                }
            };
            let spec = ChainSpec {
                n: a.n,
                d: a.d,
                w0sq: a.w0sq,
                beta: a.beta,
                delta: a.delta,
                f: a.f,
                omega: a.omega,
                periods: a.periods,
                steps: a.steps,
                model: match a.model {
                    ModelArg::Ideal => ChainModel::Ideal,
                    ModelArg::Behavioral => ChainModel::Behavioral,
                    ModelArg::Vendor => ChainModel::Vendor,
                },
                gear_order,
                ..ChainSpec::default()
            };
            let text = chain_netlist(&spec).map_err(super::usage)?;
            match &a.output {
                Some(p) => std::fs::write(p, text)
                    .map_err(|e| format!("cannot write {}: {e}", p.display()))?,
                None => print!("{text}"),
            }
            Ok(())
        }
    }
}
