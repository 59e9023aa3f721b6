//! Time integrators for `y' = f(t, y)` (docs/model.md §14).
//!
//! - [`Rk4`]: classical fixed-step Runge–Kutta 4, the paper's set-up, with
//!   divergence detection.
//! - [`Dopri5`]: adaptive Dormand–Prince 5(4) with the 4th-order dense output.
//! - [`Rodas4`]: the stiffly accurate, L-stable Rosenbrock method RODAS of
//!   Hairer & Wanner, order 4(3), with the analytic Jacobian; the default,
//!   because the stick contact has eigenvalues near −1e7 1/s.
//! - [`Rodas5P`]: the stiffly accurate, L-stable Rosenbrock method Rodas5P
//!   of Steinebach, order 5(4) with a 4th-order dense output, in the same
//!   structure (8 stages instead of 6).
//!
//! Every integrator advances one accepted step at a time ([`Stepper::step`])
//! and interpolates inside the last step ([`Stepper::dense`]); the run driver
//! samples output and integrates the heat and energy quadratures on that.
//!
//! Error control: the scaled RMS norm of SciPy and Hairer,
//! `err = sqrt(1/n Σ (e_i / (atol + rtol·max(|y_i|, |ŷ_i|)))²)`, a step is
//! accepted when `err ≤ 1`, and the next step is `h·clamp(0.9·err^(−1/(q+1)))`
//! with `q` the order of the embedded estimate.
//!
//! ## References
//! - Hairer E., Nørsett S. P., Wanner G. Solving Ordinary Differential
//!   Equations I, 2nd ed., Springer 1993 (DOPRI5, II.5).
//! - Hairer E., Wanner G. Solving Ordinary Differential Equations II, 2nd ed.,
//!   Springer 1996 (RODAS, IV.7).
//! - Steinebach G. Construction of Rosenbrock–Wanner method Rodas5P and
//!   numerical benchmarks within the Julia Differential Equations package.
//!   BIT Numer. Math. 63, 27 (2023) (Rodas5P).
#![warn(missing_docs)]

pub mod dopri5;
pub mod linalg;
pub mod rk4;
pub mod rodas;
pub mod rodas5;
mod rosenbrock;

pub use dopri5::Dopri5;
pub use rk4::Rk4;
pub use rodas::Rodas4;
pub use rodas5::Rodas5P;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A right-hand side with its Jacobian.
pub trait OdeSystem {
    /// State dimension.
    fn dim(&self) -> usize;
    /// `dydt = f(t, y)`.
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// Row-major `∂f/∂y`.
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]);
    /// [`OdeSystem::rhs`] and [`OdeSystem::jacobian`] at one `(t, y)` (the
    /// implicit methods need both at a step's start); a system may compute
    /// them in one pass, with the values of the two calls.
    fn rhs_and_jacobian(&self, t: f64, y: &[f64], dydt: &mut [f64], jac: &mut [f64]) {
        self.rhs(t, y, dydt);
        self.jacobian(t, y, jac);
    }
    /// `(kl, ku)` when `∂f/∂y` is zero outside `kl` sub- and `ku`
    /// super-diagonals at every state; the implicit solver then factorises
    /// banded. `None` (the default): dense.
    fn bandwidth(&self) -> Option<(usize, usize)> {
        None
    }
    /// The scaled RMS error norm of a step (see the module docs) of the
    /// error estimate `err` between `y0` and `y1`. The default is
    /// `error_norm`, entry by entry; a system whose state holds vectors
    /// may count each vector as one entry (the planar model does, so its
    /// step control does not depend on the frame).
    fn error_norm(&self, err: &[f64], y0: &[f64], y1: &[f64], rtol: f64, atol: f64) -> f64 {
        error_norm(err, y0, y1, rtol, atol)
    }
    /// Estimate of the Jacobian's spectral radius [1/s].
    fn spectral_radius(&self, t: f64, y: &[f64]) -> f64 {
        let n = self.dim();
        let mut j = vec![0.0; n * n];
        self.jacobian(t, y, &mut j);
        linalg::spectral_radius(&j, n)
    }
}

