//! The planar model's invariants over random states (docs/model.md §18):
//! its analytic Jacobian against finite differences inside the declared
//! band, and the instantaneous energy identity with dot products.

use super::*;
use proptest::prelude::*;

/// Every option family of the 1D tests, at a slip angle, with a block whose
/// lateral stiffness and damping differ from the longitudinal ones; `rotate`
/// also turns the frame (a full stiffness matrix).
fn planar_variant(k: u8, rotate: bool) -> Model {
    let mut p = ModelParams::default();
    match k % 6 {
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
        }
        4 => {
            p.column.formulation = Formulation::Consistent;
            p.column.layers = 4;
            p.thermal.coupling = ThermalCoupling::Viscosity;
            p.thermal.viscosity_exponent = 1.5;
        }
        _ => {
            p.layer_damping.reference = DampingReference::Drum;
            p.column.height_profile = HeightProfile::Table;
            p.column.height_table = Some(HeightTable {
                t: vec![0.0, 5.0, 14.0],
                h: vec![0.02, 0.03, 0.04],
            });
            p.column.layers = 2;
        }
    }
    p.drive.slip_angle = Some(SignalSpec::Ramp {
        from: -6.0,
        to: 9.0,
        t_start: 0.0,
        t_end: None,
    });
    p.sub_block.lateral_stiffness = Some(11e3);
    p.sub_block.lateral_damping = Some(1.3);
    let mut m = Model::new(p, 14.0).unwrap();
    assert!(m.is_planar());
    if rotate {
        m.rotate_frame(0.4);
    }
    m
}

/// A state near the physical range with every y component non-zero.
fn planar_state(m: &Model, seeds: &[f64]) -> Vec<f64> {
    let l = *m.layout();
    let mut y = m.initial_state();
    let n = m.layers();
    for i in 0..n {
        // distinct layers, so that no interface sits at its zero-shear kink
        y[l.iv(i)] = 13.3 + 2.0 * seeds[(i + 1) % seeds.len()] + 0.05 * i as f64;
        y[l.ivy(i)] = 0.8 * seeds[(i + 2) % seeds.len()] + 0.03 * i as f64;
    }
    y[l.id()] = 3e-4 * seeds[0];
    y[l.idy()] = -2e-4 * seeds[3];
    // slip speed from a few ε_v to large, in a direction off the axes
    let speed = if seeds[1] > 0.5 {
        5e-3 * seeds[2]
    } else {
        2.0 * seeds[2]
    };
    let (s, c) = (1.0 + seeds[3]).sin_cos();
    y[l.ivb()] = y[l.iv(n - 1)] + speed * c;
    y[l.ivby()] = y[l.ivy(n - 1)] + speed * s;
    if l.thermal {
        let phi0 = m.thermal().phi0;
        for i in 0..n {
            let s = seeds[(i + 2) % seeds.len()];
            y[l.iphi(i)] = if s > 0.0 { phi0 * s } else { 3e-6 * (1.0 - s) };
            y[l.itemp(i)] = 20.0 * (1.0 + s);
        }
    }
    y
}

