//! Profile-likelihood intervals: for each parameter, the sum of squares
//! minimised over the other parameters with this one held fixed,
//!
//! ```text
//! D(θ_k) = (S_prof(θ_k) − S_min) / s²,   s² = S_min/(n − p),
//! ```
//!
//! and the 95 % interval is where `D ≤ χ²_1(0.95) = 3.841`. Unlike the
//! linearised interval it follows the objective where it is not quadratic
//! (the breakaway instant moves with the friction parameters, so it is
//! not): the interval can be asymmetric, and it is open (reaches a bound)
//! where the data do not bound the parameter.
//!
//! Each side is walked outward from the optimum in growing steps (1.5
//! linearised standard errors, then ×1.6) until `D` crosses the threshold;
//! the crossing is refined by two regula-falsi steps on `√D`, which is
//! linear in the distance where the objective is quadratic.
//!
//! ## References
//! - Venzon D. J., Moolgavkar S. H. A method for computing
//!   profile-likelihood-based confidence intervals. Appl. Statist. 37 (1988) 87–94.
//! - Raue A. et al. Structural and practical identifiability analysis of
//!   partially observed dynamical models by exploiting the profile
//!   likelihood. Bioinformatics 25 (2009) 1923–1929.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::CalibrationOptions;
use super::objective::Residuals;
use super::stats::Uncertainty;
use crate::lsq::{self, LmError, Minimum, Problem};

/// χ²₁ quantile 0.95.
pub(crate) const CHI2_1_95: f64 = 3.841_458_820_694_124;

/// A profile-likelihood interval.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ProfileInterval {
    /// Lower end, in the parameter's unit.
    pub lower: f64,
    /// Upper end, in the parameter's unit.
    pub upper: f64,
    /// The interval reaches the lower bound without crossing the threshold.
    pub lower_open: bool,
    /// The interval reaches the upper bound without crossing the threshold.
    pub upper_open: bool,
    /// Profile points (value, D) in the order computed.
    pub points: Vec<[f64; 2]>,
    /// Lowest sum of squares met on the profile (below the optimum's: a better minimum exists).
    pub lowest_cost: f64,
    /// Values of all parameters at `lowest_cost`.
    pub lowest_values: Vec<f64>,
}

/// Parameter `k` held at `zk`, the others free.
struct Fixed<'a, R: ?Sized> {
    obj: &'a R,
    k: usize,
    zk: f64,
}

impl<R: ?Sized> Fixed<'_, R> {
    fn full(&self, x: &[f64]) -> Vec<f64> {
        let mut z = x.to_vec();
        z.insert(self.k, self.zk);
        z
    }
}

impl<R: Residuals + ?Sized> Problem for Fixed<'_, R> {
    type Error = R::Error;
    fn residual_count(&self) -> usize {
        self.obj.residual_count()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), R::Error> {
        self.obj.residuals(&self.full(x), r)
    }
    fn jacobian(&self, x: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), R::Error> {
        let z = self.full(x);
        let n = r.len();
        let free: Vec<usize> = (0..z.len()).filter(|&j| j != self.k).collect();
        let cols: Vec<Result<Vec<f64>, R::Error>> = free
            .par_iter()
            .map(|&j| self.obj.column(&z, r, j))
            .collect();
        for (i, c) in cols.into_iter().enumerate() {
            jac[i * n..(i + 1) * n].copy_from_slice(&c?);
        }
        Ok(())
    }
}

/// The profile's sum of squares at `zk`, warm-started from `others`;
/// returns the cost and the full unit-box point. With one parameter the
/// profile is the objective at `zk` itself, whose failure is the error of
/// a start point.
fn profile_point<R: Residuals + ?Sized>(
    obj: &R,
    k: usize,
    zk: f64,
    others: &[f64],
    o: &CalibrationOptions,
) -> Result<(f64, Vec<f64>), LmError<R::Error>> {
    let fixed = Fixed { obj, k, zk };
    if others.is_empty() {
        let mut r = vec![0.0; obj.residual_count()];
        fixed.residuals(&[], &mut r).map_err(LmError::Start)?;
        return Ok((r.iter().map(|v| v * v).sum(), vec![zk]));
    }
    let lo = lsq::Options {
        max_iterations: o.max_iterations,
        ftol: 1e-8,
        xtol: 1e-6,
        lower: vec![0.0; others.len()],
        upper: vec![1.0; others.len()],
        ..lsq::Options::default()
    };
    let m = lsq::minimize(&fixed, others, &lo)?;
    Ok((m.cost, fixed.full(&m.x)))
}

