//! A run as `slushsim run` makes it, for the Python package (the command
//! line's `crates/slushsim-cli/src/cli/run.rs` holds the same steps; it is to call this module): the scenario resolved and built, or, with a
//! measurement, the measurement read and analysed and its channels made the
//! drive signals ([`RunSetup`]); the observers a run needs besides the front
//! end's own (the measured μ_x column, the comparison); and the summary
//! ([`RunSetup::summary`]). Where the results go (a streamed file, memory) and
//! how progress shows stay with the front end. Also the measurement sources
//! as the fronts name them ([`file_source`], [`source_of`],
//! [`resolved_source`]) and the inputs of a calibration as `slushsim
//! calibrate` assembles them ([`CalibrationInput`]).

use std::path::Path;

use thiserror::Error;

use crate::calibrate::CalibrationOptions;
use crate::measure::csv::{ImportError, ImportOptions, parse};
use crate::measure::{AnalysisError, AnalysisOptions, Measurement};
use crate::model::{DriveParams, Model};
use crate::output::stream::ExtraColumn;
use crate::output::{ComparisonTracker, LateralTracker, MeasuredMu, Summary};
use crate::run::{RunOptions, RunResult};
use crate::scenario::{DEFAULT_COMPARE_FROM, MeasurementSource, Scenario, ScenarioError};

/// Why a run cannot be planned; each message names the file, key or value.
#[derive(Debug, Error)]
pub enum SetupError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The measurement file cannot be read.
    #[error("cannot read measurement file {file}: {error}")]
    Read {
        /// The file's path.
        file: String,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// The measurement file is not a valid drum-test CSV file.
    #[error(transparent)]
    Import(#[from] ImportError),
    /// The measurement's analysis (filtering, slip, force coefficient) failed.
    #[error("measurement {file}: {error}")]
    Analysis {
        /// The measurement's source.
        file: String,
        /// What failed.
        error: AnalysisError,
    },
    /// The duration asked for is longer than the measurement that drives the run.
    #[error(
        "run.duration = {duration} s is longer than the measurement {file} ({measured} s); a driven run lasts at most as long as its measurement"
    )]
    TooLong {
        /// The duration asked for \[s\], formatted.
        duration: String,
        /// The measurement's source.
        file: String,
        /// The measurement's duration \[s\], formatted.
        measured: String,
    },
    /// The comparison start `[measurement] compare_from` is not a finite time ≥ 0; carries it \[s\].
    #[error("compare-from time {0}: must be a finite time >= 0 (s)")]
    CompareFrom(f64),
    /// A calibration has no measurement: none given and no `[measurement] file` in the scenario.
    #[error(
        "no measurement to fit: give a measurement file, or [measurement] file = ... in the scenario"
    )]
    NoMeasurement,
    /// The `[calibration]` section or a fit-parameter text is invalid.
    #[error(transparent)]
    Calibration(#[from] crate::calibrate::CalibrateError),
    /// The measured channels cannot be made drive signals.
    #[error("measurement {file}: {error}")]
    Condition {
        /// The measurement's source.
        file: String,
        /// What failed.
        error: crate::measure::condition::ConditionError,
    },
}

/// Reads a drum-test CSV file (named by its path in messages).
pub fn read_measurement(path: &Path, o: &ImportOptions) -> Result<Measurement, SetupError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| SetupError::Read {
        file: name.clone(),
        error,
    })?;
    Ok(parse(&text, &name, o)?)
}

/// A measurement source with a bare file name and every other setting at
/// its default (a measurement named on the command line).
pub fn file_source(file: &str) -> MeasurementSource {
    MeasurementSource {
        file: file.to_string(),
        columns: Default::default(),
        units: Default::default(),
        dynamic_radius: None,
        cutoff_hz: None,
        compare_from: None,
        delimiter: None,
        decimal_comma: None,
        conditioning: None,
    }
}

/// How a measurement given as an object (read with `import`) is recorded
/// in a scenario's `[measurement]`, as a file's section records it.
pub fn source_of(
    m: &Measurement,
    import: &ImportOptions,
    cutoff_hz: Option<f64>,
    compare_from: Option<f64>,
) -> MeasurementSource {
    MeasurementSource {
        file: m.source.clone(),
        columns: import.columns.clone(),
        units: import.units.clone(),
        dynamic_radius: Some(import.dynamic_radius),
        cutoff_hz,
        compare_from,
        delimiter: import.delimiter,
        decimal_comma: import.decimal_comma,
        conditioning: None,
    }
}

