//! The planar model (docs/model.md §18, issue 25's verification list): the
//! 1D model as its special case to the bit, rotation covariance, the energy
//! budget at a slip angle and in combined slip, the ISO 8855 signs.

use slushsim::model::*;
use slushsim::output::TableShape;
use slushsim::output::table::{Table, TableRecorder};
use slushsim::run::{RunOptions, RunResult, run};
use slushsim::solver::SolverOptions;

fn solve(m: &Model, ro: &RunOptions, so: &SolverOptions) -> (Table, RunResult) {
    let mut rec = TableRecorder::new(TableShape::of(m), Vec::new());
    let res = run(m, ro, so, &mut rec).unwrap();
    (rec.finish(), res)
}

/// Option families of the 1D model, each with the planar path forced.
fn families() -> Vec<(&'static str, ModelParams, f64)> {
    let mut out = vec![("reference", ModelParams::default(), 14.0)];
    let mut p = ModelParams::default();
    p.thermal.coupling = ThermalCoupling::Viscosity;
    p.column.formulation = Formulation::Consistent;
    out.push(("consistent column, melting with viscosity coupling", p, 4.0));
    let mut p = ModelParams::default();
    p.friction.sign = SignLaw::Linear;
    p.friction.pressure_factor_argument = PressureFactorArgument::SlipVelocity;
    p.friction.gamma_p = 0.8;
    p.layer_damping.reference = DampingReference::Drum;
    p.viscosity.inertial_number = InertialNumber::Granular;
    p.viscosity.confining_pressure = ConfiningPressure::Contact;
    out.push((
        "linear sign, printed eq. 11, drum damping, granular",
        p,
        4.0,
    ));
    let mut p = ModelParams::default();
    p.column.height_profile = HeightProfile::Table;
    p.column.height_table = Some(HeightTable {
        t: vec![0.0, 1.0, 3.0],
        h: vec![0.03, 0.035, 0.04],
    });
    p.column.compaction_exponent = 0.5;
    p.drive.tire_speed = Some(SignalSpec::Ramp {
        from: 13.0,
        to: 15.5,
        t_start: 0.2,
        t_end: Some(2.5),
    });
    out.push(("rising column (thermal states), tire speed drive", p, 3.0));
    out
}

/// At α = 0 the planar equations keep every y component at zero, and each x
/// component is computed with the 1D model's operations: the planar path,
/// forced with `drive.planar = true`, gives the 1D run's every output column
/// (and its steps, budget and peak) to the bit, in every option family.
#[test]
fn planar_at_zero_slip_angle_is_the_1d_model_to_the_bit() {
    for (name, p, duration) in families() {
        let ro = RunOptions {
            duration,
            output_interval: 1e-3,
        };
        let so = SolverOptions::default();
        let one = Model::new(p.clone(), duration).unwrap();
        let mut q = p.clone();
        q.drive.planar = true;
        q.drive.slip_angle = Some(SignalSpec::constant(0.0));
        let two = Model::new(q, duration).unwrap();
        assert!(!one.is_planar() && two.is_planar(), "{name}");
        let (a, ra) = solve(&one, &ro, &so);
        let (b, rb) = solve(&two, &ro, &so);
        assert_eq!(ra.stats, rb.stats, "{name}: solver work");
        assert_eq!(a.len(), b.len());
        for (j, col) in a.names.iter().enumerate() {
            let (x, y) = (&a.columns[j], &b.columns[j]);
            assert_eq!(&b.names[j], col);
            for k in 0..x.len() {
                // == (not to_bits): an exact zero may differ in sign
                assert!(
                    x[k] == y[k],
                    "{name}: {col}[{k}] 1D {} planar {}",
                    x[k],
                    y[k]
                );
            }
        }
        for col in &b.names[a.names.len()..] {
            let v = b.get(col).unwrap();
            assert!(v.iter().all(|&x| x == 0.0), "{name}: {col} is not zero");
        }
        assert_eq!(ra.budget, rb.budget, "{name}");
        assert_eq!(ra.peak, rb.peak, "{name}");
        assert_eq!(ra.heat_per_layer, rb.heat_per_layer, "{name}");
        assert_eq!(ra.melting, rb.melting, "{name}");
    }
}

