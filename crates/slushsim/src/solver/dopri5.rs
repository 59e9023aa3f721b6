//! Adaptive Dormand–Prince 5(4) with the 4th-order dense output of Hairer's
//! DOPRI5 (Hairer, Nørsett & Wanner, Solving ODEs I, II.5 and II.6).
//!
//! FSAL: the last stage is `f(t+h, y_{n+1})`, reused as the next first stage.
//! Explicit, so on a stiff stick contact its steps are bounded by stability
//! (≈ 3.3/|λ|) and it is the right tool only for non-stiff scenarios.

use super::{OdeSystem, SolverError, SolverOptions, Stats, Stepper, step_factor};

/// Nodes c_i.
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Stage matrix A (strictly lower triangular).
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (= the last row of A, FSAL).
pub const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// 4th-order embedded weights.
pub const B_HAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];
/// Dense-output coefficients d_i of DOPRI5's continuous extension.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Dormand–Prince 5(4).
pub struct Dopri5 {
    rtol: f64,
    atol: f64,
    h: f64,
    h_max: f64,
    max_steps: u64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    y_new: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    err: Vec<f64>,
    /// Dense output: y0, y1 − y0, and the three correction vectors.
    cont: [Vec<f64>; 5],
    stats: Stats,
}

impl Dopri5 {
    /// A stepper for `sys` from `y0` at `t0` with the tolerances and step limits of `opts`.
    pub fn new(sys: &dyn OdeSystem, t0: f64, y0: &[f64], opts: &SolverOptions) -> Self {
        let n = y0.len();
        let z = || vec![0.0; n];
        let mut k = [z(), z(), z(), z(), z(), z(), z()];
        sys.rhs(t0, y0, &mut k[0]);
        Dopri5 {
            rtol: opts.rtol(),
            atol: opts.atol(),
            h: opts.initial_step,
            h_max: opts.max_step,
            max_steps: opts.max_steps,
            t: t0,
            t_prev: t0,
            y: y0.to_vec(),
            y_new: z(),
            k,
            tmp: z(),
            err: z(),
            cont: [y0.to_vec(), z(), z(), z(), z()],
            stats: Stats {
                rhs_evals: 1,
                ..Stats::default()
            },
        }
    }
}

impl Stepper for Dopri5 {
    fn name(&self) -> &'static str {
        "dopri5"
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
        let n = self.y.len();
        loop {
            if self.stats.steps + self.stats.rejected_steps >= self.max_steps {
                return Err(SolverError::TooManySteps {
                    t: self.t,
                    steps: self.stats.steps,
                    hint: "the problem is probably stiff: use solver.method = \"rodas4\"",
                });
            }
            let (h, last) = super::next_step(self.t, self.h, self.h_max, t_end)?;
            for s in 1..7 {
                for i in 0..n {
                    let mut acc = 0.0;
                    for (j, a) in A[s].iter().enumerate().take(s) {
                        acc += a * self.k[j][i];
                    }
                    self.tmp[i] = self.y[i] + h * acc;
                }
                let (head, tail) = self.k.split_at_mut(s);
                let _ = head;
                sys.rhs(self.t + C[s] * h, &self.tmp, &mut tail[0]);
            }
            self.stats.rhs_evals += 6;
            // stage 7 was evaluated at y_{n+1} (row 7 of A = B)
            self.y_new.copy_from_slice(&self.tmp);
            for i in 0..n {
                let mut e = 0.0;
                for s in 0..7 {
                    e += (B[s] - B_HAT[s]) * self.k[s][i];
                }
                self.err[i] = h * e;
            }
            let err = sys.error_norm(&self.err, &self.y, &self.y_new, self.rtol, self.atol);
            if err <= 1.0 {
                for i in 0..n {
                    let y0 = self.y[i];
                    let y1 = self.y_new[i];
                    let dy = y1 - y0;
                    let bspl = h * self.k[0][i] - dy;
                    self.cont[0][i] = y0;
                    self.cont[1][i] = dy;
                    self.cont[2][i] = bspl;
                    self.cont[3][i] = dy - h * self.k[6][i] - bspl;
                    let mut d = 0.0;
                    for s in 0..7 {
                        d += D[s] * self.k[s][i];
                    }
                    self.cont[4][i] = h * d;
                }
                self.t_prev = self.t;
                self.t = if last { t_end } else { self.t + h };
                self.y.copy_from_slice(&self.y_new);
                let (first, rest) = self.k.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
                self.stats.steps += 1;
                self.h = h * step_factor(err, 5.0, 0.2, 10.0);
                return Ok(());
            }
            self.stats.rejected_steps += 1;
            self.h = h * step_factor(err, 5.0, 0.1, 1.0);
        }
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        for i in 0..out.len() {
            let c = &self.cont;
            out[i] = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * c[4][i])));
        }
    }
}