/// `ms` with its file resolved: relative to `base` (the scenario file's
/// directory) unless absolute or `file_as_given` (named on the command line).
pub fn resolved_source(
    ms: &MeasurementSource,
    base: &Path,
    file_as_given: bool,
) -> MeasurementSource {
    let p = Path::new(&ms.file);
    MeasurementSource {
        file: if p.is_absolute() || file_as_given {
            ms.file.clone()
        } else {
            base.join(p).display().to_string()
        },
        ..ms.clone()
    }
}

/// What a calibration fits, as `slushsim calibrate` assembles it: the
/// scenario (its `[measurement]` the one fitted, file resolved), the
/// measurement and the options.
pub struct CalibrationInput {
    /// The scenario, its `[measurement]` the one fitted (file resolved).
    pub scenario: Scenario,
    /// The measurement fitted.
    pub measurement: Measurement,
    /// The calibration options (the scenario's `[calibration]`, its parameters replaced by `fit` when given).
    pub options: CalibrationOptions,
}

impl CalibrationInput {
    /// The measurement `given` (an object and how it is recorded) or, without
    /// one, the scenario's `[measurement]` read (its file resolved as
    /// [`resolved_source`] says); the options of the scenario's
    /// `[calibration]`, whose parameters `fit` (`--fit` texts) replaces when
    /// not empty.
    pub fn new(
        mut scenario: Scenario,
        base: &Path,
        file_as_given: bool,
        given: Option<(Measurement, MeasurementSource)>,
        fit: &[String],
    ) -> Result<Self, SetupError> {
        let mut options = scenario.calibration.clone().unwrap_or_default();
        if !fit.is_empty() {
            options.parameters = Vec::new();
            for text in fit {
                options
                    .parameters
                    .extend(crate::calibrate::parse_fit_list(text)?);
            }
        }
        let (ms, measurement) = match given {
            Some((m, ms)) => (ms, m),
            None => {
                let ms = scenario
                    .measurement
                    .as_ref()
                    .ok_or(SetupError::NoMeasurement)?;
                let ms = resolved_source(ms, base, file_as_given);
                let m = read_measurement(
                    Path::new(&ms.file),
                    &ms.import_options(scenario.drive.drum_radius),
                )?;
                (ms, m)
            }
        };
        scenario.measurement = Some(ms);
        Ok(CalibrationInput {
            scenario,
            measurement,
            options,
        })
    }
}

/// A measurement driving the run.
pub struct Driven {
    /// The measurement.
    pub m: Measurement,
    /// Measured μ_x(t) (filtered when a cut-off is set), time from the file's start.
    pub mu_signal: crate::model::Signal,
    /// The measured μ_x over model time, for the comparison observer (unknown inside gaps).
    pub mu: MeasuredMu,
    /// The low-pass cut-off `[measurement] cutoff_hz` \[Hz\], if given.
    pub cutoff_hz: Option<f64>,
    /// Model time from which the run is compared with the measurement \[s\] (default: [`DEFAULT_COMPARE_FROM`]).
    pub compare_from: f64,
    /// What the conditioning did to each drive channel.
    pub drive: crate::measure::condition::DriveReport,
}

/// What will run: the scenario as given (recorded in the summary) and as
/// run, the model, the measurement that drives it, and warnings.
pub struct RunSetup {
    /// The run's name in messages.
    pub name: String,
    /// Recorded in summary.json: every parameter as run.
    pub recorded: Scenario,
    /// The scenario as run (with a measurement: its drive made from the measured channels).
    pub run_sc: Scenario,
    /// The model built from `run_sc`.
    pub model: Model,
    /// The measurement that drives the run, if any.
    pub driven: Option<Driven>,
    /// Warnings for the user: tables that do not cover the run, or (driven) scenario inputs the measurement replaces and gaps in its sampling.
    pub warnings: Vec<String>,
}

/// A number for a message: plain when of ordinary size, scientific otherwise.
pub fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
}

impl RunSetup {
    /// Plans `sc` (named `name` in messages). A `[measurement]` file is read
    /// relative to `base` (the scenario file's directory) unless absolute
    /// or `file_as_given` (a measurement named on the command line).
    /// `duration` \[s\] overrides `run.duration`; with a measurement it runs
    /// only the measurement's first `duration` seconds.
    pub fn new(
        mut sc: Scenario,
        name: String,
        base: &Path,
        file_as_given: bool,
        duration: Option<f64>,
    ) -> Result<RunSetup, SetupError> {
        let Some(ms) = sc.measurement.clone() else {
            if let Some(v) = duration {
                sc.run.duration = v;
            }
            let mut recorded = sc.resolved(&name)?;
            if sc.contact.mode == crate::model::ContactMode::Rolling {
                // every passage starts from the entry state of docs/model.md §17:
                // `[initial]` stays as given (rolling refuses a set one)
                recorded.initial = sc.initial.clone();
            }
            let model = recorded.build(&name)?;
            let warnings = recorded.coverage_warnings();
            return Ok(RunSetup {
                name,
                run_sc: recorded.clone(),
                recorded,
                model,
                driven: None,
                warnings,
            });
        };
        let ms = resolved_source(&ms, base, file_as_given);
        let m = read_measurement(
            Path::new(&ms.file),
            &ms.import_options(sc.drive.drum_radius),
        )?;
        RunSetup::driven(sc, name, m, duration)
    }

