//! The virtual tire test (docs/model.md §19): the scenario's tread block on
//! the rolling contact (§17) with slip angle (§18), held at each condition
//! of a matrix of wheel loads × (κ at α = 0, α at κ = 0, κ sweeps at a few
//! α) until its passage means are steady, the block's means scaled to the
//! tire (`F_x = μ̄_x·F_z`, `F_y = μ̄_y·F_z`, `M_z = M̄_z·F_z`), and the MF 6.1
//! tire fitted to them ([`crate::tire::fit_mf61`]: pure longitudinal, pure
//! lateral, aligning moment from the trail, combined slip).
//!
//! The conditions run as the design points of a study ([`plan`],
//! [`crate::study::Runner::Steady`]): in parallel, one row each appended to
//! `DIR/runs.csv` under the study's writer lock, so an interrupted test
//! resumes, and shardable like a study (`shards/K-of-N.csv`, Slurm job
//! arrays, Kubernetes Indexed Jobs; [`merge`] joins the shards). Once every
//! condition is in, [`analyse`] fits the tire and [`output`] renders
//! `tire.tir`, `tire_test.csv`, `tire_test.json`, the figures and
//! `report.html`, each written whole (atomically) after all are rendered.
//!
//! ```no_run
//! use slushsim::scenario::Scenario;
//! use slushsim::study::Quiet;
//! use slushsim::tiretest::{TireTestOptions, TireTestOutcome, run};
//! let sc = Scenario::default();
//! let opts = TireTestOptions::new(std::path::Path::new("tire"));
//! match run(&sc, "reference", &opts, &Quiet).unwrap() {
//!     TireTestOutcome::Complete { result, .. } => println!("{:?}", result.fit.map(|f| f.fitted)),
//!     TireTestOutcome::Shard(_) => unreachable!("no shard was asked for"),
//! }
//! ```

pub mod output;
pub mod plan;
pub mod spec;

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use spec::{Condition, PatchGrowth, SpecError, Sweep, TireTestSpec};

use crate::scenario::{Scenario, ScenarioError};
use crate::study::{self, ExecOutcome, Finished, Plan, Progress, Shard, StudyData, StudyError};
use crate::tire::{FitOptions, Mf61, Mf61Fit, TirePoint, fit_mf61};

/// Why a virtual test could not run.
#[derive(Debug, Error)]
pub enum TireTestError {
    /// The `[tire_test]` matrix is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The study that runs the conditions failed.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The output directory holds another virtual test or study (its `plan.json` differs).
    #[error(
        "{dir} holds another virtual test or study (its plan.json differs from this matrix); use another output directory, or remove {dir} to start over"
    )]
    DifferentTest {
        /// The output directory.
        dir: String,
    },
    /// Drawing the test's figures failed; the drawing's error is the source.
    #[error("cannot draw the tire test's figures: {0}")]
    Figures(#[source] crate::figures::FigureError),
    /// Writing an output file failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

/// A laid-out virtual test: the matrix and the study that runs it.
#[derive(Debug, Clone)]
pub struct TireTestRun {
    /// The scenario's name (messages, the file's header).
    pub name: String,
    /// The test matrix (`[tire_test]`).
    pub spec: TireTestSpec,
    /// One per design point of `plan`, in its order.
    pub conditions: Vec<Condition>,
    /// `FNOMIN`: the scenario's wheel load at t = 0 \[N\].
    pub fnomin: f64,
    /// `UNLOADED_RADIUS`: the dynamic radius at t = 0 \[m\].
    pub radius: f64,
    /// `LONGVL`: the drum speed at t = 0 [m/s].
    pub speed: f64,
    /// The study plan: one design point per condition.
    pub plan: Plan,
    /// The scenario as given.
    pub scenario: Scenario,
}

/// The outcome of one condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionResult {
    /// The condition (load factor, slip, slip angle) that ran.
    #[serde(flatten)]
    pub condition: Condition,
    /// Wheel load F_z = l·FNOMIN \[N\].
    pub fz: f64,
    /// μ̄_x = F_x/F_z of the last passage [-] (NaN if the run failed).
    pub mu_bar_x: f64,
    /// μ̄_y = F_y/F_z [-].
    pub mu_bar_y: f64,
    /// M̄_z = M_z/F_z \[m\].
    pub aligning_moment: f64,
    /// Pneumatic trail −M̄_z/μ̄_y \[m\] (NaN where μ̄_y = 0).
    pub trail: f64,
    /// Passages run [-].
    pub passages: usize,
    /// The last change of the passage means [-].
    pub change: f64,
    /// Whether it was within the tolerance.
    pub steady: bool,
    /// Contact length L_c \[m\].
    pub contact_length: f64,
    /// Why the run failed (`None`: it ran).
    pub error: Option<String>,
}

