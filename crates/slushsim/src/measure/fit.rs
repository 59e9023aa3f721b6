//! Least-squares fit of the longitudinal Magic Formula (Pacejka)
//!
//! ```text
//! μ_x(S) = D·sin(C·atan(B·x − E·(B·x − atan(B·x)))) + S_v,   x = S + S_h
//! ```
//!
//! to measured `(S_x, μ_x)` points, by the Levenberg–Marquardt method of
//! [`crate::lsq`] (shared with the model calibration) with the analytic
//! Jacobian. Standard errors come from the
//! covariance `s²·(JᵀJ)⁻¹` at the optimum, `s² = SSR/(n − p)`.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::lsq::{Minimum, Options, Problem, covariance, minimize};

/// Magic Formula coefficients.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct MagicFormula {
    /// Stiffness factor B [-].
    pub b: f64,
    /// Shape factor C [-].
    pub c: f64,
    /// Peak value D [-].
    pub d: f64,
    /// Curvature factor E [-].
    pub e: f64,
    /// Horizontal shift S_h [-].
    pub sh: f64,
    /// Vertical shift S_v [-].
    pub sv: f64,
}

impl MagicFormula {
    /// From (B, C, D, E, S_h, S_v).
    pub(crate) fn from_params(p: [f64; 6]) -> Self {
        MagicFormula {
            b: p[0],
            c: p[1],
            d: p[2],
            e: p[3],
            sh: p[4],
            sv: p[5],
        }
    }

    /// (B, C, D, E, S_h, S_v).
    pub fn params(&self) -> [f64; 6] {
        [self.b, self.c, self.d, self.e, self.sh, self.sv]
    }

    /// μ_x at slip `s`.
    pub fn eval(&self, s: f64) -> f64 {
        let bx = self.b * (s + self.sh);
        self.d * (self.c * (bx - self.e * (bx - bx.atan())).atan()).sin() + self.sv
    }

    /// Gradient of μ_x at slip `s` in (B, C, D, E, S_h, S_v) (the value is
    /// [`eval`](Self::eval)'s: the residuals use that one).
    fn grad(&self, s: f64) -> [f64; 6] {
        let x = s + self.sh;
        let bx = self.b * x;
        let at = bx.atan();
        let phi = bx - self.e * (bx - at);
        let ap = phi.atan();
        let arg = self.c * ap;
        let (sn, cs) = arg.sin_cos();
        let dphi_dbx = 1.0 - self.e * (1.0 - 1.0 / (1.0 + bx * bx));
        let dap = 1.0 / (1.0 + phi * phi);
        let common = self.d * cs * self.c * dap * dphi_dbx;
        [
            common * x,
            self.d * cs * ap,
            sn,
            self.d * cs * self.c * dap * (-(bx - at)),
            common * self.b,
            1.0,
        ]
    }
}

/// A fit with its uncertainty.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FitResult {
    /// The fitted Magic Formula coefficients (B, C, D, E, S_h, S_v) of μ(S_x).
    pub coefficients: MagicFormula,
    /// Standard errors of (B, C, D, E, S_h, S_v); 0 for parameters held fixed.
    pub standard_errors: MagicFormula,
    /// Root-mean-square residual [-].
    pub rms: f64,
    /// Number of points fitted.
    pub points: usize,
    /// Levenberg–Marquardt iterations of the run that reached this optimum
    /// from its start (see [`fit_magic_formula`]).
    pub iterations: usize,
    /// Whether the shifts were fitted.
    pub shifts: bool,
    /// Why the coefficients may not mean what they say ([`check_determined`])
    /// and why the curve may not represent the data ([`check_quality`]).
    #[serde(default)]
    pub warnings: Vec<FitWarning>,
    /// The noise standard deviation of the points about the curve [-]
    /// ([`residual_noise`]; NaN with fewer than 3 points).
    #[serde(default)]
    pub noise: f64,
}

impl FitResult {
    /// Whether a warning says the curve does not represent the data (poor
    /// fit, structured residuals, a missed peak, a cusp): the `.tir` is
    /// then marked `DO NOT USE AS IS`.
    pub fn poor(&self) -> bool {
        self.warnings.iter().any(|w| {
            !matches!(
                w,
                FitWarning::Undetermined { .. } | FitWarning::PeakOutsideData { .. }
            )
        })
    }
}

impl FitResult {
    /// The first warning that a coefficient is not determined, if any: the
    /// curve then fits the data but its shape need not mean anything (e.g.
    /// data at one slip, which any B, C and E pass through).
    pub fn undetermined(&self) -> Option<&FitWarning> {
        self.warnings
            .iter()
            .find(|w| matches!(w, FitWarning::Undetermined { .. }))
    }
}

