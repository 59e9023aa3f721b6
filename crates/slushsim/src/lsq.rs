//! Nonlinear least squares: a bounded Levenberg–Marquardt method, the
//! covariance of its optimum and a singular value decomposition of the
//! Jacobian. Used by the Magic Formula fit ([`crate::measure::fit`]) and by
//! the calibration of the model ([`crate::calibrate`](mod@crate::calibrate)).
//!
//! Minimises `S(x) = Σ_k r_k(x)²` with `lower ≤ x ≤ upper`. Each iteration
//! solves the damped normal equations (Marquardt's scaling)
//!
//! ```text
//! (JᵀJ + λ·diag(JᵀJ)) δ = −Jᵀr
//! ```
//!
//! on the *free* variables: a variable at a bound whose gradient points out
//! of the box is held (the active set), the others move, and the trial point
//! is projected onto the box. A trial is accepted when it lowers `S`; then
//! `λ` is divided by 10, else multiplied by 10 and the trial repeated. A
//! trial whose residuals cannot be evaluated (the caller returns `Err`, e.g.
//! a model run that fails there) is rejected like one that raises `S`: the
//! step is rejected, not the minimisation.
//!
//! Hand-written: the problems have 2 to ~8 unknowns, so the normal equations
//! are a tiny dense solve; the bounded LM crates on crates.io either lack
//! bounds (`levenberg-marquardt`) or a rejected-trial path.
//!
//! ## References
//! - Marquardt D. W. An algorithm for least-squares estimation of nonlinear
//!   parameters. J. SIAM 11 (1963) 431–441.
//! - Kanzow C., Yamashita N., Fukushima M. Levenberg–Marquardt methods with
//!   strong local convergence properties for solving nonlinear equations
//!   with convex constraints. J. Comput. Appl. Math. 172 (2004) 375–397
//!   (the projected step).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::solver::linalg::{lu_factor, lu_solve};

/// A least-squares problem in `p` unknowns with `n` residuals, whose
/// points that cannot be evaluated are errors of its own type
/// ([`Problem::Error`]); [`minimize`] keeps such an error as the source of
/// its [`LmError`] where it stops on one.
pub trait Problem {
    /// Why a point cannot be evaluated (e.g. the model run that fails
    /// there); [`std::convert::Infallible`] for a problem that always can.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Number of residuals `n`.
    fn residual_count(&self) -> usize;
    /// Residuals at `x` into `r` (length `n`). `Err` means the point cannot
    /// be evaluated; a trial step there is rejected.
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), Self::Error>;
    /// Jacobian `∂r/∂x` at `x` into `jac`, column-major (`jac[k·n + i] =
    /// ∂r_i/∂x_k`); `r` holds the residuals at `x`.
    fn jacobian(&self, x: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), Self::Error>;
}

/// Settings of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Largest number of iterations (Jacobian evaluations less one) (default: 200).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers S by less than this fraction (default: 1e-10).
    pub ftol: f64,
    /// Stop when a step changes no variable by more than `xtol·(|x_k| + xtol)` (default: 1e-10).
    pub xtol: f64,
    /// Initial damping λ (default: 1e-3).
    pub lambda: f64,
    /// Trials per iteration before giving up on a descent (default: 30).
    pub max_trials: usize,
    /// Lower bounds (empty: none).
    pub lower: Vec<f64>,
    /// Upper bounds (empty: none).
    pub upper: Vec<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 200,
            ftol: 1e-10,
            xtol: 1e-10,
            lambda: 1e-3,
            max_trials: 30,
            lower: Vec::new(),
            upper: Vec::new(),
        }
    }
}

/// Why [`minimize`] stopped.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// An accepted step lowered S by less than `ftol` (converged).
    SmallCostChange,
    /// The step became smaller than `xtol` (converged).
    SmallStep,
    /// No trial lowered S (converged to the resolution of S).
    NoDescent,
    /// Every free variable is at a bound with the gradient pointing out.
    AtBounds,
    /// `max_iterations` reached (not converged).
    MaxIterations,
}

