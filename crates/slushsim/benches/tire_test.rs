//! Speed of the virtual tire test (issue 26: the default test ≤ 30 s on 2
//! cores, the MF 6.1 fit ≤ 2 s): the reference scenario over the default
//! `[tire_test]` matrix (5 loads 0.5–1.5 × FNOMIN × (13 κ at α = 0, 12 more
//! α at κ = 0, κ sweeps of 12 at α = 2°, 4°, 8°) = 305 conditions) on 2
//! threads through the study machinery, then the fit of its points alone.
//!
//! `cargo bench --bench tire_test` prints the wall time, the runs and the
//! passages of the test, the wall time of the fit (3 times), and a profile
//! of the fit by groups: the pure-slip points only (longitudinal, lateral
//! and aligning groups), then all (the combined groups added).

use std::time::Instant;

use slushsim::scenario::Scenario;
use slushsim::study::Quiet;
use slushsim::tire::{FitOptions, TirePoint, fit_mf61};
use slushsim::tiretest::{TireTestOptions, TireTestOutcome, run};

fn main() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let opts = TireTestOptions {
        threads: Some(2),
        figures: false,
        ..TireTestOptions::new(dir.path())
    };
    let t0 = Instant::now();
    let r = match run(&Scenario::default(), "reference", &opts, &Quiet).expect("the test runs") {
        TireTestOutcome::Complete { result, .. } => result,
        TireTestOutcome::Shard(_) => unreachable!("no shard"),
    };
    let s = t0.elapsed().as_secs_f64();
    println!(
        "tire_test default: {} runs, {} passages, {s:.3} s on 2 threads including the fit and the files (target <= 30 s); runs' own wall time {:.3} s",
        r.runs, r.passages, r.run_wall_total_s
    );
    let points: Vec<TirePoint> = r
        .conditions
        .iter()
        .map(|c| TirePoint {
            fz: c.fz,
            kappa: c.condition.kappa,
            alpha: c.condition.alpha_deg.to_radians(),
            fx: Some(c.mu_bar_x * c.fz),
            fy: Some(c.mu_bar_y * c.fz),
            mz: Some(c.aligning_moment * c.fz),
        })
        .collect();
    for k in 1..=3 {
        let t0 = Instant::now();
        let f = fit_mf61(&points, &FitOptions::new(r.fnomin, r.radius, r.speed)).expect("a fit");
        println!(
            "tire_test fit {k}: {} points, {} coefficients fitted, {} iterations, {:.3} s (target <= 2 s)",
            points.len(),
            f.fitted.len(),
            f.iterations,
            t0.elapsed().as_secs_f64()
        );
    }
    let pure: Vec<TirePoint> = points
        .iter()
        .copied()
        .filter(|p| p.kappa == 0.0 || p.alpha == 0.0)
        .collect();
    let long: Vec<TirePoint> = points.iter().copied().filter(|p| p.alpha == 0.0).collect();
    for (what, pts) in [
        ("pure longitudinal", &long),
        ("pure slip", &pure),
        ("all", &points),
    ] {
        let t0 = Instant::now();
        let f = fit_mf61(pts, &FitOptions::new(r.fnomin, r.radius, r.speed)).expect("a fit");
        println!(
            "tire_test fit profile, {what} points: {} points, {} iterations, {:.3} s",
            pts.len(),
            f.iterations,
            t0.elapsed().as_secs_f64()
        );
    }
}
