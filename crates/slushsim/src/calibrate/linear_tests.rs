//! The calibration's intervals on a linear least-squares problem, whose
//! every interval is known exactly (issue 29).
//!
//! The model `y = β0 + β1·t + β2·t²` at 25 points (n − p = 22), with β2 on
//! a log scale, goes through the code a calibration runs: the minimiser in
//! unit-box coordinates, [`super::stats::uncertainty`],
//! [`super::profile::profile_all`], and the bootstrap's
//! [`super::bootstrap::resample`] with the calibration's refit
//! ([`super::bootstrap::refit_from`], the final refinement's
//! `run_start`). Only the residual function differs: this linear problem
//! instead of the model run ([`super::objective::Residuals`]).
//!
//! The exact answers, written out here (C = (XᵀX)⁻¹ by Gauss–Jordan,
//! s² = RSS/(n − p), se_k = s·√C_kk):
//!
//! - profile: S_prof(β_k) − S_min = (β_k − β̂_k)²/C_kk, so
//!   D = ((β_k − β̂_k)/se_k)² and the 95 % interval is
//!   β̂_k ± √χ²₁(0.95)·se_k, whatever the scale of the coordinate (the
//!   profile does not depend on the parametrisation): the linearised
//!   interval with the normal quantile 1.95996 for Student's t;
//! - parametric bootstrap with noise of sd σ* = s: the refit is
//!   β̂* = β̂ + C Xᵀ σ* ε exactly, so β̂*_k ~ N(β̂_k, se_k²): its standard
//!   deviation is se_k and its 2.5 % and 97.5 % percentiles are
//!   β̂_k ∓ z_{0.975}·se_k (also for the log-scale β2: percentiles do not
//!   depend on the monotone map), and the interval `û ± t·max(se, se_boot)`
//!   tends to the linearised one.

use super::bootstrap::{Fitted, refit_from, resample};
use super::objective::Residuals;
use super::profile::profile_all;
use super::spec::{FitParameter, Scale};
use super::{CalibrationOptions, fitted_parameters, stats};
use crate::lsq::{self, Problem};
use crate::measure::synth::Rng;

/// χ²₁(0.95) from the tables (Abramowitz & Stegun Table 26.8; = z²(0.975)).
const CHI2_TABLE: f64 = 3.841_458_820_694_124;
/// z_{0.975} from the tables.
const Z975: f64 = 1.959_963_984_540_054;

/// `r = Xβ − y` in unit-box coordinates of `params`.
struct Linear {
    params: Vec<FitParameter>,
    x: Vec<[f64; 3]>,
    y: Vec<f64>,
}

impl Linear {
    /// ∂β_k/∂z_k: the range for a linear coordinate, β_k·ln(upper/lower)
    /// for a logarithmic one.
    fn dbeta_dz(&self, z: &[f64], k: usize) -> f64 {
        let p = &self.params[k];
        let (a, b) = p.u_bounds();
        match p.scale {
            Scale::Linear => b - a,
            Scale::Log => p.from_unit(z[k]) * (b - a),
        }
    }
}

impl Problem for Linear {
    type Error = std::convert::Infallible;
    fn residual_count(&self) -> usize {
        self.y.len()
    }
    fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), Self::Error> {
        let beta = self.values(z);
        for (i, row) in self.x.iter().enumerate() {
            r[i] = row.iter().zip(&beta).map(|(a, b)| a * b).sum::<f64>() - self.y[i];
        }
        Ok(())
    }
    fn jacobian(&self, z: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), Self::Error> {
        let n = self.y.len();
        for k in 0..z.len() {
            jac[k * n..(k + 1) * n].copy_from_slice(&self.column(z, r, k)?);
        }
        Ok(())
    }
}

impl Residuals for Linear {
    fn params(&self) -> &[FitParameter] {
        &self.params
    }
    fn column(&self, z: &[f64], _r: &[f64], k: usize) -> Result<Vec<f64>, Self::Error> {
        let d = self.dbeta_dz(z, k);
        Ok(self.x.iter().map(|row| row[k] * d).collect())
    }
}

fn param(key: &str, lower: f64, upper: f64, scale: Scale) -> FitParameter {
    FitParameter {
        key: key.into(),
        lower,
        upper,
        start: None,
        scale,
    }
}

const TRUTH: [f64; 3] = [1.5, -2.0, 0.75];

