//! Uncertainty and identifiability at the optimum: linearised standard
//! errors and 95 % intervals, the correlation matrix, and the singular
//! values of the column-normalised Jacobian with the parameter combination
//! the data do not determine.
//!
//! Linearisation: with `J_u = ∂r/∂u` (u = the value, or its logarithm for a
//! `log` parameter) and `s² = S/(n − p)`, `cov(u) = s²·(J_uᵀJ_u)⁻¹`; the
//! 95 % interval is `u ± t_{0.975, n−p}·se(u)`, mapped back to the value
//! (asymmetric for `log`).
//!
//! Identifiability (the collinearity analysis of Brun et al. 2001): every
//! column of `J_u` is divided by its norm, so the singular values measure
//! only how nearly parallel the parameters' effects are, not their units.
//! Two parameters that enter only as a product have parallel columns, a
//! zero singular value and the right singular vector `(1, −1)` in the
//! logarithms: the data fix `θ_i·θ_j` and nothing else.
//!
//! ## References
//! - Brun R., Reichert P., Künsch H. R. Practical identifiability analysis of
//!   large environmental simulation models. Water Resour. Res. 37 (2001) 1015–1030.

use super::spec::{FitParameter, Scale};
use crate::lsq::{inverse, normal_equations, svd};

/// The 0.975 quantile of Student's t with `df` degrees of freedom
/// (Cornish–Fisher expansion; within 3e-3 for df ≥ 5, 1e-4 for df ≥ 30,
/// exact as df → ∞; a calibration has df ≥ 18).
pub(crate) fn t_quantile_975(df: f64) -> f64 {
    let z: f64 = 1.959_963_984_540_054;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * df)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * df * df)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * df.powi(3))
}

/// The 0.95 quantile of χ² with `df` degrees of freedom: tabulated for
/// df = 1..10 (to 6 digits), the Wilson–Hilferty cube-root approximation
/// above (within 0.1 % for df > 10).
pub fn chi2_quantile_95(df: f64) -> f64 {
    const TABLE: [f64; 10] = [
        3.841_459, 5.991_465, 7.814_728, 9.487_729, 11.070_498, 12.591_587, 14.067_140, 15.507_313,
        16.918_978, 18.307_038,
    ];
    let k = df.round();
    if (df - k).abs() < 1e-12 && (1.0..=10.0).contains(&k) {
        return TABLE[k as usize - 1];
    }
    let z = 1.644_853_626_951_472_2;
    let c = 2.0 / (9.0 * df);
    df * (1.0 - c + z * c.sqrt()).powi(3)
}

/// Linearised uncertainty of one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearised {
    /// Standard error in the value's unit (NaN when the Jacobian is singular).
    pub standard_error: f64,
    /// The measurement noise's part of it.
    pub noise: f64,
    /// The drive's part of it (0 without drive terms).
    pub drive: f64,
    /// Degrees of freedom of the t quantile (Satterthwaite's, with drive terms).
    pub dof: f64,
    /// 95 % interval [lower, upper].
    pub ci95: [f64; 2],
}

/// The drive's uncertainty and the noise's correlation in the
/// linearisation (see `drive_error`, `compare`): with
/// them the covariance of `u` is `σ² A⁻¹ M A⁻¹ + (1/R) Σ_r Δu_r Δu_rᵀ`,
/// `A = JᵀJ`, `Δu_r = A⁻¹ Jᵀ e_r`, J the Jacobian of the residuals in u.
pub(crate) struct DriveTerms<'a> {
    /// `M` (p × p, row-major, in u): `Jᵀ Cov(noise) J / σ²`, e.g.
    /// `Σ_k d_k J_k J_kᵀ` for independent noise whose share of sample k's
    /// variance is d_k.
    pub noise_gram: Vec<f64>,
    /// `e_r`: each draw's deviations, in the residuals' units and weights.
    pub deviations: &'a [Vec<f64>],
    /// The noise variance σ² that scales `M`.
    pub noise_variance: f64,
}

