//! Studies, as `slushsim study PLAN --out DIR`, through the library's
//! [`slushsim::study::front`] (the steps the command line takes): the plan
//! from TOML text or a dict ([`slushsim::study::plan_from_text`]), run,
//! resumed and finished by [`slushsim::study::run`], drawn by
//! [`slushsim::study::draw_figures`]; the result read back with
//! [`slushsim::study::load`].

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use slushsim::study::{self, ExecOptions, Progress, StudyData, StudyWriter};

use crate::convert::{py_to_toml, to_py_via_json};
use crate::pipeline::{Failure, chain};

/// A finished study directory.
#[pyclass(name = "_Study", module = "slushsim._slushsim", frozen)]
pub struct PyStudy {
    data: StudyData,
    dir: PathBuf,
}

fn study_failure(e: study::StudyError) -> Failure {
    match e {
        study::StudyError::Plan { .. } | study::StudyError::Parameter { .. } => {
            Failure::Scenario(chain(&e))
        }
        study::StudyError::Io { .. }
        | study::StudyError::KeptRun { .. }
        | study::StudyError::Figures(_) => Failure::Io(chain(&e)),
        _ => Failure::Run(chain(&e)),
    }
}

/// The study text of `plan` (TOML text, or a dict turned into TOML).
fn plan_text(plan: &Bound<'_, PyAny>) -> PyResult<String> {
    match plan.extract::<String>() {
        Ok(t) => Ok(t),
        Err(_) => {
            let v = py_to_toml(plan, "study")?;
            toml::to_string(&v).map_err(|e| PyValueError::new_err(e.to_string()))
        }
    }
}

/// Progress of a local study: stops it once the caller saw Ctrl-C.
struct Cancel<'a>(&'a AtomicBool);
impl Progress for Cancel<'_> {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// Runs `work` on a thread of its own while this (the calling, usually the
/// main) thread waits with the GIL released and looks for a Ctrl-C every
/// 0.1 s: Python handles signals only on its main thread. A signal sets
/// `stop`, which `work` heeds; its error, if any, is then returned.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::channel();
        let rx = std::sync::Mutex::new(rx);
        let recv = |wait: std::time::Duration| {
            rx.lock()
                .unwrap_or_else(|e| e.into_inner())
                .recv_timeout(wait)
        };
        scope.spawn(move || {
            let _ = tx.send(work());
        });
        let mut signal = None;
        loop {
            let got = py.detach(|| recv(std::time::Duration::from_millis(100)));
            match got {
                Ok(v) => return (v, signal),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    if signal.is_none()
                        && let Err(e) = py.check_signals()
                    {
                        stop.store(true, Ordering::SeqCst);
                        signal = Some(e);
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    // the work panicked without sending: the scope re-raises it
                    panic!("the worker thread ended without a result");
                }
            }
        }
    })
}

/// A Ctrl-C that stopped a study, as KeyboardInterrupt with what was kept.
fn interrupted_err(e: &study::StudyError) -> PyErr {
    PyKeyboardInterrupt::new_err(format!("{e} (call run_study with the same plan and out)"))
}

/// Runs a study: `plan` is TOML text or a dict of the study file's tables,
/// named `source_name` in messages; its relative paths (the base scenario)
/// are relative to `base_dir`. Writes `out` as `slushsim study` does.
/// Ctrl-C stops it (the runs under way finish and are kept) with
/// KeyboardInterrupt saying what was kept.
#[pyfunction]
#[pyo3(signature = (plan, source_name, base_dir, out, threads=None, figures=true))]
pub fn run_study(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    source_name: &str,
    base_dir: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    figures: bool,
) -> PyResult<PyStudy> {
    let text = plan_text(plan)?;
    let stop = AtomicBool::new(false);
    let (r, signal) = interruptible(py, &stop, || -> Result<StudyData, study::StudyError> {
        let plan = study::plan_from_text(&text, source_name, &base_dir)?;
        let opts = ExecOptions {
            shard: None,
            threads,
        };
        study::run(&plan, &out, &opts, &Cancel(&stop))?;
        if figures {
            Ok(study::draw_figures(&out)?.0)
        } else {
            study::load(&out)
        }
    });
    match r {
        Ok(data) => {
            if let Some(e) = signal {
                // the signal came after the last run: the study is complete
                drop(e);
            }
            Ok(PyStudy { data, dir: out })
        }
        Err(e @ study::StudyError::Interrupted { .. }) => Err(interrupted_err(&e)),
        Err(e) => Err(study_failure(e).into_py()),
    }
}

/// A laid-out study for workers: the plan of plan.json, whose points a
/// worker process runs by index ([`slushsim::study::run_point`]), each to
/// the row `runs.csv` holds. Made from [`PyStudyWriter::plan_json`].
#[pyclass(name = "_Plan", module = "slushsim._slushsim", frozen)]
pub struct PyPlan {
    plan: study::Plan,
}

#[pymethods]
impl PyPlan {
    /// The plan from plan.json's text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<PyPlan> {
        serde_json::from_str(text)
            .map(|plan| PyPlan { plan })
            .map_err(|e| PyValueError::new_err(format!("not a study plan: {e}")))
    }

    /// Design points.
    fn __len__(&self) -> usize {
        self.plan.len()
    }

    /// Runs points `indices` one after the other (the GIL released) into
    /// rows; a kept run's outputs go to `out/runs/<index>/`. Returns
    /// (index, row line, ok) for each.
    fn run_points(
        &self,
        py: Python<'_>,
        out: PathBuf,
        indices: Vec<usize>,
    ) -> PyResult<Vec<(usize, String, bool)>> {
        if let Some(&i) = indices.iter().find(|&&i| i >= self.plan.len()) {
            return Err(PyValueError::new_err(format!(
                "design point {i} is not in this plan of {} points",
                self.plan.len()
            )));
        }
        Ok(py.detach(|| {
            indices
                .iter()
                .map(|&i| {
                    let (line, ok) = study::run_point(&self.plan, i, &out);
                    (i, line, ok)
                })
                .collect()
        }))
    }
}

