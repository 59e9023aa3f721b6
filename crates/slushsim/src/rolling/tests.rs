//! Rolling contact against known answers (docs/model.md §17): zero force
//! at zero slip, the independently integrated μ̄ of section 17, an analytic
//! sub-block response, the energy budget, and independence of the output
//! sampling and of every-k-th subsampling.

use super::*;
use crate::model::laws::Friction;
use crate::model::{ContactMode, DampingReference, ModelParams, PressureDistribution, SignalSpec};

/// Layer damping of a test: none, or the reference 0.04 N·s/m against ground or drum.
type Damping = Option<DampingReference>;

fn params_at_slip(s: f64, damping: Damping) -> ModelParams {
    let mut p = ModelParams::default();
    p.drive.slip = Some(SignalSpec::constant(s));
    match damping {
        None => p.layer_damping.coefficient = 0.0,
        Some(r) => p.layer_damping.reference = r,
    }
    p
}

fn contact(d: PressureDistribution) -> ContactParams {
    ContactParams {
        mode: ContactMode::Rolling,
        pressure_distribution: d,
        ..ContactParams::default()
    }
}

/// The first passage of a model at constant slip.
fn first_passage(s: f64, damping: Damping, d: PressureDistribution) -> Passage {
    let m = Model::new(params_at_slip(s, damping), 0.01).unwrap();
    let r = rolling(&m, &contact(d), &SolverOptions::default(), 0.01).unwrap();
    r.passages[0].clone()
}

#[test]
fn zero_slip_without_ground_damping_transmits_nothing() {
    for damping in [None, Some(DampingReference::Drum)] {
        for d in [
            PressureDistribution::Uniform,
            PressureDistribution::Parabolic,
        ] {
            let p = first_passage(0.0, damping, d);
            assert!(p.mu_bar.abs() < 1e-12, "{damping:?} {d:?}: {}", p.mu_bar);
            assert!(p.heat_per_layer.iter().all(|e| e.abs() < 1e-15));
        }
    }
}

/// Asserts `x` rounds to `expected` given to `digits` significant digits.
fn rounds_to(x: f64, expected: f64, digits: i32, what: &str) {
    let unit = 10f64.powi(expected.abs().log10().floor() as i32 - digits + 1);
    assert!(
        (x - expected).abs() <= 0.5 * unit,
        "{what}: mu_bar = {x:.6}, docs/model.md §17 gives {expected} (±{})",
        0.5 * unit
    );
}

#[test]
fn matches_the_independent_values_of_section_17_without_layer_damping() {
    let table = [
        (0.002, 0.0010),
        (0.01, 0.0055),
        (0.05, 0.035),
        (0.1, 0.082),
        (0.2, 0.19),
        (0.3, 0.27),
    ];
    for (s, mu) in table {
        let p = first_passage(s, None, PressureDistribution::Uniform);
        rounds_to(p.mu_bar, mu, 2, &format!("S_x = {s}, uniform, no damping"));
    }
}

#[test]
fn ground_referenced_damping_gives_the_offset_of_section_17() {
    let g = Some(DampingReference::Ground);
    let p = first_passage(0.0, g, PressureDistribution::Uniform);
    rounds_to(p.mu_bar, 0.115, 3, "S_x = 0, uniform, ground damping");
    rounds_to(
        first_passage(0.2, g, PressureDistribution::Uniform).mu_bar,
        0.26,
        2,
        "S_x = 0.2",
    );
    rounds_to(
        first_passage(0.3, g, PressureDistribution::Uniform).mu_bar,
        0.22,
        2,
        "S_x = 0.3",
    );
}

