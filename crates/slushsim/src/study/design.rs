//! Designs: the list of parameter points a study runs, each keyed by its
//! index. `grid` is the full factorial (first parameter slowest); `lhs` a
//! Latin hypercube (one stratum per point in every dimension, jittered);
//! `sobol` Saltelli's scheme (Saltelli 2002, 2010) on an Owen-scrambled
//! Sobol' sequence (Burley 2020, crate `sobol_burley`); `list` the rows of a
//! CSV file.
//!
//! Saltelli layout: for k parameters the sequence has 2k dimensions, the
//! first k are matrix A, the last k matrix B. Base sample i gives the
//! k + 2 (or 2k + 2 with second order) rows i·(k+2) + …: A_i, then
//! AB_i^(j) (A_i with column j from B_i) for j = 1..k, [then BA_i^(j)],
//! then B_i; the order SALib uses.
//!
//! ## References
//! - A. Saltelli et al., Variance based sensitivity analysis of model output,
//!   Comput. Phys. Commun. 181 (2010) 259–270.
//! - B. Burley, Practical hash-based Owen scrambling, JCGT 9(4) (2020).

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::StudyError;
use super::params::{Domain, Parameter, resolve};
use super::plan::{AnalysisSpec, DesignKind, DesignSpec, KeepSpec, StudyFile};
use crate::scenario::{Scenario, ScenarioError};

/// Largest design (points), a guard against a typing slip in a grid.
pub(crate) const MAX_POINTS: usize = 10_000_000;

/// A study ready to run: every point known, keyed by its index.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    /// The version of slushsim that planned the study.
    pub slushsim_version: String,
    /// The study file it came from.
    pub source: String,
    /// The base scenario every point starts from.
    pub base: Scenario,
    /// The checked parameters, in design order.
    pub parameters: Vec<Parameter>,
    /// `[design]` as written.
    pub design: DesignSpec,
    /// Saltelli layout of a sobol design.
    pub saltelli: Option<Saltelli>,
    /// Which runs keep their full outputs.
    pub keep: Keep,
    /// `[analysis]` options.
    pub analysis: AnalysisSpec,
    /// Layers of the heat columns (the most any point has).
    pub layers: usize,
    /// Parameter values of each point, in parameter order.
    pub points: Vec<Vec<toml::Value>>,
    /// What each point runs (default: the continuous run; a plan.json
    /// without the key is one).
    #[serde(default)]
    pub runner: super::steady::Runner,
}

/// Which runs keep their full outputs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// No run keeps its full outputs (only the metrics row).
    None,
    /// Every run keeps them (`keep = ["timeseries"]`).
    All,
    /// The runs of these design indices keep them.
    Indices(Vec<usize>),
}

impl Keep {
    /// Whether run `i` keeps its full outputs.
    pub fn contains(&self, i: usize) -> bool {
        match self {
            Keep::None => false,
            Keep::All => true,
            Keep::Indices(v) => v.contains(&i),
        }
    }
}

/// Saltelli's sample layout: N base samples of k parameters.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub struct Saltelli {
    /// Base samples N.
    pub n: usize,
    /// Parameters k.
    pub k: usize,
    /// Whether the layout has the BA rows of the second-order indices.
    pub second_order: bool,
}

impl Saltelli {
    /// Rows per base sample.
    pub(crate) fn stride(&self) -> usize {
        if self.second_order {
            2 * self.k + 2
        } else {
            self.k + 2
        }
    }
    /// Rows of the whole design, N · stride.
    pub fn runs(&self) -> usize {
        self.n * self.stride()
    }
    /// Row of A_i, AB_i^(j), BA_i^(j), B_i.
    pub fn a(&self, i: usize) -> usize {
        i * self.stride()
    }
    /// Row of AB_i^(j): A_i with column j from B_i.
    pub(crate) fn ab(&self, i: usize, j: usize) -> usize {
        i * self.stride() + 1 + j
    }
    /// Row of BA_i^(j): B_i with column j from A_i (second order only).
    pub(crate) fn ba(&self, i: usize, j: usize) -> usize {
        i * self.stride() + 1 + self.k + j
    }
    /// Row of B_i.
    pub fn b(&self, i: usize) -> usize {
        i * self.stride() + self.stride() - 1
    }

