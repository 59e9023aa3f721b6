//! Helpers shared by the tests of the slushsim workspace (a dev-only crate,
//! never published): temporary directories and files, the `slushsim`
//! binary, the CSV and JSON outputs read back, the SciPy reference values
//! of the reference run ([`reference_values`]), the import-graph check
//! that keeps the layers free of circles ([`imports`]) and, with the
//! `fuzz-cases` feature (on by default), the fuzz harnesses' cases
//! (`fuzz_cases`), shared by the libFuzzer targets in `fuzz/` and the
//! property tests in `tests/fuzz_props.rs`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[cfg(feature = "fuzz-cases")]
pub mod fuzz_cases;
pub mod imports;
pub mod reference_values;

/// A fresh temporary directory, removed on drop.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("slushsim-test-")
        .tempdir()
        .unwrap()
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `dir/summary.json`, parsed.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The `slushsim` binary of the workspace's build, as a command to run
/// (for the tests of the slushsim-cli package, which builds it).
pub fn slushsim() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("slushsim").unwrap()
}

/// The columns of a CSV file of numbers, by header name.
pub fn read_csv(path: &Path) -> HashMap<String, Vec<f64>> {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let mut cols: HashMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        for (h, v) in header.iter().zip(rec.iter()) {
            cols.get_mut(h).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

/// The names of the entries of `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_written_are_read_back_as_columns_and_names() {
        let d = tempdir();
        let p = write(d.path(), "a.csv", "t,x\n0,1.5\n1,-2\n");
        write(d.path(), "summary.json", r#"{"peak": 0.29}"#);
        let c = read_csv(&p);
        assert_eq!(c["t"], [0.0, 1.0]);
        assert_eq!(c["x"], [1.5, -2.0]);
        assert_eq!(names(d.path()), ["a.csv", "summary.json"]);
        assert_eq!(summary(d.path())["peak"], 0.29);
    }
}
