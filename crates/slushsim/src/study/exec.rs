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
use super::lock::{Holder, WriterLock};
use super::metrics::{RunMetrics, metrics};
use super::table::{RowFile, csv_line, header, number, parse_rows, value_text};
use crate::run::RunError;
use crate::scenario::{Scenario, ScenarioError};

/// Shard K of N: the design points with index mod N = K (K from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's number K (0 ≤ K < N).
    pub k: usize,
    /// Number of shards N.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, StudyError> {
        let bad = || StudyError::Shard {
            message: format!("`{text}` is not K/N with 0 ≤ K < N (e.g. 0/4)"),
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n).map_err(|_| bad())
    }

    /// Shard `k` of `n`; an error unless 0 ≤ k < n.
    pub fn new(k: usize, n: usize) -> Result<Shard, StudyError> {
        if n == 0 || k >= n {
            return Err(StudyError::Shard {
                message: format!("shard {k} of {n}: needs 0 ≤ K < N"),
            });
        }
        Ok(Shard { k, n })
    }

    /// Whether design point `index` belongs to this shard.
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
    /// Asked before each run: `true` stops the study (Ctrl-C); the runs
    /// under way finish and are kept, and [`execute`] ends with
    /// [`StudyError::Interrupted`].
    fn cancelled(&self) -> bool {
        false
    }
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
    /// The stale lock of a process that no longer runs, which this
    /// invocation replaced ([`super::lock`]).
    pub recovered_lock: Option<Holder>,
}

