//! The errors of reading a measurement file ([`super::csv::parse`]), apart
//! from the parser so that the dialect and plausibility checks that raise
//! them do not import the parser.

use thiserror::Error;

use crate::model::Num;

/// Why a file could not be read; every variant names the file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ImportError {
    #[error("{file}: the file has no data rows (it is empty, or holds only a header or comments)")]
    Empty { file: String },
    #[error(
        "{file}: missing column `{column}` for channel {channel} (columns present: {present}); map a column to the channel with [measurement] columns = {{ CHANNEL = \"NAME\" }}{hint}"
    )]
    MissingColumn {
        file: String,
        column: String,
        channel: String,
        present: String,
        /// Why the header may have been misread (a wrong delimiter), or empty.
        hint: String,
    },
    #[error(
        "{file}, line {line}: column `{column}` appears twice in the header (columns {first} and {second}); every column name must be unique"
    )]
    DuplicateColumn {
        file: String,
        line: u64,
        column: String,
        /// 1-based positions of the two columns.
        first: usize,
        second: usize,
    },
    #[error("{file}, line {line}, column `{column}`: `{value}` is not a number{hint}")]
    NotANumber {
        file: String,
        line: u64,
        column: String,
        value: String,
        /// A decimal comma or point where the other was expected, or empty.
        hint: String,
    },
    #[error(
        "delimiter {delimiter:?} is not allowed; allowed: `,`, `;` or a tab (delimiter = \"\\t\")"
    )]
    BadDelimiter { delimiter: char },
    #[error(
        "{file}: a decimal comma needs a delimiter other than `,` (give delimiter = \";\" or a tab)"
    )]
    DecimalCommaWithCommaDelimiter { file: String },
    #[error(
        "{file}, line {line}, column `{column}`: {} is not finite (NaN or infinite values are not allowed)", Num(*.value)
    )]
    NotFinite {
        file: String,
        line: u64,
        column: String,
        value: f64,
    },
    #[error("{file}, line {line}: time {} s does not increase (previous sample {} s){dup}", Num(*.t), Num(*.prev))]
    TimeNotIncreasing {
        file: String,
        line: u64,
        t: f64,
        prev: f64,
        dup: &'static str,
    },
    #[error("{file}, line {line}, column `{column}`: {what} must be > 0, got {}", Num(*.value))]
    NotPositive {
        file: String,
        line: u64,
        column: String,
        what: &'static str,
        value: f64,
    },
    #[error("{file}, line {line}: {message}")]
    Csv {
        file: String,
        line: u64,
        message: String,
    },
    #[error(
        "unknown channel `{0}` (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn, alpha, F_y)"
    )]
    UnknownChannel(String),
    #[error("unit `{unit}` is not allowed for channel {channel}; allowed: {allowed}")]
    BadUnit {
        channel: String,
        unit: String,
        allowed: &'static str,
    },
    #[error("invalid {what} {}: must be a finite number > 0 (m)", Num(*.value))]
    BadRadius { what: &'static str, value: f64 },
}