/// A fit that converged but that the data do not pin down.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FitWarning {
    /// A coefficient's standard error exceeds its limit: the data do not determine it.
    #[error(
        "{name} = {value:.4e} ± {standard_error:.2e}: the standard error exceeds {limit}, so the data do not determine {name}"
    )]
    Undetermined {
        /// The coefficient, e.g. `E`.
        name: String,
        /// Its fitted value.
        value: f64,
        /// Its standard error.
        standard_error: f64,
        /// What the standard error was compared with.
        limit: String,
    },
    /// The fitted curve still rises at the end of the data: the data never reach its peak, so D and the curve beyond are extrapolated.
    #[error(
        "the fitted curve peaks outside the data: it still rises at S_x = {edge:.4e}, the end of the data (S_x from {s_min:.4e} to {s_max:.4e}); the data never reach the peak, so D and the curve beyond S_x = {edge:.4e} are extrapolated"
    )]
    PeakOutsideData {
        /// The slip at the end of the data where the curve still rises [-].
        edge: f64,
        /// The smallest slip of the data [-].
        s_min: f64,
        /// The largest slip of the data [-].
        s_max: f64,
    },
    /// The RMS residual is well above the noise of the data: the Magic Formula does not represent them.
    #[error(
        "poor fit: the RMS residual {rms:.4} is {ratio:.1} times the noise of the data ({noise:.2e}, from the residuals' differences in slip order); the Magic Formula does not represent these data"
    )]
    PoorFit {
        /// RMS residual of the fit [-].
        rms: f64,
        /// Noise of the data, from the residuals' differences in slip order [-].
        noise: f64,
        /// `rms / noise` [-].
        ratio: f64,
    },
    /// Ordered by slip, the residuals' signs form too few runs for noise: the curve misses the data systematically.
    #[error(
        "the residuals have structure: ordered by slip their signs form {runs} runs where noise would give {expected:.0} ± {sd:.0} (z = {z:.1}); the curve misses the data systematically"
    )]
    StructuredResiduals {
        /// Runs of one sign counted.
        runs: usize,
        /// Runs that independent noise would give.
        expected: f64,
        /// Standard deviation of that number under noise.
        sd: f64,
        /// `(runs − expected) / sd` [-].
        z: f64,
    },
    /// The curve misses the data's peak by more than the noise allows.
    #[error(
        "the fit misses the peak: the data peak at {data_peak:.4} (mean of {window} points at S_x = {slip:.4}), the curve there at {fit_peak:.4} (difference {difference:+.4})"
    )]
    PeakMissed {
        /// The data's peak force coefficient (mean over `window` points) [-].
        data_peak: f64,
        /// The curve's value at that slip [-].
        fit_peak: f64,
        /// `fit_peak − data_peak` [-].
        difference: f64,
        /// The slip of the data's peak [-].
        slip: f64,
        /// Number of points averaged for the data's peak.
        window: usize,
    },
    /// E > 1: the curve has a cusp, which MF 6.1 tools (limiting E to 1) do not reproduce.
    #[error(
        "E = {e:.4} > 1: the curve has a cusp (beyond B·x = {turn:.3} its argument turns back); MF 6.1 tools limit E to 1 (Pacejka eq. 4.E14), so the .tir gives another curve there"
    )]
    CuspE {
        /// The fitted curvature factor E [-].
        e: f64,
        /// `B·x` beyond which the curve's argument turns back [-].
        turn: f64,
    },
}

/// Grid of the peak search over the data's slip range.
const PEAK_GRID: usize = 1000;

/// The warnings of a fit of `mf` ± `se` to points of slip `s`:
/// - B, C or D with a standard error larger than its value, or E with one
///   larger than 1 (E is near 0 on most tires, so its relative error says
///   nothing, but ±1 spans the range E takes);
/// - the largest |μ − S_v| of the fitted curve over the data's slip range at
///   either end of that range: the curve has no peak inside the data (not
///   for data at one slip only, which span no range to rise in: their
///   standard errors tell).
pub fn check_determined(mf: &MagicFormula, se: &MagicFormula, s: &[f64]) -> Vec<FitWarning> {
    let mut w = Vec::new();
    for (name, v, e, rel) in [
        ("B", mf.b, se.b, true),
        ("C", mf.c, se.c, true),
        ("D", mf.d, se.d, true),
        ("E", mf.e, se.e, false),
    ] {
        let limit = if rel { v.abs() } else { 1.0 };
        if e.is_nan() || e > limit {
            w.push(FitWarning::Undetermined {
                name: name.into(),
                value: v,
                standard_error: e,
                limit: if rel { "the value" } else { "1" }.into(),
            });
        }
    }
    let s_min = s.iter().copied().fold(f64::INFINITY, f64::min);
    let s_max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if s_max > s_min {
        let at = |k: usize| s_min + (s_max - s_min) * k as f64 / PEAK_GRID as f64;
        let height = |k: usize| (mf.eval(at(k)) - mf.sv).abs();
        let peak = (0..=PEAK_GRID)
            .max_by(|&a, &b| height(a).total_cmp(&height(b)))
            .unwrap_or(0);
        if peak == 0 || peak == PEAK_GRID {
            w.push(FitWarning::PeakOutsideData {
                edge: at(peak),
                s_min,
                s_max,
            });
        }
    }
    w
}

/// A misfit smaller than this fraction of the data's peak |μ| is not
/// warned about, however significant (docs/decisions.md, "No silent poor
/// fit"): noise-free data (a model's μ̄(S_x)) make any misfit significant.
pub const MISFIT_FLOOR: f64 = 0.02;

/// A residual RMS above this many noise standard deviations is a poor fit.
pub const POOR_FIT_RATIO: f64 = 2.0;

/// A runs test below this z says the residuals have structure.
pub const RUNS_Z: f64 = -4.0;

