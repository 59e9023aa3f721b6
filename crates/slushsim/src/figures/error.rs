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

/// A column that is not in its file.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{file} has no column `{column}`; it has {}", available.join(", "))]
pub struct MissingColumn {
    /// The file, as the messages name it.
    pub file: String,
    /// The column asked for.
    pub column: String,
    /// The columns the file has.
    pub available: Vec<String>,
}

/// Why a figure cannot be drawn: data that lacks what it needs (naming the
/// file and the column), or a failure of the drawing backend (its text
/// kept) or of the PNG encoder (its error kept as the source).
#[derive(Debug, Error)]
pub enum FigureError {
    /// A file cannot be read.
    #[error("cannot read {file}: {error}")]
    Read {
        /// The file's path, as displayed.
        file: String,
        /// The I/O error opening or reading it.
        #[source]
        error: std::io::Error,
    },
    /// A file without a header line.
    #[error("{file}: empty file")]
    EmptyFile {
        /// The file, as the messages name it.
        file: String,
    },
    /// A cell that is not a number (an empty cell is NaN, not an error).
    #[error("{file}, line {line}: `{cell}` in column `{column}` is not a number")]
    NotANumber {
        /// The file, as the messages name it.
        file: String,
        /// 1-based line of the file.
        line: usize,
        /// The cell's text, as written.
        cell: String,
        /// The header's name of the cell's column (`?` past the last name).
        column: String,
    },
    /// A row with another number of values than the header has names.
    #[error("{file}, line {line}: {values} values for {columns} columns")]
    RowLength {
        /// The file, as the messages name it.
        file: String,
        /// 1-based line of the file.
        line: usize,
        /// Values (comma-separated cells) in the row.
        values: usize,
        /// Column names in the header.
        columns: usize,
    },
    /// A column the figure (or the caller) needs is not in the file.
    #[error(transparent)]
    MissingColumn(#[from] MissingColumn),
    /// A time series without the layer velocities the run figures are built on.
    #[error("{file} has no layer velocity columns v_1..v_N")]
    NoLayers {
        /// The file, as the messages name it.
        file: String,
    },
    /// A time series too short to draw.
    #[error("{file} needs at least 2 rows to draw, it has {rows}")]
    TooFewRows {
        /// The file, as the messages name it.
        file: String,
        /// Data rows it has (after any thinning on reading).
        rows: usize,
    },
    /// An overlay without columns.
    #[error("no columns to draw: name at least one column of timeseries.csv")]
    NoColumns,
    /// An overlay's series (a results directory) that cannot be drawn.
    #[error("{label}: {source}")]
    Series {
        /// The series' label (its directory).
        label: String,
        /// The column the series lacks (`t` or one asked for).
        #[source]
        source: MissingColumn,
    },
    /// A velocity-profile instant `t` \[s\] outside the run `[0, t_end]`.
    #[error("instant {t} s is outside the run (0 to {t_end} s)")]
    InstantOutside {
        /// The instant \[s\].
        t: f64,
        /// End of the run (its last time) \[s\].
        t_end: f64,
    },
    /// A rolling run without passages.
    #[error("passages.csv has no passages to draw")]
    NoPassages,
    /// A calibration with fewer than 2 compared samples.
    #[error("the calibration has fewer than 2 compared samples to draw")]
    TooFewSamples,
    /// A study figure of a metric the study does not have.
    #[error("the study has no metric `{0}`")]
    NoSuchMetric(String),
    /// A figure option that does not fit the data.
    #[error(transparent)]
    Option(#[from] PlotOptionError),
    /// The drawing backend failed (plotters' error, as text: its type is
    /// generic over the backend).
    #[error("drawing failed: {message}")]
    Draw {
        /// The backend's error text.
        message: String,
    },
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Png(#[source] png::EncodingError),
}
