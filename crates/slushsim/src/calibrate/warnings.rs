//! The honest part of a calibration: what the numbers cannot be trusted for.
//!
//! - the fit: a residual well above the noise estimated from the data
//!   (a warning from 1.5 times, an error from 100 times: then the model
//!   does not describe the measurement, typically a wrong unit), residuals
//!   with structure (too few runs of one sign for independent noise, or a
//!   window of large residuals), outliers;
//! - the parameters: at a bound, not determined within the bounds, without
//!   effect, or not separable (a near-singular Jacobian);
//! - the search: another minimum that fits as well (the ones the global
//!   phase shows to be significantly worse are reported, not warned of),
//!   starts that failed or did not converge;
//! - the input: the measurement's own warnings (gaps, suspected units).

use super::drive_error::residual_noise;
use super::profile::ProfileInterval;
use super::setup::Samples;
use super::stats::{self, Uncertainty};
use super::{CalibrateError, CalibrationOptions, FittedParameter, LocalMinimum, StartResult};
use super::{Warning, WarningKind};
use crate::lsq::Stop;
use crate::measure::Measurement;

/// Residual-to-noise ratio above which a fit is warned of.
pub const POOR_FIT_RATIO: f64 = 1.5;
/// Residual-to-noise ratio above which a fit is an error.
pub(crate) const FAILED_FIT_RATIO: f64 = 100.0;
/// The smallest noise level [-] the ratio is taken against: noise-free
/// (synthetic) data are fitted to the integration's accuracy, ≈ 1e-6 in
/// F_T/F_n at the calibration's tolerance, not to zero.
pub(crate) const NOISE_FLOOR: f64 = 1e-5;

/// What the warnings look at.
pub(super) struct Context<'a> {
    pub o: &'a CalibrationOptions,
    pub samples: &'a Samples,
    /// Final weights w_k.
    pub weights: &'a [f64],
    /// Weighted residuals at the optimum.
    pub residuals: &'a [f64],
    /// Unit-box Jacobian at the optimum (column-major).
    pub jacobian: &'a [f64],
    pub unc: &'a Uncertainty,
    /// Noise of a compared residual estimated from the data [-].
    pub noise_sd: f64,
    /// σ_d,k² of the drive draws (zeros without draws).
    pub drive_variance: &'a [f64],
    /// Every how many residuals the noise is nearly independent (1 without
    /// a compared bandwidth).
    pub independent_every: usize,
}