/// Where the rhs is not twice differentiable, as (state column, distance
/// of the relative velocity vector to the kink).
fn planar_kinks(m: &Model, t: f64, y: &[f64]) -> Vec<(usize, f64)> {
    let l = *m.layout();
    let inp = m.inputs(t);
    let mut out = Vec::new();
    for j in 0..m.layers() {
        let (lx, ly) = if j == 0 {
            (inp.drum_velocity[0], inp.drum_velocity[1])
        } else {
            (y[l.iv(j - 1)], y[l.ivy(j - 1)])
        };
        let d = laws::norm2(y[l.iv(j)] - lx, y[l.ivy(j)] - ly);
        out.extend([(l.iv(j), d), (l.ivy(j), d)]);
        if j > 0 {
            out.extend([(l.iv(j - 1), d), (l.ivy(j - 1), d)]);
        }
    }
    let top = m.layers() - 1;
    let u = laws::norm2(y[l.ivb()] - y[l.iv(top)], y[l.ivby()] - y[l.ivy(top)]);
    let f = &m.params().friction;
    let dist = if f.sign == SignLaw::Linear {
        u.min((u - f.epsilon_v).abs())
    } else {
        u
    };
    for c in [l.iv(top), l.ivy(top), l.ivb(), l.ivby()] {
        out.push((c, dist));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 240, rng_seed: proptest::test_runner::RngSeed::Fixed(25), ..ProptestConfig::default() })]

    #[test]
    fn planar_jacobian_matches_finite_differences_inside_its_band(
        k in 0u8..6,
        rotate in proptest::bool::ANY,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
    ) {
        let m = planar_variant(k, rotate);
        let y = planar_state(&m, &seeds);
        let n = m.dim();
        let mut jac = vec![0.0; n * n];
        m.jacobian(t, &y, &mut jac);
        let (kl, ku) = m.bandwidth();
        let l = *m.layout();
        let eps_v = m.params().friction.epsilon_v;
        // the laws' kinks (|γ̇|^b at zero shear, |Δv| at zero slip, the linear
        // sign's clamp at |Δv| = ε_v): distance of each column to one
        let kinks = planar_kinks(&m, t, &y);
        let mut skipped = 0;
        let diff = |c: usize, h: f64| {
            let (mut fp, mut fm, mut yp) = (vec![0.0; n], vec![0.0; n], y.clone());
            yp[c] = y[c] + h;
            m.rhs(t, &yp, &mut fp);
            yp[c] = y[c] - h;
            m.rhs(t, &yp, &mut fm);
            fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * h)).collect::<Vec<f64>>()
        };
        // rounding in the difference quotients scales with the row's largest
        // entry (the layer's own damping), which a small coupling entry of the
        // same row is compared against
        let row_max: Vec<f64> = (0..n)
            .map(|r| (0..n).map(|c| jac[r * n + c].abs()).fold(0.0, f64::max))
            .collect();
        for c in 0..n {
            let thermal = l.thermal && (0..m.layers()).any(|i| l.iphi(i) == c || l.itemp(i) == c);
            let deflection = c == l.id() || c == l.idy();
            let mut h = if thermal {
                if (0..m.layers()).any(|i| l.iphi(i) == c) { 1e-2 * y[c].abs() } else { 1e-3 * y[c].abs().max(1.0) }
            } else {
                1e-7 * y[c].abs().max(1e-3)
            };
            if !thermal && !deflection {
                // velocities: relative to a speed of 1 m/s (a y component
                // near 0 would give a step drowned in rounding), at most ε_v/1000
                h = (1e-6 * y[c].abs().max(1.0)).min(1e-2 * eps_v);
            }
            if kinks.iter().any(|&(col, dist)| col == c && dist < 4.0 * h) {
                skipped += 1;
                continue;
            }
            let (d1, d2) = (diff(c, h), diff(c, 0.5 * h));
            for r in 0..n {
                let fd = (4.0 * d2[r] - d1[r]) / 3.0;
                let an = jac[r * n + c];
                if c + kl < r || r + ku < c {
                    prop_assert_eq!(an, 0.0, "J[{}][{}] outside the band", r, c);
                    prop_assert!(fd.abs() < 1e-6, "f[{}] depends on y[{}] outside the band: {}", r, c, fd);
                }
                let scale = an.abs().max(fd.abs()).max(1e-3 * row_max[r]).max(1.0);
                let tol = if l.thermal { 2e-4 } else { 1e-6 };
                prop_assert!((fd - an).abs() <= tol * scale,
                    "variant {} rotate {} t {} d f[{}]/d y[{}]: analytic {} vs difference {}", k, rotate, t, r, c, an, fd);
            }
        }
        // a kink is measure-zero: at most one interface or the contact (4 columns)
        prop_assert!(skipped <= 4, "{} columns skipped", skipped);
    }

    #[test]
    fn planar_power_balance_holds_at_every_state(
        k in 0u8..6,
        rotate in proptest::bool::ANY,
        t in 0.0f64..14.0,
        seeds in proptest::collection::vec(-1.0f64..1.0, 4),
    ) {
        // d(K+U)/dt = v·m v̇ + ½ ṁ |v|² summed, + dᵀK ḋ, from the equations
        // of motion, equals the budget's right-hand side of dot products
        let m = planar_variant(k, rotate);
        let y = planar_state(&m, &seeds);
        let l = *m.layout();
        let mut f = vec![0.0; m.dim()];
        m.rhs(t, &y, &mut f);
        let mut obs = m.new_observation();
        m.observe(t, &y, &mut obs);
        let c = obs.inputs.column;
        let mut de = 0.0;
        for i in 0..m.layers() {
            for k in [l.iv(i), l.ivy(i)] {
                let v = y[k];
                de += 0.5 * c.layer_mass_rate * v * v + c.layer_mass * v * f[k];
            }
        }
        let mb = m.params().sub_block.mass;
        de += mb * (y[l.ivb()] * f[l.ivb()] + y[l.ivby()] * f[l.ivby()]);
        let [kxx, kxy, kyy] = m.stiffness_matrix;
        let (dx, dy) = (y[l.id()], y[l.idy()]);
        de += (kxx * dx + kxy * dy) * f[l.id()] + (kxy * dx + kyy * dy) * f[l.idy()];
        let p = &obs.power;
        let scale = p.drum.abs() + p.carcass.abs() + p.layer_damping.abs() + p.friction_heat + 1.0;
        prop_assert!((de - p.net()).abs() <= 1e-9 * scale, "{} vs {}", de, p.net());
        for q in &obs.heat {
            prop_assert!(*q >= 0.0);
        }
        prop_assert!(obs.contact_heat >= 0.0 && p.sub_block_damping >= 0.0);
        // the energy of the state is K + U with U = ½ dᵀ K d
        let e = m.mechanical_energy(t, &y);
        let mut want = 0.5 * mb * (y[l.ivb()].powi(2) + y[l.ivby()].powi(2))
            + 0.5 * (kxx * dx * dx + 2.0 * kxy * dx * dy + kyy * dy * dy);
        for i in 0..m.layers() {
            want += 0.5 * c.layer_mass * (y[l.iv(i)].powi(2) + y[l.ivy(i)].powi(2));
        }
        prop_assert!((e - want).abs() <= 1e-12 * want, "{} vs {}", e, want);
    }
}

