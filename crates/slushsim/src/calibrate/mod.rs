//! Calibration: the model parameters that make the model reproduce a drum
//! test, how well the test determines them, and which of them it cannot
//! tell apart.
//!
//! Entry: [`calibrate`] with a scenario (the parameters not fitted and the
//! model options), a [`Measurement`] that drives the model as `run --drive`
//! does (its drive channels conditioned, [`crate::measure::condition`]),
//! and [`CalibrationOptions`] (the free parameters with bounds, start and
//! scale; the compared quantity; the time window; the phases' sizes).
//! Result: [`Calibration`].
//!
//! - Objective ([`objective`]): weighted least squares of the model's force
//!   coefficient `F_T/F_n` against the measured `μ_x = F_x/F_z` at every
//!   sample of the window (docs/model.md §7, §10), each run a lean
//!   [`crate::trace`] integration.
//! - Global phase (`global`): the objective on a seeded Latin hypercube
//!   over the bounds, in parallel.
//! - Drive uncertainty (`drive_error`): draws of the conditioned drive's
//!   error, run at the best point, weight the samples by how much the
//!   drive's uncertainty moves the model there.
//! - Local phase (`multistart`): the bounded Levenberg–Marquardt of
//!   [`crate::lsq`] in unit-box coordinates from the best distinct design
//!   points, with forward differences that replay the nominal run's steps;
//!   then the weights once more at the best end, and a final refinement.
//! - Uncertainty ([`stats`]): standard errors and 95 % intervals from the
//!   measurement noise and the drive's uncertainty together, correlations,
//!   the singular values of the column-normalised Jacobian; the profile
//!   likelihood ([`profile`]) and a refitting bootstrap ([`bootstrap`]) on
//!   request; and the warnings that say when not to trust a number
//!   (`warnings`).

pub mod bootstrap;
mod compare;
mod drive_error;
mod error;
mod global;
#[cfg(test)]
mod linear_tests;
mod multistart;
pub mod objective;
pub(crate) mod options;
pub mod profile;
pub mod report;
mod result;
mod setup;
pub mod spec;
pub mod stats;
mod warnings;

use std::sync::atomic::Ordering;
use std::time::Instant;

use rayon::prelude::*;

pub use error::{CalibrateError, EvalError, ObjectiveError};
pub use multistart::latin_hypercube;
pub use options::{CalibrationOptions, Compared, DEFAULT_BANDWIDTH_HZ, Target, Weighting};
pub use result::{
    Calibration, DesignPoint, DriveWeights, FittedParameter, LocalMinimum, Series, StartResult,
    Warning, WarningKind,
};
pub use spec::{FitParameter, Scale, parse_fit_list};

use multistart::{group_minima, run_start};
use objective::Objective;
use setup::{Setup, check_options, objective};

use crate::lsq::{self, Problem};
use crate::measure::Measurement;
use crate::scenario::Scenario;

/// Model time \[s\] not compared by default at the start of a driven run.
///
/// The run starts from the initial state of docs/model.md §6 (layers at
/// V_dr(0), sub-block at V_T(0)); with a measured V_T(0) − V_dr(0) of a few
/// mm/s the regularised sign function of the contact (ε_v = 1 mm/s)
/// starts saturated, and F_T/F_n jumps to ±μ_f for the first instants
/// (measured on a twin test: a residual of 0.3 at t = 0, where the noise is
/// 0.003). 10 ms is far longer than that transient (the stick eigenvalue
/// is ≈ −2e7 1/s) and far shorter than a drum test. The same default
/// start applies to `run --drive`'s comparison.
pub const SETTLING_TIME: f64 = 0.01;