#[test]
fn mu_bar_rises_with_small_slip_and_stays_below_static_friction() {
    let slips = [0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1];
    for damping in [None, Some(DampingReference::Drum)] {
        for d in [
            PressureDistribution::Uniform,
            PressureDistribution::Parabolic,
        ] {
            let p = params_at_slip(0.0, damping);
            let f = Friction::new(&p.friction);
            let mut prev = f64::NEG_INFINITY;
            for s in slips {
                let ps = first_passage(s, damping, d);
                // μ_f(0, p) at the largest pressure of the passage bounds it from above
                let peak_pressure = ps.mean_load
                    * if d == PressureDistribution::Parabolic {
                        1.5
                    } else {
                        1.0
                    }
                    / p.sub_block.contact_area;
                let mu_static = f.coefficient(0.0, peak_pressure);
                assert!(
                    ps.mu_bar > prev,
                    "{damping:?} {d:?} S_x = {s}: {} after {prev}",
                    ps.mu_bar
                );
                assert!(
                    ps.mu_bar < mu_static,
                    "{damping:?} {d:?} S_x = {s}: {} >= mu_f(0,p) = {mu_static}",
                    ps.mu_bar
                );
                prev = ps.mu_bar;
            }
        }
    }
}

/// Sub-block sliding on slush that cannot move (density 1e12 kg/m³), with a
/// friction coefficient that depends on neither Δv nor p and no centrifugal
/// term: the friction force is the known ramp μ·F_n(τ) of the parabolic load,
/// and the deflection obeys `m u'' + c u' + k u = −μ F̄ 6 (τ/t_c − τ²/t_c²)`,
/// `u(0) = u'(0) = 0`, whose solution is a quadratic plus a damped
/// oscillation (docs/decisions.md).
#[test]
fn sliding_passage_reproduces_the_analytic_spring_damper_response() {
    let mut p = params_at_slip(0.2, None);
    p.column.density_initial = 1e12;
    p.column.density_max = 1e12;
    p.friction.gamma_v = 0.0;
    p.friction.mu_p1 = p.friction.mu_p0;
    p.sub_block.centrifugal = false;
    let mu = p.friction.mu_v0 * p.friction.mu_p0;
    let (m, c, k) = (p.sub_block.mass, p.sub_block.damping, p.sub_block.stiffness);
    let model = Model::new(p, 0.01).unwrap();
    let cp = contact(PressureDistribution::Parabolic);
    // tighter than rolling mode's default rtol 1e-7, so that the 1e-6
    // agreement below checks the equations, not the tolerance
    let solver = SolverOptions::default().with_tolerances(1e-9, 1e-12);
    let r = rolling(&model, &cp, &solver, 0.01).unwrap();
    let ps = &r.passages[0];
    assert!((ps.mu_bar - mu).abs() < 1e-12, "{}", ps.mu_bar);
    assert_eq!(ps.sliding_fraction, 1.0);
    let series = record_passage(&model, &cp, &solver, ps, 101).unwrap();
    let tc = ps.duration;
    let (a1, a2) = (
        -6.0 * mu * ps.mean_load / tc,
        6.0 * mu * ps.mean_load / (tc * tc),
    );
    let p2 = a2 / k;
    let p1 = (a1 - 2.0 * c * p2) / k;
    let p0 = -(c * p1 + 2.0 * m * p2) / k;
    let alpha = c / (2.0 * m);
    let wd = (k / m - alpha * alpha).sqrt();
    let (ca, cb) = (-p0, (-p1 - alpha * p0) / wd);
    let u = |t: f64| {
        p0 + p1 * t + p2 * t * t + (-alpha * t).exp() * (ca * (wd * t).cos() + cb * (wd * t).sin())
    };
    let du = |t: f64| {
        p1 + 2.0 * p2 * t
            + (-alpha * t).exp()
                * ((-alpha * ca + wd * cb) * (wd * t).cos()
                    + (-alpha * cb - wd * ca) * (wd * t).sin())
    };
    let scale = series.deflection.iter().fold(0.0f64, |a, d| a.max(d.abs()));
    assert!(scale > 1e-4, "the response is not trivial: {scale}");
    for (i, &t) in series.t.iter().enumerate() {
        let tau = t - ps.start;
        let ed = (series.deflection[i] - u(tau)).abs();
        let ev = (series.sub_block_velocity[i] - ps.tire_speed - du(tau)).abs();
        assert!(
            ed < 1e-6 * scale,
            "tau = {tau}: d = {} vs {}",
            series.deflection[i],
            u(tau)
        );
        assert!(
            ev < 1e-5,
            "tau = {tau}: v_b - V_T = {} vs {}",
            series.sub_block_velocity[i] - ps.tire_speed,
            du(tau)
        );
    }
}

