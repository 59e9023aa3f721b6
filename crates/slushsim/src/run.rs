//! The run driver: integrates the model from 0 to `duration`, integrates the
//! heat and energy quadratures along every accepted step, and hands a sample
//! to the observer at every output time (docs/model.md §8, 9, 14).
//!
//! Quadrature: on each accepted step `[a, b]` the integrands (heat flow of each
//! layer, budget powers, `V_T`) are evaluated at the three Gauss–Legendre
//! nodes on the step's dense output and summed with the Gauss weights (exact
//! for polynomials of degree 5). At an output time inside the step the partial
//! integral uses the quadratic through the same three node values, integrated
//! exactly, so output times cost no extra evaluation and the value at `b`
//! matches the full Gauss sum. Nothing is integrated from decimated samples.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::claims::{ClaimCheck, ClaimTracker, Peak, PointValues, force_coefficient};
use crate::model::{Model, Observation, ParamError, QuadLayout};
use crate::solver::{SolverError, SolverOptions, Stats, Stepper, make_stepper};

/// Output timing of a run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RunOptions {
    /// End time t_end \[s\] (default: 14.0, paper).
    pub duration: f64,
    /// Output sampling interval \[s\] (default: 1e-3).
    pub output_interval: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            duration: 14.0,
            output_interval: 1e-3,
        }
    }
}

impl RunOptions {
    /// Checks that `duration` and `output_interval` are finite and > 0.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(ParamError::new(
                "run.duration",
                self.duration,
                "must be a finite number > 0 (s)",
            ));
        }
        if !(self.output_interval.is_finite() && self.output_interval > 0.0) {
            return Err(ParamError::new(
                "run.output_interval",
                self.output_interval,
                "must be a finite number > 0 (s)",
            ));
        }
        let count = self.duration / self.output_interval;
        if count > 5e7 {
            return Err(ParamError::new(
                "run.output_interval",
                self.output_interval,
                format!(
                    "gives {count:.3e} samples; must give at most 5e7 (choose a larger interval)"
                ),
            ));
        }
        Ok(())
    }

    /// Number of output samples: `k·Δt_out` up to `t_end`, and `t_end` itself last.
    pub fn sample_count(&self) -> usize {
        SampleClock::new(self).count
    }

    /// Output times (see [`RunOptions::sample_time`]); for long runs prefer
    /// [`RunOptions::sample_time`], which allocates nothing.
    pub fn sample_times(&self) -> Vec<f64> {
        let c = SampleClock::new(self);
        (0..c.count).map(|k| c.time(k)).collect()
    }

    /// Time of sample `k` \[s\]: the multiple `k·Δt_out` as the decimal it is
    /// (`9·0.001` is `0.009`, not `0.009000000000000001`), the last one `t_end`.
    pub fn sample_time(&self, k: usize) -> f64 {
        SampleClock::new(self).time(k)
    }
}

/// The output times, computed on demand (a run of 5e7 samples keeps no list).
///
/// When `Δt_out` is a decimal with `d <= 15` digits after the point, `Δt_out
/// = m / 10^d` with an integer `m`, and `k·m / 10^d` is one correctly rounded
/// division: the double nearest to the decimal `k·Δt_out`, so the time
/// prints as that decimal.
#[derive(Debug, Clone, Copy)]
pub struct SampleClock {
    dt: f64,
    duration: f64,
    /// `Δt_out = m / p` with `p = 10^d`, when it is such a decimal.
    decimal: Option<(u64, f64)>,
    /// Number of samples.
    pub count: usize,
}

impl SampleClock {
    /// The clock of `o.output_interval` over `o.duration`.
    pub fn new(o: &RunOptions) -> Self {
        let dt = o.output_interval;
        let decimal = (0..=15).find_map(|d| {
            let p = 10f64.powi(d);
            let m = (dt * p).round();
            ((1.0..1e15).contains(&m) && m / p == dt).then_some((m as u64, p))
        });
        let k = (o.duration / dt * (1.0 + 1e-12)).floor() as u64;
        let mut c = SampleClock {
            dt,
            duration: o.duration,
            decimal,
            count: k as usize + 1,
        };
        // t_end is a sample of its own unless it is (to rounding) the last
        // multiple; the rounding is relative to the interval, or to t_end when
        // the interval is longer than the run (then k = 0 and t_end is the
        // second sample)
        if o.duration - c.multiple(k) > 1e-9 * dt.min(o.duration) {
            c.count += 1;
        }
        c
    }

    fn multiple(&self, k: u64) -> f64 {
        match self.decimal {
            Some((m, p)) if k.checked_mul(m).is_some_and(|x| x < (1u64 << 53)) => {
                (k * m) as f64 / p
            }
            _ => k as f64 * self.dt,
        }
    }

    /// Time of sample `k` \[s\].
    pub fn time(&self, k: usize) -> f64 {
        if k + 1 >= self.count {
            self.duration
        } else {
            self.multiple(k as u64)
        }
    }
}

/// Why the run failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// A parameter is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The integrator failed (an unstable fixed step, a step size that fell too small, too many steps, …).
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// An observer failed to take a sample.
    #[error("output failed at t = {t:.6} s: {source}")]
    Observer {
        /// Model time of the sample \[s\].
        t: f64,
        /// What failed.
        #[source]
        source: ObserverError,
    },
    /// A state or observable became NaN or infinite: the scenario is
    /// outside what the equations can represent in f64.
    #[error(
        "the solution is not finite at t = {t:.6e} s ({quantity} = {value:e}): the scenario is outside \
         what the model can integrate (look for huge or extreme values in [initial], [viscosity], \
         [friction] or the drive)"
    )]
    NonFinite {
        /// Model time where it was found \[s\].
        t: f64,
        /// The quantity and the index of the entry, e.g. `state y[3]` or `heat flow Q[0]`.
        quantity: String,
        /// Its value (NaN or ±∞).
        value: f64,
    },
    /// The observer asked to stop (Ctrl-C, SIGTERM).
    #[error("interrupted at t = {t:.4} s")]
    Interrupted {
        /// Model time where the run stopped \[s\].
        t: f64,
    },
}

/// Why an observer could not take a sample ([`Observer::on_sample`]).
#[derive(Debug, Error)]
pub enum ObserverError {
    /// A file the observer writes could not be written.
    #[error("cannot write {file}: {source}")]
    Write {
        /// The file, as the observer names it (e.g. `timeseries.csv`).
        file: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Any other failure, of an observer of the caller's.
    #[error(transparent)]
    Other(Box<dyn std::error::Error + Send + Sync>),
}

/// Why a run that did not fail stopped.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Reached `duration`.
    Finished,
}

