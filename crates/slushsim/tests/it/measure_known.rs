//! Measurement import and fit against hand values: every non-SI unit, the
//! drive's time origin for a file that does not start at t = 0, the Magic
//! Formula at hand-computed points and the `.tir` block's values.

use slushsim::measure::condition::Conditioning;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::fit::{MagicFormula, fit_magic_formula};
use slushsim::measure::{AnalysisOptions, Measurement};
use slushsim::model::{DriveParams, Model, ModelParams};
use slushsim::output::measurement::tir_file;
use slushsim::tire::measured::PlainNominal;
use slushsim::tire::read_tir;

fn near(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got} vs hand value {want}"
    );
}

/// Units on every channel; the file starts at t = 2.5 s.
const UNITS: &str = "\
time,Fz,Fx,wT,wD,R
2500,4.0,1.2,2700,60,300
2600,4.0,0.8,2700,60,300
2700,5.0,1.0,3600,90,250
2800,4.0,0.4,2700,60,300
";

fn units_options() -> ImportOptions {
    let mut o = ImportOptions::default();
    for (ch, col, unit) in [
        ("t", "time", "ms"),
        ("F_z", "Fz", "kN"),
        ("F_x", "Fx", "kN"),
        ("omega_T", "wT", "deg/s"),
        ("omega_dr", "wD", "rpm"),
        ("R_dyn", "R", "mm"),
    ] {
        o.columns.insert(ch.into(), col.into());
        o.units.insert(ch.into(), unit.into());
    }
    o
}

fn units_file() -> Measurement {
    parse(UNITS, "units.csv", &units_options()).unwrap()
}

#[test]
fn every_unit_converts_as_by_hand() {
    let m = units_file();
    // ms → s
    for (got, want) in m.t.iter().zip([2.5, 2.6, 2.7, 2.8]) {
        near(*got, want, 1e-15, "t");
    }
    // kN → N
    assert_eq!(m.wheel_load[0], 4000.0);
    near(m.longitudinal_force[0], 1200.0, 1e-15, "F_x");
    // mm → m
    near(m.dynamic_radius[0], 0.3, 1e-15, "R_dyn");
    near(m.dynamic_radius[2], 0.25, 1e-15, "R_dyn");
    // V_T = ω_T R_dyn: 2700 deg/s = 15π rad/s, × 0.3 m = 14.137 m/s
    near(m.tire_speed[0], 14.137166941154069, 1e-15, "V_T from deg/s");
    // 3600 deg/s = 20π rad/s, × 0.25 m = 5π m/s
    near(m.tire_speed[2], 5.0 * std::f64::consts::PI, 1e-15, "V_T");
    // V_dr = ω_dr R_drum: 60 rpm = 2π rad/s, × 1.9 m = 11.938 m/s
    near(m.drum_speed[0], 11.938052083641212, 1e-15, "V_dr from rpm");
    near(
        m.drum_speed[2],
        1.5 * 11.938052083641212,
        1e-15,
        "V_dr 90 rpm",
    );
    // speeds given directly in km/h: 48 km/h = 13.333 m/s, 72 km/h = 20 m/s
    let mut o = ImportOptions::default();
    o.units.insert("V_T".into(), "km/h".into());
    o.units.insert("V_dr".into(), "km/h".into());
    let m = parse(
        "t,F_z,F_x,V_T,V_dr\n0,4000,0,72,48\n0.1,4000,0,72,48\n",
        "kmh.csv",
        &o,
    )
    .unwrap();
    near(m.tire_speed[1], 20.0, 1e-15, "V_T km/h");
    near(m.drum_speed[1], 13.333333333333332, 1e-15, "V_dr km/h");
}

