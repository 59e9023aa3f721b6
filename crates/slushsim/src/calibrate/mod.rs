//! Calibration: the model parameters that make the model reproduce a drum
//! test, how well the test determines them, and which of them it cannot
//! tell apart.
//!
//! Entry: [`calibrate`] with a scenario (the parameters not fitted and the
//! model options), a [`Measurement`] that drives the model as `run --drive`
//! does ([`Scenario::with_measured_drive`]), and [`CalibrationOptions`] (the
//! free parameters with bounds, start and scale; the compared quantity; the
//! time window; the number of starts). Result: [`Calibration`].
//!
//! - Objective ([`objective`]): weighted least squares of the model's force
//!   coefficient `F_T/F_n` against the measured `μ_x = F_x/F_z` at every
//!   sample of the window (MODEL.md sections 7, 10).
//! - Method: the bounded Levenberg–Marquardt of [`crate::lsq`] in unit-box
//!   coordinates, with a forward-difference Jacobian whose columns (one
//!   model run each) run in parallel; several starts, the first at the
//!   given start values and the others on a seeded Latin hypercube.
//! - Uncertainty ([`stats`]): linearised standard errors, 95 % intervals,
//!   correlations and the singular values of the column-normalised
//!   Jacobian; profile-likelihood intervals on request ([`profile`]).

pub mod bootstrap;
mod multistart;
pub mod objective;
pub mod profile;
pub mod report;
mod setup;
pub mod spec;
pub mod stats;

use std::sync::atomic::Ordering;
use std::time::Instant;

use rayon::prelude::*;

pub use multistart::latin_hypercube;
use multistart::{final_jacobian, group_minima, run_start};
use serde::{Deserialize, Serialize};
use setup::{check_options, objective};
use thiserror::Error;

use crate::lsq::{self, Stop};
use crate::measure::{AnalysisError, Measurement};
use crate::scenario::Scenario;
pub use spec::{FitParameter, Scale, parse_fit_list};

/// The model quantity compared with the measurement (default: by the
/// scenario's `contact.mode`, see [`CalibrationOptions::compared_for`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Compared {
    /// The model's `F_T/F_n` at each sample time against the measured
    /// `μ_x = F_x/F_z` of that sample (default).
    #[default]
    ForceCoefficient,
    /// The rolling contact's mean force coefficient per passage `μ̄_k`
    /// (MODEL.md section 17, [`crate::rolling`]) against the mean of the
    /// measured μ_x over that passage's contact time `[t_k, t_k + t_c]`:
    /// what a drum measures, the tire's force coefficient over slip.
    MuBar,
}

/// Which measured μ_x is the target.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// The raw samples (default): their noise is independent from sample to
    /// sample, which the standard errors assume.
    #[default]
    Raw,
    /// The low-pass filtered samples (needs a cut-off): smoother, but the
    /// filtered noise is correlated, so the intervals come out too narrow.
    Filtered,
}

/// Weights of the residuals.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// Every sample alike (default).
    #[default]
    Uniform,
    /// `w_k = F_z,k / mean(F_z)`: μ_x's noise from the F_x channel is
    /// `σ_Fx/F_z`, so samples at a higher load are more precise.
    Load,
}

/// What to fit and how: the `[calibration]` section of a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationOptions {
    /// The free parameters (`[[calibration.parameters]]`).
    pub parameters: Vec<FitParameter>,
    /// Number of starts: the given start values and `starts − 1` Latin-hypercube points (default: 4).
    pub starts: usize,
    /// Seed of the Latin hypercube (default: 1).
    pub seed: u64,
    /// Compared time window [t_start, t_end] \[s\] of model time (0 = the first sample)
    /// (default: [`SETTLING_TIME`] to the last sample).
    pub window: Option<[f64; 2]>,
    /// The compared quantity (default: `mu_bar` when `contact.mode = "rolling"`,
    /// else `force_coefficient`).
    pub compared: Option<Compared>,
    pub target: Target,
    pub weighting: Weighting,
    /// Relative tolerance of the model runs inside the fit (default: 1e-7; see docs/decisions.md).
    pub rtol: f64,
    /// Absolute tolerance of the model runs inside the fit (default: 1e-9).
    pub atol: f64,
    /// Forward-difference step in unit-box coordinates, a fraction of each parameter's range (default: 1e-3).
    pub fd_step: f64,
    /// Levenberg–Marquardt iterations per start (default: 30).
    pub max_iterations: usize,
    /// Also compute profile-likelihood intervals (default: false).
    pub profile: bool,
    /// Replicates of the parametric bootstrap over noise (default: 0, none;
    /// 20 covered the truth in 96.7 % of twin fits, see [`bootstrap`] and the README).
    pub bootstrap: usize,
    /// Warn of a near-singular Jacobian above this condition number (default: 100).
    pub condition_warning: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            parameters: Vec::new(),
            starts: 4,
            seed: 1,
            window: None,
            compared: None,
            target: Target::Raw,
            weighting: Weighting::Uniform,
            rtol: 1e-7,
            atol: 1e-9,
            fd_step: 1e-3,
            max_iterations: 30,
            profile: false,
            bootstrap: 0,
            condition_warning: 100.0,
        }
    }
}