/// Rolling contact at α = 0: the planar passages are the 1D passages.
#[test]
fn planar_rolling_at_zero_slip_angle_is_the_1d_rolling_to_the_bit() {
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        every: 9,
        ..ContactParams::default()
    };
    let so = SolverOptions::default();
    let one = Model::new(ModelParams::default(), 14.0).unwrap();
    let mut q = ModelParams::default();
    q.drive.planar = true;
    let two = Model::new(q, 14.0).unwrap();
    let a = slushsim::rolling::rolling(&one, &contact, &so, 14.0).unwrap();
    let b = slushsim::rolling::rolling(&two, &contact, &so, 14.0).unwrap();
    assert_eq!(a.passages.len(), b.passages.len());
    for (p, r) in a.passages.iter().zip(&b.passages) {
        assert_eq!(p.mu_bar, r.mu_bar, "passage {}", p.index);
        assert_eq!(p.heat_per_layer, r.heat_per_layer);
        assert_eq!(p.energy_residual, r.energy_residual);
        assert_eq!(p.stats, r.stats);
        assert_eq!(r.mu_bar_y, 0.0);
        assert_eq!(r.aligning_moment, 0.0);
    }
}

/// Rotation covariance (library level): with the centrifugal term off and
/// an isotropic block (k_y = k_e, c_y = c_e), turning the drum and the belt
/// by the same angle θ turns the 1D results: every velocity and force has
/// the 1D magnitude in the direction θ, every heat and budget term is the
/// 1D one.
#[test]
fn turning_drum_and_belt_turns_the_1d_results() {
    let mut p = ModelParams::default();
    p.sub_block.centrifugal = false;
    let duration = 14.0;
    let ro = RunOptions {
        duration,
        output_interval: 1e-2,
    };
    // the step sequence of an adaptive method follows the rounding of its
    // error estimate, which is not that of the turned coordinates: at the
    // default tolerance two runs differ by the integration error (1.4e-8 of
    // V_dr measured); at rtol 1e-11 that is far below what is compared
    let so = SolverOptions::default().with_tolerances(1e-11, 1e-13);
    let one = Model::new(p.clone(), duration).unwrap();
    let (a, ra) = solve(&one, &ro, &so);
    for theta in [0.3f64, -2.0, 2.9] {
        let mut m = Model::new(p.clone(), duration).unwrap();
        m.rotate_frame(theta);
        let (b, rb) = solve(&m, &ro, &so);
        let (s, c) = theta.sin_cos();
        let n = 9;
        let worst = std::cell::Cell::new(0.0f64);
        let close = |x: f64, y: f64, scale: f64, what: &str| {
            worst.set(worst.get().max((x - y).abs() / scale));
            assert!(
                (x - y).abs() <= 5e-9 * scale,
                "θ = {theta}: {what}: {x} vs {y} (scale {scale})"
            );
        };
        let pairs: Vec<(String, String, f64)> = (1..=n)
            .map(|i| (format!("v_{i}"), format!("v_{i}_y"), 20.0))
            .chain([
                ("v_b".into(), "v_b_y".into(), 20.0),
                ("F_T".into(), "F_y".into(), 10.0),
                ("deflection".into(), "deflection_y".into(), 1e-3),
            ])
            .collect();
        for (x, y, scale) in &pairs {
            let (r, bx, by) = (a.get(x).unwrap(), b.get(x).unwrap(), b.get(y).unwrap());
            for k in 0..r.len() {
                close(bx[k], r[k] * c, *scale, x);
                close(by[k], r[k] * s, *scale, y);
            }
        }
        for name in [
            "Q_9",
            "E_1",
            "E_9",
            "P_T",
            "W_drum",
            "W_carcass",
            "mechanical_energy",
        ] {
            let (r, t) = (a.get(name).unwrap(), b.get(name).unwrap());
            let scale = r.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for k in 0..r.len() {
                close(t[k], r[k], scale, name);
            }
        }
        eprintln!("θ = {theta}: largest scaled difference {:.2e}", worst.get());
        // the error norm takes each vector whole: the same work, to a few steps
        let (sa, sb) = (ra.stats.steps as f64, rb.stats.steps as f64);
        assert!(
            (sa - sb).abs() <= 0.02 * sa,
            "θ = {theta}: {sa} vs {sb} steps"
        );
        close(
            rb.budget.friction_heat,
            ra.budget.friction_heat,
            100.0,
            "heat",
        );
        assert!(rb.budget.relative_residual.abs() < 1e-6);
    }
}

