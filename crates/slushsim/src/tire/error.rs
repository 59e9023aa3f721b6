//! The errors of the tire module: bad conditions, files that are not MF 6.1
//! property files, fits that cannot be made.

use thiserror::Error;

/// A steady condition the evaluator or the fit refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConditionError {
    /// A condition value lies outside its valid range.
    #[error("{what} = {value}: must be {valid}")]
    Bad {
        /// The quantity, e.g. `F_z`.
        what: &'static str,
        /// The value given, in the quantity's SI unit.
        value: f64,
        /// What is valid, e.g. `a finite load > 0 N`.
        valid: &'static str,
    },
}

/// Why a `.tir` file could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TirError {
    /// A line of the file cannot be parsed (no `=`, an unclosed section header, …).
    #[error("{file}, line {line}: {message}")]
    Syntax {
        /// The file's name.
        file: String,
        /// 1-based line in the file.
        line: usize,
        /// What is wrong with the line.
        message: String,
    },
    /// The file is not an MF 6.1 property file: `[MODEL]` has no `FITTYP`, or its `FITTYP` is not 61 (MF 5.2, 6, 21, …).
    #[error("{file}{}: not an MF 6.1 tire property file: {reason}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    NotMf61 {
        /// The file's name.
        file: String,
        /// 1-based line of the offending entry, when there is one.
        line: Option<usize>,
        /// Why the file is not MF 6.1.
        reason: String,
    },
    /// A key that an MF 6.1 property file must have is absent.
    #[error("{file}: missing {key} in [{section}] (an MF 6.1 property file has it)")]
    Missing {
        /// The file's name.
        file: String,
        /// The section the key belongs to, e.g. `VERTICAL`.
        section: String,
        /// The missing key, e.g. `FNOMIN`.
        key: String,
    },
    /// A key's value cannot be used (not a number, or out of range).
    #[error("{file}, line {line}: {key} = {value}: {message}")]
    Value {
        /// The file's name.
        file: String,
        /// 1-based line in the file.
        line: usize,
        /// The key, e.g. `LONGVL`.
        key: String,
        /// The value as written.
        value: String,
        /// What is wrong with it.
        message: String,
    },
}

/// Why an MF 6.1 fit could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TireFitError {
    /// The fit was given an empty list of points.
    #[error("the MF 6.1 fit needs points: got none")]
    NoPoints,
    /// A point's condition is invalid.
    #[error("point {index}: {source}")]
    Point {
        /// Index of the point in the fit's list (0-based).
        index: usize,
        /// What is wrong with its condition.
        #[source]
        source: ConditionError,
    },
    /// The nominal load `FNOMIN` is not a finite value > 0; carries it \[N\].
    #[error("FNOMIN = {0}: must be a finite load > 0 N")]
    Fnomin(f64),
    /// The unloaded radius is not a finite value > 0; carries it \[m\].
    #[error("UNLOADED_RADIUS = {0}: must be a finite radius > 0 m")]
    Radius(f64),
    /// The reference speed `LONGVL` is not a finite value > 0; carries it [m/s].
    #[error("LONGVL = {0}: must be a finite speed > 0 m/s")]
    Speed(f64),
    /// Too few pure longitudinal points (α = 0, with a measured F_x) to fit that group.
    #[error(
        "the pure longitudinal group needs at least {need} points with alpha = 0 and a measured F_x, got {got}"
    )]
    TooFewLongitudinal {
        /// The number of points the group needs.
        need: usize,
        /// The number of such points given.
        got: usize,
    },
    /// A coefficient group's least-squares fit did not converge.
    #[error("{group}: the fit did not converge ({reason})")]
    NoConvergence {
        /// The coefficient group, e.g. the pure longitudinal one.
        group: &'static str,
        /// Why the solver stopped.
        reason: String,
    },
}

/// Why a trial of a group's fit cannot be evaluated: the bounded
/// Levenberg–Marquardt method ([`crate::lsq`]) rejects such a step, and
/// reports it when it happens at the start or in the Jacobian.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GroupEvalError {
    /// The formula is not finite at a point for the trial coefficients.
    #[error(
        "{group}: the formula is not finite at point {point} (F_z = {fz} N, kappa = {kappa}, alpha = {alpha} rad)"
    )]
    Residual {
        /// The coefficient group being fitted.
        group: &'static str,
        /// Index of the point in the fit's list.
        point: usize,
        /// The point's load F_z \[N\].
        fz: f64,
        /// The point's longitudinal slip κ [-].
        kappa: f64,
        /// The point's slip angle α \[rad\].
        alpha: f64,
    },
    /// A column of the finite-difference Jacobian is not finite.
    #[error("{group}: the Jacobian column of {coefficient} = {value} is not finite")]
    Jacobian {
        /// The coefficient group being fitted.
        group: &'static str,
        /// The coefficient whose column is not finite.
        coefficient: &'static str,
        /// The trial value of that coefficient.
        value: f64,
    },
}
