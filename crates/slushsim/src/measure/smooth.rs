//! Drive conditioning: a penalised cubic smoothing spline whose smoothness is
//! chosen from the data by generalised cross-validation (GCV).
//!
//! A measured drive channel `y_k = g(t_k) + ε_k` (drum speed, tire speed,
//! wheel load, dynamic radius) is replaced by the cubic spline `ĝ` that
//! minimises
//!
//! ```text
//! Σ_k (y_k − ĝ(t_k))² + λ ∫ ĝ''(t)² dt
//! ```
//!
//! over the C² cubic splines on a knot sequence (Reinsch 1967; the
//! penalised regression spline of R's `smooth.spline`). The smoothing
//! parameter λ minimises the GCV score of Craven & Wahba (1979)
//!
//! ```text
//! V(λ) = n·RSS(λ) / (n − tr A(λ))²,      ŷ = A(λ) y
//! ```
//!
//! which estimates the prediction error without knowing the noise level.
//!
//! Why this and not a hand-picked low-pass: a drive sampled at 1 kHz with
//! noise, interpolated sample by sample, makes every sample a kink that the
//! stiff integrator has to resolve (235 077 steps for a 14 s drum test
//! against 471 for the smooth drive), and the noise moves the breakaway;
//! a low-pass needs a cut-off chosen by hand. GCV chooses the smoothing per
//! channel, and a channel that is a straight line plus noise comes out as
//! that straight line (λ → ∞, two degrees of freedom). docs/decisions.md,
//! "Drive conditioning", has the measurements behind the choice.
//!
//! Numerics, as in R's `smooth.spline` (`sslvrg`): the spline is a cubic
//! B-spline series on a subset of the sample times (every sample up to
//! [`SmoothOptions::max_knots`] of them, else evenly spaced samples), the
//! normal equations `(BᵀB + λΩ) c = Bᵀy` are banded (bandwidth 3) and solved
//! by a banded LDLᵀ factorisation, and `tr A = tr((BᵀB + λΩ)⁻¹ BᵀB)` needs
//! only the band of the inverse, computed from the factors by the
//! recursion of Hutchinson & de Hoog (1985): O(n) per trial λ. Time is
//! scaled to [0, 1] so that λ's search range does not depend on the units.
//!
//! ## References
//! - Reinsch C. H. Smoothing by spline functions. Numer. Math. 10 (1967) 177–183.
//! - Craven P., Wahba G. Smoothing noisy data with spline functions.
//!   Numer. Math. 31 (1979) 377–403.
//! - Hutchinson M. F., de Hoog F. R. Smoothing noisy data with spline
//!   functions. Numer. Math. 47 (1985) 99–106.
//! - de Boor C. A Practical Guide to Splines. Springer 1978 (B-splines).

use thiserror::Error;

use super::noise::noise_sd;
use crate::model::Num;
pub use crate::model::signal::KnotSpline;

/// Bandwidth of the normal equations of a cubic B-spline series.
const BW: usize = 3;

/// Settings of [`smoothing_spline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothOptions {
    /// Largest number of knots (default: 1000). With more samples the knots
    /// are evenly spaced samples (every 14th of a 14 s, 1 kHz test: 14 ms
    /// apart, which resolves drive content up to ≈ 30 Hz); the smoothing is
    /// chosen by GCV on every sample either way.
    pub max_knots: usize,
    /// Search range of log10(λ/λ_ref) (default: −10 to 12), λ_ref = tr(BᵀB)/tr(Ω).
    pub log10_range: (f64, f64),
    /// A fixed smoothing parameter λ in the units of the data
    /// (\[signal²·s³\]: the penalty is `λ ∫ ĝ''(t)² dt`) instead of GCV
    /// (default: `None`, GCV).
    pub lambda: Option<f64>,
}

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            max_knots: 1000,
            log10_range: (-10.0, 12.0),
            lambda: None,
        }
    }
}

