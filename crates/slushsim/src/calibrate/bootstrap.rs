//! Parametric bootstrap that refits: 95 % intervals that include what the
//! linearisation leaves out (the objective's curvature where the
//! breakaway moves with the parameters), at the price of a refit per
//! replicate. The default intervals already count the drive's
//! uncertainty to first order (`drive_error`); this is the check
//! of them, on request.
//!
//! Each replicate `b` re-synthesises the measurement from the fitted model
//! and the conditioned drive, with fresh noise of the measurement's own
//! levels:
//!
//! ```text
//! F_z* = F̃_z + σ_z ε     F_x* = μ̂(t)·F̃_z + σ_x ε     V_T* = Ṽ_T + σ_T ε     V_dr* = Ṽ_dr + σ_dr ε
//! ```
//!
//! (`~`: the drive the model ran with, at the sample times; `μ̂`: the
//! fitted model's force coefficient at the compared samples, the measured
//! μ_x elsewhere; `σ`: [`noise_sd`] of each raw channel), then conditions,
//! drives and refits it exactly as the measurement (one start, at the
//! fitted values, with the fit's weights). The interval is
//! `û ± t·max(se, se_boot)`; the 2.5 % and 97.5 % percentiles of the
//! refitted values are reported beside it (Efron & Tibshirani 1993, ch. 13).
//! Replicates are seeded (`seed`, index) and run in parallel (rayon), so
//! the result does not depend on the thread count.
//!
//! ## References
//! - Efron B., Tibshirani R. J. An Introduction to the Bootstrap. Chapman &
//!   Hall, 1993.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::Ordering;

use super::multistart::run_start;
use super::objective::{Residuals, interpolate};
use super::setup::{Setup, objective};
use super::spec::Scale;
use super::{CalibrationOptions, Compared, FittedParameter, Target};
use crate::measure::Measurement;
use crate::measure::synth::Rng;
use crate::scenario::Scenario;

/// Standard deviations of the measurement's noise, as estimated (and used
/// by the bootstrap).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct NoiseLevels {
    /// F_z \[N\].
    pub wheel_load: f64,
    /// F_x \[N\].
    pub longitudinal_force: f64,
    /// V_T [m/s].
    pub tire_speed: f64,
    /// V_dr [m/s].
    pub drum_speed: f64,
}

/// The bootstrap interval of one parameter.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BootstrapInterval {
    /// 95 % interval `û ± t·max(se_lin, se_boot)` (u: the value or its
    /// logarithm): the linearised interval, widened where the bootstrap
    /// spread is larger.
    pub ci95: [f64; 2],
    /// The 2.5 % and 97.5 % percentiles of the refitted values (too narrow
    /// for fewer than ≈ 200 replicates; for information).
    pub percentile_ci95: [f64; 2],
    /// Standard deviation of the refitted values (of the logarithm, times
    /// the value, for `log` parameters) [unit of the parameter].
    pub standard_error: f64,
    /// Whether the bootstrap spread exceeds the linearised standard error
    /// (the interval is then wider than the linearised one).
    pub widened: bool,
    /// Replicates that were refitted.
    pub replicates: usize,
}

/// What the bootstrap gives.
pub(super) struct Bootstrap {
    pub intervals: Vec<BootstrapInterval>,
    pub noise: NoiseLevels,
    /// Replicates whose refit failed (left out).
    pub failed: usize,
    /// Model runs of all replicates.
    pub evaluations: usize,
}

pub use crate::measure::noise::noise_sd;

