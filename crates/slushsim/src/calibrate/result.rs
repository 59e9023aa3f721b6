//! The result of a calibration (`calibration.json`) and the fitted scenario
//! it makes.

use serde::{Deserialize, Serialize};

use super::error::CalibrateError;
use super::options::{Compared, Target, Weighting};
use super::spec::Scale;
use super::{bootstrap, profile};
use crate::lsq::Stop;
use crate::measure::condition::DriveReport;
use crate::scenario::Scenario;

/// A fitted parameter.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FittedParameter {
    /// Scenario key path of the parameter, e.g. `friction.mu_v0`.
    pub key: String,
    /// The fitted value, in the key's unit.
    pub value: f64,
    /// Standard error [unit of the parameter]: the measurement noise and
    /// the drive's uncertainty together (NaN when the Jacobian is singular).
    pub standard_error: f64,
    /// The part of the measurement noise alone (the plain linearised one).
    pub standard_error_noise: f64,
    /// The part of the drive's uncertainty (0 without drive draws).
    pub standard_error_drive: f64,
    /// 95 % interval: `u ± t·se(u)` (u the value or its logarithm), cut at
    /// the bounds (see `clipped`).
    pub ci95: [f64; 2],
    /// `lower`, `upper` or `both` where the interval was cut at a bound.
    pub clipped: Option<String>,
    /// Whether the test determines the parameter: a finite standard error
    /// and a 95 % interval narrower than half the bounds' range.
    pub determined: bool,
    /// Profile-likelihood 95 % interval (with `profile`).
    pub profile_ci95: Option<profile::ProfileInterval>,
    /// Parametric-bootstrap 95 % interval (with `bootstrap` > 0).
    pub bootstrap_ci95: Option<bootstrap::BootstrapInterval>,
    /// Lower bound of the search, in the key's unit.
    pub lower: f64,
    /// Upper bound of the search, in the key's unit.
    pub upper: f64,
    /// Whether it was searched in the value or in its logarithm.
    pub scale: Scale,
    /// "lower" or "upper" when the value sits at a bound.
    pub at_bound: Option<String>,
}

/// One local refinement (Levenberg–Marquardt from a point of the global phase).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StartResult {
    /// Values where the refinement started, one per parameter (in the keys' units).
    pub start: Vec<f64>,
    /// Values where it ended (absent if it failed).
    pub end: Option<Vec<f64>>,
    /// RMS of the compared residuals at the end, `√(S/n)` (weighted, in
    /// the compared bandwidth) [-].
    pub rms: f64,
    /// Weighted sum of squares at the end.
    pub cost: f64,
    /// Levenberg–Marquardt iterations made.
    pub iterations: usize,
    /// Model runs of this start.
    pub evaluations: usize,
    /// Trial steps rejected because the model run failed there.
    pub failed_trials: usize,
    /// Why the refinement stopped (absent if it failed).
    pub stop: Option<Stop>,
    /// Index into `minima` of the minimum it reached.
    pub minimum: Option<usize>,
    /// It stopped where it started (no accepted step): not a minimum.
    #[serde(default)]
    pub stalled: bool,
    /// Why the refinement failed (absent if it ended).
    pub error: Option<String>,
}

/// A distinct local minimum reached by one or more starts.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LocalMinimum {
    /// The parameter values at the minimum, one per parameter (in the keys' units).
    pub values: Vec<f64>,
    /// RMS of the compared residuals, as [`StartResult::rms`] [-].
    pub rms: f64,
    /// Weighted sum of squares S of the compared residuals there [-].
    pub cost: f64,
    /// Indices of the starts that ended here.
    pub starts: Vec<usize>,
    /// `(S − S_best)/s²` [-]: above χ²_p(0.95) it is significantly worse
    /// than the best.
    #[serde(default)]
    pub delta_chi2: f64,
}

/// A point of the global phase.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DesignPoint {
    /// The parameter values of the point, one per parameter (in the keys' units).
    pub values: Vec<f64>,
    /// Residual RMS there (unweighted; NaN where the model failed) [-].
    pub rms: f64,
}

