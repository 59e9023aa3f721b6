//! Benchmark of the reference run (docs/model.md §11) with each integrator.
//!
//! `cargo bench --bench reference` prints, per integrator, the wall time of
//! the solve (best and median of repeated runs), accepted and rejected steps,
//! right-hand-side and Jacobian evaluations, and the accuracy against a
//! tight-tolerance rodas4 reference (max relative error of the layer
//! velocities over the 1 ms samples).
//!
//! rodas4 runs the whole 14 s twice: with the 1 ms output (14 001 samples,
//! as `slushsim run` does) and with output only at the ends (the solve
//! alone). The explicit methods are bounded by the contact's stability limit
//! (≈ 1.2e-7 s) and run the first 0.5 s; `SLUSHSIM_BENCH_FULL=1` runs them
//! over the full 14 s too (minutes).
//!
//! `SLUSHSIM_BENCH_ONCE=1` runs each rodas4 row once and nothing else, for
//! instruction counts that do not depend on the machine's load:
//! `SLUSHSIM_BENCH_ONCE=1 valgrind --tool=callgrind target/release/deps/reference-*`
//! (the three rows together; `SLUSHSIM_BENCH_ONCE=solve` or `=output` runs
//! only the solve-only or only the 1 ms-output row).

use std::time::Instant;

use slushsim::model::{Model, ModelParams};
use slushsim::run::{Recorder, RunOptions, RunResult, run};
use slushsim::solver::{Method, SolverOptions};

fn once(method: Method, duration: f64, interval: f64) -> (Recorder, RunResult, f64) {
    let ro = RunOptions {
        duration,
        output_interval: interval,
    };
    let so = SolverOptions {
        method,
        ..SolverOptions::default()
    };
    let model = Model::new(ModelParams::default(), 14.0).expect("reference is valid");
    let mut rec = Recorder::default();
    let t0 = Instant::now();
    let res = run(&model, &ro, &so, &mut rec).expect("reference runs");
    (rec, res, t0.elapsed().as_secs_f64())
}

fn reference(duration: f64) -> Recorder {
    let ro = RunOptions {
        duration,
        output_interval: 1e-3,
    };
    let so = SolverOptions {
        rtol: Some(1e-12),
        atol: Some(1e-14),
        ..SolverOptions::default()
    };
    let model = Model::new(ModelParams::default(), 14.0).expect("valid");
    let mut rec = Recorder::default();
    run(&model, &ro, &so, &mut rec).expect("runs");
    rec
}

fn max_rel_err(a: &Recorder, r: &Recorder) -> f64 {
    let mut w: f64 = 0.0;
    for i in 0..r.v.len() {
        for k in 0..r.len() {
            w = w.max(((a.v[i][k] - r.v[i][k]) / r.v[i][k]).abs());
        }
    }
    w
}

fn row(
    label: &str,
    method: Method,
    duration: f64,
    interval: f64,
    repeats: usize,
    refr: Option<&Recorder>,
) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let (rec, res, wall) = once(method, duration, interval);
        times.push(wall);
        last = Some((rec, res));
    }
    times.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    let (rec, res) = last.expect("at least one run");
    let err = refr
        .map(|r| format!("{:.2e}", max_rel_err(&rec, r)))
        .unwrap_or_else(|| "-".into());
    let s = res.stats;
    println!(
        "{label:<34} {:>10.3} {:>10.3} {:>9} {:>8} {:>10} {:>8} {:>10}",
        times[0] * 1e3,
        times[times.len() / 2] * 1e3,
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.jacobian_evals,
        err
    );
}

/// `SLUSHSIM_BENCH_ONCE`: each rodas4 row once (`1`), or only the solve
/// (`solve`) or only the 1 ms output (`output`).
fn once_only(which: &str) {
    let ro = |interval| RunOptions {
        duration: 14.0,
        output_interval: interval,
    };
    let model = Model::new(ModelParams::default(), 14.0).expect("reference is valid");
    let so = SolverOptions::default();
    for (name, interval) in [("output", 1e-3), ("solve", 14.0)] {
        if which == "1" || which == name {
            let mut rec = Recorder::default();
            let t0 = Instant::now();
            let res = run(&model, &ro(interval), &so, &mut rec).expect("reference runs");
            println!(
                "rodas4, 14 s, {name}: {:.3} ms, {} samples, {} steps",
                t0.elapsed().as_secs_f64() * 1e3,
                res.samples,
                res.stats.steps
            );
        }
    }
}

fn main() {
    // `cargo bench` passes --bench; nothing else is parsed
    if let Ok(which) = std::env::var("SLUSHSIM_BENCH_ONCE") {
        return once_only(&which);
    }
    let full = std::env::var("SLUSHSIM_BENCH_FULL").is_ok_and(|v| v == "1");
    println!(
        "{:<34} {:>10} {:>10} {:>9} {:>8} {:>10} {:>8} {:>10}",
        "run", "best ms", "median ms", "steps", "rejected", "rhs evals", "jac", "max rel err v"
    );
    let r14 = reference(14.0);
    let r05 = reference(0.5);
    row(
        "rodas4, 14 s, 1 ms output",
        Method::Rodas4,
        14.0,
        1e-3,
        50,
        Some(&r14),
    );
    row(
        "rodas4, 14 s, solve only",
        Method::Rodas4,
        14.0,
        14.0,
        50,
        None,
    );
    row(
        "rodas4, first 0.5 s",
        Method::Rodas4,
        0.5,
        1e-3,
        50,
        Some(&r05),
    );
    row(
        "dopri5, first 0.5 s",
        Method::Dopri5,
        0.5,
        1e-3,
        3,
        Some(&r05),
    );
    row(
        "rk4 dt 1e-7, first 0.5 s",
        Method::Rk4,
        0.5,
        1e-3,
        3,
        Some(&r05),
    );
    if full {
        row("dopri5, 14 s", Method::Dopri5, 14.0, 1e-3, 1, Some(&r14));
        row("rk4 dt 1e-7, 14 s", Method::Rk4, 14.0, 1e-3, 1, Some(&r14));
    }
}