impl OdeSystem for crate::model::Model {
    fn dim(&self) -> usize {
        crate::model::Model::dim(self)
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        crate::model::Model::rhs(self, t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) {
        crate::model::Model::jacobian(self, t, y, jac)
    }
    fn rhs_and_jacobian(&self, t: f64, y: &[f64], dydt: &mut [f64], jac: &mut [f64]) {
        crate::model::Model::rhs_and_jacobian(self, t, y, dydt, jac)
    }
    fn bandwidth(&self) -> Option<(usize, usize)> {
        // each body couples to its neighbours only (see Model::bandwidth)
        Some(crate::model::Model::bandwidth(self))
    }
    fn error_norm(&self, err: &[f64], y0: &[f64], y1: &[f64], rtol: f64, atol: f64) -> f64 {
        if self.is_planar() {
            self.planar_error_norm(err, y0, y1, rtol, atol)
        } else {
            error_norm(err, y0, y1, rtol, atol)
        }
    }
}

/// Which integrator.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum Method {
    /// Fixed-step RK4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
    /// Adaptive Rosenbrock RODAS 4(3), stiff (default).
    Rodas4,
    /// Adaptive Rosenbrock Rodas5P 5(4), stiff.
    Rodas5p,
}

impl Method {
    /// The name used in scenario files and summaries: `rk4`, `dopri5`,
    /// `rodas4` or `rodas5p`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dopri5 => "dopri5",
            Method::Rodas4 => "rodas4",
            Method::Rodas5p => "rodas5p",
        }
    }
}

/// All numerical knobs of a solve.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SolverOptions {
    /// Integrator (default: `rodas4`).
    pub method: Method,
    /// Relative tolerance of the adaptive methods [-]. Unset: the contact
    /// mode's default, [`DEFAULT_RTOL`] (1e-8; with atol 1e-10 this gives
    /// < 1e-6 relative error in the layer velocities of the reference run,
    /// measured against rtol 1e-12) for the continuous run, and
    /// `rolling::ROLLING_RTOL` (1e-7) for rolling passages
    /// (docs/decisions.md, "Rolling contact"). Read it with
    /// [`SolverOptions::rtol`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive methods, in state units [m, m/s].
    /// Unset: [`DEFAULT_ATOL`] (1e-10) continuous, `rolling::ROLLING_ATOL`
    /// (1e-9) rolling. Read it with [`SolverOptions::atol`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// Fixed step of `rk4` \[s\] (default: 1e-7, inside the reference run's
    /// stability limit of ≈ 1.2e-7 s; the paper's 1e-5 is unstable).
    pub dt: f64,
    /// First trial step of the adaptive methods \[s\] (default: 1e-6).
    pub initial_step: f64,
    /// Largest step of the adaptive methods \[s\] (default: 0.1).
    pub max_step: f64,
    /// Most steps before giving up [-] (default: 100_000_000).
    pub max_steps: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: Method::Rodas4,
            rtol: None,
            atol: None,
            dt: 1e-7,
            initial_step: 1e-6,
            max_step: 0.1,
            max_steps: 100_000_000,
        }
    }
}

/// Relative tolerance of a continuous run when `solver.rtol` is unset [-].
pub const DEFAULT_RTOL: f64 = 1e-8;
/// Absolute tolerance of a continuous run when `solver.atol` is unset [m, m/s].
pub const DEFAULT_ATOL: f64 = 1e-10;

impl SolverOptions {
    /// The relative tolerance in effect [-]: the one set, or [`DEFAULT_RTOL`].
    /// (A rolling run fills in its own default first: `rolling::solver_options`.)
    pub fn rtol(&self) -> f64 {
        self.rtol.unwrap_or(DEFAULT_RTOL)
    }

    /// The absolute tolerance in effect [m, m/s]: the one set, or [`DEFAULT_ATOL`].
    pub fn atol(&self) -> f64 {
        self.atol.unwrap_or(DEFAULT_ATOL)
    }

    /// A copy with the tolerances left unset given the values `rtol` [-]
    /// and `atol` [m, m/s]; the ones set are kept.
    pub fn with_default_tolerances(&self, rtol: f64, atol: f64) -> SolverOptions {
        SolverOptions {
            rtol: Some(self.rtol.unwrap_or(rtol)),
            atol: Some(self.atol.unwrap_or(atol)),
            ..self.clone()
        }
    }

    /// A copy with both tolerances set to `rtol` [-] and `atol` [m, m/s].
    pub fn with_tolerances(&self, rtol: f64, atol: f64) -> SolverOptions {
        SolverOptions {
            rtol: Some(rtol),
            atol: Some(atol),
            ..self.clone()
        }
    }

