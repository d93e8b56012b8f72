//! `resona merge`: shard result files into the single-machine file.

use resona::campaign::merge::{MergeOptions, collect_inputs, merge_files, write_atomic};
use std::path::PathBuf;

/// Arguments of `resona merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard result files, or directories whose `*.csv` files are the shards.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged CSV (written atomically: temporary file, then rename).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// The number of data rows the merged file must have (e.g. points × sweeps of a frequency
    /// response, or Monte Carlo runs); without it only gaps the files show are detected.
    #[arg(long)]
    pub expect_rows: Option<usize>,
}

pub fn run(a: &MergeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let files = collect_inputs(&a.inputs)?;
    // Merging into one of the inputs would lose it on a later failure.
    let out_abs = std::path::absolute(&a.output)?;
    for f in &files {
        if std::path::absolute(f)? == out_abs {
            return Err(super::usage(format!(
                "the output {} is also an input; write the merged file elsewhere",
                a.output.display()
            )));
        }
    }
    let m = merge_files(
        &files,
        &MergeOptions {
            expect_rows: a.expect_rows,
        },
    )?;
    write_atomic(&a.output, &m.bytes)
        .map_err(|e| format!("cannot write {}: {e}", a.output.display()))?;
    eprintln!(
        "merge: {} rows from {} files into {}",
        m.rows,
        files.len(),
        a.output.display()
    );
    Ok(())
}
