//! Benchmark of `slushsim calibrate` on the 14 s, 1 kHz twin of issue 24:
//! the reference scenario with `friction.mu_v0 = 0.35`, `friction.gamma_v =
//! 0.8`, made by `measure synth --from-model` (noise on F_z, F_x and both
//! speeds, as the command adds it), calibrated with the default options.
//!
//! `cargo bench --bench calibrate` times the two configurations of the
//! issue on the seed-3 twin and prints runs, wall and CPU time and the
//! result:
//!
//! - 2 parameters: `friction.mu_v0=0.25:0.45,friction.gamma_v=0.1:2.0`;
//! - 4 parameters: `friction.mu_v0=0.2:0.5,friction.mu_v1=0.05:0.4,
//!   friction.gamma_v=0.1:3:log,viscosity.mu0=20:2000:log`.
//!
//! `SLUSHSIM_BENCH_COVERAGE=N cargo bench --bench calibrate` runs the
//! coverage study instead: N twins (noise seeds 101, 102, …) per
//! configuration, and prints for every parameter how often the default 95 %
//! interval contains the truth, the mean error (the bias) and its standard
//! deviation, and the mean |error|/se (about 0.8 for a right se).
//! `SLUSHSIM_BENCH_CONFIG=2` or `=4` runs one configuration only.
//! `SLUSHSIM_BENCH_METHOD=rodas5p` (or any `solver.method` name) sets the
//! solver method of the calibrated scenario (the twin is always made with
//! the default, rodas4); unset, rodas4.

use std::time::Instant;

use slushsim::calibrate::{Calibration, CalibrationOptions, calibrate, parse_fit_list};
use slushsim::measure::Measurement;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::twin::{TwinOptions, from_model};
use slushsim::scenario::Scenario;
use slushsim::setup::file_source;

const TWO: &str = "friction.mu_v0=0.25:0.45,friction.gamma_v=0.1:2.0";
const TWO_TRUTH: [f64; 2] = [0.35, 0.8];
const FOUR: &str = "friction.mu_v0=0.2:0.5,friction.mu_v1=0.05:0.4,friction.gamma_v=0.1:3:log,viscosity.mu0=20:2000:log";
const FOUR_TRUTH: [f64; 4] = [0.35, 0.2, 0.8, 200.0];

fn cpu_seconds() -> f64 {
    // utime + stime of this process from /proc (Linux); NaN elsewhere
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let f: Vec<&str> = s.rsplit(") ").next()?.split(' ').collect();
            let u: f64 = f.get(11)?.parse().ok()?;
            let k: f64 = f.get(12)?.parse().ok()?;
            Some((u + k) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

/// The truth scenario and its twin of noise seed `seed`, as the issue's
/// `measure synth --from-model truth.toml --seed SEED` makes it.
fn twin(seed: u64) -> (Scenario, Measurement) {
    let mut sc = Scenario::default();
    sc.friction.mu_v0 = 0.35;
    sc.friction.gamma_v = 0.8;
    let mut to = TwinOptions {
        seed,
        ..TwinOptions::default()
    };
    // SLUSHSIM_BENCH_NOISE=FZ,FX,WT,WD: other noise levels (diagnosis)
    if let Ok(v) = std::env::var("SLUSHSIM_BENCH_NOISE") {
        let x: Vec<f64> = v.split(',').filter_map(|s| s.parse().ok()).collect();
        if let [a, b, c, d] = x[..] {
            to.noise = [a, b, c, d];
        }
    }
    let tw = from_model(&sc, "truth.toml", &to).expect("the twin runs");
    let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).expect("the twin reads");
    // the calibrated scenario: the reference, driven by the twin
    let mut base = Scenario {
        measurement: Some(file_source("twin.csv")),
        ..Scenario::default()
    };
    if let Ok(name) = std::env::var("SLUSHSIM_BENCH_METHOD") {
        base.solver.method = serde_json::from_value(serde_json::Value::String(name.clone()))
            .unwrap_or_else(|e| panic!("SLUSHSIM_BENCH_METHOD={name}: {e}"));
    }
    (base, m)
}

fn options(fit: &str) -> CalibrationOptions {
    let mut o = CalibrationOptions {
        parameters: parse_fit_list(fit).expect("valid fit list"),
        ..CalibrationOptions::default()
    };
    // SLUSHSIM_BENCH_RTOL: another tolerance of the fit's runs (diagnosis)
    if let Some(r) = std::env::var("SLUSHSIM_BENCH_RTOL")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        o.rtol = r;
        o.atol = r * 1e-2;
    }
    o
}

