//! One passage through the contact patch (docs/model.md §17): the model of
//! section 6 with a [`PassageWindow`] on its inputs, from the entry state,
//! integrated with the solver of the run over `[t_k, t_k + t_c]`.
//!
//! Everything reported comes from the steps, never from output samples, so it
//! does not depend on how many samples are recorded:
//!
//! - `∫ F_T dτ`, `∫ F_n dτ`, the heat of every layer and the budget terms are
//!   Gauss–Legendre quadratures (3 nodes, degree 5) on each step's dense
//!   output, as in [`crate::run`](mod@crate::run);
//! - in the planar model (docs/model.md §18) also `∫ F_y dτ` and the
//!   aligning moment `∫ M_z dτ`, `M_z = x_p F_y + d_y F_x` with the block at
//!   `x_p = L_c/2 − V_T(t_k) τ` from the patch centre (ISO 8855);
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

/// Slip velocity above which the sub-block counts as sliding [m/s] (docs/model.md §17).
pub const SLIDING_THRESHOLD: f64 = 0.01;

/// What one passage gives.
#[derive(Debug, Clone, PartialEq)]
pub struct PassageOutcome {
    /// `∫ F_T dτ` of the transmitted force \[N·s\].
    pub impulse: f64,
    /// `∫ F_n dτ` \[N·s\].
    pub load_impulse: f64,
    /// `∫ F_y dτ` of the lateral force \[N·s\] (0 in the 1D model).
    pub lateral_impulse: f64,
    /// `∫ M_z dτ` of the aligning moment about the patch centre \[N·m·s\]
    /// (0 in the 1D model).
    pub moment_impulse: f64,
    /// Largest `F_T/F_n` over the passage [-].
    pub peak_coefficient: f64,
    /// Time with `|Δv| > 0.01 m/s` \[s\].
    pub sliding_time: f64,
    /// Heat E_i of every layer over the passage \[J\] (docs/model.md §8).
    pub heat_per_layer: Vec<f64>,
    /// Heat of the tire–slush contact `∫ P_T dτ` \[J\] (part of E_N).
    pub contact_heat: f64,
    /// `(K+U)(end) − (K+U)(start) − ∫ rhs dτ` \[J\] (docs/model.md §9).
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
    /// The lateral series of a planar passage (`None` in the 1D model).
    pub lateral: Option<LateralSeries>,
}

/// The lateral time series of a planar passage (docs/model.md §18).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LateralSeries {
    /// Lateral force F_y \[N\].
    pub force: Vec<f64>,
    /// F_y/F_n [-] (its limit where F_n = 0).
    pub coefficient: Vec<f64>,
    /// Lateral slip velocity Δv_y [m/s].
    pub slip_velocity: Vec<f64>,
    /// Layer lateral velocities v_iy [m/s], one vector per layer.
    pub layer_velocity: Vec<Vec<f64>>,
    /// Sub-block lateral velocity v_by [m/s].
    pub sub_block_velocity: Vec<f64>,
    /// Lateral deflection d_y \[m\].
    pub deflection: Vec<f64>,
    /// Block position from the patch centre x_p \[m\] (ISO 8855: forward).
    pub position: Vec<f64>,
    /// Aligning moment M_z = x_p F_y + d_y F_x \[N·m\].
    pub moment: Vec<f64>,
}

/// The entry state of docs/model.md §17 at time `t` \[s\]: every layer at
/// V_dr(t), the sub-block at V_T(t), deflection 0. Built on the model's own
/// initial state, so any state the model adds keeps its initial value.
/// In the planar model the layers move at the drum's velocity vector and
/// the sub-block at the belt's, with the deflection vector 0.
pub(crate) fn entry_state(model: &Model, t: f64) -> Vec<f64> {
    let inp = model.inputs(t);
    let mut y = model.initial_state();
    let l = *model.layout();
    if l.planar {
        for i in 0..model.layers() {
            y[l.iv(i)] = inp.drum_velocity[0];
            y[l.ivy(i)] = inp.drum_velocity[1];
        }
        y[l.ivb()] = inp.belt_velocity[0];
        y[l.ivby()] = inp.belt_velocity[1];
        y[l.id()] = 0.0;
        y[l.idy()] = 0.0;
        return y;
    }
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
    /// F_T/F_n, its x component in the planar model.
    coefficient: f64,
    /// Δv, its x component in the planar model.
    slip_velocity: f64,
    /// |Δv| [m/s].
    slip_speed: f64,
    /// F_y/F_n and Δv_y (0 in the 1D model).
    coefficient_y: f64,
    slip_velocity_y: f64,
}

