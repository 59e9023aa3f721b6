//! Study throughput (issue 8): a Sobol' design of the reference scenario, 4
//! parameters, N = 171 base samples (N·(k+2) = 1026 runs, the nearest to
//! 1024), output every 0.1 s (the metrics need the peak and the end).
//!
//! `cargo bench --bench study` prints the best of 3 of: the bare solves of
//! all 1026 scenarios (built beforehand, `run::run` with an observer that
//! does nothing, one thread), and the whole study (`study::execute`: set the
//! keys, build, run with the metrics observer, format and append the row) on
//! 1 and on 2 threads; the study's overhead per run against the bare solve,
//! and the speed-up from 1 to 2 threads.
//!
//! `SLUSHSIM_BENCH_ONCE=N valgrind --tool=callgrind target/release/deps/study-HASH`
//! runs the same study with N base samples (6·N runs) once on one thread,
//! for an instruction count per run that does not depend on the load.
//!
//! `SLUSHSIM_BENCH_METHOD=rodas5p` (or any `solver.method` name) sets the
//! solver method of the plan's base scenario (an inline `[solver]` section
//! of the study file), in both modes; unset, the scenario's default
//! (`rodas4`). `SLUSHSIM_BENCH_RTOL=1e-7` sets `solver.rtol` there in
//! the same way (unset, the default 1e-8). Compare methods and tolerances
//! only in back-to-back pairs on one build.

use std::path::Path;
use std::time::Instant;

use slushsim::model::Model;
use slushsim::run::{Observer, Sample, run};
use slushsim::study::{ExecOptions, Plan, Quiet, execute, parse_study};

const PLAN: &str = r#"
[run]
output_interval = 0.1
[design]
kind = "sobol"
n = 171
seed = 1
[[parameter]]
key = "column.height_initial"
distribution = "uniform"
low = 0.02
high = 0.06
[[parameter]]
key = "drive.drum_speed"
from = 8.0
to = 20.0
[[parameter]]
key = "friction.mu_v0"
distribution = "normal"
mean = 0.32
sd = 0.03
[[parameter]]
key = "viscosity.mu0"
distribution = "log_uniform"
low = 50.0
high = 800.0
"#;

struct Null;
impl Observer for Null {
    fn on_sample(&mut self, _: &Model, _: &Sample) -> Result<(), slushsim::run::ObserverError> {
        Ok(())
    }
    /// The bare solve is the solve a study needs: no melting (as
    /// `MetricsObserver` declines it).
    fn wants_melting(&self) -> bool {
        false
    }
}

/// CPU time of this process so far [s] (utime + stime of /proc/self/stat,
/// in clock ticks of 10 ms): unlike the wall time, not inflated by other
/// processes on a shared machine.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |p| p.1);
    let f: Vec<f64> = after
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // fields 14 and 15 of the file; 12 and 13 after the command name
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

/// Best of 3 of (wall, CPU) seconds.
fn best<F: FnMut()>(mut f: F) -> (f64, f64) {
    let mut b = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let (t0, c0) = (Instant::now(), cpu_s());
        f();
        b.0 = b.0.min(t0.elapsed().as_secs_f64());
        b.1 = b.1.min(cpu_s() - c0);
    }
    b
}

fn study(plan: &Plan, threads: usize) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("study");
    let o = execute(
        plan,
        Path::new(&out),
        &ExecOptions {
            shard: None,
            threads: Some(threads),
        },
        &Quiet,
    )
    .expect("the study runs");
    assert_eq!(o.ran, plan.len());
}

/// The study file: [`PLAN`] with `n` base samples, and the solver method
/// of `SLUSHSIM_BENCH_METHOD` and the relative tolerance of
/// `SLUSHSIM_BENCH_RTOL` where they are set.
fn plan_text(n: usize) -> String {
    let mut text = PLAN.replace("n = 171", &format!("n = {n}"));
    let method = std::env::var("SLUSHSIM_BENCH_METHOD").ok();
    let rtol = std::env::var("SLUSHSIM_BENCH_RTOL").ok();
    if method.is_some() || rtol.is_some() {
        text.push_str("[solver]\n");
    }
    if let Some(m) = method {
        text.push_str(&format!("method = \"{m}\"\n"));
    }
    if let Some(r) = rtol {
        text.push_str(&format!("rtol = {r}\n"));
    }
    text
}

fn main() {
    // SLUSHSIM_BENCH_ONCE=N: the study of N base samples (N·6 runs) once on
    // one thread and nothing else, for instruction counts that do not depend
    // on the machine's load (`valgrind --tool=callgrind`)
    if let Some(n) = std::env::var("SLUSHSIM_BENCH_ONCE")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        let file = parse_study(&plan_text(n), "bench", Path::new("")).expect("valid study");
        let plan = Plan::new(&file).expect("valid plan");
        study(&plan, 1);
        println!(
            "study of {} runs ({}, rtol {:e}), once, 1 thread",
            plan.len(),
            file.base.solver.method.name(),
            file.base.solver.rtol()
        );
        return;
    }
    let file = parse_study(&plan_text(171), "bench", Path::new("")).expect("valid study");
    let plan = Plan::new(&file).expect("valid plan");
    let n = plan.len();
    let cases: Vec<_> = (0..n)
        .map(|i| {
            let sc = plan.scenario(i).expect("valid point");
            let m = sc.build("bench").expect("valid scenario");
            (sc, m)
        })
        .collect();
    let bare = best(|| {
        for (sc, m) in &cases {
            run(m, &sc.run, &sc.solver, &mut Null).expect("runs");
        }
    });
    let setup = best(|| {
        for i in 0..n {
            let sc = plan.scenario(i).expect("valid point");
            sc.build("bench").expect("valid scenario");
        }
    });
    let one = best(|| study(&plan, 1));
    let two = best(|| study(&plan, 2));
    println!(
        "study benchmark: Sobol' design, 4 parameters, {n} runs of the 14 s reference, output every 0.1 s, {} at rtol {:e}",
        file.base.solver.method.name(),
        file.base.solver.rtol()
    );
    println!("| what | wall time | runs/s | wall per run | CPU per run |");
    println!("|---|---|---|---|---|");
    for (what, (w, c)) in [
        ("bare solves, 1 thread", bare),
        ("set keys + build only, 1 thread", setup),
        ("study, 1 thread", one),
        ("study, 2 threads", two),
    ] {
        println!(
            "| {what} | {w:.3} s | {:.0} | {:.3} ms | {:.3} ms |",
            n as f64 / w,
            1e3 * w / n as f64,
            1e3 * c / n as f64
        );
    }
    println!(
        "study overhead per run against the bare solve: {:.1} % of wall time, {:.1} % of CPU time; speed-up 1 -> 2 threads: {:.2}x",
        100.0 * (one.0 - bare.0) / bare.0,
        100.0 * (one.1 - bare.1) / bare.1,
        one.0 / two.0
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average during the benchmark: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
}
