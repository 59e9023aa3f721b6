//! Drum-test measurements, as `slushsim measure`: a CSV with its
//! column/unit mapping ([`slushsim::measure::csv::parse`]) or NumPy arrays
//! ([`Measurement::from_arrays`]); the derived quantities and zero-phase
//! filter ([`Measurement::analyze`]); the Magic Formula fit
//! ([`slushsim::measure::fit::fit_magic_formula`]); the synthetic test.

use std::collections::BTreeMap;
use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slushsim::measure::arrays::Channels;
use slushsim::measure::csv::{ImportOptions, derived_csv, parse};
use slushsim::measure::fit::{self, FitResult};
use slushsim::measure::synth::{SynthOptions, generate};
use slushsim::measure::{Analysis, AnalysisOptions, Derived, Measurement};
use slushsim::output::measurement::{
    AnalysisRecord, fit_analysis, fit_measured, tir_file, write_analysis, write_fit,
};
use slushsim::tire::measured::PlainNominal;

use crate::convert::to_py_via_json;
use crate::errors::{import_err, keyword, measurement_err};

/// A drum-test measurement in SI units.
#[pyclass(name = "_Measurement", module = "slushsim._slushsim", frozen)]
#[derive(Clone)]
pub struct PyMeasurement {
    pub inner: Measurement,
    /// How it was read (recorded in a run's summary when it drives one).
    pub import: ImportOptions,
}

/// An analysis: derived series (raw and filtered) and the summary of
/// `measurement.json`.
#[pyclass(name = "_Analysis", module = "slushsim._slushsim", frozen)]
pub struct PyAnalysis {
    m: Measurement,
    a: Analysis,
    /// The Magic Formula fit of `measurement.json`, or why there is none.
    fit: Result<FitResult, String>,
}

fn import_options(
    columns: Option<BTreeMap<String, String>>,
    units: Option<BTreeMap<String, String>>,
    dynamic_radius: Option<f64>,
    drum_radius: Option<f64>,
) -> ImportOptions {
    let d = ImportOptions::default();
    ImportOptions {
        columns: columns.unwrap_or_default(),
        units: units.unwrap_or_default(),
        dynamic_radius: dynamic_radius.unwrap_or(d.dynamic_radius),
        drum_radius: drum_radius.unwrap_or(d.drum_radius),
        ..d
    }
}

fn derived_dict<'py>(
    py: Python<'py>,
    m: &Measurement,
    d: &Derived,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let arr = |v: &[f64]| PyArray1::from_slice(py, v);
    out.set_item("t", arr(&m.t))?;
    out.set_item("F_z", arr(&d.wheel_load))?;
    out.set_item("F_x", arr(&d.longitudinal_force))?;
    out.set_item("R_dyn", arr(&m.dynamic_radius))?;
    out.set_item("V_dr", arr(&d.drum_speed))?;
    out.set_item("V_T", arr(&d.tire_speed))?;
    out.set_item("S_x", arr(&d.slip))?;
    out.set_item("mu_x", arr(&d.force_coefficient))?;
    out.set_item("F_n", arr(&d.sub_block_load))?;
    Ok(out)
}

fn fit_dict<'py>(py: Python<'py>, f: &FitResult, tir: String) -> PyResult<Bound<'py, PyAny>> {
    let d = to_py_via_json(py, f)?;
    d.set_item("tir", tir)?;
    Ok(d)
}

