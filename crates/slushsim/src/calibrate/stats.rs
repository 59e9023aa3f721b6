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
pub fn t_quantile_975(df: f64) -> f64 {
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
/// linearisation (see [`super::drive_error`], [`super::compare`]): with
/// them the covariance of `u` is `σ² A⁻¹ M A⁻¹ + (1/R) Σ_r Δu_r Δu_rᵀ`,
/// `A = JᵀJ`, `Δu_r = A⁻¹ Jᵀ e_r`, J the Jacobian of the residuals in u.
pub struct DriveTerms<'a> {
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
pub fn jacobian_u(jac_z: &[f64], n: usize, params: &[FitParameter]) -> Vec<f64> {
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
pub fn uncertainty_with(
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
pub struct Unidentified {
    /// Indices of the parameters in the weakest direction (|component| > 0.3).
    pub parameters: Vec<usize>,
    /// The determined combination, in words.
    pub determined: String,
}

/// Names the parameters of the weakest direction `v` (column-normalised
/// coordinates) and, for two of them, the combination that is determined.
pub fn unidentified(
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
}
