//! One run as `slushsim run` makes it: the measurement (if any) read,
//! analysed and turned into drive signals, the model built and run, the
//! claims checked and the summary made; and the results written as `--out`
//! writes them. Runs without the Python interpreter (no Python objects), so
//! the caller can release the GIL around it.

use std::path::{Path, PathBuf};

use slushsim::claims;
use slushsim::figures::{Columns, PlotOptions, Results, render_all};
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::{AnalysisOptions, Measurement};
use slushsim::output::{Comparison, Summary, timeseries_csv, write_atomic, write_results};
use slushsim::run::{Recorder, RunResult, run};
use slushsim::scenario::{MeasurementSource, Scenario};

/// A library error by kind, carried out of the GIL-free section.
#[derive(Debug)]
pub enum Failure {
    Scenario(String),
    Measurement(String),
    Run(String),
    Io(String),
}

impl Failure {
    pub fn into_py(self) -> pyo3::PyErr {
        use crate::errors::{MeasurementError, RunError, ScenarioError};
        match self {
            Failure::Scenario(m) => ScenarioError::new_err(m),
            Failure::Measurement(m) => MeasurementError::new_err(m),
            Failure::Run(m) => RunError::new_err(m),
            Failure::Io(m) => pyo3::exceptions::PyOSError::new_err(m),
        }
    }
}

/// An error and its causes, as the command line prints it (`{:#}`).
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// A measurement that drives the run, with how it was read.
#[derive(Debug, Clone)]
pub struct Drive {
    pub measurement: Measurement,
    pub import: ImportOptions,
    pub cutoff_hz: Option<f64>,
}

/// Everything one run produced, kept in memory.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub rec: Recorder,
    pub res: RunResult,
    pub summary: Summary,
    /// The measured μ_x at every sample, when a measurement drove the run.
    pub mu_measured: Option<Vec<f64>>,
}

/// Reads the measurement file a scenario's `[measurement]` names, relative
/// to `base` (the scenario file's directory), as `slushsim run` does.
pub fn read_source(sc: &Scenario, base: Option<&Path>) -> Result<Option<Drive>, Failure> {
    let Some(ms) = &sc.measurement else {
        return Ok(None);
    };
    let path = if Path::new(&ms.file).is_absolute() {
        PathBuf::from(&ms.file)
    } else {
        base.unwrap_or(Path::new("")).join(&ms.file)
    };
    let name = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Failure::Measurement(format!("cannot read measurement file {name}: {e}")))?;
    let import = ms.import_options(sc.drive.drum_radius);
    let measurement =
        parse(&text, &name, &import).map_err(|e| Failure::Measurement(e.to_string()))?;
    Ok(Some(Drive {
        measurement,
        import,
        cutoff_hz: ms.cutoff_hz,
    }))
}

/// How a measurement given as an object is recorded in the summary's
/// scenario (as `[measurement]` of a file records it).
pub fn source_of(d: &Drive) -> MeasurementSource {
    MeasurementSource {
        file: d.measurement.source.clone(),
        columns: d.import.columns.clone(),
        units: d.import.units.clone(),
        dynamic_radius: Some(d.import.dynamic_radius),
        cutoff_hz: d.cutoff_hz,
        delimiter: d.import.delimiter,
        decimal_comma: d.import.decimal_comma,
    }
}

/// Runs `sc` (named `name` in messages), driven by `drive` if given, as
/// `slushsim run` does: the measurement analysed (low-pass with its
/// cut-off) and its channels made the drive signals; the summary records
/// `sc` as given.
pub fn execute(sc: &Scenario, name: &str, drive: Option<&Drive>) -> Result<RunOutput, Failure> {
    let mut measured = None;
    let run_sc = match drive {
        None => sc.clone(),
        Some(d) => {
            let m = &d.measurement;
            let an = m
                .analyze(&AnalysisOptions {
                    cutoff_hz: d.cutoff_hz,
                    contact_area: sc.sub_block.contact_area,
                    print_area: sc.sub_block.print_area,
                })
                .map_err(|e| Failure::Measurement(format!("measurement {}: {e}", m.source)))?;
            measured = Some(m.force_coefficient_signal(an.filtered.as_ref()));
            sc.with_measured_drive(m, an.filtered.as_ref())
        }
    };
    let model = run_sc
        .build(name)
        .map_err(|e| Failure::Scenario(e.to_string()))?;
    let mut rec = Recorder::default();
    let res = run(&model, &run_sc.run, &run_sc.solver, &mut rec).map_err(|e| {
        Failure::Run(format!(
            "run of {name} failed; no results were written: {e}"
        ))
    })?;
    let claims = claims::check(&rec);
    let mut summary = Summary::new(sc, &rec, &res, claims);
    summary.scenario.run.duration = run_sc.run.duration;
    let mu_measured: Option<Vec<f64>> = measured
        .as_ref()
        .map(|mu| rec.t.iter().map(|&t| mu.value(t)).collect());
    if let (Some(d), Some(mu)) = (drive, &mu_measured) {
        summary.measurement = Some(Comparison::new(
            &d.measurement.source,
            d.measurement.synthetic,
            d.cutoff_hz,
            &rec.force_coefficient,
            mu,
        ));
    }
    Ok(RunOutput {
        rec,
        res,
        summary,
        mu_measured,
    })
}

/// `timeseries.csv` as text.
pub fn csv_text(out: &RunOutput) -> String {
    timeseries_csv(&out.rec, out.mu_measured.as_deref())
}

/// Writes `dir/timeseries.csv`, `dir/summary.json` and, with `figures`,
/// `dir/figures/*.png|svg`, as `slushsim run --out dir` does.
pub fn save(out: &RunOutput, dir: &Path, figures: Option<&PlotOptions>) -> Result<(), Failure> {
    if dir.exists() && !dir.is_dir() {
        return Err(Failure::Io(format!(
            "{} exists and is not a directory",
            dir.display()
        )));
    }
    let csv = csv_text(out);
    write_results(dir, &csv, &out.summary)
        .map_err(|e| Failure::Io(format!("cannot write results into {}: {e}", dir.display())))?;
    if let Some(o) = figures {
        let r = Results {
            columns: Columns::parse(&csv, "timeseries.csv").map_err(Failure::Io)?,
            summary: out.summary.clone(),
        };
        draw(&r, dir, o)?;
    }
    Ok(())
}

/// Draws the figures of `r` into `dir/figures`; returns how many.
pub fn draw(r: &Results, dir: &Path, o: &PlotOptions) -> Result<usize, Failure> {
    let figs = render_all(r, o).map_err(|e| {
        Failure::Io(format!(
            "results are in {}, but the figures failed: {e}",
            dir.display()
        ))
    })?;
    let fdir = dir.join("figures");
    std::fs::create_dir_all(&fdir)
        .map_err(|e| Failure::Io(format!("cannot create {}: {e}", fdir.display())))?;
    for f in &figs {
        for (ext, bytes) in [("png", f.png.as_slice()), ("svg", f.svg.as_bytes())] {
            let p = fdir.join(format!("{}.{ext}", f.name));
            write_atomic(&p, bytes)
                .map_err(|e| Failure::Io(format!("cannot write {}: {e}", p.display())))?;
        }
    }
    Ok(figs.len())
}