impl Stop {
    /// Whether this is a convergence (everything but `MaxIterations`).
    pub fn converged(self) -> bool {
        self != Stop::MaxIterations
    }
}

/// The result of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// The parameters at the minimum.
    pub x: Vec<f64>,
    /// S = Σ r² at `x`.
    pub cost: f64,
    /// The residuals r at `x`.
    pub residuals: Vec<f64>,
    /// Jacobian at `x`, column-major.
    pub jacobian: Vec<f64>,
    /// Iterations made.
    pub iterations: usize,
    /// Trials rejected because they raised S.
    pub rejected_trials: usize,
    /// Trials rejected because the residuals could not be evaluated there.
    pub failed_trials: usize,
    /// Why it stopped.
    pub stop: Stop,
}

/// Why [`minimize`] could not run; `E` is the problem's own error
/// ([`Problem::Error`]), kept as the source where the problem could not be
/// evaluated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LmError<E: std::error::Error + 'static> {
    /// [`Problem::residuals`] failed at the start point (`x0` clipped to
    /// the bounds); the problem's error is the source.
    #[error("the residuals cannot be evaluated at the start point: {0}")]
    Start(#[source] E),
    /// The residuals at the start point were evaluated, but their sum of
    /// squares S is not finite (a NaN or infinite residual).
    #[error("the residuals cannot be evaluated at the start point: the residuals are not finite")]
    StartNotFinite,
    /// [`Problem::jacobian`] failed at the current point; the problem's
    /// error is the source.
    #[error("the Jacobian cannot be evaluated (iteration {iteration}): {source}")]
    Jacobian {
        /// Iterations completed when it failed (0: at the start point).
        iteration: usize,
        /// The problem's error.
        #[source]
        source: E,
    },
    /// [`Options::lower`] or [`Options::upper`] is neither empty nor one entry
    /// per unknown.
    #[error("the bounds have {got} entries for {expected} unknowns")]
    Bounds {
        /// The number of unknowns.
        expected: usize,
        /// The number of bounds.
        got: usize,
    },
}

fn clip(x: &mut [f64], o: &Options) {
    for (k, v) in x.iter_mut().enumerate() {
        if let Some(&lo) = o.lower.get(k) {
            *v = v.max(lo);
        }
        if let Some(&hi) = o.upper.get(k) {
            *v = v.min(hi);
        }
    }
}

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// `JᵀJ` (row-major p × p) and `Jᵀr` of a column-major Jacobian.
pub(crate) fn normal_equations(jac: &[f64], r: &[f64], p: usize) -> (Vec<f64>, Vec<f64>) {
    let n = r.len();
    let col = |k: usize| &jac[k * n..(k + 1) * n];
    let mut a = vec![0.0; p * p];
    let mut g = vec![0.0; p];
    for i in 0..p {
        g[i] = col(i).iter().zip(r).map(|(a, b)| a * b).sum();
        for j in i..p {
            let v: f64 = col(i).iter().zip(col(j)).map(|(a, b)| a * b).sum();
            a[i * p + j] = v;
            a[j * p + i] = v;
        }
    }
    (a, g)
}

/// The variables free to move: not at a bound with the gradient pointing out.
fn free_set(x: &[f64], g: &[f64], o: &Options) -> Vec<usize> {
    (0..x.len())
        .filter(|&k| {
            let at_lo = o.lower.get(k).is_some_and(|&lo| x[k] <= lo && g[k] > 0.0);
            let at_hi = o.upper.get(k).is_some_and(|&hi| x[k] >= hi && g[k] < 0.0);
            !(at_lo || at_hi)
        })
        .collect()
}

