//! The study file (TOML): a base scenario, the parameters (each a scenario
//! key path with its values, range or distribution), the design, and which
//! runs keep their full outputs. Everything is checked here, before any run:
//! an unknown key, a key path the scenario does not have, an empty range,
//! bounds in the wrong order, a parameter the design cannot use.
//!
//! ```toml
//! base = "reference.toml"          # or inline scenario sections ([run], [column], …)
//! [design]
//! kind = "sobol"                   # grid | lhs | sobol | list
//! n = 256
//! [[parameter]]
//! key = "column.height_initial"
//! distribution = "uniform"
//! low = 0.02
//! high = 0.06
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::StudyError;
use crate::scenario::Scenario;

/// Keys of the study file that are not scenario sections.
const STUDY_KEYS: [&str; 5] = ["base", "parameter", "design", "keep", "analysis"];

/// One parameter as written in the study file (`[[parameter]]`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Scenario key path, e.g. `column.height_initial`, `drive.drum_speed`.
    pub key: String,
    /// Explicit values (numbers, or strings for a key that takes a word).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// Range start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// Range end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// Number of range points (grid designs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
    /// Range spacing (default: linear).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing: Option<Spacing>,
    /// A distribution (lhs and sobol designs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distribution: Option<DistributionKind>,
    /// Lower bound (uniform, log_uniform; truncation of normal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    /// Upper bound (uniform, log_uniform; truncation of normal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    /// Mean of a normal distribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    /// Standard deviation of a normal distribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
}

/// The spacing of a `from`..`to` range (`spacing` of a `[[parameter]]`): of a grid's points, and of the draws of lhs and sobol designs.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Equal steps in the value; uniform draws (default).
    Linear,
    /// Equal steps in the logarithm; log-uniform draws (needs `from` > 0).
    Log,
}

/// A parameter's distribution in lhs and sobol designs (`distribution` of a `[[parameter]]`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DistributionKind {
    /// Uniform between `low` and `high`.
    Uniform,
    /// Uniform in the logarithm between `low` and `high` (> 0).
    LogUniform,
    /// Normal with `mean` and `sd`, truncated to `[low, high]` when given.
    Normal,
}

/// `[design]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The design (`kind` of `[design]`).
    pub kind: DesignKind,
    /// lhs: number of points; sobol: number of base samples N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n: Option<usize>,
    /// Seed of the lhs permutations and of the Sobol' scrambling (default: 1).
    #[serde(default = "one")]
    pub seed: u64,
    /// sobol: also the second-order indices (N·(2k+2) runs instead of N·(k+2)).
    #[serde(default)]
    pub second_order: bool,
    /// list: CSV of parameter rows, header = key paths (relative to the study file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

fn one() -> u64 {
    1
}

/// The kind of design (`[design] kind`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DesignKind {
    /// Every combination of the parameters' values or range points.
    Grid,
    /// A Latin hypercube of `n` points.
    Lhs,
    /// Saltelli's scrambled Sobol' design of `n` base samples, for Sobol' indices.
    Sobol,
    /// The rows of a CSV file (`[design] file`).
    List,
}

/// `keep`: `["timeseries"]` keeps every run's full outputs, `[0, 7, 12]` those runs'.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum KeepSpec {
    /// Keep these runs' full outputs (design indices).
    Indices(Vec<usize>),
    /// `["timeseries"]`: keep every run's full outputs.
    Words(Vec<String>),
}

/// `[analysis]`: options of the analysis after the runs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Bootstrap resamples of the Sobol' confidence intervals (default: 1000).
    pub bootstrap: usize,
    /// Confidence level of the intervals (default: 0.95).
    pub confidence: f64,
    /// Metric of the heat map of a two-parameter grid (default: peak_force_coefficient).
    pub heatmap: String,
}

