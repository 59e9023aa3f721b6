//! Known answers and invariants of the whole model (issue 2's verification list).

use slushsim::model::*;
use slushsim::run::{Recorder, RunOptions, RunResult, run};
use slushsim::solver::{Method, SolverOptions};

fn solve(p: ModelParams, ro: &RunOptions, so: &SolverOptions) -> (Recorder, RunResult) {
    let m = Model::new(p, ro.duration).unwrap();
    let mut rec = Recorder::default();
    let res = run(&m, ro, so, &mut rec).unwrap();
    (rec, res)
}

fn reference() -> (Recorder, RunResult) {
    solve(
        ModelParams::default(),
        &RunOptions::default(),
        &SolverOptions::default(),
    )
}

#[test]
fn constant_viscosity_steady_state_is_exact_couette_flow() {
    // a = 0 (μ = μ0), no layer damping, constant height and drive
    let mut p = ModelParams::default();
    p.viscosity.a = 0.0;
    p.layer_damping.coefficient = 0.0;
    p.column.height_final = p.column.height_initial;
    p.drive.slip = Some(SignalSpec::constant(0.05));
    // the centrifugal term would add m ω² d to the spring balance below
    p.sub_block.centrifugal = false;
    let ro = RunOptions {
        duration: 2.0,
        output_interval: 0.01,
    };
    let (rec, _) = solve(p.clone(), &ro, &SolverOptions::default());
    let n = p.column.layers;
    let last = rec.len() - 1;
    let vdr = REFERENCE_DRUM_SPEED;
    let vt = vdr * 1.05;
    let h = p.column.height_initial;
    let dh = h / n as f64;
    let area = p.sub_block.contact_area;
    // closed form: uniform stress τ, v(y) = V_dr + τ y / μ0 at the layer centres
    // y_i = (i − ½) Δh, and the contact carries τ A = Φ(V_T − v_N) with the
    // sub-block at V_T. Solve the scalar balance for v_N by bisection.
    let fric = slushsim::model::laws::Friction::new(&p.friction);
    let f_n = 4000.0 * area / p.sub_block.print_area;
    let yn = (n as f64 - 0.5) * dh;
    let balance = |vn: f64| {
        p.viscosity.mu0 * area * (vn - vdr) / yn - fric.contact(vt - vn, f_n, f_n / area).force
    };
    let (mut lo, mut hi) = (vdr, vt);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if balance(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let vn = 0.5 * (lo + hi);
    for i in 0..n {
        let exact = vdr + (vn - vdr) * (i as f64 + 0.5) / (n as f64 - 0.5);
        let got = rec.v[i][last];
        assert!(
            (got - exact).abs() < 1e-9 * vdr,
            "layer {}: {got} vs {exact}",
            i + 1
        );
    }
    assert!((rec.v_b[last] - vt).abs() < 1e-9 * vt);
    // spring carries the friction force: −k d = Φ
    let phi = fric.contact(vt - vn, f_n, f_n / area).force;
    assert!((-p.sub_block.stiffness * rec.deflection[last] - phi).abs() < 1e-8 * phi);
}

#[test]
fn sub_block_alone_is_the_analytic_damped_oscillator() {
    let mut p = ModelParams::default();
    p.friction.mu_v0 = 0.0;
    p.friction.mu_v1 = 0.0;
    p.sub_block.centrifugal = false;
    p.drive.tire_speed = Some(SignalSpec::constant(14.0));
    let u0 = 0.05;
    p.initial.sub_block_velocity = Some(14.0 + u0);
    let ro = RunOptions {
        duration: 0.01,
        output_interval: 1e-5,
    };
    // tolerances well below the 1e-6 asserted (the deflection is only ~1e-5 m)
    let tight = SolverOptions {
        rtol: Some(1e-10),
        atol: Some(1e-14),
        ..SolverOptions::default()
    };
    let (rec, _) = solve(p.clone(), &ro, &tight);
    let (m, k, c) = (p.sub_block.mass, p.sub_block.stiffness, p.sub_block.damping);
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    assert!(zeta < 1.0);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let mut worst: f64 = 0.0;
    for j in 0..rec.len() {
        let t = rec.t[j];
        let e = (-zeta * wn * t).exp();
        let d = u0 / wd * e * (wd * t).sin();
        let u = u0 * e * ((wd * t).cos() - zeta * wn / wd * (wd * t).sin());
        worst = worst.max((rec.deflection[j] - d).abs() / (u0 / wd));
        worst = worst.max((rec.v_b[j] - 14.0 - u).abs() / u0);
    }
    assert!(worst < 1e-6, "relative error {worst}");
}

#[test]
fn energy_budget_closes_on_the_reference_run() {
    let (rec, res) = reference();
    let b = res.budget;
    assert!(b.relative_residual.abs() < 1e-6, "{b:?}");
    assert!(b.gross_input > 100.0);
    // the gross input is ∫ (|P_drum| + |P_carcass| + |P_cf|) dt: over each
    // sample interval the sum of the three works' magnitudes where no power
    // changes sign inside it, more where one does. Summed over the run the
    // excess is 5.1e-6 J (measured); the centrifugal work, −0.12 J, counted
    // with its sign instead of its magnitude would make it −0.25 J
    let slack: f64 = rec
        .budget
        .windows(2)
        .map(|w| {
            let d = |k: usize| w[1][k] - w[0][k];
            d(QuadLayout::GROSS_INPUT)
                - d(QuadLayout::DRUM).abs()
                - d(QuadLayout::CARCASS).abs()
                - d(QuadLayout::CENTRIFUGAL).abs()
        })
        .sum();
    assert!(slack.abs() < 1e-4, "{slack} J");
    // the per-sample residual stays at that level along the run
    let worst = rec
        .energy_residual
        .iter()
        .fold(0.0f64, |a, r| a.max(r.abs()));
    assert!(worst < 1e-6 * b.gross_input, "{worst}");
    // frictional heat is the sum of the layers'
    let s: f64 = res.heat_per_layer.iter().sum();
    assert!((s - b.friction_heat).abs() < 1e-12 * s);
    // every contact counted once: Q_i = P_{i-1}, Q_N = P_{N-1} + P_T, all >= 0
    let n = rec.v.len();
    for k in 0..rec.len() {
        for i in 0..n - 1 {
            assert_eq!(rec.heat_flow[i][k], rec.interface_heat[i][k]);
            assert!(rec.interface_heat[i][k] >= 0.0);
        }
        let top = rec.interface_heat[n - 1][k] + rec.contact_heat[k];
        assert!((rec.heat_flow[n - 1][k] - top).abs() <= 1e-12 * top.max(1e-300));
        assert!(rec.contact_heat[k] >= 0.0);
    }
    // the contact's share integrates to the budget's contact heat
    assert!(b.contact_heat > 0.5 * b.friction_heat && b.contact_heat < b.friction_heat);
}

#[test]
fn energy_budget_closes_with_compaction_and_exponential_height() {
    let mut p = ModelParams::default();
    p.column.compaction_exponent = 0.6;
    p.column.height_profile = HeightProfile::Exponential;
    p.column.height_time_constant = 3.0;
    let (_, res) = solve(p, &RunOptions::default(), &SolverOptions::default());
    let b = res.budget;
    assert!(
        b.mass_change.abs() > 1e-3,
        "mass change must take part: {b:?}"
    );
    assert!(b.relative_residual.abs() < 1e-6, "{b:?}");
}

#[test]
fn energy_residual_tracks_the_integration_error() {
    // the residual is a measure of integration error, not a number that is
    // small by construction: a loose tolerance must show a larger one
    let loose = SolverOptions {
        rtol: Some(1e-4),
        atol: Some(1e-6),
        ..SolverOptions::default()
    };
    let (_, a) = solve(ModelParams::default(), &RunOptions::default(), &loose);
    let (_, b) = reference();
    assert!(a.budget.relative_residual.abs() > 10.0 * b.budget.relative_residual.abs());
}

#[test]
fn paper_claims_c1_to_c4_hold_on_the_reference_run() {
    let (rec, res) = reference();
    let checks = &res.claims;
    assert_eq!(checks.len(), 4);
    for c in checks {
        assert!(c.pass, "{} failed: {}", c.id, c.detail);
    }
    let mu = res.peak.force_coefficient;
    assert!((0.27..=0.33).contains(&mu));
    assert!(
        res.peak.t > 1.0 && res.peak.t < 13.0,
        "peak at {}",
        res.peak.t
    );
    // the peak on the solution is at least the largest sample, and close to it
    let p = rec.peak_index();
    assert!(mu >= rec.force_coefficient[p] && mu - rec.force_coefficient[p] < 1e-5);
    // checked on the 1 ms samples instead, the verdicts are the same
    let on_samples = rec.claims();
    assert!(on_samples.iter().all(|c| c.pass), "{on_samples:?}");
}

#[test]
fn claims_fail_when_the_physics_does_not_show_them() {
    // no friction velocity weakening and a huge friction: no breakaway
    let mut p = ModelParams::default();
    p.friction.mu_v0 = 2.0;
    p.friction.mu_v1 = 2.0;
    let (_, res) = solve(p, &RunOptions::default(), &SolverOptions::default());
    let c4 = &res.claims[3];
    assert!(!c4.pass, "{}", c4.detail);
}

#[test]
fn default_solver_meets_1e_6_relative_accuracy_in_layer_velocities() {
    let tight = SolverOptions {
        rtol: Some(1e-12),
        atol: Some(1e-14),
        ..SolverOptions::default()
    };
    let (r, _) = solve(ModelParams::default(), &RunOptions::default(), &tight);
    let (d, _) = reference();
    let mut worst: f64 = 0.0;
    for i in 0..r.v.len() {
        for k in 0..r.len() {
            worst = worst.max(((d.v[i][k] - r.v[i][k]) / r.v[i][k]).abs());
        }
    }
    assert!(worst < 1e-6, "max relative error {worst:e}");
}

#[test]
fn the_three_integrators_agree_on_the_reference_scenario() {
    // RK4 at a stable step (1e-7 s, limit ≈ 1.18e-7 s) and DOPRI5 are bounded by
    // the contact's stability limit, so they run the first 0.15 s of the
    // reference scenario (the initial transient and stick; 0.15 s keeps the
    // test a few seconds long); rodas4 runs the same window. The first 0.5 s and the whole
    // 14 s comparison are in the benchmark (README).
    let ro = RunOptions {
        duration: 0.15,
        output_interval: 1e-3,
    };
    let run_with = |method| {
        let so = SolverOptions {
            method,
            ..SolverOptions::default()
        };
        solve(ModelParams::default(), &ro, &so).0
    };
    let r = run_with(Method::Rodas4);
    for m in [Method::Dopri5, Method::Rk4] {
        let o = run_with(m);
        let mut worst_v: f64 = 0.0;
        let mut worst_mu: f64 = 0.0;
        for k in 0..r.len() {
            for i in 0..r.v.len() {
                worst_v = worst_v.max((o.v[i][k] - r.v[i][k]).abs() / r.v[i][k]);
            }
            worst_v = worst_v.max((o.v_b[k] - r.v_b[k]).abs() / r.v_b[k]);
            worst_mu = worst_mu.max((o.force_coefficient[k] - r.force_coefficient[k]).abs());
        }
        assert!(worst_v < 1e-6, "{m:?} vs rodas4, velocities: {worst_v:e}");
        // in stick the force is F_T·tanh(Δv/ε_v) with Δv ≈ 1e-4 m/s the
        // difference of two 13 m/s velocities: a 1e-8 relative velocity error
        // is a 1e-3 relative force error (measured: dopri5 6.4e-4 in the first
        // milliseconds' transient, rk4 2.5e-8)
        assert!(
            worst_mu < 1e-3,
            "{m:?} vs rodas4, force coefficient: {worst_mu:e}"
        );
    }
}

#[test]
fn rk4_at_the_papers_step_stops_with_a_clear_error() {
    let so = SolverOptions {
        method: Method::Rk4,
        dt: 1e-5,
        ..SolverOptions::default()
    };
    let m = Model::new(ModelParams::default(), 14.0).unwrap();
    let mut rec = Recorder::default();
    let e = run(&m, &RunOptions::default(), &so, &mut rec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("t = 0"), "{e}");
    assert!(e.contains("dt = 1.000e-5 s"), "{e}");
    assert!(e.contains("dt < 1.1"), "{e}"); // the limit is ≈ 1.18e-7 s
    // nothing past t = 0 was delivered, and nothing non-finite
    assert!(rec.len() <= 1);
}

#[test]
fn runs_are_deterministic() {
    let (a, ra) = reference();
    let (b, rb) = reference();
    assert_eq!(ra.stats, rb.stats);
    assert_eq!(a.v, b.v);
    assert_eq!(a.heat, b.heat);
    assert_eq!(a.energy_residual, b.energy_residual);
}

#[test]
fn work_counts_are_pinned() {
    // a regression in work done shows up here (update deliberately)
    let (_, res) = reference();
    let s = res.stats;
    assert!((300..=600).contains(&s.steps), "{s:?}");
    assert!(s.rejected_steps <= 60, "{s:?}");
    assert_eq!(s.jacobian_evals, s.steps);
    assert_eq!(s.lu_decompositions, s.steps + s.rejected_steps);
}
