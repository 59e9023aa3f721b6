//! Calibration, as `slushsim calibrate`: scenario keys fitted to a drum
//! test by [`slushsim::calibrate::calibrate`] (bounded Levenberg–Marquardt,
//! multi-start, intervals, correlations), with the options of the
//! scenario's `[calibration]` section (set from Python by key path) and the
//! free parameters as `--fit KEY=LO:HI[:log][:START]` texts
//! ([`slushsim::calibrate::parse_fit_list`]), assembled by the library's
//! [`slushsim::setup::CalibrationInput`] and written by
//! [`slushsim::output::calibration::write_calibration`], as the command
//! line assembles and writes them.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slushsim::calibrate::{Calibration, calibrate};
use slushsim::output::calibration::write_calibration;
use slushsim::setup::{CalibrationInput, source_of};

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
    // The library's calibration cannot be stopped part-way: it runs on a
    // thread of its own while this thread looks for Ctrl-C every 0.1 s
    // (Python handles signals on its main thread only), so an interrupt
    // returns at once; the abandoned fit ends on its own, its result dropped.
    let started = std::time::Instant::now();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let r = (|| -> Result<Calibration, Failure> {
            let input =
                CalibrationInput::new(sc, &base, false, given, &fit).map_err(plan_failure)?;
            calibrate(&input.scenario, &input.measurement, &input.options)
                .map_err(|e| Failure::Scenario(chain(&e)))
        })();
        let _ = tx.send(r);
    });
    let rx = std::sync::Mutex::new(rx);
    let c = loop {
        let got = py.detach(|| {
            rx.lock()
                .unwrap_or_else(|e| e.into_inner())
                .recv_timeout(std::time::Duration::from_millis(100))
        });
        match got {
            Ok(r) => break r.map_err(Failure::into_py)?,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    if !e.is_instance_of::<PyKeyboardInterrupt>(py) {
                        return Err(e);
                    }
                    return Err(PyKeyboardInterrupt::new_err(format!(
                        "calibrate interrupted after {:.1} s of fitting; nothing was kept: a calibration does not resume part-way, call calibrate again to start it over (the library cannot stop a fit under way: it finishes in a background thread and its result is dropped)",
                        started.elapsed().as_secs_f64()
                    )));
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "internal error (please report): the calibration's thread ended without a result",
                ));
            }
        }
    };
    Ok(PyCalibration { c })
}

#[pymethods]
impl PyCalibration {
    /// The figures (name, title, PNG bytes), as `slushsim calibrate` draws them.
    fn figure_pngs<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(String, String, Bound<'py, pyo3::types::PyBytes>)>> {
        let figs = py
            .detach(|| slushsim::figures::calibration::render(&self.c))
            .map_err(|e| Failure::Io(chain(&e)).into_py())?;
        Ok(figs
            .into_iter()
            .map(|f| (f.name, f.title, pyo3::types::PyBytes::new(py, &f.png)))
            .collect())
    }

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