/// Everything the linearisation gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Each parameter's linearised uncertainty, in parameter order.
    pub per_parameter: Vec<Linearised>,
    /// Standard error of each search coordinate u (the value, or its
    /// logarithm) (NaN where singular).
    pub se_u: Vec<f64>,
    /// Degrees of freedom of each parameter's interval.
    pub dof: Vec<f64>,
    /// Correlation matrix (NaN where singular).
    pub correlation: Vec<Vec<f64>>,
    /// Covariance of u (row-major), if JᵀJ is regular.
    pub covariance_u: Option<Vec<f64>>,
    /// s = sqrt(S/(n − p)), the residual standard deviation (weighted).
    pub s: f64,
    /// Singular values of the column-normalised Jacobian, descending.
    pub singular_values: Vec<f64>,
    /// σ_max/σ_min of the column-normalised Jacobian (∞ when σ_min = 0).
    pub condition_number: f64,
    /// Right singular vector of σ_min in the column-normalised coordinates.
    pub weakest_direction: Vec<f64>,
    /// Parameters whose Jacobian column is zero (no effect on the residuals).
    pub insensitive: Vec<usize>,
}

/// Jacobian in u coordinates from the unit-box one (column-major, in place).
pub(crate) fn jacobian_u(jac_z: &[f64], n: usize, params: &[FitParameter]) -> Vec<f64> {
    let mut j = jac_z.to_vec();
    for (k, p) in params.iter().enumerate() {
        let (a, b) = p.u_bounds();
        j[k * n..(k + 1) * n].iter_mut().for_each(|v| *v /= b - a);
    }
    j
}

/// Linearised uncertainty at the optimum `values` with residuals `r` and
/// the Jacobian `jac_z` in unit-box coordinates: `s²(JᵀJ)⁻¹`.
pub fn uncertainty(
    params: &[FitParameter],
    values: &[f64],
    r: &[f64],
    jac_z: &[f64],
) -> Uncertainty {
    uncertainty_with(params, values, r, jac_z, None)
}

/// `A⁻¹ M A⁻¹` for p × p row-major matrices.
fn sandwich(inv: &[f64], m: &[f64], p: usize) -> Vec<f64> {
    let mut t = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            t[i * p + j] = (0..p).map(|k| inv[i * p + k] * m[k * p + j]).sum();
        }
    }
    let mut out = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            out[i * p + j] = (0..p).map(|k| t[i * p + k] * inv[k * p + j]).sum();
        }
    }
    out
}

/// The covariance of `u` and the degrees of freedom of each variance:
/// `s²(JᵀJ)⁻¹` with n − p, or with drive terms their two parts and
/// Satterthwaite's degrees of freedom.
fn covariance_u(
    ju: &[f64],
    a: &[f64],
    r: &[f64],
    p: usize,
    drive: Option<&DriveTerms>,
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let n = r.len();
    let dof = (n - p) as f64;
    let inv = inverse(a, p)?;
    let Some(dt) = drive else {
        let s2 = r.iter().map(|v| v * v).sum::<f64>() / dof;
        let cov: Vec<f64> = inv.iter().map(|v| v * s2).collect();
        return Some((cov, vec![0.0; p * p], vec![dof; p]));
    };
    let noise: Vec<f64> = sandwich(&inv, &dt.noise_gram, p)
        .into_iter()
        .map(|v| v * dt.noise_variance)
        .collect();
    let mut drive_cov = vec![0.0; p * p];
    let draws = dt.deviations.len();
    for e in dt.deviations {
        let g: Vec<f64> = (0..p)
            .map(|i| (0..n).map(|k| ju[i * n + k] * e[k]).sum())
            .collect();
        let du: Vec<f64> = (0..p)
            .map(|i| (0..p).map(|j| inv[i * p + j] * g[j]).sum())
            .collect();
        for i in 0..p {
            for j in 0..p {
                drive_cov[i * p + j] += du[i] * du[j] / draws as f64;
            }
        }
    }
    let df_drive = (draws as f64 - 1.0).max(1.0);
    let dofs = (0..p)
        .map(|k| {
            let (ve, vd) = (noise[k * p + k], drive_cov[k * p + k]);
            if vd <= 0.0 {
                dof
            } else {
                (ve + vd).powi(2) / (ve * ve / dof + vd * vd / df_drive)
            }
        })
        .collect();
    Some((noise, drive_cov, dofs))
}

