//! A results directory read back for drawing: the columns of
//! `timeseries.csv` by name, and `summary.json`; and [`Decimator`], the
//! bounded copy of a time series kept for drawing while it streams past
//! (from the run, or from a file too large to hold).

use std::collections::HashMap;
use std::io::BufRead;

use super::{FigureError, MissingColumn};
use crate::output::Summary;

/// Columns of a time series by header name.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    /// The file the columns come from (messages).
    file: String,
    names: Vec<String>,
    data: HashMap<String, Vec<f64>>,
}

impl Columns {
    /// Parses `timeseries.csv` text (comment lines starting with `#`
    /// skipped, an empty cell is NaN), keeping every row.
    pub fn parse(text: &str, file: &str) -> Result<Self, FigureError> {
        // (1-based line of the file, text): the messages name the file's
        // own line, comments and blank lines counted
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l))
            .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| FigureError::EmptyFile {
            file: file.to_string(),
        })?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (number, line) in lines {
            let mut row = vec![0.0; names.len()];
            parse_row(line, &names, &mut row).map_err(|e| e.at(file, number))?;
            rows.push(row);
        }
        Ok(Columns::from_rows(names, &rows).named(file))
    }

    /// Columns from names and rows (each row one value per name), of the
    /// run's `timeseries.csv` until [`Columns::named`] names another file.
    pub(crate) fn from_rows(names: Vec<String>, rows: &[Vec<f64>]) -> Self {
        let data = names
            .iter()
            .enumerate()
            .map(|(j, n)| (n.clone(), rows.iter().map(|r| r[j]).collect()))
            .collect();
        Columns {
            file: "timeseries.csv".to_string(),
            names,
            data,
        }
    }

    /// The same columns, from the file `file` (as the messages name it).
    pub fn named(mut self, file: &str) -> Self {
        self.file = file.to_string();
        self
    }

    /// The file the columns come from.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Reads `timeseries.csv` line by line through a [`Decimator`] (so a
    /// file of any length takes bounded memory), keeping only the columns
    /// `wanted` (all when `None`; `t` always), with the bucket extremes of
    /// the `keys` columns. An empty cell is NaN (a measurement's gap).
    pub fn read(
        path: &std::path::Path,
        wanted: Option<&[String]>,
        keys: &[&str],
    ) -> Result<Self, FigureError> {
        let file = path.display().to_string();
        let unread = |error| FigureError::Read {
            file: file.clone(),
            error,
        };
        let f = std::fs::File::open(path).map_err(unread)?;
        let mut lines = std::io::BufReader::new(f).lines().enumerate();
        let header = loop {
            match lines.next() {
                None => return Err(FigureError::EmptyFile { file }),
                Some((_, l)) => {
                    let l = l.map_err(unread)?;
                    if !l.starts_with('#') && !l.trim().is_empty() {
                        break l;
                    }
                }
            }
        };
        let all: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let pick: Vec<usize> = match wanted {
            None => (0..all.len()).collect(),
            Some(w) => {
                let mut p = vec![0];
                for name in w {
                    let j = all
                        .iter()
                        .position(|n| n == name)
                        .ok_or_else(|| MissingColumn {
                            file: file.clone(),
                            column: name.clone(),
                            available: all.clone(),
                        })?;
                    if !p.contains(&j) {
                        p.push(j);
                    }
                }
                p
            }
        };
        let names: Vec<String> = pick.iter().map(|&j| all[j].clone()).collect();
        let key_idx: Vec<usize> = keys
            .iter()
            .filter_map(|k| names.iter().position(|n| n == k))
            .collect();
        let mut dec = Decimator::new(names.len(), key_idx);
        let mut row = vec![0.0; all.len()];
        for (k, line) in lines {
            let line = line.map_err(unread)?;
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            parse_row(&line, &all, &mut row).map_err(|e| e.at(&file, k + 1))?;
            dec.push(pick.iter().map(|&j| row[j]).collect());
        }
        Ok(Columns::from_rows(names, &dec.rows()).named(&file))
    }

    /// A column, or an error naming it, the file and the columns it has.
    pub fn get(&self, name: &str) -> Result<&[f64], MissingColumn> {
        self.data
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| MissingColumn {
                file: self.file.clone(),
                column: name.to_string(),
                available: self.names.clone(),
            })
    }

    /// Whether a column exists.
    pub fn has(&self, name: &str) -> bool {
        self.data.contains_key(name)
    }

    /// Number of layers (count of `v_i` columns).
    pub fn layers(&self) -> usize {
        (1..).take_while(|i| self.has(&format!("v_{i}"))).count()
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.names
            .first()
            .and_then(|n| self.data.get(n))
            .map_or(0, Vec::len)
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What is wrong with a row, before the file and line are known.
enum RowError {
    NotANumber { cell: String, column: String },
    Length { values: usize, columns: usize },
}

impl RowError {
    /// The error at line `line` of `file`.
    fn at(self, file: &str, line: usize) -> FigureError {
        let file = file.to_string();
        match self {
            RowError::NotANumber { cell, column } => FigureError::NotANumber {
                file,
                line,
                cell,
                column,
            },
            RowError::Length { values, columns } => FigureError::RowLength {
                file,
                line,
                values,
                columns,
            },
        }
    }
}

fn parse_row(line: &str, names: &[String], row: &mut [f64]) -> Result<(), RowError> {
    let mut n = 0;
    for (j, cell) in line.split(',').enumerate() {
        let c = cell.trim();
        let v = if c.is_empty() {
            f64::NAN
        } else {
            c.parse().map_err(|_| RowError::NotANumber {
                cell: cell.to_string(),
                column: names.get(j).map_or("?", String::as_str).to_string(),
            })?
        };
        if j < row.len() {
            row[j] = v;
        }
        n += 1;
    }
    if n != names.len() {
        return Err(RowError::Length {
            values: n,
            columns: names.len(),
        });
    }
    Ok(())
}

/// Rows kept of a stream: at most [`Decimator::budget`] buckets of
/// consecutive rows, each represented by its first row and the rows where
/// the key columns take their smallest and largest value in it, so peaks
/// survive. When the buckets are full, neighbours merge and the bucket
/// length doubles; memory is bounded by the budget whatever the stream's
/// length. A stream no longer than the budget is kept whole.
#[derive(Debug, Clone)]
pub struct Decimator {
    keys: Vec<usize>,
    budget: usize,
    /// Rows per bucket.
    span: usize,
    buckets: Vec<Bucket>,
    last: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
struct Bucket {
    first: Vec<f64>,
    /// Per key: the rows of the smallest and the largest value.
    extremes: Vec<(Vec<f64>, Vec<f64>)>,
    /// Rows of the stream it stands for.
    rows: usize,
}

/// About 4 million numbers (32 MB) of rows per decimated copy.
const CELLS: usize = 4_000_000;

impl Decimator {
    /// A decimator for rows of `width` values with the key columns `keys`.
    pub fn new(width: usize, keys: Vec<usize>) -> Self {
        let per_bucket = width.max(1) * (1 + 2 * keys.len());
        Decimator {
            budget: (CELLS / per_bucket).clamp(64, 16_384),
            keys,
            span: 1,
            buckets: Vec::new(),
            last: None,
        }
    }

    /// Largest number of buckets kept.
    pub fn budget(&self) -> usize {
        self.budget
    }

    /// Takes the next row.
    pub fn push(&mut self, row: Vec<f64>) {
        let full = |d: &Self| d.buckets.last().is_none_or(|b| b.rows >= d.span);
        if full(self) && self.buckets.len() >= self.budget {
            self.merge();
        }
        if full(self) {
            self.buckets.push(Bucket {
                first: row.clone(),
                extremes: Vec::new(),
                rows: 1,
            });
        } else {
            let b = self.buckets.last_mut().expect("an open bucket");
            absorb(b, &self.keys, &row);
            b.rows += 1;
        }
        self.last = Some(row);
    }

    fn merge(&mut self) {
        let old = std::mem::take(&mut self.buckets);
        let mut it = old.into_iter();
        while let Some(mut a) = it.next() {
            if let Some(b) = it.next() {
                absorb(&mut a, &self.keys, &b.first);
                for (lo, hi) in b.extremes {
                    absorb(&mut a, &self.keys, &lo);
                    absorb(&mut a, &self.keys, &hi);
                }
                a.rows += b.rows;
            }
            self.buckets.push(a);
        }
        self.span *= 2;
    }

    /// The kept rows in stream order, the last row of the stream included.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        let mut out: Vec<Vec<f64>> = Vec::new();
        for b in &self.buckets {
            let mut r: Vec<&Vec<f64>> = vec![&b.first];
            for (lo, hi) in &b.extremes {
                r.push(lo);
                r.push(hi);
            }
            r.sort_by(|x, y| x[0].total_cmp(&y[0]));
            r.dedup_by(|x, y| x[0] == y[0]);
            out.extend(r.into_iter().cloned());
        }
        if let Some(l) = &self.last
            && out.last().map(|r| r[0]) != Some(l[0])
        {
            out.push(l.clone());
        }
        out
    }
}

/// Keeps `row` in bucket `b` where it is a new extreme of a key column.
fn absorb(b: &mut Bucket, keys: &[usize], row: &[f64]) {
    if b.extremes.is_empty() && !keys.is_empty() {
        b.extremes = keys
            .iter()
            .map(|_| (b.first.clone(), b.first.clone()))
            .collect();
    }
    for (e, &k) in b.extremes.iter_mut().zip(keys) {
        // NaN (a gap) is never an extreme
        if row[k] < e.0[k] || e.0[k].is_nan() && !row[k].is_nan() {
            e.0 = row.to_vec();
        }
        if row[k] > e.1[k] || e.1[k].is_nan() && !row[k].is_nan() {
            e.1 = row.to_vec();
        }
    }
}

/// What the figures are drawn from.
#[derive(Debug, Clone)]
pub struct Results {
    /// The (decimated) time series, by column.
    pub columns: Columns,
    /// `summary.json`.
    pub summary: Summary,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A missing column names the column, the file and the columns it has;
    /// a bad cell names the file, the line and the column.
    #[test]
    fn errors_name_the_file_the_line_and_the_column() {
        let c =
            Columns::parse("# a comment\nt,v_1\n0,1\n0.1,2\n", "runs/a/timeseries.csv").unwrap();
        let e = c.get("v_9").unwrap_err();
        assert_eq!(
            e.to_string(),
            "runs/a/timeseries.csv has no column `v_9`; it has t, v_1"
        );
        assert_eq!(
            (e.file.as_str(), e.column.as_str(), e.available.len()),
            ("runs/a/timeseries.csv", "v_9", 2)
        );
        let e = Columns::parse("t,v_1\n0,1\n0.1,x\n", "p.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv, line 3: `x` in column `v_1` is not a number"
        );
        let e = Columns::parse("t,v_1\n0,1,2\n", "p.csv").unwrap_err();
        assert_eq!(e.to_string(), "p.csv, line 2: 3 values for 2 columns");
        // the file's own line, with its comments and blank lines counted
        let e = Columns::parse("# a comment\nt,v_1\n\n0,1\n0.1,x\n", "p.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv, line 5: `x` in column `v_1` is not a number"
        );
        let e = Columns::parse("# only a comment\n", "p.csv").unwrap_err();
        assert_eq!(e.to_string(), "p.csv: empty file");
        // the run's own columns are those of its timeseries.csv
        let own = Columns::from_rows(vec!["t".into()], &[vec![0.0]]);
        assert!(
            own.get("h")
                .unwrap_err()
                .to_string()
                .starts_with("timeseries.csv has no column `h`")
        );
    }

    /// A file that cannot be opened keeps the I/O error as its source; an
    /// overlay's series that lacks a column is named, with the missing
    /// column as its source.
    #[test]
    fn a_read_error_and_an_overlay_series_keep_their_cause() {
        let e = Columns::read(
            std::path::Path::new("/no/such/dir/timeseries.csv"),
            None,
            &[],
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("cannot read /no/such/dir/timeseries.csv: "),
            "{e}"
        );
        let io = std::error::Error::source(&e).and_then(|s| s.downcast_ref::<std::io::Error>());
        assert_eq!(
            io.map(std::io::Error::kind),
            Some(std::io::ErrorKind::NotFound)
        );
        let c = Columns::parse("t,v_1\n0,1\n0.1,2\n", "timeseries.csv").unwrap();
        let e = super::super::overlay(&[("run a".into(), c)], &["v_2".into()]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "run a: timeseries.csv has no column `v_2`; it has t, v_1"
        );
        let source = std::error::Error::source(&e).and_then(|s| s.downcast_ref::<MissingColumn>());
        assert_eq!(source.map(|m| m.column.as_str()), Some("v_2"), "{e:?}");
        let e = super::super::overlay(&[], &[]).unwrap_err();
        assert!(matches!(e, FigureError::NoColumns), "{e}");
    }

    #[test]
    fn decimator_keeps_short_streams_whole_and_peaks_of_long_ones() {
        let mut d = Decimator::new(2, vec![1]);
        for k in 0..100 {
            d.push(vec![k as f64, 0.0]);
        }
        assert_eq!(d.rows().len(), 100);
        let mut d = Decimator::new(2, vec![1]);
        let n = 10 * d.budget() + 7;
        for k in 0..n {
            let y = if k == 12_345 {
                9.0
            } else if k == 54_321 {
                -4.0
            } else {
                0.0
            };
            d.push(vec![k as f64, y]);
        }
        let r = d.rows();
        assert!(r.len() <= 3 * d.budget() + 1, "{}", r.len());
        assert!(r.iter().any(|r| r[1] == 9.0) && r.iter().any(|r| r[1] == -4.0));
        assert_eq!(r[0][0], 0.0);
        assert_eq!(r.last().unwrap()[0], (n - 1) as f64);
        assert!(r.windows(2).all(|w| w[0][0] < w[1][0]));
    }
}