    /// Unit points of the design (Owen-scrambled Sobol', seed `seed`).
    pub(crate) fn unit_points(&self, seed: u32) -> Vec<Vec<f64>> {
        let k = self.k;
        let mut rows = Vec::with_capacity(self.runs());
        for i in 0..self.n {
            let a: Vec<f64> = (0..k)
                .map(|d| sobol_burley::sample(i as u32, d as u32, seed) as f64)
                .collect();
            let b: Vec<f64> = (0..k)
                .map(|d| sobol_burley::sample(i as u32, (k + d) as u32, seed) as f64)
                .collect();
            rows.push(a.clone());
            for j in 0..k {
                let mut r = a.clone();
                r[j] = b[j];
                rows.push(r);
            }
            if self.second_order {
                for j in 0..k {
                    let mut r = b.clone();
                    r[j] = a[j];
                    rows.push(r);
                }
            }
            rows.push(b);
        }
        rows
    }
}

fn bad(f: &StudyFile, key: &str, message: impl Into<String>) -> StudyError {
    StudyError::Plan {
        file: f.source_name.clone(),
        key: key.to_string(),
        message: message.into(),
    }
}

/// The runs whose outputs a study keeps, from the file's `keep`, for a
/// design of `points` points.
fn keep_of(f: &StudyFile, points: usize) -> Result<Keep, StudyError> {
    Ok(match &f.keep {
        None => Keep::None,
        Some(KeepSpec::Words(w)) if w.iter().all(|w| w == "timeseries") && !w.is_empty() => {
            Keep::All
        }
        Some(KeepSpec::Words(w)) => {
            return Err(bad(
                f,
                "keep",
                format!("{w:?}: expected [\"timeseries\"] or a list of run indices"),
            ));
        }
        Some(KeepSpec::Indices(v)) => {
            if let Some(i) = v.iter().find(|i| **i >= points) {
                return Err(bad(
                    f,
                    "keep",
                    format!("run {i} does not exist; runs are 0 to {}", points - 1),
                ));
            }
            Keep::Indices(v.clone())
        }
    })
}

impl Plan {
    /// Checks a study file and lays out its design.
    pub fn new(f: &StudyFile) -> Result<Plan, StudyError> {
        // a study's runs and metrics are those of the continuous contact;
        // running them instead of the rolling passages asked for would
        // report the wrong mode's numbers
        if f.base.contact.mode == crate::model::ContactMode::Rolling {
            return Err(bad(
                f,
                "contact.mode",
                "\"rolling\": a study runs the continuous contact (the paper's) and reports its metrics; \
                 run a rolling scenario with `slushsim run`, or remove the key (default \"continuous\")",
            ));
        }
        let kind = f.design.kind;
        let (parameters, points, saltelli) = if kind == DesignKind::List {
            if !f.parameters.is_empty() {
                return Err(bad(
                    f,
                    "parameter",
                    "a list design takes its parameters from the header of design.file; remove the [[parameter]] tables",
                ));
            }
            let (p, pts) = list_points(f)?;
            (p, pts, None)
        } else {
            check_design_keys(f)?;
            let mut ps = Vec::new();
            for s in &f.parameters {
                if ps.iter().any(|p: &Parameter| p.key == s.key) {
                    return Err(bad(f, &format!("parameter {}", s.key), "given twice"));
                }
                ps.push(resolve(s, &f.base, kind, &f.source_name)?);
            }
            if ps.is_empty() {
                return Err(bad(
                    f,
                    "parameter",
                    "a study needs at least one [[parameter]]",
                ));
            }
            let (pts, salt) = sampled_points(f, &ps)?;
            (ps, pts, salt)
        };
        if parameters.iter().any(|p| p.key == "contact.mode") {
            return Err(bad(
                f,
                "parameter contact.mode",
                "a study runs the continuous contact (the paper's) in every variant; \
                 contact.mode cannot be a study parameter",
            ));
        }
        let keep = keep_of(f, points.len())?;
        let a = &f.analysis;
        if !(a.confidence > 0.0 && a.confidence < 1.0) || a.bootstrap < 10 {
            return Err(bad(
                f,
                "analysis",
                format!(
                    "confidence = {} must be in (0, 1) and bootstrap = {} at least 10",
                    a.confidence, a.bootstrap
                ),
            ));
        }
        let layers = max_layers(&f.base, &parameters, &points);
        let plan = Plan {
            slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
            source: f.source_name.clone(),
            base: f.base.clone(),
            parameters,
            design: f.design.clone(),
            saltelli,
            keep,
            analysis: f.analysis.clone(),
            layers,
            points,
            runner: super::steady::Runner::Continuous,
        };
        plan.check_a_point_builds()?;
        Ok(plan)
    }