/// The design (rows 1, t, t² at t = 0, 1/12, …, 2), y = Xβ + noise of sd
/// 0.05 (SplitMix64 normals, seeded).
fn problem(seed: u64) -> Linear {
    let mut rng = Rng(seed);
    let x: Vec<[f64; 3]> = (0..25)
        .map(|i| {
            let t = i as f64 / 12.0;
            [1.0, t, t * t]
        })
        .collect();
    let y = x
        .iter()
        .map(|row| row.iter().zip(TRUTH).map(|(a, b)| a * b).sum::<f64>() + 0.05 * rng.normal())
        .collect();
    Linear {
        params: vec![
            param("x.b0", -10.0, 10.0, Scale::Linear),
            param("x.b1", -8.0, 4.0, Scale::Linear),
            param("x.b2", 0.05, 20.0, Scale::Log),
        ],
        x,
        y,
    }
}

/// β̂, C = (XᵀX)⁻¹ (Gauss–Jordan with partial pivoting) and s² of ordinary
/// least squares.
fn exact_ols(x: &[[f64; 3]], y: &[f64]) -> ([f64; 3], [[f64; 3]; 3], f64) {
    let mut m = [[0.0; 6]; 3];
    let mut g = [0.0; 3];
    for (row, yi) in x.iter().zip(y) {
        for i in 0..3 {
            g[i] += row[i] * yi;
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
        }
    }
    for (i, r) in m.iter_mut().enumerate() {
        r[3 + i] = 1.0;
    }
    for c in 0..3 {
        let piv = (c..3)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap();
        m.swap(c, piv);
        let d = m[c][c];
        m[c].iter_mut().for_each(|v| *v /= d);
        for r in 0..3 {
            if r != c {
                let f = m[r][c];
                let pivot_row = m[c];
                m[r].iter_mut()
                    .zip(pivot_row)
                    .for_each(|(v, p)| *v -= f * p);
            }
        }
    }
    let inv: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| m[i][3 + j]));
    let beta: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| inv[i][j] * g[j]).sum());
    let rss: f64 = x
        .iter()
        .zip(y)
        .map(|(row, yi)| (row.iter().zip(beta).map(|(a, b)| a * b).sum::<f64>() - yi).powi(2))
        .sum();
    (beta, inv, rss / (y.len() - 3) as f64)
}

/// The optimum by the calibration's minimiser in the unit box (tight
/// tolerances: the exact least-squares solution), with its residuals and
/// Jacobian.
fn optimum(lin: &Linear) -> lsq::Minimum {
    let o = lsq::Options {
        lower: vec![0.0; 3],
        upper: vec![1.0; 3],
        ..lsq::Options::default()
    };
    lsq::minimize(lin, &[0.5; 3], &o).unwrap()
}

fn options(lin: &Linear) -> CalibrationOptions {
    CalibrationOptions {
        parameters: lin.params.clone(),
        ..CalibrationOptions::default()
    }
}

