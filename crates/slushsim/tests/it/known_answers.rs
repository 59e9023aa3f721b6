//! Every constitutive law and every term of the right-hand side at a few
//! points, against values computed by hand from docs/model.md's formulas (the
//! formula is written next to each number; the numbers were evaluated with
//! Python's `math` module as a calculator). Reference parameters (docs/model.md
//! §11) unless a test says otherwise.

use slushsim::model::laws::{Friction, Viscous};
use slushsim::model::*;

/// Relative comparison with a floor of 1 on the scale.
fn near(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1e-300),
        "{what}: {got} vs hand value {want} (rel. diff {:.3e})",
        (got - want) / want
    );
}

/// F_n = F_z A / A_print = 4000 · 1e-4 / 0.0191 [N] (docs/model.md §7).
const F_N: f64 = 20.942408376963353;
/// p = F_n / A [Pa].
const P: f64 = 209424.08376963352;

// ---- friction law (docs/model.md §5) ----

#[test]
fn friction_law_by_hand_for_both_sign_forms() {
    let tanh = Friction::new(&FrictionParams::default());
    let linear = Friction::new(&FrictionParams {
        sign: SignLaw::Linear,
        ..FrictionParams::default()
    });
    // μ_f = [0.2 + 0.12 e^(−0.5|Δv|)]·[0.8 + 0.2 e^(−2e-6 p)]
    // F = F_n μ_f tanh(Δv/1e-3)   and   F_n μ_f clamp(Δv/1e-3, −1, 1)
    for (dv, mu_f, f_tanh, f_lin) in [
        (
            5e-4,
            0.29807151674520216,
            2.8846903032140783,
            3.1211677146094474,
        ),
        (
            -2e-3,
            0.2979877286540159,
            -6.016091915112464,
            -6.2405807047961455,
        ),
        (0.5, 0.273372197400611, 5.725072196871435, 5.725072196871435),
    ] {
        near(tanh.coefficient(dv, P), mu_f, 1e-14, "μ_f");
        let c = tanh.contact(dv, F_N, P);
        near(c.magnitude, F_N * mu_f, 1e-14, "F_T magnitude");
        near(c.force, f_tanh, 1e-13, &format!("tanh force at {dv}"));
        let c = linear.contact(dv, F_N, P);
        near(c.force, f_lin, 1e-13, &format!("linear force at {dv}"));
    }
    // tanh: ds/dΔv = (1 − tanh²)/ε; linear: 1/ε inside the band, 0 outside
    near(
        tanh.sign(5e-4).1,
        (1.0 - 0.5f64.tanh().powi(2)) / 1e-3,
        1e-13,
        "ds",
    );
    assert_eq!(linear.sign(5e-4), (0.5, 1e3));
    assert_eq!(linear.sign(-2e-3), (-1.0, 0.0));
}

#[test]
fn friction_law_by_hand_for_both_pressure_factor_readings() {
    // printed eq. 11: second factor 0.8 + 0.2 e^(−γ_p |Δv|), here γ_p = 0.7 s/m
    let slip = Friction::new(&FrictionParams {
        pressure_factor_argument: PressureFactorArgument::SlipVelocity,
        gamma_p: 0.7,
        ..FrictionParams::default()
    });
    for (dv, mu_f, f) in [
        (5e-4, 0.31994760976860037, 3.0964037675057705),
        (-2e-3, 0.31979055623045427, -6.456270493276321),
        (0.5, 0.27612387802986005, 5.782699016332149),
    ] {
        // the pressure argument is ignored by this reading
        near(slip.coefficient(dv, P), mu_f, 1e-14, "μ_f (slip velocity)");
        near(
            slip.coefficient(dv, 1.0),
            mu_f,
            1e-14,
            "μ_f (slip velocity)",
        );
        near(
            slip.contact(dv, F_N, P).force,
            f,
            1e-13,
            "force (slip velocity)",
        );
    }
    // the restored reading: only p enters the second factor
    let p = Friction::new(&FrictionParams::default());
    near(
        p.coefficient(0.0, 1e5),
        0.32 * (0.8 + 0.2 * (-0.2f64).exp()),
        1e-15,
        "μ_f(0, 1e5 Pa)",
    );
}

// ---- viscosity law (docs/model.md §3–4) ----

