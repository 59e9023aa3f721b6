//! The Python exceptions, and the library errors turned into them with the
//! library's own message (the text the command line prints after
//! `slushsim: error: `).

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use slushsim::measure::csv::ImportError;
use slushsim::measure::remedy::{Remedy, escaped, quoted_alternatives};

create_exception!(
    slushsim,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be used: a malformed TOML text, an unknown key, a wrong type or a value out of range. The message names the key (and the file and line for a file), the value and what is allowed; it is the text the command line prints."
);
create_exception!(
    slushsim,
    MeasurementError,
    PyValueError,
    "A drum-test measurement that cannot be used: a missing column, a non-number, NaN, time that does not increase, a bad unit or mapping, a filter or fit that cannot be made. The message names the file (or array), line (or sample) and column."
);
create_exception!(
    slushsim,
    RunError,
    PyRuntimeError,
    "A run that failed: an unstable RK4 step, the step limit reached, a step size underflow. The message names the time and the limit."
);

/// `e` (any library error) as a [`ScenarioError`] with its full message.
pub fn scenario_err(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// `e` as a [`MeasurementError`].
pub fn measurement_err(e: impl std::fmt::Display) -> PyErr {
    MeasurementError::new_err(e.to_string())
}

/// A setting of the measurement import as the keyword argument of
/// `Measurement.from_csv` that sets it (python/slushsim/_measure.py).
pub fn keyword(r: &Remedy) -> String {
    match *r {
        Remedy::Delimiter(c) => format!("delimiter=\"{}\"", escaped(c)),
        Remedy::DecimalComma(b) => format!("decimal_comma={}", if b { "True" } else { "False" }),
        Remedy::Column => "columns={\"CHANNEL\": \"NAME\"}".into(),
        Remedy::Unit { channel, unit } => format!("units={{\"{channel}\": \"{unit}\"}}"),
        Remedy::UnitOf { channel, allowed } => {
            format!("units={{\"{channel}\": {}}}", quoted_alternatives(allowed))
        }
        Remedy::Units => "units=".into(),
        Remedy::DynamicRadius => "dynamic_radius=".into(),
        Remedy::DrumRadius => "drum_radius=".into(),
    }
}

/// An error of `Measurement.from_csv` as a [`MeasurementError`], its hint
/// in the keyword arguments that fix it.
pub fn import_err(e: ImportError) -> PyErr {
    MeasurementError::new_err(e.message_with(&keyword))
}
