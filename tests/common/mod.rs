//! Helpers shared by the integration tests (each test binary uses a subset): the `resona`
//! binary, the repository root, the vendor-model folder and its skip rule, ngspice tables, and
//! the plot checks ([`plot`]).
#![allow(dead_code)]

use resona::elaborate::{ElaborateOptions, Elaborated, elaborate_with};
use std::path::{Path, PathBuf};
use std::process::Command;

pub mod plot;

/// The `resona` binary built with these tests.
pub fn resona() -> Command {
    Command::new(env!("CARGO_BIN_EXE_resona"))
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The vendors' TL082/AD633 model files: `$RESONA_VENDOR_MODELS`, default
/// ../shared/vendor-models (also when the variable is set but empty). They are third-party and not part of the
/// repository: when they are missing this prints why the calling test is
/// skipped and returns `None`, unless `RESONA_REQUIRE_VENDOR_MODELS=1`
/// (set by `.ci/run`), which makes a missing folder a failure.
pub fn vendor_models() -> Option<PathBuf> {
    let dir = std::env::var_os("RESONA_VENDOR_MODELS")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/vendor-models"));
    if dir.join("TL082.mod").is_file() && dir.join("AD633.sub").is_file() {
        return Some(dir);
    }
    let reason = format!(
        "the vendor models (TL082.mod, AD633.sub) are not in {}; set RESONA_VENDOR_MODELS to their folder",
        dir.display()
    );
    if std::env::var("RESONA_REQUIRE_VENDOR_MODELS").is_ok_and(|v| v == "1") {
        panic!("{reason} (RESONA_REQUIRE_VENDOR_MODELS=1)");
    }
    eprintln!("skipped: {reason}");
    None
}

/// The vendor model folder for a test that has already checked, with
/// [`vendor_models`], that it is there.
pub fn vendor_dir() -> PathBuf {
    vendor_models().expect("vendor models checked by the caller")
}

/// Returns from the calling test, saying why, when the vendor models are
/// missing (see [`vendor_models`]).
#[macro_export]
macro_rules! needs_vendor_models {
    () => {
        if common::vendor_models().is_none() {
            return;
        }
    };
}

/// ngspice `wrdata` output with `wr_singlescale` and `wr_vecnames`: a header
/// line of names, then rows of numbers.
pub fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The shipped Duffing pair (`netlists/duffing_pair.cir`) with its drive at
/// ω·RC = `wn`.
pub fn duffing_pair_at(wn: f64) -> Elaborated {
    let path = root().join("netlists/duffing_pair.cir");
    let deck = resona::netlist::parse_file(&path, &Default::default()).unwrap();
    let mut eo = ElaborateOptions::default();
    eo.param_overrides.insert("wn".into(), wn);
    elaborate_with(&deck, &eo).unwrap()
}
