//! Rodas5P: the stiffly accurate, L-stable Rosenbrock method of order 5 with
//! 8 stages, an embedded order-4 estimate and a 4th-order dense output
//! (Steinebach 2023), in the structure of [`super::Rodas4`].
//!
//! Each stage solves a linear system with the same matrix
//! `M = I/(γh) − J` (γ = 0.21193756319429014, `J` the analytic Jacobian at
//! the step start), factored once per step (banded LU):
//!
//! ```text
//! M k_i = f(t + c_i h, y + Σ_j a_ij k_j) + h d_i ∂f/∂t + (Σ_j c_ij k_j)/h
//! ```
//!
//! with `y_{n+1} = y + Σ_j a_8j k_j + k_8` (stiffly accurate: the result is
//! the last stage's argument plus its solve) and the error estimate `k_8`,
//! the difference to the embedded order-4 solution `y + Σ_j a_8j k_j` (which
//! is itself stage 8's argument, stiffly accurate at order 4). The dense
//! output (docs/model.md §14):
//!
//! ```text
//! y(θ) = (1−θ) y_n + θ (y_{n+1} + (1−θ)(h_1 + θ (h_2 + θ h_3))),  h_r = Σ_i H_ri k_i
//! ```
//!
//! Sign convention: OrdinaryDiffEq.jl forms `W = J − I/(γh)` and solves
//! `W k = −(f + h d ∂f/∂t + Σ c_ij k_j / h)`; with `M = −W` that is the
//! system above, so its `A`, `C`, `c`, `d` and `H` carry over unchanged.
//! `∂f/∂t` is one forward difference in `t` at the step start, as in
//! RODAS4; the three stages at c = 1 see the drive from inside the step
//! (`solver::rosenbrock::stage_time`).
//!
//! Per step: one Jacobian, one LU, 8 solves, 7 stage right-hand sides per
//! attempt, one for `∂f/∂t` and one with the Jacobian at the step start
//! (RODAS4: 6 solves, 5 + 2; inside a run both take f at the start from
//! the observation of the last step's end, [`super::Stepper::start_from`]).
//! The step controller is Gustafsson's predictive one of RODAS4 with the
//! exponent 1/5 of an order-4 estimate.
//!
//! ## References
//! - Steinebach G. Construction of Rosenbrock–Wanner method Rodas5P and
//!   numerical benchmarks within the Julia Differential Equations package.
//!   BIT Numerical Mathematics 63, 27 (2023).
//! - Coefficients: OrdinaryDiffEq.jl,
//!   `lib/OrdinaryDiffEqRosenbrock/src/rosenbrock_tableaus.jl`
//!   (`RODAS5PA`, `RODAS5PC`, `RODAS5Pc`, `RODAS5Pd`, `RODAS5PH`, γ of
//!   `Rodas5PTableau`; commit b211787f7), digits as printed there; the
//!   stage loop of `rosenbrock_perform_step.jl` and the interpolant of
//!   `rosenbrock_interpolants.jl` (`interp_order == 3`).

use super::rosenbrock::{self, Core, Rosenbrock, stage_time};
use super::{OdeSystem, SolverError, SolverOptions, StartFill, Stats, Stepper};