fn io(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes DIR/plan.json, or checks that the one there is this study's.
pub(crate) fn claim_dir(plan: &Plan, out: &Path) -> Result<(), StudyError> {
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

/// The rows file of `shard` in `out`: `runs.csv` or `shards/K-of-N.csv`.
pub(crate) fn rows_path(out: &Path, shard: Option<Shard>) -> PathBuf {
    match shard {
        None => out.join("runs.csv"),
        Some(s) => out.join("shards").join(s.file_name()),
    }
}

/// The one writer of a study's rows file, the seam between the points and
/// whatever runs them: [`execute`] runs them on local threads, the Python
/// package on any executor (a Dask cluster), which sends each finished
/// row back to [`StudyWriter::record`]. Holds the rows file's
/// [`WriterLock`] until dropped, so no second process writes the file.
pub struct StudyWriter {
    plan: Plan,
    out: PathBuf,
    shard: Option<Shard>,
    file: RowFile,
    lock: WriterLock,
    mine: usize,
    already: usize,
    ran: usize,
    failures: usize,
    started: Instant,
}

impl StudyWriter {
    /// Claims `out` for `plan` (plan.json), takes the rows file's lock and
    /// opens it (an interrupted study's rows are kept, an incomplete last
    /// line dropped).
    pub fn open(plan: &Plan, out: &Path, shard: Option<Shard>) -> Result<StudyWriter, StudyError> {
        let started = Instant::now();
        claim_dir(plan, out)?;
        let path = rows_path(out, shard);
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(|e| io(d, e))?;
        }
        let lock = WriterLock::acquire(&path)?;
        let head = header(plan);
        let file = RowFile::open(&path, &head)?;
        let mine = (0..plan.len())
            .filter(|&i| shard.is_none_or(|s| s.contains(i)))
            .count();
        let status_col = head.len() - 2;
        let failures = file
            .done
            .values()
            .filter(|r| r.fields[status_col] != "ok")
            .count();
        Ok(StudyWriter {
            plan: plan.clone(),
            out: out.to_path_buf(),
            shard,
            already: file.done.len(),
            file,
            lock,
            mine,
            ran: 0,
            failures,
            started,
        })
    }

    /// The shard written (None: every point, into runs.csv).
    pub fn shard(&self) -> Option<Shard> {
        self.shard
    }

    /// The plan being run.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The study directory.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// The design points of this shard not in the rows file yet, in order.
    pub fn todo(&self) -> Vec<usize> {
        (0..self.plan.len())
            .filter(|&i| self.shard.is_none_or(|s| s.contains(i)))
            .filter(|i| !self.file.done.contains_key(i))
            .collect()
    }

    /// Design points of this shard done so far (all invocations).
    pub fn done(&self) -> usize {
        self.file.done.len()
    }

    /// Appends the row `line` of point `index` (as [`run_point`] made it).
    /// A point already in the file is not written again (a batch that an
    /// executor ran twice after losing a worker): `Ok(false)`. A line that
    /// is not a row of this study, or of another point, is an error.
    pub fn record(&mut self, index: usize, line: &str) -> Result<bool, StudyError> {
        let head = header(&self.plan);
        let name = self.file.path.display().to_string();
        let mut text = csv_line(&head);
        text.push_str(line);
        let rows = parse_rows(&text, &head, &name)?;
        let [row] = rows.as_slice() else {
            return Err(StudyError::Corrupt {
                file: name,
                line: 0,
                message: format!("a result for point {index} is not one row"),
            });
        };
        if row.index != index
            || index >= self.plan.len()
            || self.shard.is_some_and(|s| !s.contains(index))
            || !line.ends_with('\n')
        {
            return Err(StudyError::Corrupt {
                file: name,
                line: 0,
                message: format!(
                    "a result for point {index} is not a row of that point of this shard"
                ),
            });
        }
        if self.file.done.contains_key(&index) {
            return Ok(false);
        }
        self.file.append(line)?;
        if row.fields[head.len() - 2] != "ok" {
            self.failures += 1;
        }
        self.file.done.insert(index, row.clone());
        self.ran += 1;
        Ok(true)
    }

    /// What this invocation did so far.
    pub fn outcome(&self) -> ExecOutcome {
        ExecOutcome {
            rows_file: self.file.path.clone(),
            points: self.mine,
            already_done: self.already,
            ran: self.ran,
            failures: self.failures,
            dropped_bytes: self.file.dropped,
            wall_s: self.started.elapsed().as_secs_f64(),
            recovered_lock: self.lock.recovered.clone(),
        }
    }

    /// [`StudyError::Interrupted`] with this writer's counts.
    pub fn interrupted(&self) -> StudyError {
        StudyError::Interrupted {
            file: self.file.path.display().to_string(),
            done: self.done(),
            points: self.mine,
        }
    }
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
///     let mut m = vec![0.0; p.metric_names().len()];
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
    let mut w = StudyWriter::open(plan, out, opts.shard)?;
    run_local_with(&mut w, opts.threads, progress, point)?;
    Ok(w.outcome())
}

/// Runs what `w` has to do on `threads` local threads (default one per
/// core), each row recorded the moment it finishes.
pub fn run_local(
    w: &mut StudyWriter,
    threads: Option<usize>,
    progress: &dyn Progress,
) -> Result<(), StudyError> {
    run_local_with(w, threads, progress, &run_point)
}

/// [`run_local`] with `point` in place of the model run.
fn run_local_with(
    w: &mut StudyWriter,
    threads: Option<usize>,
    progress: &dyn Progress,
    point: &PointRunner<'_>,
) -> Result<(), StudyError> {
    let todo = w.todo();
    let already = w.done();
    progress.start(w.mine, already, w.failures);
    let plan = w.plan.clone();
    let out = w.out.clone();
    let writer = Mutex::new(w);
    let stopped = std::sync::atomic::AtomicBool::new(false);
    let work = || {
        todo.par_iter()
            .try_for_each(|&i| -> Result<(), StudyError> {
                if progress.cancelled() {
                    stopped.store(true, std::sync::atomic::Ordering::Relaxed);
                    // the counts are taken once the runs under way are in
                    return Err(StudyError::Interrupted {
                        file: String::new(),
                        done: 0,
                        points: 0,
                    });
                }
                let (line, ok) = point(&plan, i, &out);
                writer
                    .lock()
                    .map_err(|_| io(&out, "a worker panicked while writing"))?
                    .record(i, &line)?;
                progress.run_done(ok);
                Ok(())
            })
    };
    let r = match threads {
        None => work(),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| StudyError::Shard {
                message: format!("cannot start {t} threads: {e}"),
            })?
            .install(work),
    };
    let w = writer.into_inner().unwrap_or_else(|e| e.into_inner());
    if stopped.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(w.interrupted());
    }
    r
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

/// A panic's message.
fn panic_message(p: Box<dyn std::any::Any + Send>) -> (&'static str, String) {
    let msg = p
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    ("panic", format!("internal error (please report): {msg}"))
}

