//! `timeseries.csv` written as the run produces it: an [`Observer`] that
//! formats each sample into one row and appends it to a buffered file, so
//! memory stays bounded whatever the duration. The columns are those of
//! [`super::columns::timeseries_columns`], then any [`ExtraColumn`]s (e.g.
//! the measured μ_x of a driven run).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::figures::{Columns, Decimator};
use crate::model::Model;
use crate::run::{Observer, ObserverError, Sample};

use super::columns::{Column, TableShape, columns_of};

/// A column computed from the sample time alone, outside the model (a
/// measurement); `None` leaves the cell empty (e.g. inside a gap of the
/// measurement, where it is not known).
pub struct ExtraColumn {
    /// Header name.
    pub name: String,
    /// The value at model time t \[s\]; `None` leaves the cell empty.
    pub value: Box<dyn Fn(f64) -> Option<f64>>,
}

/// Streams samples into a CSV file.
pub struct CsvStream {
    out: BufWriter<File>,
    columns: Vec<Column>,
    extra: Vec<ExtraColumn>,
    line: String,
    fmt: crate::csvfmt::Numbers,
    rows: usize,
    bytes: u64,
}

impl CsvStream {
    /// Creates `path` (truncating it) for a time series of `shape` (a layer
    /// count for the 1D model, [`TableShape::of`] a model) and writes the header.
    pub fn create(
        path: &Path,
        shape: impl Into<TableShape>,
        extra: Vec<ExtraColumn>,
    ) -> std::io::Result<Self> {
        let out = BufWriter::with_capacity(1 << 20, File::create(path)?);
        let mut s = CsvStream {
            out,
            columns: columns_of(shape),
            extra,
            line: String::new(),
            fmt: crate::csvfmt::Numbers::new(),
            rows: 0,
            bytes: 0,
        };
        let mut header: Vec<&str> = s.columns.iter().map(|c| c.name.as_str()).collect();
        header.extend(s.extra.iter().map(|c| c.name.as_str()));
        let h = format!("{}\n", header.join(","));
        s.out.write_all(h.as_bytes())?;
        s.bytes = h.len() as u64;
        Ok(s)
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Bytes written so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Flushes and syncs the file; returns the bytes written.
    pub fn finish(mut self) -> std::io::Result<u64> {
        self.out.flush()?;
        self.out.get_ref().sync_all()?;
        Ok(self.bytes)
    }
}

impl Observer for CsvStream {
    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        self.line.clear();
        for (j, c) in self.columns.iter().enumerate() {
            if j > 0 {
                self.line.push(',');
            }
            self.line
                .push_str(self.fmt.format(c.quantity.value(model, s)));
        }
        for c in &self.extra {
            self.line.push(',');
            if let Some(v) = (c.value)(s.t) {
                self.line.push_str(self.fmt.format(v));
            }
        }
        self.line.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|source| ObserverError::Write {
                file: "timeseries.csv".into(),
                source,
            })?;
        self.rows += 1;
        self.bytes += self.line.len() as u64;
        Ok(())
    }
}

/// Estimated size of a time series of `rows` rows and `columns` columns
/// \[bytes\]: 21 bytes a number (shortest round-trip form of a double, up to
/// 17 digits with sign, point and exponent; measured 18.7 on the reference
/// run, and the comma).
pub fn estimate_csv_bytes(rows: usize, columns: usize) -> u64 {
    (rows as u64)
        .saturating_mul(columns as u64)
        .saturating_mul(21)
}

/// The bounded copy of the time series kept for the figures while the run
/// streams: every column of the CSV through a [`Decimator`] that keeps the
/// extremes of F_T/F_n (`mu_T`), so its peak survives in the figures.
pub struct FigureData {
    columns: Vec<Column>,
    extra: Vec<ExtraColumn>,
    names: Vec<String>,
    dec: Option<Decimator>,
}

impl FigureData {
    /// A collector of the columns of a run of `shape`, then `extra`.
    pub fn new(shape: impl Into<TableShape>, extra: Vec<ExtraColumn>) -> Self {
        let columns = columns_of(shape);
        let mut names: Vec<String> = columns.iter().map(|c| c.name.clone()).collect();
        names.extend(extra.iter().map(|c| c.name.clone()));
        FigureData {
            columns,
            extra,
            ..FigureData::with_names(names)
        }
    }

    /// A copy fed with whole rows ([`FigureData::push_row`]) of the columns
    /// `names`, rather than by observing a run.
    pub(crate) fn with_names(names: Vec<String>) -> Self {
        // the extremes of F_T/F_n (and of F_y/F_n in a planar run) survive
        let key = names
            .iter()
            .enumerate()
            .filter(|(_, n)| *n == "mu_T" || *n == "mu_y")
            .map(|(j, _)| j)
            .collect();
        FigureData {
            dec: Some(Decimator::new(names.len(), key)),
            columns: Vec::new(),
            extra: Vec::new(),
            names,
        }
    }

    /// Adds one row (a value for every column, NaN where unknown).
    pub(crate) fn push_row(&mut self, row: Vec<f64>) {
        if let Some(d) = &mut self.dec {
            d.push(row);
        }
    }

    /// The kept rows as named columns.
    pub fn columns(&self) -> Columns {
        let rows = self.dec.as_ref().map(Decimator::rows).unwrap_or_default();
        Columns::from_rows(self.names.clone(), &rows)
    }
}

impl Observer for FigureData {
    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        let mut row: Vec<f64> = self
            .columns
            .iter()
            .map(|c| c.quantity.value(model, s))
            .collect();
        row.extend(
            self.extra
                .iter()
                .map(|c| (c.value)(s.t).unwrap_or(f64::NAN)),
        );
        self.push_row(row);
        Ok(())
    }
}
