//! Benchmark of `slushsim calibrate` (issue 9).
//!
//! `cargo bench --bench calibrate` calibrates 4 parameters (μ_v0, μ_v1, γ_v,
//! μ0) on the 14 s synthetic drum test of `measure synth` (1 kHz, seed 1,
//! drive channels low-passed at 20 Hz), 4 starts, and prints the model
//! runs, wall time and CPU time, then the same on a 14 s twin made by the
//! model (`measure synth --from-model` of the reference scenario), whose
//! truth is known.
//!
//! `SLUSHSIM_BENCH_COVERAGE=N cargo bench --bench calibrate` also runs the
//! coverage study: N noise seeds of a 3 s twin (1 kHz), 3 parameters (μ_v0,
//! γ_v, μ0) from a start away from the truth, with bootstrap intervals
//! (`SLUSHSIM_BENCH_BOOTSTRAP=B` replicates, default 20) and, with
//! `SLUSHSIM_BENCH_PROFILE=1`, profile intervals; it prints how often each
//! kind of 95 % interval contains the truth (tens of minutes).
//! `SLUSHSIM_BENCH_ONLY_COVERAGE=1` skips the 4-parameter timings.

use std::time::Instant;

use slushsim::calibrate::{Calibration, CalibrationOptions, calibrate, parse_fit_list};
use slushsim::measure::Measurement;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::synth::{SynthOptions, generate};
use slushsim::measure::twin::{TwinOptions, from_model};
use slushsim::scenario::{MeasurementSource, Scenario};

fn driven(mut sc: Scenario) -> Scenario {
    sc.measurement = Some(MeasurementSource {
        file: "bench.csv".into(),
        columns: Default::default(),
        units: Default::default(),
        dynamic_radius: None,
        cutoff_hz: Some(20.0),
        delimiter: None,
        decimal_comma: None,
        compare_from: None,
    });
    sc
}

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