/// The damped step on the free variables (zero elsewhere), or `None` when
/// the damped matrix is singular.
fn damped_step(a: &[f64], g: &[f64], free: &[usize], p: usize, lambda: f64) -> Option<Vec<f64>> {
    let m = free.len();
    let dmax = free.iter().map(|&k| a[k * p + k]).fold(0.0, f64::max);
    let mut mat = vec![0.0; m * m];
    for (i, &ki) in free.iter().enumerate() {
        for (j, &kj) in free.iter().enumerate() {
            mat[i * m + j] = a[ki * p + kj];
        }
        mat[i * m + i] += lambda * a[ki * p + ki].max(1e-12 * dmax).max(1e-300);
    }
    let mut piv = vec![0; m];
    lu_factor(&mut mat, m, &mut piv).ok()?;
    let mut rhs: Vec<f64> = free.iter().map(|&k| -g[k]).collect();
    lu_solve(&mat, m, &piv, &mut rhs);
    let mut step = vec![0.0; p];
    for (i, &k) in free.iter().enumerate() {
        step[k] = rhs[i];
    }
    step.iter().all(|v| v.is_finite()).then_some(step)
}

/// Outcome of one iteration's trials.
enum Trial {
    Accepted { small_change: bool },
    SmallStep,
    NoDescent,
}

struct State {
    x: Vec<f64>,
    r: Vec<f64>,
    cost: f64,
    lambda: f64,
    rejected: usize,
    failed: usize,
}

fn try_steps<P: Problem + ?Sized>(
    pr: &P,
    s: &mut State,
    a: &[f64],
    g: &[f64],
    free: &[usize],
    o: &Options,
) -> Trial {
    let p = s.x.len();
    let mut rt = vec![0.0; s.r.len()];
    for _ in 0..o.max_trials {
        let Some(step) = damped_step(a, g, free, p, s.lambda) else {
            s.lambda *= 10.0;
            continue;
        };
        let mut xt: Vec<f64> = s.x.iter().zip(&step).map(|(x, d)| x + d).collect();
        clip(&mut xt, o);
        let small = xt
            .iter()
            .zip(&s.x)
            .all(|(a, b)| (a - b).abs() <= o.xtol * (b.abs() + o.xtol));
        if small {
            return Trial::SmallStep;
        }
        match pr.residuals(&xt, &mut rt) {
            Err(_) => s.failed += 1,
            Ok(()) => {
                let c = sum_sq(&rt);
                if c.is_finite() && c < s.cost {
                    let rel = (s.cost - c) / s.cost.max(1e-300);
                    s.x = xt;
                    std::mem::swap(&mut s.r, &mut rt);
                    s.cost = c;
                    s.lambda = (s.lambda / 10.0).max(1e-12);
                    return Trial::Accepted {
                        small_change: rel < o.ftol,
                    };
                }
                s.rejected += 1;
            }
        }
        s.lambda *= 10.0;
    }
    Trial::NoDescent
}

