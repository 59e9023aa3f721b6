//! A study as `slushsim study` runs it, the steps every front takes (the
//! command line's `crates/slushsim-cli/src/cli/study.rs` and the Python package): the plan from
//! a file or text ([`plan_from_text`]), the output directory checked, the
//! points run, a shard's counts written or the study finished ([`run`]),
//! and the figures drawn into `DIR/figures` ([`draw_figures`]). How
//! progress shows and what is printed stay with the front end.

use std::path::Path;

use super::exec::{StudyWriter, run_local};
use super::{
    ExecOptions, ExecOutcome, Plan, Progress, Shard, StudyData, StudyError, StudyInfo,
    finish_if_complete, load, parse_study, write_shard_info,
};
use crate::figures::Figure;

/// Reads, checks and lays out study text (`name` names it in messages;
/// its relative paths, the base scenario, start at `base`).
pub fn plan_from_text(text: &str, name: &str, base: &Path) -> Result<Plan, StudyError> {
    Plan::new(&parse_study(text, name, base)?)
}

/// How a [`run`] ended.
#[derive(Debug, Clone)]
pub enum Finished {
    /// One shard ran; its rows and `shards/K-of-N.json` are written, the
    /// study is finished by `study merge` once every shard is done.
    Shard(ExecOutcome),
    /// Every point is done: runs.csv sorted, study.json (and the
    /// sensitivity indices) written.
    Complete {
        /// What the run did.
        outcome: ExecOutcome,
        /// study.json (boxed: it holds the whole plan).
        info: Box<StudyInfo>,
    },
}

impl Finished {
    /// What the invocation ran.
    pub fn outcome(&self) -> &ExecOutcome {
        match self {
            Finished::Shard(o) | Finished::Complete { outcome: o, .. } => o,
        }
    }
}

/// The writer of `plan`'s rows in `out` (created if missing; an
/// interrupted study resumes): the directory checked, claimed and locked
/// ([`StudyWriter::open`]). Run its points with [`super::exec::run_local`]
/// or any executor, then [`complete`].
pub fn open(plan: &Plan, out: &Path, shard: Option<Shard>) -> Result<StudyWriter, StudyError> {
    if out.exists() && !out.is_dir() {
        return Err(StudyError::Io {
            path: out.display().to_string(),
            message: "exists and is not a directory; choose a directory name".into(),
        });
    }
    StudyWriter::open(plan, out, shard)
}

/// After the points of `w` ran: writes the shard's counts or, with every
/// point done, finishes the study, still holding the lock. A
/// single-process run that ends with points missing is
/// [`StudyError::Incomplete`].
pub fn complete(w: &StudyWriter) -> Result<Finished, StudyError> {
    let outcome = w.outcome();
    if let Some(s) = w.shard() {
        write_shard_info(w.out(), s, &outcome)?;
        return Ok(Finished::Shard(outcome));
    }
    match finish_if_complete(w.plan(), w.out(), &outcome)? {
        Some(info) => Ok(Finished::Complete {
            outcome,
            info: Box::new(info),
        }),
        None => Err(StudyError::Incomplete {
            file: outcome.rows_file.display().to_string(),
        }),
    }
}

/// Runs the points of `plan` not yet done into `out` on local threads
/// ([`open`], [`super::exec::run_local`], [`complete`]).
pub fn run(
    plan: &Plan,
    out: &Path,
    opts: &ExecOptions,
    progress: &dyn Progress,
) -> Result<Finished, StudyError> {
    let mut w = open(plan, out, opts.shard)?;
    run_local(&mut w, opts.threads, progress)?;
    complete(&w)
}

/// The figures of a finished study directory, rendered (not written).
pub fn figures(d: &StudyData) -> Result<Vec<Figure>, StudyError> {
    crate::figures::study::render(d).map_err(StudyError::Figures)
}

/// Reads the finished study in `dir` and draws its figures into
/// `dir/figures` (PNG and SVG); returns the study and how many figures.
pub fn draw_figures(dir: &Path) -> Result<(StudyData, usize), StudyError> {
    let d = load(dir)?;
    let figs = figures(&d)?;
    let n = crate::output::write_figures(dir, &figs).map_err(|e| StudyError::Io {
        path: dir.join("figures").display().to_string(),
        message: e.to_string(),
    })?;
    Ok((d, n))
}

/// Writes `dir/report.html` of the finished study in `dir` (its figures
/// embedded); returns the page's path.
pub fn write_report(dir: &Path) -> Result<std::path::PathBuf, StudyError> {
    let d = load(dir)?;
    let figs = figures(&d)?;
    let path = dir.join("report.html");
    crate::output::write_atomic(&path, super::report::html(&d, &figs).as_bytes()).map_err(|e| {
        StudyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    })?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Quiet;

    const STUDY: &str = "[run]\nduration = 0.05\noutput_interval = 0.01\n[design]\nkind = \"grid\"\n\
                         [[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.34]\n";

    #[test]
    fn a_study_from_text_runs_finishes_and_refuses_a_file_as_its_directory() {
        let dir = tempfile::tempdir().unwrap();
        let plan = plan_from_text(STUDY, "inline", dir.path()).unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = run(&plan, &file, &ExecOptions::default(), &Quiet)
            .unwrap_err()
            .to_string();
        assert!(e.contains("f: exists and is not a directory"), "{e}");
        let out = dir.path().join("s");
        match run(&plan, &out, &ExecOptions::default(), &Quiet).unwrap() {
            Finished::Complete { outcome, info } => {
                assert_eq!((outcome.ran, info.ok, info.failed), (2, 2, 0));
            }
            Finished::Shard(_) => panic!("no shard was asked for"),
        }
        // the same study again resumes: nothing left to run
        let again = run(&plan, &out, &ExecOptions::default(), &Quiet).unwrap();
        assert_eq!(again.outcome().ran, 0);
        assert_eq!(again.outcome().already_done, 2);
        let e = plan_from_text(
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v9\"\nvalues = [1]\n",
            "inline",
            dir.path(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("inline") && e.contains("mu_v9"), "{e}");
    }
}