/// One output sample.
pub struct Sample<'a> {
    /// Time \[s\].
    pub t: f64,
    /// State `[v_1..v_N, v_b, d]`.
    pub y: &'a [f64],
    /// Forces, heat flows and powers at `(t, y)`.
    pub obs: &'a Observation,
    /// Quadratures at `t` (see [`QuadLayout`]).
    pub quad: &'a [f64],
    /// Sub-block position q_b = d + x_T \[m\].
    pub sub_block_position: f64,
    /// Mechanical energy K + U \[J\].
    pub mechanical_energy: f64,
    /// Energy residual `(K+U)(t) − (K+U)(0) − ∫ rhs dt` \[J\].
    pub energy_residual: f64,
    /// Ice fractions, temperatures and melted mass (docs/model.md §16).
    pub melt: &'a MeltValues,
}

/// The melting state of a sample (docs/model.md §16).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeltValues {
    /// Ice mass fraction φ_i of every layer [-].
    pub ice: Vec<f64>,
    /// Temperature T_i of every layer \[°C\].
    pub temperature: Vec<f64>,
    /// Melt progress ψ_i of every layer [-] (see [`crate::model::thermal`]).
    pub progress: Vec<f64>,
    /// Ice melted since t = 0 \[kg\].
    pub melted_mass: f64,
    /// Sensible heat carried out of the column by the slush that left \[J\].
    pub heat_out: f64,
}

impl MeltValues {
    fn new(n: usize) -> Self {
        MeltValues {
            ice: vec![0.0; n],
            temperature: vec![0.0; n],
            progress: vec![0.0; n],
            melted_mass: 0.0,
            heat_out: 0.0,
        }
    }
}

/// Melt-out instants of every layer, tracked over the samples as
/// [`crate::model::thermal::melt_out_times`] finds them in a recorded run:
/// the first sample at or below the melt-out progress, interpolated
/// linearly in ψ from the sample before.
#[derive(Debug, Clone)]
struct MeltOutTracker {
    target: f64,
    has_ice: bool,
    prev_t: f64,
    prev: Vec<f64>,
    first: bool,
    times: Vec<Option<f64>>,
}

impl MeltOutTracker {
    fn new(model: &Model) -> Self {
        let law = crate::model::thermal::Thermal::new(&model.params().thermal);
        let n = model.layers();
        MeltOutTracker {
            target: law.progress(law.melt_out_fraction()),
            has_ice: law.phi0 > 0.0,
            prev_t: 0.0,
            prev: vec![0.0; n],
            first: true,
            times: vec![None; n],
        }
    }
    fn push(&mut self, t: f64, progress: &[f64]) {
        if self.has_ice {
            for (i, &b) in progress.iter().enumerate() {
                if self.times[i].is_some() || b > self.target {
                    continue;
                }
                self.times[i] = Some(if self.first {
                    t
                } else {
                    let a = self.prev[i];
                    let s = if a > b {
                        ((a - self.target) / (a - b)).clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    self.prev_t + s * (t - self.prev_t)
                });
            }
        }
        self.first = false;
        self.prev_t = t;
        self.prev.copy_from_slice(progress);
    }
}

/// What a run melted (docs/model.md §16).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeltResult {
    /// Melt-out instant of every layer \[s\] (`None`: still holds ice).
    pub melt_out_time: Vec<Option<f64>>,
    /// The melting state of the last sample.
    pub last: MeltValues,
}

/// Receives samples and progress; CSV writers, recorders and progress bars.
pub trait Observer {
    /// Called once before the first sample with the number of samples to come.
    fn on_start(&mut self, _model: &Model, _samples: usize) {}
    /// Called at every output time, in order.
    fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), ObserverError>;
    /// Called after every accepted step with the time reached \[s\].
    fn on_progress(&mut self, _t: f64, _t_end: f64) {}
    /// Asked after every accepted step: `true` stops the run with
    /// [`RunError::Interrupted`] (a Ctrl-C flag, a time limit).
    fn interrupted(&self) -> bool {
        false
    }
    /// Whether this observer reads the one-way melting of the samples
    /// ([`Sample::melt`]) or the run's [`RunResult::melting`] (docs/model.md
    /// §16). An observer that reads only the mechanics, the heat and
    /// the budget (a study's metrics) returns `false`: a model without
    /// thermal states then skips the melting quadratures of every step and
    /// sample (about an eighth of a solve), the samples carry NaN ice,
    /// temperature and melted mass, and the result's melting is NaN with no
    /// melt-out instants. Everything else is the same to the bit (the
    /// melting of a one-way model does not act back on the mechanics). A
    /// model with thermal states computes its melting in any case.
    fn wants_melting(&self) -> bool {
        true
    }
}

/// Several observers in one: each call goes to all of them, in order.
pub struct Observers<'a>(pub Vec<&'a mut dyn Observer>);

impl Observer for Observers<'_> {
    fn on_start(&mut self, model: &Model, samples: usize) {
        for o in &mut self.0 {
            o.on_start(model, samples);
        }
    }
    fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), ObserverError> {
        for o in &mut self.0 {
            o.on_sample(model, sample)?;
        }
        Ok(())
    }
    fn on_progress(&mut self, t: f64, t_end: f64) {
        for o in &mut self.0 {
            o.on_progress(t, t_end);
        }
    }
    fn interrupted(&self) -> bool {
        self.0.iter().any(|o| o.interrupted())
    }
    fn wants_melting(&self) -> bool {
        self.0.iter().any(|o| o.wants_melting())
    }
}

/// Final energy budget \[J\] (docs/model.md §9).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Budget {
    /// ∫ P_drum dt.
    pub drum_work: f64,
    /// ∫ P_carcass dt.
    pub carcass_work: f64,
    /// ∫ P_cf dt.
    pub centrifugal_work: f64,
    /// Σ_i E_i, all frictional heat.
    pub friction_heat: f64,
    /// ∫ P_T dt, the tire contact's share of it.
    pub contact_heat: f64,
    /// ∫ P_ce dt.
    pub sub_block_damping: f64,
    /// ∫ W_damp dt.
    pub layer_damping: f64,
    /// ∫ W_mass dt.
    pub mass_change: f64,
    /// (K + U)(t_end) − (K + U)(0).
    pub mechanical_energy_change: f64,
    /// ∫ (|P_drum| + |P_carcass| + |P_cf|) dt, the gross energy exchanged.
    pub gross_input: f64,
    /// Residual of the balance \[J\].
    pub residual: f64,
    /// residual / gross_input [-].
    pub relative_residual: f64,
}

