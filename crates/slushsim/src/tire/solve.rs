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
//! The equations are evaluated by stages ([`super::formula`]: pure
//! longitudinal, pure lateral, the combined-slip weights, the factors of
//! S_Vyκ, the aligning moment): each member point keeps the stages that
//! the group's coefficients do not enter, computed once, and a residual
//! refreshes only the group's stages (a Jacobian column only its
//! coefficient's), with the same numbers to the bit as the whole formula
//! (docs/decisions.md "The MF 6.1 fit in stages").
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

use rayon::prelude::*;

use crate::lsq::{Minimum, Options, Problem, covariance, minimize, svd};

use super::coefficients::{Coefficients, Mf61};
use super::error::GroupEvalError;
use super::file::Channel;
use super::formula::{Parts, Stages};
use super::point::TirePoint;

/// Relative singular value below which a direction is singular [-].
pub const SINGULAR: f64 = 1e-7;

/// Levenberg–Marquardt iterations a group's minimisation may take.
pub(crate) const MAX_ITERATIONS: usize = 1000;

/// A group to fit.
pub(crate) struct GroupSpec<'a> {
    /// The group's name in messages, e.g. `pure longitudinal`.
    pub name: &'static str,
    /// The channel whose residuals it minimises.
    pub channel: Channel,
    /// The coefficients to fit, with their bounds.
    pub params: Vec<(&'static str, f64, f64)>,
    /// Those among them that the group cannot do without.
    pub core: &'static [&'static str],
    /// Starts: values of the params (same order).
    pub starts: Vec<Vec<f64>>,
    /// The points (indices into `points`).
    pub members: Vec<usize>,
    /// Every point of the fit.
    pub points: &'a [TirePoint],
}

/// What a group's fit gives.
#[derive(Debug, Clone)]
pub(crate) struct GroupFit {
    /// The fitted coefficients with their standard errors.
    pub fitted: BTreeMap<String, f64>,
    /// Coefficients set neutral, with why.
    pub not_determined: BTreeMap<String, String>,
    /// Warnings (core coefficients not determined, no convergence).
    pub warnings: Vec<String>,
    /// LM iterations over all runs [-].
    pub iterations: usize,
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
    /// The group's name (messages).
    group: &'static str,
    base: &'a Mf61,
    /// Every stage of each member's equations at `base`: the stages the
    /// group's coefficients do not enter are kept, the others refreshed
    /// ([`Mf61::refresh`]).
    parts: Vec<Parts>,
    /// The stages to refresh.
    stages: Stages,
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
    /// The residuals of `t` into `r`.
    fn fill(&self, t: &Mf61, r: &mut [f64]) {
        self.fill_from(t, &self.parts, self.stages, r);
    }

    /// The residuals of `t` into `r`, from `parts` with `stages` refreshed.
    fn fill_from(&self, t: &Mf61, parts: &[Parts], stages: Stages, r: &mut [f64]) {
        let r0 = t.unloaded_radius;
        for (k, (&i, base)) in self.members.iter().zip(parts).enumerate() {
            let p = &self.points[i];
            let mut f = *base;
            t.refresh(&mut f, stages);
            let (value, scale) = match self.channel {
                Channel::Fx => (f.fx(), p.fz),
                Channel::Fy => (f.fy(), p.fz),
                Channel::Mz => (f.mz(), p.fz * r0),
            };
            r[k] = (value - data_value(p, self.channel)) / scale;
        }
    }
}