    /// Refuses a plan none of whose points can run: each point's scenario
    /// is invalid before it runs, as when the base scenario has a setting
    /// out of range that no parameter changes (`solver.rtol = 0.5`). Such a
    /// study would otherwise write a rows file of failures and analyses of
    /// nothing, and end as if it had run. The first point that builds ends
    /// the check: for a valid base scenario the first point, one build.
    fn check_a_point_builds(&self) -> Result<(), StudyError> {
        let mut first = None;
        for i in 0..self.len() {
            match self
                .scenario(i)
                .and_then(|sc| sc.build(&format!("run {i}")))
            {
                Ok(_) => return Ok(()),
                Err(e) => {
                    first.get_or_insert(e);
                }
            }
        }
        let Some(e) = first else { return Ok(()) };
        let key = match &e {
            ScenarioError::Invalid { error, .. } => error.key.clone(),
            _ => "design".to_string(),
        };
        let advice = if self.parameters.iter().any(|p| p.key == key) {
            "Give this [[parameter]] values in range"
        } else {
            "Correct the base scenario's setting, or make it a [[parameter]] whose values are valid"
        };
        Err(StudyError::Plan {
            file: self.source.clone(),
            message: format!(
                "none of the {} design points can run; the first: {e}. {advice}",
                self.len()
            ),
            key,
        })
    }

    /// The metric columns of the rows file, with their units: those of
    /// the continuous run ([`super::metrics::metric_names`]) or of a
    /// steady point ([`super::steady::steady_metric_names`]).
    pub fn metric_names(&self) -> Vec<(String, &'static str)> {
        match self.runner {
            super::steady::Runner::Continuous => super::metrics::metric_names(self.layers),
            super::steady::Runner::Steady(_) => super::steady::steady_metric_names(),
        }
    }

    /// Number of design points.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether the plan has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The scenario of point `i`.
    pub fn scenario(&self, i: usize) -> Result<Scenario, crate::scenario::ScenarioError> {
        let values: Vec<(String, toml::Value)> = self
            .parameters
            .iter()
            .zip(&self.points[i])
            .map(|(p, v)| (p.key.clone(), v.clone()))
            .collect();
        self.base.with_values(&values)
    }

    /// Point `i` as numbers (words by their position in `values`).
    pub fn numeric(&self, i: usize) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(&self.points[i])
            .map(|(p, v)| p.numeric(v))
            .collect()
    }

    /// Same study, for a restart check (ignores version and file name).
    pub(crate) fn same_study(&self, other: &Plan) -> bool {
        self.base == other.base
            && self.parameters == other.parameters
            && self.design.kind == other.design.kind
            && self.points == other.points
            && self.keep == other.keep
            && self.runner == other.runner
    }
}