/// What a finished run reports.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunResult {
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Integrator name.
    pub solver: String,
    /// Work done: steps, rejections, right-hand-side and Jacobian evaluations.
    pub stats: Stats,
    /// Wall time of the integration loop \[s\] (sampling and quadrature included).
    pub solve_wall_s: f64,
    /// Number of samples delivered.
    pub samples: usize,
    /// Cumulative heat per layer E_i \[J\].
    pub heat_per_layer: Vec<f64>,
    /// The energy budget (docs/model.md §9) at the end of the run.
    pub budget: Budget,
    /// Extreme of F_T/F_n by magnitude, located on the solution (not the samples).
    pub peak: Peak,
    /// The paper's claims C1–C4, checked on the solution.
    pub claims: Vec<ClaimCheck>,
    /// What the run doubts about itself (an energy residual far above the
    /// integration error); empty when all is well.
    pub warnings: Vec<String>,
    /// Melting of the slush's ice (docs/model.md §16), from the samples.
    #[serde(default)]
    pub melting: MeltResult,
}

/// Largest |relative energy residual| a run may have before it is flagged:
/// the residual follows the integration error (about `rtol` on the
/// reference run), so one 100 times the tolerance, or above 1e-3, means
/// the solution cannot be trusted.
pub fn residual_limit(solver: &SolverOptions) -> f64 {
    match solver.method {
        crate::solver::Method::Rk4 => 1e-3,
        _ => (100.0 * solver.rtol()).max(1e-3),
    }
}

/// Nodes of the quadratures over a step, on [0, 1]: the four of the
/// Gauss–Lobatto rule, the step's ends and `½ ∓ √5/10`. The rule is exact
/// for polynomials of degree 5, an error O(h⁷) per step as the three-point
/// Gauss–Legendre rule it replaced (a constant 4/3 of its), but its first
/// node is the last step's end: two new observations a step instead of three
/// (docs/decisions.md, "Quadrature nodes that two steps share").
const NODES: [f64; 4] = [
    0.0,
    0.5 - 0.223_606_797_749_978_97, // √5/10
    0.5 + 0.223_606_797_749_978_97,
    1.0,
];
const WEIGHTS: [f64; 4] = [1.0 / 12.0, 5.0 / 12.0, 5.0 / 12.0, 1.0 / 12.0];

/// `∫₀^σ L_k(s) ds` of the Lagrange basis through the [`NODES`]: the
/// integral from a step's start to the fraction σ of it, of the cubic through
/// the node integrands (exact for cubics, O(h⁵) for a step's part).
const fn partial_weights(sigma: f64) -> [f64; 4] {
    let mut w = [0.0; 4];
    let mut k = 0;
    while k < 4 {
        // the three other nodes: L_k ∝ (s − x)(s − y)(s − z)
        let mut o = [0.0; 3];
        let (mut m, mut j) = (0, 0);
        while m < 4 {
            if m != k {
                o[j] = NODES[m];
                j += 1;
            }
            m += 1;
        }
        let (x, y, z) = (o[0], o[1], o[2]);
        let den = (NODES[k] - x) * (NODES[k] - y) * (NODES[k] - z);
        // (s − x)(s − y)(s − z) = s³ − e1 s² + e2 s − e3
        let e1 = x + y + z;
        let e2 = x * y + x * z + y * z;
        let e3 = x * y * z;
        let s = sigma;
        let s2 = s * s;
        w[k] = (s2 * s2 / 4.0 - e1 * s2 * s / 3.0 + e2 * s2 / 2.0 - e3 * s) / den;
        k += 1;
    }
    w
}

fn net_work(q: &[f64], l: &QuadLayout) -> f64 {
    let heat: f64 = (0..l.layers).map(|i| q[l.heat(i)]).sum();
    q[l.budget(QuadLayout::DRUM)]
        + q[l.budget(QuadLayout::CARCASS)]
        + q[l.budget(QuadLayout::CENTRIFUGAL)]
        - heat
        - q[l.budget(QuadLayout::SUB_BLOCK_DAMPING)]
        - q[l.budget(QuadLayout::LAYER_DAMPING)]
        - q[l.budget(QuadLayout::MASS_CHANGE)]
}

/// The exact one-way melting (docs/model.md §16) at the nodes `from..4`
/// of a step `[a, a + h]` (node 0 is the last step's end when it was
/// shared, its integrands already complete): the melt potentials X_i at each
/// node from the cubic through the node integrands (as for an output time),
/// then the ice-exchange and heat-out integrands from them. `mass_rate` is
/// each node's layer mass rate ṁ \[kg/s\].
struct ThermalNodes<'a> {
    model: &'a Model,
    l: &'a QuadLayout,
    quad: &'a [f64],
    h: f64,
    mass_rate: [f64; 4],
}

impl ThermalNodes<'_> {
    fn fill(&self, from: usize, g: &mut [Vec<f64>; 4], potential: &mut [f64]) {
        let (l, quad, h) = (self.l, self.quad, self.h);
        for k in from..4 {
            if self.mass_rate[k] != 0.0 {
                let w = NODE_WEIGHTS[k];
                for (i, x) in potential.iter_mut().enumerate() {
                    let j = l.potential(i);
                    *x = quad[j]
                        + h * (w[0] * g[0][j] + w[1] * g[1][j] + w[2] * g[2][j] + w[3] * g[3][j]);
                }
            }
            self.model
                .exact_thermal_integrands(self.mass_rate[k], potential, &mut g[k]);
        }
    }
}

/// [`partial_weights`] at the nodes themselves.
const NODE_WEIGHTS: [[f64; 4]; 4] = node_weights();

const fn node_weights() -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    let mut k = 0;
    while k < 4 {
        out[k] = partial_weights(NODES[k]);
        k += 1;
    }
    out
}

/// The first non-finite entry of `v`, named `name[i]`.
fn check_finite(t: f64, name: &str, v: &[f64]) -> Result<(), RunError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(RunError::NonFinite {
            t,
            quantity: format!("{name}[{i}]"),
            value: v[i],
        }),
    }
}

