//! Rolling contact (MODEL.md section 17) and steady rolling at one
//! operating point (the virtual tire test's entry point, docs/model.md
//! §18) from Python: the library's [`slushsim::rolling::rolling`] and
//! [`slushsim::rolling::steady_state`], the same functions `slushsim run`
//! and issue 26's tire test call. The passages are the columns of
//! `passages.csv`; the summary is the dict of a rolling `summary.json`.
//! The solve runs with the GIL released.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use slushsim::figures::Columns;
use slushsim::plan::Plan;
use slushsim::rolling::output::{RollingSummary, passages_csv, passages_header_for};
use slushsim::rolling::{SteadyCondition, SteadyOptions, rolling, steady_state};

use crate::convert::to_py_via_json;
use crate::pipeline::{Failure, chain, plan_failure};
use crate::scenario::PyScenario;

/// A rolling run: its passages and its summary.
#[pyclass(name = "_RollingResult", module = "slushsim._slushsim", frozen)]
pub struct PyRollingResult {
    summary: RollingSummary,
    names: Vec<String>,
    table: Columns,
    csv: String,
}

#[pymethods]
impl PyRollingResult {
    /// Column names of passages.csv, in file order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// One column of passages.csv as a new float64 array, one value per
    /// passage (NaN where the file's cell is empty, e.g. the trail at μ̄_y = 0).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.table.get(name).map_err(|_| {
            PyKeyError::new_err(format!(
                "no column `{name}` (columns: {})",
                self.names.join(", ")
            ))
        })?;
        Ok(PyArray1::from_slice(py, v))
    }

    /// Number of passages.
    fn __len__(&self) -> usize {
        self.table.len()
    }

    /// The rolling summary.json as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.summary)
    }

    /// passages.csv as text.
    fn to_csv(&self) -> String {
        self.csv.clone()
    }
}

/// Runs `scenario` in rolling contact (whatever its `contact.mode`), as
/// `slushsim run` does for `contact.mode = "rolling"`: a `[measurement]`
/// file (relative to `base_dir`) drives it; `duration` is `--duration`.
#[pyfunction]
#[pyo3(signature = (scenario, name, base_dir=None, duration=None))]
pub fn rolling_run(
    py: Python<'_>,
    scenario: &PyScenario,
    name: &str,
    base_dir: Option<PathBuf>,
    duration: Option<f64>,
) -> PyResult<PyRollingResult> {
    let mut sc = scenario.inner.clone();
    sc.contact.mode = slushsim::model::ContactMode::Rolling;
    let base = base_dir.unwrap_or_default();
    py.detach(|| {
        let plan = Plan::new(sc, name.to_string(), &base, false, duration).map_err(plan_failure)?;
        let s = &plan.run_sc;
        let r = rolling(&plan.model, &s.contact, &s.solver, s.run.duration).map_err(|e| {
            Failure::Run(format!(
                "rolling run of {} failed; no results were written: {}",
                plan.name,
                chain(&e)
            ))
        })?;
        let mut summary = RollingSummary::new(&plan.recorded, &r, s.solver.method.name());
        summary.scenario.run.duration = s.run.duration;
        summary.warnings.extend(plan.warnings.iter().cloned());
        if let Err(e) =
            slushsim::rolling::curve::fit(&r, true).map(|f| summary.magic_formula = Some(f))
        {
            summary.magic_formula_error = Some(e.to_string());
        }
        let csv = passages_csv(&r, None);
        let n = plan.model.layers();
        let names = passages_header_for(n, false, r.planar);
        let table = Columns::parse(&csv, "passages.csv").map_err(Failure::Io)?;
        Ok(PyRollingResult {
            summary,
            names,
            table,
            csv,
        })
    })
    .map_err(Failure::into_py)
}

/// Steady rolling of `scenario` at the wheel load `wheel_load` \[N\], slip
/// `slip` [-] and slip angle `slip_angle` [deg]: the passage means once they
/// change by less than `tolerance` from one passage to the next (the
/// library's `SteadyResult` as a dict).
#[pyfunction]
#[pyo3(signature = (scenario, wheel_load, slip, slip_angle, tolerance=None, min_passages=None, max_passages=None))]
#[allow(clippy::too_many_arguments)]
pub fn steady_rolling<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    wheel_load: f64,
    slip: f64,
    slip_angle: f64,
    tolerance: Option<f64>,
    min_passages: Option<usize>,
    max_passages: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let sc = scenario.inner.clone();
    let d = SteadyOptions::default();
    let opts = SteadyOptions {
        tolerance: tolerance.unwrap_or(d.tolerance),
        min_passages: min_passages.unwrap_or(d.min_passages),
        max_passages: max_passages.unwrap_or(d.max_passages),
    };
    let cond = SteadyCondition {
        wheel_load,
        slip,
        slip_angle,
    };
    let r = py
        .detach(|| {
            steady_state(&sc, &cond, &opts).map_err(|e| match e {
                slushsim::rolling::SteadyError::Rolling(e) => Failure::Run(chain(&e)),
                e => Failure::Scenario(chain(&e)),
            })
        })
        .map_err(Failure::into_py)?;
    to_py_via_json(py, &r)
}
