//! Model invariants over random states: the analytic Jacobian against finite
//! differences, and the instantaneous energy identity of docs/model.md §9.

use super::*;
use proptest::prelude::*;

/// A family of parameter sets covering every option.
fn variant(k: u8) -> ModelParams {
    let mut p = ModelParams::default();
    match k % 8 {
        0 => {}
        1 => {
            p.viscosity.inertial_number = InertialNumber::Granular;
            p.viscosity.confining_pressure = ConfiningPressure::Contact;
            p.friction.sign = SignLaw::Linear;
        }
        2 => {
            p.column.compaction_exponent = 0.7;
            p.column.height_profile = HeightProfile::Exponential;
            p.layer_damping.reference = DampingReference::Drum;
            p.viscosity.b = 1.3;
        }
        3 => {
            p.friction.pressure_factor_argument = PressureFactorArgument::SlipVelocity;
            p.friction.gamma_p = 0.8;
            p.column.layers = 3;
            p.drive.tire_speed = Some(SignalSpec::Table {
                t: vec![0.0, 4.0, 9.0, 14.0],
                values: vec![13.0, 14.5, 15.0, 17.0],
            });
        }
        4 => {
            p.column.layers = 1;
            p.drive.sub_block_load = Some(SignalSpec::Ramp {
                from: 15.0,
                to: 25.0,
                t_start: 1.0,
                t_end: Some(10.0),
            });
        }
        6 => {
            // melting with the viscosity coupling on the consistent column
            p.column.formulation = Formulation::Consistent;
            p.column.layers = 5;
            p.thermal.coupling = ThermalCoupling::Viscosity;
            p.thermal.viscosity_exponent = 1.5;
            p.viscosity.confining_pressure = ConfiningPressure::Contact;
        }
        7 => {
            // a rising column gains mass: one-way melting with thermal states,
            // and the layer damping against the drum (the rhs with thermal
            // states applies it apart from the rhs without)
            p.layer_damping.reference = DampingReference::Drum;
            p.column.height_profile = HeightProfile::Table;
            p.column.height_table = Some(HeightTable {
                t: vec![0.0, 5.0, 14.0],
                h: vec![0.02, 0.03, 0.04],
            });
            p.column.layers = 4;
        }
        _ => {
            p.column.height_profile = HeightProfile::Table;
            p.column.height_table = Some(HeightTable {
                t: vec![0.0, 5.0, 14.0],
                h: vec![0.04, 0.03, 0.022],
            });
            p.column.compaction_exponent = 1.0;
            p.viscosity.inertial_number = InertialNumber::Granular;
        }
    }
    p
}

/// A state near the physical range: velocities around the drum speed, slips
/// across the regularisation width, deflection of the order of F/k.
fn state(m: &Model, seeds: &[f64]) -> Vec<f64> {
    let mut y = m.initial_state();
    let n = m.layers();
    for i in 0..n {
        y[m.iv(i)] = 13.3 + 2.0 * seeds[(i + 1) % seeds.len()];
    }
    y[m.id()] = 3e-4 * seeds[0];
    // slip velocity of the contact from −5 ε_v to +5 ε_v, or large
    let dv = if seeds[1] > 0.5 {
        5e-3 * seeds[2]
    } else {
        2.0 * seeds[2]
    };
    y[m.ivb()] = y[m.iv(n - 1)] + dv;
    if m.has_thermal_states() {
        let phi0 = m.thermal().phi0;
        for i in 0..n {
            // from well above the switch width to a few widths
            let s = seeds[(i + 2) % seeds.len()];
            y[m.iphi(i)] = if s > 0.0 { phi0 * s } else { 3e-6 * (1.0 - s) };
            y[m.itemp(i)] = 20.0 * (1.0 + s);
        }
    }
    y
}

/// Central difference `(f(y + h e_c) − f(y − h e_c)) / 2h` of the rhs.
fn central_difference(m: &Model, t: f64, y: &[f64], c: usize, h: f64) -> Vec<f64> {
    let n = m.dim();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut yp = y.to_vec();
    yp[c] = y[c] + h;
    m.rhs(t, &yp, &mut fp);
    yp[c] = y[c] - h;
    m.rhs(t, &yp, &mut fm);
    (0..n).map(|r| (fp[r] - fm[r]) / (2.0 * h)).collect()
}