    /// Range checks, naming the scenario key.
    pub fn validate(&self) -> Result<(), crate::model::ParamError> {
        use crate::model::ParamError;
        let pos = |k: &str, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ParamError::new(
                    k,
                    v,
                    format!("must be a finite number > 0 ({unit})"),
                ))
            }
        };
        pos("solver.rtol", self.rtol(), "-")?;
        pos("solver.atol", self.atol(), "state units")?;
        pos("solver.dt", self.dt, "s")?;
        pos("solver.initial_step", self.initial_step, "s")?;
        pos("solver.max_step", self.max_step, "s")?;
        if !(1e-14..=1e-2).contains(&self.rtol()) {
            return Err(ParamError::new(
                "solver.rtol",
                self.rtol(),
                "must be from 1e-14 to 1e-2 (below 1e-14 rounding error dominates; above 1e-2 the \
                 solution has no correct digit left to check)",
            ));
        }
        if !(1e-20..=1e-3).contains(&self.atol()) {
            return Err(ParamError::new(
                "solver.atol",
                self.atol(),
                "must be from 1e-20 to 1e-3 (state units m, m/s: the deflection is of order 1e-4 m)",
            ));
        }
        if self.max_steps == 0 {
            return Err(ParamError::new("solver.max_steps", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// Work done by a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jacobian_evals: u64,
    /// LU factorisations.
    pub lu_decompositions: u64,
}

/// Why an integrator could not go on.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum SolverError {
    #[error(
        "fixed-step RK4 is unstable at t = {t:.6e} s with step dt = {dt:.3e} s ({cause}); the \
         estimated explicit stability limit is dt < {limit:.3e} s (spectral radius of the Jacobian \
         {radius:.3e} 1/s); use solver.dt below the limit or the stiff solver (solver.method = \"rodas4\")"
    )]
    /// A fixed RK4 step above the explicit stability limit.
    Diverged {
        /// Time of the unstable step \[s\].
        t: f64,
        /// The step \[s\].
        dt: f64,
        /// The estimated stability limit of the step \[s\].
        limit: f64,
        /// Spectral radius of the Jacobian \[1/s\].
        radius: f64,
        /// What showed the instability.
        cause: &'static str,
    },
    #[error(
        "step size fell to {h:.3e} s at t = {t:.6e} s: the solution is not smooth enough for rtol/atol, or it blows up"
    )]
    /// The adaptive step fell below what the time can resolve.
    StepTooSmall {
        /// Time \[s\].
        t: f64,
        /// The step it fell to \[s\].
        h: f64,
    },
    #[error("gave up after {steps} steps at t = {t:.6e} s (solver.max_steps); {hint}")]
    /// `solver.max_steps` reached before the end.
    TooManySteps {
        /// Time reached \[s\].
        t: f64,
        /// Steps taken.
        steps: u64,
        /// What to change.
        hint: &'static str,
    },
    #[error("the iteration matrix is singular at t = {t:.6e} s (column {column})")]
    /// The Rosenbrock iteration matrix could not be factorised.
    Singular {
        /// Time \[s\].
        t: f64,
        /// The column of the zero pivot.
        column: usize,
    },
    #[error(
        "a step of {h:.3e} s from t = {t:.6e} s, replayed from another run's step sequence, gave a non-finite state"
    )]
    /// A replayed step (another run's step sequence) gave a non-finite state.
    ReplayFailed {
        /// Start of the step \[s\].
        t: f64,
        /// The step \[s\].
        h: f64,
    },
}

/// The length of the next step of an adaptive method at `t` \[s\] from the
/// step size `h` to try, at most `h_max`, and whether it is the `last`
/// (shortened to end at `t_end` when it would reach it, or nearly); a step
/// too short to move `t` is an error.
pub(crate) fn next_step(
    t: f64,
    h: f64,
    h_max: f64,
    t_end: f64,
) -> Result<(f64, bool), SolverError> {
    let mut h = h.min(h_max);
    let last = t + h >= t_end - 1e-12 * h;
    if last {
        h = t_end - t;
    }
    if h <= 1e-14 * t.abs().max(1.0) {
        return Err(SolverError::StepTooSmall { t, h });
    }
    Ok((h, last))
}

/// What [`Stepper::start_from`] calls: `fill(t, y, f, jac)` writes
/// `f(t, y)` and `∂f/∂y` (row-major) into the stepper's buffers.
pub type StartFill<'a> = dyn FnMut(f64, &[f64], &mut [f64], &mut [f64]) + 'a;