fn report(what: &str, c: &Calibration, wall: f64, cpu: f64) {
    println!(
        "{what}: {} model runs ({} failed), wall {wall:.2} s, CPU {cpu:.2} s, {} threads; residual {:.2} x noise, {} minima, {} warnings",
        c.evaluations,
        c.failed_evaluations,
        rayon::current_num_threads(),
        c.residual_to_noise,
        c.minima.len(),
        c.warnings.len()
    );
    for p in &c.parameters {
        println!(
            "  {:<24} {:<12.6} ± {:.2e}  95 % [{:.6}, {:.6}]",
            p.key, p.value, p.standard_error, p.ci95[0], p.ci95[1]
        );
    }
    for w in &c.warnings {
        println!("  warning: {}", w.message);
    }
}

fn timed(fit: &str, what: &str) {
    let (sc, m) = twin(3);
    let o = options(fit);
    let (t0, c0) = (Instant::now(), cpu_seconds());
    let c = calibrate(&sc, &m, &o).expect("calibration runs");
    report(what, &c, t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
}

fn coverage(fit: &str, truth: &[f64], seeds: u64, what: &str) {
    let o = options(fit);
    let p = truth.len();
    let mut covered = vec![0usize; p];
    let mut err = vec![Vec::new(); p];
    let mut z = vec![Vec::new(); p];
    let (t0, c0) = (Instant::now(), cpu_seconds());
    let mut done = 0usize;
    for seed in 101..101 + seeds {
        let (sc, m) = twin(seed);
        let c = match calibrate(&sc, &m, &o) {
            Ok(c) => c,
            Err(e) => {
                println!("  seed {seed}: failed: {e}");
                continue;
            }
        };
        done += 1;
        let mut line = format!("  seed {seed}:");
        for (k, q) in c.parameters.iter().enumerate() {
            let inside = q.ci95[0] <= truth[k] && truth[k] <= q.ci95[1];
            covered[k] += inside as usize;
            err[k].push(q.value - truth[k]);
            z[k].push(((q.value - truth[k]) / q.standard_error).abs());
            line.push_str(&format!(
                " {} {:.5} [{:.5}, {:.5}]{}",
                q.key.rsplit('.').next().unwrap_or(&q.key),
                q.value,
                q.ci95[0],
                q.ci95[1],
                if inside { "" } else { " MISS" }
            ));
        }
        println!("{line}; {:.1} s, {} runs", c.wall_s, c.evaluations);
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "{what}: {done} twins in {wall:.1} s wall, {:.1} s CPU ({:.1} s a calibration)",
        cpu_seconds() - c0,
        wall / done.max(1) as f64
    );
    let keys = parse_fit_list(fit).expect("valid");
    for k in 0..p {
        let n = err[k].len().max(1) as f64;
        let mean = err[k].iter().sum::<f64>() / n;
        let sd =
            (err[k].iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let mz = z[k].iter().sum::<f64>() / n;
        println!(
            "  {:<24} truth {:<8} covered {}/{done} ({:.0} %), bias {mean:+.3e} (sd of the errors {sd:.3e}), mean |error|/se {mz:.2}",
            keys[k].key,
            truth[k],
            covered[k],
            100.0 * covered[k] as f64 / done.max(1) as f64
        );
    }
}

fn main() {
    let config = std::env::var("SLUSHSIM_BENCH_CONFIG").ok();
    let run2 = config.as_deref() != Some("4");
    let run4 = config.as_deref() != Some("2");
    match std::env::var("SLUSHSIM_BENCH_COVERAGE")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
    {
        Some(n) => {
            if run2 {
                coverage(TWO, &TWO_TRUTH, n, "coverage, 2 parameters");
            }
            if run4 {
                coverage(FOUR, &FOUR_TRUTH, n, "coverage, 4 parameters");
            }
        }
        None => {
            if run2 {
                timed(TWO, "2 parameters, seed-3 twin");
            }
            if run4 {
                timed(FOUR, "4 parameters, seed-3 twin");
            }
        }
    }
}