/// Number of stages.
pub const STAGES: usize = 8;
/// γ, the diagonal of the method.
pub const GAMMA: f64 = 0.21193756319429014;
/// Stage times c_i.
pub const C: [f64; STAGES] = [
    0.0,
    0.6358126895828704,
    0.4095798393397535,
    0.9769306725060716,
    0.4288403609558664,
    1.0,
    1.0,
    1.0,
];
/// Coefficients d_i of `h ∂f/∂t` (sums of the γ_ij row).
pub const D: [f64; STAGES] = [
    0.21193756319429014,
    -0.42387512638858027,
    -0.3384627126235924,
    1.8046452872882734,
    2.325825639765069,
    0.0,
    0.0,
    0.0,
];
/// Stage arguments a_ij (transformed form); row 7 is row 6 plus `k_6`,
/// row 8 row 7 plus `k_7`.
pub const A: [[f64; STAGES - 1]; STAGES] = [
    [0.0; 7],
    [3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        2.849394379747939,
        0.45842242204463923,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -6.954028509809101,
        2.489845061869568,
        -10.358996098473584,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.8029986275628964,
        0.5072464736228206,
        -0.3988312541770524,
        -0.04721187230404641,
        0.0,
        0.0,
        0.0,
    ],
    [
        -7.502846399306121,
        2.561846144803919,
        -11.627539656261098,
        -0.18268767659942256,
        0.030198172008377946,
        0.0,
        0.0,
    ],
    [
        -7.502846399306121,
        2.561846144803919,
        -11.627539656261098,
        -0.18268767659942256,
        0.030198172008377946,
        1.0,
        0.0,
    ],
    [
        -7.502846399306121,
        2.561846144803919,
        -11.627539656261098,
        -0.18268767659942256,
        0.030198172008377946,
        1.0,
        1.0,
    ],
];
/// Stage couplings c_ij (transformed form).
pub const CC: [[f64; STAGES - 1]; STAGES] = [
    [0.0; 7],
    [-14.155112264123755, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        -17.97296035885952,
        -2.859693295451294,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        147.12150275711716,
        -1.41221402718213,
        71.68940251302358,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        165.43517024871676,
        -0.4592823456491126,
        42.90938336958603,
        -5.961986721573306,
        0.0,
        0.0,
        0.0,
    ],
    [
        24.854864614690072,
        -3.0009227002832186,
        47.4931110020768,
        5.5814197821558125,
        -0.6610691825249471,
        0.0,
        0.0,
    ],
    [
        30.91273214028599,
        -3.1208243349937974,
        77.79954646070892,
        34.28646028294783,
        -19.097331116725623,
        -28.087943162872662,
        0.0,
    ],
    [
        37.80277123390563,
        -3.2571969029072276,
        112.26918849496327,
        66.9347231244047,
        -40.06618937091002,
        -54.66780262877968,
        -9.48861652309627,
    ],
];
/// Dense output: `h_r = Σ_i H[r][i] k_i` in
/// `y(θ) = (1−θ) y_n + θ (y_{n+1} + (1−θ)(h_1 + θ (h_2 + θ h_3)))`.
pub const H: [[f64; STAGES]; 3] = [
    [
        25.948786856663858,
        -2.5579724845846235,
        10.433815404888879,
        -2.3679251022685204,
        0.524948541321073,
        1.1241088310450404,
        0.4272876194431874,
        -0.17202221070155493,
    ],
    [
        -9.91568850695171,
        -0.9689944594115154,
        3.0438037242978453,
        -24.495224566215796,
        20.176138334709044,
        15.98066361424651,
        -6.789040303419874,
        -6.710236069923372,
    ],
    [
        11.419903575922262,
        2.8879645146136994,
        72.92137995996029,
        80.12511834622643,
        -52.072871366152654,
        -59.78993625266729,
        -0.15582684282751913,
        4.883087185713722,
    ],
];

/// Rosenbrock Rodas5P, order 5(4).
pub struct Rodas5P {
    core: Core,
    k: [Vec<f64>; STAGES],
    cont: [Vec<f64>; 3],
}

impl Rodas5P {
    /// A stepper for `sys` from `y0` at `t0` with the tolerances and step limits of `opts`.
    pub fn new(sys: &dyn OdeSystem, t0: f64, y0: &[f64], opts: &SolverOptions) -> Self {
        let z = || vec![0.0; y0.len()];
        Rodas5P {
            // the order-4 estimate: exponent 1/5
            core: Core::new(sys, t0, y0, opts, 0.2),
            k: std::array::from_fn(|_| z()),
            cont: [z(), z(), z()],
        }
    }
}

