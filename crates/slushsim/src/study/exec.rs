//! Running a study: every design point of this shard that the rows file does
//! not hold yet, in parallel (rayon), each appended as one whole row the
//! moment it finishes. A row depends only on the plan and its index, never
//! on the thread or shard that ran it (only `wall_s` is measured).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::StudyError;
use super::design::Plan;
use super::metrics::{RunMetrics, metric_names, metrics};
use super::table::{RowFile, csv_line, header, number, value_text};
use crate::run::RunError;
use crate::scenario::{Scenario, ScenarioError};

/// Shard K of N: the design points with index mod N = K (K from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, StudyError> {
        let bad = || StudyError::Shard {
            message: format!("`{text}` is not K/N with 0 ≤ K < N (e.g. --shard 0/4)"),
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n).map_err(|_| bad())
    }

    pub fn new(k: usize, n: usize) -> Result<Shard, StudyError> {
        if n == 0 || k >= n {
            return Err(StudyError::Shard {
                message: format!("shard {k} of {n}: needs 0 ≤ K < N"),
            });
        }
        Ok(Shard { k, n })
    }

    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }

    /// `K-of-N.csv`.
    pub fn file_name(&self) -> String {
        format!("{}-of-{}.csv", self.k, self.n)
    }
}

/// Receives progress; the CLI's progress bar.
pub trait Progress: Sync {
    /// Before the first run: points of this shard, how many are already done.
    fn start(&self, _total: usize, _done: usize, _failed: usize) {}
    /// After each run.
    fn run_done(&self, _ok: bool) {}
}

/// No progress reports.
pub struct Quiet;
impl Progress for Quiet {}

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct ExecOptions {
    /// Only this shard (default: every point, into runs.csv).
    pub shard: Option<Shard>,
    /// Worker threads (default: rayon's, one per core).
    pub threads: Option<usize>,
}

/// What an invocation did.
#[derive(Debug, Clone)]
pub struct ExecOutcome {
    /// Rows file written.
    pub rows_file: PathBuf,
    /// Design points of this shard.
    pub points: usize,
    /// Already done before this invocation.
    pub already_done: usize,
    /// Run now.
    pub ran: usize,
    /// Failed rows in the file (all invocations).
    pub failures: usize,
    /// Bytes of an incomplete last line dropped at the start.
    pub dropped_bytes: usize,
    /// Wall time of this invocation \[s\].
    pub wall_s: f64,
}

fn io(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes DIR/plan.json, or checks that the one there is this study's.
pub fn claim_dir(plan: &Plan, out: &Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let path = out.join("plan.json");
    if path.exists() {
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        let old: Plan = serde_json::from_str(&text).map_err(|e| io(&path, e))?;
        if !old.same_study(plan) {
            return Err(StudyError::DifferentStudy {
                dir: out.display().to_string(),
            });
        }
        return Ok(());
    }
    let json = serde_json::to_string(plan).map_err(|e| io(&path, e))?;
    crate::output::write_atomic(&path, json.as_bytes()).map_err(|e| io(&path, e))
}

/// Runs the points of `opts.shard` not yet in its rows file, in parallel.
pub fn execute(
    plan: &Plan,
    out: &Path,
    opts: &ExecOptions,
    progress: &dyn Progress,
) -> Result<ExecOutcome, StudyError> {
    execute_with(plan, out, opts, progress, &run_point)
}

/// What computes one design point: `(plan, index, study directory)` → the
/// point's row of the rows file (one CSV line with its newline) and whether
/// the run succeeded. [`execute`] runs the model ([`run_point`]); a stand-in
/// (an analytic function of the point's parameters, its row made by
/// [`point_row`]) puts the design, restart, merge and Sobol' machinery
/// around it on known answers, in the tests.
pub type PointRunner<'a> = dyn Fn(&Plan, usize, &Path) -> (String, bool) + Sync + 'a;

/// [`execute`] with `point` in place of the model run: everything else
/// (the directory claim, the rows file, which points run, the appends) is
/// the same.
///
/// # Example
/// A Sobol' study of y = x₁ + 2x₂ (x uniform on [0, 1]: S₁ = 1/5, S₂ = 4/5)
/// with the function as the first metric, the others 0:
/// ```
/// use slushsim::study::{self, ExecOptions, Plan, Quiet};
/// let text = "[design]\nkind = \"sobol\"\nn = 1024\n[analysis]\nbootstrap = 100\n\
///     [[parameter]]\nkey = \"friction.mu_v0\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0\n\
///     [[parameter]]\nkey = \"friction.mu_v1\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0\n";
/// let plan = study::plan_from_text(text, "linear", std::path::Path::new("")).unwrap();
/// let point = |p: &Plan, i: usize, _: &std::path::Path| {
///     let x = p.numeric(i);
///     let mut m = vec![0.0; study::metric_names(p.layers).len()];
///     m[0] = x[0] + 2.0 * x[1];
///     study::point_row(p, i, Ok(&m))
/// };
/// let dir = tempfile::tempdir().unwrap();
/// let o = study::execute_with(&plan, dir.path(), &ExecOptions::default(), &Quiet, &point).unwrap();
/// study::finish_if_complete(&plan, dir.path(), &o).unwrap();
/// let s = study::load(dir.path()).unwrap().sensitivity.unwrap();
/// let first = &s.metrics[0].indices.first;
/// assert!((first[0].value - 0.2).abs() < 0.02 && (first[1].value - 0.8).abs() < 0.02);
/// ```
pub fn execute_with(
    plan: &Plan,
    out: &Path,
    opts: &ExecOptions,
    progress: &dyn Progress,
    point: &PointRunner<'_>,
) -> Result<ExecOutcome, StudyError> {
    let start = Instant::now();
    claim_dir(plan, out)?;
    let rows_path = match opts.shard {
        None => out.join("runs.csv"),
        Some(s) => {
            let d = out.join("shards");
            std::fs::create_dir_all(&d).map_err(|e| io(&d, e))?;
            d.join(s.file_name())
        }
    };
    let head = header(plan);
    let file = RowFile::open(&rows_path, &head)?;
    let mine: Vec<usize> = (0..plan.len())
        .filter(|&i| opts.shard.is_none_or(|s| s.contains(i)))
        .collect();
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|i| !file.done.contains_key(i))
        .collect();
    let status_col = head.len() - 2;
    let failed_before = file
        .done
        .values()
        .filter(|r| r.fields[status_col] != "ok")
        .count();
    let (already, dropped) = (mine.len() - todo.len(), file.dropped);
    progress.start(mine.len(), already, failed_before);
    let file = Mutex::new(file);
    let failed_now = Mutex::new(0usize);
    let work = || {
        todo.par_iter()
            .try_for_each(|&i| -> Result<(), StudyError> {
                let (line, ok) = point(plan, i, out);
                file.lock()
                    .map_err(|_| io(&rows_path, "a worker panicked while writing"))?
                    .append(&line)?;
                if !ok {
                    *failed_now.lock().unwrap_or_else(|e| e.into_inner()) += 1;
                }
                progress.run_done(ok);
                Ok(())
            })
    };
    match opts.threads {
        None => work()?,
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| StudyError::Shard {
                message: format!("cannot start {t} threads: {e}"),
            })?
            .install(work)?,
    }
    let failed_now = failed_now.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(ExecOutcome {
        rows_file: rows_path,
        points: mine.len(),
        already_done: already,
        ran: todo.len(),
        failures: failed_before + failed_now,
        dropped_bytes: dropped,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The kind of a run's error, for the status column.
fn scenario_kind(_: &ScenarioError) -> &'static str {
    "invalid"
}

fn run_kind(e: &RunError) -> &'static str {
    match e {
        RunError::Param(_) => "invalid",
        RunError::Solver(_) => "solver",
        RunError::Observer { .. } => "output",
        RunError::NonFinite { .. } => "non-finite",
        RunError::Interrupted { .. } => "interrupted",
    }
}