fn check_design_keys(f: &StudyFile) -> Result<(), StudyError> {
    let d = &f.design;
    let need_n = matches!(d.kind, DesignKind::Lhs | DesignKind::Sobol);
    match d.n {
        None if need_n => Err(bad(f, "design.n", "lhs and sobol designs need n")),
        Some(0) => Err(bad(f, "design.n", "n = 0: the design would be empty")),
        Some(_) if !need_n => Err(bad(f, "design.n", "n is for lhs and sobol designs")),
        _ if d.file.is_some() => Err(bad(f, "design.file", "file is for list designs")),
        _ if d.second_order && d.kind != DesignKind::Sobol => Err(bad(
            f,
            "design.second_order",
            "second_order is for sobol designs",
        )),
        _ => Ok(()),
    }
}

fn sampled_points(
    f: &StudyFile,
    ps: &[Parameter],
) -> Result<(Vec<Vec<toml::Value>>, Option<Saltelli>), StudyError> {
    let k = ps.len();
    match f.design.kind {
        DesignKind::Grid => {
            let levels: Vec<Vec<toml::Value>> = ps.iter().map(|p| p.levels()).collect();
            let total = levels
                .iter()
                .try_fold(1usize, |a, l| a.checked_mul(l.len()))
                .filter(|t| *t <= MAX_POINTS)
                .ok_or_else(|| {
                    bad(
                        f,
                        "design",
                        format!("the grid has more than {MAX_POINTS} points"),
                    )
                })?;
            let mut pts = Vec::with_capacity(total);
            for mut r in 0..total {
                let mut row = vec![toml::Value::Integer(0); k];
                for j in (0..k).rev() {
                    let n = levels[j].len();
                    row[j] = levels[j][r % n].clone();
                    r /= n;
                }
                pts.push(row);
            }
            Ok((pts, None))
        }
        DesignKind::Lhs => {
            let n = f.design.n.expect("checked");
            if n > MAX_POINTS {
                return Err(bad(
                    f,
                    "design.n",
                    format!("n must be at most {MAX_POINTS}"),
                ));
            }
            let unit = lhs(n, k, f.design.seed);
            Ok((map_unit(ps, &unit), None))
        }
        DesignKind::Sobol => {
            let n = f.design.n.expect("checked");
            if n > 1 << 16 {
                return Err(bad(
                    f,
                    "design.n",
                    format!("n = {n}: the scrambled Sobol' sequence has at most 65536 points"),
                ));
            }
            if 2 * k > 256 {
                return Err(bad(
                    f,
                    "parameter",
                    "sobol designs take at most 128 parameters",
                ));
            }
            let seed = u32::try_from(f.design.seed).map_err(|_| {
                bad(
                    f,
                    "design.seed",
                    "the Sobol' scrambling seed must be below 2^32",
                )
            })?;
            let s = Saltelli {
                n,
                k,
                second_order: f.design.second_order,
            };
            Ok((map_unit(ps, &s.unit_points(seed)), Some(s)))
        }
        DesignKind::List => unreachable!("handled by the caller"),
    }
}

fn map_unit(ps: &[Parameter], unit: &[Vec<f64>]) -> Vec<Vec<toml::Value>> {
    unit.iter()
        .map(|u| ps.iter().zip(u).map(|(p, &x)| p.at_unit(x)).collect())
        .collect()
}

/// Latin hypercube on [0, 1)^k: in each dimension one point per stratum
/// [m/n, (m+1)/n), strata permuted, jittered uniformly inside (Pcg64, `seed`).
pub fn lhs(n: usize, k: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::seq::SliceRandom;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut pts = vec![vec![0.0; k]; n];
    for j in 0..k {
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(&mut rng);
        for (i, row) in pts.iter_mut().enumerate() {
            let jitter: f64 = rng.random();
            row[j] = (perm[i] as f64 + jitter) / n as f64;
        }
    }
    pts
}