/// A local refinement's outcome: the start's report and the minimum.
type Local = (StartResult, Option<lsq::Minimum>);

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
    let base = &setup.obj;
    let design = global::evaluate(base, o);
    let starts_z = global::starts(&design, o.starts);
    if starts_z.is_empty() {
        return Err(CalibrateError::AllStartsFailed(format!(
            "the model failed at every one of the {} points of the global phase",
            design.len()
        )));
    }
    // a first local phase from the best distinct design points (forward
    // differences, the sample weights), then the drive's uncertainty at
    // its best end and the final refinement with those weights (central
    // differences)
    let mut obj1 = base.with_weights(base.weights.clone());
    obj1.jacobian = objective::JacobianKind::Forward;
    let local1: Vec<Local> = starts_z
        .par_iter()
        .map(|z0| run_start(&obj1, z0, o, 5.0))
        .collect();
    let best1 = best_end(&local1).ok_or_else(|| all_failed(&local1))?;
    let (obj, effect, drive_weights) = weighted(&setup, m, o, &best1, 1)?;
    let (mut starts, ends) = rescored(&obj, local1, run_start(&obj, &best1, o, 0.1));
    let n = setup.samples.times.len();
    let minima = group_minima(&mut starts, &ends, n);
    let Some(best) = minima.first().map(|m| m.starts[0]) else {
        return Err(all_failed_starts(&starts));
    };
    let opt = ends[best].as_ref().expect("the best start ended");
    let fin = final_point(&obj, opt)?;
    let values = obj.values(&fin.x);
    let unc = uncertainty(&obj, &setup, &effect, &fin, o, &values);
    let mut parameters = fitted_parameters(o, &values, &unc, &fin.x);
    let fitted_mu = obj.model_mu(&values).map_err(CalibrateError::AtOptimum)?;
    let rms = obj.rms_of(&fitted_mu);
    let noise_sd = setup.samples.noise_raw;
    let ctx = warning_context(o, &setup, &obj, &fin, &unc, &effect.variance);
    let residual_to_noise = warnings::residual_to_noise(&ctx);
    warnings::fail_loudly(&ctx, m)?;
    let mut warns = warnings::measurement(m);
    warns.extend(warnings::collect(&ctx, &parameters, &starts, &minima));
    let extra = Extra {
        scenario,
        m,
        o,
        setup: &setup,
        obj: &obj,
        fin: &fin,
        unc: &unc,
        values: &values,
        fitted_mu: &fitted_mu,
    };
    let boot = extra.add(&mut parameters, &mut warns);
    let runs = counts(&[base, &obj1, &obj]);
    let s = &setup.samples;
    let fitted = spec::with_params(scenario, &o.parameters, &values).ok();
    let fitted_mu_for_series = fitted_mu.clone();
    Ok(Calibration {
        measurement: m.source.clone(),
        synthetic: m.synthetic,
        compared: obj.compared,
        target: o.target,
        weighting: o.weighting,
        window: s.window,
        cutoff_hz: setup.cutoff_hz,
        drive: setup.drive.clone(),
        samples: n,
        parameters,
        correlation: unc.correlation.clone(),
        singular_values: unc.singular_values.clone(),
        condition_number: unc.condition_number,
        residual_rms: rms,
        bandwidth_hz: obj.comparison.as_ref().map(|c| c.cutoff_hz),
        compared_residuals: obj.weights.len(),
        residual_sd: unc.s,
        noise_sd,
        residual_to_noise,
        drive_weights,
        iterations: starts[best].iterations,
        evaluations: runs.0 + boot.as_ref().map_or(0, |b| b.evaluations),
        failed_evaluations: runs.1,
        wall_s: started.elapsed().as_secs_f64(),
        design: global::report(base, &design),
        best_start: best,
        starts,
        minima,
        warnings: warns,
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
            weights: expand(&obj, &obj.weights),
            compared_t: s.compared_times.clone(),
            compared_fitted: obj.project(&fitted_mu_for_series),
            compared_measured: obj.project(&obj.target),
            compared_weights: obj.weights.clone(),
        },
        fitted,
    })
}