/// Runs `model` with `solver` options, delivering samples to `observer`.
///
/// # Example
/// ```
/// use slushsim::model::{Model, ModelParams};
/// use slushsim::run::{run, Recorder, RunOptions};
/// use slushsim::solver::SolverOptions;
/// let opts = RunOptions { duration: 0.01, output_interval: 1e-3 };
/// let model = Model::new(ModelParams::default(), opts.duration).unwrap();
/// let mut rec = Recorder::default();
/// let res = run(&model, &opts, &SolverOptions::default(), &mut rec).unwrap();
/// assert_eq!(res.samples, 11);
/// ```
pub fn run(
    model: &Model,
    opts: &RunOptions,
    solver: &SolverOptions,
    observer: &mut dyn Observer,
) -> Result<RunResult, RunError> {
    opts.validate()?;
    solver.validate()?;
    let start = Instant::now();
    let t_end = opts.duration;
    let mut d = Driver::new(model, opts, observer.wants_melting());
    let y0 = model.initial_state();
    let e0 = model.mechanical_energy(0.0, &y0);
    check_finite(0.0, "initial state y", &y0)?;
    check_finite(0.0, "mechanical energy K + U", &[e0])?;
    d.e0 = e0;
    let mut stepper = make_stepper(solver, model, 0.0, &y0);
    observer.on_start(model, d.clock.count);
    d.end.set(model, 0.0, &y0);
    d.end.check()?;
    d.tracker.point(model, 0.0, &y0, &d.end.obs);
    d.emit(0.0, &y0, None, observer)?;
    let mut stops = Stops::new(model, solver, t_end);
    while stepper.t() < t_end {
        let target = stops.next(stepper.t());
        stepper.step(model, target)?;
        // a step that reached its target ended at a breakpoint or at t_end
        let at_corner = stepper.t() >= target;
        d.after_step(stepper.as_mut(), at_corner, observer)?;
        observer.on_progress(stepper.t(), t_end);
        if observer.interrupted() {
            return Err(RunError::Interrupted { t: stepper.t() });
        }
    }
    let mut res = d.finish(stepper.y(), t_end, solver);
    res.solver = stepper.name().to_string();
    res.stats = stepper.stats();
    res.solve_wall_s = start.elapsed().as_secs_f64();
    Ok(res)
}

/// Where the adaptive integrators end a step: at every breakpoint of the
/// drive (the samples of a PCHIP table, a ramp's corners), where stepping
/// across would be rejected by the error control again and again (a raw
/// 1 kHz drive: 299 317 steps, 17 633 rejected, for a 14 s drum test;
/// with the stops about one step per sample, none rejected), then at
/// `t_end`. The fixed-step RK4 keeps its uniform steps.
pub struct Stops {
    at: Vec<f64>,
    next: usize,
    t_end: f64,
}

impl Stops {
    /// The stops for a run of `model` to `t_end` \[s\] with `solver`: the drive's breakpoints (none for RK4), then `t_end`.
    pub fn new(model: &Model, solver: &SolverOptions, t_end: f64) -> Self {
        let at = match solver.method {
            crate::solver::Method::Rk4 => Vec::new(),
            _ => model.drive_breakpoints(0.0, t_end),
        };
        Stops { at, next: 0, t_end }
    }

    /// The end of the next step from `t` \[s\].
    pub fn next(&mut self, t: f64) -> f64 {
        while self.next < self.at.len() && self.at[self.next] <= t {
            self.next += 1;
        }
        self.at.get(self.next).copied().unwrap_or(self.t_end)
    }
}

/// A point of the solution with its observation.
struct Node {
    t: f64,
    y: Vec<f64>,
    obs: Observation,
}

impl Node {
    fn new(model: &Model) -> Self {
        Node {
            t: 0.0,
            y: vec![0.0; model.dim()],
            obs: model.new_observation(),
        }
    }
    fn set(&mut self, model: &Model, t: f64, y: &[f64]) {
        self.t = t;
        self.y.copy_from_slice(y);
        model.observe(t, &self.y, &mut self.obs);
    }
    fn at_dense(&mut self, model: &Model, st: &dyn Stepper, t: f64) {
        self.t = t;
        st.dense(t, &mut self.y);
        model.observe(t, &self.y, &mut self.obs);
    }
    fn magnitude(&self) -> f64 {
        force_coefficient(&self.obs).abs()
    }
    fn check(&self) -> Result<(), RunError> {
        check_finite(self.t, "state y", &self.y)?;
        check_finite(self.t, "heat flow Q", &self.obs.heat)?;
        check_finite(self.t, "F_T/F_n", &[force_coefficient(&self.obs)])
    }
}

/// The loop's state between steps: quadratures, sample clock, claim tracker.
struct Driver<'m> {
    model: &'m Model,
    layout: QuadLayout,
    clock: SampleClock,
    next: usize,
    e0: f64,
    quad: Vec<f64>,
    quad_s: Vec<f64>,
    /// The quadrature integrands at the [`NODES`] of the last step.
    g: [Vec<f64>; 4],
    /// The last step's [`NODES`]; `nodes[3]` its end, `nodes[0]` its start
    /// (boxed: handing the end on to the next step swaps two pointers, not
    /// two observations).
    nodes: [Box<Node>; 4],
    /// `nodes[3]` (and `g[3]`) can serve as the next step's start: the step
    /// did not end at a corner of the inputs, where the integrands jump.
    end_shared: bool,
    end: Node,
    probe: Node,
    best: Node,
    sample: Node,
    contact_heat: f64,
    tracker: ClaimTracker,
    /// Melt potentials at the Gauss nodes (exact one-way melting).
    potential: Vec<f64>,
    /// The one-way melting is integrated ([`Observer::wants_melting`], or a
    /// model with thermal states, whose melting is part of the state).
    melting: bool,
    melt: MeltValues,
    melt_out: MeltOutTracker,
}