/// The `q`-quantile of sorted `v` (linear between order statistics).
fn quantile(v: &[f64], q: f64) -> f64 {
    let h = q * (v.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// The drive the model ran with, at the measurement's sample times:
/// wheel load, tire speed, drum speed.
struct Smooth {
    fz: Vec<f64>,
    vt: Vec<f64>,
    vd: Vec<f64>,
}

fn smooth_channels(m: &Measurement, setup: &Setup) -> Option<Smooth> {
    let model = setup.obj.base.build("bootstrap").ok()?;
    let mut s = Smooth {
        fz: Vec::with_capacity(m.t.len()),
        vt: Vec::with_capacity(m.t.len()),
        vd: Vec::with_capacity(m.t.len()),
    };
    for &t in &m.t {
        let inp = model.inputs(t - m.t[0]);
        s.fz.push(inp.wheel_load);
        s.vt.push(inp.tire_speed);
        s.vd.push(inp.drum_speed);
    }
    Some(s)
}

/// One replicate measurement: the smooth channels with the fitted force
/// coefficient `mu_fit` and fresh noise.
fn replicate(
    m: &Measurement,
    setup: &Setup,
    smooth: &Smooth,
    mu_fit: &[f64],
    noise: &NoiseLevels,
    seed: u64,
) -> Measurement {
    let mu = fitted_at_samples(m, setup, mu_fit);
    let mut rng = Rng(seed);
    let mut r = m.clone();
    for k in 0..m.t.len() {
        r.longitudinal_force[k] = mu[k] * smooth.fz[k] + noise.longitudinal_force * rng.normal();
        r.wheel_load[k] = smooth.fz[k] + noise.wheel_load * rng.normal();
        r.tire_speed[k] = smooth.vt[k] + noise.tire_speed * rng.normal();
        r.drum_speed[k] = smooth.vd[k] + noise.drum_speed * rng.normal();
    }
    r
}

/// The fitted model's force coefficient at every measured sample: at the
/// compared samples, or (μ̄ per passage) interpolated linearly between the
/// passage midpoints; the measured μ_x elsewhere.
fn fitted_at_samples(m: &Measurement, setup: &Setup, mu_fit: &[f64]) -> Vec<f64> {
    let mut mu: Vec<f64> = setup.analysis.raw.force_coefficient.clone();
    match setup.obj.compared {
        Compared::ForceCoefficient => {
            for (j, &k) in setup.samples.indices.iter().enumerate() {
                mu[k] = mu_fit[j];
            }
        }
        Compared::MuBar => {
            let mids = &setup.samples.times;
            let (first, last) = (mids[0], mids[mids.len() - 1]);
            let t: Vec<f64> = m.t.iter().map(|x| x - m.t[0]).collect();
            let inside: Vec<usize> = (0..t.len())
                .filter(|&k| t[k] >= first && t[k] <= last)
                .collect();
            let at: Vec<f64> = inside.iter().map(|&k| t[k]).collect();
            for (k, v) in inside.into_iter().zip(interpolate(mids, mu_fit, &at)) {
                mu[k] = v;
            }
        }
    }
    mu
}

/// The interval of parameter `f` (standard error `se_lin` of u, Student
/// quantile `t`) from its refitted values `values`.
fn interval(f: &FittedParameter, se_lin: f64, values: &[f64], t: f64) -> BootstrapInterval {
    let log = f.scale == Scale::Log;
    let to_u = |v: f64| if log { v.ln() } else { v };
    let from_u = |u: f64| if log { u.exp() } else { u };
    let mut u: Vec<f64> = values.iter().map(|&v| to_u(v)).collect();
    u.sort_by(f64::total_cmp);
    if u.len() < 2 {
        return BootstrapInterval {
            ci95: f.ci95,
            percentile_ci95: [f64::NAN, f64::NAN],
            standard_error: f64::NAN,
            widened: false,
            replicates: u.len(),
        };
    }
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    let sd = (u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (u.len() - 1) as f64).sqrt();
    let u_hat = to_u(f.value);
    // a singular Jacobian leaves no linearised interval: the bootstrap alone
    let se = if se_lin.is_finite() {
        se_lin.max(sd)
    } else {
        sd
    };
    BootstrapInterval {
        ci95: [from_u(u_hat - t * se), from_u(u_hat + t * se)],
        percentile_ci95: [from_u(quantile(&u, 0.025)), from_u(quantile(&u, 0.975))],
        standard_error: if log { sd * f.value } else { sd },
        widened: sd > se_lin,
        replicates: u.len(),
    }
}

/// The seed of replicate `b` (SplitMix64 streams far apart).
fn replicate_seed(seed: u64, b: usize) -> u64 {
    seed.wrapping_mul(0xD1B5_4A32_D192_ED03)
        .wrapping_add((b as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The fit the bootstrap starts from.
pub(super) struct Fitted<'a> {
    /// The optimum in unit-box coordinates.
    pub z: &'a [f64],
    /// The fitted model at the compared samples.
    pub mu: &'a [f64],
    /// The values with their default intervals.
    pub parameters: &'a [FittedParameter],
    /// The standard errors of the search coordinates u.
    pub se_u: &'a [f64],
    /// The degrees of freedom of each interval.
    pub dof: &'a [f64],
    /// The fit's weights.
    pub weights: &'a [f64],
}

/// Runs `o.bootstrap` replicates around the fit `f`.
pub(super) fn bootstrap(
    scenario: &Scenario,
    m: &Measurement,
    o: &CalibrationOptions,
    setup: &Setup,
    f: &Fitted,
) -> Bootstrap {
    let (z_hat, mu_fit, fitted, se_u) = (f.z, f.mu, f.parameters, f.se_u);
    let noise = NoiseLevels {
        wheel_load: noise_sd(&m.wheel_load),
        longitudinal_force: noise_sd(&m.longitudinal_force),
        tire_speed: noise_sd(&m.tire_speed),
        drum_speed: noise_sd(&m.drum_speed),
    };
    let refit = CalibrationOptions {
        target: if o.target == Target::Filtered && setup.analysis.filtered.is_none() {
            Target::Force
        } else {
            o.target
        },
        ..o.clone()
    };
    let Some(smooth) = smooth_channels(m, setup) else {
        return Bootstrap {
            intervals: fitted
                .iter()
                .zip(se_u)
                .map(|(p, &se)| interval(p, se, &[], 2.0))
                .collect(),
            noise,
            failed: o.bootstrap,
            evaluations: 0,
        };
    };
    let refit_one = |seed: u64| {
        let mb = replicate(m, setup, &smooth, mu_fit, &noise, seed);
        let Ok(s) = objective(scenario, &mb, &refit) else {
            return (None, 0);
        };
        let obj = s.obj.with_weights(f.weights.to_vec());
        let values = refit_from(&obj, z_hat, &refit);
        (values, obj.evaluations.load(Ordering::Relaxed))
    };
    let r = resample(f, o.bootstrap, o.seed, &refit_one);
    Bootstrap {
        intervals: r.intervals,
        noise,
        failed: r.failed,
        evaluations: r.evaluations,
    }
}

/// What the replicates give, whatever the residual function.
pub(super) struct Resampled {
    pub intervals: Vec<BootstrapInterval>,
    /// Replicates whose refit failed (left out).
    pub failed: usize,
    /// Model runs of all replicates.
    pub evaluations: usize,
}

/// The bootstrap's statistics for any residual function: `replicates`
/// replicates, the b-th seeded by [`replicate_seed`]`(seed, b)` and
/// refitted by `refit_one` (the refitted values, `None` where the refit
/// failed, and the model runs it made), in parallel; the intervals of
/// every parameter of `f` from the refits that succeeded. [`bootstrap`]
/// refits re-synthesised measurements; the tests, linear problems.
pub(super) fn resample(
    f: &Fitted,
    replicates: usize,
    seed: u64,
    refit_one: &(dyn Fn(u64) -> (Option<Vec<f64>>, usize) + Sync),
) -> Resampled {
    let fits: Vec<(Option<Vec<f64>>, usize)> = (0..replicates)
        .into_par_iter()
        .map(|b| refit_one(replicate_seed(seed, b)))
        .collect();
    let evaluations = fits.iter().map(|f| f.1).sum();
    let good: Vec<&Vec<f64>> = fits.iter().filter_map(|f| f.0.as_ref()).collect();
    let intervals = f
        .parameters
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let u: Vec<f64> = good.iter().map(|v| v[k]).collect();
            let t = super::stats::t_quantile_975(f.dof[k]);
            interval(p, f.se_u[k], &u, t)
        })
        .collect();
    Resampled {
        intervals,
        failed: replicates - good.len(),
        evaluations,
    }
}

/// One replicate's refit of `obj`: one start at the fit's optimum `z_hat`
/// (the calibration's final refinement, χ² 0.1); the values if it
/// converged.
pub(super) fn refit_from<R: Residuals + ?Sized>(
    obj: &R,
    z_hat: &[f64],
    o: &CalibrationOptions,
) -> Option<Vec<f64>> {
    let (res, min) = run_start(obj, z_hat, o, 0.1);
    let ok = res.stop.is_some_and(|st| st.converged());
    min.filter(|_| ok).map(|mm| obj.values(&mm.x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_level_of_white_noise_on_a_ramp_with_a_jump() {
        let mut rng = Rng(3);
        let x: Vec<f64> = (0..20_000)
            .map(|k| 0.01 * k as f64 + if k > 9000 { 50.0 } else { 0.0 } + 2.0 * rng.normal())
            .collect();
        let s = noise_sd(&x);
        assert!((s - 2.0).abs() < 0.05, "{s}");
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.0);
        assert_eq!(quantile(&v, 0.125), 0.5);
        assert_eq!(quantile(&v, 1.0), 4.0);
    }
}
