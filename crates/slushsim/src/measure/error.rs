//! The errors of reading a measurement file ([`super::csv::parse`]), apart
//! from the parser so that the dialect and plausibility checks that raise
//! them do not import the parser.

use thiserror::Error;

use super::remedy::{self, Hint, Remedy};
use crate::model::Num;

/// Why a file could not be read; every variant names the file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ImportError {
    /// The file holds no data rows: it is empty, or has only a header or comments.
    #[error("{file}: the file has no data rows (it is empty, or holds only a header or comments)")]
    Empty {
        /// The file's name as given to the reader.
        file: String,
    },
    /// A channel's column (its default name or the one mapped in `[measurement] columns`) is not in the header.
    #[error(
        "{file}: missing column `{column}` for channel {channel} (columns present: {present}){hint}"
    )]
    MissingColumn {
        /// The file's name.
        file: String,
        /// The column name that was looked for.
        column: String,
        /// The channel that needs the column, e.g. `F_x`.
        channel: String,
        /// The header's column names, comma-separated.
        present: String,
        /// How to map a column to the channel, and why the header may have
        /// been misread (a wrong delimiter).
        hint: Hint,
    },
    /// A column name appears twice in the header, so a channel could be read from either.
    #[error(
        "{file}, line {line}: column `{column}` appears twice in the header (columns {first} and {second}); every column name must be unique"
    )]
    DuplicateColumn {
        /// The file's name.
        file: String,
        /// 1-based line of the header in the file.
        line: u64,
        /// The repeated column name.
        column: String,
        /// 1-based positions of the two columns.
        first: usize,
        /// 1-based position of the second occurrence.
        second: usize,
    },
    /// A field of a data row does not parse as a number.
    #[error("{file}, line {line}, column `{column}`: `{value}` is not a number{hint}")]
    NotANumber {
        /// The file's name.
        file: String,
        /// 1-based line in the file.
        line: u64,
        /// The column's name in the header.
        column: String,
        /// The field as written in the file.
        value: String,
        /// A decimal comma or point where the other was expected, or empty.
        hint: Hint,
    },
    /// The `delimiter` option is not `,`, `;` or a tab.
    #[error(
        "delimiter {delimiter:?} is not allowed; allowed: `,`, `;` or a tab (delimiter = \"\\t\")"
    )]
    BadDelimiter {
        /// The delimiter that was given.
        delimiter: char,
    },
    /// A decimal comma was asked for together with the `,` delimiter, which cannot both hold.
    #[error(
        "{file}: a decimal comma needs a delimiter other than `,`{}",
        other_delimiter()
    )]
    DecimalCommaWithCommaDelimiter {
        /// The file's name.
        file: String,
    },
    /// A field parses as NaN or an infinity.
    #[error(
        "{file}, line {line}, column `{column}`: {} is not finite (NaN or infinite values are not allowed)", Num(*.value)
    )]
    NotFinite {
        /// The file's name.
        file: String,
        /// 1-based line in the file.
        line: u64,
        /// The column's name in the header.
        column: String,
        /// The value read, in the column's unit.
        value: f64,
    },
    /// The time column does not strictly increase from one row to the next.
    #[error("{file}, line {line}: time {} s does not increase (previous sample {} s){dup}", Num(*.t), Num(*.prev))]
    TimeNotIncreasing {
        /// The file's name.
        file: String,
        /// 1-based line of the offending row.
        line: u64,
        /// Time of this row \[s\].
        t: f64,
        /// Time of the previous row \[s\].
        prev: f64,
        /// `" (duplicate time stamp)"` when the two times are equal, else empty.
        dup: &'static str,
    },
    /// A channel that must be positive (the wheel load, the dynamic radius) has a value ≤ 0.
    #[error("{file}, line {line}, column `{column}`: {what} must be > 0, got {}", Num(*.value))]
    NotPositive {
        /// The file's name.
        file: String,
        /// 1-based line in the file.
        line: u64,
        /// The column's name in the header.
        column: String,
        /// The quantity, e.g. `wheel load`.
        what: &'static str,
        /// The value read, in SI units after conversion.
        value: f64,
    },
    /// The CSV reader failed (unbalanced quotes, a row of the wrong length, bad UTF-8), or a slip angle lies outside −90 .. 90 deg.
    #[error("{file}, line {line}: {message}")]
    Csv {
        /// The file's name.
        file: String,
        /// 1-based line in the file (0 when the reader gives no position).
        line: u64,
        /// The reader's own message.
        message: String,
    },
    /// A key of `[measurement] columns` or `units` is not a channel name; carries the key.
    #[error(
        "unknown channel `{0}` (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn, alpha, F_y)"
    )]
    UnknownChannel(String),
    /// A unit given in `[measurement] units` is not one the channel accepts.
    #[error("unit `{unit}` is not allowed for channel {channel}; allowed: {allowed}")]
    BadUnit {
        /// The channel, e.g. `t`.
        channel: String,
        /// The unit that was given.
        unit: String,
        /// The units the channel accepts, comma-separated.
        allowed: &'static str,
    },
    /// The `dynamic_radius` or `drum_radius` option is not a finite number > 0.
    #[error("invalid {what} {}: must be a finite number > 0 (m)", Num(*.value))]
    BadRadius {
        /// `"dynamic radius"` or `"drum radius"`.
        what: &'static str,
        /// The value given \[m\].
        value: f64,
    },
}

