//! What the Rosenbrock methods ([`super::Rodas4`], [`super::Rodas5P`])
//! share: the state between steps, the evaluations at a step's start (f,
//! the analytic Jacobian, `∂f/∂t` by a forward difference), the banded LU
//! of `M = I/(γh) − J`, one stage's solve, the adaptive step loop with
//! Gustafsson's controller and the replayed step. A method adds its tableau:
//! the stage loop ([`Rosenbrock::stages`]) and its dense output.
//!
//! Each stage solves (docs/model.md §14)
//!
//! ```text
//! M k_i = f(t + c_i h, y + Σ_j a_ij k_j) + h d_i ∂f/∂t + (Σ_j c_ij k_j)/h
//! ```

use super::linalg::{lu_factor_banded, lu_solve_banded};
use super::{OdeSystem, SolverError, SolverOptions, StartFill, Stats, next_step};

/// The state of a Rosenbrock integrator between steps and its work buffers.
pub(super) struct Core {
    pub(super) rtol: f64,
    pub(super) atol: f64,
    /// Next step size to try \[s\].
    pub(super) h: f64,
    h_max: f64,
    max_steps: u64,
    /// Current time \[s\] and the last accepted step's start \[s\].
    pub(super) t: f64,
    pub(super) t_prev: f64,
    /// State at `t` and at `t_prev`.
    pub(super) y: Vec<f64>,
    pub(super) y_prev: Vec<f64>,
    /// f(t, y) and ∂f/∂t at the step start.
    f0: Vec<f64>,
    ft: Vec<f64>,
    /// ∂f/∂y at the step start (row-major) and the LU factors of M.
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// Sub- and super-diagonals of the Jacobian (dense: n − 1 each).
    band: (usize, usize),
    /// A stage's argument; after the stages, the step's result.
    pub(super) arg: Vec<f64>,
    /// A stage's right-hand side.
    fx: Vec<f64>,
    /// `f0` and `jac` hold f and ∂f/∂y at `(t, y)`, handed in by
    /// [`super::Stepper::start_from`]: the next step does not evaluate them.
    started: bool,
    /// Gustafsson's predictive controller.
    control: Gustafsson,
    pub(super) stats: Stats,
}

impl Core {
    /// The state at `t0`, `y0`, with the tolerances and step limits of
    /// `opts`, for a method whose error estimate has order q
    /// (`exponent` = 1/(q + 1)).
    pub(super) fn new(
        sys: &dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        opts: &SolverOptions,
        exponent: f64,
    ) -> Self {
        let n = y0.len();
        let z = || vec![0.0; n];
        Core {
            rtol: opts.rtol(),
            atol: opts.atol(),
            h: opts.initial_step,
            h_max: opts.max_step,
            max_steps: opts.max_steps,
            t: t0,
            t_prev: t0,
            y: y0.to_vec(),
            y_prev: y0.to_vec(),
            f0: z(),
            ft: z(),
            jac: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            band: sys
                .bandwidth()
                .unwrap_or((n.saturating_sub(1), n.saturating_sub(1))),
            arg: z(),
            fx: z(),
            started: false,
            control: Gustafsson::new(exponent),
            stats: Stats::default(),
        }
    }

    /// f, the Jacobian and `∂f/∂t` (a forward difference) at the step start.
    fn prepare(&mut self, sys: &dyn OdeSystem) {
        let n = self.y.len();
        // f(t, y) and the Jacobian in one evaluation of the model (the
        // stage 1 right-hand side; computed here, not at the last step's
        // end, so a run's last step computes none it does not use), unless
        // the caller handed them in with its observation of the step's end
        if !std::mem::take(&mut self.started) {
            sys.rhs_and_jacobian(self.t, &self.y, &mut self.f0, &mut self.jac);
            self.stats.jacobian_evals += 1;
            self.stats.rhs_evals += 1;
        }
        let dt = 1e-7 * self.t.abs().max(1e-2);
        sys.rhs(self.t + dt, &self.y, &mut self.ft);
        self.stats.rhs_evals += 1;
        for i in 0..n {
            self.ft[i] = (self.ft[i] - self.f0[i]) / dt;
        }
    }