#[test]
fn viscosity_law_by_hand() {
    let law = Viscous {
        mu0: 200.0,
        a: 5000.0,
        b: 0.5,
        area: 1e-4,
    };
    // Δv = 0.2 m/s over δ = 4 mm: γ̇ = 50 1/s, I = 50 · 6e-5 = 3e-3
    // μ = 200 + 5000 I^b, F = A μ γ̇
    for (b, mu, f) in [
        (0.5, 473.8612787525831, 2.3693063937629155),
        (1.3, 202.62559438819116, 1.0131279719409558),
    ] {
        let s = Viscous { b, ..law }.shear(0.2, 0.004, 6e-5);
        assert_eq!(s.rate, 50.0);
        near(s.viscosity, mu, 1e-14, &format!("μ, b = {b}"));
        near(s.force, f, 1e-14, &format!("F, b = {b}"));
        // odd in Δv
        let m = Viscous { b, ..law }.shear(-0.2, 0.004, 6e-5);
        near(m.force, -f, 1e-14, "F(−Δv)");
    }
}

fn model(p: ModelParams) -> Model {
    Model::new(p, 14.0).unwrap()
}

#[test]
fn inertial_number_scale_by_hand_for_both_forms_and_both_pressures() {
    // paper: I = |γ̇| sqrt(m_j / p0), m_j = ρ A h / N = 850 · 1e-4 · h / 9
    let m = model(ModelParams::default());
    near(
        m.inputs(0.0).column.layer_mass,
        3.777777777777778e-4,
        1e-14,
        "m(0)",
    );
    near(
        m.inputs(0.0).inertia_scale,
        6.146362971528592e-05,
        1e-13,
        "paper, h = 40 mm",
    );
    near(
        m.inputs(7.0).inertia_scale,
        5.322906474223771e-05,
        1e-13,
        "paper, h = 30 mm",
    );
    // granular: I = |γ̇| d_g sqrt(ρ_s / p), d_g = 1 mm, ρ_s = 917 kg/m³
    let mut p = ModelParams::default();
    p.viscosity.inertial_number = InertialNumber::Granular;
    near(
        model(p.clone()).inputs(3.0).inertia_scale,
        9.576011695899291e-05, // p = p0 = 1e5 Pa
        1e-13,
        "granular, reference pressure",
    );
    p.viscosity.confining_pressure = ConfiningPressure::Contact;
    near(
        model(p).inputs(3.0).inertia_scale,
        6.617155733394824e-05, // p = F_n / A = 209424 Pa
        1e-13,
        "granular, contact pressure",
    );
}

// ---- drive and load (docs/model.md §7, §10-11) ----

#[test]
fn load_scaling_and_tire_speed_by_hand() {
    let m = model(ModelParams::default());
    let inp = m.inputs(7.0);
    near(inp.load, F_N, 1e-15, "F_n = F_z A/A_print");
    assert_eq!(inp.wheel_load, 4000.0);
    near(inp.pressure, P, 1e-15, "p = F_n/A");
    // slip ramps 0 → 0.30 over 14 s: S(7) = 0.15, V_T = V_dr (1 + S)
    near(inp.slip, 0.15, 1e-14, "S_x(7 s)");
    near(inp.tire_speed, 48.0 / 3.6 * 1.15, 1e-15, "V_T(7 s)");
    near(
        inp.omega,
        48.0 / 3.6 * 1.15 / 0.30,
        1e-15,
        "ω_T = V_T/R_dyn",
    );
    // a given sub-block load: F_z = F_n A_print / A = 25 · 0.0191 / 1e-4
    let mut p = ModelParams::default();
    p.drive.sub_block_load = Some(SignalSpec::constant(25.0));
    let inp = model(p).inputs(2.0);
    assert_eq!(inp.load, 25.0);
    near(inp.wheel_load, 4775.0, 1e-14, "F_z from F_n");
    near(inp.pressure, 2.5e5, 1e-15, "p");
}

#[test]
fn initial_state_and_a_direct_tire_speed_by_hand() {
    let vdr = 48.0 / 3.6;
    let mut p = ModelParams::default();
    p.drive.tire_speed = Some(SignalSpec::constant(15.0));
    let m = model(p.clone());
    let inp = m.inputs(2.0);
    assert_eq!(inp.tire_speed, 15.0);
    near(
        inp.slip,
        (15.0 - vdr) / vdr,
        1e-14,
        "S_x = (V_T − V_dr)/V_dr",
    );
    near(inp.omega, 50.0, 1e-15, "ω_T = 15/0.3");
    // docs/model.md §6: layers at V_dr(0), the sub-block at V_T(0), no deflection
    let y = m.initial_state();
    assert_eq!(y.len(), 11);
    for i in 0..9 {
        assert_eq!(y[m.iv(i)], vdr);
    }
    assert_eq!((y[m.ivb()], y[m.id()]), (15.0, 0.0));
    p.initial = InitialParams {
        layer_velocity: Some(12.0),
        sub_block_velocity: Some(14.0),
        deflection: 1e-4,
    };
    let m = model(p);
    let y = m.initial_state();
    assert!((0..9).all(|i| y[m.iv(i)] == 12.0));
    assert_eq!((y[m.ivb()], y[m.id()]), (14.0, 1e-4));
}

