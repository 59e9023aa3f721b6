//! slushsim: the sub-block – slush layers – drum model of "Investigation of
//! tire force transmission on interaction with slush", with verified stiff
//! numerics, and the tools around it: drum-test measurements, calibration,
//! studies with Sobol' indices, the rolling contact's μ̄(S_x), the planar
//! model with a virtual tire test and its Magic Formula 6.1 file.
//!
//! The model as implemented, every equation and default, is `docs/model.md`;
//! the user guide is `docs/guide/` (one chapter per task, named below); the
//! choices where the paper is silent are `docs/decisions.md`. The `slushsim`
//! command line (crate `slushsim-cli`) and the Python package (`python/`)
//! call the entry points below and nothing else.
//!
//! # Run the reference scenario
//!
//! A [`Scenario`] holds every parameter, each defaulting to the reference
//! value (docs/model.md §11); [`Scenario::build`] checks them and makes the
//! [`Model`]; [`run()`] integrates it and hands every output sample to an
//! [`Observer`] (here a [`Recorder`], which keeps them in memory). The
//! [`RunResult`] says why the run stopped, how much work it took, the energy
//! budget, the peak of F_T/F_n located on the solution and the paper's claims
//! C1–C4 ([`claims`]). Guide: `docs/guide/getting-started.md`.
//!
//! ```
//! use slushsim::{Recorder, Scenario, run};
//!
//! let mut sc = Scenario::default(); // the reference scenario
//! sc.run.duration = 0.05; // 50 ms of model time [s] (the paper runs 14 s)
//! let model = sc.build("reference")?;
//! let mut rec = Recorder::default();
//! let res = run(&model, &sc.run, &sc.solver, &mut rec)?;
//! assert_eq!(res.samples, 51); // every 1 ms, both ends included
//! assert_eq!(rec.len(), res.samples);
//! assert!(res.budget.relative_residual.abs() < 1e-6); // the energy budget closes
//! println!("F_T/F_n peaks at {:.4} at t = {:.4} s", res.peak.force_coefficient, res.peak.t);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Numerical knobs are one struct with a `Default`, [`SolverOptions`]
//! (`[solver]`: RODAS4 by default, Rodas5P, DOPRI5, fixed-step RK4;
//! [`solver`]); the run's duration and output interval are [`RunOptions`]
//! (`[run]`). [`solver::Stats`] counts steps and evaluations; a failure is a
//! [`RunError`], never a panic.
//!
//! # A scenario file
//!
//! [`Scenario::from_toml`] reads a TOML scenario (unknown keys and wrong types
//! are errors naming the key), [`Scenario::with_values`] sets
//! `section.key=value` assignments ([`scenario::keys`]), [`Scenario::resolved`]
//! makes every default explicit, and [`setup::RunSetup`] plans a run as
//! `slushsim run` does (a `[measurement]` that drives it included). Guide:
//! `docs/guide/scenarios.md`.
//!
//! ```
//! use slushsim::Scenario;
//! use slushsim::scenario::keys::parse_assignment;
//!
//! let sc = Scenario::from_toml("[run]\nduration = 0.02\n\n[friction]\nmu_v0 = 0.3\n", "wet.toml")?;
//! assert_eq!(sc.run.duration, 0.02);
//! let sc = sc.with_values(&[parse_assignment("column.layers=18")?])?;
//! assert_eq!(sc.column.layers, 18);
//! let err = Scenario::from_toml("[run]\nduraton = 1.0\n", "typo.toml").unwrap_err();
//! assert!(err.to_string().contains("duraton"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Analyse a drum measurement
//!
//! [`measure::csv::parse`] reads a drum-test CSV file into a [`Measurement`]
//! (SI channels, checked, with warnings when a unit looks wrong);
//! [`Measurement::from_arrays`] makes one from arrays in memory.
//! [`Measurement::analyze`] derives S_x, μ_x and F_n, optionally low-passed,
//! and the summary of `measurement.json`;
//! [`output::measurement::fit_measured`] fits the Magic Formula μ_x(S_x) and
//! writes its `.tir` file. [`measure::synth`] and [`measure::twin`] make
//! synthetic tests. Guide: `docs/guide/measurements.md`.
//!
//! ```
//! use slushsim::measure::{AnalysisOptions, ImportOptions, csv};
//!
//! let text = "t,F_z,F_x,V_T,V_dr\n\
//!             0.000,4000,0,10.0,10\n0.001,4000,200,10.1,10\n0.002,4000,400,10.2,10\n\
//!             0.003,4000,300,10.3,10\n0.004,4000,200,10.4,10\n";
//! let m = csv::parse(text, "drum.csv", &ImportOptions::default())?;
//! let a = m.analyze(&AnalysisOptions::default())?;
//! assert_eq!(a.summary.samples, 5);
//! assert!((a.summary.peak_force_coefficient - 0.1).abs() < 1e-12); // μ_x = F_x/F_z
//! assert!((a.summary.peak_slip - 0.02).abs() < 1e-12); // S_x = (V_T − V_dr)/V_dr
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Calibrate
//!
//! [`calibrate()`] fits the parameters of [`CalibrationOptions`] so that the
//! model driven by a measurement reproduces its μ_x: a global phase, local
//! Levenberg–Marquardt refinements, then standard errors, correlations,
//! optional profile-likelihood and bootstrap intervals and the warnings that
//! say which values the test does not determine ([`Calibration`],
//! `calibration.json`). [`setup::CalibrationInput`] assembles the inputs as
//! `slushsim calibrate` does. Guide: `docs/guide/calibration.md`.
//!
//! ```no_run
//! use slushsim::measure::{ImportOptions, csv};
//! use slushsim::{CalibrationOptions, Scenario, calibrate};
//!
//! let text = std::fs::read_to_string("drum_test.csv")?;
//! let m = csv::parse(&text, "drum_test.csv", &ImportOptions::default())?;
//! let o = CalibrationOptions {
//!     parameters: slushsim::calibrate::parse_fit_list("friction.mu_v0=0.2:0.5")?,
//!     ..CalibrationOptions::default()
//! };
//! let cal = calibrate(&Scenario::default(), &m, &o)?;
//! for p in &cal.parameters {
//!     println!("{} = {} ± {} (determined: {})", p.key, p.value, p.standard_error, p.determined);
//! }
//! for w in &cal.warnings {
//!     println!("warning: {}", w.message);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # A study and its Sobol' indices
//!
//! A study file names a base scenario, the parameters and a design (grid,
//! Latin hypercube, Saltelli's Sobol' design, a CSV list):
//! [`plan_from_text`] (or [`study::read_study_file`]) lays it out as a
//! [`Plan`], [`study::run`] runs its points on local threads (resumable,
//! shardable across a cluster, [`study::merge`]), and [`study::load`] reads a
//! finished directory back as [`study::StudyData`], with the Sobol' indices
//! and their bootstrap intervals ([`study::sensitivity`]) and a warning when
//! they are too imprecise to use. Guide: `docs/guide/studies.md`.
//!
//! ```
//! use slushsim::study::{self, ExecOptions, Quiet};
//!
//! let text = "[run]\nduration = 0.01\n\n[design]\nkind = \"sobol\"\nn = 8\n\
//!             [analysis]\nbootstrap = 50\n\
//!             [[parameter]]\nkey = \"friction.mu_v0\"\ndistribution = \"uniform\"\nlow = 0.25\nhigh = 0.35\n\
//!             [[parameter]]\nkey = \"sub_block.stiffness\"\ndistribution = \"uniform\"\nlow = 15e3\nhigh = 25e3\n";
//! let plan = slushsim::plan_from_text(text, "sobol.toml", std::path::Path::new(""))?;
//! assert_eq!(plan.len(), 8 * (2 + 2)); // Saltelli: n (k + 2) runs
//! let dir = tempfile::tempdir()?;
//! study::run(&plan, dir.path(), &ExecOptions::default(), &Quiet)?;
//! let s = study::load(dir.path())?.sensitivity.expect("a Sobol' design has indices");
//! assert_eq!(s.metrics[0].indices.first.len(), 2); // S_1 of each parameter
//! assert!(!s.warnings.is_empty()); // n = 8 base samples: far too few to trust
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The rolling μ̄(S_x)
//!
//! With `contact.mode = "rolling"` the tread block passes through the contact
//! patch once per wheel revolution:
//! [`rolling()`] simulates the passages and gives the mean force
//! coefficient μ̄ of each, the μ̄(S_x) curve, its peak and slip stiffness
//! ([`RollingResult`]); [`rolling::from_scenario`] builds and runs a
//! scenario; [`rolling::set`] makes the files of a rolling run. Guide:
//! `docs/guide/rolling.md`.
//!
//! # The planar model, the virtual tire test and the MF 6.1 file
//!
//! A slip angle (`drive.slip_angle`, docs/model.md §18) makes the model
//! planar: lateral layer and sub-block motion, F_y, μ_y and the aligning
//! moment ([`model::planar`]). [`rolling::steady_state`] holds one condition
//! until the passages settle; [`tiretest::run`] runs a `[tire_test]` matrix
//! of loads × slips × slip angles as a study and fits a Magic Formula 6.1
//! tire to it ([`tire::fit_mf61`], docs/model.md §19), written as a `.tir`
//! property file ([`tire::write_tir`]; [`tire::read_tir`] reads one, and
//! [`tire::evaluate`] gives its forces). Guides: `docs/guide/planar.md`,
//! `docs/guide/tire-file.md`.
//!
//! ```
//! use slushsim::tire::{Mf61, evaluate};
//!
//! // a tire with every coefficient neutral, at F_z0 = 4000 N, R_0 = 0.3 m, 13.3 m/s
//! let tire = Mf61::neutral(4000.0, 0.3, 13.3);
//! let f = evaluate(&tire, 0.0, 0.0, 4000.0)?; // κ = 0, α = 0 rad, F_z = 4000 N
//! assert!(f.fx.abs() < 1e-9 && f.fy.abs() < 1e-9);
//! assert!(evaluate(&tire, 0.0, 0.0, -1.0).is_err()); // a negative load is refused
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The column and its convergence
//!
//! `column.formulation` chooses the paper's column, whose results depend on
//! the layer count N, or a mesh-consistent one that converges as N grows
//! ([`model::Formulation`]); [`convergence::study`] runs a scenario at
//! several N and reports the observed order, the Richardson estimate and the
//! error of the scenario's own N for every metric ([`convergence::ConvergenceResult`]).
//! Melting and liquid water (`[thermal]`) are [`model::thermal`]. Guides:
//! `docs/guide/column.md`, `docs/guide/melting.md`.
//!
//! # Outputs
//!
//! A run's files are written into a temporary directory and moved into place
//! when complete ([`output::resultdir::ResultDir`]): `timeseries.csv`,
//! streamed as the run goes ([`output::stream::CsvStream`]; every column and
//! unit defined once in [`output::columns`]), `summary.json`
//! ([`output::Summary`]), the figures ([`figures`]) and `report.html`
//! ([`report`]). Guide: `docs/guide/outputs.md`.
//!
//! # Modules
//!
//! Layers, inside out: [`model`] (the physics, no I/O) → [`solver`] (the
//! integrators) → [`mod@run`] (the driver, observers, budgets) → [`claims`] (the
//! paper's checks C1–C4), which locate and sign every peak alike (a
//! crate-private helper); [`trace`] is a lean integration of F_T/F_n for fits.
//! On top: [`measure`] (drum tests), [`lsq`] (bounded Levenberg–Marquardt),
//! [`mod@calibrate`], [`study`], [`mod@rolling`], [`tire`] (the MF 6.1 tire),
//! [`tiretest`] (the virtual tire test) and [`convergence`]. At the edge:
//! [`scenario`] (TOML files), [`setup`] (a run as the front ends plan it),
//! [`output`] (CSV, JSON, atomic writes; numbers as CSV text by a
//! crate-private leaf), [`figures`] (PNG and SVG) and [`report`] (HTML). The
//! `slushsim` binary is the CLI.

// Index loops mirror the formulas of the numerical kernels (stage sums over
// i, j of a tableau); iterator chains would hide them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod calibrate;
pub mod claims;
pub mod convergence;
pub(crate) mod csvfmt;
pub mod figures;
pub mod lsq;
pub mod measure;
pub mod model;
pub mod output;
pub(crate) mod peak;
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

// The names a user starts from, at the crate root; their modules keep them
// too (`slushsim::scenario::Scenario` and `slushsim::Scenario` are one type).
pub use calibrate::{CalibrateError, Calibration, CalibrationOptions, calibrate};
pub use measure::Measurement;
pub use model::{Model, ModelParams};
pub use rolling::{RollingResult, rolling};
pub use run::{Observer, Recorder, RunError, RunOptions, RunResult, run};
pub use scenario::{Scenario, ScenarioError};
pub use solver::SolverOptions;
pub use study::{Plan, StudyError, plan_from_text};