/// How the drive's uncertainty weighted the samples.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct DriveWeights {
    /// Drive draws run (at the optimum of the first local phase).
    pub draws: usize,
    /// Draws whose model run failed (left out).
    pub failed: usize,
    /// Samples whose weight the drive's uncertainty took below 0.5.
    pub downweighted: usize,
    /// The smallest weight [-].
    pub min_weight: f64,
    /// The span of model time \[s\] of the down-weighted samples.
    pub span: Option<[f64; 2]>,
    /// RMS over the samples of the drive's effect on the compared
    /// quantity, sqrt(mean σ_d,k²) [-].
    pub rms_effect: f64,
}

/// A warning of the calibration, also printed and in the report.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Warning {
    /// What the warning is about.
    pub kind: WarningKind,
    /// Keys concerned.
    pub parameters: Vec<String>,
    /// The warning as printed, with the numbers and the advice.
    pub message: String,
}

/// The kind of a calibration [`Warning`] (the `kind` field of `calibration.json`, in snake_case).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// A fitted value sits at one of its bounds: the optimum may lie outside them.
    AtBound,
    /// The Jacobian is near-singular (its condition number above the warning level): the test cannot separate some parameters.
    NearSingular,
    /// A parameter's Jacobian column is zero: it has no effect on the compared quantity.
    Insensitive,
    /// Other local minima fit as well as the best (ΔS/s² below χ²_p(0.95)) at other values.
    SeveralMinima,
    /// A local refinement failed.
    StartFailed,
    /// A local refinement reached its iteration limit without converging.
    NotConverged,
    /// Samples have weighted residuals beyond 6 times the noise.
    Outliers,
    /// A profile-likelihood interval is open at one side: the data do not exclude values as far as the bound.
    ProfileOpen,
    /// A profile met a lower sum of squares than the reported optimum: the optimum is not the global one.
    ProfileLowerMinimum,
    /// The bootstrap interval is much wider than the linearised one, or
    /// replicates failed.
    Bootstrap,
    /// The residual is well above the noise estimated from the data.
    PoorFit,
    /// The residuals are not independent noise: runs of one sign, or a
    /// window of large residuals.
    ResidualStructure,
    /// The measurement's own warnings (gaps, a suspected unit).
    Measurement,
    /// A parameter the test does not determine within its bounds.
    NotDetermined,
    /// Drive draws failed.
    Drive,
}

/// The compared samples with the fitted model (for figures).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Series {
    /// Model time \[s\].
    pub t: Vec<f64>,
    /// Measured slip S_x [-].
    pub slip: Vec<f64>,
    /// Measured μ_x [-] (the target).
    pub measured: Vec<f64>,
    /// The fitted model's F_T/F_n [-].
    pub fitted: Vec<f64>,
    /// The weight of every sample [-].
    pub weights: Vec<f64>,
    /// Model times of the compared residuals \[s\].
    pub compared_t: Vec<f64>,
    /// The fitted model and the measurement through the compared bandwidth
    /// at those times [-] (the samples themselves without one).
    pub compared_fitted: Vec<f64>,
    /// The measurement through the compared bandwidth at `compared_t` [-] (the samples themselves without one).
    pub compared_measured: Vec<f64>,
    /// The weights of the compared residuals [-].
    pub compared_weights: Vec<f64>,
}