impl<'m> Driver<'m> {
    fn new(model: &'m Model, opts: &RunOptions, melting: bool) -> Self {
        let layout = model.quad_layout();
        let nq = layout.len();
        let melting = melting || model.has_thermal_states();
        let mut melt = MeltValues::new(model.layers());
        if !melting {
            let nan = |v: &mut Vec<f64>| v.fill(f64::NAN);
            nan(&mut melt.ice);
            nan(&mut melt.temperature);
            nan(&mut melt.progress);
            melt.melted_mass = f64::NAN;
            melt.heat_out = f64::NAN;
        }
        Driver {
            model,
            layout,
            clock: SampleClock::new(opts),
            next: 0,
            e0: 0.0,
            quad: vec![0.0; nq],
            quad_s: vec![0.0; nq],
            g: std::array::from_fn(|_| vec![0.0; nq]),
            nodes: std::array::from_fn(|_| Box::new(Node::new(model))),
            end_shared: false,
            end: Node::new(model),
            probe: Node::new(model),
            best: Node::new(model),
            sample: Node::new(model),
            contact_heat: 0.0,
            tracker: ClaimTracker::new(model.layers()),
            potential: vec![0.0; layout.layers],
            melting,
            melt,
            melt_out: MeltOutTracker::new(model),
        }
    }

    /// Hands the sample at `t` to the observer; `y` is the state there and
    /// `quad` the quadratures (`None`: those of the last step end).
    fn emit(
        &mut self,
        t: f64,
        y: &[f64],
        quad: Option<&[f64]>,
        observer: &mut dyn Observer,
    ) -> Result<(), RunError> {
        let model = self.model;
        let q = quad.unwrap_or(&self.quad);
        self.sample.set(model, t, y);
        let me = model.mechanical_energy_with(self.sample.obs.inputs.column.layer_mass, y);
        let residual = me - self.e0 - net_work(q, &self.layout);
        check_finite(t, "quadrature (heat, work)", q)?;
        check_finite(t, "energy residual", &[residual])?;
        self.sample.check()?;
        if self.melting {
            let m = &mut self.melt;
            let mass = self.sample.obs.inputs.column.layer_mass;
            let totals =
                model.thermal_sample(mass, y, q, &mut m.ice, &mut m.temperature, &mut m.progress);
            m.melted_mass = totals.melted_mass;
            m.heat_out = totals.heat_out;
            self.melt_out.push(t, &m.progress);
        }
        let s = Sample {
            t,
            y,
            obs: &self.sample.obs,
            quad: q,
            sub_block_position: y[model.id()] + q[self.layout.budget(QuadLayout::TIRE_POSITION)],
            mechanical_energy: me,
            energy_residual: residual,
            melt: &self.melt,
        };
        observer
            .on_sample(model, &s)
            .map_err(|source| RunError::Observer { t, source })?;
        self.next += 1;
        Ok(())
    }

    /// Quadrature nodes, checks, claims and samples of the step just taken.
    /// `at_corner`: the step ended at a corner of the inputs (a breakpoint
    /// of [`Stops`], or the run's end), where the integrands jump; its end
    /// node is then taken from the left (one ulp before the end, as the
    /// step's own last stages) and not shared with the next step.
    fn after_step(
        &mut self,
        st: &mut dyn Stepper,
        at_corner: bool,
        observer: &mut dyn Observer,
    ) -> Result<(), RunError> {
        let model = self.model;
        let (a, b) = (st.t_prev(), st.t());
        let h = b - a;
        // node 0, the step's start: the last step's end if it is shared
        let fresh_start = !(self.end_shared && self.nodes[3].t == a);
        if fresh_start {
            let node = &mut self.nodes[0];
            node.at_dense(model, st, a);
            node.check()?;
            model.integrands(&node.y, &node.obs, &mut self.g[0]);
        } else {
            self.nodes.swap(0, 3);
            self.g.swap(0, 3);
        }
        for k in 1..3 {
            let node = &mut self.nodes[k];
            node.at_dense(model, st, a + NODES[k] * h);
            node.check()?;
            model.integrands(&node.y, &node.obs, &mut self.g[k]);
        }
        let node = &mut self.nodes[3];
        // inside the drive's smooth pieces the next step starts at this end:
        // its f and ∂f/∂y come with the observation, in one pass
        let started = !at_corner && {
            node.t = b;
            node.y.copy_from_slice(st.y());
            let obs = &mut node.obs;
            st.start_from(&mut |t, y, f, jac| model.observe_rhs_jacobian(t, y, obs, f, jac))
        };
        if !started {
            let t_end_node = if at_corner { b.next_down() } else { b };
            node.set(model, t_end_node, st.y());
        }
        node.check()?;
        model.integrands(&node.y, &node.obs, &mut self.g[3]);
        for k in 0..4 {
            self.contact_heat += h * WEIGHTS[k] * self.nodes[k].obs.contact_heat;
        }
        if self.melting && !model.has_thermal_states() {
            let l = &self.layout;
            let rate = self
                .nodes
                .each_ref()
                .map(|n| n.obs.inputs.column.layer_mass_rate);
            ThermalNodes {
                model,
                l,
                quad: &self.quad,
                h,
                mass_rate: rate,
            }
            .fill(
                if fresh_start { 0 } else { 1 },
                &mut self.g,
                &mut self.potential,
            );
        }
        self.end_shared = !at_corner;
        check_finite(b, "quadrature integrand", &self.g[1])?;
        check_finite(b, "quadrature integrand", &self.g[3])?;
        self.track(st, a, b);
        if b >= self.clock.duration {
            // the run's last point (C4 compares the end with the peak)
            self.end.set(model, b, st.y());
            self.end.check()?;
            let e = &self.end;
            self.tracker.point(model, e.t, &e.y, &e.obs);
        }
        self.emit_samples(st, a, b, observer)?;
        let g = &self.g;
        for i in 0..self.quad.len() {
            self.quad[i] += h
                * (WEIGHTS[0] * g[0][i]
                    + WEIGHTS[1] * g[1][i]
                    + WEIGHTS[2] * g[2][i]
                    + WEIGHTS[3] * g[3][i]);
        }
        Ok(())
    }

    /// Hands the observer the samples inside the step `[a, b]` just taken:
    /// the state from its dense output, the quadratures to the sample time
    /// from the node integrands (before they are added up for the whole step).
    fn emit_samples(
        &mut self,
        st: &dyn Stepper,
        a: f64,
        b: f64,
        observer: &mut dyn Observer,
    ) -> Result<(), RunError> {
        let h = b - a;
        while self.next < self.clock.count && self.clock.time(self.next) <= b {
            let ts = self.clock.time(self.next);
            let w = partial_weights((ts - a) / h);
            let g = &self.g;
            for i in 0..self.quad.len() {
                self.quad_s[i] = self.quad[i]
                    + h * (w[0] * g[0][i] + w[1] * g[1][i] + w[2] * g[2][i] + w[3] * g[3][i]);
            }
            let mut ys = std::mem::take(&mut self.probe.y);
            if ts == b {
                ys.copy_from_slice(st.y());
            } else {
                st.dense(ts, &mut ys);
            }
            let qs = std::mem::take(&mut self.quad_s);
            let r = self.emit(ts, &ys, Some(&qs), observer);
            self.quad_s = qs;
            self.probe.y = ys;
            r?;
        }
        Ok(())
    }

