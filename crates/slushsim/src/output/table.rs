//! The time series kept whole in memory, column by column: the
//! [`Observer`] behind the Python package's arrays. The columns are those
//! of [`super::columns::timeseries_columns`] and the [`ExtraColumn`]s, as in
//! [`super::stream::CsvStream`], and [`Table::to_csv`] writes the bytes the
//! stream writes (an extra column's unknown value, NaN here, is an empty
//! cell there); [`Table::figure_data`] is the figures' decimated copy
//! [`super::stream::FigureData`] keeps while a run streams.

use crate::figures::Columns;
use crate::model::Model;
use crate::run::{Observer, ObserverError, Sample};

use super::columns::{Column, TableShape, columns_of};
use super::stream::{ExtraColumn, FigureData};

/// The columns of a time series by name, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Header names.
    pub names: Vec<String>,
    /// One vector per column, all of the same length.
    pub columns: Vec<Vec<f64>>,
    /// How many of the columns come from the model (the rest are extra columns).
    pub model_columns: usize,
}

impl Table {
    /// Rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column by name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[j])
    }

    /// `timeseries.csv` as text, byte for byte what [`super::stream::CsvStream`] writes.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.len() * self.columns.len() * 20);
        s.push_str(&self.names.join(","));
        s.push('\n');
        let mut fmt = crate::csvfmt::Numbers::new();
        for k in 0..self.len() {
            for (j, c) in self.columns.iter().enumerate() {
                if j > 0 {
                    s.push(',');
                }
                let v = c[k];
                if j < self.model_columns || !v.is_nan() {
                    s.push_str(fmt.format(v));
                }
            }
            s.push('\n');
        }
        s
    }

    /// The figures' copy of the series: every row through the decimator of
    /// [`FigureData`], as a streamed run keeps it.
    pub fn figure_data(&self) -> Columns {
        let mut f = FigureData::with_names(self.names.clone());
        for k in 0..self.len() {
            f.push_row(self.columns.iter().map(|c| c[k]).collect());
        }
        f.columns()
    }
}

/// Records every sample of a run into a [`Table`].
pub struct TableRecorder {
    quantities: Vec<Column>,
    extra: Vec<ExtraColumn>,
    table: Table,
}

impl TableRecorder {
    /// For a time series of `shape` (a layer count for the 1D model,
    /// [`TableShape::of`] a model), with `extra` columns after the model's.
    pub fn new(shape: impl Into<TableShape>, extra: Vec<ExtraColumn>) -> Self {
        let quantities = columns_of(shape);
        let mut names: Vec<String> = quantities.iter().map(|c| c.name.clone()).collect();
        names.extend(extra.iter().map(|c| c.name.clone()));
        TableRecorder {
            table: Table {
                columns: vec![Vec::new(); names.len()],
                model_columns: quantities.len(),
                names,
            },
            quantities,
            extra,
        }
    }

    /// The recorded table.
    pub fn finish(self) -> Table {
        self.table
    }
}

impl Observer for TableRecorder {
    fn on_start(&mut self, _model: &Model, samples: usize) {
        for c in &mut self.table.columns {
            c.reserve(samples);
        }
    }

    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        let m = self.quantities.len();
        for (j, c) in self.quantities.iter().enumerate() {
            self.table.columns[j].push(c.quantity.value(model, s));
        }
        for (j, c) in self.extra.iter().enumerate() {
            self.table.columns[m + j].push((c.value)(s.t).unwrap_or(f64::NAN));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelParams;
    use crate::run::{Observers, RunOptions, run};
    use crate::solver::SolverOptions;

    /// A table without rows is empty, whether or not it has columns; one
    /// row is not.
    #[test]
    fn a_table_is_empty_exactly_when_it_has_no_rows() {
        assert!(Table::default().is_empty());
        assert_eq!(Table::default().len(), 0);
        let mut t = Table {
            names: vec!["t".into(), "mu_T".into()],
            columns: vec![Vec::new(), Vec::new()],
            model_columns: 2,
        };
        assert!(t.is_empty(), "{t:?}");
        assert_eq!(t.to_csv(), "t,mu_T\n");
        t.columns[0].push(0.0);
        t.columns[1].push(0.25);
        assert!(!t.is_empty() && t.len() == 1, "{t:?}");
        assert_eq!(t.to_csv(), "t,mu_T\n0.0,0.25\n");
    }

    #[test]
    fn the_table_writes_the_bytes_the_stream_writes() {
        let opts = RunOptions {
            duration: 0.02,
            output_interval: 1e-3,
        };
        let model = Model::new(ModelParams::default(), opts.duration).unwrap();
        let extra = || {
            vec![ExtraColumn {
                name: "x".into(),
                value: Box::new(|t: f64| (t > 0.01).then_some(2.0 * t)),
            }]
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("timeseries.csv");
        let mut stream = super::super::stream::CsvStream::create(&path, 9, extra()).unwrap();
        let mut figures = FigureData::new(9, extra());
        let mut rec = TableRecorder::new(9, extra());
        {
            let list: Vec<&mut dyn Observer> = vec![&mut stream, &mut figures, &mut rec];
            run(
                &model,
                &opts,
                &SolverOptions::default(),
                &mut Observers(list),
            )
            .unwrap();
        }
        stream.finish().unwrap();
        let table = rec.finish();
        assert_eq!(table.len(), 21);
        assert_eq!(table.to_csv(), std::fs::read_to_string(&path).unwrap());
        let a = table.figure_data();
        let b = figures.columns();
        for name in &table.names {
            let (x, y) = (a.get(name).unwrap(), b.get(name).unwrap());
            assert_eq!(x.len(), y.len());
            assert!(
                x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()),
                "{name}"
            );
        }
    }
}
