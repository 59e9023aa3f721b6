//! The scenario: the library's [`Scenario`], read and written by key path
//! (`friction.mu_v0`) with [`Scenario::value_at`] and
//! [`Scenario::with_values`], so a key set from Python is validated exactly
//! as a key in a file or a `--set` on the command line. The dict-like
//! `slushsim.Scenario` of the Python package wraps this class.

use pyo3::prelude::*;
use pyo3::types::PyList;
use slushsim::scenario::{REFERENCE_TOML, Scenario};

use crate::convert::{py_to_toml, toml_to_py};

/// The tolerance in force at `path` (`solver.rtol`, `solver.atol`) when the
/// scenario leaves it unset: the contact mode's default.
fn in_force(sc: &Scenario, path: &str) -> Option<f64> {
    let solver = if sc.contact.mode == slushsim::model::ContactMode::Rolling {
        slushsim::rolling::solver_options(&sc.solver)
    } else {
        sc.solver.clone()
    };
    match path {
        "solver.rtol" => Some(solver.rtol()),
        "solver.atol" => Some(solver.atol()),
        _ => None,
    }
}
use crate::errors::{ScenarioError, scenario_err};

/// A scenario (every parameter of the model, the run and the solver).
#[pyclass(name = "_Scenario", module = "slushsim._slushsim", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    pub inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// The reference scenario of docs/model.md §11.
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

    /// The value at a key path (`None` if the key is absent or unset);
    /// `solver.rtol` and `solver.atol` left unset read as the value in
    /// force, which depends on `contact.mode` (docs/model.md §14).
    fn get<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.inner.value_at(path) {
            None => match in_force(&self.inner, path) {
                Some(x) => Ok(Some(x.into_pyobject(py)?.into_any())),
                None => Ok(None),
            },
            Some(v) => toml_to_py(py, &v).map(Some),
        }
    }

    /// Whether the key at `path` is set (a tolerance left unset reads as
    /// its value in force but is not set).
    fn is_set(&self, path: &str) -> bool {
        self.inner.value_at(path).is_some()
    }

    /// The one rule for a value from Python: an assignment (this scenario,
    /// made from `previous` by setting `paths`) is checked at once, as a
    /// file is checked when it runs. It is refused with the command line's
    /// message when it makes a valid scenario invalid, or when the error
    /// names one of the keys just set. Keys that depend on each other
    /// (`column.height_profile = "table"` and `column.height_table`) are
    /// set together with `Scenario.set`.
    fn check_assignment(
        &self,
        previous: &PyScenario,
        paths: Vec<String>,
        source_name: &str,
    ) -> PyResult<()> {
        let Err(e) = self.inner.build(source_name) else {
            return Ok(());
        };
        let key = match &e {
            slushsim::scenario::ScenarioError::Invalid { error, .. } => error.key.clone(),
            _ => String::new(),
        };
        let names_set = paths.iter().any(|p| {
            key == *p || key.starts_with(&format!("{p}.")) || p.starts_with(&format!("{key}."))
        });
        if names_set {
            return Err(scenario_err(e));
        }
        if previous.inner.build(source_name).is_ok() {
            return Err(ScenarioError::new_err(format!(
                "{e} (after setting {}; set keys that depend on each other in one call: scenario.set({{...}}))",
                paths.join(", ")
            )));
        }
        Ok(())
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