/// Why a calibration could not be made.
#[derive(Debug, Error)]
pub enum CalibrateError {
    #[error("--fit `{text}`: {why}")]
    FitSyntax { text: String, why: String },
    #[error(
        "no parameters to fit: give --fit KEY=LOWER:UPPER or [[calibration.parameters]] in the scenario"
    )]
    NoParameters,
    #[error("calibration parameter {key}: {why}")]
    Parameter { key: String, why: String },
    #[error("calibration option {key} = {value}: {why}")]
    Option {
        key: &'static str,
        value: String,
        why: String,
    },
    #[error(
        "measurement too short: {samples} samples to compare{window}, a fit of {parameters} parameters needs at least {need}"
    )]
    TooShort {
        samples: usize,
        need: usize,
        parameters: usize,
        window: String,
    },
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error("no start could be calibrated: {0}")]
    AllStartsFailed(String),
    #[error("{0}")]
    Compared(String),
    #[error("the fitted scenario cannot be written: {0}")]
    Fitted(String),
}

/// A fitted parameter.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FittedParameter {
    pub key: String,
    pub value: f64,
    /// Linearised standard error (null when the Jacobian is singular).
    pub standard_error: f64,
    /// Linearised 95 % interval.
    pub ci95: [f64; 2],
    /// Profile-likelihood 95 % interval (with `profile`).
    pub profile_ci95: Option<profile::ProfileInterval>,
    /// Parametric-bootstrap 95 % interval (with `bootstrap` > 0).
    pub bootstrap_ci95: Option<bootstrap::BootstrapInterval>,
    pub lower: f64,
    pub upper: f64,
    pub scale: Scale,
    /// "lower" or "upper" when the value sits at a bound.
    pub at_bound: Option<String>,
}

/// One start of the multi-start.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StartResult {
    pub start: Vec<f64>,
    /// Values where it ended (absent if it failed).
    pub end: Option<Vec<f64>>,
    /// Residual RMS at the end (unweighted) [-].
    pub rms: f64,
    /// Weighted sum of squares at the end.
    pub cost: f64,
    pub iterations: usize,
    /// Model runs of this start.
    pub evaluations: usize,
    /// Trial steps rejected because the model run failed there.
    pub failed_trials: usize,
    pub stop: Option<Stop>,
    /// Index into `minima` of the minimum it reached.
    pub minimum: Option<usize>,
    pub error: Option<String>,
}

/// A distinct local minimum reached by one or more starts.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LocalMinimum {
    pub values: Vec<f64>,
    pub rms: f64,
    pub cost: f64,
    /// Indices of the starts that ended here.
    pub starts: Vec<usize>,
}

/// A warning of the calibration, also printed and in the report.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Warning {
    pub kind: WarningKind,
    /// Keys concerned.
    pub parameters: Vec<String>,
    pub message: String,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    AtBound,
    NearSingular,
    Insensitive,
    SeveralMinima,
    StartFailed,
    NotConverged,
    Outliers,
    ProfileOpen,
    ProfileLowerMinimum,
    /// The bootstrap interval is much wider than the linearised one, or
    /// replicates failed.
    Bootstrap,
}

