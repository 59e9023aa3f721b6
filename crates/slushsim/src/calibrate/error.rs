//! Why a calibration could not be made.

use thiserror::Error;

use crate::measure::AnalysisError;
use crate::measure::condition::ConditionError;
use crate::rolling::RollingError;
use crate::scenario::ScenarioError;
use crate::trace::TraceError;

/// Why a calibration could not be made. The messages name the option or
/// parameter and what would be valid; they do not name command-line flags
/// (the command line adds those where it maps an error).
#[derive(Debug, Error)]
pub enum CalibrateError {
    /// A fit-parameter text is not `KEY=LOWER:UPPER[:log|linear][:START]`.
    #[error("fit `{text}`: {why}")]
    FitSyntax {
        /// The text as given.
        text: String,
        /// What is wrong with it.
        why: String,
    },
    /// No parameter to fit: neither `[[calibration.parameters]]` nor a fit list.
    #[error(
        "no parameters to fit: give [[calibration.parameters]] in the scenario, or a fit list KEY=LOWER:UPPER"
    )]
    NoParameters,
    /// A fit parameter is invalid: given twice, an unknown or not real-valued key, bounds not finite or not in order, `log` with a bound ≤ 0, a start outside the bounds.
    #[error("calibration parameter {key}: {why}")]
    Parameter {
        /// The parameter's scenario key.
        key: String,
        /// What is wrong and what is valid.
        why: String,
    },
    /// A calibration option has an invalid value.
    #[error("calibration option {key} = {value}: {why}")]
    Option {
        /// The option's key, e.g. `target`.
        key: &'static str,
        /// The value given.
        value: String,
        /// Why it is invalid.
        why: String,
    },
    /// The measurement has too few samples to compare for the number of parameters.
    #[error(
        "measurement too short: {samples} samples to compare{window}, a fit of {parameters} parameters needs at least {need}"
    )]
    TooShort {
        /// Samples to compare.
        samples: usize,
        /// Samples needed.
        need: usize,
        /// Parameters fitted.
        parameters: usize,
        /// ` in the window [a, b] s` when a window is set, else empty.
        window: String,
    },
    /// The measurement's analysis failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The model failed at every point of the global phase, or every start
    /// of the local phase failed or stalled; carries the failures (one per
    /// start).
    #[error("no start could be calibrated: {0}")]
    AllStartsFailed(String),
    /// The local phase converged, but the model cannot be evaluated at the
    /// optimum it found; the run's error is the source.
    #[error("no start could be calibrated: the model fails at the optimum: {0}")]
    AtOptimum(#[source] EvalError),
    /// The compared quantity cannot be made at the start values: the
    /// scenario cannot be built (target = "force", which needs the drive's
    /// load) or its rolling run fails (compared = "mu_bar", whose passages
    /// are taken from it); carries why.
    #[error("{0}")]
    Compared(String),
    /// The fitted scenario cannot be made or written as TOML; carries why.
    #[error("the fitted scenario cannot be written: {0}")]
    Fitted(String),
    /// The measured channels cannot be made drive signals.
    #[error(transparent)]
    Condition(#[from] ConditionError),
    /// The residual is over 100 times the noise estimated from the data: the model does not describe the measurement (often a unit).
    #[error(
        "the fit failed: its residual standard deviation {residual:.4e} is {ratio:.0} times the noise {noise:.4e} of the measured mu_x (estimated from the data); the model does not describe this measurement at all{hint}"
    )]
    FitFailed {
        /// Residual standard deviation [-].
        residual: f64,
        /// Noise of the measured μ_x, from its second differences [-].
        noise: f64,
        /// `residual / noise` [-].
        ratio: f64,
        /// The measurement's own warnings, or advice to check its units and columns.
        hint: String,
    },
}

/// Why the model cannot be evaluated at a point of a calibration (one run
/// at one set of parameter values).
#[derive(Debug, Error)]
pub enum EvalError {
    /// The fitted values cannot be set in the scenario.
    #[error(transparent)]
    Parameters(Box<CalibrateError>),
    /// The scenario with the fitted values is not a valid model.
    #[error(transparent)]
    Scenario(Box<ScenarioError>),
    /// The run of the force coefficient failed.
    #[error(transparent)]
    Trace(Box<TraceError>),
    /// The rolling run (compared = "mu_bar") failed.
    #[error(transparent)]
    Rolling(Box<RollingError>),
    /// A compared passage is not in the rolling run: the fitted parameters
    /// changed the schedule.
    #[error("passage {0} is not in the rolling run")]
    NoSuchPassage(usize),
    /// A compared passage's mean force coefficient is not finite.
    #[error("mu_bar of passage {0} is not finite")]
    MuBarNotFinite(usize),
}

// The run errors are boxed: they are large, and an error of every
// rejected trial moves through the least-squares method.
impl From<ScenarioError> for EvalError {
    fn from(e: ScenarioError) -> Self {
        EvalError::Scenario(Box::new(e))
    }
}

impl From<TraceError> for EvalError {
    fn from(e: TraceError) -> Self {
        EvalError::Trace(Box::new(e))
    }
}

impl From<RollingError> for EvalError {
    fn from(e: RollingError) -> Self {
        EvalError::Rolling(Box::new(e))
    }
}

/// Why the calibration's residuals or a column of their Jacobian cannot be
/// evaluated at a point: the bounded least-squares method rejects a trial
/// step there ([`crate::lsq::Problem::Error`]), and reports it (as its
/// source) when it happens at a start or in the Jacobian.
#[derive(Debug, Error)]
pub enum ObjectiveError {
    /// The model run at the point failed.
    #[error(transparent)]
    Run(#[from] EvalError),
    /// A Jacobian column: the model fails at both difference points.
    #[error("the model fails on both sides of {key} = {value}: {source}")]
    BothSides {
        /// The parameter's scenario key.
        key: String,
        /// Its value at the point.
        value: f64,
        /// The failure of the last difference point tried.
        #[source]
        source: EvalError,
    },
    /// A Jacobian column: neither difference step stays inside the bounds.
    #[error(
        "the model fails on both sides of {key} = {value}: the difference step leaves the bounds"
    )]
    StepOutside {
        /// The parameter's scenario key.
        key: String,
        /// Its value at the point.
        value: f64,
    },
}
