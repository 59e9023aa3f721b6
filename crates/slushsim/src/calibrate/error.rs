//! Why a calibration could not be made.

use thiserror::Error;

use crate::measure::AnalysisError;
use crate::measure::condition::ConditionError;

/// Why a calibration could not be made. The messages name the option or
/// parameter and what would be valid; they do not name command-line flags
/// (the command line adds those where it maps an error).
#[derive(Debug, Error)]
pub enum CalibrateError {
    #[error("fit `{text}`: {why}")]
    FitSyntax { text: String, why: String },
    #[error(
        "no parameters to fit: give [[calibration.parameters]] in the scenario, or a fit list KEY=LOWER:UPPER"
    )]
    NoParameters,
    #[error("calibration parameter {key}: {why}")]
    Parameter { key: String, why: String },
    #[error("calibration option {key} = {value}: {why}")]
    Option {
        key: &'static str,
        value: String,
        why: String,
    },
    #[error(
        "measurement too short: {samples} samples to compare{window}, a fit of {parameters} parameters needs at least {need}"
    )]
    TooShort {
        samples: usize,
        need: usize,
        parameters: usize,
        window: String,
    },
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error("no start could be calibrated: {0}")]
    AllStartsFailed(String),
    #[error("{0}")]
    Compared(String),
    #[error("the fitted scenario cannot be written: {0}")]
    Fitted(String),
    #[error(transparent)]
    Condition(#[from] ConditionError),
    #[error(
        "the fit failed: its residual standard deviation {residual:.4e} is {ratio:.0} times the noise {noise:.4e} of the measured mu_x (estimated from the data); the model does not describe this measurement at all{hint}"
    )]
    FitFailed {
        residual: f64,
        noise: f64,
        ratio: f64,
        hint: String,
    },
}