    /// Plans `sc` driven by the measurement `m` (read as `sc.measurement`
    /// says; its cut-off and comparison start apply).
    pub fn driven(
        mut sc: Scenario,
        name: String,
        m: Measurement,
        duration: Option<f64>,
    ) -> Result<RunSetup, SetupError> {
        let ms = sc
            .measurement
            .get_or_insert_with(|| file_source(&m.source))
            .clone();
        let file = m.source.clone();
        let an = m
            .analyze(&AnalysisOptions {
                cutoff_hz: ms.cutoff_hz,
                contact_area: sc.sub_block.contact_area,
                print_area: sc.sub_block.print_area,
            })
            .map_err(|error| SetupError::Analysis {
                file: file.clone(),
                error,
            })?;
        let warnings = unused_input_warnings(&sc, &name, &file, &m);
        let (mut run_sc, drive_report) =
            sc.with_measured_drive(&m, an.filtered.as_ref())
                .map_err(|error| SetupError::Condition {
                    file: file.clone(),
                    error,
                })?;
        let measured = run_sc.run.duration;
        if let Some(d) = duration {
            if d.is_nan() || d > measured * (1.0 + 1e-12) {
                return Err(SetupError::TooLong {
                    duration: num(d),
                    file,
                    measured: num(measured),
                });
            }
            run_sc.run.duration = d;
        }
        let model = run_sc.build(&name)?;
        sc.run.duration = run_sc.run.duration;
        let compare_from = ms.compare_from.unwrap_or(DEFAULT_COMPARE_FROM);
        if !(compare_from.is_finite() && compare_from >= 0.0) {
            return Err(SetupError::CompareFrom(compare_from));
        }
        // the compared μ_x: the measured F_x over the drive's F_z, as
        // calibrate compares it by default (calibrate::Target::Force)
        let load = crate::measure::drive_load(&model, &m);
        let t0 = m.t[0];
        let mu_signal = crate::model::Signal::table(
            m.t.iter().map(|t| t - t0).collect(),
            m.force_over_load(&load),
        )
        .map_err(|e| SetupError::Analysis {
            file: file.clone(),
            error: crate::measure::AnalysisError::Signal(e),
        })?;
        let mu = MeasuredMu::new(mu_signal.clone(), &m.gaps, m.t[0]);
        Ok(RunSetup {
            name,
            recorded: sc,
            run_sc,
            model,
            driven: Some(Driven {
                m,
                mu_signal,
                mu,
                cutoff_hz: ms.cutoff_hz,
                compare_from,
                drive: drive_report,
            }),
            warnings,
        })
    }

    /// The columns after those of the model: `mu_x_measured` of a driven run.
    pub fn extra(&self) -> Vec<ExtraColumn> {
        match &self.driven {
            None => Vec::new(),
            Some(d) => {
                let mu = d.mu.clone();
                vec![ExtraColumn {
                    name: "mu_x_measured".into(),
                    value: Box::new(move |t| mu.at(t)),
                }]
            }
        }
    }

    /// The observer of the model-measurement comparison of a driven run.
    pub fn comparison(&self) -> Option<ComparisonTracker> {
        self.driven
            .as_ref()
            .map(|d| ComparisonTracker::new(d.mu.clone(), d.compare_from))
    }

    /// The observer of a planar run's peak μ_y and cornering stiffness
    /// (`None` for a 1D run).
    pub fn lateral(&self) -> Option<LateralTracker> {
        self.model.is_planar().then(LateralTracker::new)
    }

    /// summary.json of the finished run, with the plan's warnings, the
    /// comparison (the tracker of [`RunSetup::comparison`] after the run) and a
    /// planar run's lateral summary (the tracker of [`RunSetup::lateral`]).
    pub fn summary(
        &self,
        res: &RunResult,
        comparison: Option<&ComparisonTracker>,
        lateral: Option<&LateralTracker>,
    ) -> Summary {
        let mut summary = Summary::new(&self.recorded, res);
        summary.warnings.extend(self.warnings.iter().cloned());
        if let Some(l) = lateral {
            summary.lateral = l.finish();
            summary.warnings.extend(l.warnings());
        }
        if let (Some(d), Some(c)) = (&self.driven, comparison) {
            let mut cmp = c.finish(&d.m.source, d.m.synthetic, d.cutoff_hz, &d.m.gaps);
            cmp.drive = Some(d.drive.clone());
            summary.measurement = Some(cmp);
        }
        summary
    }
}