impl Default for AnalysisSpec {
    fn default() -> Self {
        AnalysisSpec {
            bootstrap: 1000,
            confidence: 0.95,
            heatmap: "peak_force_coefficient".into(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyKeys {
    base: Option<String>,
    #[serde(default)]
    parameter: Vec<ParameterSpec>,
    design: DesignSpec,
    keep: Option<KeepSpec>,
    #[serde(default)]
    analysis: AnalysisSpec,
}

/// A study file as read: the base scenario resolved, the rest as written.
#[derive(Debug, Clone)]
pub struct StudyFile {
    /// The file's name, for messages.
    pub source_name: String,
    /// Its directory (relative paths of `base` and `design.file` start here).
    pub dir: PathBuf,
    /// The base scenario, resolved (from `base = "…"` or the file's own scenario sections).
    pub base: Scenario,
    /// `base = "…"` as written, if given.
    pub base_file: Option<String>,
    /// The `[[parameter]]` entries.
    pub parameters: Vec<ParameterSpec>,
    /// `[design]`.
    pub design: DesignSpec,
    /// `keep`, if given.
    pub keep: Option<KeepSpec>,
    /// `[analysis]`.
    pub analysis: AnalysisSpec,
}

fn plan_err(file: &str, key: &str, message: impl Into<String>) -> StudyError {
    StudyError::Plan {
        file: file.to_string(),
        key: key.to_string(),
        message: message.into(),
    }
}

/// Reads a study file from disk.
pub fn read_study_file(path: &Path) -> Result<StudyFile, StudyError> {
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    parse_study(&text, &path.display().to_string(), &dir)
}

/// Parses study text; `dir` is where relative paths start.
pub fn parse_study(text: &str, source_name: &str, dir: &Path) -> Result<StudyFile, StudyError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| plan_err(source_name, "", e.to_string().trim_end()))?;
    let sections = scenario_sections();
    for k in table.keys() {
        if !STUDY_KEYS.contains(&k.as_str()) && !sections.contains(k) {
            return Err(plan_err(
                source_name,
                k,
                format!(
                    "unknown key; a study file has {} and the scenario sections {}",
                    STUDY_KEYS.join(", "),
                    sections.join(", ")
                ),
            ));
        }
    }
    let mut study = toml::Table::new();
    for k in STUDY_KEYS {
        if let Some(v) = table.remove(k) {
            study.insert(k.to_string(), v);
        }
    }
    let keys: StudyKeys = toml::Value::Table(study)
        .try_into()
        .map_err(|e: toml::de::Error| plan_err(source_name, "", e.message().trim_end()))?;
    let base_table = match &keys.base {
        None => toml::Table::new(),
        Some(b) => {
            let p = dir.join(b);
            let t = std::fs::read_to_string(&p).map_err(|e| {
                plan_err(
                    source_name,
                    "base",
                    format!("cannot read {}: {e}", p.display()),
                )
            })?;
            t.parse::<toml::Table>()
                .map_err(|e| plan_err(source_name, "base", format!("{}: {e}", p.display())))?
        }
    };
    // inline sections override the base file key by key
    let mut merged = base_table;
    merge_tables(&mut merged, table);
    let base = toml::Value::Table(merged)
        .try_into::<Scenario>()
        .map_err(|e| {
            plan_err(
                source_name,
                "base scenario",
                e.message().trim_end().to_string(),
            )
        })?;
    Ok(StudyFile {
        source_name: source_name.to_string(),
        dir: dir.to_path_buf(),
        base,
        base_file: keys.base,
        parameters: keys.parameter,
        design: keys.design,
        keep: keys.keep,
        analysis: keys.analysis,
    })
}

fn scenario_sections() -> Vec<String> {
    let mut s: Vec<String> = match toml::Value::try_from(Scenario::default()) {
        Ok(toml::Value::Table(t)) => t.keys().cloned().collect(),
        _ => Vec::new(),
    };
    if !s.iter().any(|k| k == "measurement") {
        s.push("measurement".into());
    }
    s
}

fn merge_tables(into: &mut toml::Table, from: toml::Table) {
    for (k, v) in from {
        match (into.get_mut(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge_tables(a, b),
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

/// A commented example study file (`slushsim study template`).
pub const TEMPLATE: &str = r#"# slushsim study: a parameter sweep or a global sensitivity analysis.
# Run:   slushsim study this.toml --out DIR      (restart the same command to resume)
# Shard: slushsim study this.toml --out DIR --shard K/N ; then slushsim study merge DIR

# The base scenario: a scenario file (relative to this file) ...
# base = "reference.toml"
# ... and/or inline scenario sections, exactly as in a scenario file
# (`slushsim scenario` prints them all); they override the base file.
[run]
duration = 14.0
output_interval = 0.05       # coarse output: metrics only need the peak and the end

[design]
kind = "sobol"               # "grid" (full factorial) | "lhs" | "sobol" (Saltelli) | "list"
n = 64                       # lhs: points; sobol: base samples N -> N*(k+2) runs
seed = 1                     # lhs permutations, Sobol' scrambling
second_order = false         # sobol: also S2 (N*(2k+2) runs)
# file = "points.csv"        # list: header = key paths, one row per run

# keep = ["timeseries"]      # keep every run's timeseries.csv and summary.json in DIR/runs/<index>/
# keep = [0, 5]              # ... or only those runs'

# [analysis]
# bootstrap = 1000           # resamples of the Sobol' confidence intervals
# confidence = 0.95
# heatmap = "peak_force_coefficient"   # metric of the heat map of a two-parameter grid

# Parameters, each a scenario key path. Grid: `values` or from/to/steps.
# lhs/sobol: a distribution, or from/to (uniform; log spacing = log-uniform), or values.
[[parameter]]
key = "column.height_initial"        # h0 [m]
distribution = "uniform"
low = 0.020
high = 0.060

[[parameter]]
key = "drive.drum_speed"             # V_dr [m/s], a constant signal
from = 8.0
to = 20.0

[[parameter]]
key = "friction.mu_v0"
distribution = "normal"
mean = 0.32
sd = 0.03
low = 0.2                            # optional truncation
high = 0.45

[[parameter]]
key = "viscosity.mu0"                # [Pa s]
distribution = "log_uniform"
low = 50.0
high = 800.0

# Grid example:
# [[parameter]]
# key = "column.layers"
# values = [6, 9, 12]
# [[parameter]]
# key = "drive.drum_speed"
# from = 8.0
# to = 20.0
# steps = 5
# spacing = "linear"                 # or "log"
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_parses() {
        let s = parse_study(TEMPLATE, "template", Path::new("")).unwrap();
        assert_eq!(s.parameters.len(), 4);
        assert_eq!(s.design.kind, DesignKind::Sobol);
        assert_eq!(s.base.run.output_interval, 0.05);
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = parse_study(
            "[design]\nkind = \"grid\"\n[colum]\nlayers = 3\n",
            "s.toml",
            Path::new(""),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("colum") && e.contains("column"), "{e}");
        let e = parse_study(
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"a.b\"\nvalue = [1]\n",
            "s.toml",
            Path::new(""),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("value") && e.contains("values"), "{e}");
        let e = parse_study(
            "[design]\nkind = \"grid\"\n[column]\nlayrs = 3\n",
            "s.toml",
            Path::new(""),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("layrs"), "{e}");
    }

    #[test]
    fn inline_sections_override_the_base_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("b.toml"),
            "[column]\nlayers = 5\nheight_initial = 0.03\n",
        )
        .unwrap();
        let s = parse_study(
            "base = \"b.toml\"\n[column]\nlayers = 7\n[design]\nkind = \"grid\"\n",
            "s.toml",
            dir.path(),
        )
        .unwrap();
        assert_eq!(s.base.column.layers, 7);
        assert_eq!(s.base.column.height_initial, 0.03);
    }
}
