//! `run()` and its result: the time series by column name as NumPy arrays
//! (the columns of timeseries.csv, same names, same numbers), the summary
//! as the dict summary.json holds, and `save()` / `figures()` writing what
//! `slushsim run --out` writes. The solve runs with the GIL released.

use std::path::PathBuf;
use std::time::Instant;

use numpy::PyArray1;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use slushsim::figures::PlotOptions;

use crate::convert::to_py_via_json;
use crate::measure::PyMeasurement;
use crate::pipeline::{self, Drive, RunOutput};
use crate::scenario::PyScenario;

/// The result of one run.
#[pyclass(name = "_RunResult", module = "slushsim._slushsim", frozen)]
pub struct PyRunResult {
    out: RunOutput,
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

/// Runs `scenario` (named `name` in messages), as `slushsim run` does: a
/// `[measurement]` file is read relative to `base_dir`; `drive` (a
/// measurement) replaces it; `duration` is `--duration`.
#[pyfunction]
#[pyo3(signature = (scenario, name, base_dir=None, drive=None, cutoff_hz=None, compare_from=None, duration=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    name: &str,
    base_dir: Option<PathBuf>,
    drive: Option<&PyMeasurement>,
    cutoff_hz: Option<f64>,
    compare_from: Option<f64>,
    duration: Option<f64>,
) -> PyResult<PyRunResult> {
    let sc = scenario.inner.clone();
    let given = drive.map(|m| Drive {
        measurement: m.inner.clone(),
        import: m.import.clone(),
        cutoff_hz,
        compare_from,
    });
    let base = base_dir.unwrap_or_default();
    let (out, library_wall_s, library_cpu_s, wall_interval) = py
        .detach(|| {
            let wall_start = unix_now();
            let cpu_start = thread_cpu_s();
            let start = Instant::now();
            let out = pipeline::execute(sc, name, &base, given, duration)?;
            let took = start.elapsed().as_secs_f64();
            let cpu = thread_cpu_s() - cpu_start;
            Ok((out, took, cpu, (wall_start, unix_now())))
        })
        .map_err(pipeline::Failure::into_py)?;
    Ok(PyRunResult {
        out,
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

#[pymethods]
impl PyRunResult {
    /// Column names, in the order of timeseries.csv.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.out.table.names.clone()
    }

    /// One column as a new float64 array of shape (samples,) (NaN where an
    /// extra column's cell of timeseries.csv is empty).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = &self.out.table;
        let v = t.get(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "no column `{name}` (columns: {})",
                t.names.join(", ")
            ))
        })?;
        Ok(PyArray1::from_slice(py, v))
    }

    /// Every column, one row each: a float64 array of shape (columns,
    /// samples), C-contiguous (its transpose is the table of timeseries.csv).
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.out.table;
        let flat: Vec<f64> = t.columns.concat();
        PyArray1::from_vec(py, flat)
            .into_any()
            .call_method1("reshape", ((t.columns.len(), t.len()),))
    }

    /// Number of samples (rows of timeseries.csv).
    fn __len__(&self) -> usize {
        self.out.table.len()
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
        py.detach(|| self.out.table.to_csv())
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

    /// The figures of this run in memory (default plot options): (name,
    /// title, PNG bytes), as `slushsim run` draws them.
    fn figure_pngs<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(String, String, Bound<'py, pyo3::types::PyBytes>)>> {
        let o = plot_options(None, None, None);
        let figs = py
            .detach(|| pipeline::figures_of(&self.out, &o))
            .map_err(pipeline::Failure::into_py)?;
        Ok(figs
            .into_iter()
            .map(|f| (f.name, f.title, pyo3::types::PyBytes::new(py, &f.png)))
            .collect())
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
        py.detach(|| pipeline::draw(&self.out, &dir, &o))
            .map_err(pipeline::Failure::into_py)
    }
}