#[pymethods]
impl PyMeasurement {
    /// Parses CSV text (`source_name` names it in messages), with
    /// channel → column name and channel → unit mappings.
    #[staticmethod]
    #[pyo3(signature = (text, source_name, columns=None, units=None, dynamic_radius=None, drum_radius=None, delimiter=None, decimal_comma=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_csv(
        text: &str,
        source_name: &str,
        columns: Option<BTreeMap<String, String>>,
        units: Option<BTreeMap<String, String>>,
        dynamic_radius: Option<f64>,
        drum_radius: Option<f64>,
        delimiter: Option<char>,
        decimal_comma: Option<bool>,
    ) -> PyResult<Self> {
        let import = ImportOptions {
            delimiter,
            decimal_comma,
            ..import_options(columns, units, dynamic_radius, drum_radius)
        };
        let inner = parse(text, source_name, &import).map_err(import_err)?;
        Ok(PyMeasurement { inner, import })
    }

    /// Builds a measurement from float arrays by channel name (SI units).
    #[staticmethod]
    #[pyo3(signature = (channels, source_name, dynamic_radius=None, drum_radius=None, synthetic=false))]
    fn from_arrays(
        channels: BTreeMap<String, PyReadonlyArray1<'_, f64>>,
        source_name: &str,
        dynamic_radius: Option<f64>,
        drum_radius: Option<f64>,
        synthetic: bool,
    ) -> PyResult<Self> {
        let import = import_options(None, None, dynamic_radius, drum_radius);
        let mut c = Channels::default();
        for (k, v) in channels {
            c.series.insert(k, v.as_array().to_vec());
        }
        let inner = Measurement::from_arrays(
            source_name,
            &c,
            import.dynamic_radius,
            import.drum_radius,
            synthetic,
        )
        .map_err(measurement_err)?;
        Ok(PyMeasurement { inner, import })
    }

    /// The import's warnings (a channel whose numbers look like a wrong
    /// unit), each hint in the keyword arguments of `from_csv`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings
            .iter()
            .map(|w| w.message_with(&keyword))
            .collect()
    }

    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    #[getter]
    fn synthetic(&self) -> bool {
        self.inner.synthetic
    }

    fn __len__(&self) -> usize {
        self.inner.t.len()
    }

    /// The channels in SI units: t, F_z, F_x, V_T, V_dr, R_dyn (new float64 arrays).
    fn channels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.inner;
        let d = PyDict::new(py);
        for (k, v) in [
            ("t", &m.t),
            ("F_z", &m.wheel_load),
            ("F_x", &m.longitudinal_force),
            ("V_T", &m.tire_speed),
            ("V_dr", &m.drum_speed),
            ("R_dyn", &m.dynamic_radius),
        ] {
            d.set_item(k, PyArray1::from_slice(py, v))?;
        }
        for (k, v) in [("alpha", &m.slip_angle), ("F_y", &m.lateral_force)] {
            if let Some(v) = v {
                d.set_item(k, PyArray1::from_slice(py, v))?;
            }
        }
        Ok(d)
    }

    /// Gaps in the sampling (reported, never filled in): list of dicts line, from, to.
    #[getter]
    fn gaps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.inner.gaps)
    }

    /// Derived quantities and the summary, as `slushsim measure analyze`.
    #[pyo3(signature = (cutoff_hz=None, contact_area=1.0e-4, print_area=0.0191))]
    fn analyze(
        &self,
        py: Python<'_>,
        cutoff_hz: Option<f64>,
        contact_area: f64,
        print_area: f64,
    ) -> PyResult<PyAnalysis> {
        for (k, v) in [("contact_area", contact_area), ("print_area", print_area)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(measurement_err(format!(
                    "{k} {v}: must be a finite number > 0 (m²)"
                )));
            }
        }
        let o = AnalysisOptions {
            cutoff_hz,
            contact_area,
            print_area,
        };
        let a = py
            .detach(|| self.inner.analyze(&o))
            .map_err(measurement_err)?;
        let fit = py
            .detach(|| fit_analysis(&self.inner, &a))
            .map(|f| f.fit)
            .map_err(|e| e.to_string());
        Ok(PyAnalysis {
            m: self.inner.clone(),
            a,
            fit,
        })
    }

    /// Least-squares Magic Formula fit of μ_x(S_x), as `slushsim measure
    /// fit`: on the filtered series with `cutoff_hz`; with `shifts` also S_h,
    /// S_v. Returns fit.json as a dict plus `tir` (the MF 6.1 .tir file); with
    /// `out`, writes `out/fit.json` and `out/longitudinal.tir` too.
    #[pyo3(signature = (cutoff_hz=None, shifts=false, out=None))]
    fn fit<'py>(
        &self,
        py: Python<'py>,
        cutoff_hz: Option<f64>,
        shifts: bool,
        out: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = &self.inner;
        let o = AnalysisOptions {
            cutoff_hz,
            ..AnalysisOptions::default()
        };
        let mf = py
            .detach(|| fit_measured(m, &o, shifts))
            .map_err(measurement_err)?;
        if let Some(dir) = out {
            py.detach(|| write_fit(&dir, &mf))
                .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        }
        fit_dict(py, &mf.fit, mf.tir())
    }
}

