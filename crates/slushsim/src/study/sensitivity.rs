//! Sobol' indices from a Saltelli design (MODEL.md is silent; the issue
//! names the estimators): with f_A, f_B and f_AB^(j) the outputs at the rows
//! of [`Saltelli`] and V = Var([f_A, f_B]),
//!
//! - first order (Saltelli et al. 2010, Table 2 (b)):
//!   S_j = mean((f_B − f̄) · (f_AB^(j) − f_A)) / V, with f̄ the mean of
//!   [f_A, f_B]: centring f_B leaves the expectation unchanged (E f_AB = E f_A)
//!   and makes the estimate independent of an offset of f, whose variance
//!   otherwise grows with f̄²/V (a force coefficient of 0.24 ± 0.002)
//! - total order (Jansen 1999; Saltelli et al. 2010, Table 2 (f)):
//!   S_Tj = mean((f_A − f_AB^(j))²) / (2V)
//! - second order (Saltelli 2002), on f − f̄ likewise:
//!   S_jl = mean(f_BA^(j) · f_AB^(l) − f_A · f_B) / V − S_j − S_l
//!
//! Confidence intervals: percentile bootstrap over the base samples (each
//! resample draws N base samples with replacement and recomputes V and the
//! indices). A base sample with a failed or non-finite run in any of its
//! rows is left out of every estimate.
//!
//! ## References
//! - A. Saltelli et al., Comput. Phys. Commun. 181 (2010) 259–270.
//! - M. J. W. Jansen, Comput. Phys. Commun. 117 (1999) 35–43.
//! - A. Saltelli, Comput. Phys. Commun. 145 (2002) 280–297.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::design::Saltelli;

/// An estimate with its bootstrap interval.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

