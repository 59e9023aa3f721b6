#![allow(clippy::needless_range_loop)]
//! The command line's integration tests (they run the `slushsim` binary):
//! one binary, a module per feature (STYLE.md).

mod calibrate;
mod cli;
mod convergence;
mod figures;
mod figures_mu_slip;
mod hardening;
mod interrupt;
mod measure;
mod measure_import;
mod melting;
mod outputs;
mod pipes;
mod planar;
#[path = "../../../slushsim/tests/it/reference_values.rs"]
mod reference_values;
mod rolling;
mod structure;
mod study;
mod tiretest;

use std::path::PathBuf;

/// A fresh temporary directory, removed on drop.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("slushsim-test-")
        .tempdir()
        .unwrap()
}

/// `dir/summary.json`, parsed.
pub fn summary(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}
