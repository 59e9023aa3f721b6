//! `run()` and its result: the time series by column name as NumPy arrays
//! (the columns of timeseries.csv, same names, same numbers), the summary
//! as the dict summary.json holds, and `save()` / `figures()` writing what
//! `slushsim run --out` writes. The solve runs with the GIL released.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

use numpy::PyArray1;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use slushsim::figures::{Columns, PlotOptions, Results};
use slushsim::output::csv_header;

use crate::convert::to_py_via_json;
use crate::measure::PyMeasurement;
use crate::pipeline::{self, Drive, RunOutput};
use crate::scenario::PyScenario;

/// The result of one run.
#[pyclass(name = "_RunResult", module = "slushsim._slushsim", frozen)]
pub struct PyRunResult {
    out: RunOutput,
    /// The columns as timeseries.csv holds them (made on first access).
    columns: OnceLock<Columns>,
    /// Wall time of the library call (measurement analysis, model build,
    /// solve and sampling, claims, summary) \[s\].
    library_wall_s: f64,
    /// CPU time of this thread in that call \[s\] (NaN where unknown).
    library_cpu_s: f64,
    /// Wall-clock start and end of that call, UNIX time \[s\].
    wall_interval: (f64, f64),
}

/// CPU time of the calling thread \[s\] (NaN where the platform has no such clock).
fn thread_cpu_s() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec into the valid `ts`.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64;
        }
    }
    f64::NAN
}

/// Now as UNIX time \[s\].
fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Runs `scenario` (named `name` in messages). A `[measurement]` file is
/// read relative to `base_dir`; `drive` (a measurement) replaces it.
#[pyfunction]
#[pyo3(signature = (scenario, name, base_dir=None, drive=None, cutoff_hz=None))]
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    name: &str,
    base_dir: Option<PathBuf>,
    drive: Option<&PyMeasurement>,
    cutoff_hz: Option<f64>,
) -> PyResult<PyRunResult> {
    let mut sc = scenario.inner.clone();
    let given = drive.map(|m| Drive {
        measurement: m.inner.clone(),
        import: m.import.clone(),
        cutoff_hz,
    });
    if let Some(d) = &given {
        sc.measurement = Some(pipeline::source_of(d));
    }
    let sc = &sc;
    let (out, library_wall_s, library_cpu_s, wall_interval) = py
        .detach(|| {
            let wall_start = unix_now();
            let cpu_start = thread_cpu_s();
            let start = Instant::now();
            let drive = match given {
                Some(d) => Some(d),
                None => pipeline::read_source(sc, base_dir.as_deref())?,
            };
            let out = pipeline::execute(sc, name, drive.as_ref())?;
            let took = start.elapsed().as_secs_f64();
            let cpu = thread_cpu_s() - cpu_start;
            Ok((out, took, cpu, (wall_start, unix_now())))
        })
        .map_err(pipeline::Failure::into_py)?;
    Ok(PyRunResult {
        out,
        columns: OnceLock::new(),
        library_wall_s,
        library_cpu_s,
        wall_interval,
    })
}

/// Plot options: layers and instants of the figures (as `--layers`,
/// `--heat-layers`, `--instants`).
pub fn plot_options(
    layers: Option<Vec<usize>>,
    heat_layers: Option<Vec<usize>>,
    instants: Option<Vec<f64>>,
) -> PlotOptions {
    PlotOptions {
        velocity_layers: layers,
        heat_layers,
        instants,
    }
}

impl PyRunResult {
    /// The columns of timeseries.csv, read back from the text the library
    /// writes (its shortest round-trip decimals read back to the same
    /// numbers), so every column is exactly the file's, whatever it holds.
    fn read_columns(&self) -> PyResult<&Columns> {
        if let Some(c) = self.columns.get() {
            return Ok(c);
        }
        let c = Columns::parse(&pipeline::csv_text(&self.out), "timeseries.csv")
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
        Ok(self.columns.get_or_init(|| c))
    }

    fn names(&self) -> Vec<String> {
        let mut h = csv_header(self.out.rec.v.len());
        if self.out.mu_measured.is_some() {
            h.push("mu_x_measured".to_string());
        }
        h
    }
}

