//! Why a scenario could not be read, set or used.

use thiserror::Error;

use crate::model::ParamError;

/// Why a scenario could not be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The TOML does not parse, or a key is unknown or of the wrong type.
    #[error("scenario {source_name}: {message}")]
    Parse {
        /// The scenario's name (its file, or the keys set).
        source_name: String,
        /// The TOML reader's message, with the key.
        message: String,
    },
    /// A parameter is out of its range.
    #[error("scenario {source_name}: {error}")]
    Invalid {
        /// The scenario's name.
        source_name: String,
        /// The parameter, its value and what is valid.
        #[source]
        error: ParamError,
    },
    /// A key path or `section.key=value` assignment that cannot be used.
    #[error("scenario {source_name}: {error}")]
    Key {
        /// `assignment`, or `key PATH`.
        source_name: String,
        /// What is wrong with it.
        #[source]
        error: KeyError,
    },
}

/// Why a key path or an assignment cannot be used ([`super::keys`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KeyError {
    /// The text is not `section.key=value`.
    #[error("`{text}` is not of the form section.key=value (e.g. friction.mu_v0=0.35)")]
    NotAnAssignment {
        /// The text as given.
        text: String,
    },
    /// The assignment has nothing after `=`.
    #[error("`{path}` has no value after `=`")]
    NoValue {
        /// The key path.
        path: String,
    },
    /// The key path is not `section.key`: fewer than two parts, an empty part, or a character other than ASCII letters, digits and `_`.
    #[error(
        "`{path}` is not a scenario key path: expected section.key (e.g. column.layers, drive.slip.to)"
    )]
    NotAPath {
        /// The path as given.
        path: String,
    },
    /// A part of the path holds a value, not a section, so nothing can be set inside it.
    #[error("`{section}` is not a section")]
    NotASection {
        /// The path up to that part.
        section: String,
    },
    /// An optional section is not set, so a key two levels inside it cannot be set.
    #[error("`{section}` is not set in the scenario, so `{path}` cannot be set inside it")]
    ParentNotSet {
        /// The unset section.
        section: String,
        /// The full key path.
        path: String,
    },
}
