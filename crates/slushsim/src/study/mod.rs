//! Studies: parameter sweeps and global sensitivity analysis over scenario
//! variants (issue 8; docs/model.md does not cover studies, docs/decisions.md
//! records the choices). A study file ([`plan`]) names a base scenario and
//! parameters by scenario key path ([`crate::scenario::Scenario::with_values`]);
//! a [`Plan`] lays out every design point ([`design`]); [`execute`] runs
//! them in parallel, appending one row per point to `runs.csv` (or to a
//! shard's file) so an interrupted study resumes where it stopped;
//! [`finish`] and [`merge`] write the sorted `runs.csv`, `study.json` and,
//! for a Sobol' design, the indices of [`sensitivity`]; [`front`] chains
//! these steps as the command line and the Python package take them.
//!
//! Layout of a study directory:
//! - `plan.json`: the plan as run (every point), the restart check
//! - `runs.csv`: one row per point, sorted by index when complete
//! - `runs.csv.lock`, `shards/K-of-N.csv.lock`: the writer of each rows file ([`lock`])
//! - `shards/K-of-N.csv`, `shards/K-of-N.json`: a shard's rows and counts
//! - `study.json`, `sensitivity.csv`, `sensitivity.json`, `figures/`, `report.html`
//! - `runs/<index>/`: kept full outputs (`keep`)

pub mod analysis;
pub mod design;
pub mod exec;
pub mod front;
pub mod lock;
pub mod metrics;
pub mod params;
pub mod plan;
pub mod report;
pub mod sensitivity;
pub mod steady;
pub mod table;

use thiserror::Error;

pub use analysis::{
    MergeOutcome, StudyData, StudyInfo, finish, finish_if_complete, load, merge, shard_from_env,
    write_shard_info,
};
pub use design::{Keep, Plan, Saltelli};
pub use exec::{
    ExecOptions, ExecOutcome, PointRunner, Progress, Quiet, Shard, StudyWriter, execute,
    execute_with, point_row, run_local, run_point,
};
pub use front::{Finished, complete, draw_figures, open, plan_from_text, run, write_report};
pub use lock::{Holder, WriterLock};
pub use metrics::{metric_names, metrics};
pub use params::ParameterError;
pub use plan::{TEMPLATE, parse_study, read_study_file};
pub use steady::{Runner, steady_metric_names};

/// Why a study could not be planned, run or merged.
#[derive(Debug, Error)]
pub enum StudyError {
    /// The study file is invalid: a key is missing, unknown, or its value out of range.
    #[error("study {file}: {key}: {message}")]
    Plan {
        /// The study file's name.
        file: String,
        /// The key concerned, e.g. `design.n`.
        key: String,
        /// What is wrong and what is valid.
        message: String,
    },
    /// A `[[parameter]]` of the study file cannot be used (its domain or
    /// distribution is invalid, or its key cannot be set in the base
    /// scenario).
    #[error("study {file}: parameter {key}: {error}")]
    Parameter {
        /// The study file's name.
        file: String,
        /// The parameter's scenario key path.
        key: String,
        /// What is wrong with it and what is valid.
        #[source]
        error: ParameterError,
    },
    /// Reading or writing a file or directory of the study failed.
    #[error("{path}: {message}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's message, or what the path should be.
        message: String,
    },
    /// The files of a kept run (`DIR/runs/<i>/`) cannot be written.
    #[error("cannot write {}: {error}", dir.display())]
    KeptRun {
        /// The kept run's directory, `DIR/runs/<i>`.
        dir: std::path::PathBuf,
        /// The operating system's error.
        #[source]
        error: std::io::Error,
    },
    /// A file the study wrote cannot be read back (a row that does not parse or does not belong to it).
    #[error("{file} line {line}: {message}")]
    Corrupt {
        /// The file.
        file: String,
        /// 1-based line in the file (0 when the problem is not one line's).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The output directory holds a study with another plan.
    #[error(
        "{dir} holds another study (its plan.json differs from this plan); use another output directory, or remove {dir} to start over"
    )]
    DifferentStudy {
        /// The output directory.
        dir: String,
    },
    /// A shard specification is not `K/N` with 0 ≤ K < N.
    #[error("shard: {message}")]
    Shard {
        /// What is wrong with it.
        message: String,
    },
    /// Merging found design points that no shard file holds.
    #[error(
        "merge {dir}: {count} of {total} design points are missing: {listing}; run those shards again (the same command resumes them), then merge"
    )]
    Missing {
        /// The study's directory.
        dir: String,
        /// The number of missing points.
        count: usize,
        /// The number of points of the plan.
        total: usize,
        /// The missing points' indices (shortened when long).
        listing: String,
    },
    /// Merging found a design point in more than one shard file.
    #[error("merge {dir}: design point {index} is in more than one file: {files}")]
    Duplicate {
        /// The study's directory.
        dir: String,
        /// The point's index in the design.
        index: usize,
        /// The files that hold it.
        files: String,
    },
    /// The directory holds no study (no `plan.json`, or no shard files).
    #[error("{dir}: {message}")]
    NotAStudy {
        /// The directory.
        dir: String,
        /// What was not found.
        message: String,
    },
    /// The study has not run all its points, so it cannot be analysed.
    #[error("{file} is not complete; run the same study again (it resumes where it stopped)")]
    Incomplete {
        /// The rows file.
        file: String,
    },
    /// Another process holds the rows file's writer lock.
    #[error("{file} is being written by another process: {holder}; {rule}")]
    Locked {
        /// The rows file.
        file: String,
        /// The holder: host, process id and start time.
        holder: String,
        /// What to do: wait for it, or remove a stale lock of another host.
        rule: String,
    },
    /// The run was cancelled (its [`Progress`] reported `cancelled`, e.g. on Ctrl-C) before every point was done; the done ones are kept.
    #[error(
        "interrupted: {done} of {points} design points are done and kept in {file}; run the same study again to resume from there"
    )]
    Interrupted {
        /// The rows file that keeps the done points.
        file: String,
        /// Points done.
        done: usize,
        /// Points of the plan (of this shard).
        points: usize,
    },
    /// Drawing the study's figures failed; the drawing's error is the
    /// source.
    #[error("cannot draw the study's figures: {0}")]
    Figures(#[source] crate::figures::FigureError),
}

/// Reads, checks and lays out a study file.
pub fn plan_from_file(path: &std::path::Path) -> Result<Plan, StudyError> {
    Plan::new(&read_study_file(path)?)
}
