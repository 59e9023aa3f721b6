#![allow(clippy::needless_range_loop)]
//! Integration tests: one binary, a module per feature (STYLE.md).

mod analytic;
mod calibrate;
mod claims;
mod cli;
mod convergence;
mod figures;
mod figures_mu_slip;
mod fuzz_props;
mod hardening;
mod interrupt;
mod known_answers;
mod measure;
mod measure_import;
mod measure_known;
mod melting;
mod outputs;
mod physics;
mod pipes;
mod reference_run;
mod reference_values;
mod rolling;
mod scipy;
mod scipy_values;
mod study;

use std::path::PathBuf;

/// A fresh temporary directory, removed on drop.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("slushsim-test-")
        .tempdir()
        .unwrap()
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}