/// The objective weighted by the drive's uncertainty at unit-box point
/// `z` (stage `stage` of the seeds), the draws' effect and its summary;
/// with `drive_draws = 0` the sample weights alone.
fn weighted(
    setup: &Setup,
    m: &Measurement,
    o: &CalibrationOptions,
    z: &[f64],
    stage: u64,
) -> Result<(Objective, drive_error::DriveEffect, DriveWeights), CalibrateError> {
    let base = &setup.obj;
    let n = base.weights.len();
    let none = drive_error::DriveEffect {
        deviations: Vec::new(),
        failed: 0,
        variance: vec![0.0; n],
    };
    if o.drive_draws == 0 {
        let w = base.weights.clone();
        return Ok((base.with_weights(w), none, DriveWeights::default()));
    }
    let seed = o.seed.wrapping_add(stage.wrapping_mul(0x51_7CC1_B727_220A));
    let effect = drive_error::drive_effect(base, m, &setup.drive, z, o.drive_draws, seed)
        .unwrap_or(drive_error::DriveEffect {
            failed: o.drive_draws,
            ..none
        });
    let (w, summary) = drive_error::weights(
        &base.weights,
        &effect,
        setup.samples.noise,
        &setup.samples.compared_times,
        o.drive_draws,
    );
    Ok((base.with_weights(w), effect, summary))
}

/// Per-residual values `v` at every compared time (each sample gets the
/// value of the nearest compared residual at or before it).
fn expand(obj: &Objective, v: &[f64]) -> Vec<f64> {
    match &obj.comparison {
        None => v.to_vec(),
        Some(c) => (0..obj.times.len())
            .map(|k| v[c.kept.partition_point(|&j| j <= k).saturating_sub(1)])
            .collect(),
    }
}

/// The unit-box end of the lowest-cost local refinement.
fn best_end(local: &[Local]) -> Option<Vec<f64>> {
    local
        .iter()
        .filter_map(|(s, m)| m.as_ref().map(|m| (s.cost, m)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, m)| m.x.clone())
}

/// The first phase's ends rescored under the final weights (one model run
/// each), then the final refinement, which starts at a converged end and
/// so is not "stalled" when it does not move.
fn rescored(
    obj: &Objective,
    first: Vec<Local>,
    mut last: Local,
) -> (Vec<StartResult>, Vec<Option<lsq::Minimum>>) {
    let mut starts = Vec::new();
    let mut ends = Vec::new();
    for (mut s, m) in first {
        let m = m.map(|mut m| {
            m.residuals = reweight(obj, &m);
            m.cost = m.residuals.iter().map(|r| r * r).sum();
            s.cost = m.cost;
            s.rms = (m.cost / m.residuals.len().max(1) as f64).sqrt();
            m
        });
        starts.push(s);
        ends.push(m);
    }
    last.0.stalled = false;
    starts.push(last.0);
    ends.push(last.1);
    (starts, ends)
}

/// The residuals of minimum `m` under `obj`'s weights (a model run).
fn reweight(obj: &Objective, m: &lsq::Minimum) -> Vec<f64> {
    let mut r = vec![0.0; m.residuals.len()];
    if obj.residuals(&m.x, &mut r).is_err() {
        return m.residuals.clone();
    }
    r
}

/// The optimum with its residuals and Jacobian under the final objective.
fn final_point(obj: &Objective, m: &lsq::Minimum) -> Result<lsq::Minimum, CalibrateError> {
    let mut f = m.clone();
    let n = f.residuals.len();
    let p = f.x.len();
    let mut r = vec![0.0; n];
    let mut j = vec![0.0; n * p];
    if obj.residuals(&f.x, &mut r).is_ok() && obj.jacobian(&f.x, &r, &mut j).is_ok() {
        f.cost = r.iter().map(|v| v * v).sum();
        f.residuals = r;
        f.jacobian = j;
    }
    Ok(f)
}

