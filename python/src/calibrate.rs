//! Calibration, as `slushsim calibrate`: scenario keys fitted to a drum
//! test by [`slushsim::calibrate::calibrate`] (bounded Levenberg–Marquardt,
//! multi-start, intervals, correlations), with the options of the
//! scenario's `[calibration]` section (set from Python by key path) and the
//! free parameters as `--fit KEY=LO:HI[:log][:START]` texts
//! ([`slushsim::calibrate::parse_fit_list`]), assembled by the library's
//! [`slushsim::plan::CalibrationInput`] and written by
//! [`slushsim::output::calibration::write_calibration`], as the command
//! line assembles and writes them.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slushsim::calibrate::{Calibration, calibrate};
use slushsim::output::calibration::write_calibration;
use slushsim::plan::{CalibrationInput, source_of};

use crate::convert::to_py_via_json;
use crate::measure::PyMeasurement;
use crate::pipeline::{Failure, chain, plan_failure};
use crate::scenario::PyScenario;

/// A finished calibration.
#[pyclass(name = "_Calibration", module = "slushsim._slushsim", frozen)]
pub struct PyCalibration {
    c: Calibration,
}

/// Calibrates `scenario` against `drive` or the scenario's measurement;
/// `fit` replaces `[calibration] parameters` with `--fit` texts.
#[pyfunction]
#[pyo3(signature = (scenario, drive=None, base_dir=None, fit=None, cutoff_hz=None))]
pub fn calibrate_scenario(
    py: Python<'_>,
    scenario: &PyScenario,
    drive: Option<&PyMeasurement>,
    base_dir: Option<PathBuf>,
    fit: Option<Vec<String>>,
    cutoff_hz: Option<f64>,
) -> PyResult<PyCalibration> {
    let sc = scenario.inner.clone();
    let given = drive.map(|m| {
        let ms = source_of(&m.inner, &m.import, cutoff_hz, None);
        (m.inner.clone(), ms)
    });
    let base = base_dir.unwrap_or_default();
    let fit = fit.unwrap_or_default();
    let c = py
        .detach(|| -> Result<Calibration, Failure> {
            let input =
                CalibrationInput::new(sc, &base, false, given, &fit).map_err(plan_failure)?;
            calibrate(&input.scenario, &input.measurement, &input.options)
                .map_err(|e| Failure::Scenario(chain(&e)))
        })
        .map_err(Failure::into_py)?;
    Ok(PyCalibration { c })
}

#[pymethods]
impl PyCalibration {
    /// calibration.json as a dict.
    #[getter]
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.c)
    }

    /// The fitted parameters: key, value, standard_error, ci95, profile_ci95, bounds, at_bound.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.c.parameters)
    }

    /// The correlation matrix of the fitted parameters (float64, k × k).
    #[getter]
    fn correlation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = self.c.correlation.len();
        PyArray1::from_vec(py, self.c.correlation.concat())
            .into_any()
            .call_method1("reshape", ((k, k),))
    }

    /// The compared series: t, slip, measured, fitted (float64 arrays).
    #[getter]
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.c.series;
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_slice(py, &s.t))?;
        d.set_item("slip", PyArray1::from_slice(py, &s.slip))?;
        d.set_item("measured", PyArray1::from_slice(py, &s.measured))?;
        d.set_item("fitted", PyArray1::from_slice(py, &s.fitted))?;
        Ok(d)
    }

    /// The scenario with the fitted values (without its `[calibration]`), or None.
    #[getter]
    fn fitted(&self) -> Option<PyScenario> {
        self.c.fitted.clone().map(|mut inner| {
            inner.calibration = None;
            PyScenario { inner }
        })
    }

    /// fitted.toml as `slushsim calibrate` writes it (the library's
    /// [`Calibration::fitted_toml`]), headed with the scenario `name`.
    #[pyo3(signature = (name="scenario"))]
    fn fitted_toml(&self, name: &str) -> PyResult<String> {
        self.c
            .fitted_toml(name)
            .map_err(|e| Failure::Scenario(chain(&e)).into_py())
    }

    /// Writes calibration.json, fitted.toml (headed with the scenario
    /// `name`; left out where the fitted values make no valid scenario)
    /// and, with `figures`, the figures and report.html into `dir`, as
    /// `slushsim calibrate --out dir`.
    #[pyo3(signature = (dir, figures=true, name="scenario"))]
    fn save(&self, py: Python<'_>, dir: PathBuf, figures: bool, name: &str) -> PyResult<()> {
        let fitted = self.c.fitted_toml(name).ok();
        py.detach(|| write_calibration(&dir, &self.c, fitted.as_deref(), figures).map(|_| ()))
            .map_err(|e| Failure::Io(chain(&e)).into_py())
    }
}