/// Why a channel could not be smoothed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SmoothError {
    /// Fewer than 4 samples; carries the count.
    #[error("smoothing needs at least 4 samples, got {0}")]
    TooFewSamples(usize),
    /// The time and value lists differ in length.
    #[error("{t} time values but {y} signal values; they must be equal")]
    LengthMismatch {
        /// Number of times.
        t: usize,
        /// Number of values.
        y: usize,
    },
    /// The times do not increase strictly.
    #[error("time must increase strictly, but t[{index}] = {} follows {}", Num(*.t1), Num(*.t0))]
    NotIncreasing {
        /// Index of the later time.
        index: usize,
        /// The earlier time \[s\].
        t0: f64,
        /// The later time \[s\].
        t1: f64,
    },
    /// A time or value is NaN or infinite.
    #[error("value {} at index {index} is not a finite number", Num(*.value))]
    NotFinite {
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The spline's equations are singular at every trial smoothing parameter.
    #[error("the smoothing spline's equations are singular at every trial smoothing (λ)")]
    Singular,
}

/// A smoothed channel and how it was smoothed.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothFit {
    /// The smoothing spline.
    pub spline: KnotSpline,
    /// The smoothing parameter chosen, λ \[signal²·s³\] (the penalty is
    /// `λ ∫ ĝ''(t)² dt`, as SciPy's `make_smoothing_spline` writes it).
    pub lambda: f64,
    /// log10(λ/λ_ref) (see [`SmoothOptions::log10_range`]).
    pub log10_lambda: f64,
    /// Equivalent degrees of freedom tr A [-] (2: a straight line).
    pub edf: f64,
    /// The GCV score at λ \[unit²\].
    pub gcv: f64,
    /// Residual standard deviation sqrt(RSS/(n − tr A)) [unit]: the noise
    /// level the spline left in the samples.
    pub residual_sd: f64,
    /// The noise level from second differences of the raw samples
    /// ([`noise_sd`]) [unit], for comparison.
    pub noise_sd: f64,
    /// Whether λ ended at the upper end of its range (a straight line: the
    /// data show no curvature above their noise).
    pub at_upper_limit: bool,
    /// Fitted values at the samples [unit].
    pub fitted: Vec<f64>,
}

/// The B-spline design of one fit: knots, the 4 basis values of every
/// sample, the banded Gram matrix BᵀB, the penalty Ω and Bᵀy.
struct Design {
    /// Scaled knot sequence with 3 extra copies of each end.
    knots: Vec<f64>,
    /// Index of the first of the 4 non-zero basis functions of each sample.
    first: Vec<usize>,
    /// The 4 basis values of each sample.
    basis: Vec<[f64; 4]>,
    /// Number of basis functions.
    m: usize,
    /// BᵀB, banded: `gram[i][d]` = (i, i + d).
    gram: Vec<[f64; BW + 1]>,
    /// Ω_ij = ∫ B_i'' B_j'' du, banded.
    omega: Vec<[f64; BW + 1]>,
    bty: Vec<f64>,
}

/// Index `i` with `knots[i] <= u < knots[i + 1]`, limited to the last
/// non-empty interval; `knots` has 4 copies of each end.
fn interval(knots: &[f64], u: f64) -> usize {
    let nk = knots.len();
    // interior intervals are knots[3..nk-4]
    let lo = 3;
    let hi = nk - 5;
    if u >= knots[hi] {
        return hi;
    }
    let k = knots[lo..=hi + 1].partition_point(|&x| x <= u);
    (lo + k).saturating_sub(1).clamp(lo, hi)
}

/// Values of the 4 cubic B-splines non-zero on interval `i` at `u`
/// (Cox–de Boor), and their `deriv`-th derivatives for deriv ≤ 2.
fn basis_at(knots: &[f64], i: usize, u: f64, deriv: usize) -> [f64; 4] {
    // triangular table of the B-splines of order 1..=4 on interval i
    let mut n = [[0.0f64; 4]; 4];
    n[0][0] = 1.0;
    for k in 1..4 {
        // order k + 1: functions i-k..=i
        for j in 0..=k {
            let idx = i + j - k; // basis index
            let mut v = 0.0;
            if j >= 1 {
                let (a, b) = (knots[idx], knots[idx + k]);
                if b > a {
                    v += (u - a) / (b - a) * n[k - 1][j - 1];
                }
            }
            if j < k {
                let (a, b) = (knots[idx + 1], knots[idx + k + 1]);
                if b > a {
                    v += (b - u) / (b - a) * n[k - 1][j];
                }
            }
            n[k][j] = v;
        }
    }
    if deriv == 0 {
        return n[3];
    }
    // derivatives from lower-order values: d/du B_{j,p} = p [B_{j,p−1}/(t_{j+p}−t_j) − B_{j+1,p−1}/(t_{j+p+1}−t_{j+1})]
    let lower = 3 - deriv;
    let mut d = [0.0f64; 4];
    d[..=lower].copy_from_slice(&n[lower][..=lower]);
    for k in lower + 1..4 {
        let mut next = [0.0f64; 4];
        for j in 0..=k {
            let idx = i + j - k;
            let mut v = 0.0;
            if j >= 1 {
                let (a, b) = (knots[idx], knots[idx + k]);
                if b > a {
                    v += d[j - 1] / (b - a);
                }
            }
            if j < k {
                let (a, b) = (knots[idx + 1], knots[idx + k + 1]);
                if b > a {
                    v -= d[j] / (b - a);
                }
            }
            next[j] = k as f64 * v;
        }
        d = next;
    }
    d
}

