//! Benchmark of the planar model (docs/model.md §18) against the 1D model
//! (issue 25, "Speed").
//!
//! `cargo bench --bench planar` prints:
//!
//! - the continuous reference run (14 s, rodas4, default tolerances) in 1D
//!   and planar at α = 4° (combined slip: the reference κ ramp), with the
//!   1 ms output (as `slushsim run`) and with output only at the ends (the
//!   solve alone): best and median wall time, steps, and the planar/1D
//!   ratio of the best times (target: ≤ 2.5);
//! - a rolling slip-angle sweep of 13 angles (−12° … 12° in steps of 2°) ×
//!   20 passages each at κ = 0 (every passage a steady rolling condition of
//!   the virtual tire test), the angles shared by 2 threads (target: ≤ 2 s
//!   on 2 cores), and the same on one thread.
//!
//! `SLUSHSIM_BENCH_ONCE=1d`, `=planar` or `=sweep` runs the 1D or the
//! planar continuous solve (no output) or the sweep (one thread) once and
//! nothing else, for instruction counts that do not depend on the machine's
//! load: `SLUSHSIM_BENCH_ONCE=planar valgrind --tool=callgrind
//! target/release/deps/planar-*`.

use std::time::Instant;

use slushsim::model::{ContactMode, ContactParams, Model, ModelParams, SignalSpec};
use slushsim::rolling::rolling;
use slushsim::run::{Observer, RunOptions, RunResult, Sample, run};
use slushsim::solver::SolverOptions;

/// An observer that keeps nothing (the solve and sampling alone).
struct Sink;

impl Observer for Sink {
    fn on_sample(&mut self, _m: &Model, _s: &Sample) -> Result<(), slushsim::run::ObserverError> {
        Ok(())
    }
}

fn params(planar: bool) -> ModelParams {
    let mut p = ModelParams::default();
    if planar {
        p.drive.slip_angle = Some(SignalSpec::constant(4.0));
    }
    p
}

fn continuous(planar: bool, interval: f64) -> (RunResult, f64) {
    let ro = RunOptions {
        duration: 14.0,
        output_interval: interval,
    };
    let model = Model::new(params(planar), 14.0).expect("valid");
    let t0 = Instant::now();
    let r = run(&model, &ro, &SolverOptions::default(), &mut Sink).expect("runs");
    (r, t0.elapsed().as_secs_f64())
}

/// Best and median of `k` runs, and the last result.
fn timed(k: usize, f: impl Fn() -> (RunResult, f64)) -> (f64, f64, RunResult) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..k {
        let (r, t) = f();
        times.push(t);
        last = Some(r);
    }
    times.sort_by(f64::total_cmp);
    (times[0], times[k / 2], last.expect("ran"))
}

/// Steps and wall time of the sweep over `angles` on `threads` threads.
fn sweep(angles: &[f64], threads: usize) -> (u64, usize, f64) {
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        ..ContactParams::default()
    };
    let one = |alpha: f64| {
        let mut p = ModelParams::default();
        p.column.height_final = p.column.height_initial;
        p.drive.slip = Some(SignalSpec::constant(0.0));
        p.drive.slip_angle = Some(SignalSpec::constant(alpha));
        // 20 revolutions of 2π·0.30/13.333 s, the last passage inside the run
        let duration = 19.5 * 2.0 * std::f64::consts::PI * 0.30 / 13.333_333_333_333_334;
        let m = Model::new(p, duration).expect("valid");
        let r = rolling(&m, &contact, &SolverOptions::default(), duration).expect("runs");
        (r.stats.steps, r.passages.len())
    };
    let t0 = Instant::now();
    let chunks: Vec<Vec<f64>> = (0..threads)
        .map(|k| angles.iter().copied().skip(k).step_by(threads).collect())
        .collect();
    let results: Vec<(u64, usize)> = std::thread::scope(|s| {
        let handles: Vec<_> = chunks
            .iter()
            .map(|c| s.spawn(move || c.iter().map(|&a| one(a)).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("thread"))
            .collect()
    });
    let wall = t0.elapsed().as_secs_f64();
    let steps = results.iter().map(|r| r.0).sum();
    let passages = results.iter().map(|r| r.1).sum();
    (steps, passages, wall)
}

fn main() {
    let angles: Vec<f64> = (-6..=6).map(|k| 2.0 * k as f64).collect();
    if let Ok(which) = std::env::var("SLUSHSIM_BENCH_ONCE") {
        for planar in [false, true] {
            if which == if planar { "planar" } else { "1d" } {
                let (r, t) = continuous(planar, 14.0);
                println!(
                    "{} continuous solve: {:.2} ms, {} steps",
                    if planar { "planar" } else { "1D" },
                    t * 1e3,
                    r.stats.steps
                );
            }
        }
        if which == "sweep" {
            let (steps, passages, wall) = sweep(&angles, 1);
            println!(
                "sweep: {passages} passages, {steps} steps, {:.1} ms",
                wall * 1e3
            );
        }
        return;
    }
    println!(
        "{:<40} {:>9} {:>10} {:>7} {:>8} {:>9}",
        "continuous reference run, 14 s", "best ms", "median ms", "steps", "rejected", "rhs"
    );
    for (label, interval) in [("1 ms output", 1e-3), ("solve only", 14.0)] {
        let mut best = [0.0; 2];
        for (k, planar) in [false, true].into_iter().enumerate() {
            let (b, m, r) = timed(15, || continuous(planar, interval));
            best[k] = b;
            println!(
                "{:<40} {:>9.3} {:>10.3} {:>7} {:>8} {:>9}",
                format!("{} {label}", if planar { "planar α = 4°," } else { "1D," }),
                b * 1e3,
                m * 1e3,
                r.stats.steps,
                r.stats.rejected_steps,
                r.stats.rhs_evals
            );
        }
        println!(
            "{:<40} {:>9.2}  (target <= 2.5)",
            format!("planar / 1D, {label}"),
            best[1] / best[0]
        );
    }
    println!();
    for threads in [2, 1] {
        let mut walls = Vec::new();
        let mut last = (0, 0);
        for _ in 0..5 {
            let (steps, passages, wall) = sweep(&angles, threads);
            walls.push(wall);
            last = (steps, passages);
        }
        walls.sort_by(f64::total_cmp);
        println!(
            "rolling sweep, 13 angles -12..12 deg x 20 passages, {threads} thread(s): {} passages, {} steps, best {:.1} ms, median {:.1} ms{}",
            last.1,
            last.0,
            walls[0] * 1e3,
            walls[walls.len() / 2] * 1e3,
            if threads == 2 {
                " (target <= 2000 ms)"
            } else {
                ""
            }
        );
    }
}