fn fmt_values(o: &CalibrationOptions, v: &[f64]) -> String {
    o.parameters
        .iter()
        .zip(v)
        .map(|(p, x)| format!("{} = {:.5}", p.short_name(), x))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The measurement noise left in the residuals over the noise estimated
/// from the data [-] (1 when the model fits to the noise).
pub(super) fn residual_to_noise(c: &Context) -> f64 {
    let s = residual_noise(
        c.residuals,
        c.weights,
        &c.samples.compared_weights,
        c.drive_variance,
        c.o.parameters.len(),
    );
    s / c.noise_sd.max(NOISE_FLOOR)
}

/// An error for a fit hundreds of times the noise: no number of it means
/// anything, and the usual cause is the input (a unit).
pub(super) fn fail_loudly(c: &Context, m: &Measurement) -> Result<(), CalibrateError> {
    let ratio = residual_to_noise(c);
    if ratio <= FAILED_FIT_RATIO || !ratio.is_finite() {
        return Ok(());
    }
    let hint = if m.warnings.is_empty() {
        "; check the measurement's units and columns".to_string()
    } else {
        format!(
            "; the measurement itself warns: {}",
            m.warnings
                .iter()
                .map(|w| w.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        )
    };
    Err(CalibrateError::FitFailed {
        residual: ratio * c.noise_sd.max(NOISE_FLOOR),
        noise: c.noise_sd,
        ratio,
        hint,
    })
}

/// The measurement's own warnings: gaps and suspected units.
pub(super) fn measurement(m: &Measurement) -> Vec<Warning> {
    let mut w: Vec<Warning> = m
        .warnings
        .iter()
        .map(|x| Warning {
            kind: WarningKind::Measurement,
            parameters: Vec::new(),
            message: format!("the measurement {}: {x}", m.source),
        })
        .collect();
    if let Some(g) = m.gaps.first() {
        w.push(Warning {
            kind: WarningKind::Measurement,
            parameters: Vec::new(),
            message: format!(
                "the measurement {} has {} gap(s) in its sampling (first: {} s -> {} s before line {}); the drive is bridged across them and no sample there is compared",
                m.source,
                m.gaps.len(),
                g.from,
                g.to,
                g.line
            ),
        });
    }
    w
}

/// Every warning of the fit, its parameters and its search.
pub(super) fn collect(
    c: &Context,
    fitted: &[FittedParameter],
    starts: &[StartResult],
    minima: &[LocalMinimum],
) -> Vec<Warning> {
    let n = c.residuals.len();
    let mut w = poor_fit(c).into_iter().collect::<Vec<_>>();
    w.extend(structure(c));
    w.extend(outliers(c));
    w.extend(at_bound(fitted));
    w.extend(not_determined(fitted));
    w.extend(insensitive(c.o, c.unc));
    w.extend(near_singular(c.o, fitted, c.unc, c.jacobian, n));
    w.extend(several_minima(c.o, minima));
    w.extend(start_failures(c.o, starts));
    w
}

fn poor_fit(c: &Context) -> Option<Warning> {
    let ratio = residual_to_noise(c);
    (ratio > POOR_FIT_RATIO).then(|| Warning {
        kind: WarningKind::PoorFit,
        parameters: Vec::new(),
        message: format!(
            "the residual ({:.3e}) is {ratio:.1} times the noise of the measured mu_x ({:.3e}, estimated from its second differences): the model does not reproduce this test to its noise, so the intervals (widened by the residual) describe the misfit's parameters, not the truth; look at the residual figure for where it misfits",
            ratio * c.noise_sd.max(NOISE_FLOOR),
            c.noise_sd
        ),
    })
}

/// Wald–Wolfowitz runs of the residuals' signs, over the samples that keep
/// at least half their weight: `(runs, expected, z)`.
pub(crate) fn runs_test(residuals: &[f64]) -> Option<(usize, f64, f64)> {
    let signs: Vec<bool> = residuals
        .iter()
        .filter(|r| **r != 0.0)
        .map(|r| *r > 0.0)
        .collect();
    let n = signs.len();
    let pos = signs.iter().filter(|s| **s).count() as f64;
    let neg = n as f64 - pos;
    if n < 20 || pos == 0.0 || neg == 0.0 {
        return None;
    }
    let runs = 1 + signs.windows(2).filter(|w| w[0] != w[1]).count();
    let nn = n as f64;
    let mean = 2.0 * pos * neg / nn + 1.0;
    let var = (mean - 1.0) * (mean - 2.0) / (nn - 1.0);
    Some((runs, mean, (runs as f64 - mean) / var.sqrt()))
}

/// The largest mean square of the weighted residuals over windows of
/// `len` samples, in units of σ²: `(ratio, first sample, last sample)`.
fn worst_window(r: &[f64], s2: f64, len: usize) -> Option<(f64, usize, usize)> {
    if r.len() < len || s2 <= 0.0 {
        return None;
    }
    let mut acc: f64 = r[..len].iter().map(|v| v * v).sum();
    let mut best = (acc, 0);
    for k in len..r.len() {
        acc += r[k] * r[k] - r[k - len] * r[k - len];
        if acc > best.0 {
            best = (acc, k + 1 - len);
        }
    }
    Some((best.0 / len as f64 / s2, best.1, best.1 + len - 1))
}

/// Runs of one sign (a systematic misfit) and a window of large residuals
/// (a spike: a breakaway the model misses).
fn structure(c: &Context) -> Vec<Warning> {
    let mut w = Vec::new();
    let every = c.independent_every.max(1);
    let kept: Vec<f64> = c
        .residuals
        .iter()
        .zip(c.weights)
        .zip(&c.samples.compared_weights)
        .step_by(every)
        .filter(|((_, w), b)| **w >= 0.5 * **b)
        .map(|((r, _), _)| *r)
        .collect();
    if let Some((runs, mean, z)) = runs_test(&kept)
        && z < -4.0
    {
        w.push(Warning {
            kind: WarningKind::ResidualStructure,
            parameters: Vec::new(),
            message: format!(
                "the residuals change sign {runs} times where independent noise would give {mean:.0} (z = {z:.1}): they follow a systematic misfit, not noise, and the intervals assume noise"
            ),
        });
    }
    let s2 = c.noise_sd.powi(2);
    let len = (50 * every).min(c.residuals.len());
    // 50 nearly independent residuals a window: χ²_50/50 exceeds
    // 1 + 4.5·√(2/50) with probability ≈ 1e-5, a Bonferroni bound of
    // ≈ 0.3 % over 300 windows (more windows raise the limit a little)
    let windows = (c.residuals.len() / len.max(1)).max(1) as f64;
    let limit = 1.0 + (4.5 + 0.5 * windows.log10()) * (2.0 / 50.0f64).sqrt();
    if let Some((ratio, a, b)) = worst_window(c.residuals, s2, len)
        && ratio > limit
    {
        let t = &c.samples.compared_times;
        w.push(Warning {
            kind: WarningKind::ResidualStructure,
            parameters: Vec::new(),
            message: format!(
                "the residuals of t = {:.3}..{:.3} s have {ratio:.1} times the noise variance (independent noise stays below {limit:.2} in any such window): the model misses something there",
                t[a], t[b]
            ),
        });
    }
    w
}

/// Samples beyond 6 σ. The advice names the start-up only where they lie
/// in it; elsewhere they are often the samples that determine the
/// parameters (the breakaway), which a window must not cut out.
fn outliers(c: &Context) -> Option<Warning> {
    let s = c.noise_sd;
    let big: Vec<usize> = (0..c.residuals.len())
        .filter(|&k| c.residuals[k].abs() > 6.0 * s)
        .collect();
    let first = *big.first()?;
    let worst = big
        .iter()
        .copied()
        .max_by(|&a, &b| c.residuals[a].abs().total_cmp(&c.residuals[b].abs()))
        .expect("non-empty");
    let t = &c.samples.compared_times;
    let last = *big.last().expect("non-empty");
    let advice = if t[last] < 0.5 {
        "they lie in the first 0.5 s: a start-up transient the model does not share; a window that starts after it (window = [0.5, ...]) leaves it out"
    } else {
        "do not cut them out with a window unless they are a defect of the measurement: where the model is most sensitive (the breakaway) the samples determine the parameters"
    };
    Some(Warning {
        kind: WarningKind::Outliers,
        parameters: Vec::new(),
        message: format!(
            "{} samples have weighted residuals beyond 6 times the noise ({:.2e}), in t = {:.4}..{:.4} s, the largest {:.4} at t = {:.4} s; {advice}",
            big.len(),
            6.0 * s,
            t[first],
            t[last],
            c.residuals[worst] / c.weights[worst],
            t[worst]
        ),
    })
}

fn at_bound(fitted: &[FittedParameter]) -> Vec<Warning> {
    fitted
        .iter()
        .filter_map(|f| {
            let b = f.at_bound.as_ref()?;
            Some(Warning {
                kind: WarningKind::AtBound,
                parameters: vec![f.key.clone()],
                message: format!(
                    "{} = {} is at its {b} bound: the optimum may lie outside [{}, {}] (widen the bounds); its interval assumes an interior optimum",
                    f.key, f.value, f.lower, f.upper
                ),
            })
        })
        .collect()
}

fn not_determined(fitted: &[FittedParameter]) -> Vec<Warning> {
    fitted
        .iter()
        .filter(|f| !f.determined)
        .map(|f| Warning {
            kind: WarningKind::NotDetermined,
            parameters: vec![f.key.clone()],
            message: format!(
                "{} is not determined by this test: its 95 % interval {} (cut at the bounds [{}, {}]); fix it at a known value or add a test that determines it",
                f.key,
                if f.standard_error.is_finite() {
                    format!("[{}, {}] spans more than half the bounds", f.ci95[0], f.ci95[1])
                } else {
                    "is unbounded (singular Jacobian)".to_string()
                },
                f.lower,
                f.upper
            ),
        })
        .collect()
}

fn insensitive(o: &CalibrationOptions, unc: &Uncertainty) -> Vec<Warning> {
    unc.insensitive
        .iter()
        .map(|&k| Warning {
            kind: WarningKind::Insensitive,
            parameters: vec![o.parameters[k].key.clone()],
            message: format!(
                "{} has no effect on the compared force coefficient (its Jacobian column is zero): the test does not determine it",
                o.parameters[k].key
            ),
        })
        .collect()
}

/// A condition number above `condition_warning`: the parameters of the
/// weakest direction and the combination that is determined.
fn near_singular(
    o: &CalibrationOptions,
    fitted: &[FittedParameter],
    unc: &Uncertainty,
    jacobian: &[f64],
    n: usize,
) -> Option<Warning> {
    if o.parameters.len() < 2
        || !unc.insensitive.is_empty()
        || unc.condition_number <= o.condition_warning
    {
        return None;
    }
    let values: Vec<f64> = fitted.iter().map(|f| f.value).collect();
    let u = stats::unidentified(&o.parameters, &values, jacobian, n, &unc.weakest_direction);
    let keys: Vec<String> = u
        .parameters
        .iter()
        .map(|&k| o.parameters[k].key.clone())
        .collect();
    let corr = if u.parameters.len() == 2 {
        format!(
            ", correlation {:.4}",
            unc.correlation[u.parameters[0]][u.parameters[1]]
        )
    } else {
        String::new()
    };
    Some(Warning {
        kind: WarningKind::NearSingular,
        message: format!(
            "near-singular Jacobian (condition number {:.3e} > {}): the test cannot separate {}{corr}; it determines {}. Their separate values and intervals are not meaningful: fix one of them or add a test that separates them",
            unc.condition_number,
            o.condition_warning,
            keys.join(" and "),
            u.determined
        ),
        parameters: keys,
    })
}

/// Another minimum that fits as well as the best (ΔS/s² below χ²_p(0.95))
/// at other values: the test does not single out the optimum. Minima
/// significantly worse are reported in `minima`, not warned of.
fn several_minima(o: &CalibrationOptions, minima: &[LocalMinimum]) -> Option<Warning> {
    let p = o.parameters.len() as f64;
    let threshold = stats::chi2_quantile_95(p);
    let equal: Vec<&LocalMinimum> = minima
        .iter()
        .skip(1)
        .filter(|m| m.delta_chi2 <= threshold)
        .collect();
    if equal.is_empty() {
        return None;
    }
    let list: Vec<String> = std::iter::once(&minima[0])
        .chain(equal.iter().copied())
        .map(|m| {
            format!(
                "RMS {:.6} at {} (starts {:?})",
                m.rms,
                fmt_values(o, &m.values),
                m.starts
            )
        })
        .collect();
    Some(Warning {
        kind: WarningKind::SeveralMinima,
        parameters: o.parameters.iter().map(|p| p.key.clone()).collect(),
        message: format!(
            "{} other minimum/minima fit as well as the best (ΔS/s² below χ²_{}(0.95) = {threshold:.2}) at other values: the test does not determine these parameters uniquely; {}",
            equal.len(),
            o.parameters.len(),
            list.join("; ")
        ),
    })
}

fn start_failures(o: &CalibrationOptions, starts: &[StartResult]) -> Vec<Warning> {
    let mut w = Vec::new();
    for (i, s) in starts.iter().enumerate() {
        if let Some(e) = &s.error {
            w.push(Warning {
                kind: WarningKind::StartFailed,
                parameters: Vec::new(),
                message: format!("start {i} ({}) failed: {e}", fmt_values(o, &s.start)),
            });
        } else if s.stop == Some(Stop::MaxIterations) {
            w.push(Warning {
                kind: WarningKind::NotConverged,
                parameters: Vec::new(),
                message: format!(
                    "start {i} did not converge in {} iterations (ended at {})",
                    o.max_iterations,
                    fmt_values(o, s.end.as_deref().unwrap_or(&[]))
                ),
            });
        }
    }
    w
}

/// Open profiles and profiles that found a lower minimum.
pub(super) fn profile(f: &FittedParameter, pi: &ProfileInterval) -> Vec<Warning> {
    let mut w = Vec::new();
    for (open, side, bound) in [
        (pi.lower_open, "lower", f.lower),
        (pi.upper_open, "upper", f.upper),
    ] {
        if open {
            w.push(Warning {
                kind: WarningKind::ProfileOpen,
                parameters: vec![f.key.clone()],
                message: format!(
                    "the profile-likelihood interval of {} is open at the {side} side: the data do not exclude values down to {} (the {side} bound {bound} or as far as the profile went)",
                    f.key,
                    if side == "lower" { pi.lower } else { pi.upper }
                ),
            });
        }
    }
    w
}

/// A profile that met a lower sum of squares than the optimum.
pub(super) fn lower_minimum(key: &str, pi: &ProfileInterval, best_cost: f64) -> Option<Warning> {
    (pi.lowest_cost < best_cost * (1.0 - 1e-9)).then(|| Warning {
        kind: WarningKind::ProfileLowerMinimum,
        parameters: vec![key.to_string()],
        message: format!(
            "the profile of {key} met a lower sum of squares ({:.6e} < {:.6e}) at {:?}: the reported optimum is not the global one; rerun with a larger design",
            pi.lowest_cost, best_cost, pi.lowest_values
        ),
    })
}

/// Bootstrap intervals much wider than the default ones (the default
/// interval would mislead), and replicates that failed.
pub(super) fn bootstrap(fitted: &[FittedParameter], failed: usize, asked: usize) -> Vec<Warning> {
    let mut w = Vec::new();
    for f in fitted {
        let Some(b) = &f.bootstrap_ci95 else { continue };
        let ratio = (b.ci95[1] - b.ci95[0]) / (f.ci95[1] - f.ci95[0]);
        if ratio > 1.5 {
            w.push(Warning {
                kind: WarningKind::Bootstrap,
                parameters: vec![f.key.clone()],
                message: format!(
                    "the bootstrap 95 % interval of {} [{:.6}, {:.6}] is {ratio:.1} times as wide as the default one: a rough objective; trust the bootstrap interval",
                    f.key, b.ci95[0], b.ci95[1]
                ),
            });
        }
    }
    if failed > 0 {
        w.push(Warning {
            kind: WarningKind::Bootstrap,
            parameters: Vec::new(),
            message: format!(
                "{failed} of {asked} bootstrap replicates failed or did not converge and were left out"
            ),
        });
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Alternating signs: n runs; one sign change: 2 runs, a large negative z.
    #[test]
    fn the_runs_test_counts_sign_changes() {
        let alt: Vec<f64> = (0..40)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let (runs, mean, z) = runs_test(&alt).unwrap();
        assert_eq!(runs, 40);
        assert!((mean - 21.0).abs() < 1e-12);
        assert!(z > 5.0);
        let step: Vec<f64> = (0..40).map(|k| if k < 20 { 1.0 } else { -1.0 }).collect();
        let (runs, _, z) = runs_test(&step).unwrap();
        assert_eq!(runs, 2);
        assert!(z < -5.0, "{z}");
        assert!(runs_test(&[1.0; 40]).is_none());
    }

    /// A bootstrap interval more than 1.5 times as wide as the default one
    /// is a warning naming the ratio of the widths; 1.2 times is none;
    /// failed replicates are counted in a warning of their own.
    #[test]
    fn a_bootstrap_interval_much_wider_than_the_default_is_a_warning() {
        let with = |ci: [f64; 2], boot: [f64; 2]| FittedParameter {
            key: "friction.mu_v0".into(),
            value: 1.5,
            standard_error: 0.25,
            standard_error_noise: 0.25,
            standard_error_drive: 0.0,
            ci95: ci,
            clipped: None,
            determined: true,
            profile_ci95: None,
            bootstrap_ci95: Some(super::super::bootstrap::BootstrapInterval {
                ci95: boot,
                percentile_ci95: boot,
                standard_error: 0.5,
                widened: true,
                replicates: 10,
            }),
            lower: 0.0,
            upper: 10.0,
            scale: crate::calibrate::Scale::Linear,
            at_bound: None,
        };
        // widths 1 and 2 (the endpoints' sums are 3 and 6)
        let w = bootstrap(&[with([1.0, 2.0], [0.5, 2.5])], 0, 10);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].message.contains("is 2.0 times as wide"),
            "{}",
            w[0].message
        );
        assert_eq!(w[0].parameters, vec!["friction.mu_v0".to_string()]);
        assert!(bootstrap(&[with([1.0, 2.0], [0.9, 2.1])], 0, 10).is_empty());
        let w = bootstrap(&[with([1.0, 2.0], [0.9, 2.1])], 3, 10);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].message.starts_with("3 of 10 bootstrap replicates"),
            "{}",
            w[0].message
        );
    }

    /// A parameter marked at a bound gets a warning that names it, its
    /// value, the bound and the bounds; one inside its bounds gets none.
    #[test]
    fn a_parameter_at_its_bound_is_warned_about_and_one_inside_is_not() {
        let param = |key: &str, value: f64, at: Option<&str>| FittedParameter {
            key: key.into(),
            value,
            standard_error: 0.01,
            standard_error_noise: 0.01,
            standard_error_drive: 0.0,
            ci95: [value - 0.02, value + 0.02],
            clipped: None,
            determined: true,
            profile_ci95: None,
            bootstrap_ci95: None,
            lower: 0.1,
            upper: 0.45,
            scale: crate::calibrate::Scale::Linear,
            at_bound: at.map(String::from),
        };
        let inside = param("friction.mu_v0", 0.3, None);
        assert!(at_bound(std::slice::from_ref(&inside)).is_empty());
        let fitted = [
            inside,
            param("friction.gamma_v", 0.45, Some("upper")),
            param("friction.epsilon_v", 0.1, Some("lower")),
        ];
        let w = at_bound(&fitted);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w.iter().all(|w| w.kind == WarningKind::AtBound));
        assert_eq!(w[0].parameters, vec!["friction.gamma_v".to_string()]);
        assert_eq!(w[1].parameters, vec!["friction.epsilon_v".to_string()]);
        assert!(
            w[0].message.starts_with(
                "friction.gamma_v = 0.45 is at its upper bound: the optimum may lie outside [0.1, 0.45]"
            ),
            "{}",
            w[0].message
        );
        assert!(
            w[1].message
                .starts_with("friction.epsilon_v = 0.1 is at its lower bound"),
            "{}",
            w[1].message
        );
    }

    #[test]
    fn the_worst_window_is_found() {
        let mut r = vec![0.1; 200];
        for v in &mut r[120..130] {
            *v = 1.0;
        }
        let (ratio, a, b) = worst_window(&r, 0.01, 10).unwrap();
        assert_eq!((a, b), (120, 129));
        assert!((ratio - 100.0).abs() < 1e-9);
    }
}