/// The profile-likelihood interval of every coefficient of a linear
/// problem is β̂ ± √χ²₁(0.95)·se, the linearised interval with the normal
/// quantile for t (to 1e-7 of se: the profile's inner minimisations stop
/// at ftol 1e-8, and the crossing is refined by regula falsi on √D, exact
/// where √D is linear in z, as for β0 and β1; for the log-scale β2 √D is
/// curved in z and two regula-falsi steps leave more: 1e-5 of se allowed,
/// measured up to 5.6e-7; printed by `cargo test --release -p slushsim
/// --lib calibrate::linear_tests -- --nocapture`), and each profile
/// point's D is ((β − β̂)/se)².
#[test]
fn profile_intervals_of_a_linear_problem_are_the_exact_likelihood_intervals() {
    for seed in [3, 11, 29] {
        let lin = problem(seed);
        let best = optimum(&lin);
        let values = lin.values(&best.x);
        let unc = stats::uncertainty(&lin.params, &values, &best.residuals, &best.jacobian);
        let (beta, c, s2) = exact_ols(&lin.x, &lin.y);
        let o = options(&lin);
        let prof = profile_all(&lin, &best, &unc, &unc.se_u, &o);
        let lin_ci = fitted_parameters(&o, &values, &unc, &best.x);
        for k in 0..3 {
            let se = (s2 * c[k][k]).sqrt();
            assert!(
                (values[k] - beta[k]).abs() < 1e-7 * se,
                "seed {seed}: β̂{k} = {} vs {}",
                values[k],
                beta[k]
            );
            let pi = &prof[k];
            assert!(
                !pi.lower_open && !pi.upper_open,
                "seed {seed}, β{k}: {pi:?}"
            );
            let tol = if k == 2 { 1e-5 * se } else { 1e-7 * se };
            let half = CHI2_TABLE.sqrt() * se;
            for (got, want) in [(pi.lower, beta[k] - half), (pi.upper, beta[k] + half)] {
                eprintln!(
                    "seed {seed}, β{k}: profile bound {got:.10} exact {want:.10}: {:.1e} se",
                    (got - want).abs() / se
                );
                assert!(
                    (got - want).abs() < tol,
                    "seed {seed}, β{k}: profile interval [{}, {}] vs exact [{}, {}] (se {se})",
                    pi.lower,
                    pi.upper,
                    beta[k] - half,
                    beta[k] + half
                );
            }
            // the linearised interval of the linear coefficients, with t
            // for the normal quantile (β2's is exp(±t·se(ln β2)), not linear)
            if k < 2 {
                let t = stats::t_quantile_975(22.0);
                let [lo, hi] = lin_ci[k].ci95;
                let scale = CHI2_TABLE.sqrt() / t;
                assert!((beta[k] - (beta[k] - lo) * scale - pi.lower).abs() < tol);
                assert!((beta[k] + (hi - beta[k]) * scale - pi.upper).abs() < tol);
            }
            // the walk's work: each side steps 1.5 linearised standard
            // errors (D = 2.25 below the threshold), then 1.6 times that
            // (2.4 se, D = 5.76 above it), then two regula-falsi points
            assert_eq!(pi.points.len(), 8, "seed {seed}, β{k}: {:?}", pi.points);
            if k < 2 {
                for (i, want) in [(0, 2.25), (1, 5.76), (4, 2.25), (5, 5.76)] {
                    assert!(
                        (pi.points[i][1] - want).abs() < 1e-6,
                        "seed {seed}, β{k}: point {i} at D = {}, the walk's D {want}",
                        pi.points[i][1]
                    );
                }
            }
            for [v, d] in &pi.points {
                let exact = ((v - beta[k]) / se).powi(2);
                assert!(
                    (d - exact).abs() < 1e-6 * (1.0 + exact),
                    "seed {seed}, β{k}: D({v}) = {d}, exact {exact}"
                );
            }
            // the profile's minima are the optimum's: no lower one is met
            assert!(pi.lowest_cost >= best.cost * (1.0 - 1e-9));
        }
    }
}

