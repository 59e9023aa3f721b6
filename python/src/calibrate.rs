//! Calibration, as `slushsim calibrate`: scenario keys fitted to a drum
//! test by [`slushsim::calibrate::calibrate`] (bounded Levenberg–Marquardt,
//! multi-start, intervals, correlations), with the options of the
//! scenario's `[calibration]` section (set from Python by key path) and the
//! free parameters as `--fit KEY=LO:HI[:log][:START]` texts
//! ([`slushsim::calibrate::parse_fit_list`]).

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slushsim::calibrate::{Calibration, calibrate, parse_fit_list};
use slushsim::measure::Measurement;
use slushsim::measure::csv::parse;
use slushsim::output::write_atomic;
use slushsim::scenario::{MeasurementSource, Scenario};

use crate::convert::to_py_via_json;
use crate::measure::PyMeasurement;
use crate::pipeline::{Failure, chain};
use crate::scenario::PyScenario;

/// A finished calibration.
#[pyclass(name = "_Calibration", module = "slushsim._slushsim", frozen)]
pub struct PyCalibration {
    c: Calibration,
}

/// The measurement the scenario's `[measurement]` names, its file relative
/// to `base` (the scenario file's directory), as `slushsim calibrate` reads it.
fn scenario_measurement(
    sc: &Scenario,
    base: &Path,
) -> Result<(MeasurementSource, Measurement), Failure> {
    let Some(ms) = &sc.measurement else {
        return Err(Failure::Scenario(
            "no measurement to fit: give drive=... or [measurement] file = ... in the scenario"
                .into(),
        ));
    };
    let p = Path::new(&ms.file);
    let ms = MeasurementSource {
        file: if p.is_absolute() {
            ms.file.clone()
        } else {
            base.join(p).display().to_string()
        },
        ..ms.clone()
    };
    let text = std::fs::read_to_string(&ms.file).map_err(|e| {
        Failure::Measurement(format!("cannot read measurement file {}: {e}", ms.file))
    })?;
    let m = parse(&text, &ms.file, &ms.import_options(sc.drive.drum_radius))
        .map_err(|e| Failure::Measurement(e.to_string()))?;
    Ok((ms, m))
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
    let mut sc = scenario.inner.clone();
    let given = drive.map(|m| (m.inner.clone(), m.import.clone()));
    let base = base_dir.unwrap_or_default();
    let c = py
        .detach(|| -> Result<Calibration, Failure> {
            let mut o = sc.calibration.clone().unwrap_or_default();
            if let Some(f) = &fit {
                o.parameters = Vec::new();
                for text in f {
                    o.parameters
                        .extend(parse_fit_list(text).map_err(|e| Failure::Scenario(chain(&e)))?);
                }
            }
            let (ms, m) = match given {
                Some((m, import)) => (
                    MeasurementSource {
                        file: m.source.clone(),
                        columns: import.columns.clone(),
                        units: import.units.clone(),
                        dynamic_radius: Some(import.dynamic_radius),
                        cutoff_hz,
                        compare_from: None,
                        delimiter: import.delimiter,
                        decimal_comma: import.decimal_comma,
                    },
                    m,
                ),
                None => scenario_measurement(&sc, &base)?,
            };
            sc.measurement = Some(ms);
            calibrate(&sc, &m, &o).map_err(|e| Failure::Scenario(chain(&e)))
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

    /// Writes calibration.json and, with `figures`, the figures and
    /// report.html into `dir`, as `slushsim calibrate --out dir`.
    #[pyo3(signature = (dir, figures=true))]
    fn save(&self, py: Python<'_>, dir: PathBuf, figures: bool) -> PyResult<()> {
        py.detach(|| -> Result<(), Failure> {
            let json =
                serde_json::to_string_pretty(&self.c).map_err(|e| Failure::Io(e.to_string()))?;
            let figs = if figures {
                slushsim::figures::calibration::render(&self.c).map_err(Failure::Io)?
            } else {
                Vec::new()
            };
            let io = |e: std::io::Error| Failure::Io(format!("{}: {e}", dir.display()));
            std::fs::create_dir_all(&dir).map_err(io)?;
            write_atomic(&dir.join("calibration.json"), json.as_bytes()).map_err(io)?;
            if !figs.is_empty() {
                let fdir = dir.join("figures");
                std::fs::create_dir_all(&fdir).map_err(io)?;
                for f in &figs {
                    write_atomic(&fdir.join(format!("{}.png", f.name)), &f.png).map_err(io)?;
                    write_atomic(&fdir.join(format!("{}.svg", f.name)), f.svg.as_bytes())
                        .map_err(io)?;
                }
                let page = slushsim::calibrate::report::page(&self.c, &figs);
                write_atomic(&dir.join("report.html"), page.as_bytes()).map_err(io)?;
            }
            Ok(())
        })
        .map_err(Failure::into_py)
    }
}
