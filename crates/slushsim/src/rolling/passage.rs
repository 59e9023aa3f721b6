//! One passage through the contact patch (MODEL.md section 17): the model of
//! section 6 with a [`PassageWindow`] on its inputs, from the entry state,
//! integrated with the solver of the run over `[t_k, t_k + t_c]`.
//!
//! Everything reported comes from the steps, never from output samples, so it
//! does not depend on how many samples are recorded:
//!
//! - `∫ F_T dτ`, `∫ F_n dτ`, the heat of every layer and the budget terms are
//!   Gauss–Legendre quadratures (3 nodes, degree 5) on each step's dense
//!   output, as in [`crate::run`];
//! - the peak of `F_T/F_n` and the sliding time (`|Δv| > 0.01 m/s`) are taken
//!   on [`SUB_POINTS`] points of each step's dense output; a crossing of the
//!   sliding threshold between two points is located by bisection on the
//!   dense output.

use crate::model::laws::Friction;
use crate::model::{Model, PassageWindow, QuadLayout};
use crate::solver::{SolverError, SolverOptions, Stats, make_stepper};

/// Gauss–Legendre nodes and weights on [0, 1] (as in [`crate::run`]).
const GL_NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7, // √15/10
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];
const GL_WEIGHTS: [f64; 3] = [5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0];

/// Points per step (ends included) at which the peak and the sliding
/// threshold are evaluated on the dense output.
pub const SUB_POINTS: usize = 9;

/// Slip velocity above which the sub-block counts as sliding [m/s] (MODEL.md section 17).
pub const SLIDING_THRESHOLD: f64 = 0.01;

/// What one passage gives.
#[derive(Debug, Clone, PartialEq)]
pub struct PassageOutcome {
    /// `∫ F_T dτ` of the transmitted force \[N·s\].
    pub impulse: f64,
    /// `∫ F_n dτ` \[N·s\].
    pub load_impulse: f64,
    /// Largest `F_T/F_n` over the passage [-].
    pub peak_coefficient: f64,
    /// Time with `|Δv| > 0.01 m/s` \[s\].
    pub sliding_time: f64,
    /// Heat E_i of every layer over the passage \[J\] (MODEL.md section 8).
    pub heat_per_layer: Vec<f64>,
    /// Heat of the tire–slush contact `∫ P_T dτ` \[J\] (part of E_N).
    pub contact_heat: f64,
    /// `(K+U)(end) − (K+U)(start) − ∫ rhs dτ` \[J\] (MODEL.md section 9).
    pub energy_residual: f64,
    /// `∫ (|P_drum| + |P_carcass| + |P_cf|) dτ` \[J\].
    pub gross_energy: f64,
    /// Solver work.
    pub stats: Stats,
}

/// Time series of one passage, sampled on the dense output.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PassageSeries {
    /// Time t \[s\].
    pub t: Vec<f64>,
    /// Sub-block load F_n \[N\].
    pub load: Vec<f64>,
    /// Transmitted force F_T \[N\].
    pub force: Vec<f64>,
    /// F_T/F_n [-] (μ_f·s(Δv), its limit where F_n = 0).
    pub coefficient: Vec<f64>,
    /// Slip velocity Δv = v_b − v_N [m/s].
    pub slip_velocity: Vec<f64>,
    /// Layer velocities v_i [m/s], one vector per layer.
    pub layer_velocity: Vec<Vec<f64>>,
    /// Sub-block velocity v_b [m/s].
    pub sub_block_velocity: Vec<f64>,
    /// Deflection d = q_b − x_T \[m\].
    pub deflection: Vec<f64>,
    /// Tire contact heat flow P_T \[W\].
    pub contact_heat_flow: Vec<f64>,
}

