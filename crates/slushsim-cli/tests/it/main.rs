#![allow(clippy::needless_range_loop)]
//! The command line's integration tests (they run the `slushsim` binary):
//! one binary with a module per feature (one link for all of them,
//! and shared helpers such as the temp-dir helper in one place).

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
mod rolling;
mod structure;
mod study;
mod tiretest;

// the helpers shared with the library's tests (crates/slushsim-testkit)
pub use slushsim_testkit::{reference_values, summary, tempdir, write};
