//! Cost against the layer count N (docs/model.md §15–16).
//!
//! `cargo bench --bench layers` runs the reference scenario with the
//! consistent column at N = 9 … 144, with one-way melting (`thermal.coupling
//! = "none"`, state N + 2, tridiagonal) and with the viscosity coupling
//! (state 3N + 2, band (3, 3)), and prints the solve time (best of 9, output
//! only at the ends), the work, and the time per step and unknown, which
//! stays about constant when the cost grows linearly in N. The last rows
//! solve N = 144 with the same Jacobian factorised dense, to show what the
//! band saves.

use std::time::Instant;

use slushsim::model::{Formulation, Model, ModelParams, ThermalCoupling};
use slushsim::run::{Observer, RunOptions, RunResult, Sample, run};
use slushsim::solver::{OdeSystem, SolverOptions};

struct Nothing;

impl Observer for Nothing {
    fn on_sample(&mut self, _: &Model, _: &Sample) -> Result<(), slushsim::run::ObserverError> {
        Ok(())
    }
}

fn params(n: usize, coupling: ThermalCoupling) -> ModelParams {
    let mut p = ModelParams::default();
    p.column.layers = n;
    p.column.formulation = Formulation::Consistent;
    p.thermal.coupling = coupling;
    p
}

fn best(n: usize, coupling: ThermalCoupling) -> (RunResult, f64, usize) {
    let ro = RunOptions {
        duration: 14.0,
        output_interval: 14.0,
    };
    let model = Model::new(params(n, coupling), 14.0).expect("valid");
    let mut t = f64::INFINITY;
    let mut last = None;
    for _ in 0..9 {
        let t0 = Instant::now();
        let res = run(&model, &ro, &SolverOptions::default(), &mut Nothing).expect("runs");
        t = t.min(t0.elapsed().as_secs_f64());
        last = Some(res);
    }
    (last.expect("ran"), t, model.dim())
}

/// The model with its band hidden: RODAS then factorises dense.
struct Dense(Model);

impl OdeSystem for Dense {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.0.rhs(t, y, f)
    }
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) {
        self.0.jacobian(t, y, j)
    }
}

fn dense(n: usize, coupling: ThermalCoupling) -> f64 {
    use slushsim::solver::make_stepper;
    let m = Dense(Model::new(params(n, coupling), 14.0).expect("valid"));
    let y0 = m.0.initial_state();
    let t0 = Instant::now();
    let mut s = make_stepper(&SolverOptions::default(), &m, 0.0, &y0);
    while s.t() < 14.0 {
        s.step(&m, 14.0).expect("steps");
    }
    t0.elapsed().as_secs_f64()
}

fn main() {
    println!(
        "{:<10} {:>5} {:>6} {:>10} {:>7} {:>9} {:>7} {:>16}",
        "coupling", "N", "dim", "best ms", "steps", "rhs", "jac", "µs/(step·dim)"
    );
    for coupling in [ThermalCoupling::None, ThermalCoupling::Viscosity] {
        for n in [9, 18, 36, 72, 144] {
            let (res, t, dim) = best(n, coupling);
            let s = res.stats;
            println!(
                "{:<10} {n:>5} {dim:>6} {:>10.2} {:>7} {:>9} {:>7} {:>16.3}",
                format!("{coupling:?}").to_lowercase(),
                t * 1e3,
                s.steps,
                s.rhs_evals,
                s.jacobian_evals,
                t * 1e6 / (s.steps as f64 * dim as f64)
            );
        }
    }
    for coupling in [ThermalCoupling::None, ThermalCoupling::Viscosity] {
        let (_, banded, _) = best(144, coupling);
        println!(
            "N = 144, {:<9} stepping only: dense LU {:.1} ms, banded (above, with quadratures) {:.1} ms",
            format!("{coupling:?}").to_lowercase(),
            dense(144, coupling) * 1e3,
            banded * 1e3
        );
    }
}
