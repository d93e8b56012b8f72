//! Helpers shared by the integration tests (each test crate uses a subset).
#![allow(dead_code)]

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The vendors' TL082/AD633 model files: `$RESONA_VENDOR_MODELS`, default
/// ../shared/vendor-models; panics saying so when they are missing.
pub fn vendor_dir() -> PathBuf {
    let dir = std::env::var_os("RESONA_VENDOR_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/vendor-models"));
    assert!(
        dir.join("TL082.mod").is_file() && dir.join("AD633.sub").is_file(),
        "the vendor models (TL082.mod, AD633.sub) are not in {}; set RESONA_VENDOR_MODELS",
        dir.display()
    );
    dir
}