/// The compared samples with the fitted model (for figures).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Model time \[s\].
    pub t: Vec<f64>,
    /// Measured slip S_x [-].
    pub slip: Vec<f64>,
    /// Measured μ_x [-] (the target).
    pub measured: Vec<f64>,
    /// The fitted model's F_T/F_n [-].
    pub fitted: Vec<f64>,
}

/// The result of [`calibrate`] (`calibration.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Calibration {
    pub measurement: String,
    pub synthetic: bool,
    pub compared: Compared,
    pub target: Target,
    pub weighting: Weighting,
    /// Compared window of model time \[s\].
    pub window: [f64; 2],
    pub cutoff_hz: Option<f64>,
    pub samples: usize,
    pub parameters: Vec<FittedParameter>,
    pub correlation: Vec<Vec<f64>>,
    /// Singular values of the column-normalised Jacobian.
    pub singular_values: Vec<f64>,
    pub condition_number: f64,
    /// RMS of F_T/F_n − μ_x over the compared samples [-].
    pub residual_rms: f64,
    /// Weighted residual standard deviation sqrt(S/(n − p)) [-].
    pub residual_sd: f64,
    /// Iterations of the best start.
    pub iterations: usize,
    /// Model runs of the whole calibration (all starts, profiles).
    pub evaluations: usize,
    /// Model runs that failed (trial points rejected).
    pub failed_evaluations: usize,
    pub wall_s: f64,
    /// Index of the best start.
    pub best_start: usize,
    pub starts: Vec<StartResult>,
    pub minima: Vec<LocalMinimum>,
    pub warnings: Vec<Warning>,
    /// Solver tolerances of the runs inside the fit.
    pub rtol: f64,
    pub atol: f64,
    pub fd_step: f64,
    /// Bootstrap replicates asked for (0: none).
    pub bootstrap_replicates: usize,
    /// Bootstrap replicates whose refit failed or did not converge (left out).
    pub bootstrap_failed: usize,
    /// Noise levels estimated from the measurement (with the bootstrap).
    pub noise: Option<bootstrap::NoiseLevels>,
    #[serde(skip)]
    pub series: Series,
    /// The scenario with the fitted values (not driven).
    #[serde(skip)]
    pub fitted: Option<Scenario>,
}

impl CalibrationOptions {
    /// The compared quantity for `scenario`: the option, or by its contact
    /// mode (the rolling contact's μ̄ per passage, else F_T/F_n).
    pub fn compared_for(&self, scenario: &Scenario) -> Compared {
        self.compared.unwrap_or(match scenario.contact.mode {
            crate::model::ContactMode::Rolling => Compared::MuBar,
            crate::model::ContactMode::Continuous => Compared::ForceCoefficient,
        })
    }
}

impl Calibration {
    /// The scenario with the fitted values, ready for `slushsim run`:
    /// without its `[calibration]` section, driven by the same measurement
    /// (its `[measurement] file` made absolute, so the scenario runs from
    /// any directory).
    pub fn fitted_scenario(&self) -> Result<Scenario, CalibrateError> {
        let mut sc = self.fitted.clone().ok_or_else(|| {
            CalibrateError::Fitted("the scenario is invalid at the fitted values".into())
        })?;
        sc.calibration = None;
        if let Some(ms) = sc.measurement.as_mut() {
            let p = std::path::Path::new(&ms.file);
            if let Ok(abs) = std::fs::canonicalize(p) {
                ms.file = abs.display().to_string();
            }
        }
        Ok(sc)
    }

    /// `fitted.toml`: [`Self::fitted_scenario`] as TOML, headed by comments
    /// naming the scenario `name`, the measurement, the residual RMS and
    /// every fitted value with its 95 % interval.
    pub fn fitted_toml(&self, name: &str) -> Result<String, CalibrateError> {
        let sc = self.fitted_scenario()?;
        let mut s = format!(
            "# slushsim calibrate: {name} fitted to {}{} (residual RMS {:.6}).\n# Run it with: slushsim run fitted.toml --out DIR\n",
            self.measurement,
            if self.synthetic { " (SYNTHETIC)" } else { "" },
            self.residual_rms
        );
        for p in &self.parameters {
            let (lo, hi) = match &p.bootstrap_ci95 {
                Some(b) => (b.ci95[0], b.ci95[1]),
                None => (p.ci95[0], p.ci95[1]),
            };
            let kind = if p.bootstrap_ci95.is_some() {
                "bootstrap"
            } else {
                "linearised"
            };
            s.push_str(&format!(
                "# {} = {} (95 % interval {lo} .. {hi}, {kind})\n",
                p.key, p.value
            ));
        }
        s.push('\n');
        s.push_str(&toml::to_string(&sc).map_err(|e| CalibrateError::Fitted(e.to_string()))?);
        Ok(s)
    }
}