/// One side of one parameter's profile.
struct Side {
    bound_z: f64,
    open: bool,
    points: Vec<[f64; 2]>,
    lowest: (f64, Vec<f64>),
}

/// The profile's sum of squares at `z_k` from the other coordinates'
/// warm start (cost, full unit-box point; `Err`: the model cannot run).
type ProfilePoint<'a, E> = dyn Fn(f64, &[f64]) -> Result<(f64, Vec<f64>), E> + 'a;

/// One side (`dir` = ±1) of parameter `k`'s profile: `point` evaluates the
/// profile ([`profile_point`] in a calibration, an analytic profile in the
/// tests), `value` maps a unit-box coordinate to the parameter's value.
fn walk<E>(
    point: &ProfilePoint<E>,
    value: &dyn Fn(f64) -> f64,
    best: &Minimum,
    s2: f64,
    se_z: f64,
    k: usize,
    dir: f64,
) -> Side {
    let zh = best.x[k];
    let mut others: Vec<f64> = best.x.clone();
    others.remove(k);
    let mut side = Side {
        bound_z: zh,
        open: false,
        points: Vec::new(),
        lowest: (best.cost, best.x.clone()),
    };
    let eval = |dist: f64, others: &[f64], side: &mut Side| -> (f64, Vec<f64>) {
        let zk = (zh + dir * dist).clamp(0.0, 1.0);
        match point(zk, others) {
            Ok((cost, z)) => {
                if cost < side.lowest.0 {
                    side.lowest = (cost, z.clone());
                }
                let d = (cost - best.cost) / s2;
                side.points.push([value(zk), d]);
                (d, z)
            }
            // a model that cannot run there bounds the interval
            Err(_) => (f64::INFINITY, Vec::new()),
        }
    };
    let (mut prev_dist, mut prev_d) = (0.0, 0.0f64);
    let mut dist = (1.5 * se_z).clamp(1e-4, 0.3);
    for _ in 0..14 {
        let edge = if dir > 0.0 { 1.0 - zh } else { zh };
        let at_edge = dist >= edge;
        let dist_here = dist.min(edge);
        let (d, z) = eval(dist_here, &others, &mut side);
        if d >= CHI2_1_95 {
            let (mut a, mut da, mut b, mut db) = (prev_dist, prev_d.max(0.0), dist_here, d);
            let cross = |a: f64, da: f64, b: f64, db: f64| {
                if !db.is_finite() {
                    return 0.5 * (a + b);
                }
                let f = (CHI2_1_95.sqrt() - da.sqrt()) / (db.sqrt() - da.sqrt());
                a + f.clamp(0.0, 1.0) * (b - a)
            };
            for _ in 0..2 {
                let m = cross(a, da, b, db);
                let (dm, _) = eval(m, &others, &mut side);
                if dm >= CHI2_1_95 {
                    (b, db) = (m, dm);
                } else {
                    (a, da) = (m, dm.max(0.0));
                }
            }
            side.bound_z = (zh + dir * cross(a, da, b, db)).clamp(0.0, 1.0);
            return side;
        }
        if at_edge {
            side.bound_z = (zh + dir * dist_here).clamp(0.0, 1.0);
            side.open = true;
            return side;
        }
        (prev_dist, prev_d) = (dist_here, d);
        if !z.is_empty() {
            others = z;
            others.remove(k);
        }
        dist *= 1.6;
    }
    side.bound_z = (zh + dir * prev_dist).clamp(0.0, 1.0);
    side.open = true;
    side
}

