//! The global phase: the objective on a space-filling design over the
//! bounds, so that the local refinements start in the basins of the lowest
//! minima rather than wherever a start value happens to lie.
//!
//! The design is a seeded Latin hypercube of `D` points in the unit box
//! (one point per stratum in every dimension), its first point replaced by
//! the start values; every point is one model run, all in parallel
//! (rayon). The local phase then starts from the lowest points that are
//! distinct: farther apart than half a stratum, `0.5·D^(−1/p)` in every
//! coordinate's largest difference, so that two starts do not walk down the
//! same slope (measured on the 14 s twin of docs/decisions.md: from one
//! start at the start values the fit ended in one of 4 minima, RMS 0.0044
//! to 0.026; from the lowest of 16 design points it reached the lowest).

use rayon::prelude::*;

use super::CalibrationOptions;
use super::multistart::latin_hypercube;
use super::objective::Objective;
use super::result::DesignPoint;

/// A point of the design in unit-box coordinates with its cost (∞ where the
/// model failed).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Evaluated {
    pub z: Vec<f64>,
    pub cost: f64,
    pub rms: f64,
}

/// The design of `o` evaluated on `obj`, in design order.
pub(super) fn evaluate(obj: &Objective, o: &CalibrationOptions) -> Vec<Evaluated> {
    let p = o.parameters.len();
    let d = o.design_points();
    let mut zs = latin_hypercube(d, p, o.seed);
    zs[0] = o
        .parameters
        .iter()
        .map(|q| q.to_unit(q.start_value()))
        .collect();
    zs.into_par_iter()
        .map(|z| {
            let mut r = vec![0.0; obj.weights.len()];
            match obj.model_mu(&obj.values(&z)) {
                Ok(mu) => {
                    obj.residuals_of(&mu, &mut r);
                    Evaluated {
                        cost: r.iter().map(|v| v * v).sum(),
                        rms: obj.rms_of(&mu),
                        z,
                    }
                }
                Err(_) => Evaluated {
                    z,
                    cost: f64::INFINITY,
                    rms: f64::NAN,
                },
            }
        })
        .collect()
}

/// The lowest `k` distinct points of `design` (see the module docs),
/// lowest first; failed points are never chosen.
pub(super) fn starts(design: &[Evaluated], k: usize) -> Vec<Vec<f64>> {
    let p = design.first().map_or(1, |e| e.z.len()).max(1);
    let min_gap = 0.5 * (design.len().max(1) as f64).powf(-1.0 / p as f64);
    let mut order: Vec<usize> = (0..design.len())
        .filter(|&i| design[i].cost.is_finite())
        .collect();
    order.sort_by(|&a, &b| design[a].cost.total_cmp(&design[b].cost));
    let mut chosen: Vec<Vec<f64>> = Vec::new();
    for i in order {
        if chosen.len() == k {
            break;
        }
        let z = &design[i].z;
        let distinct = chosen.iter().all(|c| {
            c.iter()
                .zip(z)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                > min_gap
        });
        if distinct {
            chosen.push(z.clone());
        }
    }
    chosen
}

/// The design as reported (values, RMS).
pub(super) fn report(obj: &Objective, design: &[Evaluated]) -> Vec<DesignPoint> {
    design
        .iter()
        .map(|e| DesignPoint {
            values: obj.values(&e.z),
            rms: e.rms,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(z: [f64; 2], cost: f64) -> Evaluated {
        Evaluated {
            z: z.to_vec(),
            cost,
            rms: cost.sqrt(),
        }
    }

    /// The lowest point first, a close neighbour of it skipped, a failed
    /// point never chosen.
    #[test]
    fn starts_are_the_lowest_distinct_points() {
        // 16 points: min gap 0.5·16^(−1/2) = 0.125
        let mut d: Vec<Evaluated> = (0..12)
            .map(|i| pt([0.05 + 0.07 * i as f64, 0.9], 10.0 + i as f64))
            .collect();
        d.push(pt([0.5, 0.5], 1.0));
        d.push(pt([0.55, 0.45], 1.5));
        d.push(pt([0.1, 0.1], f64::INFINITY));
        d.push(pt([0.9, 0.1], 2.0));
        let s = starts(&d, 3);
        assert_eq!(s[0], vec![0.5, 0.5]);
        assert_eq!(s[1], vec![0.9, 0.1]);
        assert_eq!(s[2], vec![0.05, 0.9]);
        assert_eq!(starts(&d, 1).len(), 1);
    }
}