/// Where the rhs is not twice differentiable, as (state column, distance in
/// that column to the kink): each interface's shear at zero velocity jump, the
/// contact at zero slip and, for the linear sign law, at |Δv| = ε_v.
fn kinks(m: &Model, t: f64, y: &[f64]) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    let drum = m.inputs(t).drum_speed;
    for j in 0..m.layers() {
        let (lower, dv) = if j == 0 {
            (None, y[m.iv(0)] - drum)
        } else {
            (Some(m.iv(j - 1)), y[m.iv(j)] - y[m.iv(j - 1)])
        };
        out.push((m.iv(j), dv.abs()));
        if let Some(l) = lower {
            out.push((l, dv.abs()));
        }
    }
    let top = m.iv(m.layers() - 1);
    let slip = y[m.ivb()] - y[top];
    let f = &m.params().friction;
    let mut dist = slip.abs();
    if f.sign == SignLaw::Linear {
        dist = dist.min((slip.abs() - f.epsilon_v).abs());
    }
    out.push((top, dist));
    out.push((m.ivb(), dist));
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    #[test]
    fn analytic_jacobian_matches_finite_differences(
        k in 0u8..6,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
    ) {
        let m = Model::new(variant(k), 14.0).unwrap();
        let y = state(&m, &seeds);
        let n = m.dim();
        let mut jac = vec![0.0; n * n];
        m.jacobian(t, &y, &mut jac);
        // the declared band holds: nothing outside the tridiagonal
        let (kl, ku) = crate::solver::OdeSystem::bandwidth(&m).unwrap();
        for r in 0..n {
            for c in 0..n {
                if c + kl < r || r + ku < c {
                    prop_assert_eq!(jac[r * n + c], 0.0, "J[{}][{}] outside the band", r, c);
                }
            }
        }
        let kinks = kinks(&m, t, &y);
        let eps_v = m.params().friction.epsilon_v;
        let mut skipped = 0;
        for c in 0..n {
            // The step is chosen from the scale of the state and, for a
            // velocity, from the regularisation width ε_v (the rhs curves on
            // that scale): h ≤ ε_v/1000. Richardson's extrapolation of the
            // central differences at h and h/2 cancels the O(h²) term, so the
            // comparison can be tight (1e-6) without rounding dominating.
            let is_velocity = c != m.id() && (c == m.ivb() || (0..m.layers()).any(|i| m.iv(i) == c));
            let mut h = 1e-7 * y[c].abs().max(1e-3);
            if is_velocity {
                h = h.min(1e-3 * eps_v);
            }
            // a kink of the rhs (|γ̇|^b at zero shear, |Δv| at zero slip, the
            // linear sign's clamp at |Δv| = ε_v) within reach of the stencil
            // makes the difference quotient meaningless: that column is skipped
            if kinks.iter().any(|&(col, dist)| col == c && dist < 2.0 * h) {
                skipped += 1;
                continue;
            }
            let d1 = central_difference(&m, t, &y, c, h);
            let d2 = central_difference(&m, t, &y, c, 0.5 * h);
            for r in 0..n {
                let fd = (4.0 * d2[r] - d1[r]) / 3.0;
                let an = jac[r * n + c];
                let scale = an.abs().max(fd.abs()).max(1.0);
                prop_assert!((fd - an).abs() <= 1e-6 * scale,
                    "variant {} t {} d f[{}]/d y[{}]: analytic {} vs difference {}", k, t, r, c, an, fd);
            }
        }
        // kinks are measure-zero: a skip is rare, never the whole state
        prop_assert!(skipped <= 1, "{} columns skipped", skipped);
    }

    #[test]
    fn power_balance_holds_at_every_state(
        k in 0u8..8,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
    ) {
        // d(K+U)/dt from the equations of motion equals the budget's right-hand side
        let m = Model::new(variant(k), 14.0).unwrap();
        let y = state(&m, &seeds);
        let mut f = vec![0.0; m.dim()];
        m.rhs(t, &y, &mut f);
        let mut obs = m.new_observation();
        m.observe(t, &y, &mut obs);
        let c = obs.inputs.column;
        let mut de = 0.0;
        for i in 0..m.layers() {
            let v = y[m.iv(i)];
            de += 0.5 * c.layer_mass_rate * v * v + c.layer_mass * v * f[m.iv(i)];
        }
        let sb = &m.params().sub_block;
        de += sb.mass * y[m.ivb()] * f[m.ivb()] + sb.stiffness * y[m.id()] * f[m.id()];
        let scale = obs.power.drum.abs() + obs.power.carcass.abs() + obs.power.layer_damping.abs() + 1.0;
        prop_assert!((de - obs.power.net()).abs() <= 1e-9 * scale, "{} vs {}", de, obs.power.net());
        // every frictional heat flow is ≥ 0
        for q in &obs.heat {
            prop_assert!(*q >= 0.0);
        }
        prop_assert!(obs.contact_heat >= 0.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(13), ..ProptestConfig::default() })]

    /// The one-pass `rhs_and_jacobian` (the stepper's start of a step after
    /// a corner) is `rhs` and `jacobian` to the bit, and so is
    /// `observe_rhs_jacobian` (the run's step ends) with `observe`, for
    /// every option (the planar and thermal variants take the separate calls).
    #[test]
    fn rhs_and_jacobian_in_one_pass_are_the_separate_calls_to_the_bit(
        k in 0u8..9,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
        centrifugal in any::<bool>(),
    ) {
        let mut p = variant(k);
        p.sub_block.centrifugal = centrifugal;
        let m = Model::new(p, 14.0).unwrap();
        let y = state(&m, &seeds);
        let n = m.dim();
        let (mut f1, mut f2) = (vec![7.0; n], vec![-3.0; n]);
        let (mut j1, mut j2) = (vec![0.0; n * n], vec![0.0; n * n]);
        m.rhs(t, &y, &mut f1);
        m.jacobian(t, &y, &mut j1);
        m.rhs_and_jacobian(t, &y, &mut f2, &mut j2);
        for r in 0..n {
            prop_assert_eq!(f1[r].to_bits(), f2[r].to_bits(), "f[{}] of variant {}", r, k);
        }
        for e in 0..n * n {
            prop_assert_eq!(j1[e].to_bits(), j2[e].to_bits(), "J[{}, {}] of variant {}", e / n, e % n, k);
        }
        // and with the observation (the run's step ends): the three calls
        let (mut f3, mut j3) = (vec![5.0; n], vec![0.0; n * n]);
        let (mut o1, mut o3) = (m.new_observation(), m.new_observation());
        m.observe(t, &y, &mut o1);
        m.observe_rhs_jacobian(t, &y, &mut o3, &mut f3, &mut j3);
        prop_assert_eq!(format!("{o1:?}"), format!("{o3:?}"), "observation of variant {}", k);
        for r in 0..n {
            prop_assert_eq!(f1[r].to_bits(), f3[r].to_bits(), "f[{}] of variant {} with the observation", r, k);
        }
        for e in 0..n * n {
            prop_assert_eq!(j1[e].to_bits(), j3[e].to_bits(), "J[{}, {}] of variant {} with the observation", e / n, e % n, k);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

    /// The melting states (docs/model.md §16): their Jacobian rows and the
    /// viscosity coupling's columns against finite differences, in the band.
    #[test]
    fn thermal_jacobian_matches_finite_differences(
        k in 6u8..8,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
    ) {
        let m = Model::new(variant(k), 14.0).unwrap();
        prop_assert!(m.has_thermal_states());
        let y = state(&m, &seeds);
        let n = m.dim();
        let mut jac = vec![0.0; n * n];
        m.jacobian(t, &y, &mut jac);
        let (kl, ku) = crate::solver::OdeSystem::bandwidth(&m).unwrap();
        // central differences, Richardson-extrapolated from h and h/2, with
        // steps that suit each kind of state (φ relative, T and velocities absolute)
        let phis: Vec<usize> = (0..m.layers()).map(|i| m.iphi(i)).collect();
        let temps: Vec<usize> = (0..m.layers()).map(|i| m.itemp(i)).collect();
        let diff = |c: usize, h: f64| {
            let (mut fp, mut fm, mut yp) = (vec![0.0; n], vec![0.0; n], y.clone());
            yp[c] = y[c] + h;
            m.rhs(t, &yp, &mut fp);
            yp[c] = y[c] - h;
            m.rhs(t, &yp, &mut fm);
            fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * h)).collect::<Vec<f64>>()
        };
        for c in 0..n {
            let h = if phis.contains(&c) {
                1e-2 * y[c].abs()
            } else if temps.contains(&c) {
                1e-3 * y[c].abs().max(1.0)
            } else {
                1e-7 * y[c].abs().max(1e-3)
            };
            let (d1, d2) = (diff(c, h), diff(c, 0.5 * h));
            for r in 0..n {
                let fd = (4.0 * d2[r] - d1[r]) / 3.0;
                let an = jac[r * n + c];
                if c + kl < r || r + ku < c {
                    prop_assert_eq!(an, 0.0, "J[{}][{}] outside the band", r, c);
                    prop_assert!(fd.abs() < 1e-6, "f[{}] depends on y[{}] outside the band: {}", r, c, fd);
                }
                let scale = an.abs().max(fd.abs()).max(1.0);
                prop_assert!((fd - an).abs() <= 2e-4 * scale,
                    "variant {} t {} d f[{}]/d y[{}]: analytic {} vs difference {}", k, t, r, c, an, fd);
            }
        }
    }
}