impl ConditionResult {
    /// Whether the condition ran.
    pub fn ok(&self) -> bool {
        self.error.is_none()
    }
}

/// The virtual test, its fit and why not to trust it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TireTestResult {
    /// The version of slushsim that ran the test.
    pub slushsim_version: String,
    /// The scenario's name.
    pub scenario: String,
    /// The test matrix (`[tire_test]`).
    pub spec: TireTestSpec,
    /// `FNOMIN` \[N\], `UNLOADED_RADIUS` \[m\], `LONGVL` [m/s].
    pub fnomin: f64,
    /// `UNLOADED_RADIUS` \[m\].
    pub radius: f64,
    /// `LONGVL` [m/s].
    pub speed: f64,
    /// The outcome of every condition, in matrix order.
    pub conditions: Vec<ConditionResult>,
    /// The MF 6.1 fit, if it could be made.
    pub fit: Option<Mf61Fit>,
    /// Why it could not.
    pub fit_error: Option<String>,
    /// Why the result should not be trusted (also in the file's first lines).
    pub warnings: Vec<String>,
    /// Conditions that did not settle or failed (the file's cautions).
    pub cautions: Vec<String>,
    /// Runs (conditions) and passages over all of them [-].
    pub runs: usize,
    /// Passages over all conditions [-].
    pub passages: usize,
    /// Sum of the conditions' wall times \[s\].
    pub run_wall_total_s: f64,
}

/// A fit's residual is poor when its RMS exceeds this share of the
/// channel's largest |value| at that load (the 2 % of the measured fit's
/// rule, docs/decisions.md).
pub(crate) const POOR_FIT: f64 = 0.02;

/// How to run.
#[derive(Debug, Clone)]
pub struct TireTestOptions<'a> {
    /// The test's directory (a study directory plus the outputs).
    pub out: &'a Path,
    /// Only this shard (default: every condition).
    pub shard: Option<Shard>,
    /// Worker threads (default: one per core).
    pub threads: Option<usize>,
    /// Draw the figures (and embed them in the report).
    pub figures: bool,
    /// A tire file to compare with: its label and tire.
    pub compare: Option<(&'a str, &'a Mf61)>,
}

impl<'a> TireTestOptions<'a> {
    /// Every condition into `out`, one thread per core, with figures.
    pub fn new(out: &'a Path) -> Self {
        TireTestOptions {
            out,
            shard: None,
            threads: None,
            figures: true,
            compare: None,
        }
    }
}

/// How a [`run`] or [`merge`] ended.
#[derive(Debug, Clone)]
pub enum TireTestOutcome {
    /// One shard ran; [`merge`] finishes the test once every shard is done.
    Shard(ExecOutcome),
    /// Every condition is in: the fit and the files written.
    Complete {
        /// The outcome of this process's shard, if it ran one (`None` for a merge).
        outcome: Option<ExecOutcome>,
        /// The test's result, as `tire_test.json` holds it.
        result: Box<TireTestResult>,
        /// The files written, relative to the directory.
        written: Vec<String>,
    },
}

/// The scenario's `[tire_test]` (default: the default matrix).
pub fn spec_of(scenario: &Scenario) -> TireTestSpec {
    scenario.tire_test.clone().unwrap_or_default()
}