    /// Feeds the claim tracker the step's new nodes in time order (its
    /// start, node 0, was the last step's end and was fed then), and, where
    /// the step holds a new extreme of |F_T/F_n|, that extreme located on the
    /// dense output (golden section on the bracket of the best node).
    /// Steps across which |F_T/F_n| varies by less than 1e-9 (the explicit
    /// methods' ≈ 1e-7 s steps) are not refined: the nodes are then as good.
    ///
    /// While |F_T/F_n| still rises at the step end (the best node is the
    /// end and above the dense output just before it, 1e-3 of the last
    /// bracket back), the extreme of the bracket is the end itself: the
    /// end node stands for it, instead of a golden section that would
    /// converge to it. On a force coefficient that rises for half the run
    /// this is most steps. The golden section evaluates only the force
    /// coefficient ([`Model::force_coefficient_at`]), the full observation
    /// is taken at the point it finds.
    fn track(&mut self, st: &dyn Stepper, a: f64, b: f64) {
        let model = self.model;
        let mags = self.nodes.each_ref().map(|n| n.magnitude());
        let j = (0..4).fold(0, |j, k| if mags[k] > mags[j] { k } else { j });
        let spread = mags[j] - mags.iter().cloned().fold(f64::INFINITY, f64::min);
        let mut refined = None;
        if mags[j] > self.tracker.peak_magnitude() && spread > 1e-9 {
            let t_of = |k: usize| self.nodes[k].t;
            let (lo, hi) = match j {
                0 => (a, t_of(1)),
                3 => (t_of(2), b),
                _ => (t_of(j - 1), t_of(j + 1)),
            };
            let rising_at_end = j == 3 && {
                let back = b - 1e-3 * (b - t_of(2));
                mags[3] >= self.magnitude_on_dense(st, back)
            };
            // rising at the end: the end node is the extreme, fed below
            if !rising_at_end {
                refined = Some(self.golden(st, lo, hi));
            }
        }
        for k in 1..4 {
            if refined.is_some_and(|t| t < self.nodes[k].t) {
                let p = &self.best;
                self.tracker.point(model, p.t, &p.y, &p.obs);
                refined = None;
            }
            let n = &self.nodes[k];
            self.tracker.point(model, n.t, &n.y, &n.obs);
        }
        if refined.is_some() {
            let p = &self.best;
            self.tracker.point(model, p.t, &p.y, &p.obs);
        }
    }

    /// |F_T/F_n| at `t` on the last step's dense output.
    fn magnitude_on_dense(&mut self, st: &dyn Stepper, t: f64) -> f64 {
        st.dense(t, &mut self.probe.y);
        self.model.force_coefficient_at(t, &self.probe.y).abs()
    }

    /// Maximises |F_T/F_n| on `[lo, hi]` of the last step's dense output;
    /// the result is left in `self.best`, its time returned.
    fn golden(&mut self, st: &dyn Stepper, mut lo: f64, mut hi: f64) -> f64 {
        const R: f64 = 0.618_033_988_749_894_8;
        let model = self.model;
        // 1e-6 of the bracket places the extreme far inside the tolerance
        let tol = (1e-6 * (hi - lo)).max(1e-14 * hi.abs());
        let (mut x1, mut x2) = (hi - R * (hi - lo), lo + R * (hi - lo));
        let mut f1 = self.magnitude_on_dense(st, x1);
        let mut f2 = self.magnitude_on_dense(st, x2);
        for _ in 0..100 {
            if hi - lo <= tol {
                break;
            }
            if f1 > f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - R * (hi - lo);
                f1 = self.magnitude_on_dense(st, x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + R * (hi - lo);
                f2 = self.magnitude_on_dense(st, x2);
            }
        }
        let t = if f1 > f2 { x1 } else { x2 };
        self.best.at_dense(model, st, t);
        t
    }

    /// Budget, peak, claims and warnings at the end of the run.
    fn finish(&self, y_end: &[f64], t_end: f64, solver: &SolverOptions) -> RunResult {
        let l = &self.layout;
        let quad = &self.quad;
        let heat: Vec<f64> = (0..l.layers).map(|i| quad[l.heat(i)]).collect();
        let me_change = self.model.mechanical_energy(t_end, y_end) - self.e0;
        let residual = me_change - net_work(quad, l);
        let gross = quad[l.budget(QuadLayout::GROSS_INPUT)];
        let budget = Budget {
            drum_work: quad[l.budget(QuadLayout::DRUM)],
            carcass_work: quad[l.budget(QuadLayout::CARCASS)],
            centrifugal_work: quad[l.budget(QuadLayout::CENTRIFUGAL)],
            friction_heat: heat.iter().sum(),
            contact_heat: self.contact_heat,
            sub_block_damping: quad[l.budget(QuadLayout::SUB_BLOCK_DAMPING)],
            layer_damping: quad[l.budget(QuadLayout::LAYER_DAMPING)],
            mass_change: quad[l.budget(QuadLayout::MASS_CHANGE)],
            mechanical_energy_change: me_change,
            gross_input: gross,
            residual,
            relative_residual: if gross > 0.0 {
                residual / gross
            } else {
                residual
            },
        };
        let mut warnings = Vec::new();
        let limit = residual_limit(solver);
        if budget.relative_residual.abs() > limit {
            warnings.push(format!(
                "the energy budget does not close: relative residual {:.3e} of the {:.3e} J exchanged, \
                 far above the integration error (limit {limit:.0e} for solver.rtol = {:e}); the results \
                 cannot be trusted: tighten solver.rtol/atol or check the parameters for extreme values",
                budget.relative_residual, gross, solver.rtol()
            ));
        }
        let (peak, claims) = self.tracker.finish(&heat);
        RunResult {
            stop_reason: StopReason::Finished,
            solver: String::new(),
            stats: Stats::default(),
            solve_wall_s: 0.0,
            samples: self.next,
            heat_per_layer: heat,
            budget,
            peak,
            claims,
            warnings,
            melting: MeltResult {
                melt_out_time: if self.melting {
                    self.melt_out.times.clone()
                } else {
                    Vec::new()
                },
                last: self.melt.clone(),
            },
        }
    }
}