/// The energy budget (dot products, docs/model.md §9 made planar) closes
/// to the integration error at a slip angle and in combined slip, in a
/// continuous run and in every rolling passage, as in 1D.
#[test]
fn the_energy_budget_closes_at_a_slip_angle_and_in_combined_slip() {
    let so = SolverOptions::default();
    // (what, slip, slip angle)
    let cases = [
        (
            "pure cornering, α ramp 0 → 12°",
            SignalSpec::constant(0.0),
            SignalSpec::Ramp {
                from: 0.0,
                to: 12.0,
                t_start: 0.0,
                t_end: None,
            },
        ),
        (
            "combined, the reference κ ramp at α = 4°",
            SignalSpec::Ramp {
                from: 0.0,
                to: 0.3,
                t_start: 0.0,
                t_end: None,
            },
            SignalSpec::constant(4.0),
        ),
        (
            "combined braking, κ = −0.1, α ramp −8° → 8°",
            SignalSpec::constant(-0.1),
            SignalSpec::Ramp {
                from: -8.0,
                to: 8.0,
                t_start: 0.0,
                t_end: None,
            },
        ),
    ];
    for (what, slip, alpha) in cases {
        let mut p = ModelParams::default();
        p.drive.slip = Some(slip);
        p.drive.slip_angle = Some(alpha);
        p.sub_block.lateral_stiffness = Some(12e3);
        let ro = RunOptions {
            duration: 14.0,
            output_interval: 1e-2,
        };
        let m = Model::new(p.clone(), 14.0).unwrap();
        let (t, r) = solve(&m, &ro, &so);
        let b = &r.budget;
        assert!(
            b.relative_residual.abs() < 1e-7,
            "{what}: relative residual {:e} of {} J",
            b.relative_residual,
            b.gross_input
        );
        assert!(r.warnings.is_empty(), "{what}: {:?}", r.warnings);
        // the lateral force is there: not a 1D run in disguise
        let fy = t.get("F_y").unwrap();
        assert!(fy.iter().any(|f| f.abs() > 0.5), "{what}");
        let contact = ContactParams {
            mode: ContactMode::Rolling,
            every: 7,
            ..ContactParams::default()
        };
        let rr = slushsim::rolling::rolling(&m, &contact, &so, 14.0).unwrap();
        assert!(
            rr.max_relative_residual() < 1e-6,
            "{what}: rolling residual {:e}",
            rr.max_relative_residual()
        );
    }
}

