//! The errors of the tire module: bad conditions, files that are not MF 6.1
//! property files, fits that cannot be made.

use thiserror::Error;

/// A steady condition the evaluator or the fit refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConditionError {
    #[error("{what} = {value}: must be {valid}")]
    Bad {
        /// The quantity, e.g. `F_z`.
        what: &'static str,
        value: f64,
        /// What is valid, e.g. `a finite load > 0 N`.
        valid: &'static str,
    },
}

/// Why a `.tir` file could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TirError {
    #[error("{file}, line {line}: {message}")]
    Syntax {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}{}: not an MF 6.1 tire property file: {reason}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    NotMf61 {
        file: String,
        line: Option<usize>,
        reason: String,
    },
    #[error("{file}: missing {key} in [{section}] (an MF 6.1 property file has it)")]
    Missing {
        file: String,
        section: String,
        key: String,
    },
    #[error("{file}, line {line}: {key} = {value}: {message}")]
    Value {
        file: String,
        line: usize,
        key: String,
        value: String,
        message: String,
    },
}

/// Why an MF 6.1 fit could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TireFitError {
    #[error("the MF 6.1 fit needs points: got none")]
    NoPoints,
    #[error("point {index}: {source}")]
    Point {
        index: usize,
        #[source]
        source: ConditionError,
    },
    #[error("FNOMIN = {0}: must be a finite load > 0 N")]
    Fnomin(f64),
    #[error("UNLOADED_RADIUS = {0}: must be a finite radius > 0 m")]
    Radius(f64),
    #[error("LONGVL = {0}: must be a finite speed > 0 m/s")]
    Speed(f64),
    #[error(
        "the pure longitudinal group needs at least {need} points with alpha = 0 and a measured F_x, got {got}"
    )]
    TooFewLongitudinal { need: usize, got: usize },
    #[error("{group}: the fit did not converge ({reason})")]
    NoConvergence { group: &'static str, reason: String },
}

/// Why a trial of a group's fit cannot be evaluated: the bounded
/// Levenberg–Marquardt method ([`crate::lsq`]) rejects such a step, and
/// reports it when it happens at the start or in the Jacobian.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GroupEvalError {
    #[error(
        "{group}: the formula is not finite at point {point} (F_z = {fz} N, kappa = {kappa}, alpha = {alpha} rad)"
    )]
    Residual {
        group: &'static str,
        /// Index of the point in the fit's list.
        point: usize,
        fz: f64,
        kappa: f64,
        alpha: f64,
    },
    #[error("{group}: the Jacobian column of {coefficient} = {value} is not finite")]
    Jacobian {
        group: &'static str,
        coefficient: &'static str,
        value: f64,
    },
}
