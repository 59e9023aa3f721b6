//! `runs.csv` and the shard files: one row per design point, appended whole
//! (one `write` per row, no buffering), so an interrupted study leaves at
//! most one incomplete last line, which [`RowFile::open`] drops on restart.
//!
//! Columns: `index`, the parameters by key path, the metrics
//! ([`super::metrics::metric_names`]), `status` (`ok` or the error's kind)
//! and `error` (the message). Numbers are written in the shortest form that
//! reads back to the same f64; a metric that does not apply is empty.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::StudyError;
use super::design::Plan;

/// Header of the rows file of `plan`.
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(plan.parameters.iter().map(|p| p.key.clone()));
    h.extend(plan.metric_names().into_iter().map(|m| m.0));
    h.extend(["status".to_string(), "error".to_string()]);
    h
}

/// One CSV line (with its newline), quoted where needed.
pub(crate) fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // writing to memory cannot fail
    let _ = w.write_record(fields);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// A number as written in runs.csv (empty for NaN: does not apply; whole
/// numbers such as step counts without a fraction).
pub fn number(x: f64, fmt: &mut ryu::Buffer) -> String {
    if x.is_nan() {
        String::new()
    } else if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else if x.is_finite() {
        fmt.format(x).to_string()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// A parameter value as written (strings without TOML quotes).
pub(crate) fn value_text(v: &toml::Value, fmt: &mut ryu::Buffer) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => number(*x, fmt),
        other => other.to_string(),
    }
}

/// One parsed row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The design point's index (the first field).
    pub index: usize,
    /// Every field, `index` included, as written.
    pub fields: Vec<String>,
    /// The line with its newline.
    pub line: String,
}

/// The fields of one CSV line (`None`: not a row). A line without quotes is
/// split at its commas, which is what a CSV reader makes of it; only a line
/// with quotes goes through the `csv` crate, whose reader costs ≈ 0.2 M
/// instructions to build (its 8 KiB buffer and state machine), once per
/// line: as much as 1.5 % of a study's run when every row was parsed so.
fn row_fields(line: &str) -> Option<Vec<String>> {
    let body = line.strip_suffix('\n').unwrap_or(line);
    let body = body.strip_suffix('\r').unwrap_or(body);
    if body.is_empty() {
        return None;
    }
    if !body.contains('"') {
        return Some(body.split(',').map(String::from).collect());
    }
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    let rec = rd.records().next().and_then(|r| r.ok())?;
    Some(rec.iter().map(String::from).collect())
}

/// Parses the data lines of a rows file; `name` for messages.
pub(crate) fn parse_rows(
    text: &str,
    header: &[String],
    name: &str,
) -> Result<Vec<Row>, StudyError> {
    let corrupt = |line: usize, m: String| StudyError::Corrupt {
        file: name.to_string(),
        line,
        message: m,
    };
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or("");
    let want = csv_line(header);
    if first != want {
        return Err(corrupt(
            1,
            "its header is not this study's (another plan or another slushsim version wrote it)"
                .into(),
        ));
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let fields = row_fields(line).ok_or_else(|| corrupt(k + 2, "not a CSV row".into()))?;
        if fields.len() != header.len() {
            return Err(corrupt(
                k + 2,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        let index = fields[0]
            .parse()
            .map_err(|_| corrupt(k + 2, format!("index `{}` is not a number", fields[0])))?;
        rows.push(Row {
            index,
            fields,
            line: line.to_string(),
        });
    }
    Ok(rows)
}

/// A rows file open for appending.
pub struct RowFile {
    /// The file's path.
    pub path: PathBuf,
    file: File,
    /// Rows already there (from an earlier, interrupted run), by index.
    pub done: BTreeMap<usize, Row>,
    /// Bytes of an incomplete last line dropped on opening.
    pub dropped: usize,
}

fn io(path: &Path, e: std::io::Error) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl RowFile {
    /// Opens `path`, creating it with `header`, or continuing it: an
    /// incomplete last line (no newline) is cut off, complete rows are
    /// kept and their indices reported as done.
    pub fn open(path: &Path, header: &[String]) -> Result<RowFile, StudyError> {
        let mut dropped = 0;
        let mut done = BTreeMap::new();
        if path.exists() {
            let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
            let keep = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1);
            dropped = bytes.len() - keep;
            if dropped > 0 {
                let f = OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| io(path, e))?;
                f.set_len(keep as u64).map_err(|e| io(path, e))?;
            }
            if keep == 0 {
                // not even a header survived
                crate::output::write_atomic(path, csv_line(header).as_bytes())
                    .map_err(|e| io(path, e))?;
            } else {
                let text = String::from_utf8_lossy(&bytes[..keep]);
                for r in parse_rows(&text, header, &path.display().to_string())? {
                    if let Some(prev) = done.insert(r.index, r)
                        && prev.fields != done[&prev.index].fields
                    {
                        return Err(StudyError::Corrupt {
                            file: path.display().to_string(),
                            line: 0,
                            message: format!("index {} appears twice, differently", prev.index),
                        });
                    }
                }
            }
        } else {
            crate::output::write_atomic(path, csv_line(header).as_bytes())
                .map_err(|e| io(path, e))?;
        }
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        Ok(RowFile {
            path: path.to_path_buf(),
            file,
            done,
            dropped,
        })
    }

    /// Appends one whole row in one write.
    pub fn append(&mut self, line: &str) -> Result<(), StudyError> {
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|e| io(&self.path, e))
    }
}