impl Problem for GroupProblem<'_> {
    type Error = GroupEvalError;
    fn residual_count(&self) -> usize {
        self.members.len()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), GroupEvalError> {
        self.fill(&self.tire(x), r);
        match r.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => {
                let point = self.members[k];
                let p = &self.points[point];
                Err(GroupEvalError::Residual {
                    group: self.group,
                    point,
                    fz: p.fz,
                    kappa: p.kappa,
                    alpha: p.alpha,
                })
            }
        }
    }
    fn jacobian(&self, x: &[f64], _r: &[f64], jac: &mut [f64]) -> Result<(), GroupEvalError> {
        let n = self.members.len();
        let t = self.tire(x);
        // the stages at x; a column refreshes only its coefficient's stage
        let centre: Vec<Parts> = self
            .parts
            .iter()
            .map(|b| {
                let mut f = *b;
                t.refresh(&mut f, self.stages);
                f
            })
            .collect();
        // the columns in parallel (each with its own copy of the tire; the
        // same operations per column, so the same bits on any thread count),
        // the first failing column in order reported
        let failed: Vec<Option<&'static str>> = jac
            .par_chunks_mut(n)
            .zip(self.names.par_iter())
            .enumerate()
            .map(|(a, (column, name))| {
                let mut t = t.clone();
                let (mut up, mut dn) = (vec![0.0; n], vec![0.0; n]);
                let stages = refreshed(&[name], self.channel);
                let h = 1e-6 * x[a].abs().max(0.1);
                let hi = (x[a] + h).min(self.upper[a]);
                let lo = (x[a] - h).max(self.lower[a]);
                *t.coefficients.get_mut(name).expect("known") = hi;
                self.fill_from(&t, &centre, stages, &mut up);
                *t.coefficients.get_mut(name).expect("known") = lo;
                self.fill_from(&t, &centre, stages, &mut dn);
                let d = hi - lo;
                for (c, (u, l)) in column.iter_mut().zip(up.iter().zip(&dn)) {
                    *c = (u - l) / d;
                }
                (!column.iter().all(|v| v.is_finite())).then_some(*name)
            })
            .collect();
        if let Some((a, name)) = failed
            .iter()
            .enumerate()
            .find_map(|(a, f)| f.map(|name| (a, name)))
        {
            return Err(GroupEvalError::Jacobian {
                group: self.group,
                coefficient: name,
                value: x[a],
            });
        }
        Ok(())
    }
}