#[test]
fn mass_change_by_hand() {
    // κ = 0: ṁ = ρ A ḣ / N = 850 · 1e-4 · (−0.02/14) / 9
    let m = model(ModelParams::default());
    near(
        m.inputs(3.0).column.layer_mass_rate,
        -1.3492063492063492e-05,
        1e-13,
        "ṁ, κ = 0",
    );
    // κ = 0.5 at t = 7 s (h = 30 mm): ρ = 850 (40/30)^0.5, ρ̇ = −κ ρ ḣ / h,
    // ṁ = (ρ̇ h + ρ ḣ) A / N
    let mut p = ModelParams::default();
    p.column.compaction_exponent = 0.5;
    p.column.density_max = 2000.0;
    let c = model(p).inputs(7.0).column;
    near(c.density, 981.4954576223639, 1e-14, "ρ");
    near(c.density_rate, 23.368939467199144, 1e-12, "ρ̇");
    near(c.layer_mass, 3.271651525407879e-4, 1e-14, "m");
    near(
        c.layer_mass_rate,
        -7.78964648906638e-06,
        1e-12,
        "ṁ, κ = 0.5",
    );
}

#[test]
fn exponential_height_profile_by_hand() {
    // h = h1 + (h0 − h1) e^(−t/τ_h), τ_h = 5 s, at t = 5 s:
    // h = 0.02 + 0.02/e, ḣ = −0.02/5 /e, Δh = h/9, ṁ = ρ A ḣ / 9
    let mut p = ModelParams::default();
    p.column.height_profile = HeightProfile::Exponential;
    let c = model(p).inputs(5.0).column;
    near(c.height, 0.027357588823428848, 1e-15, "h");
    near(c.height_rate, -0.0014715177646857694, 1e-14, "ḣ");
    near(c.layer_thickness, 0.003039732091492094, 1e-15, "Δh");
    near(c.layer_mass_rate, -1.3897667777587823e-05, 1e-13, "ṁ");
}

// ---- terms of the right-hand side (docs/model.md §6) ----

fn rhs(m: &Model, t: f64, y: &[f64]) -> Vec<f64> {
    let mut f = vec![0.0; y.len()];
    m.rhs(t, y, &mut f);
    f
}

#[test]
fn mass_change_and_layer_damping_terms_by_hand() {
    // every body at V_dr (no shear, no slip), so only −c (v − v_ref) − ṁ v act
    let mut p = ModelParams::default();
    p.drive.slip = Some(SignalSpec::constant(0.0));
    p.layer_damping.reference = DampingReference::Drum;
    let m = model(p.clone());
    let y = m.initial_state();
    // at t = 3 s: h = 0.04 − 0.02·3/14 m, ṁ/m = ḣ/h (κ = 0)
    let f = rhs(&m, 3.0, &y);
    // drum reference: −ṁ V_dr / m = (0.02/14)/h · 13.333 m/s²
    for i in 0..9 {
        near(f[m.iv(i)], 0.5333333333333334, 1e-12, "−ṁ v / m");
    }
    // ground reference: (−0.04 V_dr − ṁ V_dr) / m, m = 850·1e-4·h/9
    p.layer_damping.reference = DampingReference::Ground;
    let m = model(p);
    let f = rhs(&m, 3.0, &y);
    for i in 0..9 {
        near(f[m.iv(i)], -1580.643137254902, 1e-12, "ground damping");
    }
    assert_eq!(f[m.ivb()], 0.0);
    assert_eq!(f[m.id()], 0.0);
}

#[test]
fn sub_block_spring_and_damper_by_hand() {
    let mut p = ModelParams::default();
    p.sub_block.centrifugal = false;
    let m = model(p);
    let inp = m.inputs(7.0);
    let mut y = m.initial_state();
    y[m.ivb()] = inp.tire_speed + 0.01;
    y[m.iv(8)] = y[m.ivb()]; // no slip at the contact
    y[m.id()] = 1e-4;
    let f = rhs(&m, 7.0, &y);
    // (−k_e d − c_e (v_b − V_T)) / m_b = (−19000·1e-4 − 2·0.01) / 0.88e-3
    near(f[m.ivb()], -2181.818181818182, 1e-11, "v̇_b");
    near(f[m.id()], 0.01, 1e-9, "ḋ = v_b − V_T");
}

