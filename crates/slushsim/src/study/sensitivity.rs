//! Sobol' indices from a Saltelli design (docs/model.md does not cover it; the issue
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

/// An estimate with its bootstrap interval (NaN where the index is not
/// defined: an output without variance, fewer than two usable base
/// samples; written to JSON as `null` and read back as NaN).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Estimate {
    /// The estimate [-].
    #[serde(deserialize_with = "nan_from_null")]
    pub value: f64,
    /// Lower end of the bootstrap interval [-].
    #[serde(deserialize_with = "nan_from_null")]
    pub low: f64,
    /// Upper end of the bootstrap interval [-].
    #[serde(deserialize_with = "nan_from_null")]
    pub high: f64,
}

/// serde_json writes a NaN as `null`; this reads it back as NaN (without
/// it a study with one constant metric could not be loaded again).
pub(crate) fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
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
    /// Var([f_A, f_B]) (NaN with fewer than two usable base samples).
    #[serde(deserialize_with = "nan_from_null")]
    pub variance: f64,
    /// First-order indices S_j, one per parameter.
    pub first: Vec<Estimate>,
    /// Total indices S_Tj, one per parameter.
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
pub(crate) fn sobol_indices(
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

    /// The estimators and the variance that normalises them, against a
    /// reference written from the formulas of the module doc on a tiny
    /// design whose outputs are arbitrary numbers laid out by hand: for
    /// base sample i the rows are A_i, AB_i^(1), AB_i^(2), BA_i^(1),
    /// BA_i^(2), B_i (k = 2, second order).
    #[test]
    fn estimators_and_variance_equal_a_hand_written_reference() {
        let s = Saltelli {
            n: 3,
            k: 2,
            second_order: true,
        };
        //          A     AB1   AB2  BA1   BA2   B
        let rows = [
            [1.0, 2.5, 0.5, 3.0, -1.0, 4.0],
            [2.0, -0.5, 1.5, 0.0, 2.0, -1.5],
            [0.5, 1.0, 3.5, 2.5, 1.0, 3.0],
        ];
        let y: Vec<f64> = rows.iter().flatten().copied().collect();
        let ind = sobol_indices(&s, &y, 20, 0.9, 1);
        let n = 3.0;
        let (fa, fb): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[0], r[5])).unzip();
        let mean = (fa.iter().sum::<f64>() + fb.iter().sum::<f64>()) / (2.0 * n);
        // the population variance of the 2n values of f_A and f_B
        let var = fa
            .iter()
            .chain(&fb)
            .map(|v| (v - mean).powi(2))
            .sum::<f64>()
            / (2.0 * n);
        assert!((mean - 1.5).abs() < 1e-15, "{mean}");
        assert!(
            (ind.variance - var).abs() < 1e-14,
            "{} vs {var}",
            ind.variance
        );
        assert!((var - (32.5 / 6.0 - 1.5 * 1.5)).abs() < 1e-13, "{var}");
        for j in 0..2 {
            let ab = |r: &[f64; 6]| r[1 + j];
            let s1 = rows
                .iter()
                .map(|r| (r[5] - mean) * (ab(r) - r[0]))
                .sum::<f64>()
                / n
                / var;
            let st = rows.iter().map(|r| (r[0] - ab(r)).powi(2)).sum::<f64>() / (2.0 * n) / var;
            let (e1, et) = (ind.first[j].value, ind.total[j].value);
            assert!((e1 - s1).abs() < 1e-13, "S1_{j}: {e1} vs {s1}");
            assert!((et - st).abs() < 1e-13, "ST_{j}: {et} vs {st}");
        }
        let s1: Vec<f64> = ind.first.iter().map(|e| e.value).collect();
        let s12 = rows
            .iter()
            .map(|r| (r[3] - mean) * (r[2] - mean) - (r[0] - mean) * (r[5] - mean))
            .sum::<f64>()
            / n
            / var
            - s1[0]
            - s1[1];
        let got = ind.second.as_ref().unwrap();
        assert_eq!(got.len(), 1);
        assert_eq!((got[0].0, got[0].1), (0, 1));
        assert!(
            (got[0].2.value - s12).abs() < 1e-13,
            "S12 {:?} vs {s12}",
            got[0]
        );
        assert_eq!(ind.samples_used, 3);
        // a constant offset changes no index (the estimators are centred)
        let shifted: Vec<f64> = y.iter().map(|v| v + 1e3).collect();
        let moved = sobol_indices(&s, &shifted, 20, 0.9, 1);
        for j in 0..2 {
            assert!((moved.first[j].value - ind.first[j].value).abs() < 1e-9);
            assert!((moved.total[j].value - ind.total[j].value).abs() < 1e-9);
        }
    }

    /// Saltelli's layout on independent uniform draws (the bootstrap's
    /// model of the sampling): A_i, AB_i^(j), [BA_i^(j)], B_i.
    fn iid_design(s: &Saltelli, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut rows = Vec::with_capacity(s.runs());
        for _ in 0..s.n {
            let a: Vec<f64> = (0..s.k).map(|_| rng.random()).collect();
            let b: Vec<f64> = (0..s.k).map(|_| rng.random()).collect();
            rows.push(a.clone());
            for j in 0..s.k {
                let mut r = a.clone();
                r[j] = b[j];
                rows.push(r);
            }
            if s.second_order {
                for j in 0..s.k {
                    let mut r = b.clone();
                    r[j] = a[j];
                    rows.push(r);
                }
            }
            rows.push(b);
        }
        rows
    }

    fn ishigami_unit(u: &[f64]) -> f64 {
        let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
        ishigami(&x)
    }

    /// The percentile interval is taken at the confidence asked for: with
    /// the same resamples (same seed) the 50 % interval lies inside the
    /// 95 % one, and for a bootstrap distribution near normal their widths
    /// are in the ratio z(0.975)/z(0.75) = 1.960/0.674 = 2.91 (±15 % here:
    /// 4000 resamples, a mildly skewed distribution); a level taken as
    /// 1 − c instead of (1 − c)/2 on each side gives 3.5 or more, a level
    /// ignored 1.
    #[test]
    fn the_interval_has_the_asked_confidence_level() {
        let s = Saltelli {
            n: 1024,
            k: 3,
            second_order: false,
        };
        let y: Vec<f64> = iid_design(&s, 3).iter().map(|u| ishigami_unit(u)).collect();
        let wide = sobol_indices(&s, &y, 4000, 0.95, 9);
        let narrow = sobol_indices(&s, &y, 4000, 0.5, 9);
        for (what, w, n) in [
            ("S1", &wide.first, &narrow.first),
            ("ST", &wide.total, &narrow.total),
        ] {
            for j in 0..3 {
                let (w, n) = (w[j], n[j]);
                assert_eq!(w.value, n.value);
                assert!(
                    w.low < n.low && n.high < w.high,
                    "{what}_{j}: {n:?} not inside {w:?}"
                );
                let ratio = (w.high - w.low) / (n.high - n.low);
                eprintln!("{what}_{j}: 95 %/50 % width ratio {ratio:.3}");
                assert!(
                    (ratio / 2.906 - 1.0).abs() < 0.15,
                    "{what}_{j}: 95 %/50 % width ratio {ratio:.3}, normal 2.906"
                );
            }
        }
    }

    /// How often the intervals at level `c` of the six first- and total-order
    /// Ishigami indices cover the exact values over `seeds` designs of
    /// n = 256 (`design(seed)` gives the unit points).
    fn coverage(design: &dyn Fn(u64) -> Vec<Vec<f64>>, c: f64, seeds: u64) -> [[usize; 3]; 2] {
        let s = Saltelli {
            n: 256,
            k: 3,
            second_order: false,
        };
        let (first, total) = ishigami_exact();
        let mut covered = [[0usize; 3]; 2];
        for seed in 0..seeds {
            let y: Vec<f64> = design(seed).iter().map(|u| ishigami_unit(u)).collect();
            let ind = sobol_indices(&s, &y, 400, c, seed);
            for j in 0..3 {
                covered[0][j] += ind.first[j].holds(first[j]) as usize;
                covered[1][j] += ind.total[j].holds(total[j]) as usize;
            }
        }
        covered
    }

    /// Coverage over seeds: on independent designs (what the bootstrap over
    /// base samples assumes) the intervals of every Ishigami index cover the
    /// exact value in about the asked share of 120 seeds, at 95 % and at
    /// 50 % (the level at which a wrong level shows most). The bound is
    /// binomial: the count lies within 4 standard deviations of 120·c
    /// (±9.5 at 95 %, ±22 at 50 %). `--nocapture` prints the counts.
    #[test]
    fn intervals_cover_the_exact_indices_at_their_level_over_seeds() {
        let s = Saltelli {
            n: 256,
            k: 3,
            second_order: false,
        };
        let seeds = 120;
        for c in [0.95, 0.5] {
            let covered = coverage(&|seed| iid_design(&s, 100 + seed), c, seeds);
            eprintln!(
                "independent designs, {c}: S1 covered in {:?}, ST in {:?} of {seeds}",
                covered[0], covered[1]
            );
            let m = seeds as f64;
            let sd = (m * c * (1.0 - c)).sqrt();
            for (what, cov) in ["S1", "ST"].iter().zip(covered) {
                for j in 0..3 {
                    let k = cov[j] as f64;
                    assert!(
                        (k - m * c).abs() <= 4.0 * sd,
                        "{what}_{j} at {c}: covered in {k} of {m} seeds, expected {:.0} ± {:.1}",
                        m * c,
                        4.0 * sd
                    );
                }
            }
        }
    }

    /// On the scrambled Sobol' designs a study runs, the estimates are more
    /// accurate than on independent draws, so the intervals cover at least
    /// their level (one-sided binomial bound: no fewer than 120·c − 4 sd of
    /// 120 scrambling seeds); docs/decisions.md, "Tests of the statistics".
    #[test]
    fn intervals_on_scrambled_designs_cover_at_least_their_level() {
        let s = Saltelli {
            n: 256,
            k: 3,
            second_order: false,
        };
        let seeds = 120;
        for c in [0.95, 0.5] {
            let covered = coverage(&|seed| s.unit_points(seed as u32 + 1), c, seeds);
            eprintln!(
                "scrambled Sobol' designs, {c}: S1 covered in {:?}, ST in {:?} of {seeds}",
                covered[0], covered[1]
            );
            let m = seeds as f64;
            let low = m * c - 4.0 * (m * c * (1.0 - c)).sqrt();
            for (what, cov) in ["S1", "ST"].iter().zip(covered) {
                for j in 0..3 {
                    assert!(
                        cov[j] as f64 >= low,
                        "{what}_{j} at {c}: covered in {} of {m} scrambled designs, at least {low:.1} expected",
                        cov[j]
                    );
                }
            }
        }
    }

    /// The exact Ishigami indices (a = 7, b = 0.1) from its variance
    /// decomposition: V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = 8b²π⁸/225.
    fn ishigami_exact() -> ([f64; 3], [f64; 3]) {
        let (a, b) = (7.0f64, 0.1f64);
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = 8.0 * b * b * PI.powi(8) / 225.0;
        let v = v1 + v2 + v13;
        ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
    }

    #[test]
    fn the_exact_ishigami_indices_are_the_published_ones() {
        let (first, total) = ishigami_exact();
        for (got, want) in first.iter().zip([0.3139, 0.4424, 0.0]) {
            assert!((got - want).abs() < 5e-5, "{got} vs {want}");
        }
        for (got, want) in total.iter().zip([0.5576, 0.4424, 0.2437]) {
            assert!((got - want).abs() < 5e-5, "{got} vs {want}");
        }
    }

    /// Undefined indices (a constant output) survive a round trip through
    /// JSON as NaN, so sensitivity.json reads back.
    #[test]
    fn undefined_indices_read_back_from_json_as_nan() {
        let s = Saltelli {
            n: 8,
            k: 2,
            second_order: true,
        };
        let ind = sobol_indices(&s, &vec![0.25; s.runs()], 20, 0.9, 0);
        assert_eq!(ind.variance, 0.0);
        assert!(ind.first[0].value.is_nan() && ind.total[1].high.is_nan());
        let json = serde_json::to_string(&ind).unwrap();
        assert!(json.contains("\"value\":null"), "{json}");
        let back: Indices = serde_json::from_str(&json).unwrap();
        assert!(
            back.first
                .iter()
                .chain(&back.total)
                .all(|e| e.value.is_nan() && e.low.is_nan() && e.high.is_nan())
        );
        assert!(back.second.unwrap()[0].2.value.is_nan());
        let few = sobol_indices(&s, &vec![f64::NAN; s.runs()], 20, 0.9, 0);
        let back: Indices = serde_json::from_str(&serde_json::to_string(&few).unwrap()).unwrap();
        assert!(back.variance.is_nan() && back.samples_used == 0);
    }

    /// Two usable base samples are the fewest the indices are defined on:
    /// with two the variance and indices are those of the formulas by hand
    /// (k = 1: the rows A_i, AB_i^(1), B_i); with one, or none, every
    /// estimate is NaN (a single sample has a variance but no index).
    #[test]
    fn two_usable_base_samples_give_indices_and_one_gives_none() {
        let s = Saltelli {
            n: 4,
            k: 1,
            second_order: false,
        };
        //            A    AB1  B
        let rows = [
            [1.0, 3.0, 2.0],
            [f64::NAN, 0.0, 1.0],
            [4.0, 0.5, 1.5],
            [2.0, 1.0, f64::NAN],
        ];
        let y: Vec<f64> = rows.iter().flatten().copied().collect();
        let ind = sobol_indices(&s, &y, 20, 0.9, 3);
        assert_eq!(ind.samples_used, 2);
        // f_A, f_B of samples 0 and 2: 1, 2, 4, 1.5; mean 2.125
        let mean = 8.5 / 4.0;
        let var = [1.0f64, 2.0, 4.0, 1.5]
            .iter()
            .map(|v| (v - mean).powi(2))
            .sum::<f64>()
            / 4.0;
        assert!(
            (ind.variance - var).abs() < 1e-15,
            "{} vs {var}",
            ind.variance
        );
        // S_1 = mean((f_B − f̄)(f_AB − f_A))/V, S_T1 = mean((f_A − f_AB)²)/(2V)
        let s1 = ((2.0 - mean) * (3.0 - 1.0) + (1.5 - mean) * (0.5 - 4.0)) / 2.0 / var;
        let st = ((1.0f64 - 3.0).powi(2) + (4.0f64 - 0.5).powi(2)) / 4.0 / var;
        assert!(
            (ind.first[0].value - s1).abs() < 1e-14,
            "{:?} vs {s1}",
            ind.first[0]
        );
        assert!(
            (ind.total[0].value - st).abs() < 1e-14,
            "{:?} vs {st}",
            ind.total[0]
        );
        assert!(ind.first[0].low.is_finite() && ind.total[0].high.is_finite());
        // sample 2 failed too: one left
        let mut one = y.clone();
        one[s.b(2)] = f64::NAN;
        let ind = sobol_indices(&s, &one, 20, 0.9, 3);
        assert_eq!(ind.samples_used, 1);
        assert!(ind.variance.is_nan(), "{}", ind.variance);
        for e in ind.first.iter().chain(&ind.total) {
            assert!(
                e.value.is_nan() && e.low.is_nan() && e.high.is_nan(),
                "{e:?}"
            );
        }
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

    #[test]
    fn the_percentile_interval_interpolates_between_order_statistics() {
        // the squares 0, 1, 4, …, 100, shuffled, with a failed resample: the
        // linear interpolation between order statistics (NumPy's default
        // percentile) puts the 25th percentile at 4 + 0.5·(9 − 4) = 6.5 and
        // the 75th at 49 + 0.5·(64 − 49) = 56.5
        let boot = [
            49.0,
            0.0,
            100.0,
            9.0,
            f64::NAN,
            1.0,
            64.0,
            36.0,
            4.0,
            81.0,
            16.0,
            25.0,
        ];
        let e = interval(7.0, boot.to_vec(), 0.5);
        assert_eq!((e.value, e.low, e.high), (7.0, 6.5, 56.5), "{e:?}");
        // at 0.8 the ends fall on order statistics: the 10th and 90th, 1 and 81
        let e = interval(7.0, boot.to_vec(), 0.8);
        assert!(
            (e.low - 1.0).abs() < 1e-12 && (e.high - 81.0).abs() < 1e-12,
            "{e:?}"
        );
        assert!(interval(1.0, vec![f64::NAN], 0.9).low.is_nan());
    }
}