/// Model time \[s\] not compared by default at the start of a driven run.
///
/// The run starts from the initial state of MODEL.md section 6 (layers at
/// V_dr(0), sub-block at V_T(0)); with a measured V_T(0) − V_dr(0) of a few
/// mm/s, noise included, the regularised sign function of the contact
/// (ε_v = 1 mm/s) starts saturated, and F_T/F_n jumps to ±μ_f for the first
/// instants (measured on a twin test: a residual of 0.3 at t = 0, where the
/// noise is 0.003, enough to bias every parameter by several standard
/// errors). 10 ms is far longer than that transient (the stick eigenvalue
/// is ≈ −2e7 1/s) and far shorter than a drum test.
pub const SETTLING_TIME: f64 = 0.01;

/// Fits `o.parameters` of `scenario` to the measurement `m`.
pub fn calibrate(
    scenario: &Scenario,
    m: &Measurement,
    o: &CalibrationOptions,
) -> Result<Calibration, CalibrateError> {
    let started = Instant::now();
    check_options(o)?;
    spec::validate(&o.parameters, scenario)?;
    let setup = objective(scenario, m, o)?;
    let obj = &setup.obj;
    let (mut starts, mins) = multistart(obj, o);
    let ends_z: Vec<Option<Vec<f64>>> = mins
        .iter()
        .map(|m| m.as_ref().map(|m| m.x.clone()))
        .collect();
    let minima = group_minima(&mut starts, &ends_z);
    let Some(best) = minima.first().map(|m| m.starts[0]) else {
        return Err(all_failed(&starts));
    };
    let coarse = mins[best].as_ref().expect("best start ended");
    let bm = final_jacobian(obj, coarse);
    let values = obj.values(&bm.x);
    let unc = stats::uncertainty(&o.parameters, &values, &bm.residuals, &bm.jacobian);
    let mut parameters = fitted_parameters(o, &values, &unc, &bm.x);
    let n = setup.samples.times.len();
    let mut warnings = warnings::collect(o, &parameters, &starts, &minima, &unc, &bm.jacobian, n);
    warnings.extend(warnings::outliers(
        &setup.samples.times,
        &bm.residuals,
        &setup.samples.weights,
        unc.s,
    ));
    if o.profile {
        add_profiles(obj, coarse, &unc, o, &mut parameters, &mut warnings);
    }
    let s = &setup.samples;
    let fitted_mu: Vec<f64> = bm
        .residuals
        .iter()
        .zip(&s.weights)
        .zip(&s.target)
        .map(|((r, w), t)| r / w + t)
        .collect();
    let boot = (o.bootstrap > 0).then(|| {
        let f = bootstrap::Fitted {
            z: &bm.x,
            mu: &fitted_mu,
            parameters: &parameters,
            t: stats::t_quantile_975((n - o.parameters.len()) as f64),
        };
        let b = bootstrap::bootstrap(scenario, m, o, &setup, &f);
        add_bootstrap(&b, o, &mut parameters, &mut warnings);
        b
    });
    let rms = starts[best].rms;
    let fitted = spec::with_params(scenario, &o.parameters, &values).ok();
    Ok(Calibration {
        measurement: m.source.clone(),
        synthetic: m.synthetic,
        compared: obj.compared,
        target: o.target,
        weighting: o.weighting,
        window: s.window,
        cutoff_hz: setup.cutoff_hz,
        samples: n,
        parameters,
        correlation: unc.correlation.clone(),
        singular_values: unc.singular_values.clone(),
        condition_number: unc.condition_number,
        residual_rms: rms,
        residual_sd: unc.s,
        iterations: bm.iterations,
        evaluations: obj.evaluations.load(Ordering::Relaxed)
            + bm.iterations_fine
            + boot.as_ref().map_or(0, |b| b.evaluations),
        failed_evaluations: obj.failures.load(Ordering::Relaxed),
        wall_s: started.elapsed().as_secs_f64(),
        best_start: best,
        starts,
        minima,
        warnings,
        rtol: obj.base.solver.rtol(),
        atol: obj.base.solver.atol(),
        fd_step: o.fd_step,
        bootstrap_replicates: o.bootstrap,
        bootstrap_failed: boot.as_ref().map_or(0, |b| b.failed),
        noise: boot.as_ref().map(|b| b.noise),
        series: Series {
            t: s.times.clone(),
            slip: s.slip.clone(),
            measured: s.target.clone(),
            fitted: fitted_mu,
        },
        fitted,
    })
}

