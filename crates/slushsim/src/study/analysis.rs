//! After the runs: the sorted `runs.csv`, `study.json` (plan, counts,
//! failures, timings), the Sobol' indices of every metric
//! (`sensitivity.csv`, `.json`), the merge of shard files, and the shard
//! taken from a scheduler's environment (Slurm job arrays, Kubernetes
//! Indexed Jobs).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::StudyError;
use super::design::Plan;
use super::exec::{ExecOutcome, Shard};
use super::sensitivity::{Estimate, Indices, sobol_indices};
use super::table::{Row, csv_line, header, number, parse_rows, write_sorted};

fn io(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The shard from the environment: `SLURM_ARRAY_TASK_ID` (minus
/// `SLURM_ARRAY_TASK_MIN`, so `--array=1-4` works too) of
/// `SLURM_ARRAY_TASK_COUNT`, or `JOB_COMPLETION_INDEX` of `count` (a
/// Kubernetes Indexed Job; its count comes from the command line).
pub fn shard_from_env(
    get: impl Fn(&str) -> Option<String>,
    count: Option<usize>,
) -> Result<Option<Shard>, StudyError> {
    let num = |name: &str| -> Result<Option<usize>, StudyError> {
        match get(name) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| StudyError::Shard {
                message: format!("{name} = `{v}` is not a whole number"),
            }),
        }
    };
    if let (Some(id), Some(n)) = (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?) {
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let k = id.checked_sub(min).ok_or_else(|| StudyError::Shard {
            message: format!("SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"),
        })?;
        return Shard::new(k, count.unwrap_or(n)).map(Some);
    }
    if let Some(k) = num("JOB_COMPLETION_INDEX")? {
        let Some(n) = count else {
            return Err(StudyError::Shard {
                message: format!(
                    "JOB_COMPLETION_INDEX = {k} is set: give the number of shards N (the Job's completions)"
                ),
            });
        };
        return Shard::new(k, n).map(Some);
    }
    Ok(None)
}

/// A failed run in study.json.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Failure {
    /// The design point's index.
    pub index: usize,
    /// The run's status: the kind of its error (`invalid`, `solver`, `output`, `non-finite`, `interrupted`, …).
    pub status: String,
    /// The error's message.
    pub error: String,
}

/// `study.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyInfo {
    /// The version of slushsim that ran the study.
    pub slushsim_version: String,
    /// The study file it was planned from.
    pub source: String,
    /// The design's kind, in lower case (e.g. `sobol`).
    pub design: String,
    /// Design points of the plan.
    pub points: usize,
    /// The scenario keys varied, in design order.
    pub parameters: Vec<String>,
    /// Metric columns and their units.
    pub metrics: Vec<(String, String)>,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Every failed run, by index.
    pub failures: Vec<Failure>,
    /// Shards merged (None: one process).
    pub shards: Option<usize>,
    /// Wall time of the run or of the merge \[s\].
    pub wall_s: f64,
    /// Sum of the runs' wall times \[s\].
    pub run_wall_total_s: f64,
    /// Their mean \[s\]; NaN (`null` in study.json) when no run finished.
    #[serde(deserialize_with = "super::sensitivity::nan_from_null")]
    pub run_wall_mean_s: f64,
    /// Sobol' indices written (sensitivity.csv, .json).
    pub sensitivity: bool,
    /// What the results should not be trusted for: failed runs (their
    /// rows have no metrics), Sobol' indices too imprecise at the design's
    /// base sample count.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The plan the study ran.
    pub plan: Plan,
}

/// Sobol' indices of every metric (`sensitivity.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sensitivity {
    /// Base samples n of the Saltelli design.
    pub base_samples: usize,
    /// The scenario keys varied, in the order of the indices.
    pub parameters: Vec<String>,
    /// Bootstrap resamples of the confidence intervals.
    pub bootstrap: usize,
    /// Confidence level of the intervals [-] (e.g. 0.95).
    pub confidence: f64,
    /// The indices of every metric.
    pub metrics: Vec<MetricIndices>,
    /// [`precision_warning`] of the indices, if any.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// The Sobol' indices of one metric.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MetricIndices {
    /// The metric's column name.
    pub metric: String,
    /// Its indices (flattened into the metric's JSON object).
    #[serde(flatten)]
    pub indices: Indices,
}

