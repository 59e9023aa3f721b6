//! The calibration's objective: weighted residuals of the model's force
//! coefficient against the measured one at the measurement's sample times,
//! and their finite-difference Jacobian, one model run per column, computed
//! in parallel (rayon).
//!
//! ```text
//! r_k(θ) = w_k · (μ_model(t_k; θ) − μ_x,k),   S(θ) = Σ_k r_k²
//! ```
//!
//! over the samples `t_k` inside the window; `μ_model` is the model's
//! `F_T/F_n` (transmitted contact force over sub-block load) with the drive
//! signals of the measurement ([`crate::scenario::Scenario::with_measured_drive`]).
//! The unknowns of the least-squares problem are the unit-box coordinates
//! `z ∈ [0, 1]^p` of [`super::spec::FitParameter::to_unit`].

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::Compared;
use super::spec::{FitParameter, with_params};
use crate::lsq::Problem;
use crate::model::Model;
use crate::rolling::{RollingResult, rolling};
use crate::run::{Observer, RunOptions, Sample, run};
use crate::scenario::Scenario;

/// Keeps only the force coefficient at the output times (no other
/// observable is stored: this is the fit's inner loop).
#[derive(Default)]
pub(crate) struct ForceCoefficientObserver {
    pub t: Vec<f64>,
    pub mu: Vec<f64>,
}

impl Observer for ForceCoefficientObserver {
    fn on_start(&mut self, _model: &Model, samples: usize) {
        self.t = Vec::with_capacity(samples);
        self.mu = Vec::with_capacity(samples);
    }
    fn on_sample(&mut self, _model: &Model, s: &Sample) -> Result<(), String> {
        let mu = s.obs.contact.force / s.obs.inputs.load;
        if !mu.is_finite() {
            return Err(format!("F_T/F_n is not finite at t = {}", s.t));
        }
        self.t.push(s.t);
        self.mu.push(mu);
        Ok(())
    }
}

/// μ̄ of the passages with revolution indices `indices` (an error if one
/// is missing: the fitted parameters changed the schedule).
pub(crate) fn mu_bar_of(r: &RollingResult, indices: &[usize]) -> Result<Vec<f64>, String> {
    indices
        .iter()
        .map(|&i| {
            let mu = r
                .position(i)
                .map(|k| r.passages[k].mu_bar)
                .ok_or_else(|| format!("passage {i} is not in the rolling run"))?;
            if mu.is_finite() {
                Ok(mu)
            } else {
                Err(format!("mu_bar of passage {i} is not finite"))
            }
        })
        .collect()
}

/// Linear interpolation of `(t, y)` (t increasing) at `at` (increasing).
pub(crate) fn interpolate(t: &[f64], y: &[f64], at: &[f64]) -> Vec<f64> {
    let mut j = 0;
    at.iter()
        .map(|&x| {
            while j + 2 < t.len() && t[j + 1] < x {
                j += 1;
            }
            let (a, b) = (t[j], t[(j + 1).min(t.len() - 1)]);
            if b <= a {
                return y[j];
            }
            let w = ((x - a) / (b - a)).clamp(0.0, 1.0);
            y[j] + w * (y[(j + 1).min(y.len() - 1)] - y[j])
        })
        .collect()
}

/// The residual function of a calibration.
pub(crate) struct Objective {
    /// Scenario driven by the measurement, solver tolerances of the fit.
    pub base: Scenario,
    pub params: Vec<FitParameter>,
    /// The compared model quantity.
    pub compared: Compared,
    /// Revolution indices of the compared passages (with [`Compared::MuBar`]).
    pub passages: Vec<usize>,
    /// Model times of the compared samples \[s\] (passage midpoints with [`Compared::MuBar`]).
    pub times: Vec<f64>,
    /// Measured force coefficient at them [-].
    pub target: Vec<f64>,
    /// Weights w_k.
    pub weights: Vec<f64>,
    /// Duration and output grid of each model run.
    pub run_opts: RunOptions,
    /// Finite-difference step in unit-box coordinates.
    pub fd_step: f64,
    /// Model runs made (all starts).
    pub evaluations: AtomicUsize,
    /// Model runs that failed.
    pub failures: AtomicUsize,
}

impl Objective {
    /// Parameter values of unit-box coordinates `z`.
    pub fn values(&self, z: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(z)
            .map(|(p, &z)| p.from_unit(z))
            .collect()
    }