/// Profile-likelihood intervals of every parameter at the optimum `best`
/// of the residual function `obj` (the calibration's objective; any
/// [`Residuals`] in the tests).
///
/// `naive_se_u`: the standard errors of the search coordinates as
/// `s²(JᵀJ)⁻¹` gives them, for independent residuals. Where the residuals
/// are correlated (the compared bandwidth's filter) or the drive adds its
/// uncertainty, `unc.se_u` is larger; the threshold on `ΔS/s²` is then
/// scaled by `(se_u/naive_se_u)²` for that parameter, so that where the
/// objective is quadratic the profile interval is the default one, and
/// where it is not it keeps the objective's shape.
pub(crate) fn profile_all<R: Residuals + ?Sized>(
    obj: &R,
    best: &Minimum,
    unc: &Uncertainty,
    naive_se_u: &[f64],
    o: &CalibrationOptions,
) -> Vec<ProfileInterval> {
    let p = best.x.len();
    let s2 = unc.s * unc.s;
    let inflation: Vec<f64> = (0..p)
        .map(|k| {
            let r = (unc.se_u[k] / naive_se_u[k]).powi(2);
            if r.is_finite() && r > 0.0 { r } else { 1.0 }
        })
        .collect();
    let se_z: Vec<f64> = (0..p)
        .map(|k| {
            let (a, b) = obj.params()[k].u_bounds();
            unc.covariance_u
                .as_ref()
                .map(|c| c[k * p + k].sqrt() / (b - a))
                .filter(|v| v.is_finite())
                .unwrap_or(0.05)
        })
        .collect();
    let tasks: Vec<(usize, f64)> = (0..p).flat_map(|k| [(k, -1.0), (k, 1.0)]).collect();
    let sides: Vec<Side> = tasks
        .par_iter()
        .map(|&(k, dir)| {
            walk(
                &|zk, others| profile_point(obj, k, zk, others, o),
                &|z| obj.params()[k].from_unit(z),
                best,
                s2 * inflation[k],
                se_z[k],
                k,
                dir,
            )
        })
        .collect();
    (0..p)
        .map(|k| {
            let (lo, hi) = (&sides[2 * k], &sides[2 * k + 1]);
            let lowest = if lo.lowest.0 <= hi.lowest.0 {
                &lo.lowest
            } else {
                &hi.lowest
            };
            let mut points = lo.points.clone();
            points.extend_from_slice(&hi.points);
            let v = |z: f64| obj.params()[k].from_unit(z);
            ProfileInterval {
                lower: v(lo.bound_z),
                upper: v(hi.bound_z),
                lower_open: lo.open,
                upper_open: hi.open,
                points,
                lowest_cost: lowest.0,
                lowest_values: obj.values(&lowest.1),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lsq::Stop;

    fn optimum(x: Vec<f64>, cost: f64) -> Minimum {
        Minimum {
            x,
            cost,
            residuals: Vec::new(),
            jacobian: Vec::new(),
            iterations: 0,
            rejected_trials: 0,
            failed_trials: 0,
            stop: Stop::SmallStep,
        }
    }

    /// χ²₁(0.95) against the tables (3.841, e.g. Abramowitz & Stegun
    /// Table 26.8) and exactly: χ²₁ is the square of a standard normal, so
    /// its 0.95 quantile is z²(0.975) and P(χ²₁ ≤ x) = erf(√(x/2)).
    #[test]
    fn the_threshold_is_the_chi_squared_quantile_of_one_degree_of_freedom() {
        assert!(
            (CHI2_1_95 - 3.8415).abs() < 5e-5,
            "χ²₁(0.95) = {CHI2_1_95}, tables 3.8415"
        );
        let z = crate::study::params::normal_quantile(0.975);
        assert!(
            (CHI2_1_95 - z * z).abs() < 1e-14,
            "{CHI2_1_95} vs {}",
            z * z
        );
        assert!((libm::erf((CHI2_1_95 / 2.0).sqrt()) - 0.95).abs() < 1e-15);
    }

    /// The profile of an exactly quadratic objective,
    /// S(z) = S_min + s²·((z − ẑ)/σ)², has D = ((z − ẑ)/σ)², and its 95 %
    /// interval is ẑ ± √χ²₁(0.95)·σ = ẑ ± 1.95996·σ, the linearised one
    /// with the normal quantile: √D is linear in the distance, so the
    /// regula falsi lands on the crossing. Each side may have its own σ
    /// (an asymmetric profile), and the D of every point is recorded.
    #[test]
    fn a_quadratic_profile_crosses_the_threshold_at_its_quantile() {
        let (zh, s2, smin) = (0.4, 0.5, 3.0);
        let sigma = |z: f64| if z < zh { 0.01 } else { 0.03 };
        let profile = |zk: f64, others: &[f64]| -> Result<(f64, Vec<f64>), &'static str> {
            let mut z = others.to_vec();
            z.insert(0, zk);
            Ok((smin + s2 * ((zk - zh) / sigma(zk)).powi(2), z))
        };
        let best = optimum(vec![zh, 0.7], smin);
        for (dir, sd) in [(-1.0, 0.01), (1.0, 0.03)] {
            let side = walk(&profile, &|z| 10.0 * z, &best, s2, sd, 0, dir);
            let want = zh + dir * CHI2_1_95.sqrt() * sd;
            assert!(
                (side.bound_z - want).abs() < 1e-12,
                "side {dir}: bound {} vs {want}",
                side.bound_z
            );
            assert!(!side.open);
            assert!(side.points.len() >= 3, "{:?}", side.points);
            for [v, d] in &side.points {
                let z = v / 10.0;
                let exact = ((z - zh) / sigma(z)).powi(2);
                assert!(
                    (d - exact).abs() < 1e-9 * (1.0 + exact),
                    "D({z}) = {d}, exact {exact}"
                );
            }
            // no point of the profile is below the optimum
            assert_eq!(side.lowest.0, smin);
            assert_eq!(side.lowest.1, best.x);
        }
    }

    /// A side that reaches its bound before D reaches the threshold is
    /// open there; a profile point below the optimum's cost is kept as the
    /// lowest met (a better minimum exists); a point where the model cannot
    /// run bounds the interval (D = ∞).
    #[test]
    fn open_sides_lower_minima_and_failed_points() {
        let (zh, sd, s2) = (0.97, 0.05, 1.0);
        let quadratic = |zk: f64, others: &[f64]| -> Result<(f64, Vec<f64>), &'static str> {
            let mut z = others.to_vec();
            z.insert(0, zk);
            Ok((2.0 + s2 * ((zk - zh) / sd).powi(2), z))
        };
        let best = optimum(vec![zh], 2.0);
        let up = walk(&quadratic, &|z| z, &best, s2, sd, 0, 1.0);
        assert!(up.open);
        assert_eq!(up.bound_z, 1.0);
        let down = walk(&quadratic, &|z| z, &best, s2, sd, 0, -1.0);
        assert!(!down.open);
        assert!((down.bound_z - (zh - CHI2_1_95.sqrt() * sd)).abs() < 1e-12);
        // a lower minimum at z < 0.9: the profile dips below the optimum there
        let dip = |zk: f64, others: &[f64]| -> Result<(f64, Vec<f64>), &'static str> {
            let (c, z) = quadratic(zk, others)?;
            Ok((if zk < 0.9 { 1.0 } else { c }, z))
        };
        let side = walk(&dip, &|z| z, &best, s2, sd, 0, -1.0);
        assert_eq!(side.lowest.0, 1.0);
        assert!(side.lowest.1[0] < 0.9);
        // D never reaches the threshold below: open at the lower bound
        assert!(side.open);
        assert_eq!(side.bound_z, 0.0);
        // the model fails beyond z = 0.9: the interval ends between
        let fails = |zk: f64, others: &[f64]| -> Result<(f64, Vec<f64>), &'static str> {
            if zk < 0.9 {
                Err("no run")
            } else {
                quadratic(zk, others)
            }
        };
        let wide = optimum(vec![zh], 2.0);
        let side = walk(&fails, &|z| z, &wide, s2, 1.0, 0, -1.0);
        assert!(!side.open);
        assert!(side.bound_z < zh && side.bound_z >= 0.0, "{}", side.bound_z);
        assert!(
            side.points.iter().all(|[v, _]| *v >= 0.9),
            "{:?}",
            side.points
        );
    }
}