/// The bootstrap of a linear problem, B = 8000 replicates of noise with
/// the residual sd s, refitted by the calibration's refit: the spread of
/// each coefficient is se_k within 4 of its Monte-Carlo standard errors,
/// 4/√(2(B − 1)) = 3.2 % relative; the percentile interval is
/// β̂ ± z_{0.975}·se within 4 standard errors of a sample quantile,
/// 4·√(0.025·0.975/B)/φ(1.96)·se = 0.12·se (a 90 % interval's percentiles
/// would be 0.31·se inside); the reported interval is
/// `û ± t·max(se_lin, se_boot)`: the linearised one, wider by at most the
/// spread's error (t·3.2 % of se).
#[test]
fn the_bootstrap_of_a_linear_problem_has_the_exact_spread_and_percentiles() {
    let replicates = 8000;
    let lin = problem(5);
    let best = optimum(&lin);
    let values = lin.values(&best.x);
    let unc = stats::uncertainty(&lin.params, &values, &best.residuals, &best.jacobian);
    let (beta, c, s2) = exact_ols(&lin.x, &lin.y);
    let s = s2.sqrt();
    let o = options(&lin);
    let fitted = fitted_parameters(&o, &values, &unc, &best.x);
    let fitted_y: Vec<f64> = lin
        .x
        .iter()
        .map(|row| row.iter().zip(&values).map(|(a, b)| a * b).sum())
        .collect();
    let weights = vec![1.0; lin.y.len()];
    let f = Fitted {
        z: &best.x,
        mu: &fitted_y,
        parameters: &fitted,
        se_u: &unc.se_u,
        dof: &unc.dof,
        weights: &weights,
    };
    let refit_one = |seed: u64| {
        let mut rng = Rng(seed);
        let replica = Linear {
            params: lin.params.clone(),
            x: lin.x.clone(),
            y: fitted_y.iter().map(|y| y + s * rng.normal()).collect(),
        };
        (refit_from(&replica, &best.x, &o), 1)
    };
    let r = resample(&f, replicates, 7, &refit_one);
    assert_eq!(r.failed, 0);
    assert_eq!(r.evaluations, replicates);
    let b = replicates as f64;
    let sd_rel = 4.0 / (2.0 * (b - 1.0)).sqrt();
    let phi = (-0.5 * Z975 * Z975).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let q_tol = 4.0 * (0.025 * 0.975 / b).sqrt() / phi;
    let t = stats::t_quantile_975(22.0);
    for k in 0..3 {
        let bi = &r.intervals[k];
        let se = (s2 * c[k][k]).sqrt();
        assert_eq!(bi.replicates, replicates);
        eprintln!(
            "β{k}: bootstrap se {:.6e}, exact {se:.6e} ({:+.2} %); percentiles {:?}, exact [{:.6}, {:.6}]",
            bi.standard_error,
            100.0 * (bi.standard_error / se - 1.0),
            bi.percentile_ci95,
            beta[k] - Z975 * se,
            beta[k] + Z975 * se
        );
        assert!(
            (bi.standard_error / se - 1.0).abs() < sd_rel,
            "β{k}: bootstrap se {} vs exact {se} (allowed {:.1} %)",
            bi.standard_error,
            100.0 * sd_rel
        );
        for (got, want) in bi
            .percentile_ci95
            .iter()
            .zip([beta[k] - Z975 * se, beta[k] + Z975 * se])
        {
            assert!(
                (got - want).abs() < q_tol * se,
                "β{k}: percentile interval {:?} vs exact [{}, {}] (allowed {:.3} se)",
                bi.percentile_ci95,
                beta[k] - Z975 * se,
                beta[k] + Z975 * se,
                q_tol
            );
        }
        // û ± t·max(se_lin, se_boot) in u (the logarithm for β2)
        let lin_ci = fitted[k].ci95;
        let to_u = |v: f64| if k == 2 { v.ln() } else { v };
        let (u_hat, se_u) = (to_u(values[k]), unc.se_u[k]);
        for (i, (got, lin_end)) in bi.ci95.iter().zip(lin_ci).enumerate() {
            let dir = if i == 0 { -1.0 } else { 1.0 };
            let widening = dir * (to_u(*got) - to_u(lin_end));
            assert!(
                (-1e-12..=t * sd_rel * se_u).contains(&widening),
                "β{k}: bootstrap interval {:?} vs linearised {lin_ci:?}",
                bi.ci95
            );
            let want_u = u_hat
                + dir * t * se_u.max(bi.standard_error / if k == 2 { values[k] } else { 1.0 });
            assert!(
                (to_u(*got) - want_u).abs() < 1e-9 * se_u,
                "β{k}: bootstrap interval {:?}, end {i} in u {} vs û ± t·max(se_lin, se_boot) = {want_u}",
                bi.ci95,
                to_u(*got)
            );
        }
        assert_eq!(
            bi.widened,
            bi.standard_error / if k == 2 { values[k] } else { 1.0 } > se_u
        );
    }
}

/// A parameter is "determined" when its 95 % interval is narrower than
/// half its bounds: the same problem with β0's bounds [1.42, 1.58] (0.16
/// wide; its interval ≈ 0.115 wide, inside them) leaves β0 undetermined
/// and β1 (bounds 12 wide) determined; the interval is reported as
/// computed, not clipped.
#[test]
fn an_interval_wider_than_half_the_bounds_is_not_determined() {
    let mut lin = problem(3);
    lin.params[0] = param("x.b0", 1.42, 1.58, Scale::Linear);
    let best = optimum(&lin);
    let values = lin.values(&best.x);
    let unc = stats::uncertainty(&lin.params, &values, &best.residuals, &best.jacobian);
    let fitted = fitted_parameters(&options(&lin), &values, &unc, &best.x);
    let (beta, c, s2) = exact_ols(&lin.x, &lin.y);
    let width = 2.0 * stats::t_quantile_975(22.0) * (s2 * c[0][0]).sqrt();
    assert!(
        (0.08..0.16).contains(&width),
        "the test needs an interval between half the bounds and the bounds: {width}"
    );
    assert!((values[0] - beta[0]).abs() < 1e-9, "{values:?} vs {beta:?}");
    let b0 = &fitted[0];
    assert!(
        (b0.ci95[1] - b0.ci95[0] - width).abs() < 1e-4 * width,
        "{:?}",
        b0.ci95
    );
    assert_eq!(b0.clipped, None);
    assert!(!b0.determined, "{b0:?}");
    assert!(fitted[1].determined && fitted[2].determined);
}