/// Minimises `Σ r(x)²` from `x0` (projected into the bounds).
///
/// # Example
/// ```
/// use slushsim::lsq::{minimize, Options, Problem};
/// // r = (x0 − 1, 10·(x1 − x0²)) : Rosenbrock, minimum at (1, 1); x0 ≤ 0.5 binds
/// struct Rosen;
/// impl Problem for Rosen {
///     type Error = std::convert::Infallible;
///     fn residual_count(&self) -> usize { 2 }
///     fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), Self::Error> {
///         r[0] = x[0] - 1.0; r[1] = 10.0 * (x[1] - x[0] * x[0]); Ok(())
///     }
///     fn jacobian(&self, x: &[f64], _r: &[f64], j: &mut [f64]) -> Result<(), Self::Error> {
///         j[0] = 1.0; j[1] = -20.0 * x[0]; j[2] = 0.0; j[3] = 10.0; Ok(())
///     }
/// }
/// let o = Options { lower: vec![-2.0, -2.0], upper: vec![0.5, 2.0], ..Options::default() };
/// let m = minimize(&Rosen, &[-1.2, 1.0], &o).unwrap();
/// assert!((m.x[0] - 0.5).abs() < 1e-9 && (m.x[1] - 0.25).abs() < 1e-6);
/// ```
pub fn minimize<P: Problem + ?Sized>(
    pr: &P,
    x0: &[f64],
    o: &Options,
) -> Result<Minimum, LmError<P::Error>> {
    let p = x0.len();
    for b in [&o.lower, &o.upper] {
        if !b.is_empty() && b.len() != p {
            return Err(LmError::Bounds {
                expected: p,
                got: b.len(),
            });
        }
    }
    let n = pr.residual_count();
    let mut x = x0.to_vec();
    clip(&mut x, o);
    let mut r = vec![0.0; n];
    pr.residuals(&x, &mut r).map_err(LmError::Start)?;
    let cost = sum_sq(&r);
    if !cost.is_finite() {
        return Err(LmError::StartNotFinite);
    }
    let mut s = State {
        x,
        r,
        cost,
        lambda: o.lambda,
        rejected: 0,
        failed: 0,
    };
    let mut jac = vec![0.0; n * p];
    let mut iterations = 0;
    let mut stop = None;
    loop {
        pr.jacobian(&s.x, &s.r, &mut jac)
            .map_err(|source| LmError::Jacobian {
                iteration: iterations,
                source,
            })?;
        if stop.is_some() {
            break;
        }
        if iterations >= o.max_iterations {
            stop = Some(Stop::MaxIterations);
            break;
        }
        iterations += 1;
        let (a, g) = normal_equations(&jac, &s.r, p);
        let free = free_set(&s.x, &g, o);
        if free.is_empty() {
            stop = Some(Stop::AtBounds);
            break;
        }
        match try_steps(pr, &mut s, &a, &g, &free, o) {
            Trial::Accepted { small_change } => {
                if small_change {
                    stop = Some(Stop::SmallCostChange);
                }
            }
            // the Jacobian in hand is at s.x: stop without recomputing it
            Trial::SmallStep => {
                stop = Some(Stop::SmallStep);
                break;
            }
            Trial::NoDescent => {
                stop = Some(Stop::NoDescent);
                break;
            }
        }
    }
    Ok(Minimum {
        x: s.x,
        cost: s.cost,
        residuals: s.r,
        jacobian: jac,
        iterations,
        rejected_trials: s.rejected,
        failed_trials: s.failed,
        stop: stop.expect("set before leaving the loop"),
    })
}

/// Inverse of a symmetric positive definite p × p matrix (row-major), or
/// `None` when it is singular.
pub(crate) fn inverse(a: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut lu = a.to_vec();
    let mut piv = vec![0; p];
    lu_factor(&mut lu, p, &mut piv).ok()?;
    let mut inv = vec![0.0; p * p];
    for k in 0..p {
        let mut col = vec![0.0; p];
        col[k] = 1.0;
        lu_solve(&lu, p, &piv, &mut col);
        for i in 0..p {
            inv[i * p + k] = col[i];
        }
    }
    inv.iter().all(|v| v.is_finite()).then_some(inv)
}

/// Covariance `s²·(JᵀJ)⁻¹` with `s² = S/(n − p)` (row-major p × p), or
/// `None` when `JᵀJ` is singular or `n ≤ p`.
pub fn covariance(jac: &[f64], r: &[f64], p: usize) -> Option<Vec<f64>> {
    let n = r.len();
    if n <= p {
        return None;
    }
    let (a, _) = normal_equations(jac, r, p);
    let s2 = sum_sq(r) / (n - p) as f64;
    inverse(&a, p).map(|inv| inv.into_iter().map(|v| v * s2).collect())
}