/// One-step integrator with dense output.
pub trait Stepper {
    /// Method name.
    fn name(&self) -> &'static str;
    /// Current time \[s\].
    fn t(&self) -> f64;
    /// Start of the last accepted step \[s\].
    fn t_prev(&self) -> f64;
    /// Current state.
    fn y(&self) -> &[f64];
    /// Takes one accepted step, never past `t_end`.
    fn step(&mut self, sys: &dyn OdeSystem, t_end: f64) -> Result<(), SolverError>;
    /// Takes one step to exactly `t_next`, without error control: a replay
    /// of another run's accepted steps, so that runs at nearby parameters
    /// share one discretisation and their difference is smooth in the
    /// parameters (the calibration's Jacobian). The default takes one
    /// ordinary step towards `t_next`, which may end before it (the
    /// explicit methods, whose runs do not need a replay): call it until
    /// `t()` reaches `t_next`.
    fn step_exact(&mut self, sys: &dyn OdeSystem, t_next: f64) -> Result<(), SolverError> {
        self.step(sys, t_next)
    }
    /// State at `t ∈ [t_prev, t]` from the last step's interpolant.
    fn dense(&self, t: f64, out: &mut [f64]);
    /// Lets the caller compute `f` and `∂f/∂y` at the current point
    /// (`t()`, `y()`) together with other work it does there (the run
    /// driver observes every step's end): `fill(t, y, f, jac)` writes them
    /// into the stepper's buffers, `jac` row-major and zero outside the
    /// system's band as [`OdeSystem::jacobian`] leaves it, and the next
    /// step starts from them instead of evaluating them itself. A method
    /// that needs no Jacobian does not call `fill` and returns false (the
    /// default); the caller then does its work on its own.
    fn start_from(&mut self, _fill: &mut StartFill<'_>) -> bool {
        false
    }
    /// Work so far.
    fn stats(&self) -> Stats;
}

/// Working memory of a method for a system of `dim` states \[bytes\]: the
/// dense Jacobian and its LU factors of `rodas4` and `rodas5p`; the explicit methods
/// keep a few state vectors (their stability check builds one Jacobian).
pub fn working_memory_bytes(method: Method, dim: usize) -> u64 {
    let matrix = (dim as u64).saturating_mul(dim as u64).saturating_mul(8);
    match method {
        Method::Rodas4 | Method::Rodas5p => matrix.saturating_mul(2),
        Method::Dopri5 | Method::Rk4 => matrix,
    }
}

/// What [`working_memory_bytes`] counts for `method`, for messages.
pub fn working_memory_parts(method: Method) -> &'static str {
    match method {
        Method::Rodas4 | Method::Rodas5p => "a dense Jacobian and its LU",
        Method::Dopri5 | Method::Rk4 => "the one dense Jacobian of its stability check",
    }
}

/// Builds the stepper of `opts.method` at `(t0, y0)`.
pub fn make_stepper(
    opts: &SolverOptions,
    sys: &dyn OdeSystem,
    t0: f64,
    y0: &[f64],
) -> Box<dyn Stepper> {
    match opts.method {
        Method::Rk4 => Box::new(Rk4::new(sys, t0, y0, opts.dt)),
        Method::Dopri5 => Box::new(Dopri5::new(sys, t0, y0, opts)),
        Method::Rodas4 => Box::new(Rodas4::new(sys, t0, y0, opts)),
        Method::Rodas5p => Box::new(Rodas5P::new(sys, t0, y0, opts)),
    }
}

/// Scaled RMS error norm (see the module docs).
#[inline]
pub(crate) fn error_norm(err: &[f64], y0: &[f64], y1: &[f64], rtol: f64, atol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..err.len() {
        let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
        let e = err[i] / sc;
        s += e * e;
    }
    let r = (s / err.len() as f64).sqrt();
    if r.is_nan() { f64::INFINITY } else { r }
}

/// Step factor of an accepted/rejected step, `0.9·err^(−1/(q+1))`, clamped.
#[inline]
pub(crate) fn step_factor(err: f64, order_plus_one: f64, fmin: f64, fmax: f64) -> f64 {
    if err == 0.0 {
        return fmax;
    }
    (0.9 * err.powf(-1.0 / order_plus_one)).clamp(fmin, fmax)
}

#[cfg(test)]
pub(crate) mod testprobs;
#[cfg(test)]
mod testprobs_rodas5p;