impl Estimate {
    /// The interval holds `x`.
    pub fn holds(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// The indices of one output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Indices {
    /// Base samples used (all rows finite).
    pub samples_used: usize,
    /// Var([f_A, f_B]).
    pub variance: f64,
    pub first: Vec<Estimate>,
    pub total: Vec<Estimate>,
    /// S_jl for j < l, row-major over the pairs, when the design has them.
    pub second: Option<Vec<(usize, usize, Estimate)>>,
}

struct Point {
    first: Vec<f64>,
    total: Vec<f64>,
    second: Vec<f64>,
}

fn estimate(s: &Saltelli, y: &[f64], base: &[usize]) -> Point {
    let k = s.k;
    let m = base.len() as f64;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for &i in base {
        for v in [y[s.a(i)], y[s.b(i)]] {
            sum += v;
            sum2 += v * v;
        }
    }
    let mean = sum / (2.0 * m);
    let var = sum2 / (2.0 * m) - mean * mean;
    let mut first = vec![0.0; k];
    let mut total = vec![0.0; k];
    for &i in base {
        let (a, b) = (y[s.a(i)], y[s.b(i)]);
        for j in 0..k {
            let ab = y[s.ab(i, j)];
            // centred f_B: same expectation, far smaller variance when |mean| ≫ sd
            first[j] += (b - mean) * (ab - a);
            total[j] += (a - ab) * (a - ab);
        }
    }
    for j in 0..k {
        first[j] /= m * var;
        total[j] /= 2.0 * m * var;
    }
    let mut second = Vec::new();
    if s.second_order {
        for j in 0..k {
            for l in j + 1..k {
                let mut acc = 0.0;
                for &i in base {
                    let c = |r: usize| y[r] - mean;
                    acc += c(s.ba(i, j)) * c(s.ab(i, l)) - c(s.a(i)) * c(s.b(i));
                }
                second.push(acc / (m * var) - first[j] - first[l]);
            }
        }
    }
    Point {
        first,
        total,
        second,
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    sorted[lo] + (x - lo as f64) * (sorted[hi] - sorted[lo])
}

fn interval(value: f64, mut boot: Vec<f64>, confidence: f64) -> Estimate {
    boot.retain(|v| v.is_finite());
    boot.sort_by(f64::total_cmp);
    let a = (1.0 - confidence) / 2.0;
    Estimate {
        value,
        low: percentile(&boot, a),
        high: percentile(&boot, 1.0 - a),
    }
}

/// First, total (and second) order indices of the output `y` (one value per
/// design row, NaN for a failed run) with `resamples` bootstrap resamples
/// at `confidence`, seeded by `seed`.
pub fn sobol_indices(
    s: &Saltelli,
    y: &[f64],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Indices {
    let base: Vec<usize> = (0..s.n)
        .filter(|&i| (s.a(i)..s.a(i) + s.stride()).all(|r| y.get(r).is_some_and(|v| v.is_finite())))
        .collect();
    let k = s.k;
    let nan = Estimate {
        value: f64::NAN,
        low: f64::NAN,
        high: f64::NAN,
    };
    let pairs: Vec<(usize, usize)> = (0..k)
        .flat_map(|j| (j + 1..k).map(move |l| (j, l)))
        .collect();
    let empty = |variance| Indices {
        samples_used: base.len(),
        variance,
        first: vec![nan; k],
        total: vec![nan; k],
        second: s
            .second_order
            .then(|| pairs.iter().map(|&(j, l)| (j, l, nan)).collect()),
    };
    if base.len() < 2 {
        return empty(f64::NAN);
    }
    let p = estimate(s, y, &base);
    let variance = {
        let v: Vec<f64> = base.iter().flat_map(|&i| [y[s.a(i)], y[s.b(i)]]).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64
    };
    if !(variance > 0.0 && variance.is_finite()) {
        return empty(variance);
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut boot_first = vec![Vec::with_capacity(resamples); k];
    let mut boot_total = vec![Vec::with_capacity(resamples); k];
    let mut boot_second = vec![Vec::with_capacity(resamples); pairs.len()];
    let mut sample = vec![0usize; base.len()];
    for _ in 0..resamples {
        for slot in sample.iter_mut() {
            *slot = base[rng.random_range(0..base.len())];
        }
        let b = estimate(s, y, &sample);
        for j in 0..k {
            boot_first[j].push(b.first[j]);
            boot_total[j].push(b.total[j]);
        }
        for (q, v) in b.second.iter().enumerate() {
            boot_second[q].push(*v);
        }
    }
    Indices {
        samples_used: base.len(),
        variance,
        first: (0..k)
            .map(|j| interval(p.first[j], std::mem::take(&mut boot_first[j]), confidence))
            .collect(),
        total: (0..k)
            .map(|j| interval(p.total[j], std::mem::take(&mut boot_total[j]), confidence))
            .collect(),
        second: s.second_order.then(|| {
            pairs
                .iter()
                .enumerate()
                .map(|(q, &(j, l))| {
                    (
                        j,
                        l,
                        interval(p.second[q], std::mem::take(&mut boot_second[q]), confidence),
                    )
                })
                .collect()
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn ishigami(x: &[f64]) -> f64 {
        let (a, b) = (7.0, 0.1);
        x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
    }

    #[test]
    fn ishigami_indices_are_within_their_intervals() {
        let s = Saltelli {
            n: 4096,
            k: 3,
            second_order: true,
        };
        let y: Vec<f64> = s
            .unit_points(1)
            .iter()
            .map(|u| {
                let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
                ishigami(&x)
            })
            .collect();
        let ind = sobol_indices(&s, &y, 500, 0.95, 1);
        // analytic values (a = 7, b = 0.1)
        let first = [0.3139, 0.4424, 0.0];
        let total = [0.5576, 0.4424, 0.2437];
        for j in 0..3 {
            let (f, t) = (ind.first[j], ind.total[j]);
            assert!(f.holds(first[j]), "S1_{j} = {f:?}, analytic {}", first[j]);
            assert!(t.holds(total[j]), "ST_{j} = {t:?}, analytic {}", total[j]);
            assert!(f.high - f.low < 0.1 && t.high - t.low < 0.1, "{f:?} {t:?}");
        }
        // S13 = ST1 - S1 = 0.2437, the others 0
        let s2 = ind.second.unwrap();
        let want = [(0, 1, 0.0), (0, 2, 0.2437), (1, 2, 0.0)];
        for ((j, l, e), (wj, wl, w)) in s2.iter().zip(want) {
            assert_eq!((*j, *l), (wj, wl));
            assert!(
                (e.value - w).abs() < 0.05,
                "S2_{j}{l} = {e:?}, analytic {w}"
            );
        }
    }

    #[test]
    fn linear_model_indices_are_the_squared_coefficient_shares() {
        // y = Σ c_j x_j, x_j ~ U(0, 1) independent: S_j = S_Tj = c_j² / Σ c².
        let c = [1.0, 2.0, 0.5, 0.0];
        let s = Saltelli {
            n: 2048,
            k: 4,
            second_order: false,
        };
        let y: Vec<f64> = s
            .unit_points(5)
            .iter()
            .map(|u| u.iter().zip(c).map(|(x, c)| c * x).sum())
            .collect();
        let ind = sobol_indices(&s, &y, 500, 0.95, 2);
        let sum: f64 = c.iter().map(|c| c * c).sum();
        for j in 0..4 {
            let w = c[j] * c[j] / sum;
            assert!(ind.first[j].holds(w), "S1_{j} {:?} vs {w}", ind.first[j]);
            assert!(ind.total[j].holds(w), "ST_{j} {:?} vs {w}", ind.total[j]);
            assert!((ind.total[j].value - w).abs() < 0.02);
        }
        // the Jansen total index of an input that does nothing is exactly 0
        assert_eq!(ind.total[3].value, 0.0);
    }

    #[test]
    fn failed_runs_drop_their_base_sample() {
        let s = Saltelli {
            n: 64,
            k: 2,
            second_order: false,
        };
        let mut y: Vec<f64> = s.unit_points(0).iter().map(|u| u[0] + u[1]).collect();
        y[s.ab(3, 1)] = f64::NAN;
        let ind = sobol_indices(&s, &y, 50, 0.9, 0);
        assert_eq!(ind.samples_used, 63);
        assert!(ind.first[0].value.is_finite());
        let flat = vec![1.0; s.runs()];
        assert!(sobol_indices(&s, &flat, 50, 0.9, 0).first[0].value.is_nan());
    }
}