#[test]
fn centrifugal_term_by_hand_with_omega_squared_and_sin_gamma() {
    // at t = 7 s: V_T = 15.333 m/s, ω_T = 51.11 1/s, R_dyn = 0.3 m;
    // the term adds ω_T² R sin γ = ω_T² R d / sqrt(R² + d²) to v̇_b
    let on = model(ModelParams::default());
    let mut p = ModelParams::default();
    p.sub_block.centrifugal = false;
    let off = model(p);
    for (d, extra) in [(1e-4, 0.2612345533882041), (0.1, 247.82887144134398)] {
        let mut y = on.initial_state();
        y[on.id()] = d;
        let diff = rhs(&on, 7.0, &y)[on.ivb()] - rhs(&off, 7.0, &y)[on.ivb()];
        near(diff, extra, 1e-6, &format!("centrifugal at d = {d}"));
    }
    // outward: same sign as the deflection
    let mut y = on.initial_state();
    y[on.id()] = -0.1;
    let diff = rhs(&on, 7.0, &y)[on.ivb()] - rhs(&off, 7.0, &y)[on.ivb()];
    near(diff, -247.82887144134398, 1e-6, "centrifugal at d = −0.1");
}

/// One layer under a sub-block moving with it (no contact force), constant
/// height, drum-referenced damping 0: only the drum interface acts.
fn short_column(n: usize) -> Model {
    let mut p = ModelParams::default();
    p.column.layers = n;
    p.column.height_final = p.column.height_initial;
    p.layer_damping.coefficient = 0.0;
    model(p)
}

#[test]
fn drum_interface_uses_half_a_layer_and_interior_interfaces_a_whole_one() {
    // N = 1: Δh = 40 mm, δ_0 = 20 mm, m = 850·1e-4·0.04 = 3.4e-3 kg,
    // γ̇ = 0.2/0.02 = 10 1/s, I = 10 sqrt(m/1e5), μ = 200 + 5000 sqrt(I),
    // F_0 = A μ γ̇ = 0.41470 N, v̇_1 = −F_0/m, P_0 = F_0 · 0.2
    let m = short_column(1);
    let mut y = m.initial_state();
    y[m.iv(0)] += 0.2;
    y[m.ivb()] = y[m.iv(0)];
    let f = rhs(&m, 1.0, &y);
    near(f[m.iv(0)], -121.97170626045553, 1e-12, "v̇_1, N = 1");
    let mut obs = m.new_observation();
    m.observe(1.0, &y, &mut obs);
    near(obs.shear[0].force, 0.41470380128554885, 1e-13, "F_0");
    near(obs.interface_heat[0], 0.08294076025710978, 1e-13, "P_0");
    near(obs.heat[0], 0.08294076025710978, 1e-13, "Q_1 = P_0");
    near(
        obs.power.drum,
        -0.41470380128554885 * 48.0 / 3.6,
        1e-13,
        "P_drum",
    );

    // N = 2: Δh = 20 mm, m = 1.7e-3 kg, layer 2 faster by 0.2 m/s than layer 1
    // (at V_dr): γ̇_1 = 0.2/0.02, F_1 = 0.38054 N acts +F_1 on layer 1, −F_1 on layer 2
    let m = short_column(2);
    let mut y = m.initial_state();
    y[m.iv(1)] += 0.2;
    y[m.ivb()] = y[m.iv(1)];
    let f = rhs(&m, 1.0, &y);
    near(f[m.iv(0)], 223.8492099072729, 1e-12, "v̇_1, N = 2");
    near(f[m.iv(1)], -223.8492099072729, 1e-12, "v̇_2, N = 2");
    let mut obs = m.new_observation();
    m.observe(1.0, &y, &mut obs);
    assert_eq!(obs.heat[0], 0.0);
    near(
        obs.heat[1],
        0.07610873136847279,
        1e-13,
        "Q_2 = P_1 (+ P_T = 0)",
    );
}

#[test]
fn top_layer_heat_includes_the_contact() {
    // Q_N = P_{N−1} + P_T with P_T = Φ(Δv)·Δv (docs/model.md §8)
    let m = short_column(2);
    let mut y = m.initial_state();
    y[m.ivb()] = y[m.iv(1)] + 0.5;
    let mut obs = m.new_observation();
    m.observe(1.0, &y, &mut obs);
    // Φ(0.5) = F_n μ_f(0.5) tanh(500) = 5.725072196871435 N (friction test above)
    near(obs.contact.force, 5.725072196871435, 1e-13, "Φ(0.5)");
    near(obs.contact_heat, 0.5 * 5.725072196871435, 1e-13, "P_T");
    near(obs.heat[1], 0.5 * 5.725072196871435, 1e-13, "Q_N");
    assert_eq!(obs.heat[0], 0.0);
    // the contact pushes the top layer forward and holds the sub-block back
    let f = rhs(&m, 1.0, &y);
    near(f[m.iv(1)], 5.725072196871435 / 1.7e-3, 1e-12, "v̇_N");
}