/// [`uncertainty`] with the drive's terms (see [`DriveTerms`]).
pub(crate) fn uncertainty_with(
    params: &[FitParameter],
    values: &[f64],
    r: &[f64],
    jac_z: &[f64],
    drive: Option<&DriveTerms>,
) -> Uncertainty {
    let p = params.len();
    let n = r.len();
    let ju = jacobian_u(jac_z, n, params);
    let (a, _) = normal_equations(&ju, r, p);
    let dof = (n - p) as f64;
    let s2 = r.iter().map(|v| v * v).sum::<f64>() / dof;
    let parts = covariance_u(&ju, &a, r, p, drive)
        .filter(|(c, d, _)| (0..p).all(|k| c[k * p + k] + d[k * p + k] > 0.0));
    let cov = parts
        .as_ref()
        .map(|(c, d, _)| c.iter().zip(d).map(|(x, y)| x + y).collect::<Vec<f64>>());
    let mut se_us = vec![f64::NAN; p];
    let mut dof_out = vec![dof; p];
    let per_parameter = (0..p)
        .map(|k| {
            let (se_u, se_noise, se_drive, df) = match &parts {
                Some((c, d, dofs)) => {
                    let (ve, vd) = (c[k * p + k], d[k * p + k]);
                    ((ve + vd).sqrt(), ve.sqrt(), vd.sqrt(), dofs[k])
                }
                None => (f64::NAN, f64::NAN, f64::NAN, dof),
            };
            se_us[k] = se_u;
            dof_out[k] = df;
            let tq = t_quantile_975(df);
            let v = values[k];
            match params[k].scale {
                Scale::Linear => Linearised {
                    standard_error: se_u,
                    noise: se_noise,
                    drive: se_drive,
                    dof: df,
                    ci95: [v - tq * se_u, v + tq * se_u],
                },
                Scale::Log => Linearised {
                    standard_error: v * se_u,
                    noise: v * se_noise,
                    drive: v * se_drive,
                    dof: df,
                    ci95: [v * (-tq * se_u).exp(), v * (tq * se_u).exp()],
                },
            }
        })
        .collect();
    let correlation = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| {
                    cov.as_ref().map_or(f64::NAN, |c| {
                        c[i * p + j] / (c[i * p + i] * c[j * p + j]).sqrt()
                    })
                })
                .collect()
        })
        .collect();
    let norms: Vec<f64> = (0..p)
        .map(|k| {
            ju[k * n..(k + 1) * n]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let biggest = norms.iter().cloned().fold(0.0, f64::max);
    let insensitive: Vec<usize> = (0..p).filter(|&k| norms[k] <= 1e-12 * biggest).collect();
    let mut scaled = ju.clone();
    for k in 0..p {
        let d = if norms[k] > 0.0 { norms[k] } else { 1.0 };
        scaled[k * n..(k + 1) * n].iter_mut().for_each(|v| *v /= d);
    }
    let (sv, vecs) = svd(&scaled, n, p);
    let smin = *sv.last().expect("p ≥ 1");
    let condition_number = if smin > 0.0 {
        sv[0] / smin
    } else {
        f64::INFINITY
    };
    Uncertainty {
        per_parameter,
        se_u: se_us,
        dof: dof_out,
        correlation,
        covariance_u: cov,
        s: s2.sqrt(),
        singular_values: sv,
        condition_number,
        weakest_direction: vecs.last().cloned().unwrap_or_default(),
        insensitive,
    }
}

/// The parameters that make up the weakest direction and the combination
/// of them that the data do determine, e.g. `mu_v0 · mu_p0` for two
/// parameters that enter only as a product.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Unidentified {
    /// Indices of the parameters in the weakest direction (|component| > 0.3).
    pub parameters: Vec<usize>,
    /// The determined combination, in words.
    pub determined: String,
}