/// Every start, in parallel: the given start values, then `starts − 1`
/// Latin-hypercube points.
fn multistart(
    obj: &objective::Objective,
    o: &CalibrationOptions,
) -> (Vec<StartResult>, Vec<Option<lsq::Minimum>>) {
    let p = o.parameters.len();
    let mut z0s = vec![
        o.parameters
            .iter()
            .map(|q| q.to_unit(q.start_value()))
            .collect::<Vec<f64>>(),
    ];
    z0s.extend(latin_hypercube(o.starts - 1, p, o.seed));
    z0s.par_iter().map(|z0| run_start(obj, z0, o)).unzip()
}

fn all_failed(starts: &[StartResult]) -> CalibrateError {
    let msgs: Vec<String> = starts
        .iter()
        .enumerate()
        .map(|(i, s)| format!("start {i}: {}", s.error.as_deref().unwrap_or("?")))
        .collect();
    CalibrateError::AllStartsFailed(msgs.join("; "))
}

/// The fitted parameters with their linearised uncertainty (`z`: the
/// optimum in unit-box coordinates).
fn fitted_parameters(
    o: &CalibrationOptions,
    values: &[f64],
    unc: &stats::Uncertainty,
    z: &[f64],
) -> Vec<FittedParameter> {
    o.parameters
        .iter()
        .enumerate()
        .map(|(k, q)| FittedParameter {
            key: q.key.clone(),
            value: values[k],
            standard_error: unc.per_parameter[k].standard_error,
            ci95: unc.per_parameter[k].ci95,
            profile_ci95: None,
            bootstrap_ci95: None,
            lower: q.lower,
            upper: q.upper,
            scale: q.scale,
            at_bound: if z[k] <= 1e-6 {
                Some("lower".into())
            } else if z[k] >= 1.0 - 1e-6 {
                Some("upper".into())
            } else {
                None
            },
        })
        .collect()
}

/// The bootstrap intervals into the parameters, with their warnings.
fn add_bootstrap(
    b: &bootstrap::Bootstrap,
    o: &CalibrationOptions,
    parameters: &mut [FittedParameter],
    warnings: &mut Vec<Warning>,
) {
    for (p, bi) in parameters.iter_mut().zip(&b.intervals) {
        p.bootstrap_ci95 = Some(bi.clone());
    }
    warnings.extend(warnings::bootstrap(parameters, b.failed, o.bootstrap));
}

/// Profile-likelihood intervals of every parameter, with their warnings.
fn add_profiles(
    obj: &objective::Objective,
    coarse: &lsq::Minimum,
    unc: &stats::Uncertainty,
    o: &CalibrationOptions,
    parameters: &mut [FittedParameter],
    warnings: &mut Vec<Warning>,
) {
    let prof = profile::profile_all(obj, coarse, unc, o);
    for (k, pi) in prof.into_iter().enumerate() {
        warnings.extend(warnings::profile(&parameters[k], &pi));
        warnings.extend(warnings::lower_minimum(
            &parameters[k].key,
            &pi,
            coarse.cost,
        ));
        parameters[k].profile_ci95 = Some(pi);
    }
}

mod warnings;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_has_one_point_per_stratum_and_is_seeded() {
        let pts = latin_hypercube(5, 3, 7);
        for d in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[d] * 5.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, vec![0, 1, 2, 3, 4]);
        }
        assert_eq!(pts, latin_hypercube(5, 3, 7));
        assert_ne!(pts, latin_hypercube(5, 3, 8));
    }
}
