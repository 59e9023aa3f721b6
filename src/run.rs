//! The run driver: integrates the model from 0 to `duration`, integrates the
//! heat and energy quadratures along every accepted step, and hands a sample
//! to the observer at every output time (MODEL.md sections 8, 9, 14).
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

use crate::model::{Model, Observation, ParamError, QuadLayout};
use crate::solver::{SolverError, SolverOptions, Stats, make_stepper};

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

    /// Output times: `k·Δt_out` up to `t_end`, and `t_end` itself last.
    pub fn sample_times(&self) -> Vec<f64> {
        let k = (self.duration / self.output_interval * (1.0 + 1e-12)).floor() as u64;
        let mut ts: Vec<f64> = (0..=k).map(|i| i as f64 * self.output_interval).collect();
        let last = *ts.last().expect("at least t = 0");
        if self.duration - last > 1e-9 * self.output_interval {
            ts.push(self.duration);
        } else {
            *ts.last_mut().expect("non-empty") = self.duration;
        }
        ts
    }
}

/// Why the run failed.
#[derive(Debug, Error)]
pub enum RunError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Solver(#[from] SolverError),
    #[error("output failed at t = {t:.6} s: {message}")]
    Observer { t: f64, message: String },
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
}

/// Receives samples and progress; CSV writers, recorders and progress bars.
pub trait Observer {
    /// Called once before the first sample with the number of samples to come.
    fn on_start(&mut self, _model: &Model, _samples: usize) {}
    /// Called at every output time, in order.
    fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), String>;
    /// Called after every accepted step with the time reached \[s\].
    fn on_progress(&mut self, _t: f64, _t_end: f64) {}
}

/// Final energy budget \[J\] (MODEL.md section 9).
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
    pub stop_reason: StopReason,
    /// Integrator name.
    pub solver: String,
    pub stats: Stats,
    /// Wall time of the integration loop \[s\] (sampling and quadrature included).
    pub solve_wall_s: f64,
    /// Number of samples delivered.
    pub samples: usize,
    /// Cumulative heat per layer E_i \[J\].
    pub heat_per_layer: Vec<f64>,
    pub budget: Budget,
}

/// Gauss–Legendre nodes and weights on [0, 1].
const GL_NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7, // √15/10
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];
const GL_WEIGHTS: [f64; 3] = [5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0];

