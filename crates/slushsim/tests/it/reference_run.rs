//! The full 14 s reference run (docs/model.md §11), sliding phase included,
//! against the independent NumPy/SciPy implementation `bench/scipy_lsoda.py`
//! (LSODA at rtol 1e-12, atol 1e-14; its values at rtol 1e-10 agree with
//! these to 2.5e-9): layer and sub-block velocities, the force coefficient
//! μ_T = F_T/F_n and the cumulative heat E_i at 1, 5, 6.792 (the peak), 8, 11
//! and 14 s. The expected values are in `reference_values.rs`, with the
//! command that made them.

use slushsim::model::{Model, ModelParams};
use slushsim::run::{Recorder, RunOptions, run};
use slushsim::solver::SolverOptions;

use crate::reference_values::REFERENCE;

const N: usize = 9;

/// Largest relative difference of (v_i, v_b), μ_T and E_i against SciPy.
fn worst(rec: &Recorder) -> [f64; 3] {
    let mut w = [0.0f64; 3];
    for row in REFERENCE.iter() {
        let k = (row[0] * 1e3).round() as usize;
        assert!((rec.t[k] - row[0]).abs() < 1e-12);
        let rel = |got: f64, want: f64| ((got - want) / want).abs();
        for i in 0..N {
            w[0] = w[0].max(rel(rec.v[i][k], row[1 + i]));
            w[2] = w[2].max(rel(rec.heat[i][k], row[N + 3 + i]));
        }
        w[0] = w[0].max(rel(rec.v_b[k], row[N + 1]));
        w[1] = w[1].max(rel(rec.force_coefficient[k], row[N + 2]));
    }
    w
}

fn solve(so: &SolverOptions) -> Recorder {
    let ro = RunOptions::default();
    let m = Model::new(ModelParams::default(), ro.duration).unwrap();
    let mut rec = Recorder::default();
    run(&m, &ro, so, &mut rec).unwrap();
    rec
}

#[test]
fn reference_run_agrees_with_the_scipy_script_at_six_instants() {
    // Measured (largest relative difference of v_i and v_b; μ_T; E_i; printed
    // by `cargo test --release --test it reference_run -- --nocapture`):
    // default solver (rodas4, rtol 1e-8, atol 1e-10): 1.3e-8, 1.1e-7, 5.8e-6;
    // rtol 1e-11, atol 1e-13: 4.2e-11, 3.1e-11, 2.1e-9.
    let [v, mu, e] = worst(&solve(&SolverOptions::default()));
    eprintln!("default solver: v {v:.1e}, mu_T {mu:.1e}, E_i {e:.1e}");
    assert!(
        v < 3e-8 && mu < 3e-7 && e < 1.5e-5,
        "default: {v:e} {mu:e} {e:e}"
    );
    let tight = SolverOptions {
        rtol: Some(1e-11),
        atol: Some(1e-13),
        ..SolverOptions::default()
    };
    let [v, mu, e] = worst(&solve(&tight));
    eprintln!("rtol 1e-11: v {v:.1e}, mu_T {mu:.1e}, E_i {e:.1e}");
    assert!(
        v < 2e-10 && mu < 2e-10 && e < 1e-8,
        "tight: {v:e} {mu:e} {e:e}"
    );
}

#[test]
fn the_reference_instants_show_stick_then_sliding() {
    // the expected values themselves: the sub-block follows the top layer
    // before the peak (6.792 s) and slides after it (docs/model.md §13, C2 and C4)
    for row in REFERENCE.iter() {
        let slip = (row[N + 1] - row[N]).abs() / (48.0 / 3.6);
        if row[0] < 6.79 {
            assert!(slip < 0.01, "t = {}: {slip}", row[0]);
        } else if row[0] > 7.0 {
            assert!(slip > 0.01, "t = {}: {slip}", row[0]);
        }
    }
    let peak = REFERENCE.iter().find(|r| r[0] == 6.792).unwrap();
    assert!(REFERENCE.iter().all(|r| r[N + 2] <= peak[N + 2]));
}

/// The reference run's peak F_T/F_n is the breakaway: the sub-block slips
/// past the maximum of the friction law `μ_f(Δv)·s(Δv)` under the constant
/// load, so the peak the run reports is that maximum (docs/model.md §5),
/// found here by a golden section on the law's formula written out, not
/// through the crate. A tracker that kept only its quadrature nodes, or
/// the largest 1 ms sample (0.297793289, 8e-8 below), fails.
#[test]
fn the_reference_peak_is_the_friction_laws_maximum() {
    let p = ModelParams::default();
    let f = &p.friction;
    let ro = RunOptions {
        output_interval: 0.1,
        ..RunOptions::default()
    };
    let m = Model::new(p.clone(), ro.duration).unwrap();
    // the drive's contact pressure, constant over the reference run
    let pressure = m.contact_pressure(0.0);
    assert_eq!(pressure, m.contact_pressure(6.8));
    let law = |dv: f64| {
        let fv = f.mu_v1 + (f.mu_v0 - f.mu_v1) * (-f.gamma_v * dv).exp();
        let fp = f.mu_p1 + (f.mu_p0 - f.mu_p1) * (-f.gamma_p * pressure).exp();
        fv * fp * (dv / f.epsilon_v).tanh()
    };
    let (mut lo, mut hi) = (0.0, 50.0 * f.epsilon_v);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (x1, x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if law(x1) > law(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let max = law(0.5 * (lo + hi));
    let mut rec = Recorder::default();
    let res = run(&m, &ro, &SolverOptions::default(), &mut rec).unwrap();
    let peak = res.peak.force_coefficient;
    eprintln!("peak {peak:.17}, law maximum {max:.17}");
    assert!(
        ((peak - max) / max).abs() < 1e-13,
        "peak {peak:e} against the law's maximum {max:e}"
    );
}
