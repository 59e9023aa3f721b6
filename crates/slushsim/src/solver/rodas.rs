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

use super::rosenbrock::{self, Core, Rosenbrock, stage_time};
use super::{OdeSystem, SolverError, SolverOptions, StartFill, Stats, Stepper};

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
    core: Core,
    k: [Vec<f64>; 6],
    cont: [Vec<f64>; 2],
}

impl Rodas4 {
    /// A stepper for `sys` from `y0` at `t0` with the tolerances and step limits of `opts`.
    pub fn new(sys: &dyn OdeSystem, t0: f64, y0: &[f64], opts: &SolverOptions) -> Self {
        let z = || vec![0.0; y0.len()];
        Rodas4 {
            // the order-3 estimate: exponent 1/4
            core: Core::new(sys, t0, y0, opts, 0.25),
            k: std::array::from_fn(|_| z()),
            cont: [z(), z()],
        }
    }
}

impl Rosenbrock for Rodas4 {
    fn core(&self) -> &Core {
        &self.core
    }
    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    /// The six stages; leaves `y + Σ… + k_6` in `arg`, `k_6` in `k[5]`.
    fn stages(&mut self, sys: &dyn OdeSystem, h: f64, t_new: f64) -> Result<(), SolverError> {
        let c = &mut self.core;
        c.factor(GAMMA, h)?;
        for s in 0..6 {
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
                    _ => combine::<5>(y, k, arg),
                }
                Some(stage_time(c.t, h, C[s], t_new))
            };
            c.solve_stage(sys, time, h, h * D[s], &mut self.k[s]);
        }
        for (a, k) in c.arg.iter_mut().zip(&self.k[5]) {
            *a += k;
        }
        Ok(())
    }

    fn estimate(&self) -> &[f64] {
        &self.k[5]
    }

    /// The dense output's coefficients, then the state to `arg` at `t_new`.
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
        self.core.advance(t_new);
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

impl Stepper for Rodas4 {
    fn name(&self) -> &'static str {
        "rodas4"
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
        let [c2, c3] = &self.cont;
        c.dense_with(t, out, |s, s1, out| {
            for ((((o, yp), y), c2), c3) in out.iter_mut().zip(&c.y_prev).zip(&c.y).zip(c2).zip(c3)
            {
                *o = yp * s1 + s * (y + s1 * (c2 + s * c3));
            }
        });
    }
}