/// The entry state of MODEL.md section 17 at time `t` \[s\]: every layer at
/// V_dr(t), the sub-block at V_T(t), deflection 0. Built on the model's own
/// initial state, so any state the model adds keeps its initial value.
pub fn entry_state(model: &Model, t: f64) -> Vec<f64> {
    let inp = model.inputs(t);
    let mut y = model.initial_state();
    for i in 0..model.layers() {
        y[model.iv(i)] = inp.drum_speed;
    }
    y[model.ivb()] = inp.tire_speed;
    y[model.id()] = 0.0;
    y
}

/// `Σ` of the budget terms, the right-hand side of `d(K + U)/dt` integrated.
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

/// Pointwise quantities of the passage at one state.
struct Point {
    coefficient: f64,
    slip_velocity: f64,
}

fn point(model: &Model, friction: &Friction, t: f64, y: &[f64]) -> Point {
    let pressure = model.contact_pressure(t);
    let dv = y[model.ivb()] - y[model.iv(model.layers() - 1)];
    Point {
        coefficient: friction.coefficient(dv, pressure) * friction.sign(dv).0,
        slip_velocity: dv,
    }
}

/// Records the dense output at the requested times.
struct Sampler {
    next: usize,
    series: PassageSeries,
}

impl Sampler {
    fn push(&mut self, model: &Model, friction: &Friction, t: f64, y: &[f64]) {
        let inp = model.inputs(t);
        let p = point(model, friction, t, y);
        let s = &mut self.series;
        s.t.push(t);
        s.load.push(inp.load);
        s.force.push(inp.load * p.coefficient);
        s.coefficient.push(p.coefficient);
        s.slip_velocity.push(p.slip_velocity);
        for (i, v) in s.layer_velocity.iter_mut().enumerate() {
            v.push(y[model.iv(i)]);
        }
        s.sub_block_velocity.push(y[model.ivb()]);
        s.deflection.push(y[model.id()]);
        s.contact_heat_flow
            .push(inp.load * p.coefficient * p.slip_velocity);
    }
}