impl Rosenbrock for Rodas5P {
    fn core(&self) -> &Core {
        &self.core
    }
    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    /// The eight stages; leaves `y + Σ… + k_8` in `arg`, `k_8` in `k[7]`.
    fn stages(&mut self, sys: &dyn OdeSystem, h: f64, t_new: f64) -> Result<(), SolverError> {
        let c = &mut self.core;
        c.factor(GAMMA, h)?;
        for s in 0..STAGES {
            // stage argument and right-hand side; k_s holds Σ_j c_sj k_j
            // first, then the stage's right-hand side
            let time = if s == 0 {
                self.k[0].fill(0.0);
                None
            } else {
                let (y, arg, k) = (&c.y, &mut c.arg, &mut self.k);
                match s {
                    1 => combine::<1>(y, k, arg),
                    2 => combine::<2>(y, k, arg),
                    3 => combine::<3>(y, k, arg),
                    4 => combine::<4>(y, k, arg),
                    5 => combine::<5>(y, k, arg),
                    6 => combine::<6>(y, k, arg),
                    _ => combine::<7>(y, k, arg),
                }
                Some(stage_time(c.t, h, C[s], t_new))
            };
            c.solve_stage(sys, time, h, h * D[s], &mut self.k[s]);
        }
        for (a, k) in c.arg.iter_mut().zip(&self.k[STAGES - 1]) {
            *a += k;
        }
        Ok(())
    }

    fn estimate(&self) -> &[f64] {
        &self.k[STAGES - 1]
    }

    /// The dense output's coefficients, then the state to `arg` at `t_new`.
    fn accept(&mut self, t_new: f64) {
        let n = self.core.y.len();
        let [c1, c2, c3] = &mut self.cont;
        let (c1, c2, c3) = (&mut c1[..n], &mut c2[..n], &mut c3[..n]);
        let k: [&[f64]; STAGES] = std::array::from_fn(|j| &self.k[j][..n]);
        for i in 0..n {
            let (mut x1, mut x2, mut x3) = (0.0, 0.0, 0.0);
            for j in 0..STAGES {
                x1 += H[0][j] * k[j][i];
                x2 += H[1][j] * k[j][i];
                x3 += H[2][j] * k[j][i];
            }
            c1[i] = x1;
            c2[i] = x2;
            c3[i] = x3;
        }
        self.core.advance(t_new);
    }
}

/// The stage-`S` argument `arg = y + Σ_{j<S} a_Sj k_j` and the known part
/// `k_S = Σ_{j<S} c_Sj k_j` of its right-hand side, in one pass over the
/// unknowns with the stage count fixed at compile time (as RODAS4's).
#[inline(always)]
fn combine<const S: usize>(y: &[f64], k: &mut [Vec<f64>; STAGES], arg: &mut [f64]) {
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

impl Stepper for Rodas5P {
    fn name(&self) -> &'static str {
        "rodas5p"
    }
    fn t(&self) -> f64 {
        self.core.t
    }
    fn t_prev(&self) -> f64 {
        self.core.t_prev
    }
    fn y(&self) -> &[f64] {
        &self.core.y
    }
    fn stats(&self) -> Stats {
        self.core.stats
    }
    fn step(&mut self, sys: &dyn OdeSystem, t_end: f64) -> Result<(), SolverError> {
        rosenbrock::step(self, sys, t_end)
    }
    fn step_exact(&mut self, sys: &dyn OdeSystem, t_next: f64) -> Result<(), SolverError> {
        rosenbrock::step_exact(self, sys, t_next)
    }
    fn start_from(&mut self, fill: &mut StartFill<'_>) -> bool {
        self.core.start_from(fill)
    }
    fn dense(&self, t: f64, out: &mut [f64]) {
        let c = &self.core;
        let [c1, c2, c3] = &self.cont;
        c.dense_with(t, out, |s, s1, out| {
            for (i, o) in out.iter_mut().enumerate() {
                *o = c.y_prev[i] * s1 + s * (c.y[i] + s1 * (c1[i] + s * (c2[i] + s * c3[i])));
            }
        });
    }
}