/// The numbers of one column of the rows (NaN where empty or failed).
pub fn column(rows: &[&Row], header: &[String], name: &str) -> Option<Vec<f64>> {
    let j = header.iter().position(|h| h == name)?;
    let status = header.len() - 2;
    Some(
        rows.iter()
            .map(|r| {
                if r.fields[status] == "ok" {
                    r.fields[j].parse().unwrap_or(f64::NAN)
                } else {
                    f64::NAN
                }
            })
            .collect(),
    )
}

/// Metrics whose Sobol' indices are computed (all but the wall time).
pub(crate) fn analysed_metrics(plan: &Plan) -> Vec<String> {
    plan.metric_names()
        .into_iter()
        .map(|m| m.0)
        .filter(|m| m != "wall_s")
        .collect()
}

fn sensitivity(plan: &Plan, rows: &[&Row], head: &[String]) -> Option<Sensitivity> {
    let s = plan.saltelli?;
    let a = &plan.analysis;
    let metrics = analysed_metrics(plan)
        .into_iter()
        .filter_map(|m| {
            // by design index (rows are sorted and complete)
            let y = column(rows, head, &m)?;
            let indices = sobol_indices(&s, &y, a.bootstrap, a.confidence, plan.design.seed);
            Some(MetricIndices { metric: m, indices })
        })
        .collect::<Vec<_>>();
    let parameters: Vec<String> = plan.parameters.iter().map(|p| p.key.clone()).collect();
    let warnings = precision_warning(&metrics, &parameters, s.n, a.confidence)
        .into_iter()
        .collect();
    Some(Sensitivity {
        base_samples: s.n,
        parameters,
        bootstrap: a.bootstrap,
        confidence: a.confidence,
        metrics,
        warnings,
    })
}

/// The half-width of a bootstrap interval below which the indices are
/// taken as precise \[-\]: ±0.1 tells a parameter of 0.3 from one of 0.5.
pub const PRECISE_HALF_WIDTH: f64 = 0.1;

/// A warning when the Sobol' indices of the physical metrics (not the
/// [`crate::study::metrics::SOLVER_METRICS`], whose variation is numerical
/// noise) are too imprecise to rank the parameters: an interval wider than
/// ±[`PRECISE_HALF_WIDTH`] or an
/// estimate outside [0, 1] (beyond 0.05: an index outside is sampling
/// error, not a property of the model). Names how many metrics are
/// affected, the widest interval, and the base sample count that would
/// bring it to ±0.05 (the intervals narrow as 1/√n), rounded up to a power
/// of 2 as Sobol' sequences want. `None` when every index is precise.
pub fn precision_warning(
    metrics: &[MetricIndices],
    parameters: &[String],
    n: usize,
    confidence: f64,
) -> Option<String> {
    let mut affected = 0;
    let mut outside = false;
    // (half-width, metric, "S1"/"ST", parameter, estimate)
    let mut widest: Option<(f64, &str, &str, &str, Estimate)> = None;
    let physical: Vec<&MetricIndices> = metrics
        .iter()
        .filter(|m| !crate::study::metrics::SOLVER_METRICS.contains(&m.metric.as_str()))
        .collect();
    for m in physical.iter().copied() {
        let mut bad = false;
        let both = [("S1", &m.indices.first), ("ST", &m.indices.total)];
        for (kind, estimates) in both {
            for (e, key) in estimates.iter().zip(parameters) {
                if !(e.value.is_finite() && e.low.is_finite() && e.high.is_finite()) {
                    continue;
                }
                let half = 0.5 * (e.high - e.low);
                let out = e.value < -0.05 || e.value > 1.05;
                outside |= out;
                if half > PRECISE_HALF_WIDTH || out {
                    bad = true;
                }
                if widest.as_ref().is_none_or(|w| half > w.0) {
                    widest = Some((half, &m.metric, kind, key, *e));
                }
            }
        }
        affected += usize::from(bad);
    }
    let (half, metric, kind, key, e) = widest?;
    if affected == 0 {
        return None;
    }
    let needed = (n as f64 * (half / 0.05).powi(2)).ceil().max(1.0) as usize;
    Some(format!(
        "the Sobol' indices of {affected} of {} metrics are too imprecise to rank the parameters at n = {n} base samples \
         (widest: {kind} of {key} for {metric} = {:.2}, {:.0} % interval [{:.2}, {:.2}]{}); the intervals narrow \
         as 1/sqrt(n): n = {} would bring them to +-0.05",
        physical.len(),
        e.value,
        100.0 * confidence,
        e.low,
        e.high,
        if outside {
            "; an index outside [0, 1] is sampling error"
        } else {
            ""
        },
        needed.next_power_of_two()
    ))
}

