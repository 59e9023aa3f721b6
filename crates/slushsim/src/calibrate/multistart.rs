//! The local phase: one bounded Levenberg–Marquardt run per start, and the
//! grouping of their ends into distinct minima, in units of each end's own
//! uncertainty.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::objective::{Counted, Residuals};
use super::{CalibrationOptions, LocalMinimum, StartResult};
use crate::lsq;

/// Points of a Latin hypercube in `[0, 1]^p`: `k` strata per dimension, one
/// point in each, the strata of every dimension in a seeded random order.
pub fn latin_hypercube(k: usize, p: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = crate::measure::synth::Rng(seed);
    let mut pts = vec![vec![0.0; p]; k];
    for d in 0..p {
        let mut perm: Vec<usize> = (0..k).collect();
        for i in (1..k).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            perm.swap(i, j);
        }
        for (i, pt) in pts.iter_mut().enumerate() {
            pt[d] = (perm[i] as f64 + rng.uniform() * (1.0 - 1e-12)) / k as f64;
        }
    }
    pts
}

/// Runs one start from unit-box point `z0`.
///
/// It stops when an accepted step lowers the sum of squares by less than
/// `chi2` times its expected value per residual (`ftol = chi2/n`, so
/// `ΔS < chi2·σ²` for `S ≈ nσ²`): a change of the objective below the
/// noise's resolution (χ² changes of 0.1 move a parameter by a third of a
/// standard error at most), not a change of the model's rounding.
pub(super) fn run_start<R: Residuals + ?Sized>(
    obj: &R,
    z0: &[f64],
    o: &CalibrationOptions,
    chi2: f64,
) -> (StartResult, Option<lsq::Minimum>) {
    let counted = Counted {
        objective: obj,
        evaluations: AtomicUsize::new(0),
    };
    let n = obj.residual_count().max(1) as f64;
    let lo = lsq::Options {
        max_iterations: o.max_iterations,
        ftol: (chi2 / n).min(1e-3),
        xtol: 1e-6,
        lower: vec![0.0; z0.len()],
        upper: vec![1.0; z0.len()],
        ..lsq::Options::default()
    };
    let res = lsq::minimize(&counted, z0, &lo);
    let evaluations = counted.evaluations.load(Ordering::Relaxed);
    let start = obj.values(z0);
    match res {
        Ok(m) => {
            let rms = (m.cost / m.residuals.len().max(1) as f64).sqrt();
            (
                StartResult {
                    start,
                    end: Some(obj.values(&m.x)),
                    rms,
                    cost: m.cost,
                    iterations: m.iterations,
                    evaluations,
                    failed_trials: m.failed_trials,
                    stop: Some(m.stop),
                    minimum: None,
                    stalled: m.x == z0,
                    error: None,
                },
                Some(m),
            )
        }
        Err(e) => (
            StartResult {
                start,
                end: None,
                rms: f64::NAN,
                cost: f64::NAN,
                iterations: 0,
                evaluations,
                failed_trials: 0,
                stop: None,
                minimum: None,
                stalled: false,
                error: Some(e.to_string()),
            },
            None,
        ),
    }
}

/// Standard errors in unit-box coordinates of an end, `s²(JᵀJ)⁻¹` with
/// `s² = S/(n − p)` (NaN where JᵀJ is singular).
pub(super) fn unit_errors(m: &lsq::Minimum) -> Vec<f64> {
    let p = m.x.len();
    match lsq::covariance(&m.jacobian, &m.residuals, p) {
        Some(c) => (0..p).map(|k| c[k * p + k].max(0.0).sqrt()).collect(),
        None => vec![f64::NAN; p],
    }
}

/// Groups the ends of the starts into distinct minima, best (lowest cost)
/// first. Two ends are one minimum when every coordinate differs by less
/// than 3 standard errors of either end ([`unit_errors`]; at least 1e-6 of
/// the range): where the data cannot tell them apart. Their costs may
/// still differ by a few χ² units where the objective is rough (a
/// stick–slip transient): the position decides, not the cost. Each
/// minimum's `delta_chi2` says how much worse than the best it fits. A
/// stalled start (it stopped where it started) is no minimum.
pub(super) fn group_minima(
    starts: &mut [StartResult],
    ends: &[Option<lsq::Minimum>],
    n: usize,
) -> Vec<LocalMinimum> {
    let mut order: Vec<usize> = (0..starts.len())
        .filter(|&i| ends[i].is_some() && !starts[i].stalled)
        .collect();
    order.sort_by(|&a, &b| starts[a].cost.total_cmp(&starts[b].cost));
    let Some(&first) = order.first() else {
        return Vec::new();
    };
    let p = ends[first].as_ref().map_or(1, |m| m.x.len());
    let s2 = starts[first].cost / n.saturating_sub(p).max(1) as f64;
    let errors: Vec<Option<Vec<f64>>> = ends.iter().map(|e| e.as_ref().map(unit_errors)).collect();
    let mut minima: Vec<(usize, LocalMinimum)> = Vec::new();
    for i in order {
        let z = &ends[i].as_ref().expect("filtered").x;
        let se_i = errors[i].as_ref().expect("filtered");
        let found = minima.iter().position(|(j, _)| {
            let zj = &ends[*j].as_ref().expect("representative").x;
            let se_j = errors[*j].as_ref().expect("representative");
            (0..z.len()).all(|k| {
                let tol = 3.0 * se_i[k].max(se_j[k]).max(1e-6);
                !tol.is_nan() && (z[k] - zj[k]).abs() <= tol
            })
        });
        let k = match found {
            Some(k) => k,
            None => {
                minima.push((
                    i,
                    LocalMinimum {
                        values: starts[i].end.clone().expect("ended"),
                        rms: starts[i].rms,
                        cost: starts[i].cost,
                        starts: Vec::new(),
                        delta_chi2: (starts[i].cost - starts[first].cost) / s2,
                    },
                ));
                minima.len() - 1
            }
        };
        minima[k].1.starts.push(i);
        starts[i].minimum = Some(k);
    }
    minima.into_iter().map(|(_, m)| m).collect()
}
