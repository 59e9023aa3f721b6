//! Why a scenario could not be read, set or used.

use thiserror::Error;

use crate::model::ParamError;

/// Why a scenario could not be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    #[error("scenario {source_name}: {message}")]
    Parse {
        source_name: String,
        message: String,
    },
    #[error("scenario {source_name}: {error}")]
    Invalid {
        source_name: String,
        #[source]
        error: ParamError,
    },
    /// A key path or `section.key=value` assignment that cannot be used.
    #[error("scenario {source_name}: {error}")]
    Key {
        /// `assignment`, or `key PATH`.
        source_name: String,
        #[source]
        error: KeyError,
    },
}

/// Why a key path or an assignment cannot be used ([`super::keys`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KeyError {
    #[error("`{text}` is not of the form section.key=value (e.g. friction.mu_v0=0.35)")]
    NotAnAssignment { text: String },
    #[error("`{path}` has no value after `=`")]
    NoValue { path: String },
    #[error(
        "`{path}` is not a scenario key path: expected section.key (e.g. column.layers, drive.slip.to)"
    )]
    NotAPath { path: String },
    #[error("`{section}` is not a section")]
    NotASection { section: String },
    #[error("`{section}` is not set in the scenario, so `{path}` cannot be set inside it")]
    ParentNotSet { section: String, path: String },
}