/// The points of a list design: header = key paths, one row per point.
fn list_points(f: &StudyFile) -> Result<(Vec<Parameter>, Vec<Vec<toml::Value>>), StudyError> {
    let Some(file) = &f.design.file else {
        return Err(bad(
            f,
            "design.file",
            "a list design needs file = \"points.csv\"",
        ));
    };
    if f.design.n.is_some() || f.design.second_order {
        return Err(bad(
            f,
            "design",
            "n and second_order are not for list designs",
        ));
    }
    let path = f.dir.join(file);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad(
            f,
            "design.file",
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let keys: Vec<String> = rd
        .headers()
        .map_err(|e| bad(f, "design.file", format!("{}: {e}", path.display())))?
        .iter()
        .map(String::from)
        .collect();
    let integer: Vec<bool> = keys
        .iter()
        .map(|k| matches!(f.base.value_at(k), Some(toml::Value::Integer(_))))
        .collect();
    let mut pts = Vec::new();
    for (r, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| bad(f, "design.file", format!("{}: {e}", path.display())))?;
        let mut row = Vec::with_capacity(keys.len());
        for (j, cell) in rec.iter().enumerate() {
            if cell.is_empty() {
                return Err(bad(
                    f,
                    "design.file",
                    format!("{} line {}: `{}` is empty", path.display(), r + 2, keys[j]),
                ));
            }
            row.push(match cell.parse::<f64>() {
                Ok(x) if integer[j] && x.fract() == 0.0 => toml::Value::Integer(x as i64),
                Ok(x) => toml::Value::Float(x),
                Err(_) => toml::Value::String(cell.to_string()),
            });
        }
        pts.push(row);
    }
    if pts.is_empty() {
        return Err(bad(
            f,
            "design.file",
            format!("{} has no rows", path.display()),
        ));
    }
    let mut ps = Vec::new();
    for (j, key) in keys.iter().enumerate() {
        let mut values: Vec<toml::Value> = Vec::new();
        for row in &pts {
            if !values.contains(&row[j]) {
                values.push(row[j].clone());
            }
        }
        let p = Parameter {
            key: key.clone(),
            domain: Domain::Values { values },
            integer: integer[j],
        };
        f.base
            .with_values(&[(key.clone(), pts[0][j].clone())])
            .map_err(|e| {
                bad(
                    f,
                    &format!("design.file column {key}"),
                    format!("cannot be set in the base scenario: {e}"),
                )
            })?;
        ps.push(p);
    }
    Ok((ps, pts))
}