#[test]
fn reference_sub_block_load_and_static_friction() {
    let m = Model::new(ModelParams::default(), 14.0).unwrap();
    let inp = m.inputs(0.0);
    // F_n = 4000 N · 1e-4 / 0.0191
    assert!((inp.load - 20.942_408_376_963_35).abs() < 1e-9);
    assert!((inp.drum_speed - 13.333_333_333_333_334).abs() < 1e-12);
    let end = m.inputs(14.0);
    assert!((end.slip - 0.30).abs() < 1e-12);
    assert!((end.column.height - 0.020).abs() < 1e-15);
}

#[test]
fn invalid_drive_is_rejected_with_its_key() {
    let mut p = ModelParams::default();
    p.drive.drum_speed = SignalSpec::Ramp {
        from: 13.0,
        to: -1.0,
        t_start: 0.0,
        t_end: None,
    };
    let e = Model::new(p, 14.0).unwrap_err();
    assert_eq!(e.key, "drive.drum_speed");
    let mut p = ModelParams::default();
    p.drive.slip = Some(SignalSpec::Table {
        t: vec![0.0, 1.0],
        values: vec![0.0],
    });
    let e = Model::new(p, 14.0).unwrap_err();
    assert_eq!(e.key, "drive.slip");
    assert!(e.allowed.contains("2 time values but 1"), "{e}");
}