/// Integrates the passage `model.passage()` (set by
/// [`super::simulate_passage`] and [`super::rolling`]) from the entry state;
/// with `samples`, also records the dense output at that many equally spaced
/// times, ends included.
pub(crate) fn simulate(
    model: &Model,
    solver: &SolverOptions,
    samples: Option<usize>,
) -> Result<(PassageOutcome, Option<PassageSeries>), SolverError> {
    let w: PassageWindow = *model.passage().expect("callers set the passage window");
    let (t0, t1) = (w.start, w.start + w.duration);
    let friction = Friction::new(&model.params().friction);
    let layout = model.quad_layout();
    let nq = layout.len();
    let y0 = entry_state(model, t0);
    let e0 = model.mechanical_energy(t0, &y0);
    let solver = &super::solver_options(solver);
    let mut stepper = make_stepper(solver, model, t0, &y0);
    let mut obs = model.new_observation();
    let mut g = vec![0.0; nq];
    let mut quad = vec![0.0; nq];
    let (mut impulse, mut load_impulse, mut contact_heat) = (0.0, 0.0, 0.0);
    let mut ys = vec![0.0; y0.len()];
    let times: Vec<f64> = match samples {
        Some(n) => (0..n)
            .map(|i| {
                if i + 1 == n {
                    t1
                } else {
                    t0 + w.duration * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
        None => Vec::new(),
    };
    let mut sampler = Sampler {
        next: 0,
        series: PassageSeries {
            layer_velocity: vec![Vec::with_capacity(times.len()); model.layers()],
            ..PassageSeries::default()
        },
    };
    if !times.is_empty() {
        sampler.push(model, &friction, t0, &y0);
        sampler.next = 1;
    }
    let first = point(model, &friction, t0, &y0);
    let mut peak = first.coefficient;
    let mut sliding_time = 0.0;
    // |Δv| − threshold at the start of the next step: the end of the last
    // (the dense output at a step's start is the state the last one ended in)
    let mut g_start = first.slip_velocity.abs() - SLIDING_THRESHOLD;
    while stepper.t() < t1 {
        stepper.step(model, t1)?;
        let (a, b) = (stepper.t_prev(), stepper.t());
        let h = b - a;
        for k in 0..3 {
            let tk = a + GL_NODES[k] * h;
            stepper.dense(tk, &mut ys);
            model.observe(tk, &ys, &mut obs);
            model.integrands(&ys, &obs, &mut g);
            let wk = h * GL_WEIGHTS[k];
            for i in 0..nq {
                quad[i] += wk * g[i];
            }
            impulse += wk * obs.contact.force;
            load_impulse += wk * obs.inputs.load;
            contact_heat += wk * obs.contact_heat;
        }
        let (p, s, g_end) = step_extremes(model, &friction, &*stepper, (a, b), g_start, &mut ys);
        peak = peak.max(p);
        sliding_time += s;
        g_start = g_end;
        while sampler.next < times.len() && times[sampler.next] <= b {
            let ts = times[sampler.next];
            if ts == b {
                ys.copy_from_slice(stepper.y());
            } else {
                stepper.dense(ts, &mut ys);
            }
            sampler.push(model, &friction, ts, &ys);
            sampler.next += 1;
        }
    }
    let y_end = stepper.y();
    let residual = model.mechanical_energy(t1, y_end) - e0 - net_work(&quad, &layout);
    let outcome = PassageOutcome {
        impulse,
        load_impulse,
        peak_coefficient: peak,
        sliding_time,
        heat_per_layer: (0..layout.layers).map(|i| quad[layout.heat(i)]).collect(),
        contact_heat,
        energy_residual: residual,
        gross_energy: quad[layout.budget(QuadLayout::GROSS_INPUT)],
        stats: stepper.stats(),
    };
    Ok((outcome, samples.map(|_| sampler.series)))
}

/// Peak `F_T/F_n` and time with `|Δv| > threshold` on the step `[a, b]`,
/// from [`SUB_POINTS`] points of the dense output (the step start is counted
/// by the previous step or the entry point, and `g_a`, its `|Δv| −
/// threshold`, comes from there), and `|Δv| − threshold` at `b`.
fn step_extremes(
    model: &Model,
    friction: &Friction,
    stepper: &dyn crate::solver::Stepper,
    (a, b): (f64, f64),
    g_a: f64,
    ys: &mut [f64],
) -> (f64, f64, f64) {
    let excess = |t: f64, ys: &mut [f64]| -> (f64, f64) {
        stepper.dense(t, ys);
        let p = point(model, friction, t, ys);
        (p.coefficient, p.slip_velocity.abs() - SLIDING_THRESHOLD)
    };
    let m = SUB_POINTS - 1;
    let mut peak = f64::NEG_INFINITY;
    let mut sliding = 0.0;
    let mut g_prev = g_a;
    let mut t_prev = a;
    for j in 1..=m {
        let t = if j == m {
            b
        } else {
            a + (b - a) * j as f64 / m as f64
        };
        let (c, g) = excess(t, ys);
        peak = peak.max(c);
        sliding += if g_prev > 0.0 && g > 0.0 {
            t - t_prev
        } else if g_prev <= 0.0 && g <= 0.0 {
            0.0
        } else {
            let r = crossing(&excess, t_prev, t, g_prev, ys);
            if g > 0.0 { t - r } else { r - t_prev }
        };
        t_prev = t;
        g_prev = g;
    }
    (peak, sliding, g_prev)
}

/// `(F_T/F_n, |Δv| − threshold)` at a time, evaluated on the dense output.
type Probe<'a> = dyn Fn(f64, &mut [f64]) -> (f64, f64) + 'a;

/// Root of `g` in `[lo, hi]` by bisection (`g(lo)` has the sign of `g_lo`).
fn crossing(g: &Probe, mut lo: f64, mut hi: f64, g_lo: f64, ys: &mut [f64]) -> f64 {
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (g(mid, ys).1 > 0.0) == (g_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