    /// See [`super::Stepper::start_from`].
    pub(super) fn start_from(&mut self, fill: &mut StartFill<'_>) -> bool {
        fill(self.t, &self.y, &mut self.f0, &mut self.jac);
        self.stats.jacobian_evals += 1;
        self.stats.rhs_evals += 1;
        self.started = true;
        true
    }

    /// Factors `M = I/(γh) − J` for step `h` (banded LU).
    pub(super) fn factor(&mut self, gamma: f64, h: f64) -> Result<(), SolverError> {
        let n = self.y.len();
        let inv = 1.0 / (gamma * h);
        let (kl, ku) = self.band;
        // only the band and the LU's fill (kl + ku super-diagonals) are read,
        // so only they are set: O(n) per step instead of O(n²)
        for i in 0..n {
            let row = i * n;
            for c in i.saturating_sub(kl)..=(i + kl + ku).min(n - 1) {
                self.lu[row + c] = -self.jac[row + c];
            }
            self.lu[row + i] += inv;
        }
        lu_factor_banded(&mut self.lu, n, kl, ku, &mut self.piv).map_err(|e| {
            SolverError::Singular {
                t: self.t,
                column: e.column,
            }
        })?;
        self.stats.lu_decompositions += 1;
        Ok(())
    }

    /// Solves one stage: `ks` holds `Σ_j c_ij k_j` on entry and `k_i` on
    /// return; the right-hand side is `f0` for the first stage (`time`
    /// `None`) or `f(time, arg)`, and `hd` = h·d_i.
    #[inline(always)]
    pub(super) fn solve_stage(
        &mut self,
        sys: &dyn OdeSystem,
        time: Option<f64>,
        h: f64,
        hd: f64,
        ks: &mut [f64],
    ) {
        match time {
            None => self.fx.copy_from_slice(&self.f0),
            Some(t) => {
                sys.rhs(t, &self.arg, &mut self.fx);
                self.stats.rhs_evals += 1;
            }
        }
        for ((x, f), ft) in ks.iter_mut().zip(&self.fx).zip(&self.ft) {
            *x = f + hd * ft + *x / h;
        }
        let (kl, ku) = self.band;
        lu_solve_banded(&self.lu, self.y.len(), kl, ku, &self.piv, ks);
    }

    /// Moves the state to the step's result in `arg` at `t_new`.
    pub(super) fn advance(&mut self, t_new: f64) {
        self.y_prev.copy_from_slice(&self.y);
        self.y.copy_from_slice(&self.arg);
        self.t_prev = self.t;
        self.t = t_new;
        self.stats.steps += 1;
    }

    /// The last step's dense output at `t` through `interpolate(s, 1 − s,
    /// out)` (s the fraction of the step), or the state when no step was
    /// taken yet.
    #[inline]
    pub(super) fn dense_with(
        &self,
        t: f64,
        out: &mut [f64],
        interpolate: impl FnOnce(f64, f64, &mut [f64]),
    ) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        interpolate(s, 1.0 - s, out);
    }
}

/// A Rosenbrock method: its tableau applied to a [`Core`].
pub(super) trait Rosenbrock {
    /// The shared state.
    fn core(&self) -> &Core;
    /// The shared state, to change.
    fn core_mut(&mut self) -> &mut Core;
    /// The stages of step `h` ending at `t_new` (= t + h, or the stop it
    /// was shortened to): factors M, leaves the step's result in
    /// `core.arg` and its error estimate in [`Rosenbrock::estimate`].
    fn stages(&mut self, sys: &dyn OdeSystem, h: f64, t_new: f64) -> Result<(), SolverError>;
    /// The error estimate of the last stages (the last stage's `k`).
    fn estimate(&self) -> &[f64];
    /// Accepts the last stages at `t_new`: the dense output's coefficients,
    /// then [`Core::advance`].
    fn accept(&mut self, t_new: f64);
}