/// The solvers keep one Jacobian buffer for a whole run: a second call on
/// the buffer of the first, at another time and state, must give exactly
/// what a fresh zeroed buffer gives (the band is overwritten, not
/// accumulated into).
#[test]
fn jacobian_into_a_used_buffer_equals_a_fresh_one() {
    for k in 0..8 {
        let m = Model::new(variant(k), 14.0).unwrap();
        let n = m.dim();
        let y1 = state(&m, &[0.3, 0.7, -0.4, 0.9]);
        let y2 = state(&m, &[-0.6, 0.2, 0.8, -0.1]);
        let mut used = vec![0.0; n * n];
        m.jacobian(1.0, &y1, &mut used);
        m.jacobian(7.5, &y2, &mut used);
        let mut fresh = vec![0.0; n * n];
        m.jacobian(7.5, &y2, &mut fresh);
        assert_eq!(used, fresh, "variant {k}");
        assert!(fresh.iter().any(|&x| x != 0.0));
    }
}

/// `Model::spectral_radius` (the explicit step limit's input) is the
/// dominant |λ| of the Jacobian: within the bounds every eigenvalue obeys,
/// |tr J|/n ≤ ρ ≤ max_i Σ_j |J_ij| (Gershgorin), and equal to the solver
/// trait's estimate, which the RK4 stability check uses.
#[test]
fn spectral_radius_lies_within_the_trace_and_gershgorin_bounds() {
    for k in 0..8 {
        let m = Model::new(variant(k), 14.0).unwrap();
        let n = m.dim();
        let y = state(&m, &[0.3, 0.7, -0.4, 0.9]);
        let mut j = vec![0.0; n * n];
        m.jacobian(2.0, &y, &mut j);
        let trace: f64 = (0..n).map(|i| j[i * n + i]).sum();
        let gersh = (0..n)
            .map(|r| (0..n).map(|c| j[r * n + c].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let rho = m.spectral_radius(2.0, &y);
        assert!(
            rho >= trace.abs() / n as f64 * (1.0 - 1e-9),
            "variant {k}: {rho} < |tr J|/n"
        );
        assert!(
            rho <= gersh * (1.0 + 1e-12),
            "variant {k}: {rho} > Gershgorin {gersh}"
        );
        let by_trait = crate::solver::OdeSystem::spectral_radius(&m, 2.0, &y);
        assert_eq!(rho, by_trait, "variant {k}");
    }
}

/// The quadrature layout has no gap and no overlap: heat, positions, the 8
/// budget integrals, melt potentials, ice exchange and heat out are the
/// indices 0..len, each once.
#[test]
fn quadrature_layout_covers_its_length_exactly_once() {
    for layers in [1, 2, 9, 40] {
        let q = QuadLayout {
            layers,
            planar: false,
        };
        let mut seen: Vec<usize> = Vec::new();
        for i in 0..layers {
            seen.extend([q.heat(i), q.position(i), q.potential(i)]);
        }
        seen.extend((0..8).map(|k| q.budget(k)));
        seen.extend([q.ice_exchange(), q.heat_out()]);
        seen.sort_unstable();
        assert_eq!(seen, (0..q.len()).collect::<Vec<_>>(), "layers = {layers}");
        assert_eq!(q.budget(QuadLayout::TIRE_POSITION), 2 * layers + 7);
        assert!(!q.is_empty());
    }
}

/// The two shortcuts that skip the full observation give what it gives, to
/// the bit, in every option family: `Model::force_coefficient_at` (the
/// F_T/F_n the dense-output peak search and the C4 end value use) and
/// `Model::contact_pressure` (the p of a rolling passage). By hand on the
/// reference: p = F_n/A = 20.942 408 N / 1e-4 m² = 209 424.08 Pa, which the
/// default friction law's pressure factor reads (μ_p1 + (μ_p0 − μ_p1)·e^(−γ_p p)).
#[test]
fn force_coefficient_and_pressure_shortcuts_equal_the_observation() {
    for k in 0..8 {
        let m = Model::new(variant(k), 14.0).unwrap();
        let mut obs = m.new_observation();
        for (t, seeds) in [
            (0.0, [0.3, 0.7, -0.4, 0.9]),
            (3.7, [-0.6, 0.2, 0.8, -0.1]),
            (11.2, [0.5, 0.9, 1.0, 0.2]),
        ] {
            let y = state(&m, &seeds);
            m.observe(t, &y, &mut obs);
            let mu = crate::claims::force_coefficient(&obs);
            assert_eq!(
                m.force_coefficient_at(t, &y).to_bits(),
                mu.to_bits(),
                "variant {k} at t = {t}"
            );
            assert_eq!(
                m.contact_pressure(t).to_bits(),
                obs.inputs.pressure.to_bits(),
                "variant {k} at t = {t}"
            );
        }
    }
    let m = Model::new(ModelParams::default(), 14.0).unwrap();
    let p = m.contact_pressure(0.0);
    assert!((p - 209_424.083_769_633_5).abs() < 1e-6, "{p}");
}
