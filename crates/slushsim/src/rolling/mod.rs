//! Rolling contact: one passage per wheel revolution and the model's
//! `μ̄(S_x)` curve (docs/model.md §17, beyond the paper).
//!
//! The paper keeps the sub-block on the same slush for the whole run. On a
//! rolling tire a tread block is in the contact patch for `t_c = L_c / V_T`
//! (≈ 9 ms at 48 km/h) once per revolution and meets fresh slush each time.
//! [`rolling`] runs that sequence: passage k starts at
//!
//! ```text
//! t_0 = 0,   t_{k+1} = t_k + 2π R_dyn(t_k) / V_T(t_k)
//! ```
//!
//! and lasts `t_c = L_c / V_T(t_k)`; each passage starts from the entry state
//! (deflection 0, `v_b = V_T`, every layer at `V_dr`, the column of the
//! height profile at `t_k`) and is integrated with the stiff solver of the run
//! ([`simulate_passage`]); out of the patch nothing is integrated. The
//! passage's load distribution and frozen column are inputs of the model
//! ([`crate::model::PassageWindow`]), its equations are those of section 6.
//!
//! Per passage: the mean force coefficient `μ̄_k = ∫ F_T dτ / ∫ F_n dτ`, the
//! peak of `F_T/F_n`, the sliding fraction, the heat of every layer and the
//! energy residual ([`Passage`]). Over a slip ramp the passages give `μ̄(S_x)`,
//! what a drum test measures as μ_x(S_x) ([`curve`]).

pub mod curve;
pub mod output;
pub mod passage;
pub mod set;
pub mod steady;

use std::time::Instant;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::model::{ContactParams, InitialParams, Model, ParamError, PassageWindow};
use crate::solver::{SolverError, SolverOptions, Stats};

pub use curve::CurveSummary;
pub use curve::LateralSummary;
pub use passage::{LateralSeries, PassageOutcome, PassageSeries, SLIDING_THRESHOLD};
pub use steady::{SteadyCondition, SteadyError, SteadyOptions, SteadyResult, steady_state};

/// Most revolutions a run may have [-] (a guard against a tiny revolution time).
pub const MAX_REVOLUTIONS: usize = 1_000_000;

/// Why a rolling run failed.
#[derive(Debug, Error)]
pub enum RollingError {
    /// A parameter is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The integrator failed in a passage.
    #[error("passage {index} at t = {t:.6} s: {source}")]
    Solver {
        /// The passage's revolution index k.
        index: usize,
        /// Model time of the passage's entry \[s\].
        t: f64,
        /// What failed.
        #[source]
        source: SolverError,
    },
    /// The tire does not roll (V_T ≤ 0 or R_dyn ≤ 0), so there is no revolution time.
    #[error(
        "rolling contact needs a rolling tire: V_T = {tire_speed} m/s, R_dyn = {radius} m at t = {t:.6} s (both must be > 0)"
    )]
    NotRolling {
        /// Model time \[s\].
        t: f64,
        /// Tire surface speed V_T [m/s].
        tire_speed: f64,
        /// Dynamic radius R_dyn \[m\].
        radius: f64,
    },
    /// The run has more wheel revolutions than [`MAX_REVOLUTIONS`].
    #[error(
        "the run has more than {max} wheel revolutions (revolution time {period:.3e} s at t = {t:.6} s); shorten run.duration"
    )]
    TooManyRevolutions {
        /// Model time where the count passed the limit \[s\].
        t: f64,
        /// The revolution time there \[s\].
        period: f64,
        /// The limit.
        max: usize,
    },
    /// The first passage ends after the run's end.
    #[error(
        "no passage fits into the run: the first ends at {end:.6} s, after run.duration = {duration} s"
    )]
    NoPassage {
        /// End of the first passage \[s\].
        end: f64,
        /// `run.duration` \[s\].
        duration: f64,
    },
}