/// The noise standard deviation of points about a smooth curve, from
/// residuals `r` in slip order: `1.4826·MAD(Δr)/√2` (a smooth misfit
/// hardly changes from one point to the next, so the differences carry the
/// noise alone; the MAD ignores the few large ones of a kink).
pub fn residual_noise(r_in_slip_order: &[f64]) -> f64 {
    if r_in_slip_order.len() < 3 {
        return f64::NAN;
    }
    let mut d: Vec<f64> = r_in_slip_order.windows(2).map(|w| w[1] - w[0]).collect();
    let med = median(&mut d);
    let mut dev: Vec<f64> = d.iter().map(|v| (v - med).abs()).collect();
    1.4826 * median(&mut dev) / std::f64::consts::SQRT_2
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The Wald–Wolfowitz runs of the residuals' signs: (runs, expected, sd)
/// (zero residuals count as positive).
fn runs(r: &[f64]) -> (usize, f64, f64) {
    let pos = r.iter().filter(|v| **v >= 0.0).count() as f64;
    let neg = r.len() as f64 - pos;
    let n = pos + neg;
    let runs = 1 + r
        .windows(2)
        .filter(|w| (w[0] >= 0.0) != (w[1] >= 0.0))
        .count();
    let e = 2.0 * pos * neg / n + 1.0;
    let var = (e - 1.0) * (e - 2.0) / (n - 1.0);
    (runs, e, var.max(0.0).sqrt())
}

/// The quality of a fit of `mf` to `(s, mu)` (any order):
/// - [`FitWarning::PoorFit`]: RMS above [`POOR_FIT_RATIO`] × the noise
///   ([`residual_noise`]);
/// - [`FitWarning::StructuredResiduals`]: a runs test on the residual
///   signs in slip order with z < [`RUNS_Z`];
/// - [`FitWarning::PeakMissed`]: at the data's peak (the largest |running
///   mean| of `n/50` points in slip order, 1–201) the curve's mean over the
///   same points differs from the data's by more than 2 noise standard
///   deviations;
///
/// each only when the misfit also exceeds [`MISFIT_FLOOR`] × the data's
/// peak |μ| and the data span a slip range; and [`FitWarning::CuspE`] for
/// E > 1. Returns the warnings and the noise.
pub fn check_quality(mf: &MagicFormula, s: &[f64], mu: &[f64]) -> (Vec<FitWarning>, f64) {
    let mut w = Vec::new();
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&a, &b| s[a].total_cmp(&s[b]));
    let r: Vec<f64> = order.iter().map(|&k| mu[k] - mf.eval(s[k])).collect();
    let noise = residual_noise(&r);
    let n = r.len();
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64).sqrt();
    let window = (n / 50).clamp(1, 201);
    let sorted_mu: Vec<f64> = order.iter().map(|&k| mu[k]).collect();
    let means: Vec<f64> = sorted_mu
        .windows(window)
        .map(|v| v.iter().sum::<f64>() / window as f64)
        .collect();
    let scale = sorted_mu.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let floor = MISFIT_FLOOR * scale;
    // data at one slip test no shape: their standard errors tell
    // (check_determined)
    let spread = n > 0 && s[order[n - 1]] > s[order[0]];
    if spread && n >= 8 && rms > floor {
        if rms > POOR_FIT_RATIO * noise {
            w.push(FitWarning::PoorFit {
                rms,
                noise,
                ratio: rms / noise,
            });
        }
        let (k, e, sd) = runs(&r);
        let z = (k as f64 - e) / sd;
        if sd > 0.0 && z < RUNS_Z {
            w.push(FitWarning::StructuredResiduals {
                runs: k,
                expected: e,
                sd,
                z,
            });
        }
    }
    if let Some(p) = crate::peak::index(means.iter().copied()).filter(|_| spread) {
        // the curve over the same points: the misfit at the data's peak
        let data_peak = means[p];
        let fit_peak = order[p..p + window]
            .iter()
            .map(|&k| mf.eval(s[k]))
            .sum::<f64>()
            / window as f64;
        let slip = s[order[p + window / 2]];
        let difference = fit_peak - data_peak;
        if n >= 8 && difference.abs() > floor.max(2.0 * noise) {
            w.push(FitWarning::PeakMissed {
                data_peak,
                fit_peak,
                difference,
                slip,
                window,
            });
        }
    }
    if mf.e > 1.0 {
        // d/d(Bx) of Bx − E(Bx − atan Bx) = 1 − E + E/(1 + (Bx)²) is 0 at
        // (Bx)² = 1/(E − 1)
        w.push(FitWarning::CuspE {
            e: mf.e,
            turn: (1.0 / (mf.e - 1.0)).sqrt(),
        });
    }
    (w, noise)
}

/// Why a Magic Formula fit of μ(S_x) could not be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FitError {
    /// Too few finite (slip, force coefficient) points for the coefficients fitted.
    #[error("the fit needs at least {need} finite (slip, force coefficient) points, got {got}")]
    TooFewPoints {
        /// Points needed.
        need: usize,
        /// Finite points given.
        got: usize,
    },
    /// The Levenberg–Marquardt iteration did not converge; carries the iteration limit.
    #[error("the fit did not converge in {0} iterations")]
    NoConvergence(usize),
    /// The points do not determine the coefficients (a singular normal matrix).
    #[error("the fit is degenerate (the points do not determine the coefficients)")]
    Singular,
}

/// The fit as a least-squares problem: residual `μ_MF(S_k) − μ_k` in the
/// first `p` parameters (B, C, D, E[, S_h, S_v]), the others zero.
struct MfProblem<'a> {
    s: &'a [f64],
    mu: &'a [f64],
    p: usize,
}

impl MfProblem<'_> {
    fn formula(&self, x: &[f64]) -> MagicFormula {
        let mut all = [0.0; 6];
        all[..self.p].copy_from_slice(x);
        MagicFormula::from_params(all)
    }
}