/// The slip angle is in degrees in the file, the drum moves at α to the
/// wheel plane, and the slip ramp ramps κ with `V_T = V_dr cos α (1 + κ)`.
#[test]
fn the_drum_moves_at_the_slip_angle_and_kappa_is_along_the_wheel() {
    let mut p = ModelParams::default();
    p.drive.slip_angle = Some(SignalSpec::constant(4.0));
    let m = Model::new(p, 14.0).unwrap();
    assert!(m.is_planar());
    let inp = m.inputs(7.0);
    let a = 4f64.to_radians();
    let vd = REFERENCE_DRUM_SPEED;
    assert!((inp.slip_angle - a).abs() < 1e-15);
    assert!((inp.drum_velocity[0] - vd * a.cos()).abs() < 1e-12);
    assert!((inp.drum_velocity[1] - vd * a.sin()).abs() < 1e-12);
    // κ(7 s) = 0.15 on the reference ramp
    assert!((inp.tire_speed - vd * a.cos() * 1.15).abs() < 1e-12);
    assert!((inp.slip - 0.15).abs() < 1e-12);
    assert_eq!(inp.belt_velocity, [inp.tire_speed, 0.0]);
    // a slip angle of 0 throughout keeps the 1D model, unless asked for
    let mut p = ModelParams::default();
    p.drive.slip_angle = Some(SignalSpec::constant(0.0));
    assert!(!Model::new(p.clone(), 14.0).unwrap().is_planar());
    p.drive.planar = true;
    let m = Model::new(p, 14.0).unwrap();
    assert!(m.is_planar());
    assert_eq!(m.dim(), 2 * 9 + 4);
    assert_eq!(m.bandwidth(), (3, 3));
}

/// Out-of-range planar keys are refused with their key and range.
#[test]
fn planar_keys_out_of_range_are_named() {
    let mut p = ModelParams::default();
    p.drive.slip_angle = Some(SignalSpec::Ramp {
        from: 0.0,
        to: 95.0,
        t_start: 0.0,
        t_end: None,
    });
    let e = Model::new(p, 14.0).unwrap_err();
    assert_eq!(e.key, "drive.slip_angle");
    assert!(
        e.to_string().contains("95") && e.to_string().contains("-90 .. 90"),
        "{e}"
    );
    let mut p = ModelParams::default();
    p.drive.slip_angle = Some(SignalSpec::constant(f64::NAN));
    assert_eq!(
        Model::new(p, 14.0).unwrap_err().key,
        "drive.slip_angle.value"
    );
    for (bad, key) in [
        (0.0, "sub_block.lateral_stiffness"),
        (-1.0, "sub_block.lateral_damping"),
    ] {
        let mut p = ModelParams::default();
        if key.ends_with("stiffness") {
            p.sub_block.lateral_stiffness = Some(bad);
        } else {
            p.sub_block.lateral_damping = Some(bad);
        }
        let e = p.validate().unwrap_err();
        assert_eq!(e.key, key);
    }
}
