//! The measurement behind choosing a hand-written RODAS over a crate solver
//! (issue 2): diffsol's BDF (nalgebra dense LU, Jacobian from our analytic
//! one through Jacobian–vector products with colouring) against slushsim's
//! rodas4 on the reference run, both judged against rodas4 at rtol 1e-12.
//!
//! `cargo bench --bench diffsol --features compare-diffsol`
//!
//! diffsol returns the state at the 14 001 output times; slushsim's solve is
//! timed with output only at the ends and, separately, with every observable
//! sampled at the 14 001 times.

use std::time::Instant;

use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};
use slushsim::model::{Model, ModelParams};
use slushsim::run::{Recorder, RunOptions, run};
use slushsim::solver::SolverOptions;

fn max_rel_err(v: impl Fn(usize, usize) -> f64, r: &Recorder) -> f64 {
    let mut w: f64 = 0.0;
    for k in 0..r.len() {
        for i in 0..r.v.len() {
            w = w.max(((v(i, k) - r.v[i][k]) / r.v[i][k]).abs());
        }
    }
    w
}

fn main() {
    let model = Model::new(ModelParams::default(), 14.0).expect("reference is valid");
    let n = model.dim();
    let y0 = model.initial_state();
    let ts: Vec<f64> = (0..=14_000).map(|k| k as f64 * 1e-3).collect();
    let ro = RunOptions::default();
    let tight = SolverOptions {
        rtol: Some(1e-12),
        atol: Some(1e-14),
        ..SolverOptions::default()
    };
    let mut reference = Recorder::default();
    run(&model, &ro, &tight, &mut reference).expect("runs");

    println!(
        "{:<44} {:>10} {:>14} {:>8}",
        "solver", "best ms", "max rel err v", "steps"
    );
    for (rtol, atol) in [(1e-6, 1e-8), (1e-8, 1e-10)] {
        let mut best = f64::INFINITY;
        let mut err = 0.0;
        let mut steps = 0;
        for _ in 0..10 {
            let m = &model;
            let y0c = y0.clone();
            let problem = OdeBuilder::<NalgebraMat<f64>>::new()
                .rtol(rtol)
                .atol([atol])
                .use_coloring(true)
                .rhs_implicit(
                    move |x, _p, t, y| m.rhs(t, x, y),
                    move |x, _p, t, v, y| {
                        let mut j = vec![0.0; n * n];
                        m.jacobian(t, x, &mut j);
                        for r in 0..n {
                            y[r] = (0..n).map(|c| j[r * n + c] * v[c]).sum();
                        }
                    },
                )
                .init(move |_p, _t, y| y.copy_from_slice(&y0c), n)
                .build()
                .expect("problem builds");
            let t0 = Instant::now();
            let mut solver = problem.bdf::<NalgebraLU<f64>>().expect("solver");
            let (ys, _) = solver.solve_dense(&ts).expect("solves");
            best = f64::min(best, t0.elapsed().as_secs_f64());
            steps = solver.get_statistics().number_of_steps;
            err = max_rel_err(|i, k| ys[(i, k)], &reference);
        }
        println!(
            "{:<44} {:>10.3} {:>14.2e} {:>8}",
            format!("diffsol bdf, rtol {rtol:e}, atol {atol:e}"),
            best * 1e3,
            err,
            steps
        );
    }
    for (label, interval) in [
        ("slushsim rodas4 (defaults), solve only", 14.0),
        ("slushsim rodas4 (defaults), 1 ms observables", 1e-3),
    ] {
        let ro = RunOptions {
            duration: 14.0,
            output_interval: interval,
        };
        let mut best = f64::INFINITY;
        let mut steps = 0;
        for _ in 0..20 {
            let mut rec = Recorder::default();
            let res = run(&model, &ro, &SolverOptions::default(), &mut rec).expect("runs");
            best = f64::min(best, res.solve_wall_s);
            steps = res.stats.steps;
        }
        let mut rec = Recorder::default();
        run(
            &model,
            &RunOptions::default(),
            &SolverOptions::default(),
            &mut rec,
        )
        .expect("runs");
        let err = max_rel_err(|i, k| rec.v[i][k], &reference);
        println!("{label:<44} {:>10.3} {err:>14.2e} {steps:>8}", best * 1e3);
    }
}