/// One passage through the contact patch.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Passage {
    /// Revolution index k [-] (kept when only every k-th passage is simulated).
    pub index: usize,
    /// Start t_k \[s\].
    pub start: f64,
    /// Contact time t_c = L_c / V_T(t_k) \[s\].
    pub duration: f64,
    /// Slip S_x(t_k) [-].
    pub slip: f64,
    /// Drum speed V_dr(t_k) [m/s].
    pub drum_speed: f64,
    /// Tire speed V_T(t_k) [m/s].
    pub tire_speed: f64,
    /// Mean sub-block load F̄_n(t_k) \[N\] (section 7).
    pub mean_load: f64,
    /// Slush height h(t_k) \[m\].
    pub height: f64,
    /// Mean force coefficient μ̄ = ∫ F_T dτ / ∫ F_n dτ [-] (μ̄_x, the
    /// longitudinal one, in the planar model).
    pub mu_bar: f64,
    /// Slip angle α(t_k) \[deg\] (0 in the 1D model).
    pub slip_angle: f64,
    /// Mean lateral force coefficient μ̄_y = ∫ F_y dτ / ∫ F_n dτ [-] (0 in
    /// the 1D model; ISO 8855: < 0 for α > 0).
    pub mu_bar_y: f64,
    /// Mean aligning moment per unit load M̄_z = ∫ M_z dτ / ∫ F_n dτ \[m\]
    /// about the patch centre (ISO 8855; 0 in the 1D model).
    pub aligning_moment: f64,
    /// Pneumatic trail t_p = −M̄_z/μ̄_y \[m\] (`None` where μ̄_y = 0).
    pub trail: Option<f64>,
    /// Peak of F_T/F_n over the passage [-].
    pub peak_coefficient: f64,
    /// Share of t_c with |Δv| > 0.01 m/s [-].
    pub sliding_fraction: f64,
    /// Heat of every layer over the passage \[J\].
    pub heat_per_layer: Vec<f64>,
    /// Heat of the tire–slush contact \[J\] (part of the top layer's).
    pub contact_heat: f64,
    /// Energy-budget residual of the passage \[J\].
    pub energy_residual: f64,
    /// Residual / gross energy exchanged at the boundaries [-].
    pub relative_residual: f64,
    /// Solver work of the passage.
    pub stats: Stats,
}

/// What a rolling run reports.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RollingResult {
    /// The simulated passages, in time order.
    pub passages: Vec<Passage>,
    /// Wheel revolutions that start and end inside the run (simulated or not) [-].
    pub revolutions: usize,
    /// Contact length L_c \[m\].
    pub contact_length: f64,
    /// Solver work summed over the passages.
    pub stats: Stats,
    /// Wall time of all passages \[s\].
    pub solve_wall_s: f64,
    /// Peak, slip stiffness and zero-slip value of μ̄(S_x).
    pub curve: CurveSummary,
    /// Whether the run was planar (docs/model.md §18).
    pub planar: bool,
    /// Peak μ̄_y and the cornering stiffness of a planar run.
    pub lateral: Option<LateralSummary>,
}

impl RollingResult {
    /// The `(S_x, μ̄)` points of the passages.
    pub(crate) fn mu_slip(&self) -> (Vec<f64>, Vec<f64>) {
        self.passages.iter().map(|p| (p.slip, p.mu_bar)).unzip()
    }

    /// Largest |relative energy residual| over the passages [-].
    pub fn max_relative_residual(&self) -> f64 {
        self.passages
            .iter()
            .map(|p| p.relative_residual.abs())
            .fold(0.0, f64::max)
    }

    /// Position in [`Self::passages`] of revolution `index`, if simulated.
    pub fn position(&self, index: usize) -> Option<usize> {
        self.passages.iter().position(|p| p.index == index)
    }
}

/// The window of a passage from `start` \[s\] lasting `t_c` \[s\]: the
/// column of the profile at `start`, frozen (`base` must have no window).
fn window(base: &Model, contact: &ContactParams, start: f64, t_c: f64) -> PassageWindow {
    let mut column = base.column_at(start);
    column.height_rate = 0.0;
    column.density_rate = 0.0;
    column.layer_mass_rate = 0.0;
    PassageWindow {
        start,
        duration: t_c,
        distribution: contact.pressure_distribution,
        column,
    }
}

/// Start time and window of every revolution that fits into `duration`.
struct Revolution {
    index: usize,
    window: PassageWindow,
}

