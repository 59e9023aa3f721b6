//! The convergence study, as `slushsim convergence`: the library's
//! [`slushsim::convergence::study`] over layer counts, its
//! convergence.json / convergence.csv and figures, written as the command
//! line writes them ([`slushsim::output::convergence::write_convergence`]).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use slushsim::convergence::{ConvergenceResult, study, to_csv};

use crate::convert::to_py_via_json;
use crate::pipeline::{Failure, chain};
use crate::scenario::PyScenario;

/// A finished convergence study.
#[pyclass(name = "_Convergence", module = "slushsim._slushsim", frozen)]
pub struct PyConvergence {
    r: ConvergenceResult,
}

/// Runs `scenario` (named `name`) at each layer count of `layers`.
#[pyfunction]
pub fn convergence_study(
    py: Python<'_>,
    scenario: &PyScenario,
    name: &str,
    layers: Vec<usize>,
) -> PyResult<PyConvergence> {
    let sc = scenario.inner.clone();
    let r = py.detach(|| study(&sc, name, &layers)).map_err(|e| {
        let msg = format!(
            "convergence study of {name} failed; nothing was written: {}",
            chain(&e)
        );
        match e {
            slushsim::convergence::ConvergenceError::Run { .. } => Failure::Run(msg),
            _ => Failure::Scenario(msg),
        }
        .into_py()
    })?;
    Ok(PyConvergence { r })
}

#[pymethods]
impl PyConvergence {
    /// convergence.json as a dict.
    #[getter]
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.r)
    }

    /// convergence.csv's text.
    fn to_csv(&self) -> String {
        to_csv(&self.r)
    }

    /// The figures: (name, title, PNG bytes).
    fn figures<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(String, String, Bound<'py, PyBytes>)>> {
        let figs = py
            .detach(|| slushsim::figures::convergence::render(&self.r))
            .map_err(|e| Failure::Io(chain(&e)).into_py())?;
        Ok(figs
            .into_iter()
            .map(|f| (f.name, f.title, PyBytes::new(py, &f.png)))
            .collect())
    }

    /// Writes convergence.json, convergence.csv and (with `figures`)
    /// figures/ into `dir`, as `slushsim convergence --out dir`.
    #[pyo3(signature = (dir, figures=true))]
    fn save(&self, py: Python<'_>, dir: PathBuf, figures: bool) -> PyResult<usize> {
        py.detach(|| slushsim::output::convergence::write_convergence(&dir, &self.r, figures))
            .map_err(|e| Failure::Io(chain(&e)).into_py())
    }
}
