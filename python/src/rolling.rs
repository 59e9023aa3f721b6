//! Rolling runs, as `slushsim run` with `contact.mode = "rolling"`: the
//! plan of `slushsim run` ([`crate::pipeline::plan`]) and the library's
//! [`RollingSet`] (passages, recorded passages, summary, the Magic Formula
//! fit of μ̄(S_x), the comparison with a driving measurement, figures),
//! written as the command line writes it; and steady rolling at one
//! operating point (the virtual tire test's entry point, docs/model.md
//! §18, the library's [`slushsim::rolling::steady_state`]). The runs
//! release the GIL.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use slushsim::output::resultdir::ResultDir;
use slushsim::output::write_figures;
use slushsim::rolling::set::{RollingInputs, RollingSet};
use slushsim::rolling::{SteadyCondition, SteadyOptions, steady_state};

use crate::convert::to_py_via_json;
use crate::measure::PyMeasurement;
use crate::pipeline::{self, Drive, Failure, chain};
use crate::scenario::PyScenario;

/// A rolling run's result set.
#[pyclass(name = "_Rolling", module = "slushsim._slushsim", frozen)]
pub struct PyRolling {
    set: RollingSet,
}

/// Runs the rolling contact of `scenario` (whatever its `contact.mode`),
/// as `slushsim run` does with `contact.mode = "rolling"`; `passages` is
/// `--passages`.
#[pyfunction]
#[pyo3(signature = (scenario, name, base_dir=None, drive=None, cutoff_hz=None, duration=None, passages=None))]
#[allow(clippy::too_many_arguments)]
pub fn rolling_run(
    py: Python<'_>,
    scenario: &PyScenario,
    name: &str,
    base_dir: Option<PathBuf>,
    drive: Option<&PyMeasurement>,
    cutoff_hz: Option<f64>,
    duration: Option<f64>,
    passages: Option<Vec<usize>>,
) -> PyResult<PyRolling> {
    let mut sc = scenario.inner.clone();
    sc.contact.mode = slushsim::model::ContactMode::Rolling;
    let given = drive.map(|m| Drive {
        measurement: m.inner.clone(),
        import: m.import.clone(),
        cutoff_hz,
        compare_from: None,
    });
    let base = base_dir.unwrap_or_default();
    let set = py
        .detach(|| -> Result<RollingSet, Failure> {
            let plan = pipeline::plan(sc, name, &base, given, duration)?;
            RollingSet::new(&RollingInputs {
                name: &plan.name,
                scenario: &plan.recorded,
                run_scenario: &plan.run_sc,
                model: &plan.model,
                measured: plan.driven.as_ref().map(|d| (&d.m, &d.mu_signal)),
                passages: passages.as_deref(),
                warnings: &plan.warnings,
            })
            .map_err(|e| match e {
                slushsim::rolling::set::RollingSetError::NoSuchPassage { .. } => {
                    Failure::Scenario(chain(&e))
                }
                _ => Failure::Run(chain(&e)),
            })
        })
        .map_err(Failure::into_py)?;
    Ok(PyRolling { set })
}

fn save_set(set: &RollingSet, dir: &Path, figures: bool) -> Result<(), Failure> {
    let io = |e: &dyn std::error::Error| Failure::Io(chain(e));
    let figs = if figures {
        Some(set.figures().map_err(|e| Failure::Io(chain(&e)))?)
    } else {
        None
    };
    let d = ResultDir::prepare(dir).map_err(|e| io(&e))?;
    set.write_files(d.path()).map_err(|e| io(&e))?;
    if let Some(f) = &figs {
        write_figures(d.path(), f).map_err(|e| io(&e))?;
    }
    d.commit().map_err(|e| io(&e))
}

#[pymethods]
impl PyRolling {
    /// summary.json as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.set.summary)
    }

    /// passages.csv's text.
    #[getter]
    fn passages_csv(&self) -> &str {
        &self.set.passages_csv
    }

    /// The recorded passages: (K, passage_K.csv's text).
    #[getter]
    fn series(&self) -> Vec<(usize, String)> {
        self.set.series.clone()
    }

    /// mu_bar.tir's text (None when the fit failed: summary's magic_formula_error).
    #[getter]
    fn tir(&self) -> Option<String> {
        self.set.tir.clone()
    }

    /// The figures: (name, title, PNG bytes).
    fn figures<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(String, String, Bound<'py, PyBytes>)>> {
        let figs = py
            .detach(|| self.set.figures())
            .map_err(|e| Failure::Io(chain(&e)).into_py())?;
        Ok(figs
            .into_iter()
            .map(|f| (f.name, f.title, PyBytes::new(py, &f.png)))
            .collect())
    }

    /// Writes what `slushsim run --out dir` writes for a rolling run
    /// (figures unless `figures` is false), moved into place when complete.
    #[pyo3(signature = (dir, figures=true))]
    fn save(&self, py: Python<'_>, dir: PathBuf, figures: bool) -> PyResult<()> {
        py.detach(|| save_set(&self.set, &dir, figures))
            .map_err(Failure::into_py)
    }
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