/// Signs, from ISO 8855 and the MF 6.1 definitions (Pacejka, Tire and
/// Vehicle Dynamics, 3rd ed., 4.3.2): the wheel frame has x forward, z up, y
/// to the left; the slip angle is positive when the wheel centre moves to
/// the left of the heading (here: the drum surface moves at +α, to the left
/// of the wheel plane, under the tire); F_x > 0 in traction (the road drives
/// the vehicle forward: V_T > V_dr cos α, κ > 0), and a positive slip angle
/// gives a negative lateral force, so the cornering stiffness
/// `C_Fα = ∂F_y/∂α` at α = 0, and PKY1 in a `.tir` file, is negative. With
/// drum-referenced layer damping (no zero-slip offset, docs/model.md §17)
/// braking gives F_x < 0.
#[test]
fn traction_gives_positive_fx_and_positive_slip_angle_negative_fy() {
    let mut sc = slushsim::scenario::Scenario::default();
    sc.column.height_final = sc.column.height_initial;
    sc.layer_damping.reference = DampingReference::Drum;
    let point = |slip: f64, slip_angle: f64| {
        let c = slushsim::rolling::SteadyCondition {
            wheel_load: 4000.0,
            slip,
            slip_angle,
        };
        slushsim::rolling::steady_state(&sc, &c, &Default::default()).unwrap()
    };
    let traction = point(0.1, 0.0);
    assert!(traction.mu_bar_x > 0.05 && traction.mu_bar_y == 0.0);
    let braking = point(-0.1, 0.0);
    assert!(braking.mu_bar_x < -0.05);
    let left = point(0.0, 3.0);
    let right = point(0.0, -3.0);
    assert!(
        left.mu_bar_y < -0.02,
        "α > 0: F_y < 0, got {}",
        left.mu_bar_y
    );
    assert!(
        right.mu_bar_y > 0.02,
        "α < 0: F_y > 0, got {}",
        right.mu_bar_y
    );
    // mirror symmetry of an isotropic model about the wheel plane
    assert!((left.mu_bar_y + right.mu_bar_y).abs() < 1e-6);
    assert!((left.aligning_moment + right.aligning_moment).abs() < 1e-8);
    assert!((left.mu_bar_x - right.mu_bar_x).abs() < 1e-6);
    // the cornering stiffness of a rolling α sweep is negative
    sc.contact.mode = ContactMode::Rolling;
    sc.drive.slip = Some(SignalSpec::constant(0.0));
    sc.drive.slip_angle = Some(SignalSpec::Ramp {
        from: -2.0,
        to: 2.0,
        t_start: 0.0,
        t_end: None,
    });
    sc.run.duration = 2.0;
    sc.contact.every = 2;
    let r = slushsim::rolling::from_scenario(&sc, "sweep").unwrap();
    let lat = r.lateral.unwrap();
    let k = lat.cornering_stiffness.unwrap();
    assert!(k < -0.5, "C_Fα/F_z = {k} 1/rad");
    assert!(lat.peak_mu_bar_y.abs() > 0.02);
}

/// The brush-model limit (docs/model.md §18): slush that moves with the
/// drum (very viscous and thin: its damping μ0 A/h = 5e5 N·s/m against
/// k_y t_c = 170 N·s/m) and α ≈ 0.01°, so that the block sticks through the
/// patch: the lateral deflection grows linearly at V_dr sin α, and the
/// pneumatic trail tends to L_c/6 times (k_y t_c²/2 − 3 m_b)/(k_y t_c²/2 +
/// c_y t_c + m_b) = 0.9725 for the reference block at 48 km/h (the block's
/// damper and its entry impulse m_b V sin α). The approach is linear in α,
/// ≈ 1 − 2λ with λ = k_y L_c tan α/(6 μ_f F̄_n) (the trailing edge, where the
/// parabolic load vanishes, slides): 2λ = 0.0106 at 0.005°, 0.0211 at 0.01°.
#[test]
fn a_sticking_block_on_slush_that_moves_with_the_drum_has_the_brush_trail() {
    let mut sc = slushsim::scenario::Scenario::default();
    sc.column.height_initial = 2e-3;
    sc.column.height_final = 2e-3;
    sc.column.layers = 3;
    sc.viscosity.mu0 = 1e7;
    sc.viscosity.a = 0.0;
    sc.layer_damping.reference = DampingReference::Drum;
    sc.run.duration = 0.5;
    let sb = sc.sub_block.clone();
    let friction = slushsim::model::laws::Friction::new(&sc.friction);
    for alpha in [0.005f64, 0.01] {
        let c = slushsim::rolling::SteadyCondition {
            wheel_load: 4000.0,
            slip: 0.0,
            slip_angle: alpha,
        };
        let r = slushsim::rolling::steady_state(&sc, &c, &Default::default()).unwrap();
        let tc = r.last.duration;
        let (k, cy, m) = (sb.stiffness, sb.damping, sb.mass);
        let ratio = (k * tc * tc / 2.0 - 3.0 * m) / (k * tc * tc / 2.0 + cy * tc + m);
        assert!((ratio - 0.9725).abs() < 5e-4, "{ratio}");
        let limit = r.contact_length / 6.0 * ratio;
        let f_n = r.last.mean_load;
        let mu = friction.coefficient(0.0, f_n / sb.contact_area);
        let lambda = k * r.contact_length * alpha.to_radians().tan() / (6.0 * mu * f_n);
        let got = r.trail.unwrap();
        let rel = got / limit;
        assert!(
            (rel - 1.0).abs() < 0.03 && (1.0 - rel - 2.0 * lambda).abs() < 0.005,
            "α = {alpha}°: trail {got} m = {rel} of the brush limit {limit} m (1 − 2λ = {})",
            1.0 - 2.0 * lambda
        );
        assert!(got > 0.0 && r.aligning_moment > 0.0, "self-aligning");
    }
    let alpha: f64 = 0.01;
    // the deflection grows linearly: its slope over the middle of the patch
    // is V_dr sin α, less the creep of the regularised stick, F/(μ F_n/ε_v)
    // (≈ 1 % at the centre, where k_y d_y ≈ 0.2 N and μ F_n/ε_v ≈ 9 kN·s/m)
    let mut s = sc.clone();
    s.contact.mode = ContactMode::Rolling;
    s.drive.slip = Some(SignalSpec::constant(0.0));
    s.drive.slip_angle = Some(SignalSpec::constant(alpha));
    let m = s.build("brush").unwrap();
    let p = &slushsim::rolling::rolling(&m, &s.contact, &s.solver, 0.2)
        .unwrap()
        .passages[0];
    let series = slushsim::rolling::record_passage(&m, &s.contact, &s.solver, p, 201).unwrap();
    let lat = series.lateral.unwrap();
    let v = REFERENCE_DRUM_SPEED * alpha.to_radians().sin();
    for k in (40..=160).step_by(20) {
        let slope = (lat.deflection[k + 10] - lat.deflection[k - 10])
            / (series.t[k + 10] - series.t[k - 10]);
        assert!(
            (slope / v - 1.0).abs() < 0.03,
            "sample {k}: d_y grows at {slope} m/s, V_dr sin α = {v} m/s"
        );
    }
}

