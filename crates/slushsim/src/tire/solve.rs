//! One group of MF 6.1 coefficients fitted to its points by the bounded
//! Levenberg–Marquardt method of [`crate::lsq`], and the coefficients the
//! points do not determine set back to neutral (docs/model.md §19,
//! docs/decisions.md "The MF 6.1 fit").
//!
//! Residual of point k: `(X_file(κ_k, α_k, F_z,k) − X_k) / scale_k` with
//! `scale = F_z` for the forces and `F_z R_0` for M_z, so that every load
//! weighs alike (the residuals are force coefficients). The Jacobian is by
//! central differences (one-sided at a bound), step `1e-6·max(|x|, 0.1)`:
//! the equations are cheap and the fit needs no more than ~1e-8 relative.
//!
//! After each minimisation:
//! 1. a coefficient whose column of the Jacobian is zero, or that carries
//!    the smallest singular value of the column-normalised Jacobian when
//!    that is below [`SINGULAR`] × the largest, is not determined (a
//!    singular direction: the points cannot tell it from the others);
//! 2. a coefficient whose standard error exceeds its distance from its
//!    neutral value is not determined (the points cannot tell it from
//!    neutral);
//!
//! and the worst of them (never a *core* coefficient, without which the
//! group has no curve: those are reported instead) is set neutral and the
//! group fitted again from there, until every coefficient left is
//! determined.

use std::collections::BTreeMap;

use crate::lsq::{Options, Problem, covariance, minimize, svd};

use super::coefficients::{Coefficients, Mf61};
use super::file::Channel;
use super::fit::TirePoint;

/// Relative singular value below which a direction is singular [-].
pub const SINGULAR: f64 = 1e-7;

/// Levenberg–Marquardt iterations a group's minimisation may take.
pub const MAX_ITERATIONS: usize = 1000;

/// A group to fit.
pub struct GroupSpec<'a> {
    pub name: &'static str,
    pub channel: Channel,
    /// The coefficients to fit, with their bounds.
    pub params: Vec<(&'static str, f64, f64)>,
    /// Those among them that the group cannot do without.
    pub core: &'static [&'static str],
    /// Starts: values of the params (same order).
    pub starts: Vec<Vec<f64>>,
    /// The points (indices into `points`).
    pub members: Vec<usize>,
    pub points: &'a [TirePoint],
}

/// What a group's fit gives.
#[derive(Debug, Clone)]
pub struct GroupFit {
    /// The fitted coefficients with their standard errors.
    pub fitted: BTreeMap<String, f64>,
    /// Coefficients set neutral, with why.
    pub not_determined: BTreeMap<String, String>,
    /// Warnings (core coefficients not determined, no convergence).
    pub warnings: Vec<String>,
    /// LM iterations over all runs [-].
    pub iterations: usize,
}

fn channel_value(f: &super::Forces, ch: Channel) -> f64 {
    match ch {
        Channel::Fx => f.fx,
        Channel::Fy => f.fy,
        Channel::Mz => f.mz,
    }
}

fn data_value(p: &TirePoint, ch: Channel) -> f64 {
    match ch {
        Channel::Fx => p.fx,
        Channel::Fy => p.fy,
        Channel::Mz => p.mz,
    }
    .expect("members have the channel")
}

struct GroupProblem<'a> {
    base: &'a Mf61,
    names: Vec<&'static str>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    channel: Channel,
    members: &'a [usize],
    points: &'a [TirePoint],
}

impl GroupProblem<'_> {
    fn tire(&self, x: &[f64]) -> Mf61 {
        let mut t = self.base.clone();
        for (n, v) in self.names.iter().zip(x) {
            *t.coefficients.get_mut(n).expect("known name") = *v;
        }
        t
    }
    fn fill(&self, t: &Mf61, r: &mut [f64]) {
        let r0 = t.unloaded_radius;
        for (k, &i) in self.members.iter().enumerate() {
            let p = &self.points[i];
            let f = t.forces_unchecked(p.kappa, p.alpha, p.fz);
            let scale = if self.channel == Channel::Mz {
                p.fz * r0
            } else {
                p.fz
            };
            r[k] = (channel_value(&f, self.channel) - data_value(p, self.channel)) / scale;
        }
    }
}

