//! Benchmark of the reference scenario in rolling mode (docs/model.md §17):
//! ≈ 114 passages of ≈ 9 ms over the 14 s slip ramp, each integrated with
//! rodas4 from the entry state.
//!
//! `cargo bench --bench rolling` prints, for the continuous run's default
//! tolerances (rtol 1e-8, atol 1e-10), rolling mode's default (1e-7, 1e-9)
//! and a looser pair (1e-6, 1e-8), the solve wall time (best and median of repeated runs), the
//! steps, rejected steps and right-hand-side evaluations summed over the
//! passages, the best CPU time of the process over the run (steadier than
//! wall time on a shared machine), and the largest |μ̄| difference of any
//! passage from a tight-tolerance (rtol 1e-11) run.
//!
//! `SLUSHSIM_BENCH_ONCE=1` runs rolling mode's default tolerance once and nothing else,
//! for instruction counts that do not depend on the machine's load
//! (`SLUSHSIM_BENCH_ONCE=1 valgrind --tool=callgrind target/release/deps/rolling-*`).

use std::time::Instant;

use slushsim::model::{ContactMode, ContactParams, Model, ModelParams};
use slushsim::rolling::{RollingResult, rolling};
use slushsim::solver::SolverOptions;

/// CPU time of this process so far \[s\] (Linux `/proc/self/schedstat`, ns
/// on the CPU; 0 elsewhere): on a shared machine it is steadier than wall time.
fn cpu_time() -> f64 {
    std::fs::read_to_string("/proc/self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// One rolling reference run; `None` tolerances: rolling mode's defaults.
fn once(rtol: Option<f64>, atol: Option<f64>) -> (RollingResult, f64, f64) {
    let model = Model::new(ModelParams::default(), 14.0).expect("reference is valid");
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        ..ContactParams::default()
    };
    let so = SolverOptions {
        rtol,
        atol,
        ..SolverOptions::default()
    };
    let (t0, c0) = (Instant::now(), cpu_time());
    let r = rolling(&model, &contact, &so, 14.0).expect("reference runs");
    (r, t0.elapsed().as_secs_f64(), cpu_time() - c0)
}

fn main() {
    if std::env::var("SLUSHSIM_BENCH_ONCE").is_ok() {
        let (r, t, _) = once(None, None);
        println!(
            "rolling reference, rtol {:e} (the default): {:.2} ms, {} passages, {} steps",
            slushsim::rolling::ROLLING_RTOL,
            t * 1e3,
            r.passages.len(),
            r.stats.steps
        );
        return;
    }
    let (reference, _, _) = once(Some(1e-11), Some(1e-13));
    println!(
        "reference in rolling mode: {} passages; tight (rtol 1e-11) peak mu_bar = {:.6} at S_x = {:.4}",
        reference.passages.len(),
        reference.curve.peak_mu_bar,
        reference.curve.peak_slip
    );
    println!(
        "{:>8} {:>8} {:>10} {:>10} {:>10} {:>8} {:>8} {:>10} {:>12}",
        "rtol", "atol", "best ms", "median ms", "cpu ms", "steps", "rejected", "rhs", "max |dmu|"
    );
    // 1e-7/1e-9 is rolling mode's default (rolling::ROLLING_RTOL/ATOL)
    for (rtol, atol) in [(1e-8, 1e-10), (1e-7, 1e-9), (1e-6, 1e-8)] {
        let mut times = Vec::new();
        let mut cpu = Vec::new();
        let mut last = None;
        for _ in 0..15 {
            let (r, t, c) = once(Some(rtol), Some(atol));
            times.push(t);
            cpu.push(c);
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        let r = last.expect("ran");
        let err = r
            .passages
            .iter()
            .zip(&reference.passages)
            .map(|(a, b)| (a.mu_bar - b.mu_bar).abs())
            .fold(0.0, f64::max);
        println!(
            "{:>8.0e} {:>8.0e} {:>10.2} {:>10.2} {:>10.2} {:>8} {:>8} {:>10} {:>12.2e}",
            rtol,
            atol,
            1e3 * times[0],
            1e3 * times[times.len() / 2],
            1e3 * cpu[0],
            r.stats.steps,
            r.stats.rejected_steps,
            r.stats.rhs_evals,
            err
        );
    }
}