impl Problem for MfProblem<'_> {
    /// The formula is evaluated everywhere (a non-finite value is a
    /// rejected trial of [`minimize`], not an error).
    type Error = std::convert::Infallible;
    fn residual_count(&self) -> usize {
        self.s.len()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), Self::Error> {
        let mf = self.formula(x);
        for (k, (&s, &m)) in self.s.iter().zip(self.mu).enumerate() {
            r[k] = mf.eval(s) - m;
        }
        Ok(())
    }
    fn jacobian(&self, x: &[f64], _r: &[f64], jac: &mut [f64]) -> Result<(), Self::Error> {
        let mf = self.formula(x);
        let n = self.s.len();
        for (k, &s) in self.s.iter().enumerate() {
            let g = mf.grad(s);
            for a in 0..self.p {
                jac[a * n + k] = g[a];
            }
        }
        Ok(())
    }
}

/// Shape factor C and curvature E of the fit's starts, the first the
/// classic C = 1.6, E = 0. From that one alone, 4.7 % of 20 000 clean and
/// noisy synthetic curves of tires (B 5–30, C 1.3–2.0, D 0.1–1,
/// E −2–0.5, slip 0 to 0.15–0.5, 20–200 points) ended above the true
/// curve's residual: 0.5 % without converging, 4.2 % in a local minimum
/// (C too large, E near or above 1), with no warning. From all six, 0.03 %
/// did (the probe: docs/decisions.md, "Six starts for the fit without
/// shifts").
const STARTS: [(f64, f64); 6] = [
    (1.6, 0.0),
    (1.2, 0.0),
    (2.0, 0.0),
    (1.2, -1.0),
    (1.6, -1.0),
    (2.0, -1.0),
];

/// The fit's starts, one for each of [`STARTS`]: the peak is the sample of
/// largest |μ| (of equal ones, the one of smallest |S|: a saturated plateau
/// peaks where it starts), B puts the E = 0 curve's peak at that slip, and
/// D is signed so that `D·sin(C·atan(B·S_peak))` has the sign of μ_peak.
/// The Magic Formula is odd in S with B > 0, so a braking test (S < 0,
/// μ < 0) starts from the same D > 0 as a driving one; with D = μ_peak it
/// started from the mirror image of its data and stopped in a local minimum
/// (rms 0.007 on clean points). A peak at S = 0 counts as the driving side
/// (D = μ_peak).
fn initial_guesses(s: &[f64], mu: &[f64]) -> [MagicFormula; STARTS.len()] {
    let mut ip = 0;
    for i in 1..mu.len() {
        let (a, b) = (mu[i].abs(), mu[ip].abs());
        if a > b || (a == b && s[i].abs() < s[ip].abs()) {
            ip = i;
        }
    }
    let d = if s[ip] < 0.0 { -mu[ip] } else { mu[ip] };
    let s_peak = s[ip].abs().max(1e-3);
    STARTS.map(|(c, e)| MagicFormula {
        // peak of sin(C atan(Bx)) at Bx = tan(π/(2C)) when E = 0
        b: (std::f64::consts::PI / (2.0 * c)).tan() / s_peak,
        c,
        d,
        e,
        sh: 0.0,
        sv: 0.0,
    })
}

/// The lowest of the minima that converged (of equal ones the first), or,
/// when none did, the first error.
fn lowest(runs: impl IntoIterator<Item = Result<Minimum, FitError>>) -> Result<Minimum, FitError> {
    let mut best: Option<Result<Minimum, FitError>> = None;
    for r in runs {
        best = Some(match (best, r) {
            (None, r) => r,
            (Some(Ok(a)), Ok(b)) => Ok(if b.cost < a.cost { b } else { a }),
            (Some(Ok(a)), Err(_)) => Ok(a),
            (Some(Err(_)), Ok(b)) => Ok(b),
            (Some(Err(e)), Err(_)) => Err(e),
        });
    }
    best.expect("at least one start")
}

/// Levenberg–Marquardt iterations a fit may take before it gives up.
const MAX_ITERATIONS: usize = 500;

/// One Levenberg–Marquardt minimisation of `problem` from `x0`.
fn lm(problem: &MfProblem<'_>, x0: &[f64]) -> Result<Minimum, FitError> {
    let opts = Options {
        max_iterations: MAX_ITERATIONS,
        ftol: 1e-12,
        xtol: 0.0,
        ..Options::default()
    };
    let m = minimize(problem, &x0[..problem.p], &opts).map_err(|_| FitError::Singular)?;
    if !m.stop.converged() {
        return Err(FitError::NoConvergence(MAX_ITERATIONS));
    }
    Ok(m)
}