/// The result of [`super::calibrate`] (`calibration.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Calibration {
    /// The measurement's source (its file name, or a synthetic label).
    pub measurement: String,
    /// Whether the measurement is synthetic (its file declares itself so, or it was generated).
    pub synthetic: bool,
    /// What was compared: the force coefficient of every sample, or the rolling contact's μ̄ of every passage.
    pub compared: Compared,
    /// The measured quantity fitted.
    pub target: Target,
    /// How the samples were weighted.
    pub weighting: Weighting,
    /// Compared window of model time \[s\].
    pub window: [f64; 2],
    /// The measurement's low-pass cut-off `[measurement] cutoff_hz` \[Hz\], if given.
    pub cutoff_hz: Option<f64>,
    /// What the conditioning did to each drive channel.
    pub drive: DriveReport,
    /// Samples in the compared window.
    pub samples: usize,
    /// The fitted parameters, in the order of `[calibration] parameters`.
    pub parameters: Vec<FittedParameter>,
    /// Correlation matrix of the fitted parameters (p × p, in the order of `parameters`) [-].
    pub correlation: Vec<Vec<f64>>,
    /// Singular values of the column-normalised Jacobian.
    pub singular_values: Vec<f64>,
    /// Condition number of the column-normalised Jacobian (largest over smallest singular value) [-].
    pub condition_number: f64,
    /// RMS of F_T/F_n − μ_x over the window's samples, one by one (not
    /// filtered, not weighted: what `run --drive` prints) [-].
    pub residual_rms: f64,
    /// The compared bandwidth \[Hz\] (`None`: every sample compared as it is).
    pub bandwidth_hz: Option<f64>,
    /// Compared residuals (after the bandwidth's filter, decimated) [-].
    pub compared_residuals: usize,
    /// Weighted residual standard deviation sqrt(S/(n − p)) of the compared residuals [-].
    pub residual_sd: f64,
    /// Noise of the measured μ_x, from its second differences [-].
    pub noise_sd: f64,
    /// residual_sd / noise_sd [-]: ≈ 1 when the model fits to the noise.
    pub residual_to_noise: f64,
    /// How the drive's uncertainty weighted the samples.
    pub drive_weights: DriveWeights,
    /// Iterations of the best start.
    pub iterations: usize,
    /// Model runs of the whole calibration (all phases).
    pub evaluations: usize,
    /// Model runs that failed (trial points rejected).
    pub failed_evaluations: usize,
    /// Wall-clock time of the calibration \[s\].
    pub wall_s: f64,
    /// The points of the global phase.
    pub design: Vec<DesignPoint>,
    /// Index of the best start.
    pub best_start: usize,
    /// Every local refinement, in the order they were started.
    pub starts: Vec<StartResult>,
    /// The distinct local minima the starts reached.
    pub minima: Vec<LocalMinimum>,
    /// The calibration's warnings (also printed and in the report).
    pub warnings: Vec<Warning>,
    /// Solver tolerances of the runs inside the fit.
    pub rtol: f64,
    /// Absolute tolerance of the model runs inside the fit.
    pub atol: f64,
    /// Difference step of the Jacobian in unit-box coordinates, a fraction of each parameter's range [-].
    pub fd_step: f64,
    /// Bootstrap replicates asked for (0: none).
    pub bootstrap_replicates: usize,
    /// Bootstrap replicates whose refit failed or did not converge (left out).
    pub bootstrap_failed: usize,
    /// Noise levels estimated from the measurement (with the bootstrap).
    pub noise: Option<bootstrap::NoiseLevels>,
    /// Every compared sample of the fit (what the figures draw, and what
    /// `slushsim report DIR` draws them again from).
    #[serde(default)]
    pub series: Series,
    /// The scenario with the fitted values (not driven).
    #[serde(skip)]
    pub fitted: Option<Scenario>,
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
        // the tolerances the fit ran at, so that `run fitted.toml --drive`
        // reproduces the calibration's residual RMS
        if sc.solver.method != crate::solver::Method::Rk4 {
            sc.solver.rtol = Some(self.rtol);
            sc.solver.atol = Some(self.atol);
        }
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
            "# slushsim calibrate: {name} fitted to {}{} (residual RMS {:.6}, {:.2} times the noise of the data).\n# Run it with: slushsim run fitted.toml --out DIR (Python: slushsim.run(slushsim.Scenario.from_toml(\"fitted.toml\")))\n",
            self.measurement,
            if self.synthetic { " (SYNTHETIC)" } else { "" },
            self.residual_rms,
            self.residual_to_noise
        );
        for p in &self.parameters {
            let (lo, hi, kind) = match &p.bootstrap_ci95 {
                Some(b) => (b.ci95[0], b.ci95[1], "bootstrap"),
                None => (p.ci95[0], p.ci95[1], "noise and drive"),
            };
            s.push_str(&format!(
                "# {} = {} (95 % interval {lo} .. {hi}, {kind}{})\n",
                p.key,
                p.value,
                if p.determined { "" } else { "; NOT DETERMINED" }
            ));
        }
        for w in &self.warnings {
            s.push_str(&format!("# warning: {}\n", w.message));
        }
        s.push('\n');
        s.push_str(&toml::to_string(&sc).map_err(|e| CalibrateError::Fitted(e.to_string()))?);
        Ok(s)
    }
}