/// The row of point `i` from its values or its error's kind and message.
fn row_of(plan: &Plan, i: usize, result: Result<Vec<f64>, (&str, String)>) -> (String, bool) {
    let mut fmt = ryu::Buffer::new();
    let mut fields = vec![i.to_string()];
    fields.extend(plan.points[i].iter().map(|v| value_text(v, &mut fmt)));
    let nm = plan.metric_names().len();
    let ok = result.is_ok();
    match result {
        Ok(values) => {
            fields.extend(values.iter().map(|x| number(*x, &mut fmt)));
            fields.extend(["ok".to_string(), String::new()]);
        }
        Err((kind, msg)) => {
            fields.extend(std::iter::repeat_n(String::new(), nm));
            fields.extend([kind.to_string(), msg]);
        }
    }
    (csv_line(&fields), ok)
}

/// The row of point `i` (line, ok): its index and parameter values, then
/// the metric values (one per [`Plan::metric_names`] column, in that order)
/// and status `ok`, or for a failed run empty metrics, the error's kind and
/// its message.
pub fn point_row(plan: &Plan, i: usize, result: Result<&[f64], (&str, &str)>) -> (String, bool) {
    row_of(
        plan,
        i,
        result
            .map(<[f64]>::to_vec)
            .map_err(|(k, m)| (k, m.to_string())),
    )
}

/// Runs point `i` and formats its row (line, ok).
pub fn run_point(plan: &Plan, i: usize, out: &Path) -> (String, bool) {
    let started = Instant::now();
    if let super::steady::Runner::Steady(opts) = &plan.runner {
        let result = catch_unwind(AssertUnwindSafe(|| {
            let sc = plan
                .scenario(i)
                .map_err(|e| (scenario_kind(&e), e.to_string()))?;
            super::steady::steady_point(&sc, opts, started)
        }))
        .unwrap_or_else(|p| Err(panic_message(p)));
        return row_of(plan, i, result);
    }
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
    .unwrap_or_else(|p| Err(panic_message(p)));
    let result = result.and_then(|(sc, m)| match &m.recorder {
        Some(rec) => keep_outputs(out, i, &sc, rec, &m.result)
            .map(|_| m.values)
            .map_err(|e| ("output", e.to_string())),
        None => Ok(m.values),
    });
    row_of(plan, i, result)
}