/// Singular value decomposition of an n × p column-major matrix by one-sided
/// Jacobi rotations (Hestenes): the singular values in descending order and
/// the right singular vectors (`v[k]` belongs to `sigma[k]`, p values each).
/// Accurate to the working precision also for tiny singular values, unlike
/// the eigenvalues of `JᵀJ`.
pub(crate) fn svd(a: &[f64], n: usize, p: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut u = a.to_vec();
    let mut v = vec![0.0; p * p];
    for k in 0..p {
        v[k * p + k] = 1.0;
    }
    for _sweep in 0..60 {
        let mut rotated = false;
        for i in 0..p {
            for j in i + 1..p {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for k in 0..n {
                    let (x, y) = (u[i * n + k], u[j * n + k]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma.abs() <= 1e-15 * (alpha * beta).sqrt() || gamma == 0.0 {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let t = if zeta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for k in 0..n {
                    let (x, y) = (u[i * n + k], u[j * n + k]);
                    u[i * n + k] = c * x - s * y;
                    u[j * n + k] = s * x + c * y;
                }
                for k in 0..p {
                    let (x, y) = (v[i * p + k], v[j * p + k]);
                    v[i * p + k] = c * x - s * y;
                    v[j * p + k] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut pairs: Vec<(f64, Vec<f64>)> = (0..p)
        .map(|k| {
            let s = u[k * n..(k + 1) * n]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt();
            (s, v[k * p..(k + 1) * p].to_vec())
        })
        .collect();
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    pairs.into_iter().unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponential decay `y = a·exp(−b t)`; fails for b > `fail_above` and
    /// at the `fail_call`-th evaluation (1-based).
    struct Decay {
        t: Vec<f64>,
        y: Vec<f64>,
        fail_above: f64,
        fail_call: usize,
        calls: std::cell::Cell<usize>,
    }

    /// The test problem's own error: a rate it cannot evaluate.
    #[derive(Debug, Error, Clone, PartialEq)]
    #[error("b = {0} cannot be evaluated")]
    struct NotEvaluable(f64);

    impl Problem for Decay {
        type Error = NotEvaluable;
        fn residual_count(&self) -> usize {
            self.t.len()
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), NotEvaluable> {
            self.calls.set(self.calls.get() + 1);
            if x[1] > self.fail_above || self.calls.get() == self.fail_call {
                return Err(NotEvaluable(x[1]));
            }
            for (k, (t, y)) in self.t.iter().zip(&self.y).enumerate() {
                r[k] = x[0] * (-x[1] * t).exp() - y;
            }
            Ok(())
        }
        fn jacobian(&self, x: &[f64], _r: &[f64], j: &mut [f64]) -> Result<(), NotEvaluable> {
            if x[1] > self.fail_above {
                return Err(NotEvaluable(x[1]));
            }
            let n = self.t.len();
            for (k, t) in self.t.iter().enumerate() {
                let e = (-x[1] * t).exp();
                j[k] = e;
                j[n + k] = -x[0] * t * e;
            }
            Ok(())
        }
    }

    fn decay(fail_above: f64) -> Decay {
        let t: Vec<f64> = (0..40).map(|k| k as f64 * 0.1).collect();
        let y = t.iter().map(|t| 2.0 * (-1.5 * t).exp()).collect();
        Decay {
            t,
            y,
            fail_above,
            fail_call: 0,
            calls: Default::default(),
        }
    }

    #[test]
    fn recovers_exact_parameters() {
        let m = minimize(&decay(f64::INFINITY), &[1.0, 0.3], &Options::default()).unwrap();
        assert!(m.stop.converged(), "{:?}", m.stop);
        assert!(
            (m.x[0] - 2.0).abs() < 1e-8 && (m.x[1] - 1.5).abs() < 1e-8,
            "{:?}",
            m.x
        );
        assert!(m.cost < 1e-20);
    }

    #[test]
    fn a_failing_trial_is_rejected_and_the_minimisation_goes_on() {
        // The first trial (the second evaluation) fails: it is rejected,
        // λ grows, and the minimisation still ends at the truth.
        let d = Decay {
            fail_call: 2,
            ..decay(f64::INFINITY)
        };
        let m = minimize(&d, &[1.0, 0.3], &Options::default()).unwrap();
        assert_eq!(m.failed_trials, 1, "{m:?}");
        assert!(m.stop.converged());
        assert!((m.x[1] - 1.5).abs() < 1e-7, "{:?}", m.x);
    }

    #[test]
    fn a_bound_holds_and_the_other_variable_is_optimal_given_it() {
        let o = Options {
            lower: vec![0.0, 0.0],
            upper: vec![1.8, 10.0],
            ..Options::default()
        };
        let m = minimize(&decay(f64::INFINITY), &[1.0, 0.3], &o).unwrap();
        assert_eq!(m.x[0], 1.8);
        // the gradient in the free variable vanishes at the optimum
        let (_, g) = normal_equations(&m.jacobian, &m.residuals, 2);
        assert!(g[1].abs() < 1e-5 * g[0].abs(), "{g:?}");
        assert!(g[0] < 0.0, "the bound is active: {g:?}");
    }

    #[test]
    fn start_that_cannot_be_evaluated_is_an_error_whose_source_is_the_problems() {
        let e = minimize(&decay(1.0), &[1.0, 1.2], &Options::default()).unwrap_err();
        assert_eq!(e, LmError::Start(NotEvaluable(1.2)));
        assert_eq!(
            e.to_string(),
            "the residuals cannot be evaluated at the start point: b = 1.2 cannot be evaluated"
        );
        let source = std::error::Error::source(&e).expect("the problem's error");
        assert_eq!(
            source.downcast_ref::<NotEvaluable>(),
            Some(&NotEvaluable(1.2))
        );
    }

    /// A Jacobian that cannot be evaluated stops the minimisation with the
    /// iteration and the problem's error; non-finite start residuals are
    /// their own variant.
    #[test]
    fn a_failing_jacobian_and_a_non_finite_start_are_errors() {
        struct NoJacobian;
        impl Problem for NoJacobian {
            type Error = NotEvaluable;
            fn residual_count(&self) -> usize {
                1
            }
            fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), NotEvaluable> {
                r[0] = if x[0] > 5.0 { f64::NAN } else { x[0] };
                Ok(())
            }
            fn jacobian(&self, x: &[f64], _r: &[f64], _j: &mut [f64]) -> Result<(), NotEvaluable> {
                Err(NotEvaluable(x[0]))
            }
        }
        let e = minimize(&NoJacobian, &[2.0], &Options::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the Jacobian cannot be evaluated (iteration 0): b = 2 cannot be evaluated"
        );
        assert!(std::error::Error::source(&e).is_some_and(|s| s.is::<NotEvaluable>()));
        let e = minimize(&NoJacobian, &[6.0], &Options::default()).unwrap_err();
        assert_eq!(e, LmError::StartNotFinite);
        assert!(
            e.to_string().ends_with("the residuals are not finite"),
            "{e}"
        );
    }

    #[test]
    fn svd_of_a_known_matrix() {
        // columns (3, 0, 0, 4) and (0, 2, 0, 0): orthogonal, singular values 5 and 2
        let a = [3.0, 0.0, 0.0, 4.0, 0.0, 2.0, 0.0, 0.0];
        let (s, _) = svd(&a, 4, 2);
        assert!(
            (s[0] - 5.0).abs() < 1e-14 && (s[1] - 2.0).abs() < 1e-14,
            "{s:?}"
        );
        // two nearly equal columns: the small singular vector is their difference
        let a = [1.0, 2.0, 3.0, 1.0, 2.0, 3.0 + 1e-9];
        let (s, v) = svd(&a, 3, 2);
        assert!(s[1] / s[0] < 1e-9 && s[1] > 0.0, "{s:?}");
        assert!((v[1][0] + v[1][1]).abs() < 1e-6, "{v:?}");
    }

    #[test]
    fn covariance_of_a_straight_line_fit() {
        // y = a + b t with residuals ±1: var(b) = s²/Σ(t − t̄)²
        let t = [0.0, 1.0, 2.0, 3.0];
        let r = [1.0, -1.0, -1.0, 1.0];
        let mut jac = vec![1.0; 4];
        jac.extend_from_slice(&t);
        let c = covariance(&jac, &r, 2).unwrap();
        let s2 = 4.0 / 2.0;
        assert!((c[3] - s2 / 5.0).abs() < 1e-14, "{c:?}");
    }
}
