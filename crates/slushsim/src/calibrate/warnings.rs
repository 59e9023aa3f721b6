//! The honest part of a calibration: what the numbers cannot be trusted for.

use super::profile::{CHI2_1_95, ProfileInterval};
use super::stats::{self, Uncertainty};
use super::{CalibrationOptions, FittedParameter, LocalMinimum, StartResult, Warning, WarningKind};
use crate::lsq::Stop;

fn fmt_values(o: &CalibrationOptions, v: &[f64]) -> String {
    o.parameters
        .iter()
        .zip(v)
        .map(|(p, x)| format!("{} = {:.5}", p.short_name(), x))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Bounds, identifiability, minima and failed starts.
pub(super) fn collect(
    o: &CalibrationOptions,
    fitted: &[FittedParameter],
    starts: &[StartResult],
    minima: &[LocalMinimum],
    unc: &Uncertainty,
    jacobian: &[f64],
    n: usize,
) -> Vec<Warning> {
    let mut w = at_bound(fitted);
    w.extend(insensitive(o, unc));
    w.extend(near_singular(o, fitted, unc, jacobian, n));
    w.extend(several_minima(o, minima, n));
    w.extend(start_failures(o, starts));
    w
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
                    "{} = {} is at its {b} bound: the optimum may lie outside [{}, {}] (widen the bounds); its linearised interval assumes an interior optimum",
                    f.key, f.value, f.lower, f.upper
                ),
            })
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

/// Starts that ended in different minima, and how many of those are
/// significantly worse than the best (ΔS/s² above χ²₁(0.95)·p).
fn several_minima(o: &CalibrationOptions, minima: &[LocalMinimum], n: usize) -> Option<Warning> {
    if minima.len() < 2 {
        return None;
    }
    let list: Vec<String> = minima
        .iter()
        .map(|m| {
            format!(
                "RMS {:.6} at {} (starts {:?})",
                m.rms,
                fmt_values(o, &m.values),
                m.starts
            )
        })
        .collect();
    let p = o.parameters.len();
    let s2 = minima[0].cost / (n - p) as f64;
    let worse = minima[1..]
        .iter()
        .filter(|m| (m.cost - minima[0].cost) / s2 > CHI2_1_95 * p as f64)
        .count();
    let equal = minima.len() - 1 - worse;
    let equal_note = if equal > 0 {
        format!(
            " {equal} of the others fit as well as the best (ΔS/s² below {:.1}) at other values: the test does not determine these parameters separately;",
            CHI2_1_95 * p as f64
        )
    } else {
        String::new()
    };
    Some(Warning {
        kind: WarningKind::SeveralMinima,
        parameters: o.parameters.iter().map(|p| p.key.clone()).collect(),
        message: format!(
            "the starts ended in {} different minima ({} of them significantly worse than the best);{equal_note} {}",
            minima.len(),
            worse,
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

/// Samples whose residual exceeds 6 residual standard deviations (a
/// start-up transient, a spike, or a time the model cannot follow).
pub(super) fn outliers(
    times: &[f64],
    residuals: &[f64],
    weights: &[f64],
    s: f64,
) -> Option<Warning> {
    let big: Vec<usize> = (0..residuals.len())
        .filter(|&k| residuals[k].abs() > 6.0 * s)
        .collect();
    let first = *big.first()?;
    let worst = big
        .iter()
        .copied()
        .max_by(|&a, &b| residuals[a].abs().total_cmp(&residuals[b].abs()))
        .expect("non-empty");
    Some(Warning {
        kind: WarningKind::Outliers,
        parameters: Vec::new(),
        message: format!(
            "{} samples have residuals beyond 6 residual standard deviations ({:.2e}), the first at t = {:.4} s, the largest {:.4} at t = {:.4} s: a start-up transient or outliers dominate the sum of squares; exclude them with --window T0:T1",
            big.len(),
            6.0 * s,
            times[first],
            residuals[worst] / weights[worst],
            times[worst]
        ),
    })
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
            "the profile of {key} met a lower sum of squares ({:.6e} < {:.6e}) at {:?}: the reported optimum is not the global one; rerun with more starts",
            pi.lowest_cost, best_cost, pi.lowest_values
        ),
    })
}

/// Bootstrap intervals much wider than the linearised ones (the linearised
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
                    "the bootstrap 95 % interval of {} [{:.6}, {:.6}] is {ratio:.1} times as wide as the linearised one: noise in the drive channels or a rough objective; trust the bootstrap interval",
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