/// The one writer of a study directory's runs.csv, for points run
/// elsewhere (an executor): holds the directory's lock until closed.
#[pyclass(name = "_StudyWriter", module = "slushsim._slushsim")]
pub struct PyStudyWriter {
    w: Option<StudyWriter>,
}

impl PyStudyWriter {
    fn w(&mut self) -> PyResult<&mut StudyWriter> {
        self.w
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("this study writer is closed"))
    }
}

/// Opens `out` for `plan` (as [`run_study`]), takes its lock and reads the
/// rows already done.
#[pyfunction]
pub fn open_study(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    source_name: &str,
    base_dir: PathBuf,
    out: PathBuf,
) -> PyResult<PyStudyWriter> {
    let text = plan_text(plan)?;
    let w = py
        .detach(|| {
            let plan = study::plan_from_text(&text, source_name, &base_dir)?;
            study::open(&plan, &out, None)
        })
        .map_err(|e| study_failure(e).into_py())?;
    Ok(PyStudyWriter { w: Some(w) })
}

#[pymethods]
impl PyStudyWriter {
    /// plan.json's text, for [`PyPlan::from_json`] on the workers.
    fn plan_json(&mut self) -> PyResult<String> {
        serde_json::to_string(self.w()?.plan()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The design points not done yet, in order.
    fn todo(&mut self) -> PyResult<Vec<usize>> {
        Ok(self.w()?.todo())
    }

    /// Design points in all.
    fn points(&mut self) -> PyResult<usize> {
        Ok(self.w()?.plan().len())
    }

    /// Design points done (all invocations).
    fn done(&mut self) -> PyResult<usize> {
        Ok(self.w()?.done())
    }

    /// The stale lock this writer replaced, described, or None.
    fn recovered_lock(&mut self) -> PyResult<Option<String>> {
        Ok(self.w()?.outcome().recovered_lock.map(|h| h.describe()))
    }

    /// Appends rows (index, line[, ok]) as [`PyPlan::run_points`] returns
    /// them; a point already done is skipped. Returns how many were new.
    fn record(&mut self, rows: Vec<(usize, String, bool)>) -> PyResult<usize> {
        let w = self.w()?;
        let mut new = 0;
        for (i, line, _) in rows {
            if w.record(i, &line).map_err(|e| study_failure(e).into_py())? {
                new += 1;
            }
        }
        Ok(new)
    }

    /// The message of a study stopped now (what is kept, how to resume).
    fn interrupted_message(&mut self) -> PyResult<String> {
        let e = self.w()?.interrupted();
        Ok(format!("{e} (call run_study with the same plan and out)"))
    }

    /// Finishes the study (every point done: runs.csv sorted, study.json,
    /// the indices), releases the lock and reads the directory back, with
    /// its figures drawn if `figures`.
    #[pyo3(signature = (figures=true))]
    fn complete(&mut self, py: Python<'_>, figures: bool) -> PyResult<PyStudy> {
        let w = self
            .w
            .take()
            .ok_or_else(|| PyValueError::new_err("this study writer is closed"))?;
        let out = w.out().to_path_buf();
        let data = py
            .detach(|| -> Result<StudyData, study::StudyError> {
                study::complete(&w)?;
                drop(w);
                if figures {
                    Ok(study::draw_figures(&out)?.0)
                } else {
                    study::load(&out)
                }
            })
            .map_err(|e| study_failure(e).into_py())?;
        Ok(PyStudy { data, dir: out })
    }

    /// Releases the lock (the rows written stay).
    fn close(&mut self) {
        self.w = None;
    }
}

/// Reads a finished study directory (`slushsim study` or `study merge` output).
#[pyfunction]
pub fn load_study(py: Python<'_>, dir: PathBuf) -> PyResult<PyStudy> {
    let data = py
        .detach(|| study::load(&dir).map_err(study_failure))
        .map_err(Failure::into_py)?;
    Ok(PyStudy { data, dir })
}

#[pymethods]
impl PyStudy {
    /// The study directory.
    #[getter]
    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }

    /// study.json as a dict.
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.data.info)
    }

    /// sensitivity.json as a dict (Sobol' designs), else None.
    #[getter]
    fn sensitivity<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.data
            .sensitivity
            .as_ref()
            .map(|s| to_py_via_json(py, s))
            .transpose()
    }

    /// The columns of runs.csv, in file order.
    #[getter]
    fn header(&self) -> Vec<String> {
        self.data.header.clone()
    }

    /// Number of design points (rows of runs.csv).
    fn __len__(&self) -> usize {
        self.data.rows.len()
    }

    /// A column of runs.csv as float64 numbers (NaN for failed runs and empty cells).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.data
            .column(name)
            .map(|v| PyArray1::from_vec(py, v))
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no column `{name}` in runs.csv (columns: {})",
                    self.data.header.join(", ")
                ))
            })
    }

    /// Parameter `j` (in the plan's order) of every run as a float64 array.
    fn parameter<'py>(&self, py: Python<'py>, j: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if j >= self.data.info.plan.parameters.len() {
            return Err(PyKeyError::new_err(format!("no parameter {j}")));
        }
        Ok(PyArray1::from_vec(py, self.data.parameter(j)))
    }
}