/// Writes `rows` sorted by index under `header` to `path`, atomically.
pub(crate) fn write_sorted(
    path: &Path,
    header: &[String],
    rows: &[&Row],
) -> Result<(), StudyError> {
    let mut sorted: Vec<&&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.index);
    let mut s = csv_line(header);
    for r in sorted {
        s.push_str(&r.line);
    }
    crate::output::write_atomic(path, s.as_bytes()).map_err(|e| io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The comma split of an unquoted line is the CSV reader's record, and
    /// quoted lines still go through the reader.
    #[test]
    fn a_row_is_split_as_the_csv_reader_splits_it() {
        let by_reader = |line: &str| -> Option<Vec<String>> {
            let mut rd = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(line.as_bytes());
            let rec = rd.records().next().and_then(|r| r.ok())?;
            Some(rec.iter().map(String::from).collect())
        };
        for line in [
            "3,0.25,1e-3,ok,\n",
            "3,0.25,,ok,\r\n",
            "0,-1.5e+300,NaN,failed,solver gave up\n",
            "7,1,2",
            ",\n",
            "12,\"a, quoted\",ok\n",
            "12,\"say \"\"x\"\"\",ok\n",
        ] {
            assert_eq!(row_fields(line), by_reader(line), "{line:?}");
        }
        assert_eq!(row_fields("\n"), None);
        assert_eq!(row_fields(""), None);
    }

    /// Whole numbers (step counts) without a fraction, every other finite
    /// number in its shortest round-trip form, NaN empty, infinities by name.
    #[test]
    fn runs_csv_numbers_are_whole_shortest_empty_or_named() {
        let mut fmt = ryu::Buffer::new();
        let mut n = |x: f64| number(x, &mut fmt);
        assert_eq!(n(3.0), "3");
        assert_eq!(n(-2.0), "-2");
        assert_eq!(n(0.0), "0");
        assert_eq!(n(449.0), "449");
        assert_eq!(n(0.25), "0.25");
        assert_eq!(n(-1.5), "-1.5");
        assert_eq!(n(0.1 + 0.2), "0.30000000000000004");
        // from 1e15 on, the shortest form (a whole number there, with ".0")
        assert_eq!(n(1e15), "1000000000000000.0");
        assert_eq!(n(1e16), "1e16");
        assert_eq!(n(f64::NAN), "");
        assert_eq!(n(f64::INFINITY), "inf");
        assert_eq!(n(f64::NEG_INFINITY), "-inf");
        for x in [0.25, -1.5, 1e-300, 2.5e20, 0.30000000000000004] {
            assert_eq!(n(x).parse::<f64>().unwrap(), x);
        }
    }

    /// A corrupt row's error names the file and the row's own line (the
    /// header is line 1), for each way a row can be corrupt.
    #[test]
    fn a_corrupt_rows_error_names_its_line() {
        let h: Vec<String> = ["index", "a", "status", "error"].map(String::from).into();
        let head = csv_line(&h);
        let line_of = |rows: &str| -> (usize, String) {
            match parse_rows(&format!("{head}{rows}"), &h, "runs.csv").unwrap_err() {
                StudyError::Corrupt {
                    file,
                    line,
                    message,
                } => {
                    assert_eq!(file, "runs.csv");
                    (line, message)
                }
                e => panic!("{e:?}"),
            }
        };
        let ok = "0,1.5,ok,\n1,2.5,ok,\n";
        assert_eq!(line_of(&format!("{ok}\n")), (4, "not a CSV row".into()));
        assert_eq!(
            line_of(&format!("{ok}2,3.5,ok\n")),
            (4, "3 fields, the header has 4".into())
        );
        assert_eq!(
            line_of("x,3.5,ok,\n"),
            (2, "index `x` is not a number".into())
        );
        assert_eq!(line_of("0,1.5,ok,\n1,2\n").0, 3);
        let e = parse_rows("index,b,status,error\n", &h, "runs.csv").unwrap_err();
        assert!(matches!(e, StudyError::Corrupt { line: 1, .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "runs.csv line 1: its header is not this study's (another plan or another slushsim version wrote it)"
        );
        assert_eq!(
            parse_rows(&format!("{head}{ok}"), &h, "runs.csv")
                .unwrap()
                .len(),
            2
        );
    }

    #[test]
    fn an_incomplete_last_line_is_dropped_and_done_rows_kept() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("runs.csv");
        let h: Vec<String> = ["index", "a", "status", "error"].map(String::from).into();
        {
            let mut f = RowFile::open(&p, &h).unwrap();
            f.append(&csv_line(&["0", "1.5", "ok", ""].map(String::from)))
                .unwrap();
            f.append(&csv_line(
                &["2", "2.5", "solver", "step, too small"].map(String::from),
            ))
            .unwrap();
            f.append("1,3.").unwrap();
        }
        let f = RowFile::open(&p, &h).unwrap();
        assert_eq!(f.dropped, 4);
        assert_eq!(f.done.keys().copied().collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(f.done[&2].fields[3], "step, too small");
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.ends_with("\"step, too small\"\n"), "{text}");
        let other: Vec<String> = ["index", "b", "status", "error"].map(String::from).into();
        assert!(RowFile::open(&p, &other).is_err());
    }
}