/// The uncertainty of the optimum: the measurement noise (independent, or
/// correlated by the compared bandwidth's filter) and the drive's draws.
fn uncertainty(
    obj: &Objective,
    setup: &Setup,
    effect: &drive_error::DriveEffect,
    fin: &lsq::Minimum,
    o: &CalibrationOptions,
    values: &[f64],
) -> stats::Uncertainty {
    if effect.deviations.is_empty() && obj.comparison.is_none() {
        return stats::uncertainty(&o.parameters, values, &fin.residuals, &fin.jacobian);
    }
    let n = fin.residuals.len();
    let p = fin.x.len();
    let ju = stats::jacobian_u(&fin.jacobian, n, &o.parameters);
    let base = &setup.samples.compared_weights;
    let mut gram = vec![0.0; p * p];
    let energy = match &obj.comparison {
        // M = GᵀG, G = Fᵀ Dᵀ (w ∘ J): Cov(r) = σ² W D F Fᵀ Dᵀ W for raw
        // noise of variance σ² (the filter's correlation)
        Some(c) => {
            let nt = obj.times.len();
            let g: Vec<Vec<f64>> = (0..p)
                .map(|i| {
                    let col: Vec<f64> = (0..n).map(|k| ju[i * n + k] * obj.weights[k]).collect();
                    c.back(&col, nt)
                })
                .collect();
            for i in 0..p {
                for j in 0..p {
                    gram[i * p + j] = g[i].iter().zip(&g[j]).map(|(a, b)| a * b).sum();
                }
            }
            c.energy
        }
        // M = Σ_k (w_k/b_k)² J_k J_kᵀ: Var(r_k) = w_k² σ²/b_k²
        None => {
            for i in 0..p {
                for j in 0..p {
                    gram[i * p + j] = (0..n)
                        .map(|k| ju[i * n + k] * ju[j * n + k] * (obj.weights[k] / base[k]).powi(2))
                        .sum();
                }
            }
            1.0
        }
    };
    let devs: Vec<Vec<f64>> = effect
        .deviations
        .iter()
        .map(|d| d.iter().zip(&obj.weights).map(|(x, w)| x * w).collect())
        .collect();
    // the noise of the residuals, not below the noise estimated from the data
    let s_noise =
        drive_error::residual_noise(&fin.residuals, &obj.weights, base, &effect.variance, p)
            .max(setup.samples.noise);
    let dt = stats::DriveTerms {
        noise_gram: gram,
        deviations: &devs,
        noise_variance: s_noise.powi(2) / energy,
    };
    stats::uncertainty_with(
        &o.parameters,
        values,
        &fin.residuals,
        &fin.jacobian,
        Some(&dt),
    )
}

/// Model runs made and failed by the objectives `objs`.
fn counts(objs: &[&Objective]) -> (usize, usize) {
    objs.iter().fold((0, 0), |(n, f), o| {
        (
            n + o.evaluations.load(Ordering::Relaxed),
            f + o.failures.load(Ordering::Relaxed),
        )
    })
}

/// What the warnings judge the final fit by.
fn warning_context<'a>(
    o: &'a CalibrationOptions,
    setup: &'a Setup,
    obj: &'a Objective,
    fin: &'a lsq::Minimum,
    unc: &'a stats::Uncertainty,
    drive_variance: &'a [f64],
) -> warnings::Context<'a> {
    warnings::Context {
        o,
        samples: &setup.samples,
        weights: &obj.weights,
        residuals: &fin.residuals,
        jacobian: &fin.jacobian,
        unc,
        noise_sd: setup.samples.noise,
        drive_variance,
        independent_every: obj.comparison.as_ref().map_or(1, |c| c.independent_every),
    }
}

/// What the optional intervals (`profile`, `bootstrap`) need of the fit.
struct Extra<'a> {
    scenario: &'a Scenario,
    m: &'a Measurement,
    o: &'a CalibrationOptions,
    setup: &'a Setup,
    obj: &'a Objective,
    fin: &'a lsq::Minimum,
    unc: &'a stats::Uncertainty,
    values: &'a [f64],
    fitted_mu: &'a [f64],
}

impl Extra<'_> {
    /// Adds the profile and bootstrap intervals that the options ask for
    /// (and their warnings); the bootstrap's record when it ran.
    fn add(
        &self,
        parameters: &mut [FittedParameter],
        warns: &mut Vec<Warning>,
    ) -> Option<bootstrap::Bootstrap> {
        let (o, fin) = (self.o, self.fin);
        if o.profile {
            let naive =
                stats::uncertainty(&o.parameters, self.values, &fin.residuals, &fin.jacobian);
            add_profiles(self.obj, fin, self.unc, &naive.se_u, o, parameters, warns);
        }
        (o.bootstrap > 0).then(|| {
            let f = bootstrap::Fitted {
                z: &fin.x,
                mu: self.fitted_mu,
                parameters,
                se_u: &self.unc.se_u,
                dof: &self.unc.dof,
                weights: &self.obj.weights,
            };
            let b = bootstrap::bootstrap(self.scenario, self.m, o, self.setup, &f);
            add_bootstrap(&b, o, parameters, warns);
            b
        })
    }
}

