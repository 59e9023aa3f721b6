//! `slushsim._slushsim`: the Python extension over the slushsim library
//! (PyO3, abi3). It only converts: every computation is a call into the
//! library, the same functions the `slushsim` command line calls, and every
//! library error becomes a Python exception with the library's message:
//!
//! | library error | Python exception |
//! |---|---|
//! | scenario parse / range / key errors | `slushsim.ScenarioError` (a `ValueError`) |
//! | measurement import, analysis, filter, fit | `slushsim.MeasurementError` (a `ValueError`) |
//! | a run that fails (unstable RK4 step, step limit, …) | `slushsim.RunError` (a `RuntimeError`) |
//! | a file that cannot be written | `OSError` |
//!
//! The Python package (python/slushsim/) puts the dict-like scenario, the
//! pandas conversion and the type stubs around this module.

use pyo3::prelude::*;

mod calibrate;
mod convergence;
mod convert;
mod errors;
mod measure;
mod pipeline;
mod result;
mod rolling;
mod scenario;
mod study;
mod tiretest;

pub use errors::{MeasurementError, RunError, ScenarioError};

#[pymodule]
fn _slushsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("MeasurementError", py.get_type::<MeasurementError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("REFERENCE_TOML", slushsim::scenario::REFERENCE_TOML)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<result::PyRunResult>()?;
    m.add_class::<measure::PyMeasurement>()?;
    m.add_class::<measure::PyAnalysis>()?;
    m.add_function(wrap_pyfunction!(result::run, m)?)?;
    m.add_function(wrap_pyfunction!(measure::fit_magic_formula, m)?)?;
    m.add_function(wrap_pyfunction!(measure::synthetic_measurement, m)?)?;
    m.add("STUDY_TEMPLATE", slushsim::study::TEMPLATE)?;
    // the calibration's options and their defaults, from the library's
    // `Default` (calibrate.__doc__ is made from it, so it cannot drift)
    m.add(
        "CALIBRATION_DEFAULTS",
        serde_json::to_string(&slushsim::calibrate::CalibrationOptions::default())
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?,
    )?;
    m.add_class::<study::PyStudy>()?;
    m.add_function(wrap_pyfunction!(study::run_study, m)?)?;
    m.add_function(wrap_pyfunction!(study::load_study, m)?)?;
    m.add_class::<study::PyPlan>()?;
    m.add_class::<study::PyStudyWriter>()?;
    m.add_function(wrap_pyfunction!(study::open_study, m)?)?;
    m.add_class::<rolling::PyRolling>()?;
    m.add_function(wrap_pyfunction!(rolling::rolling_run, m)?)?;
    m.add_function(wrap_pyfunction!(rolling::steady_rolling, m)?)?;
    m.add_function(wrap_pyfunction!(tiretest::tire_test_run, m)?)?;
    m.add_class::<convergence::PyConvergence>()?;
    m.add_function(wrap_pyfunction!(convergence::convergence_study, m)?)?;
    m.add_class::<calibrate::PyCalibration>()?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate_scenario, m)?)?;
    Ok(())
}