fn point(model: &Model, friction: &Friction, t: f64, y: &[f64]) -> Point {
    let pressure = model.contact_pressure(t);
    let l = model.layout();
    let top = model.layers() - 1;
    let dv = y[l.ivb()] - y[l.iv(top)];
    if l.planar {
        let dvy = y[l.ivby()] - y[l.ivy(top)];
        let u = slushsim_norm(dv, dvy);
        // μ_f(|Δv|) s(|Δv|) in the direction of Δv (F_T/F_n at any load)
        let mu = friction.coefficient(u, pressure) * friction.sign(u).0;
        let (nx, ny) = if u > 0.0 {
            (dv / u, dvy / u)
        } else {
            (1.0, 0.0)
        };
        return Point {
            coefficient: mu * nx,
            slip_velocity: dv,
            slip_speed: u,
            coefficient_y: mu * ny,
            slip_velocity_y: dvy,
        };
    }
    Point {
        coefficient: friction.coefficient(dv, pressure) * friction.sign(dv).0,
        slip_velocity: dv,
        slip_speed: dv.abs(),
        coefficient_y: 0.0,
        slip_velocity_y: 0.0,
    }
}

use crate::model::laws::norm2 as slushsim_norm;

/// The block's position from the patch centre at `t` \[s\] of a passage
/// starting at `start` that lasts `t_c` over `length` \[m\]:
/// `x_p = L_c/2 − V_T(t_k) τ = (L_c/2)(1 − 2τ/t_c)` (docs/model.md §18).
#[inline]
fn patch_position(length: f64, start: f64, t_c: f64, t: f64) -> f64 {
    0.5 * length * (1.0 - 2.0 * (t - start) / t_c)
}

/// Records the dense output at the requested times.
struct Sampler {
    next: usize,
    series: PassageSeries,
    /// Contact length, start and contact time of the passage (x_p).
    patch: (f64, f64, f64),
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
        // P_T = F_T·Δv
        let mut contact_heat = inp.load * p.coefficient * p.slip_velocity;
        if let Some(lat) = &mut s.lateral {
            let l = model.layout();
            let (fx, fy) = (inp.load * p.coefficient, inp.load * p.coefficient_y);
            let (length, start, t_c) = self.patch;
            let xp = patch_position(length, start, t_c, t);
            let dy = y[l.idy()];
            lat.force.push(fy);
            lat.coefficient.push(p.coefficient_y);
            lat.slip_velocity.push(p.slip_velocity_y);
            for (i, v) in lat.layer_velocity.iter_mut().enumerate() {
                v.push(y[l.ivy(i)]);
            }
            lat.sub_block_velocity.push(y[l.ivby()]);
            lat.deflection.push(dy);
            lat.position.push(xp);
            lat.moment.push(xp * fy + dy * fx);
            contact_heat += fy * p.slip_velocity_y;
        }
        s.contact_heat_flow.push(contact_heat);
    }
}