#[pymethods]
impl PyAnalysis {
    /// measurement.json as a dict (the summary with the Magic Formula fit).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let record = AnalysisRecord {
            summary: &self.a.summary,
            magic_formula: self.fit.as_ref().ok(),
            magic_formula_error: self.fit.as_ref().err().cloned(),
        };
        to_py_via_json(py, &record)
    }

    /// Derived series of the raw channels: t, F_z, F_x, R_dyn, V_dr, V_T, S_x, mu_x, F_n.
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        derived_dict(py, &self.m, &self.a.raw)
    }

    /// The same of the filtered channels (None without a cut-off).
    #[getter]
    fn filtered<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.a
            .filtered
            .as_ref()
            .map(|f| derived_dict(py, &self.m, f))
            .transpose()
    }

    /// derived.csv as text.
    fn to_csv(&self) -> String {
        derived_csv(&self.m, &self.a)
    }

    /// Writes `dir/derived.csv`, `dir/measurement.json` (with the Magic
    /// Formula fit) and `dir/longitudinal.tir`, as `slushsim measure analyze
    /// --out dir`.
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.detach(|| write_analysis(&dir, &self.m, &self.a))
            .map(|_| ())
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))
    }
}

/// The Magic Formula fit of `mu` against `slip` (float arrays); returns
/// fit.json as a dict plus `tir` (at nominal load `fz_nominal` \[N\]).
#[pyfunction]
#[pyo3(signature = (slip, mu, shifts=false, fz_nominal=4000.0))]
pub fn fit_magic_formula<'py>(
    py: Python<'py>,
    slip: PyReadonlyArray1<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    shifts: bool,
    fz_nominal: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let (s, m) = (slip.as_array().to_vec(), mu.as_array().to_vec());
    if s.len() != m.len() {
        return Err(measurement_err(format!(
            "slip has {} points, mu has {}",
            s.len(),
            m.len()
        )));
    }
    let f = py
        .detach(|| fit::fit_magic_formula(&s, &m, shifts))
        .map_err(measurement_err)?;
    let nominal = PlainNominal::at_load(
        fz_nominal,
        &s,
        "source: slip and mu arrays given to slushsim.fit_magic_formula",
    );
    fit_dict(py, &f, tir_file(&f, &nominal))
}

/// The synthetic reference drum test (`slushsim measure synth`): its CSV
/// text and the measurement read back from that text (so it is the same
/// measurement as the file `slushsim measure synth` writes, read).
#[pyfunction]
#[pyo3(signature = (seed=1))]
pub fn synthetic_measurement(seed: u64) -> PyResult<(PyMeasurement, String)> {
    let s = generate(&SynthOptions {
        seed,
        ..SynthOptions::default()
    });
    let text = s.to_csv();
    let import = ImportOptions::default();
    let inner = parse(
        &text,
        &format!("synthetic drum test (seed {seed})"),
        &import,
    )
    .map_err(import_err)?;
    Ok((PyMeasurement { inner, import }, text))
}