/// DIR/runs/<i>/: timeseries.csv and summary.json of a kept run.
fn keep_outputs(
    out: &Path,
    i: usize,
    sc: &Scenario,
    rec: &crate::run::Recorder,
    res: &crate::run::RunResult,
) -> Result<(), StudyError> {
    let dir = out.join("runs").join(i.to_string());
    let summary = crate::output::Summary::new(sc, res);
    let csv = crate::output::timeseries_csv(rec, None);
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(&dir)?;
        crate::output::write_atomic(&dir.join("timeseries.csv"), csv.as_bytes())?;
        crate::output::write_atomic(&dir.join("summary.json"), summary.to_json().as_bytes())
    };
    write().map_err(|error| StudyError::KeptRun { dir, error })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plan_from_text;
    use std::sync::atomic::{AtomicUsize, Ordering};

    const STUDY: &str = "[run]\nduration = 0.02\noutput_interval = 0.01\n[design]\nkind = \"grid\"\n\
                         [[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.32, 0.34, 0.36]\n";

    /// A kept run's `runs/<i>/timeseries.csv` is the file a plain run of
    /// that point's scenario streams, row by row; its summary.json is that
    /// run's summary; a run not kept has no directory.
    #[test]
    fn a_kept_runs_timeseries_is_the_plain_runs_row_by_row() {
        let dir = tempfile::tempdir().unwrap();
        let plan = plan_from_text(&format!("keep = [2]\n{STUDY}"), "inline", dir.path()).unwrap();
        let out = dir.path().join("s");
        let (row, ok) = run_point(&plan, 2, &out);
        assert!(ok, "{row}");
        assert!(run_point(&plan, 1, &out).1);
        assert!(!out.join("runs").join("1").exists());
        let kept = std::fs::read_to_string(out.join("runs/2/timeseries.csv")).unwrap();
        // the plain run: the point's scenario through the stream a run writes
        let sc = plan.scenario(2).unwrap();
        let model = sc.build("plain").unwrap();
        let path = dir.path().join("plain.csv");
        let mut stream = crate::output::stream::CsvStream::create(
            &path,
            crate::output::TableShape::of(&model),
            Vec::new(),
        )
        .unwrap();
        let res = crate::run::run(&model, &sc.run, &sc.solver, &mut stream).unwrap();
        stream.finish().unwrap();
        let plain = std::fs::read_to_string(&path).unwrap();
        let (a, b): (Vec<&str>, Vec<&str>) = (kept.lines().collect(), plain.lines().collect());
        assert_eq!(a.len(), 4, "a header and 3 samples at 0, 0.01, 0.02 s");
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "line {}", k + 1);
        }
        // every row's fields are numbers, the first the sample's time
        let width = a[0].split(',').count();
        for (k, line) in a[1..].iter().enumerate() {
            let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
            assert_eq!(v.len(), width, "{line}");
            assert!((v[0] - 0.01 * k as f64).abs() < 1e-12, "{line}");
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("runs/2/summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            summary["peak_force_coefficient"],
            res.peak.force_coefficient
        );
        assert_eq!(summary["scenario"]["friction"]["mu_v0"], 0.34);
    }

    #[test]
    fn the_writer_records_each_point_once_and_refuses_rows_of_other_points() {
        let dir = tempfile::tempdir().unwrap();
        let plan = plan_from_text(STUDY, "inline", dir.path()).unwrap();
        let out = dir.path().join("s");
        let mut w = StudyWriter::open(&plan, &out, Some(Shard::new(1, 2).unwrap())).unwrap();
        assert_eq!(w.todo(), vec![1, 3]);
        // a second writer of the same rows file is refused while this one lives
        let e = StudyWriter::open(&plan, &out, Some(Shard::new(1, 2).unwrap()))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("1-of-2.csv is being written by another process"),
            "{e}"
        );
        // another shard of the same study is not
        drop(StudyWriter::open(&plan, &out, Some(Shard::new(0, 2).unwrap())).unwrap());
        let (line, ok) = run_point(&plan, 1, &out);
        assert!(ok);
        assert!(w.record(1, &line).unwrap());
        // the same point again (a batch run twice): not written again
        assert!(!w.record(1, &line).unwrap());
        assert!(w.record(3, &line).is_err(), "a row of point 1 as point 3");
        let (line0, _) = run_point(&plan, 0, &out);
        assert!(w.record(0, &line0).is_err(), "point 0 is not in shard 1/2");
        assert!(w.record(3, "3,0.36,1\n").is_err(), "not a row of this plan");
        assert_eq!((w.todo(), w.outcome().ran), (vec![3], 1));
        let text = std::fs::read_to_string(out.join("shards/1-of-2.csv")).unwrap();
        assert_eq!(text.lines().count(), 2, "{text}");
        drop(w);
        assert!(!out.join("shards/1-of-2.csv.lock").exists());
    }

    struct StopAfter(usize, AtomicUsize);
    impl Progress for StopAfter {
        fn run_done(&self, _ok: bool) {
            self.1.fetch_add(1, Ordering::SeqCst);
        }
        fn cancelled(&self) -> bool {
            self.1.load(Ordering::SeqCst) >= self.0
        }
    }

    #[test]
    fn a_cancelled_study_keeps_its_rows_and_says_so_then_resumes() {
        let dir = tempfile::tempdir().unwrap();
        let plan = plan_from_text(STUDY, "inline", dir.path()).unwrap();
        let out = dir.path().join("s");
        let opts = ExecOptions {
            shard: None,
            threads: Some(1),
        };
        let e = execute(&plan, &out, &opts, &StopAfter(2, AtomicUsize::new(0))).unwrap_err();
        match &e {
            StudyError::Interrupted { done, points, file } => {
                assert_eq!((*done, *points), (2, 4));
                assert!(file.ends_with("runs.csv"));
            }
            other => panic!("{other}"),
        }
        assert!(
            e.to_string().contains("2 of 4 design points are done"),
            "{e}"
        );
        assert!(!out.join("runs.csv.lock").exists());
        let o = execute(&plan, &out, &opts, &Quiet).unwrap();
        assert_eq!((o.already_done, o.ran), (2, 2));
    }
}