fn schedule(
    model: &Model,
    contact: &ContactParams,
    duration: f64,
) -> Result<Vec<Revolution>, RollingError> {
    let length = contact.contact_length(model.params().sub_block.print_area);
    let mut out = Vec::new();
    let mut t = 0.0;
    for index in 0.. {
        let inp = model.inputs(t);
        if !(inp.tire_speed > 0.0 && inp.radius > 0.0) {
            return Err(RollingError::NotRolling {
                t,
                tire_speed: inp.tire_speed,
                radius: inp.radius,
            });
        }
        let t_c = length / inp.tire_speed;
        if t + t_c > duration * (1.0 + 1e-12) {
            if index == 0 {
                return Err(RollingError::NoPassage {
                    end: t + t_c,
                    duration,
                });
            }
            break;
        }
        let period = 2.0 * std::f64::consts::PI * inp.radius / inp.tire_speed;
        if index >= MAX_REVOLUTIONS {
            return Err(RollingError::TooManyRevolutions {
                t,
                period,
                max: MAX_REVOLUTIONS,
            });
        }
        out.push(Revolution {
            index,
            window: window(model, contact, t, t_c),
        });
        t += period;
    }
    Ok(out)
}

/// The rolling contact's own checks: its keys, and no `[initial]` state
/// (each passage starts from the entry state of section 17).
fn validate(model: &Model, contact: &ContactParams) -> Result<(), ParamError> {
    contact.validate()?;
    if model.params().initial != InitialParams::default() {
        return Err(ParamError::new(
            "initial",
            "(set)",
            "must be left out with contact.mode = \"rolling\": every passage starts from the entry state (deflection 0, v_b = V_T, layers at V_dr)",
        ));
    }
    Ok(())
}

/// Relative tolerance of a rolling run when `solver.rtol` is unset [-]: ten
/// times the continuous run's [`crate::solver::DEFAULT_RTOL`]. A passage is a
/// ringing transient (√(k_e/m_b) ≈ 4.6 krad/s) whose cost is its steps; at
/// 1e-7/1e-9 the reference's 114 passages take half the steps of 1e-8/1e-10
/// with every μ̄ within 1.5e-5 of an rtol 1e-11 run (docs/decisions.md,
/// "Rolling contact", `cargo bench --bench rolling`).
pub const ROLLING_RTOL: f64 = 1e-7;
/// Absolute tolerance of a rolling run when `solver.atol` is unset [m, m/s].
pub const ROLLING_ATOL: f64 = 1e-9;

/// The solver options a rolling run integrates with: `solver`, with the
/// tolerances it leaves unset at [`ROLLING_RTOL`] and [`ROLLING_ATOL`].
pub fn solver_options(solver: &SolverOptions) -> SolverOptions {
    solver.with_default_tolerances(ROLLING_RTOL, ROLLING_ATOL)
}

/// Runs one passage of `base` in `window`; with `samples`, records its time series.
pub fn simulate_passage(
    base: &Model,
    window: PassageWindow,
    solver: &SolverOptions,
    samples: Option<usize>,
) -> Result<(PassageOutcome, Option<PassageSeries>), SolverError> {
    let mut model = base.clone();
    model.set_passage(Some(window));
    passage::simulate(&model, solver, samples)
}

/// `base` must have no window (its load at `t_k` is the mean load F̄_n).
fn summarise(base: &Model, rev: &Revolution, out: &PassageOutcome) -> Passage {
    let w = &rev.window;
    let inp = base.inputs(w.start);
    Passage {
        index: rev.index,
        start: w.start,
        duration: w.duration,
        slip: inp.slip,
        drum_speed: inp.drum_speed,
        tire_speed: inp.tire_speed,
        mean_load: inp.load,
        height: w.column.height,
        mu_bar: out.impulse / out.load_impulse,
        slip_angle: inp.slip_angle.to_degrees(),
        mu_bar_y: out.lateral_impulse / out.load_impulse,
        aligning_moment: out.moment_impulse / out.load_impulse,
        trail: (out.lateral_impulse != 0.0).then(|| -out.moment_impulse / out.lateral_impulse),
        peak_coefficient: out.peak_coefficient,
        sliding_fraction: out.sliding_time / w.duration,
        heat_per_layer: out.heat_per_layer.clone(),
        contact_heat: out.contact_heat,
        energy_residual: out.energy_residual,
        relative_residual: if out.gross_energy > 0.0 {
            out.energy_residual / out.gross_energy
        } else {
            out.energy_residual
        },
        stats: out.stats,
    }
}