impl Design {
    fn new(u: &[f64], y: &[f64], max_knots: usize) -> Design {
        let n = u.len();
        let nk = n.min(max_knots.max(2));
        // knots at evenly spaced sample indices, the first and last included
        let mut inner: Vec<f64> = (0..nk)
            .map(|j| u[((j as f64) * (n - 1) as f64 / (nk - 1) as f64).round() as usize])
            .collect();
        inner.dedup();
        let mut knots = vec![inner[0]; 3];
        knots.extend_from_slice(&inner);
        knots.extend(std::iter::repeat_n(*inner.last().expect("two knots"), 3));
        let m = inner.len() + 2;
        let mut first = Vec::with_capacity(n);
        let mut basis = Vec::with_capacity(n);
        let mut gram = vec![[0.0; BW + 1]; m];
        let mut bty = vec![0.0; m];
        for (k, &uk) in u.iter().enumerate() {
            let i = interval(&knots, uk);
            let b = basis_at(&knots, i, uk, 0);
            let f = i - 3;
            for a in 0..4 {
                bty[f + a] += b[a] * y[k];
                for c in a..4 {
                    gram[f + a][c - a] += b[a] * b[c];
                }
            }
            first.push(f);
            basis.push(b);
        }
        // Ω: B'' is linear on each interval, so the two-point Gauss rule
        // integrates the products exactly
        let mut omega = vec![[0.0; BW + 1]; m];
        let g = 0.5 / 3f64.sqrt();
        for i in 3..knots.len() - 4 {
            let (a, b) = (knots[i], knots[i + 1]);
            if b <= a {
                continue;
            }
            let h = b - a;
            for s in [0.5 - g, 0.5 + g] {
                let d2 = basis_at(&knots, i, a + s * h, 2);
                let f = i - 3;
                for p in 0..4 {
                    for q in p..4 {
                        omega[f + p][q - p] += 0.5 * h * d2[p] * d2[q];
                    }
                }
            }
        }
        Design {
            knots,
            first,
            basis,
            m,
            gram,
            omega,
            bty,
        }
    }

    fn trace(a: &[[f64; BW + 1]]) -> f64 {
        a.iter().map(|r| r[0]).sum()
    }
}

/// Banded LDLᵀ of a symmetric matrix stored as `a[i][d]` = (i, i + d);
/// `l[i][d]` = L(i + d, i) for d ≥ 1. `None` if a pivot is not positive.
fn ldlt(a: &[[f64; BW + 1]]) -> Option<(Vec<f64>, Vec<[f64; BW + 1]>)> {
    let m = a.len();
    let mut d = vec![0.0; m];
    let mut l = vec![[0.0; BW + 1]; m];
    for j in 0..m {
        // d_j = a_jj − Σ_k L_jk² d_k
        let mut s = a[j][0];
        for k in j.saturating_sub(BW)..j {
            let ljk = l[k][j - k];
            s -= ljk * ljk * d[k];
        }
        if !(s > 0.0 && s.is_finite()) {
            return None;
        }
        d[j] = s;
        // L_ij for i = j+1..j+BW
        for i in j + 1..(j + BW + 1).min(m) {
            let mut s = a[j][i - j];
            for k in i.saturating_sub(BW)..j {
                s -= l[k][i - k] * l[k][j - k] * d[k];
            }
            l[j][i - j] = s / d[j];
        }
    }
    Some((d, l))
}