/// Column-oriented record of every sample, kept in memory.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Model time of every sample \[s\].
    pub t: Vec<f64>,
    /// Layer velocities v_i [m/s], one vector per layer.
    pub v: Vec<Vec<f64>>,
    /// Layer displacements q_i \[m\].
    pub q: Vec<Vec<f64>>,
    /// Sub-block velocity v_b [m/s].
    pub v_b: Vec<f64>,
    /// Sub-block position q_b \[m\].
    pub q_b: Vec<f64>,
    /// Deflection d = q_b − x_T \[m\].
    pub deflection: Vec<f64>,
    /// Tire surface speed V_T [m/s].
    pub tire_speed: Vec<f64>,
    /// Drum surface speed V_dr [m/s].
    pub drum_speed: Vec<f64>,
    /// Longitudinal slip S_x [-].
    pub slip: Vec<f64>,
    /// Wheel load F_z \[N\].
    pub wheel_load: Vec<f64>,
    /// Sub-block load F_n \[N\] (docs/model.md §7).
    pub load: Vec<f64>,
    /// Transmitted friction force F_T·s(Δv) \[N\].
    pub friction_force: Vec<f64>,
    /// F_T·s(Δv)/F_n [-].
    pub force_coefficient: Vec<f64>,
    /// Heat flow Q_i \[W\].
    pub heat_flow: Vec<Vec<f64>>,
    /// Cumulative heat E_i \[J\].
    pub heat: Vec<Vec<f64>>,
    /// Heat flow of each viscous interface P_j \[W\], j = 0..N−1.
    pub interface_heat: Vec<Vec<f64>>,
    /// Heat flow of the tire contact P_T \[W\].
    pub contact_heat: Vec<f64>,
    /// Slush column height h \[m\] (docs/model.md §2).
    pub height: Vec<f64>,
    /// Slush density ρ [kg/m³].
    pub density: Vec<f64>,
    /// Energy-budget residual \[J\] (docs/model.md §9).
    pub energy_residual: Vec<f64>,
    /// Budget integrals \[J\] per sample, in [`QuadLayout`] budget order.
    pub budget: Vec<[f64; 8]>,
    /// Mechanical energy K + U \[J\].
    pub mechanical_energy: Vec<f64>,
    /// Ice mass fraction φ_i of every layer [-] (docs/model.md §16).
    pub ice: Vec<Vec<f64>>,
    /// Temperature T_i of every layer \[°C\].
    pub temperature: Vec<Vec<f64>>,
    /// Melt progress ψ_i of every layer [-] (see [`crate::model::thermal`]).
    pub melt_progress: Vec<Vec<f64>>,
    /// Ice melted since t = 0 \[kg\].
    pub melted_mass: Vec<f64>,
    /// Sensible heat carried out of the column by the slush that left \[J\].
    pub heat_out: Vec<f64>,
}