fn max_layers(base: &Scenario, ps: &[Parameter], pts: &[Vec<toml::Value>]) -> usize {
    let mut n = base.column.layers;
    if let Some(j) = ps.iter().position(|p| p.key == "column.layers") {
        for row in pts {
            if let toml::Value::Integer(v) = row[j] {
                n = n.max(v.clamp(0, 10_000) as usize);
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lhs_puts_one_point_in_every_stratum() {
        let p = lhs(50, 3, 7);
        for j in 0..3 {
            let mut seen = [false; 50];
            for row in &p {
                seen[(row[j] * 50.0) as usize] = true;
            }
            assert!(seen.iter().all(|s| *s), "dimension {j}");
        }
        assert_eq!(p, lhs(50, 3, 7));
        assert_ne!(p, lhs(50, 3, 8));
    }

    /// Spearman's rank correlation of two samples without ties.
    fn rank_correlation(x: &[f64], y: &[f64]) -> f64 {
        let ranks = |v: &[f64]| {
            let mut idx: Vec<usize> = (0..v.len()).collect();
            idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
            let mut r = vec![0.0; v.len()];
            for (rank, &i) in idx.iter().enumerate() {
                r[i] = rank as f64;
            }
            r
        };
        let (rx, ry) = (ranks(x), ranks(y));
        let n = x.len() as f64;
        let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b) * (a - b)).sum();
        1.0 - 6.0 * d2 / (n * (n * n - 1.0))
    }

    /// Every dimension of a Latin hypercube holds exactly one point in each
    /// of its n strata [m/n, (m+1)/n), and the dimensions are drawn
    /// independently: not permutations of one another (one permutation
    /// shared by all dimensions would pass the strata and give a rank
    /// correlation of 1). Under independence Spearman's ρ of n points has
    /// a standard deviation 1/√(n − 1); the bound is four of them (a chance
    /// exceedance in one of the 10 or 28 pairs has probability below 1e-3).
    #[test]
    fn every_lhs_dimension_fills_its_strata_once_and_the_dimensions_are_independent() {
        for (n, k, seed) in [(1, 2, 1), (2, 3, 1), (7, 4, 3), (64, 8, 1), (256, 5, 11)] {
            let p = lhs(n, k, seed);
            assert_eq!(p.len(), n);
            for j in 0..k {
                let mut count = vec![0usize; n];
                for row in &p {
                    assert!((0.0..1.0).contains(&row[j]), "n {n}: {}", row[j]);
                    count[(row[j] * n as f64) as usize] += 1;
                }
                assert!(
                    count.iter().all(|c| *c == 1),
                    "n {n}, dimension {j}: points per stratum {count:?}"
                );
            }
            if n >= 64 {
                let bound = 4.0 / (n as f64 - 1.0).sqrt();
                for j in 0..k {
                    for l in j + 1..k {
                        let x: Vec<f64> = p.iter().map(|r| r[j]).collect();
                        let y: Vec<f64> = p.iter().map(|r| r[l]).collect();
                        let rho = rank_correlation(&x, &y);
                        assert!(
                            rho.abs() < bound,
                            "n {n}: dimensions {j} and {l} have rank correlation {rho:.3} (bound {bound:.3})"
                        );
                    }
                }
            }
        }
        // the check itself: identical ranks give 1, reversed −1
        let x: Vec<f64> = (0..64).map(|i| i as f64).collect();
        let rev: Vec<f64> = x.iter().rev().copied().collect();
        assert_eq!(rank_correlation(&x, &x), 1.0);
        assert_eq!(rank_correlation(&x, &rev), -1.0);
    }

    #[test]
    fn saltelli_rows_share_columns_with_a_and_b() {
        let s = Saltelli {
            n: 8,
            k: 3,
            second_order: true,
        };
        let u = s.unit_points(0);
        assert_eq!(u.len(), s.runs());
        for i in 0..8 {
            let (a, b) = (&u[s.a(i)], &u[s.b(i)]);
            for j in 0..3 {
                for c in 0..3 {
                    let want = if c == j { b[c] } else { a[c] };
                    assert_eq!(u[s.ab(i, j)][c], want);
                    let want = if c == j { a[c] } else { b[c] };
                    assert_eq!(u[s.ba(i, j)][c], want);
                }
            }
        }
    }

    fn study(text: &str, dir: &std::path::Path) -> Result<Plan, StudyError> {
        Plan::new(&super::super::plan::parse_study(text, "s.toml", dir)?)
    }

    #[test]
    fn a_list_design_takes_keys_from_the_header_and_types_from_the_scenario() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("p.csv"),
            "column.layers, layer_damping.reference,friction.mu_v0\n6,drum,0.3\n12,ground,0.35\n6,ground,0.3\n",
        )
        .unwrap();
        let p = study("[design]\nkind = \"list\"\nfile = \"p.csv\"\n", dir.path()).unwrap();
        assert_eq!(p.len(), 3);
        let keys: Vec<&str> = p.parameters.iter().map(|q| q.key.as_str()).collect();
        assert_eq!(
            keys,
            ["column.layers", "layer_damping.reference", "friction.mu_v0"]
        );
        assert_eq!(p.points[1][0], toml::Value::Integer(12));
        assert_eq!(p.points[1][1], toml::Value::String("ground".into()));
        assert_eq!(p.numeric(1), vec![12.0, 1.0, 0.35]);
        assert_eq!(p.layers, 12);
        let sc = p.scenario(1).unwrap();
        assert_eq!((sc.column.layers, sc.friction.mu_v0), (12, 0.35));
        std::fs::write(dir.path().join("q.csv"), "friction.mu_v0\n0.3\n\n,\n").unwrap();
        let e = study("[design]\nkind = \"list\"\nfile = \"q.csv\"\n", dir.path());
        assert!(e.is_err());
        std::fs::write(dir.path().join("r.csv"), "friction.nosuch\n0.3\n").unwrap();
        let e = study("[design]\nkind = \"list\"\nfile = \"r.csv\"\n", dir.path())
            .unwrap_err()
            .to_string();
        assert!(e.contains("friction.nosuch"), "{e}");
    }

    /// A study runs the continuous contact; a rolling base scenario is
    /// refused by name, not run as the continuous contact.
    #[test]
    fn rolling_contact_is_refused_in_the_base_and_as_a_parameter() {
        let grid = "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.35]\n";
        let e = study(
            &format!("[contact]\nmode = \"rolling\"\n{grid}"),
            std::path::Path::new(""),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with(
                "study s.toml: contact.mode: \"rolling\": a study runs the continuous contact"
            ),
            "{e}"
        );
        assert!(
            e.contains("run a rolling scenario with `slushsim run`"),
            "{e}"
        );
        let p = study(
            &format!("[contact]\nmode = \"continuous\"\n{grid}"),
            std::path::Path::new(""),
        )
        .unwrap();
        assert_eq!(p.len(), 2);
        // nor can a variant switch it on, in a list or a grid
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("p.csv"),
            "contact.mode\nrolling\ncontinuous\n",
        )
        .unwrap();
        for text in [
            "[design]\nkind = \"list\"\nfile = \"p.csv\"\n",
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"contact.mode\"\nvalues = [\"rolling\", \"continuous\"]\n",
        ] {
            let e = study(text, dir.path()).unwrap_err().to_string();
            assert!(
                e.starts_with(
                    "study s.toml: parameter contact.mode: a study runs the continuous contact"
                ),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn a_grid_is_the_full_factorial_first_parameter_slowest() {
        let p = study(
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"viscosity.mu0\"\nfrom = 10.0\nto = 1000.0\nsteps = 3\nspacing = \"log\"\n[[parameter]]\nkey = \"column.layers\"\nvalues = [3, 9]\n",
            std::path::Path::new(""),
        )
        .unwrap();
        let got: Vec<Vec<f64>> = (0..p.len()).map(|i| p.numeric(i)).collect();
        let mid = (10f64.ln() + 0.5 * (1000f64.ln() - 10f64.ln())).exp();
        assert_eq!(
            got,
            vec![
                vec![10.0, 3.0],
                vec![10.0, 9.0],
                vec![mid, 3.0],
                vec![mid, 9.0],
                vec![1000.0, 3.0],
                vec![1000.0, 9.0]
            ]
        );
        assert!((mid - 100.0).abs() < 1e-9);
    }

    #[test]
    fn scrambled_sobol_first_points_are_stratified() {
        // The first 2^m points of a (scrambled) Sobol' sequence put one point
        // in each interval [l/2^m, (l+1)/2^m) of every dimension.
        for d in 0..8 {
            let mut seen = [false; 64];
            for i in 0..64 {
                let x = sobol_burley::sample(i, d, 3) as f64;
                seen[(x * 64.0) as usize] = true;
            }
            assert!(seen.iter().all(|s| *s), "dimension {d}");
        }
    }
}