impl Problem for GroupProblem<'_> {
    fn residual_count(&self) -> usize {
        self.members.len()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), String> {
        self.fill(&self.tire(x), r);
        if r.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err("the formula is not finite there".into())
        }
    }
    fn jacobian(&self, x: &[f64], _r: &[f64], jac: &mut [f64]) -> Result<(), String> {
        let n = self.members.len();
        let mut t = self.tire(x);
        let (mut up, mut dn) = (vec![0.0; n], vec![0.0; n]);
        for (a, name) in self.names.iter().enumerate() {
            let h = 1e-6 * x[a].abs().max(0.1);
            let hi = (x[a] + h).min(self.upper[a]);
            let lo = (x[a] - h).max(self.lower[a]);
            *t.coefficients.get_mut(name).expect("known") = hi;
            self.fill(&t, &mut up);
            *t.coefficients.get_mut(name).expect("known") = lo;
            self.fill(&t, &mut dn);
            *t.coefficients.get_mut(name).expect("known") = x[a];
            let d = hi - lo;
            for k in 0..n {
                jac[a * n + k] = (up[k] - dn[k]) / d;
            }
        }
        if jac.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err("the Jacobian is not finite there".into())
        }
    }
}

fn lm_options(lower: Vec<f64>, upper: Vec<f64>) -> Options {
    Options {
        max_iterations: MAX_ITERATIONS,
        ftol: 1e-15,
        xtol: 1e-14,
        lower,
        upper,
        ..Options::default()
    }
}

/// Iterations each start runs before the best of them is carried on [-].
pub const RACE_ITERATIONS: usize = 40;

/// The minimum of `problem` from the best of `starts`: each start runs
/// [`RACE_ITERATIONS`] iterations, the lowest is carried on to
/// convergence (a start far from the optimum otherwise spends up to
/// [`MAX_ITERATIONS`] in a valley: the aligning group of the round-trip
/// test took 2008 iterations from three starts, 4–5 s). Returns the
/// minimum and whether it converged.
fn best_of(
    problem: &GroupProblem<'_>,
    starts: &[Vec<f64>],
    iterations: &mut usize,
) -> Option<(crate::lsq::Minimum, bool)> {
    let mut opts = lm_options(problem.lower.clone(), problem.upper.clone());
    opts.max_iterations = if starts.len() > 1 {
        RACE_ITERATIONS
    } else {
        MAX_ITERATIONS
    };
    let mut best: Option<crate::lsq::Minimum> = None;
    for s in starts {
        let Ok(m) = minimize(problem, s, &opts) else {
            continue;
        };
        *iterations += m.iterations;
        if best.as_ref().is_none_or(|b| m.cost < b.cost) {
            best = Some(m);
        }
    }
    let mut m = best?;
    if starts.len() > 1 && !m.stop.converged() {
        opts.max_iterations = MAX_ITERATIONS;
        if let Ok(c) = minimize(problem, &m.x, &opts) {
            *iterations += c.iterations;
            m = c;
        }
    }
    let converged = m.stop.converged();
    Some((m, converged))
}