impl Recorder {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether no sample was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Index of the sample with the largest |F_T/F_n| (the run's
    /// [`RunResult::peak`] is located on the solution, not the samples).
    pub fn peak_index(&self) -> usize {
        crate::peak::index(self.force_coefficient.iter().copied()).unwrap_or(0)
    }

    /// C1–C4 on the recorded samples, for when only samples are at hand; a
    /// run's own [`RunResult::claims`] are taken from the solution and do
    /// not depend on the output interval.
    pub fn claims(&self) -> Vec<ClaimCheck> {
        let n = self.v.len();
        let mut tr = ClaimTracker::new(n);
        if n == 0 {
            // not applicable, no points
            return tr.finish(&[]).1;
        }
        let (mut v, mut q) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..self.len() {
            for i in 0..n {
                v[i] = self.v[i][k];
                q[i] = self.heat_flow[i][k];
            }
            tr.push(&PointValues {
                t: self.t[k],
                v: &v,
                v_b: self.v_b[k],
                drum_speed: self.drum_speed[k],
                force_coefficient: self.force_coefficient[k],
                // hand-built recorders may leave the slip out: it only labels the peak
                slip: self.slip.get(k).copied().unwrap_or(0.0),
                heat_flow: &q,
            });
        }
        let last = self.len().saturating_sub(1);
        let e: Vec<f64> = (0..n)
            .map(|i| self.heat[i].get(last).copied().unwrap_or(0.0))
            .collect();
        tr.finish(&e).1
    }
}

impl Observer for Recorder {
    fn on_start(&mut self, model: &Model, samples: usize) {
        let n = model.layers();
        let col = || Vec::with_capacity(samples);
        *self = Recorder {
            t: col(),
            v: (0..n).map(|_| col()).collect(),
            q: (0..n).map(|_| col()).collect(),
            v_b: col(),
            q_b: col(),
            deflection: col(),
            tire_speed: col(),
            drum_speed: col(),
            slip: col(),
            wheel_load: col(),
            load: col(),
            friction_force: col(),
            force_coefficient: col(),
            heat_flow: (0..n).map(|_| col()).collect(),
            heat: (0..n).map(|_| col()).collect(),
            interface_heat: (0..n).map(|_| col()).collect(),
            contact_heat: col(),
            height: col(),
            density: col(),
            energy_residual: col(),
            budget: Vec::with_capacity(samples),
            mechanical_energy: col(),
            ice: (0..n).map(|_| col()).collect(),
            temperature: (0..n).map(|_| col()).collect(),
            melt_progress: (0..n).map(|_| col()).collect(),
            melted_mass: col(),
            heat_out: col(),
        };
    }

    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        let n = model.layers();
        if self.v.len() != n {
            self.on_start(model, 0);
        }
        let l = model.quad_layout();
        self.t.push(s.t);
        for i in 0..n {
            self.v[i].push(s.y[model.iv(i)]);
            self.q[i].push(s.quad[l.position(i)]);
            self.heat_flow[i].push(s.obs.heat[i]);
            self.heat[i].push(s.quad[l.heat(i)]);
            self.interface_heat[i].push(s.obs.interface_heat[i]);
        }
        self.contact_heat.push(s.obs.contact_heat);
        let inp = &s.obs.inputs;
        self.v_b.push(s.y[model.ivb()]);
        self.q_b.push(s.sub_block_position);
        self.deflection.push(s.y[model.id()]);
        self.tire_speed.push(inp.tire_speed);
        self.drum_speed.push(inp.drum_speed);
        self.slip.push(inp.slip);
        self.wheel_load.push(inp.wheel_load);
        self.load.push(inp.load);
        self.friction_force.push(s.obs.contact.force);
        self.force_coefficient.push(s.obs.contact.force / inp.load);
        self.height.push(inp.column.height);
        self.density.push(inp.column.density);
        self.energy_residual.push(s.energy_residual);
        self.mechanical_energy.push(s.mechanical_energy);
        let mut b = [0.0; 8];
        for (k, slot) in b.iter_mut().enumerate() {
            *slot = s.quad[l.budget(k)];
        }
        self.budget.push(b);
        for i in 0..n {
            self.ice[i].push(s.melt.ice[i]);
            self.temperature[i].push(s.melt.temperature[i]);
            self.melt_progress[i].push(s.melt.progress[i]);
        }
        self.melted_mass.push(s.melt.melted_mass);
        self.heat_out.push(s.melt.heat_out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claims_on_fewer_than_three_recorded_layers_are_not_applicable() {
        let rec = Recorder {
            v: vec![vec![1.0, 1.0]; 2],
            t: vec![0.0, 1.0],
            v_b: vec![1.0; 2],
            drum_speed: vec![1.0; 2],
            force_coefficient: vec![0.1; 2],
            slip: vec![0.0; 2],
            heat_flow: vec![vec![0.0; 2]; 2],
            heat: vec![vec![0.0; 2]; 2],
            ..Recorder::default()
        };
        let c = rec.claims();
        assert_eq!(c.len(), 4);
        assert!(c.iter().all(|c| !c.applicable));
        assert!(
            c[3].detail.contains("2 layer(s), 2 point(s)"),
            "{}",
            c[3].detail
        );
        let c = Recorder::default().claims();
        assert!(c.iter().all(|c| !c.applicable));
        assert!(
            c[0].detail.contains("0 layer(s), 0 point(s)"),
            "{}",
            c[0].detail
        );
    }

    #[test]
    fn partial_weights_end_in_lobatto_weights_and_integrate_cubics() {
        let w = partial_weights(1.0);
        for k in 0..4 {
            assert!((w[k] - WEIGHTS[k]).abs() < 1e-15, "{k}: {}", w[k]);
        }
        assert_eq!(partial_weights(0.0), [0.0; 4]);
        // ∫0^0.3 (1 + 2s + 3s² + 4s³) ds = 0.3 + 0.09 + 0.027 + 0.0081
        let f = |s: f64| 1.0 + 2.0 * s + 3.0 * s * s + 4.0 * s * s * s;
        let w = partial_weights(0.3);
        let v: f64 = (0..4).map(|k| w[k] * f(NODES[k])).sum();
        assert!((v - 0.4251).abs() < 1e-15, "{v}");
        // the full rule is exact for degree 5: ∫0^1 s⁵ ds = 1/6
        let v: f64 = (0..4).map(|k| WEIGHTS[k] * NODES[k].powi(5)).sum();
        assert!((v - 1.0 / 6.0).abs() < 1e-15, "{v}");
        // and not for degree 6 (1/7): the order is not overstated
        let v: f64 = (0..4).map(|k| WEIGHTS[k] * NODES[k].powi(6)).sum();
        assert!((v - 1.0 / 7.0).abs() > 1e-4, "{v}");
    }

    #[test]
    fn sample_times_start_at_zero_and_end_at_t_end() {
        let o = RunOptions {
            duration: 14.0,
            output_interval: 1e-3,
        };
        let ts = o.sample_times();
        assert_eq!(ts.len(), 14001);
        assert_eq!(ts[0], 0.0);
        assert_eq!(*ts.last().unwrap(), 14.0);
        let o = RunOptions {
            duration: 0.0105,
            output_interval: 1e-3,
        };
        let ts = o.sample_times();
        assert_eq!(ts.len(), 12);
        assert_eq!(*ts.last().unwrap(), 0.0105);
        // an interval as long as the run, longer, or absurdly long: the first
        // and the last sample (found by the scenario fuzz property with
        // output_interval = 1e300, which gave t = 0 alone)
        for dt in [14.0, 20.0, 1e300] {
            let o = RunOptions {
                duration: 14.0,
                output_interval: dt,
            };
            assert_eq!(o.sample_times(), [0.0, 14.0], "output_interval {dt}");
        }
    }

    /// A recorder that declines the melting.
    struct Mechanics(Recorder);
    impl Observer for Mechanics {
        fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), ObserverError> {
            self.0.on_sample(model, sample)
        }
        fn wants_melting(&self) -> bool {
            false
        }
    }

    /// An observer that does not want the melting gets the same mechanics,
    /// heat, budget, peak and claims to the bit, in fewer instructions, and
    /// melting values that say they were not computed (NaN, no melt-out).
    #[test]
    fn a_run_without_the_melting_has_the_same_mechanics_to_the_bit() {
        use crate::model::{Model, ModelParams};
        let opts = RunOptions {
            duration: 1.0,
            output_interval: 0.05,
        };
        let model = Model::new(ModelParams::default(), opts.duration).unwrap();
        let so = SolverOptions::default();
        let mut full = Recorder::default();
        let a = run(&model, &opts, &so, &mut full).unwrap();
        let mut lean = Mechanics(Recorder::default());
        let b = run(&model, &opts, &so, &mut lean).unwrap();
        let lean = lean.0;
        assert_eq!(a.heat_per_layer, b.heat_per_layer);
        assert_eq!(a.budget, b.budget);
        assert_eq!(a.stats, b.stats);
        assert_eq!(format!("{:?}", a.peak), format!("{:?}", b.peak));
        assert_eq!(format!("{:?}", a.claims), format!("{:?}", b.claims));
        assert_eq!(full.v, lean.v);
        assert_eq!(full.force_coefficient, lean.force_coefficient);
        assert_eq!(full.energy_residual, lean.energy_residual);
        // the full run melts (the reference's friction heat reaches the ice)
        assert!(a.melting.last.melted_mass > 0.0);
        assert!(full.melted_mass.iter().all(|m| m.is_finite()));
        assert_eq!(a.melting.melt_out_time.len(), model.layers());
        assert!(b.melting.last.melted_mass.is_nan() && b.melting.last.heat_out.is_nan());
        assert!(b.melting.last.ice.iter().all(|x| x.is_nan()));
        assert!(b.melting.melt_out_time.is_empty());
        assert!(lean.melted_mass.iter().all(|m| m.is_nan()));
    }
}
