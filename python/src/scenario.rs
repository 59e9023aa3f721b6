//! The scenario: the library's [`Scenario`], read and written by key path
//! (`friction.mu_v0`) with [`Scenario::value_at`] and
//! [`Scenario::with_values`], so a key set from Python is validated exactly
//! as a key in a file or a `--set` on the command line. The dict-like
//! `slushsim.Scenario` of the Python package wraps this class.

use pyo3::prelude::*;
use pyo3::types::PyList;
use slushsim::scenario::{REFERENCE_TOML, Scenario};

use crate::convert::{py_to_toml, toml_to_py};
use crate::errors::{ScenarioError, scenario_err};

/// A scenario (every parameter of the model, the run and the solver).
#[pyclass(name = "_Scenario", module = "slushsim._slushsim", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    pub inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// The reference scenario of MODEL.md section 11.
    #[staticmethod]
    fn reference() -> Self {
        PyScenario {
            inner: Scenario::default(),
        }
    }

    /// Parses TOML text; `source_name` names the file in error messages.
    #[staticmethod]
    fn from_toml(text: &str, source_name: &str) -> PyResult<Self> {
        Scenario::from_toml(text, source_name)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_err)
    }

    /// The scenario as TOML text (every key explicit).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The reference scenario as the commented template `slushsim scenario` prints.
    #[staticmethod]
    fn reference_toml() -> &'static str {
        REFERENCE_TOML
    }

    /// The value at a key path (`None` if the key is absent or unset).
    fn get<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.inner.value_at(path) {
            None => Ok(None),
            Some(v) => toml_to_py(py, &v).map(Some),
        }
    }

    /// A copy with the `(path, value)` pairs set, validated as in a file.
    fn with_values(&self, pairs: &Bound<'_, PyList>) -> PyResult<Self> {
        let mut values = Vec::with_capacity(pairs.len());
        for item in pairs.iter() {
            let (path, value): (String, Bound<'_, PyAny>) = item.extract()?;
            let v = py_to_toml(&value, &path)?;
            values.push((path, v));
        }
        self.inner
            .with_values(&values)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_err)
    }

    /// A copy without the optional key at `path` (it takes its default), e.g.
    /// `drive.slip` to drive with `drive.tire_speed`, or `measurement`.
    fn without(&self, path: &str) -> PyResult<Self> {
        let mut tree = toml::Value::try_from(&self.inner).map_err(scenario_err)?;
        let parts: Vec<&str> = path.split('.').collect();
        let (last, parents) = parts.split_last().expect("split yields one part");
        let mut node = &mut tree;
        for p in parents {
            node = node
                .as_table_mut()
                .and_then(|t| t.get_mut(*p))
                .ok_or_else(|| ScenarioError::new_err(format!("key {path}: `{p}` is not set")))?;
        }
        let removed = node.as_table_mut().and_then(|t| t.remove(*last));
        if removed.is_none() {
            return Err(ScenarioError::new_err(format!(
                "key {path}: not set in the scenario"
            )));
        }
        tree.try_into()
            .map(|inner| PyScenario { inner })
            .map_err(|e: toml::de::Error| {
                ScenarioError::new_err(format!(
                    "key {path}: cannot be removed: {}",
                    e.message().trim_end()
                ))
            })
    }

    /// The whole scenario as nested dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let tree = toml::Value::try_from(&self.inner).map_err(scenario_err)?;
        toml_to_py(py, &tree)
    }

    /// Checks every range (as `slushsim run` does before it runs): raises
    /// `ScenarioError` naming the key, the value and what is allowed.
    fn validate(&self, source_name: &str) -> PyResult<()> {
        self.inner
            .build(source_name)
            .map(|_| ())
            .map_err(scenario_err)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}
