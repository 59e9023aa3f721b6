//! Why figure options cannot be used.

use thiserror::Error;

/// A [`super::PlotOptions`] that does not fit the run, found before anything
/// is drawn. The option is named by its field (`velocity_layers`,
/// `heat_layers`, `instants`); [`PlotOptionError::with_name`] writes the
/// same message under another name (a command-line flag).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{}", self.with_name(self.option()))]
pub enum PlotOptionError {
    /// A layer number outside `1..=layers`.
    NoSuchLayer {
        /// The option's field name.
        option: &'static str,
        /// The layer number given (1-based).
        layer: usize,
        /// The run's layer count.
        layers: usize,
    },
    /// An instant `t` \[s\] outside the run `[0, t_end]`.
    InstantOutside {
        /// The instant \[s\].
        t: f64,
        /// End of the run \[s\].
        t_end: f64,
    },
}

impl PlotOptionError {
    /// The option's field name.
    pub fn option(&self) -> &'static str {
        match self {
            PlotOptionError::NoSuchLayer { option, .. } => option,
            PlotOptionError::InstantOutside { .. } => "instants",
        }
    }

    /// The message with the option called `name`.
    pub fn with_name(&self, name: &str) -> String {
        match self {
            PlotOptionError::NoSuchLayer { layer, layers, .. } => {
                format!("{name}: layer {layer} does not exist; layers are 1 to {layers}")
            }
            PlotOptionError::InstantOutside { t, t_end } => {
                format!("{name}: {t} s is outside the run (0 to {t_end} s)")
            }
        }
    }
}
