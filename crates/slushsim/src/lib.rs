//! slushsim: the sub-block – slush layers – drum model of "Investigation of
//! tire force transmission on interaction with slush", with verified stiff
//! numerics.
//!
//! Layers, inside out: [`model`] (physics, no I/O) → [`solver`] (integrators)
//! → [`run`] (driver, observers, budgets) → [`claims`] (the paper's checks);
//! [`rolling`] runs the model as a rolling contact, one passage per wheel
//! revolution, for its μ̄(S_x) curve (MODEL.md section 17);
//! at the edge [`scenario`] (TOML files), [`output`] (CSV, JSON, atomic
//! writes) and [`csvfmt`] (numbers as CSV text, a leaf); the `slushsim` binary is the CLI.

// Index loops mirror the formulas of the numerical kernels (stage sums over
// i, j of a tableau); iterator chains would hide them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod calibrate;
pub mod claims;
pub mod convergence;
pub mod csvfmt;
pub mod figures;
pub mod lsq;
pub mod measure;
pub mod model;
pub mod output;
pub mod peak;
pub mod report;
pub mod rolling;
pub mod run;
pub mod scenario;
pub mod setup;
pub mod solver;
pub mod study;
pub mod tire;
pub mod tiretest;
pub mod trace;
