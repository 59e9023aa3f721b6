#![allow(clippy::needless_range_loop)]
//! The library's integration tests: one binary with a module per feature
//! (one link for all of them, and shared helpers in one place).

mod analytic;
mod claims;
mod known_answers;
mod measure_known;
mod mf61_reference;
mod physics;
mod planar;
mod planar_scipy;
mod planar_scipy_values;
mod reference_run;
mod rodas5p;
mod rolling;
mod scipy;
mod scipy_values;
mod structure;
mod study;
mod summaries;
mod tire;
mod tiretest;

// the helpers shared with the command line's tests (crates/slushsim-testkit)
pub use slushsim_testkit::{reference_values, tempdir, write};
