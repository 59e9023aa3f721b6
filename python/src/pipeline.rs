//! One run as `slushsim run` makes it, through the library's
//! [`slushsim::setup::RunSetup`] (scenario resolved and built, measurement read,
//! analysed and made the drive, warnings, comparison, summary), recorded
//! whole in memory by [`TableRecorder`]; and the result set written as
//! `--out` writes it ([`ResultDir`]: a temporary directory moved into
//! place). Runs without the Python interpreter (no Python objects), so the
//! caller can release the GIL around it.

use std::error::Error;
use std::path::Path;

use slushsim::figures::{PlotOptions, Results, render_all};
use slushsim::measure::Measurement;
use slushsim::measure::csv::ImportOptions;
use slushsim::output::resultdir::ResultDir;
use slushsim::output::table::{Table, TableRecorder};
use slushsim::output::{Summary, TableShape, write_figures};
use slushsim::run::{Observer, Observers, RunResult, run};
use slushsim::scenario::Scenario;
use slushsim::setup::{RunSetup, SetupError, source_of};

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
pub fn chain(e: &dyn Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        // a message that already ends with its source's (the library's
        // errors print their cause) has it once, as the command line does
        let m = c.to_string();
        if !s.ends_with(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        cause = c.source();
    }
    s
}

pub fn plan_failure(e: SetupError) -> Failure {
    match e {
        SetupError::Scenario(_)
        | SetupError::TooLong { .. }
        | SetupError::CompareFrom(_)
        | SetupError::NoMeasurement
        | SetupError::Calibration(_) => Failure::Scenario(chain(&e)),
        _ => Failure::Measurement(chain(&e)),
    }
}

/// A measurement given as an object, with how it was read.
#[derive(Debug, Clone)]
pub struct Drive {
    pub measurement: Measurement,
    pub import: ImportOptions,
    pub cutoff_hz: Option<f64>,
    /// Start of the comparison \[s\] (default 0.5 s).
    pub compare_from: Option<f64>,
}

/// Everything one run produced, kept in memory.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub table: Table,
    pub res: RunResult,
    pub summary: Summary,
    /// t_end of the run \[s\] (for checking figure instants).
    pub duration: f64,
}

/// Plans and runs `sc` (named `name` in messages) as `slushsim run` does:
/// a `[measurement]` file relative to `base`, or the measurement `drive`;
/// `duration` as `--duration`.
pub fn execute(
    sc: Scenario,
    name: &str,
    base: &Path,
    drive: Option<Drive>,
    duration: Option<f64>,
) -> Result<RunOutput, Failure> {
    let plan = plan(sc, name, base, drive, duration)?;
    if plan.run_sc.contact.mode == slushsim::model::ContactMode::Rolling {
        // the continuous run below would ignore the mode and return the
        // wrong contact's results
        return Err(Failure::Scenario(format!(
            "{}: contact.mode = \"rolling\": run() runs the continuous contact (the paper's); \
             slushsim.rolling() runs the rolling contact (its passages and mu_bar(S_x)), \
             or set contact.mode = \"continuous\"",
            plan.name
        )));
    }
    continuous(plan)
}

/// The plan of `slushsim run` for `sc` (see [`execute`]).
pub fn plan(
    mut sc: Scenario,
    name: &str,
    base: &Path,
    drive: Option<Drive>,
    duration: Option<f64>,
) -> Result<RunSetup, Failure> {
    match drive {
        None => RunSetup::new(sc, name.to_string(), base, false, duration),
        Some(d) => {
            sc.measurement = Some(source_of(
                &d.measurement,
                &d.import,
                d.cutoff_hz,
                d.compare_from,
            ));
            RunSetup::driven(sc, name.to_string(), d.measurement, duration)
        }
    }
    .map_err(plan_failure)
}

/// The continuous run of `plan`, recorded whole.
fn continuous(plan: RunSetup) -> Result<RunOutput, Failure> {
    let mut table = TableRecorder::new(TableShape::of(&plan.model), plan.extra());
    let mut comparison = plan.comparison();
    let mut lateral = plan.lateral();
    let res = {
        let mut list: Vec<&mut dyn Observer> = vec![&mut table];
        if let Some(c) = comparison.as_mut() {
            list.push(c);
        }
        if let Some(l) = lateral.as_mut() {
            list.push(l);
        }
        run(
            &plan.model,
            &plan.run_sc.run,
            &plan.run_sc.solver,
            &mut Observers(list),
        )
    }
    .map_err(|e| {
        Failure::Run(format!(
            "run of {} failed; no results were written: {}",
            plan.name,
            chain(&e)
        ))
    })?;
    let summary = plan.summary(&res, comparison.as_ref(), lateral.as_ref());
    Ok(RunOutput {
        table: table.finish(),
        res,
        summary,
        duration: plan.run_sc.run.duration,
    })
}

fn io(e: impl Error) -> Failure {
    Failure::Io(chain(&e))
}

/// Draws the figures of `out`, as `slushsim run` draws them.
pub fn figures_of(
    out: &RunOutput,
    o: &PlotOptions,
) -> Result<Vec<slushsim::figures::Figure>, Failure> {
    o.validate(out.res.heat_per_layer.len(), out.duration)
        // named as the keyword arguments of figures()/save()
        .map_err(|e| {
            Failure::Scenario(e.with_name(match e.option() {
                "velocity_layers" => "layers",
                other => other,
            }))
        })?;
    let r = Results {
        columns: out.table.figure_data(),
        summary: out.summary.clone(),
    };
    render_all(&r, o).map_err(|e| Failure::Io(chain(&e)))
}

/// Writes the result set `slushsim run --out dir` writes: timeseries.csv,
/// summary.json and, with `figures`, `figures/*.png|svg`, into a temporary
/// directory moved into place when complete.
pub fn save(out: &RunOutput, dir: &Path, figures: Option<&PlotOptions>) -> Result<(), Failure> {
    let figs = figures.map(|o| figures_of(out, o)).transpose()?;
    let set = ResultDir::prepare(dir).map_err(io)?;
    let p = set.path();
    std::fs::write(p.join("timeseries.csv"), out.table.to_csv())
        .map_err(|e| Failure::Io(format!("cannot write timeseries.csv: {e}")))?;
    std::fs::write(p.join("summary.json"), out.summary.to_json())
        .map_err(|e| Failure::Io(format!("cannot write summary.json: {e}")))?;
    if let Some(f) = &figs {
        write_figures(p, f).map_err(io)?;
    }
    set.commit().map_err(io)
}

/// Draws the figures of `out` into `dir/figures` (as `slushsim plot`); returns how many.
pub fn draw(out: &RunOutput, dir: &Path, o: &PlotOptions) -> Result<usize, Failure> {
    let figs = figures_of(out, o)?;
    write_figures(dir, &figs).map_err(io)
}
