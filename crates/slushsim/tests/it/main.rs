#![allow(clippy::needless_range_loop)]
//! The library's integration tests: one binary, a module per feature (STYLE.md).

mod analytic;
mod claims;
mod fuzz_props;
mod known_answers;
mod measure_known;
mod mf61_reference;
mod physics;
mod planar;
mod planar_scipy;
mod planar_scipy_values;
mod reference_run;
mod reference_values;
mod rolling;
mod scipy;
mod scipy_values;
mod structure;
mod study;
mod summaries;
mod tire;
mod tiretest;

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
