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