/// One accepted step, never past `t_end`, under error control: f and the
/// Jacobian at the start, then stages until the error norm is at most 1,
/// the step size from Gustafsson's controller.
pub(super) fn step<M: Rosenbrock>(
    m: &mut M,
    sys: &dyn OdeSystem,
    t_end: f64,
) -> Result<(), SolverError> {
    m.core_mut().prepare(sys);
    loop {
        let c = m.core_mut();
        if c.stats.steps + c.stats.rejected_steps >= c.max_steps {
            return Err(SolverError::TooManySteps {
                t: c.t,
                steps: c.stats.steps,
                hint: "loosen rtol/atol or check the scenario",
            });
        }
        let (h, last) = next_step(c.t, c.h, c.h_max, t_end)?;
        let t_new = if last { t_end } else { c.t + h };
        m.stages(sys, h, t_new)?;
        let c = m.core();
        let err = sys.error_norm(m.estimate(), &c.y, &c.arg, c.rtol, c.atol);
        match m.core_mut().control.judge(err, h) {
            Ok(h_new) => {
                m.accept(t_new);
                if !last {
                    m.core_mut().h = h_new;
                }
                return Ok(());
            }
            Err(h_retry) => {
                let c = m.core_mut();
                c.stats.rejected_steps += 1;
                c.h = h_retry;
            }
        }
    }
}

/// One step to exactly `t_next` without error control (a replay, see
/// [`super::Stepper::step_exact`]).
pub(super) fn step_exact<M: Rosenbrock>(
    m: &mut M,
    sys: &dyn OdeSystem,
    t_next: f64,
) -> Result<(), SolverError> {
    let t = m.core().t;
    let h = t_next - t;
    if h <= 1e-14 * t.abs().max(1.0) {
        return Err(SolverError::StepTooSmall { t, h });
    }
    m.core_mut().prepare(sys);
    m.stages(sys, h, t_next)?;
    if !m.core().arg.iter().all(|v| v.is_finite()) {
        return Err(SolverError::ReplayFailed { t, h });
    }
    m.accept(t_next);
    Ok(())
}

/// The time of a stage at `t + c·h` of a step ending at `t_new`: for the
/// stages at the step's end (c = 1) the last time before `t_new`, so that
/// the step sees the drive from inside the step (its limit from the left).
///
/// Why: the steps end at the drive's corners ([`crate::run::Stops`]), and
/// a signal gives its derivative from the right at a corner (what the next
/// step steps into). A linear column height that ends its change with the
/// run (the reference scenario) has ḣ = 0 at t = t_end itself, so the layer
/// mass rate ṁ jumped in the last two stages of every attempt to reach
/// t_end: each attempt was rejected and the step halved, 23 extra steps and
/// 12 rejections at the end of the 14 s reference run (471 steps, 35
/// rejected). One ulp earlier the signals' values are the same to rounding
/// and their derivatives the step's own. The step after a corner starts
/// from `f(t_new)` at the corner itself (from the right), as before.
#[inline]
pub(super) fn stage_time(t: f64, h: f64, c: f64, t_new: f64) -> f64 {
    if c == 1.0 {
        t_new.next_down().max(t)
    } else {
        t + c * h
    }
}

/// Gustafsson's predictive step-size controller, as in Hairer's `rodas.f`,
/// shared by the Rosenbrock methods (their estimates differ only in order:
/// `exponent` = 1/(q + 1) for an order-q estimate).
#[derive(Debug, Clone)]
pub(super) struct Gustafsson {
    exponent: f64,
    h_old: f64,
    err_old: f64,
    first: bool,
    rejected_last: bool,
}

impl Gustafsson {
    pub(super) fn new(exponent: f64) -> Self {
        Gustafsson {
            exponent,
            h_old: 0.0,
            err_old: 1.0,
            first: true,
            rejected_last: false,
        }
    }

    /// The verdict on an attempt of step `h` with error norm `err`:
    /// `Ok(next step)` when accepted (`err` ≤ 1), `Err(step to retry with)`.
    pub(super) fn judge(&mut self, err: f64, h: f64) -> Result<f64, f64> {
        let mut fac = (err.powf(self.exponent) / 0.9).clamp(1.0 / 6.0, 5.0);
        if err > 1.0 {
            self.rejected_last = true;
            return Err(h / fac);
        }
        if !self.first {
            let pred = ((self.h_old / h) * (err * err / self.err_old).powf(self.exponent) / 0.9)
                .clamp(1.0 / 6.0, 5.0);
            fac = fac.max(pred);
        }
        let mut h_new = h / fac;
        if self.rejected_last {
            h_new = h_new.min(h);
        }
        self.first = false;
        self.h_old = h;
        self.err_old = err.max(1e-2);
        self.rejected_last = false;
        Ok(h_new)
    }
}
