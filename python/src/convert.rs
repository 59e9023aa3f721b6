//! Values between Python and the library's TOML and JSON trees: a scenario
//! reads as nested dicts of numbers, strings, booleans and lists; the
//! summary reads as the dict that `summary.json` holds.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};

/// A TOML value as a Python object (tables as dicts, arrays as lists).
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python value as TOML: bool, int, float (and NumPy scalars), str,
/// mappings with str keys, and sequences (lists, tuples, 1-D arrays).
/// `key` names the scenario key in the error for anything else.
pub fn py_to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(PyTypeError::new_err(format!(
                "key {key}: the integer {v} does not fit into 64 bits"
            ))),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(m) = v.cast::<PyMapping>() {
        let mut t = toml::Table::new();
        for item in m.items()?.iter() {
            let (k, x): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let Ok(k) = k.extract::<String>() else {
                return Err(PyTypeError::new_err(format!(
                    "key {key}: table keys must be strings, got {}",
                    k.repr()?
                )));
            };
            let sub = format!("{key}.{k}");
            t.insert(k, py_to_toml(&x, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    // NumPy scalars: integers have __index__, floats __float__.
    if v.hasattr("dtype")? && v.getattr("ndim")?.extract::<usize>()? == 0 {
        let item = v.call_method0("item")?;
        return py_to_toml(&item, key);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("__array__")? {
        let mut a = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            a.push(py_to_toml(&x?, &format!("{key}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    Err(PyTypeError::new_err(format!(
        "key {key}: a value of type {} cannot be a scenario value (numbers, strings, booleans, lists and dicts can)",
        v.get_type().name()?
    )))
}

/// A serialisable library value as the Python object its JSON text reads
/// as with `json.loads`: the dict of summary.json, keys in the file's order.
pub fn to_py_via_json<'py, T: serde::Serialize>(
    py: Python<'py>,
    v: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
