//! Analytic solutions for the model's options: the sub-block oscillator with
//! the centrifugal term, steady Couette flow with a rate-dependent viscosity
//! (a ≠ 0) for both inertial-number forms, and drum-referenced damping at zero
//! slip. Each expected value is computed here from docs/model.md's formulas, not
//! from the model's code.

use slushsim::model::laws::Friction;
use slushsim::model::*;
use slushsim::run::{Recorder, RunOptions, run};
use slushsim::solver::SolverOptions;

fn solve(p: ModelParams, ro: &RunOptions, so: &SolverOptions) -> Recorder {
    let m = Model::new(p, ro.duration).unwrap();
    let mut rec = Recorder::default();
    run(&m, ro, so, &mut rec).unwrap();
    rec
}

fn tight() -> SolverOptions {
    SolverOptions {
        rtol: Some(1e-10),
        atol: Some(1e-14),
        ..SolverOptions::default()
    }
}

/// Largest error of the free sub-block against the damped oscillator with
/// stiffness `k` (deflection relative to u0/ω_d, velocity relative to u0).
fn oscillator_error(rec: &Recorder, v_t: f64, u0: f64, m: f64, k: f64, c: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let mut worst: f64 = 0.0;
    for j in 0..rec.len() {
        let t = rec.t[j];
        let e = (-zeta * wn * t).exp();
        let d = u0 / wd * e * (wd * t).sin();
        let u = u0 * e * ((wd * t).cos() - zeta * wn / wd * (wd * t).sin());
        worst = worst.max((rec.deflection[j] - d).abs() / (u0 / wd));
        worst = worst.max((rec.v_b[j] - v_t - u).abs() / u0);
    }
    worst
}

#[test]
fn centrifugal_term_softens_the_sub_block_spring_by_m_omega_squared() {
    // no friction, constant V_T = 14 m/s on R_dyn = 0.05 m: ω_T = 280 1/s.
    // For small deflection sin γ ≈ d/R, so m_b v̇ = −(k_e − m_b ω_T²) d − c_e u:
    // a damped oscillator with k = 19000 − 0.88e-3·280² = 18931.008 N/m.
    let mut p = ModelParams::default();
    p.friction.mu_v0 = 0.0;
    p.friction.mu_v1 = 0.0;
    let v_t = 14.0;
    let r = 0.05;
    p.drive.tire_speed = Some(SignalSpec::constant(v_t));
    p.drive.dynamic_radius = SignalSpec::constant(r);
    let u0 = 0.05;
    p.initial.sub_block_velocity = Some(v_t + u0);
    let ro = RunOptions {
        duration: 0.01,
        output_interval: 1e-5,
    };
    let rec = solve(p.clone(), &ro, &tight());
    let (m, k, c) = (p.sub_block.mass, p.sub_block.stiffness, p.sub_block.damping);
    let omega = v_t / r;
    let soft = oscillator_error(&rec, v_t, u0, m, k - m * omega * omega, c);
    assert!(soft < 1e-6, "k_e − m ω²: relative error {soft:e}");
    // the wrong readings are far outside that tolerance: the sign flipped,
    // ω instead of ω², no term at all
    for (what, k_wrong) in [
        ("k_e + m ω²", k + m * omega * omega),
        ("k_e − m ω", k - m * omega),
        ("k_e", k),
    ] {
        let e = oscillator_error(&rec, v_t, u0, m, k_wrong, c);
        assert!(e > 1e-3, "{what} fits too well: {e:e}");
    }
}