/// Names the parameters of the weakest direction `v` (column-normalised
/// coordinates) and, for two of them, the combination that is determined.
pub(crate) fn unidentified(
    params: &[FitParameter],
    values: &[f64],
    jac_z: &[f64],
    n: usize,
    v: &[f64],
) -> Unidentified {
    let ju = jacobian_u(jac_z, n, params);
    let involved: Vec<usize> = (0..v.len()).filter(|&k| v[k].abs() > 0.3).collect();
    // the direction in u, then in relative changes (d ln θ) where θ > 0
    let du: Vec<f64> = (0..v.len())
        .map(|k| {
            let norm = ju[k * n..(k + 1) * n]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 { v[k] / norm } else { 0.0 }
        })
        .collect();
    let relative = involved.iter().all(|&k| values[k] > 0.0);
    let d: Vec<f64> = (0..v.len())
        .map(|k| match (params[k].scale, relative) {
            (Scale::Log, _) => du[k],
            (Scale::Linear, true) => du[k] / values[k],
            (Scale::Linear, false) => du[k],
        })
        .collect();
    let name = |k: usize| params[k].short_name().to_string();
    let determined = if involved.len() == 2 {
        let (i, j) = (involved[0], involved[1]);
        // a·x_i + b·x_j is determined when (a, b) ⊥ (d_i, d_j): b/a = −d_i/d_j
        let e = -d[i] / d[j];
        if relative {
            let power = if (e - 1.0).abs() < 0.05 {
                format!("{} · {}", name(i), name(j))
            } else if (e + 1.0).abs() < 0.05 {
                format!("{} / {}", name(i), name(j))
            } else {
                format!("{} · {}^{:.3}", name(i), name(j), e)
            };
            format!("{power} (a change of one is compensated by the other)")
        } else {
            format!("{} + {:.4}·{}", name(i), e, name(j))
        }
    } else {
        let parts: Vec<String> = involved
            .iter()
            .map(|&k| {
                format!(
                    "{:+.3} {}",
                    d[k],
                    if relative {
                        format!("ln {}", name(k))
                    } else {
                        name(k)
                    }
                )
            })
            .collect();
        format!(
            "every combination except the direction ({}) of {}",
            parts.join(", "),
            involved
                .iter()
                .map(|&k| name(k))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    Unidentified {
        parameters: involved,
        determined,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The χ² 0.95 quantile (the several-minima threshold) against the
    /// tables (Abramowitz & Stegun 26.8; NIST/SEMATECH e-Handbook 1.3.6.7.4):
    /// the table of df ≤ 10 to 1e-6, the Wilson–Hilferty branch above
    /// within its stated 0.1 %.
    #[test]
    fn chi2_quantile_matches_the_tables() {
        for (df, want) in [
            (1.0, 3.841459),
            (2.0, 5.991465),
            (3.0, 7.814728),
            (5.0, 11.070498),
            (10.0, 18.307038),
        ] {
            let got = chi2_quantile_95(df);
            assert!((got - want).abs() < 1e-6, "df {df}: {got} against {want}");
        }
        for (df, want) in [
            (11.0, 19.675138),
            (15.0, 24.995790),
            (20.0, 31.410433),
            (30.0, 43.772972),
            (50.0, 67.504807),
            (100.0, 124.342113),
        ] {
            let got = chi2_quantile_95(df);
            assert!(
                ((got - want) / want).abs() < 1e-3,
                "df {df}: {got} against {want}"
            );
        }
    }

    #[test]
    fn t_quantile_matches_tables() {
        // tables: t_{0.975}(5) = 2.5706, (10) = 2.2281, (30) = 2.0423, (∞) = 1.9600
        for (df, t) in [(5.0, 2.5706), (10.0, 2.2281), (30.0, 2.0423), (1e9, 1.9600)] {
            assert!(
                (t_quantile_975(df) - t).abs() < 3e-3,
                "df {df}: {}",
                t_quantile_975(df)
            );
        }
    }

    /// Student's t quantile t_{0.975}(df) from the tables (8 digits, e.g.
    /// Abramowitz & Stegun Table 26.10; every value reproduced by Simpson
    /// integration of the t density and bisection). The Cornish–Fisher
    /// series stops after the df⁻³ term, so its error is O(df⁻⁴): within
    /// 2/df⁴ at every df ≥ 5 (measured: 2.8e-3 at 5, 1.6e-5 at 18, 2.0e-6
    /// at 30). A dropped or wrong term, or df off by one, is 10⁻⁴ or more
    /// at df = 18, the smallest a calibration has.
    #[test]
    fn t_quantile_is_within_its_series_error_of_the_tables() {
        let table = [
            (5.0, 2.570_581_84),
            (8.0, 2.306_004_14),
            (10.0, 2.228_138_85),
            (12.0, 2.178_812_83),
            (15.0, 2.131_449_55),
            (18.0, 2.100_922_04),
            (20.0, 2.085_963_45),
            (25.0, 2.059_538_55),
            (30.0, 2.042_272_46),
            (40.0, 2.021_075_39),
            (60.0, 2.000_297_82),
            (120.0, 1.979_930_41),
            (1000.0, 1.962_339_08),
        ];
        for (df, t) in table {
            let got = t_quantile_975(df);
            eprintln!("t_0.975({df}) = {got:.8}, tables {t:.8}: {:+.2e}", got - t);
            // the series' error, and the tables' rounding to 8 decimals
            let bound = 2.0 / df.powi(4) + 5e-9;
            assert!(
                (got - t).abs() < bound,
                "t_0.975({df}) = {got:.8}, tables {t:.8}: off by {:.2e}, bound {bound:.1e}",
                (got - t).abs()
            );
            // and always below the exact value (every omitted term is positive)
            assert!(got < t + 1e-8, "df {df}");
        }
        assert!((t_quantile_975(1e12) - 1.959_963_984_540_054).abs() < 1e-11);
    }

    fn p(key: &str, scale: Scale) -> FitParameter {
        FitParameter {
            key: key.into(),
            lower: 0.1,
            upper: 10.0,
            start: None,
            scale,
        }
    }

    #[test]
    fn a_product_pair_is_found_and_named() {
        // r_i = a·b·t_i − y_i: columns ∂r/∂a = b·t, ∂r/∂b = a·t are parallel
        let params = [p("x.a", Scale::Linear), p("x.b", Scale::Log)];
        let (a, b) = (2.0, 3.0);
        let n = 20;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
        let r: Vec<f64> = (0..n).map(|i| 0.01 * ((i * 7 % 5) as f64 - 2.0)).collect();
        let mut jz = Vec::new();
        // unit-box Jacobian: ∂r/∂z = ∂r/∂u·(u_hi − u_lo)
        let (la, ha) = params[0].u_bounds();
        let (lb, hb) = params[1].u_bounds();
        jz.extend(t.iter().map(|t| b * t * (ha - la)));
        jz.extend(t.iter().map(|t| a * b * t * (hb - lb))); // ∂/∂ln b = a·b·t
        let u = uncertainty(&params, &[a, b], &r, &jz);
        assert!(u.condition_number > 1e10, "{}", u.condition_number);
        let w = unidentified(&params, &[a, b], &jz, n, &u.weakest_direction);
        assert_eq!(w.parameters, vec![0, 1]);
        assert!(w.determined.starts_with("a · b"), "{}", w.determined);
    }

    #[test]
    fn independent_parameters_are_well_conditioned_with_textbook_errors() {
        // r = a + b·t − y, t symmetric: se(a) = s/√n, se(b) = s/√Σt²
        let params = [p("x.a", Scale::Linear), p("x.b", Scale::Linear)];
        let t = [-1.5, -0.5, 0.5, 1.5];
        let r = [0.1, -0.1, -0.1, 0.1];
        let w = params[0].u_bounds().1 - params[0].u_bounds().0;
        let mut jz: Vec<f64> = vec![w; 4];
        jz.extend(t.iter().map(|t| t * w));
        let u = uncertainty(&params, &[1.0, 2.0], &r, &jz);
        let s = (0.04f64 / 2.0).sqrt();
        assert!((u.per_parameter[0].standard_error - s / 2.0).abs() < 1e-12);
        assert!((u.per_parameter[1].standard_error - s / 5.0f64.sqrt()).abs() < 1e-12);
        assert!(u.correlation[0][1].abs() < 1e-12);
        assert!((u.condition_number - 1.0).abs() < 1e-9);
    }

    /// Linear least squares with a known answer: y = β0 + β1·t + β2·t² +
    /// ε at 21 points (n − p = 18), fitted by [`crate::lsq::minimize`] in
    /// unit-box coordinates as a calibration is, and the linearised
    /// uncertainty of [`uncertainty`] against the exact results written
    /// here: β̂ = (XᵀX)⁻¹Xᵀy, s² = RSS/(n − p), cov = s²(XᵀX)⁻¹ (the 3 × 3
    /// inverse by cofactors), the interval β̂ ± t_{0.975}(18)·se with the
    /// tabulated t = 2.10092204 (its series value is 1.55e-5 below it,
    /// hence the tolerance 2/18⁴ = 1.9e-5 of se, the series' error bound of
    /// the test above). The correlation is the covariance
    /// normalised, with a unit diagonal.
    #[test]
    fn a_linear_problem_has_the_exact_estimates_errors_and_intervals() {
        let (x, y, truth) = linear_data(7);
        let params = quadratic_params();
        let (values, r, jz) = fit_linear(&params, &x, &y);
        let u = uncertainty(&params, &values, &r, &jz);
        let (beta, cov) = exact_ols(&x, &y);
        let t18 = 2.100_922_04;
        for k in 0..3 {
            let se = cov[k][k].sqrt();
            assert!(
                (values[k] - beta[k]).abs() < 1e-8 * (1.0 + beta[k].abs()),
                "β{k}"
            );
            let l = u.per_parameter[k];
            assert!(
                (l.standard_error - se).abs() < 1e-9 * se,
                "se(β{k}) = {} vs {se}",
                l.standard_error
            );
            for (got, want) in l.ci95.iter().zip([beta[k] - t18 * se, beta[k] + t18 * se]) {
                assert!(
                    (got - want).abs() < 2.0 / 18f64.powi(4) * se,
                    "interval of β{k}: {:?} vs [{}, {}]",
                    l.ci95,
                    beta[k] - t18 * se,
                    beta[k] + t18 * se
                );
            }
            for j in 0..3 {
                let c = u.covariance_u.as_ref().unwrap()[k * 3 + j];
                assert!((c - cov[k][j]).abs() < 1e-9 * (cov[k][k] * cov[j][j]).sqrt());
                let want = cov[k][j] / (cov[k][k] * cov[j][j]).sqrt();
                assert!((u.correlation[k][j] - want).abs() < 1e-9, "ρ{k}{j}");
                assert!((u.correlation[k][j] - u.correlation[j][k]).abs() < 1e-12);
            }
            assert!((u.correlation[k][k] - 1.0).abs() < 1e-14);
        }
        // the columns of t and t² on [0, 2] are far from orthogonal
        assert!(u.correlation[1][2] < -0.9, "{:?}", u.correlation);
        let rss: f64 = r.iter().map(|v| v * v).sum();
        assert!((u.s - (rss / 18.0).sqrt()).abs() < 1e-12);
        assert!(truth.iter().all(|b| b.is_finite()));
    }

    /// Over 400 seeded noise draws, the exact 95 % interval of each
    /// coefficient covers the true value in 95 % of them, within the
    /// binomial bound 4·√(400·0.95·0.05) = 17.4 of 380 (with the normal
    /// quantile 1.96 instead of t it would be 93.4 %; the check is that
    /// the interval is a confidence interval at all, the exactness is the
    /// test above).
    #[test]
    fn linearised_intervals_of_a_linear_problem_cover_at_their_level() {
        let params = quadratic_params();
        let mut covered = [0usize; 3];
        let seeds = 400;
        for seed in 0..seeds {
            let (x, y, truth) = linear_data(1000 + seed);
            let (values, r, jz) = fit_linear(&params, &x, &y);
            let u = uncertainty(&params, &values, &r, &jz);
            for k in 0..3 {
                let [lo, hi] = u.per_parameter[k].ci95;
                covered[k] += (lo <= truth[k] && truth[k] <= hi) as usize;
            }
        }
        eprintln!("linearised 95 % intervals covered β in {covered:?} of {seeds} noise draws");
        let bound = 4.0 * (seeds as f64 * 0.95 * 0.05).sqrt();
        for (k, c) in covered.iter().enumerate() {
            assert!(
                (*c as f64 - 0.95 * seeds as f64).abs() < bound,
                "β{k} covered in {c} of {seeds}"
            );
        }
    }

    /// The standard error and interval of a `log` parameter against a
    /// finite-difference propagation: the same problem fitted with the
    /// parameter linear gives se(θ) directly; in log coordinates the code
    /// reports θ·se(ln θ) (the delta method, dθ/d ln θ = θ), which must
    /// agree to the finite-difference error of the Jacobians, and the
    /// interval θ·exp(±t·se(ln θ)), asymmetric about θ.
    #[test]
    fn a_log_parameter_has_the_propagated_standard_error_and_interval() {
        // y = a·exp(−b·t) + noise, b on a log scale
        let t: Vec<f64> = (0..25).map(|i| 0.1 * i as f64).collect();
        let noise = |i: usize| 0.01 * (((i * 37 + 11) % 17) as f64 / 8.0 - 1.0);
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 2.0 * (-1.3 * t).exp() + noise(i))
            .collect();
        let lin = [
            param("x.a", 0.5, 5.0, Scale::Linear),
            param("x.b", 0.1, 10.0, Scale::Linear),
        ];
        let log = [lin[0].clone(), param("x.b", 0.1, 10.0, Scale::Log)];
        let residuals = |ps: &[FitParameter], z: &[f64]| -> Vec<f64> {
            let (a, b) = (ps[0].from_unit(z[0]), ps[1].from_unit(z[1]));
            t.iter()
                .zip(&y)
                .map(|(t, y)| a * (-b * t).exp() - y)
                .collect()
        };
        // the optimum, by the calibration's minimiser in the linear box
        struct Fit<'a>(&'a dyn Fn(&[f64]) -> Vec<f64>, usize);
        impl crate::lsq::Problem for Fit<'_> {
            type Error = std::convert::Infallible;
            fn residual_count(&self) -> usize {
                self.1
            }
            fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), Self::Error> {
                r.copy_from_slice(&(self.0)(x));
                Ok(())
            }
            fn jacobian(&self, x: &[f64], _r: &[f64], j: &mut [f64]) -> Result<(), Self::Error> {
                j.copy_from_slice(&central_jacobian(self.0, x, self.1));
                Ok(())
            }
        }
        let f = |z: &[f64]| residuals(&lin, z);
        let m = crate::lsq::minimize(
            &Fit(&f, t.len()),
            &[0.5, 0.5],
            &crate::lsq::Options::default(),
        )
        .unwrap();
        let values = [lin[0].from_unit(m.x[0]), lin[1].from_unit(m.x[1])];
        let z_log = [log[0].to_unit(values[0]), log[1].to_unit(values[1])];
        let r = residuals(&lin, &m.x);
        let j_lin = central_jacobian(&|z: &[f64]| residuals(&lin, z), &m.x, t.len());
        let j_log = central_jacobian(&|z: &[f64]| residuals(&log, z), &z_log, t.len());
        let u_lin = uncertainty(&lin, &values, &r, &j_lin);
        let u_log = uncertainty(&log, &values, &r, &j_log);
        let (se_lin, se_log) = (
            u_lin.per_parameter[1].standard_error,
            u_log.per_parameter[1].standard_error,
        );
        assert!(se_lin > 0.0 && se_lin.is_finite());
        assert!(
            (se_log / se_lin - 1.0).abs() < 1e-6,
            "se(b) with b on a log scale {se_log:.6e}, propagated from the linear fit {se_lin:.6e}"
        );
        // the linear parameter a is the same in both
        let (a_lin, a_log) = (u_lin.per_parameter[0], u_log.per_parameter[0]);
        assert!((a_lin.standard_error / a_log.standard_error - 1.0).abs() < 1e-6);
        // the log interval: b·exp(±t·se(ln b)), se(ln b) = se(b)/b
        let b = values[1];
        let tq = t_quantile_975(23.0);
        let ci = u_log.per_parameter[1].ci95;
        let want = [b * (-tq * se_lin / b).exp(), b * (tq * se_lin / b).exp()];
        for (g, w) in ci.iter().zip(want) {
            assert!((g - w).abs() < 1e-6 * se_lin, "{ci:?} vs {want:?}");
        }
        assert!(
            (ci[0] * ci[1] - b * b).abs() < 1e-9 * b * b,
            "geometric about b"
        );
        assert!(b - ci[0] < ci[1] - b);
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

    fn quadratic_params() -> [FitParameter; 3] {
        [
            param("x.b0", -10.0, 10.0, Scale::Linear),
            param("x.b1", -5.0, 15.0, Scale::Linear),
            param("x.b2", -20.0, 4.0, Scale::Linear),
        ]
    }

    /// The design (rows 1, t, t² at t = 0, 0.1, …, 2), y with Gaussian
    /// noise of sd 0.3 (Box–Muller on a seeded Pcg64), the true β.
    fn linear_data(seed: u64) -> (Vec<[f64; 3]>, Vec<f64>, [f64; 3]) {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let truth = [1.5, 2.0, -0.75];
        let x: Vec<[f64; 3]> = (0..21)
            .map(|i| {
                let t = 0.1 * i as f64;
                [1.0, t, t * t]
            })
            .collect();
        let y = x
            .iter()
            .map(|row| {
                let (u1, u2): (f64, f64) = (rng.random(), rng.random());
                let e = (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                row.iter().zip(truth).map(|(a, b)| a * b).sum::<f64>() + 0.3 * e
            })
            .collect();
        (x, y, truth)
    }

    /// Central differences of `f` at `z` (column-major, n rows).
    fn central_jacobian(f: &dyn Fn(&[f64]) -> Vec<f64>, z: &[f64], n: usize) -> Vec<f64> {
        let h = 1e-6;
        let mut j = vec![0.0; n * z.len()];
        for k in 0..z.len() {
            let (mut up, mut down) = (z.to_vec(), z.to_vec());
            up[k] += h;
            down[k] -= h;
            let (fu, fd) = (f(&up), f(&down));
            for i in 0..n {
                j[k * n + i] = (fu[i] - fd[i]) / (2.0 * h);
            }
        }
        j
    }

    /// Fits the linear model in the unit box with [`crate::lsq::minimize`]:
    /// the values, the residuals and the unit-box Jacobian at the optimum.
    fn fit_linear(
        params: &[FitParameter],
        x: &[[f64; 3]],
        y: &[f64],
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        struct Linear<'a> {
            params: &'a [FitParameter],
            x: &'a [[f64; 3]],
            y: &'a [f64],
        }
        impl crate::lsq::Problem for Linear<'_> {
            type Error = std::convert::Infallible;
            fn residual_count(&self) -> usize {
                self.y.len()
            }
            fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), Self::Error> {
                let b: Vec<f64> = self
                    .params
                    .iter()
                    .zip(z)
                    .map(|(p, z)| p.from_unit(*z))
                    .collect();
                for (i, row) in self.x.iter().enumerate() {
                    r[i] = row.iter().zip(&b).map(|(a, b)| a * b).sum::<f64>() - self.y[i];
                }
                Ok(())
            }
            fn jacobian(&self, _z: &[f64], _r: &[f64], j: &mut [f64]) -> Result<(), Self::Error> {
                let n = self.y.len();
                for (k, p) in self.params.iter().enumerate() {
                    for (i, row) in self.x.iter().enumerate() {
                        j[k * n + i] = row[k] * (p.upper - p.lower);
                    }
                }
                Ok(())
            }
        }
        let pr = Linear { params, x, y };
        let o = crate::lsq::Options {
            lower: vec![0.0; 3],
            upper: vec![1.0; 3],
            ..crate::lsq::Options::default()
        };
        let m = crate::lsq::minimize(&pr, &[0.5; 3], &o).unwrap();
        let values = params
            .iter()
            .zip(&m.x)
            .map(|(p, z)| p.from_unit(*z))
            .collect();
        (values, m.residuals, m.jacobian)
    }

    /// β̂ and s²(XᵀX)⁻¹ of ordinary least squares, by cofactors.
    fn exact_ols(x: &[[f64; 3]], y: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut a = [[0.0; 3]; 3];
        let mut g = [0.0; 3];
        for (row, yi) in x.iter().zip(y) {
            for i in 0..3 {
                g[i] += row[i] * yi;
                for j in 0..3 {
                    a[i][j] += row[i] * row[j];
                }
            }
        }
        let m = |i: usize, j: usize| a[i % 3][j % 3];
        let mut inv = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                // cofactor of (j, i) by the cyclic rule
                inv[i][j] = m(j + 1, i + 1) * m(j + 2, i + 2) - m(j + 1, i + 2) * m(j + 2, i + 1);
            }
        }
        let det: f64 = (0..3).map(|j| a[0][j] * inv[j][0]).sum();
        let mut beta = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                inv[i][j] /= det;
                beta[i] += inv[i][j] * g[j];
            }
        }
        let rss: f64 = x
            .iter()
            .zip(y)
            .map(|(row, yi)| (row.iter().zip(beta).map(|(a, b)| a * b).sum::<f64>() - yi).powi(2))
            .sum();
        let s2 = rss / (y.len() - 3) as f64;
        let cov = inv.map(|row| row.map(|v| v * s2));
        (beta, cov)
    }
}