/// The warnings of a driven run about what the measurement replaces: the
/// scenario's `[drive]` signals and `run.duration`, and gaps in the
/// measurement's sampling.
fn unused_input_warnings(sc: &Scenario, name: &str, file: &str, m: &Measurement) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut given_drive = DriveParams {
        drum_radius: DriveParams::default().drum_radius,
        ..sc.drive.clone()
    };
    if m.slip_angle.is_none() {
        // a measurement without a slip angle keeps the scenario's
        // (docs/decisions.md, "Planar model")
        given_drive.slip_angle = None;
        given_drive.planar = false;
    }
    if given_drive != DriveParams::default() {
        warnings.push(format!(
            "the [drive] signals of {name} are not used: the measurement {file} drives V_dr, V_T, F_z and R_dyn"
        ));
    }
    if sc.run.duration != RunOptions::default().duration {
        warnings.push(format!(
            "run.duration = {} s of {name} is not used: a driven run lasts as long as its measurement \
             (use --duration to run only its first part)",
            num(sc.run.duration)
        ));
    }
    if !m.gaps.is_empty() {
        let g = &m.gaps[0];
        warnings.push(format!(
            "the measurement {file} has {} gap(s) in its sampling (first: {} s -> {} s before line {}); the \
             drive is interpolated across them, but the comparison leaves them out and mu_x_measured \
             is empty there",
            m.gaps.len(),
            g.from,
            g.to,
            g.line
        ));
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::synth::{SynthOptions, generate};

    #[test]
    fn a_measurement_file_is_resolved_against_the_scenario_directory_unless_given() {
        let rel = file_source("tests/m.csv");
        let base = Path::new("/data/scenarios");
        assert_eq!(
            resolved_source(&rel, base, false).file,
            Path::new("/data/scenarios/tests/m.csv")
                .display()
                .to_string()
        );
        assert_eq!(resolved_source(&rel, base, true).file, "tests/m.csv");
        let abs = file_source("/elsewhere/m.csv");
        assert_eq!(resolved_source(&abs, base, false).file, "/elsewhere/m.csv");
    }

    #[test]
    fn a_calibration_reads_the_scenarios_measurement_and_fit_replaces_its_parameters() {
        // no measurement anywhere: the error says where one goes
        let e = CalibrationInput::new(Scenario::default(), Path::new(""), false, None, &[])
            .err()
            .expect("no measurement is an error")
            .to_string();
        assert!(
            e.contains("no measurement to fit") && e.contains("[measurement]"),
            "{e}"
        );
        // the scenario's [measurement], relative to the scenario's directory
        let dir = tempfile::tempdir().unwrap();
        let s = generate(&SynthOptions::default());
        std::fs::write(dir.path().join("test.csv"), s.to_csv()).unwrap();
        let sc = Scenario {
            measurement: Some(file_source("test.csv")),
            ..Scenario::default()
        };
        let fit = ["friction.mu_v0=0.2:0.5, viscosity.mu0=50:500:log".to_string()];
        let input = CalibrationInput::new(sc.clone(), dir.path(), false, None, &fit).unwrap();
        assert_eq!(input.measurement.t.len(), s.measurement.t.len());
        let ms = input.scenario.measurement.as_ref().unwrap();
        assert_eq!(ms.file, dir.path().join("test.csv").display().to_string());
        let keys: Vec<&str> = input
            .options
            .parameters
            .iter()
            .map(|p| p.key.as_str())
            .collect();
        assert_eq!(keys, ["friction.mu_v0", "viscosity.mu0"]);
        // a file that is not there names itself
        let e = CalibrationInput::new(sc, Path::new("/nonexistent"), false, None, &[])
            .err()
            .expect("a missing file is an error")
            .to_string();
        assert!(e.contains("/nonexistent/test.csv"), "{e}");
        // a bad --fit text is the calibration's own error
        let e = CalibrationInput::new(
            Scenario::default(),
            Path::new(""),
            false,
            Some((s.measurement.clone(), file_source("x"))),
            &["friction.mu_v0=0.5".to_string()],
        )
        .err()
        .expect("a bad fit text is an error")
        .to_string();
        // named as the library names it (the command line adds its flag)
        assert!(e.contains("fit `friction.mu_v0=0.5`"), "{e}");
    }
}
