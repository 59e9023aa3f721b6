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
//! `F_T/F_n` (transmitted contact force over sub-block load) with the
//! conditioned drive of the measurement
//! ([`crate::scenario::Scenario::with_measured_drive`]), computed by the lean
//! [`crate::trace`] integration. The weights `w_k` are the sample weights
//! (uniform, or by load) times the drive-uncertainty weights of
//! `drive_error`. The unknowns of the least-squares problem are
//! the unit-box coordinates `z ∈ [0, 1]^p` of
//! [`super::spec::FitParameter::to_unit`].
//!
//! The Jacobian's runs replay the step sequence of the run at `z`
//! ([`crate::trace::Steps::Replay`]): the forward difference is then the
//! derivative of one discretisation, free of the step-size jitter of two
//! adaptive runs (docs/decisions.md, "Calibration").

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use super::Compared;
use super::compare::Comparison;
use super::error::{EvalError, ObjectiveError};
pub use super::options::JacobianKind;
use super::spec::{FitParameter, with_params};
use crate::lsq::Problem;
use crate::model::DriveParams;
use crate::rolling::{RollingResult, rolling};
use crate::scenario::Scenario;
use crate::trace::{Steps, force_coefficient};

/// μ̄ of the passages with revolution indices `indices` (an error if one
/// is missing: the fitted parameters changed the schedule).
pub(crate) fn mu_bar_of(r: &RollingResult, indices: &[usize]) -> Result<Vec<f64>, EvalError> {
    indices
        .iter()
        .map(|&i| {
            let mu = r
                .position(i)
                .map(|k| r.passages[k].mu_bar)
                .ok_or(EvalError::NoSuchPassage(i))?;
            if mu.is_finite() {
                Ok(mu)
            } else {
                Err(EvalError::MuBarNotFinite(i))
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

/// The model's compared quantity at the compared times, with the step
/// sequence that produced it (empty for the rolling contact, which is not
/// replayed).
pub(crate) struct Evaluation {
    pub mu: Vec<f64>,
    pub steps: Arc<Vec<f64>>,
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
    /// The compared bandwidth (`None`: every sample compared as it is).
    pub comparison: Option<Comparison>,
    /// Weights w_k of the compared residuals: the sample weights times the
    /// drive-uncertainty weights.
    pub weights: Vec<f64>,
    /// Finite-difference step in unit-box coordinates.
    pub fd_step: f64,
    /// How the Jacobian is differenced.
    pub jacobian: JacobianKind,
    /// Model runs made (all starts).
    pub evaluations: AtomicUsize,
    /// Model runs that failed.
    pub failures: AtomicUsize,
    /// The step sequences of the last runs, by `z` (for the Jacobian's replay).
    steps: Mutex<Vec<StepRecord>>,
}

/// A run's unit-box point `z` and its accepted step times \[s\].
type StepRecord = (Vec<f64>, Arc<Vec<f64>>);

/// How many step sequences [`Objective`] remembers.
const STEP_CACHE: usize = 64;

impl Objective {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base: Scenario,
        params: Vec<FitParameter>,
        compared: Compared,
        passages: Vec<usize>,
        times: Vec<f64>,
        target: Vec<f64>,
        comparison: Option<Comparison>,
        weights: Vec<f64>,
        fd_step: f64,
    ) -> Self {
        Objective {
            base,
            params,
            compared,
            passages,
            times,
            target,
            comparison,
            weights,
            fd_step,
            jacobian: JacobianKind::default(),
            evaluations: AtomicUsize::new(0),
            failures: AtomicUsize::new(0),
            steps: Mutex::new(Vec::new()),
        }
    }

    /// Parameter values of unit-box coordinates `z`.
    pub fn values(&self, z: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(z)
            .map(|(p, &z)| p.from_unit(z))
            .collect()
    }

    /// The model's compared quantity at values `theta`, with the drive
    /// `drive` instead of the measurement's when given, replaying `steps`
    /// when given.
    pub fn evaluate(
        &self,
        theta: &[f64],
        drive: Option<&DriveParams>,
        steps: Option<&[f64]>,
    ) -> Result<Evaluation, EvalError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let r = self.run_at(theta, drive, steps);
        if r.is_err() {
            self.failures.fetch_add(1, Ordering::Relaxed);
        }
        r
    }

    /// The model's compared quantity at values `theta` (adaptive steps).
    pub(crate) fn model_mu(&self, theta: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.evaluate(theta, None, None).map(|e| e.mu)
    }

    fn run_at(
        &self,
        theta: &[f64],
        drive: Option<&DriveParams>,
        steps: Option<&[f64]>,
    ) -> Result<Evaluation, EvalError> {
        let mut sc = with_params(&self.base, &self.params, theta)
            .map_err(|e| EvalError::Parameters(Box::new(e)))?;
        if let Some(d) = drive {
            sc.drive = d.clone();
        }
        let model = sc.build("calibration")?;
        match self.compared {
            Compared::ForceCoefficient => {
                let how = steps.map_or(Steps::Adaptive, Steps::Replay);
                let tr = force_coefficient(&model, &sc.solver, &self.times, how)?;
                Ok(Evaluation {
                    mu: tr.values,
                    steps: Arc::new(tr.steps),
                })
            }
            Compared::MuBar => {
                let r = rolling(&model, &sc.contact, &sc.solver, self.run_duration())?;
                Ok(Evaluation {
                    mu: mu_bar_of(&r, &self.passages)?,
                    steps: Arc::new(Vec::new()),
                })
            }
        }
    }

    /// Model time a run must cover \[s\]: the last compared sample, or the
    /// end of the last compared passage.
    fn run_duration(&self) -> f64 {
        self.base.run.duration
    }

    /// A copy with another base scenario and weights (counters reset).
    fn copy_with(&self, base: Scenario, weights: Vec<f64>) -> Objective {
        let mut o = Objective::new(
            base,
            self.params.clone(),
            self.compared,
            self.passages.clone(),
            self.times.clone(),
            self.target.clone(),
            self.comparison.clone(),
            weights,
            self.fd_step,
        );
        o.jacobian = self.jacobian;
        o
    }

    /// A copy with other solver tolerances (counters reset).
    #[cfg(test)]
    pub(crate) fn with_tolerances(&self, rtol: f64, atol: f64) -> Objective {
        let mut base = self.base.clone();
        base.solver = base.solver.with_tolerances(rtol, atol);
        self.copy_with(base, self.weights.clone())
    }

    /// A copy with other weights (counters reset).
    pub(crate) fn with_weights(&self, weights: Vec<f64>) -> Objective {
        self.copy_with(self.base.clone(), weights)
    }

    /// `x` at every compared sample through the compared bandwidth
    /// (`D F x`), or as it is.
    pub(crate) fn project(&self, x: &[f64]) -> Vec<f64> {
        match &self.comparison {
            Some(c) => c.project(x),
            None => x.to_vec(),
        }
    }

    /// Residuals `w ∘ D F (μ − target)` of model values `mu` at every
    /// compared time.
    pub(crate) fn residuals_of(&self, mu: &[f64], r: &mut [f64]) {
        let d: Vec<f64> = mu.iter().zip(&self.target).map(|(a, b)| a - b).collect();
        for (k, (x, w)) in self.project(&d).into_iter().zip(&self.weights).enumerate() {
            r[k] = w * x;
        }
    }

    fn remember(&self, z: &[f64], steps: Arc<Vec<f64>>) {
        if steps.is_empty() {
            return;
        }
        let mut c = self.steps.lock().expect("not poisoned");
        c.retain(|(zz, _)| zz.as_slice() != z);
        c.push((z.to_vec(), steps));
        if c.len() > STEP_CACHE {
            c.remove(0);
        }
    }

    /// The step sequence of a run at `z`: remembered, or by a new run.
    fn steps_at(&self, z: &[f64]) -> Result<Arc<Vec<f64>>, ObjectiveError> {
        let found = self
            .steps
            .lock()
            .expect("not poisoned")
            .iter()
            .rev()
            .find(|(zz, _)| zz.as_slice() == z)
            .map(|(_, s)| s.clone());
        match found {
            Some(s) => Ok(s),
            None => {
                let e = self.evaluate(&self.values(z), None, None)?;
                self.remember(z, e.steps.clone());
                Ok(e.steps)
            }
        }
    }

    /// The residuals at `z` with coordinate `k` moved by `step`, or `None`
    /// outside the box; replaying `steps` when not empty.
    fn shifted(
        &self,
        z: &[f64],
        k: usize,
        step: f64,
        steps: &[f64],
    ) -> Option<Result<Vec<f64>, EvalError>> {
        let mut zt = z.to_vec();
        zt[k] += step;
        if !(0.0..=1.0).contains(&zt[k]) {
            return None;
        }
        let replay = (!steps.is_empty()).then_some(steps);
        Some(self.evaluate(&self.values(&zt), None, replay).map(|e| {
            let mut rt = vec![0.0; self.weights.len()];
            self.residuals_of(&e.mu, &mut rt);
            rt
        }))
    }

    /// One Jacobian column: with [`JacobianKind::Central`] the central
    /// difference of two adaptive runs at `z ± h` (one-sided at a bound),
    /// with [`JacobianKind::Replay`] a forward difference (backward at the
    /// upper bound, or where the forward run fails) replaying `steps`.
    pub(crate) fn column_with(
        &self,
        z: &[f64],
        r: &[f64],
        k: usize,
        steps: &[f64],
    ) -> Result<Vec<f64>, ObjectiveError> {
        let h = self.fd_step;
        let (key, value) = (self.params[k].key.clone(), self.params[k].from_unit(z[k]));
        let fails = |e: Option<EvalError>| match e {
            Some(source) => ObjectiveError::BothSides { key, value, source },
            None => ObjectiveError::StepOutside { key, value },
        };
        if self.jacobian == JacobianKind::Central {
            let up = self.shifted(z, k, h, &[]);
            let down = self.shifted(z, k, -h, &[]);
            return match (up, down) {
                (Some(Ok(a)), Some(Ok(b))) => {
                    Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * h)).collect())
                }
                (Some(Ok(a)), _) => Ok(a.iter().zip(r).map(|(x, y)| (x - y) / h).collect()),
                (_, Some(Ok(b))) => Ok(r.iter().zip(&b).map(|(x, y)| (x - y) / h).collect()),
                (Some(Err(e)), _) | (_, Some(Err(e))) => Err(fails(Some(e))),
                (None, None) => Err(fails(None)),
            };
        }
        let first = if z[k] + h <= 1.0 { h } else { -h };
        let mut last_err = None;
        let steps = if self.jacobian == JacobianKind::Forward {
            &[]
        } else {
            steps
        };
        for step in [first, -first] {
            match self.shifted(z, k, step, steps) {
                Some(Ok(rt)) => return Ok(rt.iter().zip(r).map(|(a, b)| (a - b) / step).collect()),
                Some(Err(e)) => last_err = Some(e),
                None => {}
            }
        }
        Err(fails(last_err))
    }

    /// One Jacobian column at `z` (see [`Objective::column_with`]).
    pub(crate) fn column(
        &self,
        z: &[f64],
        r: &[f64],
        k: usize,
    ) -> Result<Vec<f64>, ObjectiveError> {
        let steps = match self.jacobian {
            JacobianKind::Replay => self.steps_at(z)?,
            JacobianKind::Central | JacobianKind::Forward => Arc::new(Vec::new()),
        };
        self.column_with(z, r, k, &steps)
    }

    /// RMS of `F_T/F_n − μ_x` over every compared time, sample by sample
    /// (not filtered, not weighted) [-].
    pub(crate) fn rms_of(&self, mu: &[f64]) -> f64 {
        let n = mu.len().max(1);
        (mu.iter()
            .zip(&self.target)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
    }
}