/// Fits the Magic Formula to `(s, mu)`; with `shifts` also S_h and S_v.
///
/// Non-finite points are left out. Without shifts: one Levenberg–Marquardt
/// run from each of the starts of `STARTS`, and the lowest minimum is
/// kept. With shifts: one from the first start and one from that optimum
/// without shifts (S_h = S_v = 0), and the lower is kept. A run that does
/// not converge is passed over if another one does.
pub fn fit_magic_formula(s: &[f64], mu: &[f64], shifts: bool) -> Result<FitResult, FitError> {
    let pts: Vec<(f64, f64)> = s
        .iter()
        .zip(mu)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    let p = if shifts { 6 } else { 4 };
    if pts.len() < p + 2 {
        return Err(FitError::TooFewPoints {
            need: p + 2,
            got: pts.len(),
        });
    }
    let (s, mu): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
    let problem = MfProblem { s: &s, mu: &mu, p };
    let starts = initial_guesses(&s, &mu);
    let plain_problem = MfProblem { p: 4, ..problem };
    let plain = lowest(starts.iter().map(|g| lm(&plain_problem, &g.params()[..4])));
    let m = if shifts {
        // The shifted fit has local minima the plain one does not: on clean
        // one-sided points without shifts it stopped at rms 0.0066 from the
        // first guess. It is also started from the plain fit's optimum
        // (S_h = S_v = 0), and the lower of the two minima is kept.
        let from_plain =
            plain.and_then(|q| lm(&problem, &[q.x[0], q.x[1], q.x[2], q.x[3], 0.0, 0.0]));
        lowest([lm(&problem, &starts[0].params()), from_plain])?
    } else {
        plain?
    };
    let iterations = m.iterations;
    let cov = covariance(&m.jacobian, &m.residuals, p).ok_or(FitError::Singular)?;
    let mut se = [0.0; 6];
    for a in 0..p {
        se[a] = cov[a * p + a].max(0.0).sqrt();
    }
    let n = s.len();
    let coefficients = problem.formula(&m.x);
    let standard_errors = MagicFormula::from_params(se);
    let mut warnings = check_determined(&coefficients, &standard_errors, &s);
    let (quality, noise) = check_quality(&coefficients, &s, &mu);
    warnings.extend(quality);
    Ok(FitResult {
        warnings,
        noise,
        coefficients,
        standard_errors,
        rms: (m.cost / n as f64).sqrt(),
        points: n,
        iterations,
        shifts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let mf = MagicFormula {
            b: 12.0,
            c: 1.6,
            d: 0.3,
            e: -0.4,
            sh: 0.01,
            sv: 0.005,
        };
        for s in [0.02, 0.1, 0.27] {
            let g = mf.grad(s);
            let h = 1e-7;
            let mut params = mf.params();
            for k in 0..6 {
                let orig = params[k];
                params[k] = orig + h;
                let up = MagicFormula::from_params(params).eval(s);
                params[k] = orig - h;
                let dn = MagicFormula::from_params(params).eval(s);
                params[k] = orig;
                assert!(
                    ((up - dn) / (2.0 * h) - g[k]).abs() < 1e-6,
                    "param {k} at s = {s}"
                );
            }
        }
    }

    #[test]
    fn recovers_exact_coefficients_from_clean_points() {
        let truth = MagicFormula {
            b: 14.0,
            c: 1.65,
            d: 0.30,
            e: -0.2,
            sh: 0.0,
            sv: 0.0,
        };
        let s: Vec<f64> = (0..300).map(|i| i as f64 * 0.001).collect();
        let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
        let f = fit_magic_formula(&s, &mu, false).unwrap();
        let c = f.coefficients;
        assert!(
            (c.b - 14.0).abs() < 1e-5 && (c.c - 1.65).abs() < 1e-6,
            "{c:?}"
        );
        assert!(
            (c.d - 0.30).abs() < 1e-7 && (c.e + 0.2).abs() < 1e-5,
            "{c:?}"
        );
        assert!(f.rms < 1e-9);
    }

    /// Slip stepped by 0.1 puts a stiff curve's peak (B·C·D = 19.8, peak
    /// near S = 0.03) between the first two samples. Every start is then
    /// far from it: the six runs take 245 to 329 iterations to reach the
    /// exact coefficients, and the one kept takes 329 (from the first start
    /// alone, the neighbours B, C ± 2 % and E ± 0.05 took 301 to 346).
    /// Above the default 200, this test guards MAX_ITERATIONS.
    #[test]
    fn a_peak_between_the_first_two_slip_steps_is_found_within_the_iteration_limit() {
        let truth = MagicFormula {
            b: 40.0,
            c: 1.65,
            d: 0.30,
            e: -2.0,
            sh: 0.0,
            sv: 0.0,
        };
        let s: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
        let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
        let f = fit_magic_formula(&s, &mu, false).unwrap();
        for (got, want) in f.coefficients.params().iter().zip(truth.params()) {
            assert!((got - want).abs() < 1e-10 * want.abs().max(1.0), "{f:?}");
        }
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        assert!(
            f.iterations > Options::default().max_iterations,
            "the fit took {} iterations, no more than the default limit: these data no longer guard MAX_ITERATIONS",
            f.iterations
        );
    }

    /// An ordinary curve (B = 10, C = 1.4, D = 0.3, E = 0.2, clean points
    /// at S = 0, 0.01, …, 0.4): from the first start alone the fit stopped
    /// at rms 8.3e-4 in a local minimum, with no warning. Of 192 such round
    /// curves (B 8–25, C 1.3–1.6, E −0.5–0.4), 72 did; all six starts
    /// together find every one.
    #[test]
    fn an_ordinary_curve_whose_first_start_stops_in_a_local_minimum_is_found_from_another() {
        let truth = MagicFormula {
            b: 10.0,
            c: 1.4,
            d: 0.3,
            e: 0.2,
            sh: 0.0,
            sv: 0.0,
        };
        let s: Vec<f64> = (0..=40).map(|i| i as f64 * 0.01).collect();
        let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
        let problem = MfProblem {
            s: &s,
            mu: &mu,
            p: 4,
        };
        let first = lm(&problem, &initial_guesses(&s, &mu)[0].params()[..4]).unwrap();
        let first_rms = (first.cost / s.len() as f64).sqrt();
        assert!(first_rms > 8e-4, "the first start alone: rms {first_rms}");
        for shifts in [false, true] {
            let f = fit_magic_formula(&s, &mu, shifts).unwrap();
            for (got, want) in f.coefficients.params().iter().zip(truth.params()) {
                assert!((got - want).abs() < 1e-9, "shifts {shifts}: {f:?}");
            }
            assert!(f.rms < 1e-12, "shifts {shifts}: {f:?}");
        }
    }

    /// Of the runs, the lowest converged minimum (the first of equal ones);
    /// a run that did not converge only counts when none did, and then the
    /// first error is the fit's.
    #[test]
    fn the_lowest_converged_minimum_is_kept_and_failures_only_count_alone() {
        let run = |cost: f64, iterations: usize| -> Result<Minimum, FitError> {
            Ok(Minimum {
                x: vec![cost],
                cost,
                residuals: vec![],
                jacobian: vec![],
                iterations,
                rejected_trials: 0,
                failed_trials: 0,
                stop: crate::lsq::Stop::SmallCostChange,
            })
        };
        let failed = || Err(FitError::NoConvergence(MAX_ITERATIONS));
        let kept =
            |runs: Vec<Result<Minimum, FitError>>| lowest(runs).map(|m| (m.cost, m.iterations));
        assert_eq!(
            kept(vec![run(2.0, 1), run(1.0, 2), run(3.0, 3)]),
            Ok((1.0, 2))
        );
        assert_eq!(kept(vec![run(1.0, 1), run(1.0, 2)]), Ok((1.0, 1)));
        assert_eq!(kept(vec![failed(), run(5.0, 4), failed()]), Ok((5.0, 4)));
        assert_eq!(kept(vec![run(5.0, 4), failed()]), Ok((5.0, 4)));
        assert_eq!(
            kept(vec![Err(FitError::Singular), failed()]),
            Err(FitError::Singular)
        );
        assert_eq!(
            kept(vec![failed(), Err(FitError::Singular)]),
            Err(FitError::NoConvergence(MAX_ITERATIONS))
        );
    }

    #[test]
    fn too_few_points_is_an_error() {
        assert_eq!(
            fit_magic_formula(&[0.1, 0.2], &[0.2, 0.3], false).unwrap_err(),
            FitError::TooFewPoints { need: 6, got: 2 }
        );
    }

    #[test]
    fn a_fit_inside_the_peak_is_determined_and_one_before_it_is_not() {
        let truth = MagicFormula {
            b: 14.0,
            c: 1.65,
            d: 0.30,
            e: 0.0,
            sh: 0.0,
            sv: 0.0,
        };
        // the peak is at S = tan(π/(2C))/B = 0.0998
        let s: Vec<f64> = (0..300).map(|i| i as f64 * 0.001).collect();
        let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
        assert!(
            fit_magic_formula(&s, &mu, false)
                .unwrap()
                .warnings
                .is_empty()
        );
        let w = check_determined(&truth, &MagicFormula::from_params([0.0; 6]), &s[..60]);
        assert_eq!(
            w,
            vec![FitWarning::PeakOutsideData {
                edge: s[59],
                s_min: 0.0,
                s_max: s[59]
            }]
        );
        // braking: the curve still falls at the most negative slip
        let neg: Vec<f64> = s[..60].iter().map(|x| -x).collect();
        let w = check_determined(&truth, &MagicFormula::from_params([0.0; 6]), &neg);
        assert!(matches!(w[..], [FitWarning::PeakOutsideData { edge, .. }] if edge == -s[59]));
        // the peak is the curve's height above its vertical shift: with
        // S_v = −0.5 the curve's largest |μ| is at S = 0 (μ = −0.5), yet its
        // peak (μ = −0.2 at S = 0.0998) is inside the data
        let shifted = MagicFormula { sv: -0.5, ..truth };
        let zero = MagicFormula::from_params([0.0; 6]);
        assert_eq!(check_determined(&shifted, &zero, &s), vec![]);
        let w = check_determined(&shifted, &zero, &s[..60]);
        assert!(matches!(w[..], [FitWarning::PeakOutsideData { edge, .. }] if edge == s[59]));
        // data at one slip: no range for the curve to rise in
        assert_eq!(check_determined(&truth, &zero, &[0.1; 8]), vec![]);
        let se = MagicFormula::from_params([20.0, 0.1, 0.01, 1.5, 0.0, 0.0]);
        let w = check_determined(&truth, &se, &s);
        let names: Vec<String> = w
            .iter()
            .map(|w| match w {
                FitWarning::Undetermined { name, .. } => name.clone(),
                _ => String::new(),
            })
            .collect();
        assert_eq!(names, ["B", "E"]);
        assert!(
            w[0].to_string().contains("B = 1.4000e1 ± 2.00e1"),
            "{}",
            w[0]
        );
        // undetermined() names the first coefficient not determined, and
        // not a peak outside the data, which leaves the curve right there
        let mut f = fit_magic_formula(&s, &mu, false).unwrap();
        assert_eq!(f.undetermined(), None);
        f.warnings = check_determined(&truth, &zero, &s[..60]);
        assert_eq!(f.undetermined(), None);
        f.warnings.extend(w.clone());
        assert_eq!(f.undetermined(), Some(&w[0]));
    }

    /// A step μ = 0.3·sign(S) has its optimum at B → ∞: the fit must give
    /// up after its 500 iterations with that number in the error rather than
    /// return coefficients (or stop at the minimiser's default of 200).
    #[test]
    fn a_fit_whose_optimum_is_at_infinity_stops_after_500_iterations() {
        let s: Vec<f64> = (0..40).map(|i| -0.3 + 0.6 * i as f64 / 39.0).collect();
        let mu: Vec<f64> = s.iter().map(|x| 0.3 * x.signum()).collect();
        for shifts in [false, true] {
            let e = fit_magic_formula(&s, &mu, shifts).unwrap_err();
            assert!(matches!(e, FitError::NoConvergence(500)), "{e}");
            assert!(e.to_string().contains("500 iterations"), "{e}");
        }
    }

    /// Clean points of one curve (B = 10, C = 1.9, D = 1, E = 0.97) give back
    /// its coefficients whichever way the slip runs: driving, braking in
    /// either order, or both, with and without the shifts. Braking failed
    /// without shifts when the first guess took D = μ_peak < 0 (rms 0.007),
    /// and every one-sided set failed with shifts from the first guess alone
    /// (rms 0.0066): both stopped in local minima.
    #[test]
    fn clean_points_give_back_their_curve_for_driving_braking_and_both() {
        let truth = MagicFormula {
            b: 10.0,
            c: 1.9,
            d: 1.0,
            e: 0.97,
            sh: 0.0,
            sv: 0.0,
        };
        let step = |i: i32| i as f64 * 0.01;
        let sets: [(&str, Vec<f64>); 4] = [
            ("driving", (0..=50).map(step).collect()),
            ("braking", (-50..=0).map(step).collect()),
            ("braking, descending", (0..=50).map(|i| -step(i)).collect()),
            ("both", (-50..=50).map(step).collect()),
        ];
        for (name, s) in &sets {
            let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
            for shifts in [false, true] {
                let f = fit_magic_formula(s, &mu, shifts).unwrap();
                let (c, t) = (f.coefficients.params(), truth.params());
                for k in 0..6 {
                    assert!(
                        (c[k] - t[k]).abs() < 1e-6,
                        "{name}, shifts {shifts}: parameter {k}: {c:?}, rms {}",
                        f.rms
                    );
                }
                assert!(f.rms < 1e-9, "{name}, shifts {shifts}: rms {}", f.rms);
            }
        }
    }

    /// The starts: the peak at the largest |μ|, of equal ones the one of
    /// smallest |S| (a plateau's onset), B = tan(π/(2C))/|S_peak| for each C,
    /// and D > 0 for braking (S < 0, μ < 0) as for driving.
    #[test]
    fn the_starts_peak_at_a_plateau_onset_with_d_signed_by_the_slip() {
        let s: Vec<f64> = (0..=20).map(|i| i as f64 * 0.01).collect();
        // rises to 0.5 at S = 0.08 and stays there
        let mu: Vec<f64> = s.iter().map(|&x| (6.25 * x).min(0.5)).collect();
        // tan(π/(2C)) / 0.08 by hand: C = 1.6, 1.2, 2.0
        let by_c = [
            (1.6, 1.496_605_762_665_489 / 0.08),
            (1.2, 3.732_050_807_568_877 / 0.08),
            (2.0, 1.0 / 0.08),
        ];
        let all = initial_guesses(&s, &mu);
        for (g, (c, e)) in all.iter().zip(STARTS) {
            let b = by_c.iter().find(|x| x.0 == c).unwrap().1;
            assert!((g.b - b).abs() < 1e-12 * b, "{g:?}");
            assert_eq!((g.c, g.d, g.e), (c, 0.5, e), "{g:?}");
        }
        assert_eq!(
            STARTS,
            [
                (1.6, 0.0),
                (1.2, 0.0),
                (2.0, 0.0),
                (1.2, -1.0),
                (1.6, -1.0),
                (2.0, -1.0)
            ]
        );
        let b = by_c[0].1;
        for sign in [1.0, -1.0] {
            for reversed in [false, true] {
                let (mut ss, mut mm): (Vec<f64>, Vec<f64>) = (
                    s.iter().map(|x| sign * x).collect(),
                    mu.iter().map(|m| sign * m).collect(),
                );
                if reversed {
                    ss.reverse();
                    mm.reverse();
                }
                let g = initial_guesses(&ss, &mm)[0];
                let what = format!("sign {sign}, reversed {reversed}: {g:?}");
                assert!((g.b - b).abs() < 1e-12 * b, "{what}");
                assert_eq!(
                    (g.c, g.d, g.e, g.sh, g.sv),
                    (1.6, 0.5, 0.0, 0.0, 0.0),
                    "{what}"
                );
            }
        }
        // a peak at S = 0 (an offset that only S_v can fit) counts as the
        // driving side: D = μ_peak with either sign, B from |S| floored at
        // 1e-3
        for d in [0.2, -0.2] {
            let g = initial_guesses(&[0.0, 0.01, 0.02], &[d, 0.5 * d, 0.25 * d])[0];
            assert_eq!(g.d, d, "{g:?}");
            let b = (std::f64::consts::PI / 3.2).tan() / 1e-3;
            assert!((g.b - b).abs() < 1e-12 * b, "{g:?}");
        }
    }

    /// Gaussian noise of standard deviation `sd`, seeded (SplitMix64 and
    /// Box–Muller).
    fn noise(n: usize, sd: f64, seed: u64) -> Vec<f64> {
        let mut x = seed;
        let mut u = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let (a, b) = (u().max(1e-300), u());
                sd * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
            })
            .collect()
    }

    fn quality_kinds(w: &[FitWarning]) -> Vec<&'static str> {
        w.iter()
            .filter_map(|w| match w {
                FitWarning::PoorFit { .. } => Some("poor"),
                FitWarning::StructuredResiduals { .. } => Some("runs"),
                FitWarning::PeakMissed { .. } => Some("peak"),
                FitWarning::CuspE { .. } => Some("cusp"),
                _ => None,
            })
            .collect()
    }

    /// A Magic Formula curve with noise 0.002 (the drum test's F_x noise
    /// over F_z): the fit's residual is the noise, the noise estimate finds
    /// it, and no quality warning is given.
    #[test]
    fn a_clean_fit_of_noisy_magic_formula_points_gives_no_quality_warning() {
        let truth = MagicFormula {
            b: 14.0,
            c: 1.65,
            d: 0.30,
            e: 0.0,
            sh: 0.0,
            sv: 0.0,
        };
        let s: Vec<f64> = (0..3000).map(|i| i as f64 * 1e-4).collect();
        let e = noise(s.len(), 0.002, 7);
        let mu: Vec<f64> = s.iter().zip(&e).map(|(&x, n)| truth.eval(x) + n).collect();
        let f = fit_magic_formula(&s, &mu, false).unwrap();
        assert!(quality_kinds(&f.warnings).is_empty(), "{:?}", f.warnings);
        assert!((f.noise - 0.002).abs() < 1e-4, "noise {}", f.noise);
        assert!(
            (f.rms / f.noise - 1.0).abs() < 0.05,
            "{} {}",
            f.rms,
            f.noise
        );
    }

    /// A breakaway peak the formula cannot follow (μ rises to 0.33 at
    /// S = 0.15, then falls within ΔS ≈ 0.02 to a plateau of 0.26, as the
    /// model's sliding run of issue 24 does) with the same noise: a poor fit, runs
    /// in the residuals and a missed peak are all said.
    #[test]
    fn a_fit_of_data_it_cannot_represent_says_so() {
        let s: Vec<f64> = (0..3000).map(|i| i as f64 * 1e-4).collect();
        let e = noise(s.len(), 0.002, 3);
        let mu: Vec<f64> = s
            .iter()
            .zip(&e)
            .map(|(&x, n)| {
                n + if x < 0.15 {
                    0.33 * (x / 0.15).powf(0.7)
                } else {
                    0.26 + 0.07 * (-(x - 0.15) / 0.02).exp()
                }
            })
            .collect();
        let f = fit_magic_formula(&s, &mu, false).unwrap();
        assert_eq!(
            quality_kinds(&f.warnings),
            ["poor", "runs", "peak"],
            "{:?}",
            f.warnings
        );
        let peak = f
            .warnings
            .iter()
            .find_map(|w| match w {
                FitWarning::PeakMissed {
                    difference,
                    data_peak,
                    ..
                } => Some((*difference, *data_peak)),
                _ => None,
            })
            .unwrap();
        assert!(peak.0 < -0.02 && (peak.1 - 0.33).abs() < 0.01, "{peak:?}");
        let text = f.warnings[0].to_string();
        assert!(text.starts_with("poor fit: the RMS residual"), "{text}");
        assert!(f.poor());
        // below 2 % of the peak a misfit is not warned about: the same
        // shape scaled to a misfit of a few 1e-4 and no noise
        let small: Vec<f64> = s
            .iter()
            .map(|&x| 0.3 * (1.6 * (12.0 * x).atan()).sin() + 0.002 * (20.0 * x).sin())
            .collect();
        let g = fit_magic_formula(&s, &small, false).unwrap();
        assert!(
            g.rms < 0.002 && quality_kinds(&g.warnings).is_empty(),
            "{g:?}"
        );
    }

    /// A fitted E > 1 (clean points of a curve with E = 1.3) is warned
    /// about: the argument of the sine turns back at B·x = 1/√(E − 1).
    #[test]
    fn a_fitted_e_above_one_is_a_cusp_warning() {
        let truth = MagicFormula {
            b: 10.0,
            c: 1.5,
            d: 0.3,
            e: 1.3,
            sh: 0.0,
            sv: 0.0,
        };
        let s: Vec<f64> = (0..=50).map(|i| i as f64 * 0.01).collect();
        let mu: Vec<f64> = s.iter().map(|&x| truth.eval(x)).collect();
        let f = fit_magic_formula(&s, &mu, false).unwrap();
        assert!((f.coefficients.e - 1.3).abs() < 1e-6, "{f:?}");
        let w = f
            .warnings
            .iter()
            .find(|w| matches!(w, FitWarning::CuspE { .. }))
            .unwrap();
        assert_eq!(
            *w,
            FitWarning::CuspE {
                e: f.coefficients.e,
                turn: (1.0 / (f.coefficients.e - 1.0)).sqrt()
            }
        );
        assert!(
            w.to_string()
                .starts_with("E = 1.3000 > 1: the curve has a cusp"),
            "{w}"
        );
    }

    /// The noise estimate of white noise about a smooth misfit: the
    /// differences remove the misfit.
    #[test]
    fn residual_noise_ignores_a_smooth_misfit() {
        let e = noise(5000, 0.01, 11);
        let r: Vec<f64> = e
            .iter()
            .enumerate()
            .map(|(k, n)| n + 0.05 * (k as f64 / 800.0).sin())
            .collect();
        let sd = residual_noise(&r);
        assert!((sd - 0.01).abs() < 5e-4, "{sd}");
        assert!(residual_noise(&[1.0, 2.0]).is_nan());
        // runs: + + − − + has 3 runs, expected 2·3·2/5 + 1 = 3.4
        let (k, e, _) = runs(&[1.0, 1.0, -1.0, -1.0, 1.0]);
        assert_eq!(k, 3);
        assert!((e - 3.4).abs() < 1e-12);
    }
}