/// The hint of [`ImportError::DecimalCommaWithCommaDelimiter`].
fn other_delimiter() -> Hint {
    Hint::text(" (give ")
        .setting(Remedy::Delimiter(';'))
        .then(" or ")
        .setting(Remedy::Delimiter('\t'))
        .then(")")
}

/// The hint of [`ImportError::MissingColumn`]: the mapping of a column,
/// then `header` (a delimiter the header holds, or empty).
pub(super) fn missing_column_hint(header: Hint) -> Hint {
    Hint::text("; map a column to the channel with ")
        .setting(Remedy::Column)
        .and(header)
}

impl ImportError {
    /// The settings the message names as a hint (empty where it names none).
    pub fn hint(&self) -> Hint {
        match self {
            ImportError::MissingColumn { hint, .. } | ImportError::NotANumber { hint, .. } => {
                hint.clone()
            }
            ImportError::DecimalCommaWithCommaDelimiter { .. } => other_delimiter(),
            _ => Hint::default(),
        }
    }

    /// The message with its hint's settings spelt by `spell` (a front end's
    /// flag or keyword; the [`fmt::Display`](std::fmt::Display) message
    /// spells them as the scenario does).
    pub fn message_with(&self, spell: &dyn Fn(&Remedy) -> String) -> String {
        remedy::respelt(self.to_string(), &self.hint(), spell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every hinted message ends with its hint, so that a front end can
    /// spell it: the command line's flags replace the scenario's keys and
    /// nothing else of the message changes.
    #[test]
    fn a_hinted_error_is_spelt_in_a_front_ends_words() {
        let flag = |r: &Remedy| match r {
            Remedy::Delimiter(c) => format!("--delimiter {c:?}"),
            Remedy::Column => "--column CHANNEL=NAME".into(),
            r => format!("{r:?}"),
        };
        let e = ImportError::DecimalCommaWithCommaDelimiter {
            file: "f.csv".into(),
        };
        assert_eq!(
            e.to_string(),
            "f.csv: a decimal comma needs a delimiter other than `,` (give delimiter = \";\" in [measurement] or delimiter = \"\\t\" in [measurement])"
        );
        assert_eq!(
            e.message_with(&flag),
            "f.csv: a decimal comma needs a delimiter other than `,` (give --delimiter ';' or --delimiter '\\t')"
        );
        let e = ImportError::MissingColumn {
            file: "f.csv".into(),
            column: "F_x".into(),
            channel: "F_x".into(),
            present: "t;F_x".into(),
            hint: missing_column_hint(
                Hint::text("; split at `,`: give ").setting(Remedy::Delimiter(';')),
            ),
        };
        assert_eq!(
            e.hint().remedies(),
            [Remedy::Column, Remedy::Delimiter(';')]
        );
        assert_eq!(
            e.message_with(&flag),
            "f.csv: missing column `F_x` for channel F_x (columns present: t;F_x); map a column to the channel with --column CHANNEL=NAME; split at `,`: give --delimiter ';'"
        );
        assert!(
            e.to_string()
                .contains("columns = { CHANNEL = \"NAME\" } in [measurement]; split")
        );
        // an error without a hint is the same in every front end
        let e = ImportError::Empty {
            file: "f.csv".into(),
        };
        assert!(e.hint().is_empty());
        assert_eq!(e.message_with(&flag), e.to_string());
    }
}