/// Fits `spec` on top of `base` (whose other coefficients stay) and writes
/// the result into `base`.
pub fn fit_group(base: &mut Mf61, spec: GroupSpec<'_>) -> GroupFit {
    let mut out = GroupFit {
        fitted: BTreeMap::new(),
        not_determined: BTreeMap::new(),
        warnings: Vec::new(),
        iterations: 0,
    };
    let mut params = spec.params.clone();
    let mut starts = spec.starts.clone();
    loop {
        let problem = GroupProblem {
            base,
            names: params.iter().map(|p| p.0).collect(),
            lower: params.iter().map(|p| p.1).collect(),
            upper: params.iter().map(|p| p.2).collect(),
            channel: spec.channel,
            members: &spec.members,
            points: spec.points,
        };
        let Some((m, converged)) = best_of(&problem, &starts, &mut out.iterations) else {
            out.warnings.push(format!(
                "{}: no start could be evaluated; its coefficients are left neutral",
                spec.name
            ));
            for p in &params {
                out.not_determined
                    .insert(p.0.into(), "the fit could not be started".into());
            }
            return out;
        };
        let n = spec.members.len();
        let p = params.len();
        // which coefficient to set neutral, if any, and why
        let mut drop: Option<(usize, String)> = None;
        let core = |a: usize| spec.core.contains(&params[a].0);
        let norms: Vec<f64> = (0..p)
            .map(|a| {
                m.jacobian[a * n..(a + 1) * n]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        if let Some(a) = (0..p).find(|&a| norms[a] == 0.0 && !core(a)) {
            drop = Some((a, "no effect on the points".into()));
        }
        if drop.is_none() && p > 1 {
            let mut scaled = m.jacobian.clone();
            for a in 0..p {
                let s = if norms[a] > 0.0 { norms[a] } else { 1.0 };
                for v in &mut scaled[a * n..(a + 1) * n] {
                    *v /= s;
                }
            }
            let (sigma, v) = svd(&scaled, n, p);
            let rel = sigma[p - 1] / sigma[0].max(f64::MIN_POSITIVE);
            if rel < SINGULAR {
                let dir = &v[p - 1];
                if let Some(a) = (0..p)
                    .filter(|&a| !core(a))
                    .max_by(|&a, &b| dir[a].abs().total_cmp(&dir[b].abs()))
                    .filter(|&a| dir[a].abs() > 0.1)
                {
                    drop = Some((
                        a,
                        format!(
                            "a singular direction of the Jacobian (relative singular value {rel:.1e})"
                        ),
                    ));
                } else {
                    out.warnings.push(format!(
                        "{}: the points do not determine the shape of the curve (a singular direction among {})",
                        spec.name,
                        spec.core.join(", ")
                    ));
                }
            }
        }
        let cov = covariance(&m.jacobian, &m.residuals, p);
        if drop.is_none()
            && let Some(cov) = &cov
        {
            let worst = (0..p)
                .filter(|&a| !core(a))
                .map(|a| {
                    let se = cov[a * p + a].max(0.0).sqrt();
                    let neutral = Coefficients::info(params[a].0).expect("known").neutral;
                    (a, se / (m.x[a] - neutral).abs().max(f64::MIN_POSITIVE), se)
                })
                .filter(|c| c.1 > 1.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((a, _, se)) = worst {
                drop = Some((
                    a,
                    format!(
                        "{:.3e} ± {se:.2e}: not distinguishable from neutral",
                        m.x[a]
                    ),
                ));
            }
        }
        match drop {
            Some((a, why)) => {
                let (name, _, _) = params.remove(a);
                let neutral = Coefficients::info(name).expect("known").neutral;
                *base.coefficients.get_mut(name).expect("known") = neutral;
                out.not_determined.insert(name.into(), why);
                // go on from this optimum, without the coefficient
                let mut x = m.x.clone();
                x.remove(a);
                starts = vec![x];
            }
            None => {
                for (a, (name, _, _)) in params.iter().enumerate() {
                    *base.coefficients.get_mut(name).expect("known") = m.x[a];
                    let se = cov
                        .as_ref()
                        .map(|c| c[a * p + a].max(0.0).sqrt())
                        .unwrap_or(f64::NAN);
                    if core(a) && (se.is_nan() || se > m.x[a].abs()) {
                        out.warnings.push(format!(
                            "{}: {name} = {:.4e} ± {se:.2e} is not determined by the points",
                            spec.name, m.x[a]
                        ));
                    }
                    out.fitted.insert((*name).into(), se);
                }
                if !converged {
                    out.warnings.push(format!(
                        "{}: the fit did not converge in {MAX_ITERATIONS} iterations",
                        spec.name
                    ));
                }
                return out;
            }
        }
    }
}