fn add(a: &mut Stats, b: &Stats) {
    a.steps += b.steps;
    a.rejected_steps += b.rejected_steps;
    a.rhs_evals += b.rhs_evals;
    a.jacobian_evals += b.jacobian_evals;
    a.lu_decompositions += b.lu_decompositions;
}

/// Runs the rolling contact of `model` over `[0, duration]` \[s\]: every
/// `contact.every`-th revolution is simulated as one passage.
///
/// # Example
/// ```
/// use slushsim::model::{ContactParams, ContactMode, Model, ModelParams};
/// use slushsim::rolling::rolling;
/// use slushsim::solver::SolverOptions;
/// let model = Model::new(ModelParams::default(), 1.0).unwrap();
/// let contact = ContactParams { mode: ContactMode::Rolling, ..ContactParams::default() };
/// let r = rolling(&model, &contact, &SolverOptions::default(), 1.0).unwrap();
/// assert_eq!(r.passages.len(), 8); // revolutions of 0.14 s in 1 s
/// assert!(r.max_relative_residual() < 1e-6);
/// ```
pub fn rolling(
    model: &Model,
    contact: &ContactParams,
    solver: &SolverOptions,
    duration: f64,
) -> Result<RollingResult, RollingError> {
    validate(model, contact)?;
    solver.validate()?;
    let start = Instant::now();
    let mut base = model.clone();
    base.set_passage(None);
    let revs = schedule(&base, contact, duration)?;
    let mut stats = Stats::default();
    let mut passages = Vec::with_capacity(revs.len() / contact.every + 1);
    let mut model = base.clone();
    for rev in revs.iter().filter(|r| r.index % contact.every == 0) {
        model.set_passage(Some(rev.window));
        let (out, _) =
            passage::simulate(&model, solver, None).map_err(|source| RollingError::Solver {
                index: rev.index,
                t: rev.window.start,
                source,
            })?;
        add(&mut stats, &out.stats);
        passages.push(summarise(&base, rev, &out));
    }
    let curve = CurveSummary::new(&passages);
    let planar = base.is_planar();
    let lateral = planar.then(|| LateralSummary::new(&passages));
    Ok(RollingResult {
        planar,
        lateral,
        revolutions: revs.len(),
        contact_length: contact.contact_length(model.params().sub_block.print_area),
        passages,
        stats,
        solve_wall_s: start.elapsed().as_secs_f64(),
        curve,
    })
}

/// The time series of passage `p` of a finished run, `samples` points
/// (recomputed: a passage depends only on its start, so this repeats it bit
/// for bit).
pub fn record_passage(
    model: &Model,
    contact: &ContactParams,
    solver: &SolverOptions,
    p: &Passage,
    samples: usize,
) -> Result<PassageSeries, RollingError> {
    let mut base = model.clone();
    base.set_passage(None);
    let w = window(&base, contact, p.start, p.duration);
    let (_, series) =
        simulate_passage(&base, w, solver, Some(samples.max(2))).map_err(|source| {
            RollingError::Solver {
                index: p.index,
                t: p.start,
                source,
            }
        })?;
    Ok(series.expect("samples were requested"))
}

/// A scenario's rolling run: builds the model and runs [`rolling`] with the
/// scenario's `[contact]` section, whatever its `mode` (the entry point for
/// studies and calibration comparing `μ̄(S_x)` per scenario).
pub fn from_scenario(
    sc: &crate::scenario::Scenario,
    source_name: &str,
) -> Result<RollingResult, RollingScenarioError> {
    let model = sc.build(source_name)?;
    Ok(rolling(&model, &sc.contact, &sc.solver, sc.run.duration)?)
}

/// Why [`from_scenario`] failed.
#[derive(Debug, Error)]
pub enum RollingScenarioError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// The rolling run failed.
    #[error(transparent)]
    Rolling(#[from] RollingError),
}

#[cfg(test)]
mod tests;