fn reference_rolling(every: usize, duration: f64) -> (Model, RollingResult) {
    let model = Model::new(ModelParams::default(), 14.0).unwrap();
    let c = ContactParams {
        every,
        ..contact(PressureDistribution::Parabolic)
    };
    let r = rolling(&model, &c, &SolverOptions::default(), duration).unwrap();
    (model, r)
}

#[test]
fn reference_passages_close_the_energy_budget_and_follow_the_revolutions() {
    let (_, r) = reference_rolling(1, 14.0);
    // revolutions of 2π·0.30 m / V_T, V_T = 13.33 (1 + S_x), S_x 0 → 0.30
    assert!((105..=115).contains(&r.revolutions), "{}", r.revolutions);
    assert_eq!(r.passages.len(), r.revolutions);
    for w in r.passages.windows(2) {
        let period = 2.0 * std::f64::consts::PI * 0.30 / w[0].tire_speed;
        assert!((w[1].start - w[0].start - period).abs() < 1e-12);
    }
    for p in &r.passages {
        assert!(
            p.relative_residual.abs() < 1e-6,
            "passage {}: {}",
            p.index,
            p.relative_residual
        );
        assert!((p.duration - 0.119_375 / p.tire_speed).abs() < 1e-15);
        assert!(p.heat_per_layer.iter().all(|&e| e >= 0.0));
    }
    // the curve's points are the passages' (S_x, μ̄), in order; the
    // largest residual is the passages' largest by magnitude
    let (slip, mu) = r.mu_slip();
    assert_eq!(slip, r.passages.iter().map(|p| p.slip).collect::<Vec<_>>());
    assert_eq!(mu, r.passages.iter().map(|p| p.mu_bar).collect::<Vec<_>>());
    let worst = r
        .passages
        .iter()
        .map(|p| p.relative_residual.abs())
        .fold(0.0, f64::max);
    assert_eq!(r.max_relative_residual(), worst);
    let c = &r.curve;
    assert!(c.peak_mu_bar > 0.2 && c.peak_mu_bar < 0.3, "{c:?}");
    // the ground-referenced damping's offset at zero slip
    let zero = c.mu_bar_at_zero_slip.unwrap();
    assert!(zero > 0.08 && zero < 0.13, "{c:?}");
    assert!(c.slip_stiffness.unwrap() > 0.0);
}