impl Problem for Objective {
    type Error = ObjectiveError;
    fn residual_count(&self) -> usize {
        self.weights.len()
    }
    fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), ObjectiveError> {
        let e = self.evaluate(&self.values(z), None, None)?;
        self.remember(z, e.steps.clone());
        self.residuals_of(&e.mu, r);
        Ok(())
    }
    fn jacobian(&self, z: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), ObjectiveError> {
        let n = r.len();
        let steps = match self.jacobian {
            JacobianKind::Replay => self.steps_at(z)?,
            JacobianKind::Central | JacobianKind::Forward => Arc::new(Vec::new()),
        };
        let cols: Vec<Result<Vec<f64>, ObjectiveError>> = (0..z.len())
            .into_par_iter()
            .map(|k| self.column_with(z, r, k, &steps))
            .collect();
        for (k, c) in cols.into_iter().enumerate() {
            jac[k * n..(k + 1) * n].copy_from_slice(&c?);
        }
        Ok(())
    }
}

/// What the local refinement ([`super::multistart`]), the profile
/// ([`super::profile`]) and the bootstrap's refits ([`super::bootstrap`])
/// need of a residual function of the unit-box coordinates z: the
/// calibration's [`Objective`], or (in the tests) a linear least-squares
/// problem whose intervals are known exactly. A seam for the tests: every
/// calibration runs the same code with the objective as before.
pub(crate) trait Residuals: Problem + Sync {
    /// The fitted parameters: bounds and scale of each coordinate.
    fn params(&self) -> &[FitParameter];
    /// Column `k` of the Jacobian `∂r/∂z` at `z`, `r` the residuals there.
    fn column(&self, z: &[f64], r: &[f64], k: usize) -> Result<Vec<f64>, Self::Error>;
    /// Parameter values of unit-box coordinates `z`.
    fn values(&self, z: &[f64]) -> Vec<f64> {
        self.params()
            .iter()
            .zip(z)
            .map(|(p, &z)| p.from_unit(z))
            .collect()
    }
}