fn sensitivity_csv(s: &Sensitivity) -> String {
    let mut fmt = ryu::Buffer::new();
    let h = [
        "metric",
        "parameter",
        "S1",
        "S1_low",
        "S1_high",
        "ST",
        "ST_low",
        "ST_high",
        "samples_used",
    ]
    .map(String::from);
    let mut out = csv_line(&h);
    for m in &s.metrics {
        for (j, p) in s.parameters.iter().enumerate() {
            let (f, t): (Estimate, Estimate) = (m.indices.first[j], m.indices.total[j]);
            let mut row = vec![m.metric.clone(), p.clone()];
            for v in [f.value, f.low, f.high, t.value, t.low, t.high] {
                row.push(number(v, &mut fmt));
            }
            row.push(m.indices.samples_used.to_string());
            out.push_str(&csv_line(&row));
        }
    }
    out
}

/// Writes the sorted runs.csv, study.json and (Sobol' designs) the indices;
/// `rows` holds every design point once.
pub fn finish(
    plan: &Plan,
    out: &Path,
    rows: &[&Row],
    wall_s: f64,
    shards: Option<usize>,
) -> Result<StudyInfo, StudyError> {
    let head = header(plan);
    let mut rows = rows.to_vec();
    rows.sort_by_key(|r| r.index);
    let rows = &rows[..];
    write_sorted(&out.join("runs.csv"), &head, rows)?;
    let status = head.len() - 2;
    let failures: Vec<Failure> = {
        let mut f: Vec<Failure> = rows
            .iter()
            .filter(|r| r.fields[status] != "ok")
            .map(|r| Failure {
                index: r.index,
                status: r.fields[status].clone(),
                error: r.fields[status + 1].clone(),
            })
            .collect();
        f.sort_by_key(|f| f.index);
        f
    };
    let walls: Vec<f64> = column(rows, &head, "wall_s")
        .unwrap_or_default()
        .into_iter()
        .filter(|w| w.is_finite())
        .collect();
    // from +0: an empty f64 sum is −0.0, which the report would print as "-0.00 s"
    let total: f64 = walls.iter().fold(0.0, |a, w| a + w);
    let sens = sensitivity(plan, rows, &head);
    let mut warnings: Vec<String> = failure_warning(&failures, rows.len(), sens.is_some())
        .into_iter()
        .collect();
    warnings.extend(sens.iter().flat_map(|s| s.warnings.iter().cloned()));
    if let Some(s) = &sens {
        let json = serde_json::to_string_pretty(s).map_err(|e| io(out, e))?;
        let p = out.join("sensitivity.json");
        crate::output::write_atomic(&p, json.as_bytes()).map_err(|e| io(&p, e))?;
        let p = out.join("sensitivity.csv");
        crate::output::write_atomic(&p, sensitivity_csv(s).as_bytes()).map_err(|e| io(&p, e))?;
    }
    let info = StudyInfo {
        slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
        source: plan.source.clone(),
        design: format!("{:?}", plan.design.kind).to_lowercase(),
        points: plan.len(),
        parameters: plan.parameters.iter().map(|p| p.key.clone()).collect(),
        metrics: plan
            .metric_names()
            .into_iter()
            .map(|(n, u)| (n, u.to_string()))
            .collect(),
        ok: rows.len() - failures.len(),
        failed: failures.len(),
        failures,
        shards,
        wall_s,
        run_wall_total_s: total,
        run_wall_mean_s: if walls.is_empty() {
            f64::NAN
        } else {
            total / walls.len() as f64
        },
        sensitivity: sens.is_some(),
        warnings,
        plan: plan.clone(),
    };
    let p = out.join("study.json");
    let json = serde_json::to_string_pretty(&info).map_err(|e| io(&p, e))?;
    crate::output::write_atomic(&p, json.as_bytes()).map_err(|e| io(&p, e))?;
    Ok(info)
}