/// Runs the virtual test of `scenario` (named `name`) over its
/// `[tire_test]` matrix: the conditions not yet in `opts.out`, then (with
/// every condition in) the fit and the outputs. Nothing is created when the
/// matrix or the scenario is refused.
pub fn run(
    scenario: &Scenario,
    name: &str,
    opts: &TireTestOptions<'_>,
    progress: &dyn Progress,
) -> Result<TireTestOutcome, TireTestError> {
    let t = plan::plan(scenario, &spec_of(scenario), name)?;
    check_dir(&t, opts.out)?;
    let mut w = study::open(&t.plan, opts.out, opts.shard)?;
    study::run_local(&mut w, opts.threads, progress)?;
    match study::complete(&w)? {
        Finished::Shard(o) => Ok(TireTestOutcome::Shard(o)),
        Finished::Complete { outcome, .. } => {
            let d = study::load(opts.out)?;
            let result = analyse(&t, &d);
            let written = output::write(opts.out, &t, &result, opts)?;
            Ok(TireTestOutcome::Complete {
                outcome: Some(outcome),
                result: Box::new(result),
                written,
            })
        }
    }
}

/// Merges the shards of the virtual test of `scenario` in `opts.out`
/// (every condition exactly once), then fits and writes as [`run`] does.
pub fn merge(
    scenario: &Scenario,
    name: &str,
    opts: &TireTestOptions<'_>,
) -> Result<TireTestOutcome, TireTestError> {
    let t = plan::plan(scenario, &spec_of(scenario), name)?;
    check_dir(&t, opts.out)?;
    study::merge(opts.out)?;
    let d = study::load(opts.out)?;
    let result = analyse(&t, &d);
    let written = output::write(opts.out, &t, &result, opts)?;
    Ok(TireTestOutcome::Complete {
        outcome: None,
        result: Box::new(result),
        written,
    })
}

/// Refuses a directory that holds another test's plan (before the study
/// writer's own check, to name the matrix).
fn check_dir(t: &TireTestRun, out: &Path) -> Result<(), TireTestError> {
    let p = out.join("plan.json");
    if let Ok(text) = std::fs::read_to_string(&p) {
        let same = serde_json::from_str::<Plan>(&text).is_ok_and(|old| old.same_study(&t.plan));
        if !same {
            return Err(TireTestError::DifferentTest {
                dir: out.display().to_string(),
            });
        }
    }
    Ok(())
}

/// The conditions' results from a finished study of `t`, the fit and the
/// warnings (no I/O).
pub fn analyse(t: &TireTestRun, d: &StudyData) -> TireTestResult {
    let conditions = condition_results(t, d);
    let ok: Vec<&ConditionResult> = conditions.iter().filter(|c| c.ok()).collect();
    let points: Vec<TirePoint> = ok
        .iter()
        .map(|c| TirePoint {
            fz: c.fz,
            kappa: c.condition.kappa,
            alpha: c.condition.alpha_deg.to_radians(),
            fx: Some(c.mu_bar_x * c.fz),
            fy: Some(c.mu_bar_y * c.fz),
            mz: Some(c.aligning_moment * c.fz),
        })
        .collect();
    let fit = fit_mf61(&points, &FitOptions::new(t.fnomin, t.radius, t.speed));
    let mut warnings = failed_warning(&conditions).into_iter().collect::<Vec<_>>();
    let cautions = unsteady_caution(t, &ok).into_iter().collect();
    let (fit, fit_error) = match fit {
        Ok(mut f) => {
            warnings.extend(f.warnings.iter().cloned());
            let poor = poor_residuals(&f, &points);
            warnings.extend(poor.iter().cloned());
            f.warnings.extend(poor);
            (Some(f), None)
        }
        Err(e) => {
            warnings.push(format!("no MF 6.1 file: {e}"));
            (None, Some(e.to_string()))
        }
    };
    let wall = d
        .column("wall_s")
        .unwrap_or_else(|| vec![f64::NAN; d.rows.len()]);
    TireTestResult {
        slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: t.name.clone(),
        spec: t.spec.clone(),
        fnomin: t.fnomin,
        radius: t.radius,
        speed: t.speed,
        runs: conditions.len(),
        passages: conditions.iter().map(|c| c.passages).sum(),
        run_wall_total_s: wall.iter().filter(|w| w.is_finite()).sum(),
        conditions,
        fit,
        fit_error,
        warnings,
        cautions,
    }
}

