//! Why a calibration could not be made.

use thiserror::Error;

use crate::measure::AnalysisError;
use crate::measure::condition::ConditionError;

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
    /// The model failed at every point of the global phase, at every start, or at the optimum; carries the failures.
    #[error("no start could be calibrated: {0}")]
    AllStartsFailed(String),
    /// The compared quantity cannot be made (the model at the start values cannot be built or run); carries why.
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
