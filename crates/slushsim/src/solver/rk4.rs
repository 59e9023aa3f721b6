//! Classical fixed-step Runge–Kutta 4 (the paper's integrator, Δt = 1e-5 s).
//!
//! On the stiff contact it is bounded by stability, not accuracy: its real
//! stability interval is `h·|λ| < 2.785`. Two checks stop it with
//! [`SolverError::Diverged`], naming the time, the step and the limit
//! `2.785/ρ(J)`, so that neither NaN nor a spurious result reaches the output:
//!
//! - at the start and every [`CHECK_EVERY`] steps, the spectral radius of the
//!   Jacobian at the current state. This check matters most: on the reference
//!   run the paper's Δt = 1e-5 s does not overflow, because the saturating
//!   `tanh` of the friction law bounds the unstable stick mode, and RK4 then
//!   *chatters* (Δv jumps across ±ε_v every step; measured here: 0.9 % energy
//!   residual and a force-coefficient peak at the wrong time). A chattering
//!   state looks benign to a Jacobian check, which is why the check runs from
//!   the first step on, before the instability can grow;
//! - after every step, non-finite or runaway values (growth by 1e6).
//!
//! Dense output: the cubic Hermite interpolant through `(y_n, f_n, y_{n+1},
//! f_{n+1})`, third order; `f_{n+1}` is the next step's first stage, so it
//! costs nothing.

use super::{OdeSystem, SolverError, Stats, Stepper};

/// Butcher tableau of classical RK4: `(A, b, c)`. [`Rk4::step`] evaluates
/// exactly these stages, so the tableau's identities tested in
/// `solver::testprobs` are those of the integrator that runs.
pub const TABLEAU: ([[f64; 4]; 4], [f64; 4], [f64; 4]) = (
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    [0.0, 0.5, 0.5, 1.0],
);

/// Where RK4's stability region meets the negative real axis, `h·λ = −2.785`.
pub const STABILITY_INTERVAL: f64 = 2.785_293_563;

/// Steps between stability checks (a check costs about one step's work per
/// 100 steps at this spacing).
pub const CHECK_EVERY: u64 = 256;

/// Fixed-step RK4.
pub struct Rk4 {
    dt: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f: Vec<f64>,
    f_prev: Vec<f64>,
    /// Stage derivatives k_1..k_4 (k_1 = f(t_n, y_n)).
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    /// Largest |y_i| at the start, for the runaway test.
    scale: f64,
    good_t: f64,
    good_y: Vec<f64>,
    stats: Stats,
}

impl Rk4 {
    /// A stepper for `sys` from `y0` at `t0` with the fixed step `dt` \[s\].
    pub fn new(sys: &dyn OdeSystem, t0: f64, y0: &[f64], dt: f64) -> Self {
        let n = y0.len();
        let mut f = vec![0.0; n];
        sys.rhs(t0, y0, &mut f);
        let scale = y0.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        Rk4 {
            dt,
            t: t0,
            t_prev: t0,
            y: y0.to_vec(),
            y_prev: y0.to_vec(),
            f_prev: f.clone(),
            f,
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
            scale,
            good_t: t0,
            good_y: y0.to_vec(),
            stats: Stats {
                rhs_evals: 1,
                ..Stats::default()
            },
        }
    }

    fn diverged(&self, sys: &dyn OdeSystem, cause: &'static str) -> SolverError {
        // the state at a bad step is already garbage; the last check (at most
        // CHECK_EVERY steps back) still shows the dynamics that went unstable
        let radius = sys.spectral_radius(self.good_t, &self.good_y);
        SolverError::Diverged {
            t: if cause == RUNAWAY {
                self.t_prev
            } else {
                self.good_t
            },
            dt: self.dt,
            limit: STABILITY_INTERVAL / radius,
            radius,
            cause,
        }
    }
}

pub(super) const RUNAWAY: &str = "the solution ran away to non-finite or huge values";
pub(super) const OVER_LIMIT: &str = "the step exceeds the linear stability limit at this state";

impl Stepper for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }
    fn t(&self) -> f64 {
        self.t
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn y(&self) -> &[f64] {
        &self.y
    }
    fn stats(&self) -> Stats {
        self.stats
    }

    fn step(&mut self, sys: &dyn OdeSystem, t_end: f64) -> Result<(), SolverError> {
        // last step shortened to land on t_end; a sliver below 1e-9·dt is merged
        let mut h = self.dt;
        if self.t + h > t_end - 1e-9 * self.dt {
            h = t_end - self.t;
        }
        let n = self.y.len();
        let t = self.t;
        if self.stats.steps.is_multiple_of(CHECK_EVERY) {
            self.good_t = t;
            self.good_y.copy_from_slice(&self.y);
            let radius = sys.spectral_radius(t, &self.y);
            if self.dt * radius > STABILITY_INTERVAL {
                return Err(self.diverged(sys, OVER_LIMIT));
            }
        }
        self.y_prev.copy_from_slice(&self.y);
        self.f_prev.copy_from_slice(&self.f);
        let (a, b, c) = TABLEAU;
        // k_1 = f(t_n, y_n) is the previous step's last evaluation
        self.k[0].copy_from_slice(&self.f_prev);
        for st in 1..4 {
            for i in 0..n {
                let mut acc = 0.0;
                for j in 0..st {
                    if a[st][j] != 0.0 {
                        acc += a[st][j] * self.k[j][i];
                    }
                }
                self.tmp[i] = self.y_prev[i] + h * acc;
            }
            let (_, rest) = self.k.split_at_mut(st);
            sys.rhs(t + c[st] * h, &self.tmp, &mut rest[0]);
        }
        let mut sane = true;
        for i in 0..n {
            let incr: f64 = (0..4).map(|st| b[st] * self.k[st][i]).sum();
            let v = self.y_prev[i] + h * incr;
            // a stable run stays within a few times its initial scale plus the
            // drift of the displacements; growth by 1e6 is an instability
            sane &= v.is_finite() && v.abs() < 1e6 * self.scale * (1.0 + t);
            self.y[i] = v;
        }
        self.t_prev = t;
        self.t = if h == self.dt { t + h } else { t_end };
        if sane {
            sys.rhs(self.t, &self.y, &mut self.f);
            sane = self.f.iter().all(|v| v.is_finite());
        }
        self.stats.rhs_evals += 4;
        if !sane {
            // report the state before the bad step, never the bad one
            self.y.copy_from_slice(&self.y_prev);
            self.t = self.t_prev;
            return Err(self.diverged(sys, RUNAWAY));
        }
        self.stats.steps += 1;
        Ok(())
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        for i in 0..out.len() {
            out[i] = h00 * self.y_prev[i]
                + h10 * h * self.f_prev[i]
                + h01 * self.y[i]
                + h11 * h * self.f[i];
        }
    }
}