    /// The model's force coefficient at the compared times, for values `theta`.
    pub fn model_mu(&self, theta: &[f64]) -> Result<Vec<f64>, String> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let r = self.run_at(theta);
        if r.is_err() {
            self.failures.fetch_add(1, Ordering::Relaxed);
        }
        r
    }

    fn run_at(&self, theta: &[f64]) -> Result<Vec<f64>, String> {
        let sc = with_params(&self.base, &self.params, theta).map_err(|e| e.to_string())?;
        let model = sc.build("calibration").map_err(|e| e.to_string())?;
        match self.compared {
            Compared::ForceCoefficient => {
                let mut obs = ForceCoefficientObserver::default();
                run(&model, &self.run_opts, &sc.solver, &mut obs).map_err(|e| e.to_string())?;
                Ok(interpolate(&obs.t, &obs.mu, &self.times))
            }
            Compared::MuBar => {
                let r = rolling(&model, &sc.contact, &sc.solver, self.run_opts.duration)
                    .map_err(|e| e.to_string())?;
                mu_bar_of(&r, &self.passages)
            }
        }
    }

    /// A copy with other solver tolerances (counters reset).
    pub(crate) fn with_tolerances(&self, rtol: f64, atol: f64) -> Objective {
        let mut base = self.base.clone();
        base.solver = base.solver.with_tolerances(rtol, atol);
        Objective {
            base,
            params: self.params.clone(),
            compared: self.compared,
            passages: self.passages.clone(),
            times: self.times.clone(),
            target: self.target.clone(),
            weights: self.weights.clone(),
            run_opts: self.run_opts.clone(),
            fd_step: self.fd_step,
            evaluations: AtomicUsize::new(0),
            failures: AtomicUsize::new(0),
        }
    }

    fn residuals_of(&self, mu: &[f64], r: &mut [f64]) {
        for k in 0..r.len() {
            r[k] = self.weights[k] * (mu[k] - self.target[k]);
        }
    }

    /// One Jacobian column by a forward difference (backward at the upper
    /// bound, or where the forward run fails).
    pub(crate) fn column(&self, z: &[f64], r: &[f64], k: usize) -> Result<Vec<f64>, String> {
        let h = self.fd_step;
        let first = if z[k] + h <= 1.0 { h } else { -h };
        let mut last_err = String::new();
        for step in [first, -first] {
            let mut zt = z.to_vec();
            zt[k] += step;
            if !(0.0..=1.0).contains(&zt[k]) {
                continue;
            }
            match self.model_mu(&self.values(&zt)) {
                Ok(mu) => {
                    let mut rt = vec![0.0; r.len()];
                    self.residuals_of(&mu, &mut rt);
                    return Ok(rt.iter().zip(r).map(|(a, b)| (a - b) / step).collect());
                }
                Err(e) => last_err = e,
            }
        }
        Err(format!(
            "the model fails on both sides of {} = {}: {last_err}",
            self.params[k].key,
            self.params[k].from_unit(z[k])
        ))
    }
}

impl Problem for Objective {
    fn residual_count(&self) -> usize {
        self.times.len()
    }
    fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), String> {
        let mu = self.model_mu(&self.values(z))?;
        self.residuals_of(&mu, r);
        Ok(())
    }
    fn jacobian(&self, z: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), String> {
        let n = r.len();
        let cols: Vec<Result<Vec<f64>, String>> = (0..z.len())
            .into_par_iter()
            .map(|k| self.column(z, r, k))
            .collect();
        for (k, c) in cols.into_iter().enumerate() {
            jac[k * n..(k + 1) * n].copy_from_slice(&c?);
        }
        Ok(())
    }
}

/// Counts the evaluations of one start (the objective's counters are shared).
pub(crate) struct Counted<'a> {
    pub objective: &'a Objective,
    pub evaluations: AtomicUsize,
}

impl Problem for Counted<'_> {
    fn residual_count(&self) -> usize {
        self.objective.residual_count()
    }
    fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), String> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.objective.residuals(z, r)
    }
    fn jacobian(&self, z: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), String> {
        self.evaluations.fetch_add(z.len(), Ordering::Relaxed);
        self.objective.jacobian(z, r, jac)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_hits_samples_and_interpolates_between() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 10.0, 20.0, 0.0];
        let v = interpolate(&t, &y, &[0.0, 0.5, 2.0, 2.5, 3.0]);
        assert_eq!(v, vec![0.0, 5.0, 20.0, 10.0, 0.0]);
    }
}
