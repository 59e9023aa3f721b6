//! The multi-start: Latin-hypercube start points, one bounded
//! Levenberg–Marquardt run per start, the grouping of their ends into
//! distinct minima, and the statistics Jacobian at the best.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::objective::{Counted, Objective};
use super::{CalibrationOptions, LocalMinimum, StartResult};
use crate::lsq;
use crate::solver::Method;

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
pub(super) fn run_start(
    obj: &Objective,
    z0: &[f64],
    o: &CalibrationOptions,
) -> (StartResult, Option<lsq::Minimum>) {
    let counted = Counted {
        objective: obj,
        evaluations: AtomicUsize::new(0),
    };
    let lo = lsq::Options {
        max_iterations: o.max_iterations,
        ftol: 1e-8,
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
            let n = m.residuals.len();
            let rms = (m
                .residuals
                .iter()
                .zip(&obj.weights)
                .map(|(r, w)| (r / w).powi(2))
                .sum::<f64>()
                / n as f64)
                .sqrt();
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
                error: Some(e.to_string()),
            },
            None,
        ),
    }
}

/// Groups the ends of the starts into distinct minima: two ends are the
/// same minimum when every unit-box coordinate differs by less than 0.01
/// (1 % of the parameter's range). Sorted by cost, best first.
pub(super) fn group_minima(
    starts: &mut [StartResult],
    ends_z: &[Option<Vec<f64>>],
) -> Vec<LocalMinimum> {
    let mut order: Vec<usize> = (0..starts.len()).filter(|&i| ends_z[i].is_some()).collect();
    order.sort_by(|&a, &b| starts[a].cost.total_cmp(&starts[b].cost));
    let mut minima: Vec<(Vec<f64>, LocalMinimum)> = Vec::new();
    for i in order {
        let z = ends_z[i].as_ref().expect("filtered");
        let found = minima
            .iter()
            .position(|(zm, _)| zm.iter().zip(z).all(|(a, b)| (a - b).abs() < 0.01));
        let k = match found {
            Some(k) => k,
            None => {
                minima.push((
                    z.clone(),
                    LocalMinimum {
                        values: starts[i].end.clone().expect("ended"),
                        rms: starts[i].rms,
                        cost: starts[i].cost,
                        starts: Vec::new(),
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

/// The optimum with residuals and Jacobian recomputed at 1/100 of the fit's
/// tolerances (see docs/decisions.md: at the fit's rtol the forward
/// differences carry 0.3 % solver noise, which would hide a structurally
/// singular pair behind a condition number of a few hundred; at rtol/100
/// the noise is 0.03 %). Falls back to the fit's own where that fails.
pub(super) struct Final {
    pub x: Vec<f64>,
    pub residuals: Vec<f64>,
    pub jacobian: Vec<f64>,
    pub iterations: usize,
    /// Model runs of the recomputation.
    pub iterations_fine: usize,
}

pub(super) fn final_jacobian(obj: &Objective, m: &lsq::Minimum) -> Final {
    let fine = obj.with_tolerances(obj.base.solver.rtol() * 0.01, obj.base.solver.atol() * 0.01);
    let n = m.residuals.len();
    let mut r = vec![0.0; n];
    let mut j = vec![0.0; n * m.x.len()];
    let ok = obj.base.solver.method != Method::Rk4
        && lsq::Problem::residuals(&fine, &m.x, &mut r).is_ok()
        && lsq::Problem::jacobian(&fine, &m.x, &r, &mut j).is_ok();
    let runs = fine.evaluations.load(Ordering::Relaxed);
    if ok {
        Final {
            x: m.x.clone(),
            residuals: r,
            jacobian: j,
            iterations: m.iterations,
            iterations_fine: runs,
        }
    } else {
        Final {
            x: m.x.clone(),
            residuals: m.residuals.clone(),
            jacobian: m.jacobian.clone(),
            iterations: m.iterations,
            iterations_fine: runs,
        }
    }
}