impl Residuals for Objective {
    fn params(&self) -> &[FitParameter] {
        &self.params
    }
    fn column(&self, z: &[f64], r: &[f64], k: usize) -> Result<Vec<f64>, ObjectiveError> {
        Objective::column(self, z, r, k)
    }
    fn values(&self, z: &[f64]) -> Vec<f64> {
        Objective::values(self, z)
    }
}

/// Counts the evaluations of one start (the objective's counters are shared).
pub(crate) struct Counted<'a, R: ?Sized> {
    pub objective: &'a R,
    pub evaluations: AtomicUsize,
}

impl<R: Problem + ?Sized> Problem for Counted<'_, R> {
    type Error = R::Error;
    fn residual_count(&self) -> usize {
        self.objective.residual_count()
    }
    fn residuals(&self, z: &[f64], r: &mut [f64]) -> Result<(), R::Error> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.objective.residuals(z, r)
    }
    fn jacobian(&self, z: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), R::Error> {
        self.evaluations.fetch_add(z.len(), Ordering::Relaxed);
        self.objective.jacobian(z, r, jac)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a compared bandwidth the residuals are w_k·(μ_k − μ_x,k),
    /// sample by sample (hand values).
    #[test]
    fn residuals_are_the_weighted_differences_from_the_target() {
        let obj = Objective::new(
            Scenario::default(),
            Vec::new(),
            Compared::ForceCoefficient,
            Vec::new(),
            vec![0.0, 0.1, 0.2],
            vec![0.25, 0.5, -0.125],
            None,
            vec![1.0, 2.0, 4.0],
            1e-2,
        );
        let mut r = [0.0; 3];
        obj.residuals_of(&[0.5, 0.25, 0.125], &mut r);
        assert_eq!(r, [0.25, -0.5, 1.0]);
        assert_eq!(obj.rms_of(&[0.5, 0.5, -0.125]), (0.0625f64 / 3.0).sqrt());
    }

    /// A Jacobian column where the model fails on both sides names the
    /// parameter and its value, and keeps the run's error as its source.
    #[test]
    fn a_column_that_cannot_be_differenced_names_the_parameter_and_keeps_the_cause() {
        let p = FitParameter {
            key: "friction.no_such_key".into(),
            lower: 0.0,
            upper: 2.0,
            start: None,
            scale: super::super::Scale::Linear,
        };
        let obj = Objective::new(
            Scenario::default(),
            vec![p],
            Compared::ForceCoefficient,
            Vec::new(),
            vec![0.0, 0.1],
            vec![0.0, 0.0],
            None,
            vec![1.0, 1.0],
            1e-2,
        );
        let e = obj.column(&[0.5], &[0.0, 0.0], 0).unwrap_err();
        let ObjectiveError::BothSides { key, value, source } = &e else {
            panic!("{e:?}");
        };
        assert_eq!((key.as_str(), *value), ("friction.no_such_key", 1.0));
        assert!(matches!(source, EvalError::Parameters(_)), "{source:?}");
        let text = e.to_string();
        assert!(
            text.starts_with("the model fails on both sides of friction.no_such_key = 1: ")
                && text.contains("calibration parameter friction.no_such_key"),
            "{text}"
        );
        let cause = std::error::Error::source(&e).expect("the run's error");
        assert!(cause.is::<EvalError>(), "{cause:?}");
        assert_eq!(cause.to_string(), source.to_string());
        // no difference step inside the bounds: its own variant
        let mut narrow = obj.with_weights(vec![1.0, 1.0]);
        narrow.fd_step = 2.0;
        narrow.jacobian = JacobianKind::Central;
        let e = narrow.column(&[0.5], &[0.0, 0.0], 0).unwrap_err();
        assert!(matches!(e, ObjectiveError::StepOutside { .. }), "{e:?}");
        assert!(
            e.to_string()
                .ends_with("the difference step leaves the bounds"),
            "{e}"
        );
        assert_eq!(obj.failures.load(Ordering::Relaxed), 2);
    }

    #[test]
    fn interpolation_hits_samples_and_interpolates_between() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 10.0, 20.0, 0.0];
        let v = interpolate(&t, &y, &[0.0, 0.5, 2.0, 2.5, 3.0]);
        assert_eq!(v, vec![0.0, 5.0, 20.0, 10.0, 0.0]);
    }
}