/// `n` equally spaced times over `[t0, t0 + duration]` \[s\], ends
/// included (the last exactly `t0 + duration`); none without `n`.
fn sample_times(n: Option<usize>, t0: f64, duration: f64) -> Vec<f64> {
    let t1 = t0 + duration;
    match n {
        Some(n) => (0..n)
            .map(|i| {
                if i + 1 == n {
                    t1
                } else {
                    t0 + duration * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
        None => Vec::new(),
    }
}

impl Sampler {
    /// An empty series for `count` samples of `model`'s passage; `patch` is
    /// (contact length L_c \[m\], window start \[s\], contact time \[s\]).
    fn new(model: &Model, count: usize, patch: (f64, f64, f64)) -> Self {
        Sampler {
            next: 0,
            series: PassageSeries {
                layer_velocity: vec![Vec::with_capacity(count); model.layers()],
                lateral: model.is_planar().then(|| LateralSeries {
                    layer_velocity: vec![Vec::new(); model.layers()],
                    ..LateralSeries::default()
                }),
                ..PassageSeries::default()
            },
            patch,
        }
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
    let (mut lateral_impulse, mut moment_impulse) = (0.0, 0.0);
    let idy = model.layout().idy();
    let mut ys = vec![0.0; y0.len()];
    let times = sample_times(samples, t0, w.duration);
    let planar = model.is_planar();
    // L_c = V_T(t_k) t_c: the window's contact time was set from it
    let length = model.inputs(t0).tire_speed * w.duration;
    let mut sampler = Sampler::new(model, times.len(), (length, t0, w.duration));
    if !times.is_empty() {
        sampler.push(model, &friction, t0, &y0);
        sampler.next = 1;
    }
    let first = point(model, &friction, t0, &y0);
    let mut peak = first.coefficient;
    let mut sliding_time = 0.0;
    // |Δv| − threshold at the start of the next step: the end of the last
    // (the dense output at a step's start is the state the last one ended in)
    let mut g_start = first.slip_speed - SLIDING_THRESHOLD;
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
            if planar {
                let fy = obs.lateral.contact_force;
                let xp = patch_position(length, t0, w.duration, tk);
                lateral_impulse += wk * fy;
                moment_impulse += wk * (xp * fy + ys[idy] * obs.contact.force);
            }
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
        lateral_impulse,
        moment_impulse,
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
        (p.coefficient, p.slip_speed - SLIDING_THRESHOLD)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ModelParams, SignalSpec};
    use crate::solver::{OdeSystem, Stepper};

    /// F_T/F_n of isotropic friction in the planar model (docs/model.md §18):
    /// the 1D law's μ_f(|Δv|)·s(|Δv|) pointed along Δv. At Δv = (0.3, 0.4)
    /// m/s, |Δv| = 0.5 m/s: the x component is 0.6 of it, the y component
    /// 0.8, and their magnitude the 1D coefficient at 0.5 m/s.
    #[test]
    fn a_planar_points_coefficient_is_the_friction_law_along_the_slip_velocity() {
        let mut p = ModelParams::default();
        p.drive.slip_angle = Some(SignalSpec::constant(4.0));
        let model = Model::new(p, 14.0).unwrap();
        assert!(model.is_planar());
        let friction = Friction::new(&model.params().friction);
        let t = 2.0;
        let l = *model.layout();
        let top = model.layers() - 1;
        let mut y = entry_state(&model, t);
        y[l.ivb()] = y[l.iv(top)] + 0.3;
        y[l.ivby()] = y[l.ivy(top)] + 0.4;
        let pt = point(&model, &friction, t, &y);
        let pressure = model.contact_pressure(t);
        let mu = friction.coefficient(0.5, pressure) * friction.sign(0.5).0;
        assert!(mu > 0.01, "{mu}");
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1e-300);
        assert!((pt.slip_speed - 0.5).abs() < 1e-12, "{}", pt.slip_speed);
        assert!(
            near(pt.coefficient, 0.6 * mu),
            "{} vs {}",
            pt.coefficient,
            0.6 * mu
        );
        assert!(
            near(pt.coefficient_y, 0.8 * mu),
            "{} vs {}",
            pt.coefficient_y,
            0.8 * mu
        );
        assert!(near(pt.coefficient.hypot(pt.coefficient_y), mu));
        assert!((pt.slip_velocity - 0.3).abs() < 1e-12 && (pt.slip_velocity_y - 0.4).abs() < 1e-12);
        // the 1D model's point at the same |Δv|: the same magnitude
        let one = Model::new(ModelParams::default(), 14.0).unwrap();
        let mut y1 = entry_state(&one, t);
        y1[one.ivb()] = y1[one.iv(one.layers() - 1)] + 0.5;
        let p1 = point(&one, &friction, t, &y1);
        let mu1 = friction.coefficient(0.5, one.contact_pressure(t)) * friction.sign(0.5).0;
        assert!(near(p1.coefficient, mu1) && p1.coefficient_y == 0.0);
    }

    /// A stand-in for a solver's last step over `[a, b]` whose dense output
    /// is the entry state with the slip velocity `Δv(t) = A sin(π (t − a)/(b − a))`.
    struct Bump {
        y0: Vec<f64>,
        ivb: usize,
        iv_top: usize,
        span: (f64, f64),
        amplitude: f64,
    }

    impl Bump {
        fn slip(&self, t: f64) -> f64 {
            let (a, b) = self.span;
            self.amplitude * (std::f64::consts::PI * (t - a) / (b - a)).sin()
        }
    }

    impl Stepper for Bump {
        fn name(&self) -> &'static str {
            "bump"
        }
        fn t(&self) -> f64 {
            self.span.1
        }
        fn t_prev(&self) -> f64 {
            self.span.0
        }
        fn y(&self) -> &[f64] {
            &self.y0
        }
        fn step(&mut self, _: &dyn OdeSystem, _: f64) -> Result<(), SolverError> {
            unreachable!("the test steps nothing")
        }
        fn dense(&self, t: f64, out: &mut [f64]) {
            out.copy_from_slice(&self.y0);
            out[self.ivb] = self.y0[self.iv_top] + self.slip(t);
        }
        fn stats(&self) -> Stats {
            Stats::default()
        }
    }

    /// A slip that starts and ends inside one step (Δv = 0.1 sin(π τ) m/s
    /// over τ ∈ [0, 1] of the step): the sliding time is the part of the
    /// step with Δv > 0.01 m/s, (1 − 2 asin(0.1)/π) of it, found by
    /// bisection between the sub-points; the peak is the largest F_T/F_n
    /// at the step's 8 sub-points after its start, the largest at τ = 1/2.
    #[test]
    fn a_steps_peak_and_sliding_time_come_from_its_sub_points() {
        let model = Model::new(ModelParams::default(), 14.0).unwrap();
        let friction = Friction::new(&model.params().friction);
        let (a, b) = (2.0, 2.004);
        let bump = Bump {
            y0: entry_state(&model, a),
            ivb: model.ivb(),
            iv_top: model.iv(model.layers() - 1),
            span: (a, b),
            amplitude: 0.1,
        };
        let mut ys = vec![0.0; bump.y0.len()];
        let g_a = bump.slip(a) - SLIDING_THRESHOLD;
        let (peak, sliding, g_b) = step_extremes(&model, &friction, &bump, (a, b), g_a, &mut ys);
        let tau = (SLIDING_THRESHOLD / 0.1f64).asin() / std::f64::consts::PI;
        let exact = (b - a) * (1.0 - 2.0 * tau);
        assert!(
            (sliding - exact).abs() < 1e-12 * (b - a),
            "sliding {sliding} s, exact {exact} s"
        );
        let m = SUB_POINTS - 1;
        let at = |j: usize| a + (b - a) * j as f64 / m as f64;
        let c = |t: f64| {
            let dv = bump.slip(t);
            friction.coefficient(dv, model.contact_pressure(t)) * friction.sign(dv).0
        };
        let largest = (1..=m).map(|j| c(at(j))).fold(f64::NEG_INFINITY, f64::max);
        assert!(largest >= c(at(m / 2)) && c(at(m / 2)) > 0.01);
        assert!(
            (peak - largest).abs() <= 1e-14 * largest,
            "peak {peak}, at the sub-points {largest}"
        );
        assert!((g_b - (bump.slip(b) - SLIDING_THRESHOLD)).abs() < 1e-15);
    }
}
