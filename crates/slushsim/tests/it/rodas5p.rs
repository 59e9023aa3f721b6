//! The reference run (docs/model.md §11, 14 s) with `solver.method = "rodas5p"`
//! at the default tolerances: the paper's claims C1–C4, the energy budget,
//! and the agreement with the independent SciPy script at its six instants
//! (`reference_values.rs`), the checks the rodas4 reference run has
//! (`physics.rs`, `reference_run.rs`).

use slushsim::model::{Model, ModelParams};
use slushsim::run::{Recorder, RunOptions, RunResult, run};
use slushsim::solver::{Method, SolverOptions};

use crate::reference_values::REFERENCE;

const N: usize = 9;

fn solve() -> (Recorder, RunResult) {
    let ro = RunOptions::default();
    let so = SolverOptions {
        method: Method::Rodas5p,
        ..SolverOptions::default()
    };
    let m = Model::new(ModelParams::default(), ro.duration).unwrap();
    let mut rec = Recorder::default();
    let res = run(&m, &ro, &so, &mut rec).unwrap();
    (rec, res)
}

/// Measured: 284 steps (23 rejected), 2717 right-hand sides (rodas4 449,
/// 23, 3258); relative energy residual 9.2e-10 (rodas4 1.1e-8); against
/// SciPy's LSODA at rtol 1e-12 the largest relative difference of v_i and
/// v_b 9.8e-9, of μ_T 2.6e-8, of E_i 7.8e-7 at the six instants (printed
/// by `cargo test --release --test it rodas5p -- --nocapture`). Between
/// the six instants the 1 ms samples, read off the dense output inside
/// steps of up to 0.1 s, are less accurate than rodas4's (1.6e-6 in v_4 at
/// 1.75 s; docs/decisions.md, "A fifth-order Rosenbrock method").
#[test]
fn rodas5p_reference_run_passes_the_claims_and_closes_the_budget() {
    let (rec, res) = solve();
    assert_eq!(res.stats.steps, 284, "{:?}", res.stats);
    for c in &res.claims {
        assert!(c.pass, "{} failed: {}", c.id, c.detail);
    }
    assert!(rec.claims().iter().all(|c| c.pass));
    let mu = res.peak.force_coefficient;
    assert!((0.27..=0.33).contains(&mu), "{mu}");
    let b = res.budget;
    assert!(b.relative_residual.abs() < 1e-8, "{b:?}");
    let worst = rec
        .energy_residual
        .iter()
        .fold(0.0f64, |a, r| a.max(r.abs()));
    assert!(worst < 1e-6 * b.gross_input, "{worst}");
    let s: f64 = res.heat_per_layer.iter().sum();
    assert!((s - b.friction_heat).abs() < 1e-12 * s);
    // against the SciPy reference at its six instants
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
    eprintln!(
        "rodas5p: {:?}; v {:.1e}, mu_T {:.1e}, E_i {:.1e}; residual {:.1e}",
        res.stats, w[0], w[1], w[2], b.relative_residual
    );
    assert!(
        w[0] < 3e-8 && w[1] < 3e-7 && w[2] < 1.5e-5,
        "against SciPy: {w:?}"
    );
}