/// `∫₀^σ L_k(s) ds` of the Lagrange basis through the Gauss nodes.
fn partial_weights(sigma: f64) -> [f64; 3] {
    let mut w = [0.0; 3];
    for k in 0..3 {
        let (a, b) = match k {
            0 => (GL_NODES[1], GL_NODES[2]),
            1 => (GL_NODES[0], GL_NODES[2]),
            _ => (GL_NODES[0], GL_NODES[1]),
        };
        let den = (GL_NODES[k] - a) * (GL_NODES[k] - b);
        // (s − a)(s − b) = s² − (a + b) s + ab
        let s = sigma;
        w[k] = (s * s * s / 3.0 - (a + b) * s * s / 2.0 + a * b * s) / den;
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

/// The exact one-way melting (MODEL.md section 16) at the three nodes of a
/// step `[a, a + h]`: the melt potentials X_i at each node from the
/// quadratic through the node integrands (as for an output time), then the
/// ice-exchange and heat-out integrands from them.
fn exact_thermal_nodes(
    model: &Model,
    l: &QuadLayout,
    quad: &[f64],
    a: f64,
    h: f64,
    g: &mut [Vec<f64>; 3],
    potential: &mut [f64],
) {
    for k in 0..3 {
        let w = partial_weights(GL_NODES[k]);
        for (i, x) in potential.iter_mut().enumerate() {
            let j = l.potential(i);
            *x = quad[j] + h * (w[0] * g[0][j] + w[1] * g[1][j] + w[2] * g[2][j]);
        }
        model.exact_thermal_integrands(a + GL_NODES[k] * h, potential, &mut g[k]);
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
    let times = opts.sample_times();
    let layout = model.quad_layout();
    let nq = layout.len();
    let y0 = model.initial_state();
    let e0 = model.mechanical_energy(0.0, &y0);
    let mut stepper = make_stepper(solver, model, 0.0, &y0);
    let mut obs = model.new_observation();
    let mut quad = vec![0.0; nq];
    let mut quad_s = vec![0.0; nq];
    let mut g = [vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]];
    let mut ys = vec![0.0; y0.len()];
    let mut contact_heat = 0.0;
    let mut next = 0usize;
    let mut potential = vec![0.0; layout.layers];

    let emit = |t: f64,
                y: &[f64],
                q: &[f64],
                obs: &mut Observation,
                observer: &mut dyn Observer|
     -> Result<(), RunError> {
        model.observe(t, y, obs);
        let me = model.mechanical_energy(t, y);
        let s = Sample {
            t,
            y,
            obs,
            quad: q,
            sub_block_position: y[model.id()] + q[layout.budget(QuadLayout::TIRE_POSITION)],
            mechanical_energy: me,
            energy_residual: me - e0 - net_work(q, &layout),
        };
        observer
            .on_sample(model, &s)
            .map_err(|message| RunError::Observer { t, message })
    };

    observer.on_start(model, times.len());
    emit(0.0, &y0, &quad, &mut obs, observer)?;
    next += 1;
    while stepper.t() < t_end {
        stepper.step(model, t_end)?;
        let (a, b) = (stepper.t_prev(), stepper.t());
        let h = b - a;
        for k in 0..3 {
            let tk = a + GL_NODES[k] * h;
            stepper.dense(tk, &mut ys);
            model.observe(tk, &ys, &mut obs);
            model.integrands(&ys, &obs, &mut g[k]);
            contact_heat += h * GL_WEIGHTS[k] * obs.contact_heat;
        }
        if !model.has_thermal_states() {
            exact_thermal_nodes(model, &layout, &quad, a, h, &mut g, &mut potential);
        }
        while next < times.len() && times[next] <= b {
            let ts = times[next];
            let w = partial_weights((ts - a) / h);
            for i in 0..nq {
                quad_s[i] = quad[i] + h * (w[0] * g[0][i] + w[1] * g[1][i] + w[2] * g[2][i]);
            }
            if ts == b {
                ys.copy_from_slice(stepper.y());
            } else {
                stepper.dense(ts, &mut ys);
            }
            emit(ts, &ys, &quad_s, &mut obs, observer)?;
            next += 1;
        }
        for i in 0..nq {
            quad[i] +=
                h * (GL_WEIGHTS[0] * g[0][i] + GL_WEIGHTS[1] * g[1][i] + GL_WEIGHTS[2] * g[2][i]);
        }
        observer.on_progress(b, t_end);
    }
    let y_end = stepper.y().to_vec();
    let l = &layout;
    let friction_heat: f64 = (0..l.layers).map(|i| quad[l.heat(i)]).sum();
    let me_change = model.mechanical_energy(t_end, &y_end) - e0;
    let residual = me_change - net_work(&quad, l);
    let gross = quad[l.budget(QuadLayout::GROSS_INPUT)];
    let budget = Budget {
        drum_work: quad[l.budget(QuadLayout::DRUM)],
        carcass_work: quad[l.budget(QuadLayout::CARCASS)],
        centrifugal_work: quad[l.budget(QuadLayout::CENTRIFUGAL)],
        friction_heat,
        contact_heat,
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
    Ok(RunResult {
        stop_reason: StopReason::Finished,
        solver: stepper.name().to_string(),
        stats: stepper.stats(),
        solve_wall_s: start.elapsed().as_secs_f64(),
        samples: next,
        heat_per_layer: (0..l.layers).map(|i| quad[l.heat(i)]).collect(),
        budget,
    })
}

/// Column-oriented record of every sample, kept in memory.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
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
    pub tire_speed: Vec<f64>,
    pub drum_speed: Vec<f64>,
    pub slip: Vec<f64>,
    pub wheel_load: Vec<f64>,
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
    pub height: Vec<f64>,
    pub density: Vec<f64>,
    pub energy_residual: Vec<f64>,
    /// Budget integrals \[J\] per sample, in [`QuadLayout`] budget order.
    pub budget: Vec<[f64; 8]>,
    pub mechanical_energy: Vec<f64>,
    /// Ice mass fraction φ_i of every layer [-] (MODEL.md section 16).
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
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Index of the largest force coefficient.
    pub fn peak_index(&self) -> usize {
        let mut best = 0;
        for (i, &m) in self.force_coefficient.iter().enumerate() {
            if m > self.force_coefficient[best] {
                best = i;
            }
        }
        best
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

    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), String> {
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
        let (mut ice, mut temp, mut psi) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let melt = model.thermal_sample(s.t, s.y, s.quad, &mut ice, &mut temp, &mut psi);
        for i in 0..n {
            self.ice[i].push(ice[i]);
            self.temperature[i].push(temp[i]);
            self.melt_progress[i].push(psi[i]);
        }
        self.melted_mass.push(melt.melted_mass);
        self.heat_out.push(melt.heat_out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_weights_end_in_gauss_weights_and_integrate_quadratics() {
        let w = partial_weights(1.0);
        for k in 0..3 {
            assert!((w[k] - GL_WEIGHTS[k]).abs() < 1e-14);
        }
        // ∫0^0.3 (1 + 2s + 3s²) ds = 0.3 + 0.09 + 0.027
        let f = |s: f64| 1.0 + 2.0 * s + 3.0 * s * s;
        let w = partial_weights(0.3);
        let v: f64 = (0..3).map(|k| w[k] * f(GL_NODES[k])).sum();
        assert!((v - 0.417).abs() < 1e-14);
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
    }
}