#[test]
fn derived_quantities_of_the_unit_file_by_hand() {
    let a = units_file().analyze(&AnalysisOptions::default()).unwrap();
    // μ_x = F_x/F_z = 1200/4000; S_x = (V_T − V_dr)/V_dr; F_n = F_z A/A_print
    near(a.raw.force_coefficient[0], 0.3, 1e-15, "μ_x");
    near(
        a.raw.slip[0],
        (14.137166941154069 - 11.938052083641212) / 11.938052083641212,
        1e-14,
        "S_x",
    );
    near(
        a.raw.sub_block_load[0],
        4000.0 * 1e-4 / 0.0191,
        1e-15,
        "F_n",
    );
    let s = &a.summary;
    // duration from the first to the last sample; the peak at the file's own time
    near(s.duration_s, 0.3, 1e-14, "duration");
    assert_eq!(s.peak_time_s, 2.5);
    near(s.peak_force_coefficient, 0.3, 1e-15, "peak μ_x");
    near(s.sample_rate_hz, 10.0, 1e-12, "sampling rate");
}

/// The summary's peak is the largest |μ_x| with its sign, as the model's
/// (summary.json `peak_force_coefficient`): a braking test's is its most
/// negative μ_x, not the largest signed value near zero. Of equal samples
/// (a plateau, or a force logged in whole newtons) it is the first.
#[test]
fn the_peak_of_a_braking_test_is_its_largest_magnitude_at_its_first_sample() {
    for (sign, v_t) in [(1.0, 14.0), (-1.0, 12.0)] {
        let mut csv = String::from("t,F_z,F_x,V_T,V_dr\n");
        for (k, fx) in [400.0, 1200.0, 1200.0, 800.0].iter().enumerate() {
            let v = v_t + 0.1 * sign * k as f64;
            csv += &format!("{},4000,{},{v},13\n", 0.1 * k as f64, sign * fx);
        }
        let m = parse(&csv, "peak.csv", &ImportOptions::default()).unwrap();
        let s = m.analyze(&AnalysisOptions::default()).unwrap().summary;
        let what = format!("sign {sign}");
        near(s.peak_force_coefficient, sign * 0.3, 1e-15, &what);
        near(s.peak_time_s, 0.1, 1e-15, &what);
        // S_x = (V_T − V_dr)/V_dr at the second sample
        near(s.peak_slip, (v_t + 0.1 * sign - 13.0) / 13.0, 1e-13, &what);
    }
}

#[test]
fn the_drive_starts_at_the_first_sample_of_a_file_that_does_not_start_at_zero() {
    let m = units_file();
    // the raw drive: the samples themselves at model time
    let c = m
        .conditioned_drive(&DriveParams::default(), Conditioning::Raw, None)
        .unwrap();
    let (drive, duration) = (c.drive, c.duration);
    near(duration, 0.3, 1e-14, "run duration");
    let p = ModelParams {
        drive,
        ..ModelParams::default()
    };
    let model = Model::new(p, duration).unwrap();
    // model time τ = t − 2.5 s: each sample's values at its own τ
    for (k, tau) in [0.0, 0.1, 0.2, 0.3].into_iter().enumerate() {
        let inp = model.inputs(tau);
        near(inp.drum_speed, m.drum_speed[k], 1e-12, "V_dr(τ)");
        near(inp.tire_speed, m.tire_speed[k], 1e-12, "V_T(τ)");
        near(inp.wheel_load, m.wheel_load[k], 1e-12, "F_z(τ)");
        near(inp.radius, m.dynamic_radius[k], 1e-12, "R_dyn(τ)");
    }
    // the measured μ_x on the same clock
    let mu = m.force_coefficient_signal(None);
    near(mu.value(0.1), 800.0 / 4000.0, 1e-12, "μ_x(0.1)");
    near(mu.value(0.2), 1000.0 / 5000.0, 1e-12, "μ_x(0.2)");
}