/// Each condition's result from the rows of the finished study.
fn condition_results(t: &TireTestRun, d: &StudyData) -> Vec<ConditionResult> {
    let col = |n: &str| d.column(n).unwrap_or_else(|| vec![f64::NAN; d.rows.len()]);
    let (mx, my, mz, tr) = (
        col("mu_bar_x"),
        col("mu_bar_y"),
        col("aligning_moment"),
        col("trail"),
    );
    let (np, ch, st, lc) = (
        col("passages"),
        col("change"),
        col("steady"),
        col("contact_length"),
    );
    let status = d.header.len() - 2;
    let mut conditions = Vec::with_capacity(t.conditions.len());
    for (k, r) in d.rows.iter().enumerate() {
        let c = t.conditions[r.index];
        let error = (r.fields[status] != "ok")
            .then(|| format!("{}: {}", r.fields[status], r.fields[status + 1]));
        conditions.push(ConditionResult {
            condition: c,
            fz: c.load_factor * t.fnomin,
            mu_bar_x: mx[k],
            mu_bar_y: my[k],
            aligning_moment: mz[k],
            trail: tr[k],
            passages: if np[k].is_finite() { np[k] as usize } else { 0 },
            change: ch[k],
            steady: st[k] == 1.0,
            contact_length: lc[k],
            error,
        });
    }
    conditions
}

/// The warning that conditions failed (they are not in the fit), if any did.
fn failed_warning(conditions: &[ConditionResult]) -> Option<String> {
    let failed: Vec<&ConditionResult> = conditions.iter().filter(|c| !c.ok()).collect();
    let first = failed.first()?;
    Some(format!(
        "{} of {} conditions failed and are not in the fit (first: F_z = {} N, kappa = {}, alpha = {} deg: {})",
        failed.len(),
        conditions.len(),
        first.fz,
        first.condition.kappa,
        first.condition.alpha_deg,
        first.error.as_deref().unwrap_or_default()
    ))
}

/// The caution that conditions did not settle (their last passage is
/// used), if any did not.
fn unsteady_caution(t: &TireTestRun, ok: &[&ConditionResult]) -> Option<String> {
    let unsteady: Vec<&&ConditionResult> = ok.iter().filter(|c| !c.steady).collect();
    let worst = unsteady
        .iter()
        .max_by(|a, b| a.change.total_cmp(&b.change))?;
    Some(format!(
        "{} of {} conditions did not settle within {} passages (tolerance {}; largest last change {:.3e} at F_z = {} N, kappa = {}, alpha = {} deg): their last passage is used",
        unsteady.len(),
        ok.len(),
        t.spec.max_passages,
        t.spec.tolerance,
        worst.change,
        worst.fz,
        worst.condition.kappa,
        worst.condition.alpha_deg
    ))
}

/// "poor fit" warnings: a channel at a load whose RMS residual exceeds
/// [`POOR_FIT`] of its largest |value| there.
fn poor_residuals(f: &Mf61Fit, points: &[TirePoint]) -> Vec<String> {
    let mut out = Vec::new();
    for r in &f.residuals {
        let peak = points
            .iter()
            .filter(|p| (p.fz - r.fz).abs() <= 1e-6 * r.fz)
            .filter_map(|p| match r.channel {
                crate::tire::Channel::Fx => p.fx,
                crate::tire::Channel::Fy => p.fy,
                crate::tire::Channel::Mz => p.mz,
            })
            .fold(0.0f64, |a, v| a.max(v.abs()));
        if peak > 0.0 && r.rms > POOR_FIT * peak {
            out.push(format!(
                "poor fit: {} at F_z = {:.1} N: the RMS residual {:.4e} {} is {:.1} % of the data's largest |{}| {:.4e} {}",
                r.channel.name(),
                r.fz,
                r.rms,
                r.channel.unit(),
                100.0 * r.rms / peak,
                r.channel.name(),
                peak,
                r.channel.unit()
            ));
        }
    }
    out
}