fn report(what: &str, c: &Calibration, wall: f64, cpu: f64) {
    println!(
        "{what}: {} model runs ({} failed), wall {wall:.2} s, CPU {cpu:.2} s, {} threads; RMS {:.5}, {} minima",
        c.evaluations,
        c.failed_evaluations,
        rayon::current_num_threads(),
        c.residual_rms,
        c.minima.len()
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

fn timed(sc: &Scenario, m: &Measurement, o: &CalibrationOptions, what: &str) {
    let (t0, c0) = (Instant::now(), cpu_seconds());
    let c = calibrate(sc, m, o).expect("calibration runs");
    report(what, &c, t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
}

const FOUR: &str = "friction.mu_v0=0.2:0.5,friction.mu_v1=0.05:0.4,friction.gamma_v=0.1:3:log,viscosity.mu0=20:2000:log";

fn four_parameters() {
    let o = CalibrationOptions {
        parameters: parse_fit_list(FOUR).unwrap(),
        ..CalibrationOptions::default()
    };
    let synth = generate(&SynthOptions::default()).to_csv();
    let m = parse(&synth, "synth.csv", &ImportOptions::default()).unwrap();
    timed(
        &driven(Scenario::default()),
        &m,
        &o,
        "4 parameters, measure synth (14 s, 1 kHz)",
    );
    let tw = from_model(&Scenario::default(), "reference", &TwinOptions::default()).unwrap();
    let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).unwrap();
    timed(
        &driven(Scenario::default()),
        &m,
        &o,
        "4 parameters, twin of the reference (14 s, 1 kHz; truth 0.32, 0.20, 0.5, 200)",
    );
}

/// Whether `truth` lies in `ci`.
fn inside(ci: [f64; 2], truth: f64) -> bool {
    ci[0] <= truth && truth <= ci[1]
}

fn coverage(seeds: u64, replicates: usize, with_profile: bool) {
    let sc = Scenario::from_toml(
        "[run]\nduration = 3.0\n[drive]\nslip = { kind = \"ramp\", from = 0.0, to = 0.3, t_start = 0.0, t_end = 3.0 }\n",
        "short",
    )
    .unwrap();
    let truth = [0.32, 0.5, 200.0];
    let o = CalibrationOptions {
        parameters: parse_fit_list(
            "friction.mu_v0=0.2:0.5:0.27,friction.gamma_v=0.1:2:log:0.3,viscosity.mu0=50:1000:log:400",
        )
        .unwrap(),
        starts: 1,
        profile: with_profile,
        bootstrap: replicates,
        ..CalibrationOptions::default()
    };
    let (mut lin, mut prof, mut boot, mut total) = ([0usize; 3], [0usize; 3], [0usize; 3], 0);
    let mut pct = [0usize; 3];
    let mut z2 = [0.0; 3];
    let t0 = Instant::now();
    for seed in 1..=seeds {
        let tw = from_model(
            &sc,
            "short",
            &TwinOptions {
                seed,
                ..TwinOptions::default()
            },
        )
        .unwrap();
        let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).unwrap();
        // each twin its own bootstrap noise stream (as independent calibrations)
        let o = CalibrationOptions { seed, ..o.clone() };
        let c = match calibrate(&driven(sc.clone()), &m, &o) {
            Ok(c) => c,
            Err(e) => {
                println!("seed {seed}: {e}");
                continue;
            }
        };
        total += 1;
        let mut line = format!("seed {seed}:");
        for (k, p) in c.parameters.iter().enumerate() {
            let in_l = inside(p.ci95, truth[k]);
            lin[k] += in_l as usize;
            // z-score of the linearised interval (in u = value or logarithm)
            let u = |v: f64| if k == 0 { v } else { v.ln() };
            let half = (u(p.ci95[1]) - u(p.ci95[0])) / 2.0 / 1.96;
            z2[k] += ((u(p.value) - u(truth[k])) / half).powi(2);
            line.push_str(&format!(
                " {} {:.5} lin {}",
                p.key.rsplit('.').next().unwrap(),
                p.value,
                if in_l { "in" } else { "OUT" },
            ));
            if let Some(pi) = &p.profile_ci95 {
                let i = inside([pi.lower, pi.upper], truth[k]);
                prof[k] += i as usize;
                line.push_str(if i { " prof in" } else { " prof OUT" });
            }
            if let Some(b) = &p.bootstrap_ci95 {
                let i = inside(b.ci95, truth[k]);
                boot[k] += i as usize;
                let ip = inside(b.percentile_ci95, truth[k]);
                pct[k] += ip as usize;
                line.push_str(&format!(
                    " boot {} (x{:.2}) pct {}",
                    if i { "in" } else { "OUT" },
                    (b.ci95[1] - b.ci95[0]) / (p.ci95[1] - p.ci95[0]),
                    if ip { "in" } else { "OUT" },
                ));
            }
        }
        println!("{line}");
    }
    let n = total.max(1) as f64;
    println!(
        "coverage over {total} seeds ({:.0} s, {replicates} bootstrap replicates each): linearised {:?}, profile {}, bootstrap {:?}, bootstrap percentiles {:?} of {total} (mu_v0, gamma_v, mu0)",
        t0.elapsed().as_secs_f64(),
        lin,
        if with_profile {
            format!("{prof:?}")
        } else {
            "(not run)".to_string()
        },
        boot,
        pct
    );
    println!(
        "  sd of (estimate - truth)/linearised se: mu_v0 {:.2}, gamma_v {:.2}, mu0 {:.2}",
        (z2[0] / n).sqrt(),
        (z2[1] / n).sqrt(),
        (z2[2] / n).sqrt()
    );
    let all = |c: [usize; 3]| c.iter().sum::<usize>() as f64 / (3.0 * n);
    println!(
        "  overall: linearised {:.1} %, profile {}, bootstrap {:.1} %, bootstrap percentiles {:.1} %",
        100.0 * all(lin),
        if with_profile {
            format!("{:.1} %", 100.0 * all(prof))
        } else {
            "(not run)".to_string()
        },
        100.0 * all(boot),
        100.0 * all(pct)
    );
}

fn main() {
    if std::env::var("SLUSHSIM_BENCH_ONLY_COVERAGE").is_err() {
        four_parameters();
    }
    if let Some(n) = std::env::var("SLUSHSIM_BENCH_COVERAGE")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        let replicates = std::env::var("SLUSHSIM_BENCH_BOOTSTRAP")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(20);
        let with_profile = std::env::var("SLUSHSIM_BENCH_PROFILE").is_ok_and(|v| v == "1");
        coverage(n, replicates, with_profile);
    }
}
