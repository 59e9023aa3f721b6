//! RODAS: the stiffly accurate, L-stable Rosenbrock method of order 4 with an
//! embedded order-3 estimate and a 3rd-order dense output (Hairer & Wanner,
//! Solving ODEs II, IV.7; coefficients of their `rodas.f`, METH = 1).
//!
//! Each stage solves a linear system with the same matrix
//! `M = I/(γh) − J` (γ = 1/4, `J` the analytic Jacobian at the step start):
//!
//! ```text
//! M k_i = f(t + c_i h, y + Σ_j a_ij k_j) + h d_i ∂f/∂t + (Σ_j c_ij k_j)/h
//! ```
//!
//! with `y_{n+1} = y + Σ a_6j k_j + k_6` and the error estimate `k_6`.
//!
//! Why a hand-written Rosenbrock method and not a crate: the Jacobian is
//! small and tridiagonal (11 unknowns in the reference run), so one banded LU
//! and six O(N) back-substitutions per step cost less than the Newton
//! iterations of BDF, there is no convergence failure to handle in the stiff
//! stick phase, and L-stability damps the ≈ −2e7 1/s contact mode in one step
//! whatever the step size. Measured (`cargo bench --bench diffsol --features
//! compare-diffsol`): to reach the 1e-6 target in the layer velocities,
//! diffsol 0.19's BDF needs rtol 1e-8 and 3.59 ms (3579 steps, error 2.4e-7;
//! at rtol 1e-6 it takes 0.85 ms but misses the target with 2.3e-5), this
//! RODAS 0.88 ms (465 steps, error 1.3e-7).
//! `∂f/∂t` comes from one forward difference in `t` (the drive signals are
//! piecewise smooth; the difference is taken on the side of the step).

use super::linalg::{lu_factor_banded, lu_solve_banded};
use super::{OdeSystem, SolverError, SolverOptions, Stats, Stepper};

/// γ, the diagonal of the method.
pub const GAMMA: f64 = 0.25;
/// Stage times c_i.
pub const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// Coefficients d_i of `h ∂f/∂t` (sums of the γ_ij row).
pub const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23, 0.0, 0.0];
/// Stage arguments a_ij (transformed form); row 6 is row 5 plus `k_5`.
pub const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [
        0.946_678_528_081_582_6,
        0.255_701_169_898_328_4,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
        0.0,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        1.0,
    ],
];
/// Stage couplings c_ij (transformed form).
pub const CC: [[f64; 5]; 6] = [
    [0.0; 5],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [
        -2.430_093_356_833_875,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -9.594_562_251_023_355,
        -20.470_286_148_096_16,
        0.0,
        0.0,
    ],
    [
        7.496_443_313_967_647,
        -10.246_804_314_643_52,
        -33.999_903_528_199_05,
        11.708_908_932_061_6,
        0.0,
    ],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];
/// Dense output: `y(θ) = (1−θ) y_n + θ (y_{n+1} + (1−θ)(Σ D2_j k_j + θ Σ D3_j k_j))`.
const D2: [f64; 5] = [
    10.126_235_083_445_86,
    -7.487_995_877_610_167,
    -34.800_918_615_557_47,
    -7.992_771_707_568_823,
    1.025_137_723_295_662,
];
const D3: [f64; 5] = [
    -0.676_280_339_280_125_3,
    6.087_714_651_680_015,
    16.430_843_208_924_78,
    24.767_225_114_183_86,
    -6.594_389_125_716_872,
];

/// Rosenbrock RODAS 4(3).
pub struct Rodas4 {
    rtol: f64,
    atol: f64,
    h: f64,
    h_max: f64,
    max_steps: u64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f0: Vec<f64>,
    ft: Vec<f64>,
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// Sub- and super-diagonals of the Jacobian (dense: n − 1 each).
    band: (usize, usize),
    k: [Vec<f64>; 6],
    arg: Vec<f64>,
    fx: Vec<f64>,
    cont: [Vec<f64>; 2],
    /// `f0` and `jac` hold f and ∂f/∂y at `(t, y)`, handed in by
    /// [`Stepper::start_from`]: the next step does not evaluate them.
    started: bool,
    /// Gustafsson's predictive controller.
    control: Gustafsson,
    stats: Stats,
}

impl Rodas4 {
    /// A stepper for `sys` from `y0` at `t0` with the tolerances and step limits of `opts`.
    pub fn new(sys: &dyn OdeSystem, t0: f64, y0: &[f64], opts: &SolverOptions) -> Self {
        let n = y0.len();
        let z = || vec![0.0; n];
        Rodas4 {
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
            k: [z(), z(), z(), z(), z(), z()],
            arg: z(),
            fx: z(),
            cont: [z(), z()],
            started: false,
            control: Gustafsson::new(0.25),
            stats: Stats::default(),
        }
    }