/// Shear rate γ̇ ≥ 0 at which `(μ0 + a (γ̇ s)^b) γ̇ = tau`, by bisection.
fn rate_for_stress(tau: f64, mu0: f64, a: f64, b: f64, s: f64) -> f64 {
    let stress = |g: f64| (mu0 + a * (g * s).powf(b)) * g;
    let (mut lo, mut hi) = (0.0, tau / mu0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if stress(mid) > tau {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

/// Steady Couette flow with μ = μ0 + a I^b (docs/model.md §3–4): no layer damping,
/// constant height and drive, so the stress τ is uniform and every interface
/// has the same shear rate γ̇(τ) (the same I scale at every interface);
/// interface 0 spans Δh/2, the others Δh, so v_i = V_dr + γ̇ (i − ½) Δh.
/// The contact closes it: τ A = Φ(V_T − v_N) with the sub-block at V_T.
/// Returns the layer velocities, solved by bisection on τ.
fn steady_profile(p: &ModelParams, scale: f64, v_t: f64) -> Vec<f64> {
    let n = p.column.layers;
    let dh = p.column.height_initial / n as f64;
    let area = p.sub_block.contact_area;
    let f_n = 4000.0 * area / p.sub_block.print_area;
    let fric = Friction::new(&p.friction);
    let v = &p.viscosity;
    let vdr = REFERENCE_DRUM_SPEED;
    let top = |tau: f64| vdr + rate_for_stress(tau, v.mu0, v.a, v.b, scale) * (n as f64 - 0.5) * dh;
    // residual grows with τ: the column carries more, the contact less
    let residual = |tau: f64| tau * area - fric.contact(v_t - top(tau), f_n, f_n / area).force;
    let g_max = (v_t - vdr) / ((n as f64 - 0.5) * dh);
    let (mut lo, mut hi) = (0.0, (v.mu0 + v.a * (g_max * scale).powf(v.b)) * g_max);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let g = rate_for_stress(0.5 * (lo + hi), v.mu0, v.a, v.b, scale);
    (0..n).map(|i| vdr + g * (i as f64 + 0.5) * dh).collect()
}

#[test]
fn couette_flow_with_rate_dependent_viscosity_for_both_inertial_numbers() {
    // low friction (μ_f ≈ 0.01) so that the contact slides and the column
    // carries τ = F_T/A ≈ 1.9 kPa: the profile then depends on the viscosity
    // law, not only on the velocities at its ends
    let mut base = ModelParams::default();
    base.friction.mu_v0 = 0.012;
    base.friction.mu_v1 = 0.01;
    base.layer_damping.coefficient = 0.0;
    base.column.height_final = base.column.height_initial;
    let slip = 0.05;
    base.drive.slip = Some(SignalSpec::constant(slip));
    let v_t = REFERENCE_DRUM_SPEED * (1.0 + slip);
    let area = base.sub_block.contact_area;
    let h = base.column.height_initial;
    let n = base.column.layers as f64;
    // I scales (docs/model.md §3), from the parameters:
    // paper: sqrt(m_j / p0), m_j = ρ A h / N; granular: d_g sqrt(ρ_s / p)
    let m_j = base.column.density_initial * area * h / n;
    let paper = (m_j / 1e5).sqrt();
    let contact_pressure = 4000.0 / base.sub_block.print_area;
    let mut cases = vec![(base.clone(), paper, "paper")];
    let mut p = base.clone();
    p.viscosity.inertial_number = InertialNumber::Granular;
    cases.push((p.clone(), 1e-3 * (917.0f64 / 1e5).sqrt(), "granular, p0"));
    p.viscosity.confining_pressure = ConfiningPressure::Contact;
    cases.push((
        p,
        1e-3 * (917.0 / contact_pressure).sqrt(),
        "granular, contact pressure",
    ));
    let ro = RunOptions {
        duration: 2.0,
        output_interval: 0.05,
    };
    let mut profiles = Vec::new();
    for (p, scale, what) in cases {
        let exact = steady_profile(&p, scale, v_t);
        let rec = solve(p, &ro, &tight());
        let last = rec.len() - 1;
        for (i, want) in exact.iter().enumerate() {
            let got = rec.v[i][last];
            assert!(
                (got - want).abs() < 1e-9 * want,
                "{what}: layer {}: {got} vs {want}",
                i + 1
            );
        }
        assert!((rec.v_b[last] - v_t).abs() < 1e-9 * v_t, "{what}: v_b");
        // sliding: the top layer well below the sub-block
        assert!(v_t - exact[exact.len() - 1] > 0.1, "{what}: {exact:?}");
        profiles.push(exact);
    }
    // the three forms give profiles far apart compared with the tolerance
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let d = (profiles[a][8] - profiles[b][8]).abs();
        assert!(d > 1e-3, "profiles {a} and {b} differ by only {d:e}");
    }
}

#[test]
fn drum_referenced_damping_at_zero_slip_transmits_no_force() {
    // slush, sub-block and tire all at V_dr, height constant (a shrinking column
    // would push the layers through −ṁ v): with v_ref = V_dr nothing acts
    let mut p = ModelParams::default();
    p.layer_damping.reference = DampingReference::Drum;
    p.drive.slip = Some(SignalSpec::constant(0.0));
    p.column.height_final = p.column.height_initial;
    let ro = RunOptions {
        duration: 1.0,
        output_interval: 0.01,
    };
    let rec = solve(p.clone(), &ro, &SolverOptions::default());
    let vdr = REFERENCE_DRUM_SPEED;
    for k in 0..rec.len() {
        for i in 0..9 {
            assert!((rec.v[i][k] - vdr).abs() < 1e-12, "v_{}", i + 1);
            assert!(rec.heat_flow[i][k].abs() < 1e-20);
            assert!(rec.heat[i][k].abs() < 1e-20);
        }
        assert!((rec.v_b[k] - vdr).abs() < 1e-12);
        assert!(rec.friction_force[k].abs() < 1e-9);
        assert!(rec.deflection[k].abs() < 1e-15);
    }
    // with the paper's ground reference the slush is braked and force flows
    p.layer_damping.reference = DampingReference::Ground;
    let rec = solve(p, &ro, &SolverOptions::default());
    let last = rec.len() - 1;
    assert!(
        rec.force_coefficient[last] > 0.05,
        "{}",
        rec.force_coefficient[last]
    );
    assert!(rec.v[0][last] < vdr);
}