/// After a single-process run: finishes the study if every point is done.
pub fn finish_if_complete(
    plan: &Plan,
    out: &Path,
    outcome: &ExecOutcome,
) -> Result<Option<StudyInfo>, StudyError> {
    let head = header(plan);
    let path = &outcome.rows_file;
    let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
    let rows = parse_rows(&text, &head, &path.display().to_string())?;
    let by_index: BTreeMap<usize, &Row> = rows.iter().map(|r| (r.index, r)).collect();
    if by_index.len() < plan.len() {
        return Ok(None);
    }
    let rows: Vec<&Row> = by_index.into_values().collect();
    finish(plan, out, &rows, outcome.wall_s, None).map(Some)
}

/// `shards/K-of-N.json`: a shard's counts.
pub fn write_shard_info(out: &Path, shard: Shard, o: &ExecOutcome) -> Result<(), StudyError> {
    let p = out
        .join("shards")
        .join(format!("{}-of-{}.json", shard.k, shard.n));
    let v = serde_json::json!({
        "shard": shard.k, "of": shard.n, "points": o.points,
        "already_done": o.already_done, "ran": o.ran, "failures": o.failures,
        "wall_s": o.wall_s,
    });
    crate::output::write_atomic(&p, v.to_string().as_bytes()).map_err(|e| io(&p, e))
}

/// What a merge found.
#[derive(Debug, Clone)]
pub struct MergeOutcome {
    /// The number of shards merged.
    pub shards: usize,
    /// The merged study's `study.json`.
    pub info: StudyInfo,
}

fn read_plan(dir: &Path) -> Result<Plan, StudyError> {
    let p = dir.join("plan.json");
    let text = std::fs::read_to_string(&p).map_err(|e| StudyError::NotAStudy {
        dir: dir.display().to_string(),
        message: format!("no study here ({}: {e})", p.display()),
    })?;
    serde_json::from_str(&text).map_err(|e| io(&p, e))
}

