//! A results directory read back for drawing: the columns of
//! `timeseries.csv` by name, and `summary.json`.

use std::collections::HashMap;

use crate::output::Summary;

/// Columns of a time series by header name.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    names: Vec<String>,
    data: HashMap<String, Vec<f64>>,
}

impl Columns {
    /// Parses `timeseries.csv` text (comment lines starting with `#` skipped).
    pub fn parse(text: &str, file: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header = lines.next().ok_or_else(|| format!("{file}: empty file"))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (k, line) in lines.enumerate() {
            let mut n = 0;
            for (j, cell) in line.split(',').enumerate() {
                let v: f64 = cell.trim().parse().map_err(|_| {
                    format!(
                        "{file}, line {}: `{cell}` in column `{}` is not a number",
                        k + 2,
                        names.get(j).map(String::as_str).unwrap_or("?")
                    )
                })?;
                if j < cols.len() {
                    cols[j].push(v);
                }
                n += 1;
            }
            if n != names.len() {
                return Err(format!(
                    "{file}, line {}: {n} values for {} columns",
                    k + 2,
                    names.len()
                ));
            }
        }
        let data = names.iter().cloned().zip(cols).collect();
        Ok(Columns { names, data })
    }

    /// A column, or an error naming it.
    pub fn get(&self, name: &str) -> Result<&[f64], String> {
        self.data
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| format!("timeseries.csv has no column `{name}`"))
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

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What the figures are drawn from.
#[derive(Debug, Clone)]
pub struct Results {
    pub columns: Columns,
    pub summary: Summary,
}