/// Combined slip (isotropic friction): at a fixed slip angle more
/// longitudinal slip lowers |F_y|, and the force coefficient vector never
/// leaves the circle of radius μ_f(|Δv|) at the sliding speed reached (the
/// friction law's value), which it reaches once the block slides.
#[test]
fn combined_slip_shares_the_friction_circle() {
    let mut sc = slushsim::scenario::Scenario::default();
    sc.column.height_final = sc.column.height_initial;
    let friction = slushsim::model::laws::Friction::new(&sc.friction);
    let mut last = f64::INFINITY;
    for slip in [0.0, 0.02, 0.05, 0.1, 0.2, 0.3] {
        let c = slushsim::rolling::SteadyCondition {
            wheel_load: 4000.0,
            slip,
            slip_angle: 4.0,
        };
        let r = slushsim::rolling::steady_state(&sc, &c, &Default::default()).unwrap();
        assert!(
            r.mu_bar_y < 0.0 && r.mu_bar_y.abs() < last,
            "κ = {slip}: {}",
            r.mu_bar_y
        );
        last = r.mu_bar_y.abs();
    }
    // a continuous κ sweep at α = 4°: every sample inside its circle
    let mut p = ModelParams::default();
    p.drive.slip_angle = Some(SignalSpec::constant(4.0));
    let m = Model::new(p, 14.0).unwrap();
    let ro = RunOptions {
        duration: 14.0,
        output_interval: 1e-2,
    };
    let (t, _) = solve(&m, &ro, &SolverOptions::default());
    let (mux, muy) = (t.get("mu_T").unwrap(), t.get("mu_y").unwrap());
    let (vb, vn, dvy) = (
        t.get("v_b").unwrap(),
        t.get("v_9").unwrap(),
        t.get("dv_y").unwrap(),
    );
    let fnn = t.get("F_n").unwrap();
    let mut saturated = 0;
    for k in 0..mux.len() {
        let u = (vb[k] - vn[k]).hypot(dvy[k]);
        let radius = friction.coefficient(u, fnn[k] / 1e-4);
        let mag = mux[k].hypot(muy[k]);
        assert!(
            mag <= radius * (1.0 + 1e-12),
            "sample {k}: |μ| = {mag} > μ_f = {radius}"
        );
        if u > 0.01 && mag > 0.99 * radius {
            saturated += 1;
        }
    }
    assert!(
        saturated > 100,
        "the block slides on the circle: {saturated} samples"
    );
}