/// The stages the coefficients `names` enter, and the aligning stage for
/// M_z (which reads every other stage).
fn refreshed(names: &[&str], channel: Channel) -> Stages {
    let mut s = names
        .iter()
        .fold(Stages::default(), |s, n| s.or(Stages::of(n)));
    s.aligning |= channel == Channel::Mz;
    s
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
pub(crate) const RACE_ITERATIONS: usize = 40;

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
) -> Option<(Minimum, bool)> {
    let mut opts = lm_options(problem.lower.clone(), problem.upper.clone());
    opts.max_iterations = if starts.len() > 1 {
        RACE_ITERATIONS
    } else {
        MAX_ITERATIONS
    };
    let mut best: Option<Minimum> = None;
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

/// What the optimum of one round says about the group's coefficients.
enum Verdict {
    /// Set the coefficient at this index neutral, for this reason, and fit
    /// again without it.
    Drop(usize, String),
    /// Every coefficient left is determined (or core); the warning, if
    /// any, that a singular direction lies among the core coefficients.
    Keep { core_singular: Option<String> },
}

/// Fits `spec` on top of `base` (whose other coefficients stay) and writes
/// the result into `base`.
pub(crate) fn fit_group(base: &mut Mf61, spec: GroupSpec<'_>) -> GroupFit {
    let mut out = GroupFit {
        fitted: BTreeMap::new(),
        not_determined: BTreeMap::new(),
        warnings: Vec::new(),
        iterations: 0,
    };
    let mut params = spec.params.clone();
    let mut starts = spec.starts.clone();
    loop {
        let problem = group_problem(base, &spec, &params);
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
        let cov = covariance(&m.jacobian, &m.residuals, params.len());
        match verdict(&spec, &params, &m, cov.as_deref()) {
            Verdict::Drop(a, why) => {
                let (name, _, _) = params.remove(a);
                let neutral = Coefficients::info(name).expect("known").neutral;
                *base.coefficients.get_mut(name).expect("known") = neutral;
                out.not_determined.insert(name.into(), why);
                // go on from this optimum, without the coefficient
                let mut x = m.x.clone();
                x.remove(a);
                starts = vec![x];
            }
            Verdict::Keep { core_singular } => {
                out.warnings.extend(core_singular);
                accept(base, &spec, &params, &m, cov.as_deref(), &mut out);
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

/// The least-squares problem of `spec` in the coefficients `params`, the
/// other coefficients those of `base`.
fn group_problem<'a>(
    base: &'a Mf61,
    spec: &'a GroupSpec<'_>,
    params: &[(&'static str, f64, f64)],
) -> GroupProblem<'a> {
    let names: Vec<&'static str> = params.iter().map(|p| p.0).collect();
    GroupProblem {
        parts: spec
            .members
            .iter()
            .map(|&i| {
                let p = &spec.points[i];
                base.parts(p.kappa, p.alpha, p.fz)
            })
            .collect(),
        stages: refreshed(&names, spec.channel),
        group: spec.name,
        base,
        names,
        lower: params.iter().map(|p| p.1).collect(),
        upper: params.iter().map(|p| p.2).collect(),
        channel: spec.channel,
        members: &spec.members,
        points: spec.points,
    }
}

/// Which coefficient of the optimum `m` is not determined, by the rules
/// of the module doc in their order: no effect, a singular direction, a
/// standard error beyond the distance from neutral.
fn verdict(
    spec: &GroupSpec<'_>,
    params: &[(&'static str, f64, f64)],
    m: &Minimum,
    cov: Option<&[f64]>,
) -> Verdict {
    let n = spec.members.len();
    let p = params.len();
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
        return Verdict::Drop(a, "no effect on the points".into());
    }
    let mut core_singular = None;
    if p > 1 {
        match singular_direction(&m.jacobian, &norms, n, &core) {
            Some(Ok(drop)) => return Verdict::Drop(drop.0, drop.1),
            Some(Err(())) => {
                core_singular = Some(format!(
                    "{}: the points do not determine the shape of the curve (a singular direction among {})",
                    spec.name,
                    spec.core.join(", ")
                ));
            }
            None => {}
        }
    }
    if let Some(cov) = cov
        && let Some(drop) = indistinct(params, m, cov, &core)
    {
        return Verdict::Drop(drop.0, drop.1);
    }
    Verdict::Keep { core_singular }
}

/// The coefficient that carries the smallest singular value of the
/// column-normalised Jacobian when that is below [`SINGULAR`] × the
/// largest (`Ok`), or `Err` when only core coefficients carry it, or `None`
/// when no direction is singular.
fn singular_direction(
    jacobian: &[f64],
    norms: &[f64],
    n: usize,
    core: &dyn Fn(usize) -> bool,
) -> Option<Result<(usize, String), ()>> {
    let p = norms.len();
    let mut scaled = jacobian.to_vec();
    for a in 0..p {
        let s = if norms[a] > 0.0 { norms[a] } else { 1.0 };
        for v in &mut scaled[a * n..(a + 1) * n] {
            *v /= s;
        }
    }
    let (sigma, v) = svd(&scaled, n, p);
    let rel = sigma[p - 1] / sigma[0].max(f64::MIN_POSITIVE);
    if rel >= SINGULAR {
        return None;
    }
    let dir = &v[p - 1];
    Some(
        (0..p)
            .filter(|&a| !core(a))
            .max_by(|&a, &b| dir[a].abs().total_cmp(&dir[b].abs()))
            .filter(|&a| dir[a].abs() > 0.1)
            .map(|a| {
                (
                    a,
                    format!(
                        "a singular direction of the Jacobian (relative singular value {rel:.1e})"
                    ),
                )
            })
            .ok_or(()),
    )
}

/// The non-core coefficient whose standard error most exceeds its
/// distance from neutral, if any does.
fn indistinct(
    params: &[(&'static str, f64, f64)],
    m: &Minimum,
    cov: &[f64],
    core: &dyn Fn(usize) -> bool,
) -> Option<(usize, String)> {
    let p = params.len();
    (0..p)
        .filter(|&a| !core(a))
        .map(|a| {
            let se = cov[a * p + a].max(0.0).sqrt();
            let neutral = Coefficients::info(params[a].0).expect("known").neutral;
            (a, se / (m.x[a] - neutral).abs().max(f64::MIN_POSITIVE), se)
        })
        .filter(|c| c.1 > 1.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(a, _, se)| {
            (
                a,
                format!(
                    "{:.3e} ± {se:.2e}: not distinguishable from neutral",
                    m.x[a]
                ),
            )
        })
}

/// Writes the optimum into `base` and the coefficients with their standard
/// errors into `out`, warning of a core coefficient the points do not
/// determine.
fn accept(
    base: &mut Mf61,
    spec: &GroupSpec<'_>,
    params: &[(&'static str, f64, f64)],
    m: &Minimum,
    cov: Option<&[f64]>,
    out: &mut GroupFit,
) {
    let p = params.len();
    for (a, (name, _, _)) in params.iter().enumerate() {
        *base.coefficients.get_mut(name).expect("known") = m.x[a];
        let se = cov
            .map(|c| c[a * p + a].max(0.0).sqrt())
            .unwrap_or(f64::NAN);
        if spec.core.contains(name) && (se.is_nan() || se > m.x[a].abs()) {
            out.warnings.push(format!(
                "{}: {name} = {:.4e} ± {se:.2e} is not determined by the points",
                spec.name, m.x[a]
            ));
        }
        out.fitted.insert((*name).into(), se);
    }
}