/// What the figures are drawn from: the time series as timeseries.csv has it
/// and the summary (as `slushsim plot` reads them back).
fn results_of(out: &RunOutput) -> Result<Results, pipeline::Failure> {
    let csv = pipeline::csv_text(out);
    Ok(Results {
        columns: Columns::parse(&csv, "timeseries.csv").map_err(pipeline::Failure::Io)?,
        summary: out.summary.clone(),
    })
}

#[pymethods]
impl PyRunResult {
    /// Column names, in the order of timeseries.csv.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names()
    }

    /// One column as a new float64 array of shape (samples,).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.read_columns()?.get(name).map_err(|_| {
            PyKeyError::new_err(format!(
                "no column `{name}` (columns: {})",
                self.names().join(", ")
            ))
        })?;
        Ok(PyArray1::from_slice(py, v))
    }

    /// Every column, one row each: a float64 array of shape (columns,
    /// samples), C-contiguous (its transpose is the table of timeseries.csv).
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names = self.names();
        let t = self.read_columns()?;
        let mut flat = Vec::with_capacity(names.len() * t.len());
        for n in &names {
            flat.extend_from_slice(t.get(n).map_err(PyKeyError::new_err)?);
        }
        PyArray1::from_vec(py, flat)
            .into_any()
            .call_method1("reshape", ((names.len(), t.len()),))
    }

    /// Number of samples (rows of timeseries.csv).
    fn __len__(&self) -> usize {
        self.out.rec.len()
    }

    /// summary.json as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.out.summary)
    }

    /// The claims C1–C4 as a list of dicts (id, statement, pass, applicable, detail).
    #[getter]
    fn claims<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_via_json(py, &self.out.summary.claims)
    }

    /// Wall time of the library call behind `run()` \[s\] (analysis, build, solve, sampling, summary).
    #[getter]
    fn library_wall_s(&self) -> f64 {
        self.library_wall_s
    }

    /// CPU time of the calling thread in the library call behind `run()` \[s\]
    /// (NaN where the platform has no thread CPU clock).
    #[getter]
    fn library_cpu_s(&self) -> f64 {
        self.library_cpu_s
    }

    /// Wall-clock start and end of the library call, UNIX time \[s\]: runs in
    /// other threads whose intervals overlap this one ran at the same time
    /// (the GIL is released for the call).
    #[getter]
    fn wall_interval(&self) -> (f64, f64) {
        self.wall_interval
    }

    /// Wall time of the integration alone \[s\] (summary.json's `solve_wall_s`).
    #[getter]
    fn solve_wall_s(&self) -> f64 {
        self.out.res.solve_wall_s
    }

    /// timeseries.csv as text.
    fn to_csv(&self, py: Python<'_>) -> String {
        py.detach(|| pipeline::csv_text(&self.out))
    }

    /// Writes what `slushsim run --out DIR` writes (timeseries.csv,
    /// summary.json, and the figures unless `figures=False`).
    #[pyo3(signature = (dir, figures=true, layers=None, heat_layers=None, instants=None))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        figures: bool,
        layers: Option<Vec<usize>>,
        heat_layers: Option<Vec<usize>>,
        instants: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let o = plot_options(layers, heat_layers, instants);
        py.detach(|| pipeline::save(&self.out, &dir, figures.then_some(&o)))
            .map_err(pipeline::Failure::into_py)
    }

    /// Draws the figures of this run into `dir/figures` (PNG and SVG), as
    /// `slushsim run` and `slushsim plot` do; returns how many.
    #[pyo3(signature = (dir, layers=None, heat_layers=None, instants=None))]
    fn figures(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        layers: Option<Vec<usize>>,
        heat_layers: Option<Vec<usize>>,
        instants: Option<Vec<f64>>,
    ) -> PyResult<usize> {
        let o = plot_options(layers, heat_layers, instants);
        py.detach(|| pipeline::draw(&results_of(&self.out)?, &dir, &o))
            .map_err(pipeline::Failure::into_py)
    }
}