type Outcome = Result<(Scenario, RunMetrics), (&'static str, String)>;

/// Runs point `i` and formats its row (line, ok).
pub fn run_point(plan: &Plan, i: usize, out: &Path) -> (String, bool) {
    let started = Instant::now();
    let record = plan.keep.contains(i);
    let result: Outcome = catch_unwind(AssertUnwindSafe(|| {
        let sc = plan
            .scenario(i)
            .map_err(|e| (scenario_kind(&e), e.to_string()))?;
        let model = sc
            .build(&format!("run {i}"))
            .map_err(|e| (scenario_kind(&e), e.to_string()))?;
        let m = metrics(&sc, &model, plan.layers, record, started)
            .map_err(|e| (run_kind(&e), e.to_string()))?;
        Ok((sc, m))
    }))
    .unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        Err(("panic", format!("internal error (please report): {msg}")))
    });
    let result = result.and_then(|(sc, m)| match &m.recorder {
        Some(rec) => keep_outputs(out, i, &sc, rec, &m.result)
            .map(|_| m)
            .map_err(|e| ("output", e)),
        None => Ok(m),
    });
    match result {
        Ok(m) => point_row(plan, i, Ok(&m.values)),
        Err((kind, msg)) => point_row(plan, i, Err((kind, &msg))),
    }
}

/// The row of point `i` (line, ok): its index and parameter values, then
/// the metric values (one per [`metric_names`] column, in that order) and status `ok`, or for a
/// failed run empty metrics, the error's kind and its message.
pub fn point_row(plan: &Plan, i: usize, result: Result<&[f64], (&str, &str)>) -> (String, bool) {
    let mut fmt = ryu::Buffer::new();
    let mut fields = vec![i.to_string()];
    fields.extend(plan.points[i].iter().map(|v| value_text(v, &mut fmt)));
    let nm = metric_names(plan.layers).len();
    let ok = result.is_ok();
    match result {
        Ok(values) => {
            fields.extend(values.iter().map(|x| number(*x, &mut fmt)));
            fields.extend(["ok".to_string(), String::new()]);
        }
        Err((kind, msg)) => {
            fields.extend(std::iter::repeat_n(String::new(), nm));
            fields.extend([kind.to_string(), msg.to_string()]);
        }
    }
    (csv_line(&fields), ok)
}

/// DIR/runs/<i>/: timeseries.csv and summary.json of a kept run.
fn keep_outputs(
    out: &Path,
    i: usize,
    sc: &Scenario,
    rec: &crate::run::Recorder,
    res: &crate::run::RunResult,
) -> Result<(), String> {
    let dir = out.join("runs").join(i.to_string());
    let summary = crate::output::Summary::new(sc, res);
    let csv = crate::output::timeseries_csv(rec, None);
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(&dir)?;
        crate::output::write_atomic(&dir.join("timeseries.csv"), csv.as_bytes())?;
        crate::output::write_atomic(&dir.join("summary.json"), summary.to_json().as_bytes())
    };
    write().map_err(|e| format!("cannot write {}: {e}", dir.display()))
}