/// The shard files `DIR/shards/K-of-N.csv` (all of one N) and that N.
fn shard_files(dir: &Path) -> Result<(usize, Vec<std::path::PathBuf>), StudyError> {
    let sdir = dir.join("shards");
    let d = dir.display().to_string();
    let mut files: Vec<(Shard, std::path::PathBuf)> = Vec::new();
    let entries = std::fs::read_dir(&sdir).map_err(|e| StudyError::NotAStudy {
        dir: d.clone(),
        message: format!("no shard files ({}: {e})", sdir.display()),
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let parsed = name
            .strip_suffix(".csv")
            .and_then(|stem| stem.split_once("-of-"))
            .and_then(|(k, n)| Some((k.parse().ok()?, n.parse().ok()?)));
        if let Some((k, n)) = parsed {
            files.push((Shard::new(k, n)?, e.path()));
        }
    }
    files.sort_by_key(|(s, _)| (s.n, s.k));
    let counts: std::collections::BTreeSet<usize> = files.iter().map(|(s, _)| s.n).collect();
    match counts.len() {
        0 => Err(StudyError::NotAStudy {
            dir: d,
            message: format!("{} holds no K-of-N.csv shard files", sdir.display()),
        }),
        1 => Ok((
            *counts.iter().next().expect("one"),
            files.into_iter().map(|f| f.1).collect(),
        )),
        _ => Err(StudyError::NotAStudy {
            dir: d,
            message: format!(
                "shard files of different shard counts ({counts:?}); keep the files of one count"
            ),
        }),
    }
}

/// `shard 2/4: 2, 6, 10; shard 3/4: …` (at most 10 indices a shard).
fn missing_listing(missing: &[usize], n: usize) -> String {
    let mut by_shard: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &i in missing {
        by_shard.entry(i % n).or_default().push(i);
    }
    by_shard
        .iter()
        .map(|(k, v)| {
            let shown: Vec<String> = v.iter().take(10).map(|i| i.to_string()).collect();
            let more = if v.len() > 10 {
                format!(" and {} more", v.len() - 10)
            } else {
                String::new()
            };
            format!("shard {k}/{n}: {}{more}", shown.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Merges `DIR/shards/K-of-N.csv`: every index exactly once, then [`finish`].
pub fn merge(dir: &Path) -> Result<MergeOutcome, StudyError> {
    let start = std::time::Instant::now();
    let plan = read_plan(dir)?;
    // no study writes runs.csv while the merge rewrites it
    let _lock = super::lock::WriterLock::acquire(&dir.join("runs.csv"))?;
    let d = dir.display().to_string();
    let (n, files) = shard_files(dir)?;
    // a shard still being written is refused with its writer named
    let _shard_locks = files
        .iter()
        .map(|p| super::lock::WriterLock::acquire(p))
        .collect::<Result<Vec<_>, _>>()?;
    let head = header(&plan);
    let mut all: Vec<Row> = Vec::new();
    let mut owner: BTreeMap<usize, String> = BTreeMap::new();
    for path in &files {
        let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
        // an interrupted shard may end in an incomplete line: not a row
        let end = text.rfind('\n').map_or(0, |p| p + 1);
        let name = path.display().to_string();
        for r in parse_rows(&text[..end], &head, &name)? {
            if let Some(prev) = owner.insert(r.index, name.clone()) {
                return Err(StudyError::Duplicate {
                    dir: d,
                    index: r.index,
                    files: format!("{prev}, {name}"),
                });
            }
            all.push(r);
        }
    }
    let missing: Vec<usize> = (0..plan.len()).filter(|i| !owner.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(StudyError::Missing {
            dir: d,
            count: missing.len(),
            total: plan.len(),
            listing: missing_listing(&missing, n),
        });
    }
    let rows: Vec<&Row> = all.iter().filter(|r| r.index < plan.len()).collect();
    let info = finish(&plan, dir, &rows, start.elapsed().as_secs_f64(), Some(n))?;
    Ok(MergeOutcome { shards: n, info })
}

/// A finished study directory, for figures and the report.
#[derive(Debug, Clone)]
pub struct StudyData {
    /// The study's `study.json`.
    pub info: StudyInfo,
    /// The column names of `runs.csv`.
    pub header: Vec<String>,
    /// The rows of `runs.csv`, by index.
    pub rows: Vec<Row>,
    /// The Sobol' indices (`sensitivity.json`), when the design has them.
    pub sensitivity: Option<Sensitivity>,
}

impl StudyData {
    /// A column of runs.csv as numbers (NaN for failed runs and empty cells).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let rows: Vec<&Row> = self.rows.iter().collect();
        column(&rows, &self.header, name)
    }
    /// Parameter `j` of every run as a number.
    pub fn parameter(&self, j: usize) -> Vec<f64> {
        let p = &self.info.plan;
        self.rows
            .iter()
            .map(|r| p.parameters[j].numeric(&p.points[r.index][j]))
            .collect()
    }
}

/// The warning of a study with failed runs: how many of its `runs`, the
/// first of them, and what they leave out (`sobol`: a design whose indices
/// drop the base samples of failed runs). None without failures.
fn failure_warning(failures: &[Failure], runs: usize, sobol: bool) -> Option<String> {
    let f = failures.first()?;
    Some(format!(
        "{} of {runs} runs failed (the first: run {} {}: {}); their rows in runs.csv hold the error and no metrics{}",
        failures.len(),
        f.index,
        f.status,
        f.error,
        if sobol {
            ", and the Sobol' indices leave out the base samples they belong to"
        } else {
            ""
        }
    ))
}

/// Reads a finished study directory (study.json, runs.csv, sensitivity.json).
pub fn load(dir: &Path) -> Result<StudyData, StudyError> {
    let p = dir.join("study.json");
    let text = std::fs::read_to_string(&p).map_err(|e| StudyError::NotAStudy {
        dir: dir.display().to_string(),
        message: format!(
            "{}: {e} (a study is finished by its last run or by `slushsim study merge`)",
            p.display()
        ),
    })?;
    let info: StudyInfo = serde_json::from_str(&text).map_err(|e| io(&p, e))?;
    let head = header(&info.plan);
    let rp = dir.join("runs.csv");
    let text = std::fs::read_to_string(&rp).map_err(|e| io(&rp, e))?;
    let rows = parse_rows(&text, &head, &rp.display().to_string())?;
    let sp = dir.join("sensitivity.json");
    let sensitivity = if info.sensitivity {
        let t = std::fs::read_to_string(&sp).map_err(|e| io(&sp, e))?;
        Some(serde_json::from_str(&t).map_err(|e| io(&sp, e))?)
    } else {
        None
    };
    Ok(StudyData {
        info,
        header: head,
        rows,
        sensitivity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: BTreeMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    /// The Ishigami function's indices at n = 64 are too wide to rank its
    /// parameters (the warning names the widest and the n that would do);
    /// at n = 4096 every interval is within ±0.05 and there is none.
    #[test]
    fn imprecise_sobol_indices_are_warned_about_with_the_n_that_would_do() {
        use crate::study::Saltelli;
        use crate::study::sensitivity::sobol_indices;
        use std::f64::consts::PI;
        let ishigami = |u: &[f64]| {
            let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
            x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
        };
        let params: Vec<String> = ["x1", "x2", "x3"].map(String::from).to_vec();
        let at = |n: usize| {
            let s = Saltelli {
                n,
                k: 3,
                second_order: false,
            };
            let y: Vec<f64> = s.unit_points(1).iter().map(|u| ishigami(u)).collect();
            let m = MetricIndices {
                metric: "y".into(),
                indices: sobol_indices(&s, &y, 200, 0.95, 1),
            };
            (m.clone(), precision_warning(&[m], &params, n, 0.95))
        };
        let (m, w) = at(64);
        let w = w.expect("n = 64 is imprecise");
        let widest = m
            .indices
            .first
            .iter()
            .chain(&m.indices.total)
            .map(|e| 0.5 * (e.high - e.low))
            .fold(0.0, f64::max);
        assert!(widest > PRECISE_HALF_WIDTH, "{m:?}");
        let needed = (64.0 * (widest / 0.05f64).powi(2)).ceil() as usize;
        assert!(
            w.starts_with("the Sobol' indices of 1 of 1 metrics are too imprecise"),
            "{w}"
        );
        assert!(w.contains("n = 64 base samples"), "{w}");
        assert!(
            w.contains(&format!("n = {} would", needed.next_power_of_two())),
            "{w}"
        );
        let (m, w) = at(4096);
        assert_eq!(w, None, "{m:?}");
    }

    /// study.json's wall times: the total and the mean over the runs that
    /// report one (a failed run's empty wall_s is left out), from rows
    /// written by hand (0.5 + 1 + 1.5 + 3 = 6 s over 4 runs: 1.5 s).
    #[test]
    fn the_mean_run_wall_time_is_the_total_over_the_runs_that_have_one() {
        let dir = tempfile::tempdir().unwrap();
        let plan = crate::study::plan_from_text(
            "[run]\nduration = 0.02\noutput_interval = 0.01\n[design]\nkind = \"grid\"\n\
             [[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.32, 0.34, 0.36, 0.38]\n",
            "inline",
            dir.path(),
        )
        .unwrap();
        let head = header(&plan);
        let wall = head.iter().position(|h| h == "wall_s").unwrap();
        let status = head.len() - 2;
        let walls = ["0.5", "1", "", "1.5", "3"];
        let rows: Vec<Row> = walls
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let mut fields = vec![String::new(); head.len()];
                fields[0] = i.to_string();
                fields[1] = format!("{}", 0.3 + 0.02 * i as f64);
                fields[wall] = w.to_string();
                fields[status] = if w.is_empty() { "solver" } else { "ok" }.into();
                Row {
                    index: i,
                    line: csv_line(&fields),
                    fields,
                }
            })
            .collect();
        let out = dir.path().join("s");
        std::fs::create_dir_all(&out).unwrap();
        let refs: Vec<&Row> = rows.iter().rev().collect();
        let info = finish(&plan, &out, &refs, 7.0, None).unwrap();
        assert_eq!((info.ok, info.failed), (4, 1));
        assert_eq!(info.run_wall_total_s, 6.0);
        assert_eq!(info.run_wall_mean_s, 1.5);
        assert_eq!(info.wall_s, 7.0);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap())
                .unwrap();
        assert_eq!(json["run_wall_mean_s"], 1.5);
    }

    /// The missing points by shard, at most 10 indices a shard and the
    /// count of the rest.
    #[test]
    fn missing_points_are_listed_by_shard_ten_at_most() {
        assert_eq!(
            missing_listing(&[2, 6, 3], 4),
            "shard 2/4: 2, 6; shard 3/4: 3"
        );
        let ten: Vec<usize> = (0..10).map(|i| 1 + 3 * i).collect();
        assert_eq!(
            missing_listing(&ten, 3),
            "shard 1/3: 1, 4, 7, 10, 13, 16, 19, 22, 25, 28"
        );
        let twelve: Vec<usize> = (0..12).map(|i| 3 * i).collect();
        assert_eq!(
            missing_listing(&twelve, 3),
            "shard 0/3: 0, 3, 6, 9, 12, 15, 18, 21, 24, 27 and 2 more"
        );
        let eleven: Vec<usize> = (0..11).collect();
        assert_eq!(
            missing_listing(&eleven, 1),
            "shard 0/1: 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 and 1 more"
        );
    }

    #[test]
    fn shards_come_from_slurm_or_kubernetes() {
        let s = shard_from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ]),
            None,
        );
        assert_eq!(s.unwrap(), Some(Shard { k: 2, n: 4 }));
        let s = shard_from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
            ]),
            None,
        );
        assert_eq!(s.unwrap(), Some(Shard { k: 3, n: 4 }));
        let s = shard_from_env(env(&[("JOB_COMPLETION_INDEX", "1")]), Some(3));
        assert_eq!(s.unwrap(), Some(Shard { k: 1, n: 3 }));
        let e = shard_from_env(env(&[("JOB_COMPLETION_INDEX", "1")]), None).unwrap_err();
        assert!(e.to_string().contains("the number of shards N"), "{e}");
        let e = shard_from_env(env(&[("JOB_COMPLETION_INDEX", "5")]), Some(3)).unwrap_err();
        assert!(e.to_string().contains("5 of 3"), "{e}");
        assert_eq!(shard_from_env(env(&[]), None).unwrap(), None);
    }
}