#[test]
fn magic_formula_at_hand_computed_points() {
    // μ = D sin(C atan(Bx − E (Bx − atan Bx))) + S_v, x = S + S_h
    let mf = |b, c, d, e, sh, sv| MagicFormula { b, c, d, e, sh, sv };
    let cases = [
        (
            mf(10.0, 1.9, 1.0, 0.97, 0.0, 0.0),
            [0.36201999159200443, 0.9558421030841412, 0.9932311719188504],
        ),
        (
            mf(10.0, 1.9, 1.0, -0.5, 0.0, 0.0),
            [0.368532600128284, 0.9998357985523539, 0.6745031222423623],
        ),
        (
            mf(12.0, 1.6, 0.3, 0.4, 0.01, 0.005),
            [0.16044591761540603, 0.2993035572026271, 0.2911411786923884],
        ),
    ];
    for (m, want) in cases {
        for (s, w) in [0.02, 0.1, 0.25].into_iter().zip(want) {
            near(m.eval(s), w, 1e-14, &format!("{m:?} at S = {s}"));
        }
    }
}

/// The MF 6.1 file of a plain fit holds its values at the nominal load
/// (PCX1 = C, PDX1 = D, PEX1 = E, PKX1 = B·C·D, PHX1 = S_h, PVX1 = S_v),
/// every other coefficient neutral, read back by the file reader.
#[test]
fn the_tir_file_holds_the_fitted_values() {
    // a real fit result with its numbers replaced by round ones
    let s: Vec<f64> = (0..40).map(|k| 0.005 * k as f64).collect();
    let mu: Vec<f64> = s
        .iter()
        .map(|&x| 0.3 * (1.6 * (12.0 * x).atan()).sin())
        .collect();
    let mut fit = fit_magic_formula(&s, &mu, true).unwrap();
    fit.coefficients = MagicFormula {
        b: 12.5,
        c: 1.6,
        d: 0.31,
        e: -0.25,
        sh: 0.002,
        sv: -0.004,
    };
    fit.standard_errors = MagicFormula {
        b: 0.5,
        c: 0.02,
        d: 0.003,
        e: 0.05,
        sh: 0.001,
        sv: 0.002,
    };
    let nominal = PlainNominal::at_load(4000.0, &s, "test");
    let tir = tir_file(&fit, &nominal);
    let t = read_tir(&tir, "fit.tir").unwrap().tire;
    let c = &t.coefficients;
    near(c.PCX1, 1.6, 1e-15, "PCX1 = C");
    near(c.PDX1, 0.31, 1e-15, "PDX1 = D");
    near(c.PEX1, -0.25, 1e-15, "PEX1 = E");
    // K_x/F_z = B·C·D = 12.5 · 1.6 · 0.31 = 6.2
    near(c.PKX1, 6.2, 1e-14, "PKX1 = B·C·D");
    near(c.PHX1, 0.002, 1e-15, "PHX1 = S_h");
    near(c.PVX1, -0.004, 1e-15, "PVX1 = S_v");
    for key in [
        "PDX2", "PEX2", "PKX2", "PKX3", "PDY1", "PKY1", "RBX1", "QDZ1",
    ] {
        assert_eq!(c.get(key), Some(0.0), "{key}");
    }
    assert_eq!(t.fnomin, 4000.0);
    assert_eq!((t.unloaded_radius, t.longvl), (0.30, 48.0 / 3.6));
    assert!(tir.contains("[LONGITUDINAL_COEFFICIENTS]"));
    assert!(tir.contains("FITTYP                   = 61"));
    // the curve of the file is the fit's at the nominal load: B_x = K/(C D)
    // up to ε/(C D F_z)
    for &x in &[0.02, 0.1, 0.25] {
        let f = slushsim::tire::evaluate(&t, x, 0.0, 4000.0).unwrap();
        near(f.fx / 4000.0, fit.coefficients.eval(x), 1e-9, "F_x/F_z");
    }
    // the standard error of PKX1 by error propagation:
    // 6.2 · sqrt((0.5/12.5)² + (0.02/1.6)² + (0.003/0.31)²) = 0.26667
    assert!(tir.contains("PKX1(±2.67e-1)"), "{tir}");
}