fn all_failed(local: &[Local]) -> CalibrateError {
    let starts: Vec<StartResult> = local.iter().map(|(s, _)| s.clone()).collect();
    all_failed_starts(&starts)
}

fn all_failed_starts(starts: &[StartResult]) -> CalibrateError {
    let msgs: Vec<String> = starts
        .iter()
        .enumerate()
        .map(|(i, s)| {
            format!(
                "start {i}: {}",
                s.error.as_deref().unwrap_or(if s.stalled {
                    "stalled at its start point"
                } else {
                    "?"
                })
            )
        })
        .collect();
    CalibrateError::AllStartsFailed(msgs.join("; "))
}

/// The fitted parameters with their uncertainty (`z`: the optimum in
/// unit-box coordinates); intervals cut at the bounds.
fn fitted_parameters(
    o: &CalibrationOptions,
    values: &[f64],
    unc: &stats::Uncertainty,
    z: &[f64],
) -> Vec<FittedParameter> {
    o.parameters
        .iter()
        .enumerate()
        .map(|(k, q)| {
            let l = &unc.per_parameter[k];
            let [a, b] = l.ci95;
            let clipped = match (a < q.lower, b > q.upper) {
                (true, true) => Some("both".to_string()),
                (true, false) => Some("lower".to_string()),
                (false, true) => Some("upper".to_string()),
                (false, false) => None,
            };
            let ci95 = [a.max(q.lower), b.min(q.upper)];
            let determined =
                l.standard_error.is_finite() && (ci95[1] - ci95[0]) < 0.5 * (q.upper - q.lower);
            FittedParameter {
                key: q.key.clone(),
                value: values[k],
                standard_error: l.standard_error,
                standard_error_noise: l.noise,
                standard_error_drive: l.drive,
                ci95,
                clipped,
                determined,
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
            }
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
    obj: &Objective,
    coarse: &lsq::Minimum,
    unc: &stats::Uncertainty,
    naive_se_u: &[f64],
    o: &CalibrationOptions,
    parameters: &mut [FittedParameter],
    warnings: &mut Vec<Warning>,
) {
    let prof = profile::profile_all(obj, coarse, unc, naive_se_u, o);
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

    /// The per-sample series of a filtered comparison: every sample takes
    /// the value of the nearest compared residual at or before it, the
    /// samples before the first compared one that of the first (the
    /// compared residuals are samples 1, 3 and 4 of 6).
    #[test]
    fn each_sample_takes_the_last_compared_residual_at_or_before_it() {
        let comparison = compare::Comparison {
            fs: 100.0,
            cutoff_hz: 5.0,
            kept: vec![1, 3, 4],
            energy: 0.5,
            independent_every: 1,
            pad: 0,
        };
        let obj = objective::Objective::new(
            Scenario::default(),
            Vec::new(),
            Compared::ForceCoefficient,
            Vec::new(),
            vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05],
            vec![0.0; 6],
            Some(comparison),
            vec![1.0, 2.0, 4.0],
            1e-2,
        );
        assert_eq!(
            expand(&obj, &[1.0, 2.0, 4.0]),
            vec![1.0, 1.0, 1.0, 2.0, 4.0, 4.0]
        );
        // compared sample by sample: the values as they are
        let plain = objective::Objective::new(
            Scenario::default(),
            Vec::new(),
            Compared::ForceCoefficient,
            Vec::new(),
            vec![0.0, 0.01, 0.02],
            vec![0.0; 3],
            None,
            vec![1.0; 3],
            1e-2,
        );
        assert_eq!(expand(&plain, &[0.5, 0.25, 2.0]), vec![0.5, 0.25, 2.0]);
    }

    /// A parameter whose optimum lies on a face of the unit box (within
    /// 1e-6) is marked at that bound; one inside is not; an interval past
    /// a bound is cut there and marked clipped, one that reaches it is not.
    #[test]
    fn a_parameter_on_a_face_of_the_box_is_marked_at_that_bound() {
        let o = CalibrationOptions {
            parameters: spec::parse_fit_list(
                "friction.mu_v0=0.1:0.5,friction.gamma_v=0.5:1.5,friction.epsilon_v=0.01:0.03",
            )
            .unwrap(),
            ..Default::default()
        };
        let line = |se: f64, ci95: [f64; 2]| stats::Linearised {
            standard_error: se,
            noise: se,
            drive: 0.0,
            dof: 100.0,
            ci95,
        };
        let unc = stats::Uncertainty {
            per_parameter: vec![
                line(0.01, [0.08, 0.12]),
                // reaching its lower bound exactly: not cut
                line(0.1, [0.5, 1.2]),
                line(0.001, [0.0285, 0.0305]),
            ],
            se_u: vec![0.01, 0.1, 0.001],
            dof: vec![100.0; 3],
            correlation: Vec::new(),
            covariance_u: None,
            s: 1.0,
            singular_values: Vec::new(),
            condition_number: 1.0,
            weakest_direction: Vec::new(),
            insensitive: Vec::new(),
        };
        let f = fitted_parameters(&o, &[0.1, 1.0, 0.03], &unc, &[0.0, 0.5, 1.0 - 1e-7]);
        let marks: Vec<Option<&str>> = f.iter().map(|p| p.at_bound.as_deref()).collect();
        assert_eq!(marks, [Some("lower"), None, Some("upper")]);
        assert_eq!(f[0].ci95, [0.1, 0.12]);
        assert_eq!(f[0].clipped.as_deref(), Some("lower"));
        assert_eq!((f[1].ci95, f[1].clipped.as_deref()), ([0.5, 1.2], None));
        assert_eq!(f[2].ci95, [0.0285, 0.03]);
        assert_eq!(f[2].clipped.as_deref(), Some("upper"));
        // 1e-5 from a face is inside
        let f = fitted_parameters(&o, &[0.1, 1.0, 0.03], &unc, &[1e-5, 0.5, 1.0 - 1e-5]);
        assert!(f.iter().all(|p| p.at_bound.is_none()), "{f:?}");
    }

    /// The solver tolerance of the calibration's runs (rtol 1e-9, atol 1e-11)
    /// is tight enough: 100x tighter moves the compared RMS at the truth of a
    /// twin by less than 1 % (the error of the model runs is well below the
    /// data's noise, so it cannot move the optimum by a standard error).
    /// Measured: 1e-8 moved it by 4.9 % (docs/decisions.md, "Calibration").
    #[test]
    fn the_calibration_tolerance_leaves_the_compared_rms_within_one_percent() {
        let mut truth = Scenario::default();
        truth.friction.mu_v0 = 0.35;
        truth.friction.gamma_v = 0.8;
        let twin = crate::measure::twin::from_model(
            &truth,
            "tolerance test",
            &crate::measure::twin::TwinOptions {
                seed: 3,
                ..Default::default()
            },
        )
        .unwrap();
        let m = crate::measure::csv::parse(&twin.csv, "twin.csv", &Default::default()).unwrap();
        let o = CalibrationOptions {
            parameters: spec::parse_fit_list("friction.mu_v0=0.25:0.45,friction.gamma_v=0.1:2.0")
                .unwrap(),
            ..Default::default()
        };
        let setup = setup::objective(&Scenario::default(), &m, &o).unwrap();
        let theta = [0.35, 0.8];
        let rms = setup.obj.rms_of(&setup.obj.model_mu(&theta).unwrap());
        let tight = setup.obj.with_tolerances(o.rtol / 100.0, o.atol / 100.0);
        let rms_tight = tight.rms_of(&tight.model_mu(&theta).unwrap());
        let change = (rms - rms_tight).abs() / rms_tight;
        println!(
            "compared RMS at the truth: {rms:.6e} (rtol {}), {rms_tight:.6e} (rtol {}): change {:.3} %",
            o.rtol,
            o.rtol / 100.0,
            100.0 * change
        );
        assert!(
            change < 0.01,
            "RMS {rms} vs {rms_tight} with 100x tighter tolerances"
        );
    }
}