    /// The six stages for step `h` ending at `t_new` (= t + h, or the stop
    /// it was shortened to); leaves `y + Σ… + k_6` in `arg`, `k_6` in `k[5]`.
    fn stages(&mut self, sys: &dyn OdeSystem, h: f64, t_new: f64) -> Result<(), SolverError> {
        let n = self.y.len();
        let inv = 1.0 / (GAMMA * h);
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
        for s in 0..6 {
            // stage argument and right-hand side; k_s holds Σ_j c_sj k_j
            // first, then the stage's right-hand side
            if s == 0 {
                self.fx.copy_from_slice(&self.f0);
                self.k[0].fill(0.0);
            } else {
                let (y, arg, k) = (&self.y, &mut self.arg, &mut self.k);
                match s {
                    1 => combine::<1>(y, k, arg),
                    2 => combine::<2>(y, k, arg),
                    3 => combine::<3>(y, k, arg),
                    4 => combine::<4>(y, k, arg),
                    _ => combine::<5>(y, k, arg),
                }
                sys.rhs(stage_time(self.t, h, C[s], t_new), &self.arg, &mut self.fx);
                self.stats.rhs_evals += 1;
            }
            let ks = &mut self.k[s];
            let hd = h * D[s];
            for ((x, f), ft) in ks.iter_mut().zip(&self.fx).zip(&self.ft) {
                *x = f + hd * ft + *x / h;
            }
            lu_solve_banded(&self.lu, n, kl, ku, &self.piv, ks);
        }
        for (a, k) in self.arg.iter_mut().zip(&self.k[5]) {
            *a += k;
        }
        Ok(())
    }
}

/// The stage-`S` argument `arg = y + Σ_{j<S} a_Sj k_j` and the known part
/// `k_S = Σ_{j<S} c_Sj k_j` of its right-hand side, in one pass over the
/// unknowns with the stage count fixed at compile time: the sums run over j
/// inside each component i in the order of the formulas, the same
/// operations as one vector pass per term (so the same bits), without the
/// 2·S passes over whole vectors that were a tenth of a solve.
#[inline(always)]
fn combine<const S: usize>(y: &[f64], k: &mut [Vec<f64>; 6], arg: &mut [f64]) {
    let n = y.len();
    let (done, rest) = k.split_at_mut(S);
    let ks = &mut rest[0][..n];
    let arg = &mut arg[..n];
    let done: [&[f64]; S] = std::array::from_fn(|j| &done[j][..n]);
    let (a, c) = (&A[S], &CC[S]);
    for i in 0..n {
        let mut x = y[i];
        let mut z = 0.0;
        for j in 0..S {
            x += a[j] * done[j][i];
            z += c[j] * done[j][i];
        }
        arg[i] = x;
        ks[i] = z;
    }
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

impl Rodas4 {
    /// The Jacobian and `∂f/∂t` (a forward difference) at the step start.
    fn prepare(&mut self, sys: &dyn OdeSystem) {
        let n = self.y.len();
        // f(t, y) and the Jacobian in one evaluation of the model (the
        // stage 1 right-hand side; computed here, not at the last step's
        // end, so a run's last step computes none it does not use)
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

    /// Moves the state to the stage result in `arg` at `t_new`, with the
    /// dense output of the step.
    fn accept(&mut self, t_new: f64) {
        let [c2, c3] = &mut self.cont;
        c2.fill(0.0);
        c3.fill(0.0);
        for j in 0..5 {
            let (a, b) = (D2[j], D3[j]);
            for ((x2, x3), k) in c2.iter_mut().zip(c3.iter_mut()).zip(&self.k[j]) {
                *x2 += a * k;
                *x3 += b * k;
            }
        }
        self.y_prev.copy_from_slice(&self.y);
        self.y.copy_from_slice(&self.arg);
        self.t_prev = self.t;
        self.t = t_new;
        self.stats.steps += 1;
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

impl Stepper for Rodas4 {
    fn name(&self) -> &'static str {
        "rodas4"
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
        self.prepare(sys);
        loop {
            if self.stats.steps + self.stats.rejected_steps >= self.max_steps {
                return Err(SolverError::TooManySteps {
                    t: self.t,
                    steps: self.stats.steps,
                    hint: "loosen rtol/atol or check the scenario",
                });
            }
            let mut h = self.h.min(self.h_max);
            let last = self.t + h >= t_end - 1e-12 * h;
            if last {
                h = t_end - self.t;
            }
            if h <= 1e-14 * self.t.abs().max(1.0) {
                return Err(SolverError::StepTooSmall { t: self.t, h });
            }
            let t_new = if last { t_end } else { self.t + h };
            self.stages(sys, h, t_new)?;
            let err = sys.error_norm(&self.k[5], &self.y, &self.arg, self.rtol, self.atol);
            // Gustafsson's predictive controller, as in Hairer's rodas.f
            match self.control.judge(err, h) {
                Ok(h_new) => {
                    self.accept(t_new);
                    if !last {
                        self.h = h_new;
                    }
                    return Ok(());
                }
                Err(h_retry) => {
                    self.stats.rejected_steps += 1;
                    self.h = h_retry;
                }
            }
        }
    }

    fn step_exact(&mut self, sys: &dyn OdeSystem, t_next: f64) -> Result<(), SolverError> {
        let h = t_next - self.t;
        if h <= 1e-14 * self.t.abs().max(1.0) {
            return Err(SolverError::StepTooSmall { t: self.t, h });
        }
        self.prepare(sys);
        self.stages(sys, h, t_next)?;
        if !self.arg.iter().all(|v| v.is_finite()) {
            return Err(SolverError::ReplayFailed { t: self.t, h });
        }
        self.accept(t_next);
        Ok(())
    }

    fn start_from(&mut self, fill: &mut dyn FnMut(f64, &[f64], &mut [f64], &mut [f64])) -> bool {
        fill(self.t, &self.y, &mut self.f0, &mut self.jac);
        self.stats.jacobian_evals += 1;
        self.stats.rhs_evals += 1;
        self.started = true;
        true
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        let [c2, c3] = &self.cont;
        for ((((o, yp), y), c2), c3) in out
            .iter_mut()
            .zip(&self.y_prev)
            .zip(&self.y)
            .zip(c2)
            .zip(c3)
        {
            *o = yp * s1 + s * (y + s1 * (c2 + s * c3));
        }
    }
}
