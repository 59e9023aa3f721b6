//! Studies, as `slushsim study PLAN --out DIR`, through the library's
//! [`slushsim::study::front`] (the steps the command line takes): the plan
//! from TOML text or a dict ([`slushsim::study::plan_from_text`]), run,
//! resumed and finished by [`slushsim::study::run`], drawn by
//! [`slushsim::study::draw_figures`]; the result read back with
//! [`slushsim::study::load`].

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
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
        study::StudyError::Io { .. } | study::StudyError::Figures { .. } => Failure::Io(chain(&e)),
        _ => Failure::Run(chain(&e)),
    }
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
        .detach(|| -> Result<StudyData, study::StudyError> {
            let plan = study::plan_from_text(&text, source_name, &base_dir)?;
            let opts = ExecOptions {
                shard: None,
                threads,
            };
            study::run(&plan, &out, &opts, &Quiet)?;
            if figures {
                Ok(study::draw_figures(&out)?.0)
            } else {
                study::load(&out)
            }
        })
        .map_err(|e| study_failure(e).into_py())?;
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