#[test]
fn recording_does_not_change_the_passage_and_subsampling_keeps_its_values() {
    let (model, all) = reference_rolling(1, 2.0);
    let (_, some) = reference_rolling(5, 2.0);
    assert_eq!(some.passages.len(), all.passages.len().div_ceil(5));
    for p in &some.passages {
        let q = &all.passages[all.position(p.index).unwrap()];
        assert_eq!(p, q, "passage {}", p.index);
    }
    let solver = SolverOptions::default();
    let p = &all.passages[7];
    let mut base = model.clone();
    base.set_passage(None);
    let w = window(
        &base,
        &contact(PressureDistribution::Parabolic),
        p.start,
        p.duration,
    );
    let (a, _) = simulate_passage(&base, w, &solver, None).unwrap();
    let (b, sb) = simulate_passage(&base, w, &solver, Some(11)).unwrap();
    let (c, sc) = simulate_passage(&base, w, &solver, Some(1001)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(a.impulse / a.load_impulse, p.mu_bar);
    let (sb, sc) = (sb.unwrap(), sc.unwrap());
    assert_eq!((sb.t.len(), sc.t.len()), (11, 1001));
    // the same instants from two samplings of one dense output agree
    assert_eq!(sb.t[5], sc.t[500]);
    assert_eq!(sb.slip_velocity[5], sc.slip_velocity[500]);
}

#[test]
fn a_set_initial_state_and_a_stopped_tire_are_errors() {
    let mut p = ModelParams::default();
    p.initial.deflection = 1e-4;
    let m = Model::new(p, 1.0).unwrap();
    let e = rolling(
        &m,
        &contact(PressureDistribution::Uniform),
        &SolverOptions::default(),
        1.0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("initial"), "{e}");
    let mut p = ModelParams::default();
    p.drive.slip = Some(SignalSpec::constant(-1.0));
    let m = Model::new(p, 1.0).unwrap();
    let e = rolling(
        &m,
        &contact(PressureDistribution::Uniform),
        &SolverOptions::default(),
        1.0,
    )
    .unwrap_err();
    assert!(matches!(e, RollingError::NotRolling { .. }), "{e}");
    let m = Model::new(ModelParams::default(), 1.0).unwrap();
    let e = rolling(
        &m,
        &contact(PressureDistribution::Uniform),
        &SolverOptions::default(),
        1e-3,
    )
    .unwrap_err();
    assert!(matches!(e, RollingError::NoPassage { .. }), "{e}");
}

#[test]
fn drum_referenced_passages_close_the_budget_to_the_integration_error_of_k() {
    let mut p = ModelParams::default();
    p.layer_damping.reference = DampingReference::Drum;
    let model = Model::new(p, 14.0).unwrap();
    let c = ContactParams {
        every: 4,
        ..contact(PressureDistribution::Parabolic)
    };
    let r = rolling(&model, &c, &SolverOptions::default(), 3.0).unwrap();
    for p in &r.passages {
        // kinetic energy the column carries in: ½ ρ A h V_dr²
        let k = 0.5 * 850.0 * 1e-4 * p.height * p.drum_speed.powi(2);
        // the residual follows the integration error, ≈ rtol·K (at rolling
        // mode's default rtol 1e-7 the largest is 1.05e-7·K)
        assert!(
            p.energy_residual.abs() < 10.0 * crate::rolling::ROLLING_RTOL * k,
            "passage {}: {} J of {k} J",
            p.index,
            p.energy_residual
        );
    }
}

#[test]
fn unset_tolerances_take_rolling_modes_defaults_and_set_ones_are_kept() {
    let model = Model::new(ModelParams::default(), 1.0).unwrap();
    let c = contact(PressureDistribution::Parabolic);
    let run = |s: &SolverOptions| rolling(&model, &c, s, 1.0).unwrap();
    let unset = run(&SolverOptions::default());
    let rolling_default = run(&SolverOptions::default().with_tolerances(1e-7, 1e-9));
    let continuous_default = run(&SolverOptions::default().with_tolerances(1e-8, 1e-10));
    assert_eq!(unset.stats, rolling_default.stats);
    for (a, b) in unset.passages.iter().zip(&rolling_default.passages) {
        assert_eq!(a.mu_bar, b.mu_bar);
    }
    // the set tolerance is the one integrated with: about twice the steps
    let ratio = continuous_default.stats.steps as f64 / unset.stats.steps as f64;
    assert!(ratio > 1.5 && ratio < 3.0, "{ratio}");
    // and a set rtol with the atol left unset takes rolling mode's atol
    let half = SolverOptions {
        rtol: Some(1e-8),
        ..SolverOptions::default()
    };
    assert_eq!(
        super::solver_options(&half),
        SolverOptions::default().with_tolerances(1e-8, 1e-9)
    );
}

#[test]
fn a_passage_whose_budget_does_not_close_is_a_warning_of_the_summary() {
    let model = Model::new(ModelParams::default(), 1.0).unwrap();
    let c = contact(PressureDistribution::Parabolic);
    let mut r = rolling(&model, &c, &SolverOptions::default(), 1.0).unwrap();
    let solver = super::solver_options(&SolverOptions::default());
    assert!(super::output::residual_warnings(&r, &solver).is_empty());
    // the limit is max(1e-3, 100·rtol) = 1e-3: just above it in two passages
    r.passages[2].relative_residual = -2e-3;
    r.passages[5].relative_residual = 1.1e-3;
    let w = super::output::residual_warnings(&r, &solver);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("in 2 of 8 passages")
            && w[0].contains("-2.000e-3 (passage 2)")
            && w[0].contains("limit 1e-3"),
        "{}",
        w[0]
    );
    r.passages[2].relative_residual = f64::NAN;
    assert!(super::output::residual_warnings(&r, &solver)[0].contains("NaN (passage 2)"));
    r.passages[2].relative_residual = 1e-3;
    r.passages[5].relative_residual = 0.0;
    assert!(super::output::residual_warnings(&r, &solver).is_empty());
}