/// Solves `L D Lᵀ x = b` in place.
fn ldlt_solve(d: &[f64], l: &[[f64; BW + 1]], b: &mut [f64]) {
    let m = d.len();
    for i in 0..m {
        let mut s = b[i];
        for k in i.saturating_sub(BW)..i {
            s -= l[k][i - k] * b[k];
        }
        b[i] = s;
    }
    for i in 0..m {
        b[i] /= d[i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..(i + BW + 1).min(m) {
            s -= l[i][k - i] * b[k];
        }
        b[i] = s;
    }
}

/// The band of the inverse of `L D Lᵀ`, `z[i][d]` = (i, i + d), by the
/// recursion `Z_ij = δ_ij/d_i − Σ_{k>i} L_ki Z_kj` (Hutchinson & de Hoog).
fn inverse_band(d: &[f64], l: &[[f64; BW + 1]]) -> Vec<[f64; BW + 1]> {
    let m = d.len();
    let mut z = vec![[0.0; BW + 1]; m];
    let get = |z: &Vec<[f64; BW + 1]>, i: usize, j: usize| {
        if i <= j { z[i][j - i] } else { z[j][i - j] }
    };
    for i in (0..m).rev() {
        let top = (i + BW).min(m - 1);
        for j in (i..=top).rev() {
            let mut s = if i == j { 1.0 / d[i] } else { 0.0 };
            for k in i + 1..=top {
                s -= l[i][k - i] * get(&z, k, j);
            }
            z[i][j - i] = s;
        }
    }
    z
}

/// One trial smoothing: coefficients, RSS and tr A.
struct Trial {
    coef: Vec<f64>,
    rss: f64,
    edf: f64,
    gcv: f64,
}

fn trial(des: &Design, y: &[f64], lambda: f64) -> Option<Trial> {
    let a: Vec<[f64; BW + 1]> = des
        .gram
        .iter()
        .zip(&des.omega)
        .map(|(g, o)| {
            let mut r = [0.0; BW + 1];
            for d in 0..=BW {
                r[d] = g[d] + lambda * o[d];
            }
            r
        })
        .collect();
    let (d, l) = ldlt(&a)?;
    let mut coef = des.bty.clone();
    ldlt_solve(&d, &l, &mut coef);
    let z = inverse_band(&d, &l);
    // tr((BᵀB + λΩ)⁻¹ BᵀB) = Σ_ij Z_ij G_ij over the band
    let mut edf = 0.0;
    for i in 0..des.m {
        edf += z[i][0] * des.gram[i][0];
        for dd in 1..=BW {
            edf += 2.0 * z[i][dd] * des.gram[i][dd];
        }
    }
    let mut rss = 0.0;
    for k in 0..y.len() {
        let f = des.first[k];
        let fit: f64 = (0..4).map(|a| des.basis[k][a] * coef[f + a]).sum();
        rss += (y[k] - fit).powi(2);
    }
    let n = y.len() as f64;
    let gcv = n * rss / (n - edf).powi(2);
    // near interpolation (tr A → n) GCV tends to 0/0, and rounding makes a
    // spurious minimum there: such a λ leaves no samples to judge the noise
    // by, so it is not a candidate
    let usable = gcv.is_finite() && n - edf > 0.05 * n;
    (usable && coef.iter().all(|c| c.is_finite())).then_some(Trial {
        coef,
        rss,
        edf,
        gcv,
    })
}

/// Checks the samples of a channel.
fn check(t: &[f64], y: &[f64]) -> Result<(), SmoothError> {
    if t.len() != y.len() {
        return Err(SmoothError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if t.len() < 4 {
        return Err(SmoothError::TooFewSamples(t.len()));
    }
    for (k, (&tk, &yk)) in t.iter().zip(y).enumerate() {
        for v in [tk, yk] {
            if !v.is_finite() {
                return Err(SmoothError::NotFinite { index: k, value: v });
            }
        }
        if k > 0 && tk <= t[k - 1] {
            return Err(SmoothError::NotIncreasing {
                index: k,
                t0: t[k - 1],
                t1: tk,
            });
        }
    }
    Ok(())
}

/// The GCV smoothing spline of the samples `(t_k, y_k)`.
///
/// # Example
/// ```
/// use slushsim::measure::smooth::{smoothing_spline, SmoothOptions};
/// // a straight line with alternating ±0.1 "noise": GCV keeps the line
/// let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
/// let y: Vec<f64> = t.iter().enumerate()
///     .map(|(k, x)| 1.0 + 2.0 * x + if k % 2 == 0 { 0.1 } else { -0.1 })
///     .collect();
/// let s = smoothing_spline(&t, &y, &SmoothOptions::default()).unwrap();
/// assert!((s.edf - 2.0).abs() < 0.01);
/// assert!((s.fitted[100] - 3.0).abs() < 0.01);
/// ```
pub fn smoothing_spline(t: &[f64], y: &[f64], o: &SmoothOptions) -> Result<SmoothFit, SmoothError> {
    check(t, y)?;
    let n = t.len();
    let (t0, t1) = (t[0], t[n - 1]);
    let span = t1 - t0;
    let u: Vec<f64> = t.iter().map(|x| (x - t0) / span).collect();
    let des = Design::new(&u, y, o.max_knots);
    let lambda_ref = Design::trace(&des.gram) / Design::trace(&des.omega);
    let at = |s: f64| trial(&des, y, lambda_ref * 10f64.powf(s));
    let (lo, hi) = o.log10_range;
    let s = match o.lambda {
        // λ_t = λ_u·span³: ∫ (d²g/du²)² du = span³ ∫ (d²g/dt²)² dt
        Some(l) => (l / span.powi(3) / lambda_ref).log10(),
        None => gcv_minimum(&at, lo, hi)?,
    };
    let best = at(s).ok_or(SmoothError::Singular)?;
    let fitted: Vec<f64> = (0..n)
        .map(|k| {
            let f = des.first[k];
            (0..4).map(|a| des.basis[k][a] * best.coef[f + a]).sum()
        })
        .collect();
    let spline = knot_form(&des, &best.coef, t0, span);
    Ok(SmoothFit {
        spline,
        lambda: lambda_ref * 10f64.powf(s) * span.powi(3),
        log10_lambda: s,
        edf: best.edf,
        gcv: best.gcv,
        residual_sd: (best.rss / (n as f64 - best.edf).max(1.0)).sqrt(),
        noise_sd: noise_sd(y),
        at_upper_limit: o.lambda.is_none() && s >= hi - 0.5,
        fitted,
    })
}

/// The minimum of the GCV score over log10(λ/λ_ref) ∈ [lo, hi]: a grid of
/// steps of 0.25, then a golden-section search between the best grid
/// point's neighbours.
fn gcv_minimum(at: &dyn Fn(f64) -> Option<Trial>, lo: f64, hi: f64) -> Result<f64, SmoothError> {
    let steps = ((hi - lo) / 0.25).ceil() as usize;
    let grid: Vec<(f64, f64)> = (0..=steps)
        .map(|j| lo + (hi - lo) * j as f64 / steps as f64)
        .filter_map(|s| at(s).map(|tr| (s, tr.gcv)))
        .collect();
    let &(s_best, _) = grid
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or(SmoothError::Singular)?;
    let step = (hi - lo) / steps as f64;
    let mut a = (s_best - step).max(lo);
    let mut b = (s_best + step).min(hi);
    let score = |s: f64| at(s).map_or(f64::INFINITY, |tr| tr.gcv);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (score(c), score(d));
    for _ in 0..40 {
        if fc <= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = score(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = score(d);
        }
    }
    let s = if fc <= fd { c } else { d };
    // keep the grid's best if the refinement did not improve on it
    Ok(if score(s) > score(s_best) { s_best } else { s })
}

/// The B-spline series as values and second derivatives at its knots, in
/// the original time.
fn knot_form(des: &Design, coef: &[f64], t0: f64, span: f64) -> KnotSpline {
    let nk = des.knots.len();
    let inner = &des.knots[3..nk - 3];
    let mut values = Vec::with_capacity(inner.len());
    let mut curvatures = Vec::with_capacity(inner.len());
    for &u in inner {
        let i = interval(&des.knots, u);
        let f = i - 3;
        let b0 = basis_at(&des.knots, i, u, 0);
        let b2 = basis_at(&des.knots, i, u, 2);
        values.push((0..4).map(|a| b0[a] * coef[f + a]).sum());
        // d²/dt² = d²/du² / span²
        curvatures.push((0..4).map(|a| b2[a] * coef[f + a]).sum::<f64>() / (span * span));
    }
    KnotSpline::from_parts(
        inner.iter().map(|u| t0 + u * span).collect(),
        values,
        curvatures,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::synth::Rng;

    /// The partition of unity and the derivative identities of the basis:
    /// Σ B_i = 1, Σ B_i' = 0, Σ B_i'' = 0 anywhere inside.
    #[test]
    fn the_basis_is_a_partition_of_unity() {
        let u: Vec<f64> = (0..11).map(|k| (k as f64 / 10.0).powi(2)).collect();
        let des = Design::new(&u, &[0.0; 11], 100);
        for x in [0.0, 0.003, 0.2, 0.5, 0.77, 0.999, 1.0] {
            let i = interval(&des.knots, x);
            for (deriv, expect) in [(0, 1.0), (1, 0.0), (2, 0.0)] {
                let s: f64 = basis_at(&des.knots, i, x, deriv).iter().sum();
                assert!((s - expect).abs() < 1e-9, "x = {x}, d{deriv}: {s}");
            }
        }
    }

    /// The basis derivatives against central differences of the values.
    #[test]
    fn basis_derivatives_match_differences() {
        let u: Vec<f64> = (0..9).map(|k| k as f64 / 8.0).collect();
        let des = Design::new(&u, &[0.0; 9], 100);
        let x = 0.4;
        let i = interval(&des.knots, x);
        let h = 1e-5;
        let v = |x: f64| basis_at(&des.knots, i, x, 0);
        let d = |x: f64| basis_at(&des.knots, i, x, 1);
        let d1 = d(x);
        let d2 = basis_at(&des.knots, i, x, 2);
        for a in 0..4 {
            let fd1 = (v(x + h)[a] - v(x - h)[a]) / (2.0 * h);
            let fd2 = (d(x + h)[a] - d(x - h)[a]) / (2.0 * h);
            assert!((fd1 - d1[a]).abs() < 1e-6, "{a}: {fd1} vs {}", d1[a]);
            assert!((fd2 - d2[a]).abs() < 1e-4, "{a}: {fd2} vs {}", d2[a]);
        }
    }

    /// Banded LDLᵀ, its solve and the band of the inverse against a dense
    /// inverse of the same matrix.
    #[test]
    fn banded_factor_solve_and_inverse_band() {
        let m = 9;
        let mut a = vec![[0.0; BW + 1]; m];
        for i in 0..m {
            a[i][0] = 6.0 + i as f64;
            for d in 1..=BW {
                a[i][d] = 1.0 / (d as f64 + 1.0) + 0.1 * i as f64;
            }
        }
        let dense = |i: usize, j: usize| {
            let (p, q) = if i <= j { (i, j) } else { (j, i) };
            if q - p <= BW { a[p][q - p] } else { 0.0 }
        };
        let mut full = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                full[i * m + j] = dense(i, j);
            }
        }
        let inv = crate::lsq::inverse(&full, m).unwrap();
        let (d, l) = ldlt(&a).unwrap();
        let z = inverse_band(&d, &l);
        for i in 0..m {
            for dd in 0..=BW.min(m - 1 - i) {
                let e = inv[i * m + i + dd];
                assert!(
                    (z[i][dd] - e).abs() < 1e-12,
                    "({i},{}) {} vs {e}",
                    i + dd,
                    z[i][dd]
                );
            }
        }
        let mut b: Vec<f64> = (0..m).map(|k| k as f64 - 3.0).collect();
        let x_dense: Vec<f64> = (0..m)
            .map(|i| (0..m).map(|j| inv[i * m + j] * b[j]).sum())
            .collect();
        ldlt_solve(&d, &l, &mut b);
        for i in 0..m {
            assert!((b[i] - x_dense[i]).abs() < 1e-12);
        }
    }

    /// A cubic polynomial is a spline of the space: λ → 0 reproduces it, and
    /// the knot form evaluates it, its slope and its integral exactly.
    #[test]
    fn the_knot_form_reproduces_a_cubic_and_integrates_it() {
        let t: Vec<f64> = (0..40).map(|k| 1.0 + k as f64 * 0.05).collect();
        let f = |x: f64| 2.0 - x + 0.5 * x * x - 0.2 * x * x * x;
        let df = |x: f64| -1.0 + x - 0.6 * x * x;
        let int = |x: f64| 2.0 * x - 0.5 * x * x + x * x * x / 6.0 - 0.05 * x.powi(4);
        let y: Vec<f64> = t.iter().map(|&x| f(x)).collect();
        let u: Vec<f64> = t.iter().map(|x| (x - 1.0) / 1.95).collect();
        // 10 knots for 40 samples: the least-squares cubic spline (λ = 0)
        let des = Design::new(&u, &y, 10);
        let tr = trial(&des, &y, 0.0).unwrap();
        assert!(tr.rss < 1e-18, "rss {}", tr.rss);
        let sp = knot_form(&des, &tr.coef, 1.0, 1.95);
        for x in [1.0, 1.013, 1.5, 2.2, 2.949] {
            let (v, d) = sp.eval(x);
            assert!((v - f(x)).abs() < 1e-9, "{x}: {v} vs {}", f(x));
            assert!((d - df(x)).abs() < 1e-7, "{x}: {d} vs {}", df(x));
            // ∫₀ˣ = the first value held on [0, 1], then the cubic
            let expect = f(1.0) * 1.0 + int(x) - int(1.0);
            assert!((sp.integral(x) - expect).abs() < 1e-9, "{x}");
        }
        assert_eq!(sp.eval(0.5), (sp.values[0], 0.0));
        assert!((sp.values[0] - f(1.0)).abs() < 1e-12);
        assert_eq!(sp.eval(3.0), (sp.values[sp.values.len() - 1], 0.0));
        let past = f(1.0) + int(2.95) - int(1.0) + f(2.95) * 0.55;
        assert!(
            (sp.integral(3.5) - past).abs() < 1e-9,
            "{} vs {past}",
            sp.integral(3.5)
        );
    }

    /// A straight line under white noise comes back as the line (λ at the
    /// top of its range, 2 degrees of freedom), and the residual level is
    /// the noise.
    #[test]
    fn a_line_in_noise_comes_back_as_the_line() {
        let mut rng = Rng(5);
        let n = 3000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let truth = |x: f64| 13.0 + 0.3 * x;
        let y: Vec<f64> = t.iter().map(|&x| truth(x) + 0.01 * rng.normal()).collect();
        let s = smoothing_spline(&t, &y, &SmoothOptions::default()).unwrap();
        assert!(s.edf < 2.5, "edf {}", s.edf);
        let err = (t
            .iter()
            .zip(&s.fitted)
            .map(|(&x, f)| (f - truth(x)).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        assert!(err < 0.03 * 0.01 * 10.0, "rms error {err}");
        assert!(
            (s.residual_sd / 0.01 - 1.0).abs() < 0.05,
            "{}",
            s.residual_sd
        );
        assert!((s.noise_sd / 0.01 - 1.0).abs() < 0.1, "{}", s.noise_sd);
    }

    /// A curved signal (a sine of 2 periods) in noise: the GCV spline is
    /// within 0.3 σ of the truth in RMS, and far better than the samples.
    #[test]
    fn a_curved_signal_in_noise_is_recovered_to_a_fraction_of_the_noise() {
        let mut rng = Rng(11);
        let n = 2000;
        let sigma = 0.05;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let truth = |x: f64| (2.0 * std::f64::consts::PI * x).sin();
        let y: Vec<f64> = t.iter().map(|&x| truth(x) + sigma * rng.normal()).collect();
        let s = smoothing_spline(&t, &y, &SmoothOptions::default()).unwrap();
        let err = (t
            .iter()
            .zip(&s.fitted)
            .map(|(&x, f)| (f - truth(x)).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        assert!(err < 0.3 * sigma, "rms error {err} vs σ {sigma}");
        assert!(s.edf > 4.0 && s.edf < 40.0, "edf {}", s.edf);
        // the knot form gives the same values as the fit at the samples
        for k in (0..n).step_by(97) {
            assert!((s.spline.eval(t[k]).0 - s.fitted[k]).abs() < 1e-9);
        }
    }

    /// The data of tests/reference/smoothing_spline_scipy.py.
    fn scipy_data(n: usize) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let y = t
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let e = (((k * 7919) % 101) as f64 / 100.0 - 0.5) * 0.2;
                (1.3 * x).sin() + 0.5 * x + e
            })
            .collect();
        (t, y)
    }

    /// Against SciPy 1.17.1's `make_smoothing_spline` (every sample a knot,
    /// as here for n ≤ max_knots): at SciPy's λ the spline and its slope
    /// agree to 1e-9 (the same minimisation problem, solved another way);
    /// the GCV choice of λ agrees within 5 % (both search a flat minimum
    /// numerically) and the spline within 2e-4 (a twentieth of the noise).
    #[test]
    // SciPy's printed values, as printed (tests/reference/smoothing_spline_scipy.py)
    #[allow(clippy::excessive_precision, clippy::type_complexity)]
    fn agrees_with_scipy_make_smoothing_spline() {
        let cases: [(usize, f64, [(f64, f64, f64); 5]); 2] = [
            (
                60,
                2.499211575796884e-02,
                [
                    (0.000000, -1.019229451967255e-02, 1.842521955499950e+00),
                    (0.123000, 2.154840411593021e-01, 1.818641021419841e+00),
                    (0.300000, 5.280006325319752e-01, 1.703023593467357e+00),
                    (0.531000, 9.120809561173653e-01, 1.652857234468842e+00),
                    (0.590000, 1.009670014626035e+00, 1.655061426284708e+00),
                ],
            ),
            (
                300,
                7.799225762481647e-02,
                [
                    (0.000000, 1.813613484979448e-03, 1.794807530788094e+00),
                    (0.123000, 2.221116231836153e-01, 1.782351351577071e+00),
                    (1.500000, 1.677738095340196e+00, 1.800170135607402e-02),
                    (2.691000, 1.004627040284023e+00, -7.189560066917811e-01),
                    (2.990000, 8.035204616276060e-01, -6.499199787089532e-01),
                ],
            ),
        ];
        for (n, lam, points) in cases {
            let (t, y) = scipy_data(n);
            let fixed = SmoothOptions {
                lambda: Some(lam),
                ..SmoothOptions::default()
            };
            let s = smoothing_spline(&t, &y, &fixed).unwrap();
            assert!((s.lambda / lam - 1.0).abs() < 1e-12);
            for (x, v, d) in points {
                let (sv, sd) = s.spline.eval(x);
                assert!((sv - v).abs() < 1e-9, "n = {n}, x = {x}: {sv} vs {v}");
                // the slope is held at the last knot; compare just inside
                if x < t[n - 1] {
                    assert!((sd - d).abs() < 1e-7, "n = {n}, x = {x}: {sd} vs {d}");
                }
            }
            let g = smoothing_spline(&t, &y, &SmoothOptions::default()).unwrap();
            assert!(
                (g.lambda / lam - 1.0).abs() < 0.05,
                "n = {n}: λ {} vs {lam}",
                g.lambda
            );
            for (x, v, _) in points {
                let gv = g.spline.eval(x).0;
                assert!((gv - v).abs() < 2e-4, "n = {n}, x = {x}: {gv} vs {v}");
            }
        }
    }

    #[test]
    fn bad_samples_are_refused() {
        let o = SmoothOptions::default();
        assert_eq!(
            smoothing_spline(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], &o).unwrap_err(),
            SmoothError::TooFewSamples(3)
        );
        assert!(matches!(
            smoothing_spline(&[0.0, 1.0, 1.0, 2.0], &[1.0; 4], &o).unwrap_err(),
            SmoothError::NotIncreasing { index: 2, .. }
        ));
        assert!(matches!(
            smoothing_spline(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 1.0, 1.0], &o).unwrap_err(),
            SmoothError::NotFinite { index: 1, .. }
        ));
        assert!(matches!(
            smoothing_spline(&[0.0, 1.0, 2.0, 3.0], &[1.0; 3], &o).unwrap_err(),
            SmoothError::LengthMismatch { t: 4, y: 3 }
        ));
    }
}
