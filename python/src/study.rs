//! Studies, as `slushsim study PLAN --out DIR`: the plan read by
//! [`slushsim::study::parse_study`] (from a file, TOML text or a dict),
//! laid out by [`slushsim::study::Plan::new`], run by
//! [`slushsim::study::execute`] (in parallel, restartable), finished by
//! [`slushsim::study::finish_if_complete`] and drawn by
//! [`slushsim::figures::study::render`]; the result read back with
//! [`slushsim::study::load`].

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use slushsim::output::write_atomic;
use slushsim::study::{self, ExecOptions, Quiet, StudyData};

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
        study::StudyError::Plan { .. } => Failure::Scenario(chain(&e)),
        study::StudyError::Io { .. } => Failure::Io(chain(&e)),
        _ => Failure::Run(chain(&e)),
    }
}

/// Draws the study's figures into `dir/figures`, as `slushsim study` does.
fn draw(dir: &Path, d: &StudyData) -> Result<usize, Failure> {
    let figs = slushsim::figures::study::render(d).map_err(Failure::Io)?;
    let fdir = dir.join("figures");
    std::fs::create_dir_all(&fdir)
        .map_err(|e| Failure::Io(format!("cannot create {}: {e}", fdir.display())))?;
    for f in &figs {
        for (ext, bytes) in [("png", f.png.as_slice()), ("svg", f.svg.as_bytes())] {
            let p = fdir.join(format!("{}.{ext}", f.name));
            write_atomic(&p, bytes)
                .map_err(|e| Failure::Io(format!("cannot write {}: {e}", p.display())))?;
        }
    }
    Ok(figs.len())
}

/// Runs a study: `plan` is TOML text or a dict of the study file's tables,
/// named `source_name` in messages; its relative paths (the base scenario)
/// are relative to `base_dir`. Writes `out` as `slushsim study` does.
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
    let text = match plan.extract::<String>() {
        Ok(t) => t,
        Err(_) => {
            let v = py_to_toml(plan, "study")?;
            toml::to_string(&v).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
    };
    let data = py
        .detach(|| -> Result<StudyData, Failure> {
            let file = study::parse_study(&text, source_name, &base_dir).map_err(study_failure)?;
            let plan = study::Plan::new(&file).map_err(study_failure)?;
            if out.exists() && !out.is_dir() {
                return Err(Failure::Io(format!(
                    "--out {} exists and is not a directory",
                    out.display()
                )));
            }
            let opts = ExecOptions {
                shard: None,
                threads,
            };
            let o = study::execute(&plan, &out, &opts, &Quiet).map_err(study_failure)?;
            if study::finish_if_complete(&plan, &out, &o)
                .map_err(study_failure)?
                .is_none()
            {
                return Err(Failure::Run(format!(
                    "{} is not complete; run the same study again",
                    o.rows_file.display()
                )));
            }
            let d = study::load(&out).map_err(study_failure)?;
            if figures {
                draw(&out, &d)?;
            }
            Ok(d)
        })
        .map_err(Failure::into_py)?;
    Ok(PyStudy { data, dir: out })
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
