//! Calibration (issue 9): twin experiments (data made by the model with
//! known parameters), an unidentifiable pair, a model that fails at trial
//! points, bad input, and the command line end to end.
//!
//! The twins are 3 s acceleration runs (slip 0 → 0.3, breakaway at 1.46 s)
//! sampled at 1 kHz with the noise of the synthetic reference test, so that
//! each test stays within a few seconds.

use predicates::prelude::*;

use slushsim::calibrate::{
    CalibrationOptions, Compared, FitParameter, Scale, WarningKind, calibrate, parse_fit_list,
};
use slushsim::measure::Measurement;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::twin::{TwinOptions, from_model};
use slushsim::scenario::{MeasurementSource, Scenario};

use crate::{tempdir, write};

use slushsim_testkit::slushsim;

const SHORT: &str = r#"
[run]
duration = 3.0
[drive]
slip = { kind = "ramp", from = 0.0, to = 0.3, t_start = 0.0, t_end = 3.0 }
"#;

/// The scenario (with extra TOML) and its twin measurement, with the drive
/// channels low-passed at 20 Hz as `--cutoff 20` does.
fn twin(extra: &str, seed: u64, rate_hz: f64) -> (Scenario, Measurement) {
    let mut sc = Scenario::from_toml(&format!("{SHORT}{extra}"), "twin.toml").unwrap();
    let tw = from_model(
        &sc,
        "twin.toml",
        &TwinOptions {
            seed,
            rate_hz,
            ..TwinOptions::default()
        },
    )
    .unwrap();
    let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).unwrap();
    sc.measurement = Some(MeasurementSource {
        file: "twin.csv".into(),
        columns: Default::default(),
        units: Default::default(),
        dynamic_radius: None,
        cutoff_hz: Some(20.0),
        delimiter: None,
        decimal_comma: None,
        compare_from: None,
        conditioning: None,
    });
    (sc, m)
}

fn options(fit: &str, starts: usize) -> CalibrationOptions {
    CalibrationOptions {
        parameters: parse_fit_list(fit).unwrap(),
        starts,
        ..CalibrationOptions::default()
    }
}

/// Asserts that every true value lies in its fitted 95 % interval.
fn assert_covers(c: &slushsim::calibrate::Calibration, truth: &[f64]) {
    for (p, t) in c.parameters.iter().zip(truth) {
        assert!(
            p.ci95[0] <= *t && *t <= p.ci95[1],
            "{}: truth {t} outside [{}, {}] (fitted {} ± {})",
            p.key,
            p.ci95[0],
            p.ci95[1],
            p.value,
            p.standard_error
        );
    }
}

#[test]
fn twin_with_three_parameters_converges_and_its_intervals_hold_the_truth() {
    let (sc, m) = twin("", 1, 1000.0);
    let o = options(
        "friction.mu_v0=0.2:0.5:0.27,friction.gamma_v=0.1:2:log:0.3,viscosity.mu0=50:1000:log:400",
        1,
    );
    let c = calibrate(&sc, &m, &o).unwrap();
    assert!(c.starts[0].stop.unwrap().converged(), "{:?}", c.starts[0]);
    assert_covers(&c, &[0.32, 0.5, 200.0]);
    // the residual is the measurement noise (σ(μ_x) ≈ 0.0027), not misfit
    assert!(c.residual_rms < 0.003, "{}", c.residual_rms);
    // calibration.json's summary numbers against its own series: the RMS
    // of fitted − measured over the compared samples, their count, and
    // the noise left in the residuals over the noise of the data, ≈ 1 for
    // a twin fitted to its noise
    let s = &c.series;
    assert_eq!(c.samples, s.t.len());
    assert_eq!((s.fitted.len(), s.measured.len()), (c.samples, c.samples));
    let rms = (s
        .fitted
        .iter()
        .zip(&s.measured)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / c.samples as f64)
        .sqrt();
    assert!(
        (c.residual_rms - rms).abs() < 1e-12 * rms,
        "residual_rms {} vs the series' {rms}",
        c.residual_rms
    );
    assert!(
        (c.residual_to_noise - 1.0).abs() < 0.2,
        "residual to noise {}",
        c.residual_to_noise
    );
    assert!(c.condition_number < 10.0, "{}", c.condition_number);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    // the fitted scenario carries the values, the rest as given
    let f = c.fitted.as_ref().unwrap();
    assert_eq!(f.friction.mu_v0, c.parameters[0].value);
    assert_eq!(f.friction.mu_v1, sc.friction.mu_v1);
}

#[test]
fn twin_with_five_parameters_converges_and_its_intervals_hold_the_truth() {
    let (sc, m) = twin("", 2, 1000.0);
    let o = options(
        "friction.mu_v0=0.2:0.5:0.28,friction.mu_v1=0.05:0.3:0.15,friction.gamma_v=0.1:2:log:0.35,\
         viscosity.mu0=50:1000:log:300,layer_damping.coefficient=0.01:0.1:log:0.06",
        1,
    );
    let c = calibrate(&sc, &m, &o).unwrap();
    assert!(c.starts[0].stop.unwrap().converged(), "{:?}", c.starts[0]);
    assert_covers(&c, &[0.32, 0.2, 0.5, 200.0, 0.04]);
    assert_eq!(c.correlation.len(), 5);
    assert_eq!(c.singular_values.len(), 5);
}

#[test]
fn two_parameters_entering_only_as_a_product_are_detected_and_named() {
    // γ_v = 0 and γ_p = 0 make both friction factors constants, μ_f =
    // μ_v0·μ_p0: only their product is seen
    let extra = "[friction]\ngamma_v = 0.0\ngamma_p = 0.0\n";
    let (sc, m) = twin(extra, 1, 500.0);
    let o = options(
        "friction.mu_v0=0.2:0.5:0.27,friction.mu_p0=0.5:2:log:1.3",
        2,
    );
    let c = calibrate(&sc, &m, &o).unwrap();
    let w = c
        .warnings
        .iter()
        .find(|w| w.kind == WarningKind::NearSingular)
        .unwrap_or_else(|| panic!("no near-singular warning: {:#?}", c.warnings));
    assert_eq!(w.parameters, vec!["friction.mu_v0", "friction.mu_p0"]);
    assert!(w.message.contains("mu_v0 · mu_p0"), "{}", w.message);
    assert!(c.condition_number > 300.0, "{}", c.condition_number);
    assert!(c.correlation[0][1] < -0.999, "{:?}", c.correlation);
    // the product is determined even though the factors are not
    let product = c.parameters[0].value * c.parameters[1].value;
    assert!((product - 0.32).abs() < 0.003, "{product}");
}

#[test]
fn a_model_that_fails_at_trial_points_rejects_those_steps_and_still_converges() {
    // μ_v1 < 0 is not a valid scenario: the run fails there. From 0.35 the
    // steps towards the truth 0.02 overshoot below 0 and are rejected.
    let (sc, m) = twin("[friction]\nmu_v1 = 0.02\n", 1, 500.0);
    let o = options("friction.mu_v1=-0.3:0.4:0.35", 1);
    let c = calibrate(&sc, &m, &o).unwrap();
    // the global phase meets μ_v1 < 0 (its points there fail, reported
    // without a residual) and the refinements reject such steps
    assert!(c.failed_evaluations > 0);
    assert!(c.design.iter().any(|d| d.rms.is_nan()), "{:?}", c.design);
    assert!(c.starts[c.best_start].stop.unwrap().converged());
    assert!(
        (c.parameters[0].value - 0.02).abs() < 0.002,
        "{:?}",
        c.parameters[0]
    );
}

#[test]
fn several_starts_each_reported_and_grouped_into_minima() {
    let (sc, m) = twin("", 3, 500.0);
    let o = options("friction.mu_v0=0.2:0.5,viscosity.mu0=50:1000:log", 3);
    let c = calibrate(&sc, &m, &o).unwrap();
    // 3 refinements from the global phase, then the final one from the best
    assert_eq!(c.starts.len(), 4);
    let grouped: usize = c.minima.iter().map(|m| m.starts.len()).sum();
    let stalled = c.starts.iter().filter(|s| s.stalled).count();
    assert_eq!(grouped + stalled, 4);
    assert_eq!(c.minima[0].starts[0], c.best_start);
    assert!(c.minima.windows(2).all(|w| w[0].cost <= w[1].cost));
    // the reported optimum is the lowest minimum found
    for (p, v) in c.parameters.iter().zip(&c.minima[0].values) {
        assert!(
            (p.value - v).abs() <= 1e-12 * v.abs().max(1.0),
            "{}: reported {} but the lowest minimum is at {v}",
            p.key,
            p.value
        );
    }
    // another minimum is warned of only where it fits as well as the best
    let equal = c
        .minima
        .iter()
        .skip(1)
        .any(|m| m.delta_chi2 <= slushsim::calibrate::stats::chi2_quantile_95(2.0));
    assert_eq!(
        equal,
        c.warnings
            .iter()
            .any(|w| w.kind == WarningKind::SeveralMinima),
        "{:?}",
        c.minima
    );
    let json = serde_json::to_value(&c).unwrap();
    for key in [
        "parameters",
        "correlation",
        "singular_values",
        "condition_number",
        "residual_rms",
        "iterations",
        "evaluations",
        "wall_s",
        "starts",
        "minima",
    ] {
        assert!(json.get(key).is_some(), "calibration.json lacks {key}");
    }
}

#[test]
fn a_measurement_too_short_is_an_error_naming_the_counts() {
    let (sc, m) = twin("", 1, 1000.0);
    let mut o = options("friction.mu_v0=0.2:0.5", 1);
    o.window = Some([0.5, 0.51]);
    let e = calibrate(&sc, &m, &o).unwrap_err().to_string();
    assert!(
        e.contains("too short") && e.contains("11 samples") && e.contains("at least 20"),
        "{e}"
    );
}

#[test]
fn bad_parameters_are_errors_before_any_model_run() {
    let (sc, m) = twin("", 1, 200.0);
    let p = |key: &str, lower: f64, upper: f64, start: Option<f64>| CalibrationOptions {
        parameters: vec![FitParameter {
            key: key.into(),
            lower,
            upper,
            start,
            scale: Scale::Linear,
        }],
        ..CalibrationOptions::default()
    };
    for (o, needles) in [
        (
            p("friction.mu_vx", 0.2, 0.5, None),
            vec!["friction.mu_vx", "mu_v0"],
        ),
        (p("friction.mu_v0", 0.5, 0.2, None), vec!["wrong order"]),
        (
            p("friction.mu_v0", 0.2, 0.5, Some(0.6)),
            vec!["start 0.6", "outside"],
        ),
    ] {
        let e = calibrate(&sc, &m, &o).unwrap_err().to_string();
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }
}

#[test]
fn command_line_writes_json_fitted_scenario_figures_and_report() {
    let d = tempdir();
    let sc = write(d.path(), "twin.toml", SHORT);
    let csv = d.path().join("twin.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .args(["--rate", "200", "--out"])
        .arg(&csv)
        .assert()
        .success()
        .stdout(predicate::str::contains("SYNTHETIC"));
    assert!(
        std::fs::read_to_string(&csv)
            .unwrap()
            .starts_with("# SYNTHETIC")
    );
    let out = d.path().join("cal");
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .arg("--drive")
        .arg(&csv)
        .args([
            "--cutoff",
            "20",
            "--fit",
            "friction.mu_v0=0.2:0.5:0.3",
            "--starts",
            "2",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("friction.mu_v0").and(predicate::str::contains("95 %")));
    for f in [
        "calibration.json",
        "fitted.toml",
        "report.html",
        "figures/calibration_time.png",
        "figures/calibration_time.svg",
        "figures/calibration_slip.png",
        "figures/calibration_residuals.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("<h2>Calibration</h2>") && report.contains("friction.mu_v0"));
    // fitted.toml is ready for `slushsim run`: driven by the same measurement
    let run_out = d.path().join("run");
    slushsim()
        .arg("run")
        .arg(out.join("fitted.toml"))
        .args(["--no-figures", "-q", "--out"])
        .arg(&run_out)
        .assert()
        .success();
    let summary = std::fs::read_to_string(run_out.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"measurement\""),
        "not driven by the measurement"
    );
    // ... and runs the fitted values
    let j: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(
        j["scenario"]["friction"]["mu_v0"],
        cal["parameters"][0]["value"]
    );
    assert_ne!(j["scenario"]["friction"]["mu_v0"], 0.3);
}

#[test]
fn the_fitted_scenario_has_the_fitted_values_no_calibration_and_an_absolute_measurement() {
    let (mut sc, m) = twin("", 1, 500.0);
    sc.calibration = Some(options("friction.mu_v0=0.2:0.5:0.3", 1));
    let o = options(
        "friction.mu_v0=0.2:0.5:0.3,viscosity.mu0=50:1000:log:250",
        1,
    );
    let c = calibrate(&sc, &m, &o).unwrap();
    let text = c.fitted_toml("twin.toml").unwrap();
    assert!(text.starts_with("# slushsim calibrate: twin.toml fitted to twin.csv"));
    assert!(text.contains("# friction.mu_v0 = ") && text.contains("95 % interval"));
    let back = Scenario::from_toml(&text, "fitted.toml").unwrap();
    assert_eq!(back.friction.mu_v0, c.parameters[0].value);
    assert_eq!(back.viscosity.mu0, c.parameters[1].value);
    assert_eq!(back.friction.gamma_v, sc.friction.gamma_v);
    assert!(back.calibration.is_none());
    assert_eq!(back.measurement.unwrap().cutoff_hz, Some(20.0));
}

#[test]
fn command_line_reads_a_semicolon_decimal_comma_measurement_with_the_flags_of_measure_analyze() {
    let d = tempdir();
    let sc = write(d.path(), "twin.toml", SHORT);
    let csv = d.path().join("twin.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .args(["--rate", "200", "--out"])
        .arg(&csv)
        .assert()
        .success();
    // the same test written as a German spreadsheet would: `;` and `0,5`
    let text: String = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("{l}\n")
            } else {
                format!("{}\n", l.replace(',', ";").replace('.', ","))
            }
        })
        .collect();
    let german = write(d.path(), "twin-de.csv", &text);
    let fit = |file: &std::path::Path, flags: &[&str], out: &str| {
        let out = d.path().join(out);
        slushsim()
            .arg("calibrate")
            .arg(&sc)
            .arg("--drive")
            .arg(file)
            .args(flags)
            .args([
                "--cutoff",
                "20",
                "--fit",
                "friction.mu_v0=0.2:0.5:0.3",
                "--starts",
                "1",
            ])
            .args(["--no-figures", "-q", "--out"])
            .arg(&out)
            .assert()
            .success();
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
                .unwrap();
        j["parameters"][0]["value"].as_f64().unwrap()
    };
    let plain = fit(&csv, &[], "plain");
    let de = fit(&german, &["--delimiter", ";", "--decimal-comma"], "de");
    assert_eq!(plain, de);
    // the flags are those of measure analyze: a wrong delimiter is refused by name
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .arg("--drive")
        .arg(&german)
        .args(["--delimiter", "|", "--fit", "friction.mu_v0=0.2:0.5"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("the delimiter must be"));
}

#[test]
fn command_line_rejects_bad_input_with_exit_code_2_and_writes_nothing() {
    let d = tempdir();
    let sc = write(d.path(), "twin.toml", SHORT);
    let csv = d.path().join("twin.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .args(["--rate", "100", "--out"])
        .arg(&csv)
        .assert()
        .success();
    let short = write(
        d.path(),
        "short.csv",
        "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44.4,7.0\n0.001,4000,1,44.4,7.0\n0.002,4000,2,44.5,7.0\n",
    );
    let out = d.path().join("cal");
    for (drive, fit, needle) in [
        (&csv, "friction.mu_vv=0.2:0.5", "friction.mu_vv"),
        (&csv, "friction.mu_v0=0.5:0.2", "wrong order"),
        (&csv, "friction.mu_v0=0.2:0.5:0.9", "outside the bounds"),
        (&csv, "friction.mu_v0=0.2", "two bounds"),
        (&short, "friction.mu_v0=0.2:0.5", "too short"),
    ] {
        slushsim()
            .arg("calibrate")
            .arg(&sc)
            .arg("--drive")
            .arg(drive)
            .args(["--fit", fit, "--out"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
        assert!(!out.exists(), "{fit}: output written despite the error");
    }
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .args(["--fit", "friction.mu_v0=0.2:0.5"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--drive"));
}

#[test]
fn profile_intervals_hold_the_truth_and_match_the_linearised_ones_where_smooth() {
    let (sc, m) = twin("", 4, 500.0);
    let mut o = options(
        "friction.mu_v0=0.2:0.5:0.3,viscosity.mu0=50:1000:log:250",
        1,
    );
    o.profile = true;
    let c = calibrate(&sc, &m, &o).unwrap();
    for (p, truth) in c.parameters.iter().zip([0.32, 200.0]) {
        let pi = p.profile_ci95.as_ref().unwrap();
        assert!(!pi.lower_open && !pi.upper_open, "{pi:?}");
        assert!(
            pi.lower <= truth && truth <= pi.upper,
            "{}: {truth} outside {pi:?}",
            p.key
        );
        // on this twin the objective is near-quadratic: both intervals agree to 30 %
        let (wl, wp) = (p.ci95[1] - p.ci95[0], pi.upper - pi.lower);
        assert!(
            (wp / wl - 1.0).abs() < 0.3,
            "{}: widths {wl} vs {wp}",
            p.key
        );
    }
}

#[test]
fn the_calibration_section_of_a_scenario_file_is_used() {
    let d = tempdir();
    let text = format!(
        "{SHORT}\n[measurement]\nfile = \"twin.csv\"\ncutoff_hz = 20.0\n\n[calibration]\nstarts = 1\nwindow = [0.05, 3.0]\n\n[[calibration.parameters]]\nkey = \"friction.mu_v0\"\nlower = 0.2\nupper = 0.5\nstart = 0.3\n"
    );
    let sc = write(d.path(), "cal.toml", &text);
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .args(["--rate", "200", "--out"])
        .arg(d.path().join("twin.csv"))
        .assert()
        .success();
    let out = d.path().join("cal");
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .args(["--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(j["parameters"][0]["key"], "friction.mu_v0");
    // the one refinement from the global phase and the final one
    assert_eq!(j["starts"].as_array().unwrap().len(), 2);
    assert_eq!(j["window"][0], 0.05);
    let v = j["parameters"][0]["value"].as_f64().unwrap();
    assert!((v - 0.32).abs() < 0.003, "{v}");
}

/// A 4 s rolling test (slip 0 → 0.3, ≈ 28 passages) and its twin.
fn rolling_twin(seed: u64) -> (Scenario, Measurement) {
    let text = "[run]\nduration = 4.0\n[drive]\nslip = { kind = \"ramp\", from = 0.0, to = 0.3, t_start = 0.0, t_end = 4.0 }\n[contact]\nmode = \"rolling\"\n";
    let mut sc = Scenario::from_toml(text, "rolling.toml").unwrap();
    let tw = from_model(
        &sc,
        "rolling.toml",
        &TwinOptions {
            seed,
            ..TwinOptions::default()
        },
    )
    .unwrap();
    let m = parse(&tw.csv, "rolling.csv", &ImportOptions::default()).unwrap();
    sc.measurement = Some(MeasurementSource {
        file: "rolling.csv".into(),
        columns: Default::default(),
        units: Default::default(),
        dynamic_radius: None,
        cutoff_hz: Some(20.0),
        delimiter: None,
        decimal_comma: None,
        compare_from: None,
        conditioning: None,
    });
    (sc, m)
}

#[test]
fn a_rolling_twin_compared_by_mu_bar_per_passage_recovers_the_friction_level() {
    let (sc, m) = rolling_twin(1);
    let o = options("friction.mu_v0=0.2:0.5:0.27", 1);
    let c = calibrate(&sc, &m, &o).unwrap();
    // the contact mode chooses the compared quantity: one point per passage
    assert_eq!(c.compared, Compared::MuBar);
    let r = slushsim::rolling::from_scenario(&sc, "rolling.toml").unwrap();
    assert_eq!(c.samples, r.passages.len());
    assert!(c.starts[0].stop.unwrap().converged(), "{:?}", c.starts[0]);
    assert_covers(&c, &[0.32]);
    assert!(
        (c.parameters[0].value - 0.32).abs() < 0.005,
        "{:?}",
        c.parameters[0]
    );
    // the target is the mean of ≈ 9 samples per passage: its noise is a third of μ_x's
    assert!(c.residual_rms < 0.0015, "{}", c.residual_rms);
    // the same data compared sample by sample with the continuous model does
    // not fit: the rolling curve is not the continuous run's F_T/F_n
    let mut o = options("friction.mu_v0=0.2:0.5:0.27", 1);
    o.compared = Some(Compared::ForceCoefficient);
    let cont = calibrate(&sc, &m, &o).unwrap();
    assert_eq!(cont.compared, Compared::ForceCoefficient);
    assert!(
        cont.residual_rms > 5.0 * c.residual_rms,
        "{} vs {}",
        cont.residual_rms,
        c.residual_rms
    );
}

#[test]
fn the_bootstrap_estimates_the_noise_widens_the_intervals_and_holds_the_truth() {
    let (sc, m) = twin("", 1, 1000.0);
    let mut o = options(
        "friction.mu_v0=0.2:0.5:0.27,friction.gamma_v=0.1:2:log:0.3,viscosity.mu0=50:1000:log:400",
        1,
    );
    o.bootstrap = 6;
    let c = calibrate(&sc, &m, &o).unwrap();
    // the noise of the twin: F_z 25 N, F_x 8 N, V_T 0.02·0.3 m/s, V_dr 0.005·1.9 m/s
    let n = c.noise.unwrap();
    for (got, want) in [
        (n.wheel_load, 25.0),
        (n.longitudinal_force, 8.0),
        (n.tire_speed, 0.006),
        (n.drum_speed, 0.0095),
    ] {
        assert!((got / want - 1.0).abs() < 0.1, "noise {got} for {want}");
    }
    assert_eq!((c.bootstrap_replicates, c.bootstrap_failed), (6, 0));
    for (p, t) in c.parameters.iter().zip([0.32, 0.5, 200.0]) {
        let b = p.bootstrap_ci95.as_ref().unwrap();
        assert_eq!(b.replicates, 6);
        // never narrower than the linearised interval
        assert!(b.ci95[0] <= p.ci95[0] * (1.0 + 1e-12) && b.ci95[1] >= p.ci95[1] * (1.0 - 1e-12));
        assert!(
            b.ci95[0] <= t && t <= b.ci95[1],
            "{}: {t} outside {b:?}",
            p.key
        );
        assert!(b.standard_error > 0.0);
    }
    // drive noise spreads μ_v0 beyond its linearised interval (docs/decisions.md)
    assert!(c.parameters[0].bootstrap_ci95.as_ref().unwrap().widened);
    // seeded: the same replicates again
    let again = calibrate(&sc, &m, &o).unwrap();
    assert_eq!(again.parameters, c.parameters);
}

#[test]
fn the_compared_quantity_follows_the_contact_mode_unless_given() {
    let mut sc = Scenario::default();
    let o = CalibrationOptions::default();
    assert_eq!(o.compared_for(&sc), Compared::ForceCoefficient);
    sc.contact.mode = slushsim::model::ContactMode::Rolling;
    assert_eq!(o.compared_for(&sc), Compared::MuBar);
    let text = "[calibration]\ncompared = \"force_coefficient\"\nbootstrap = 20\n[contact]\nmode = \"rolling\"\n";
    let sc = Scenario::from_toml(text, "c.toml").unwrap();
    let o = sc.calibration.clone().unwrap();
    assert_eq!(o.bootstrap, 20);
    assert_eq!(o.compared_for(&sc), Compared::ForceCoefficient);
    let e = Scenario::from_toml("[calibration]\ncompared = \"mu\"\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mu_bar") && e.contains("force_coefficient"),
        "{e}"
    );
    slushsim()
        .args([
            "calibrate",
            "--compare",
            "mu",
            "--drive",
            "x.csv",
            "--fit",
            "friction.mu_v0=0.2:0.5",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("mu_bar"));
}

/// A 3 s twin of SHORT with mu_v0 = 0.33, written to `dir/twin.csv`, and the
/// scenario SHORT as `dir/short.toml`.
fn twin_files(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let truth = write(
        dir,
        "truth.toml",
        &format!("{SHORT}[friction]\nmu_v0 = 0.33\n"),
    );
    let csv = dir.join("twin.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&truth)
        .arg("--out")
        .arg(&csv)
        .assert()
        .success();
    (write(dir, "short.toml", SHORT), csv)
}

/// `calibrate --set` applies a key as `run --set` does (here the friction
/// law's other coefficient, visible in fitted.toml); `run fitted.toml
/// --drive` compares the same target over the same window at the fit's
/// tolerances, so its RMS is the calibration's sample-by-sample residual
/// RMS; `slushsim report` on the calibration directory draws its report.
#[test]
fn calibrate_set_the_fitted_run_and_report_agree_with_the_calibration() {
    let dir = tempdir();
    let (sc, csv) = twin_files(dir.path());
    let out = dir.path().join("cal");
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .arg("--drive")
        .arg(&csv)
        .args(["--set", "friction.mu_v1=0.21"])
        .args([
            "--fit",
            "friction.mu_v0=0.2:0.5",
            "--no-figures",
            "-q",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let fitted = std::fs::read_to_string(out.join("fitted.toml")).unwrap();
    let f = Scenario::from_toml(&fitted, "fitted.toml").unwrap();
    assert_eq!(f.friction.mu_v1, 0.21, "--set not applied");
    assert_eq!(f.solver.rtol, Some(CalibrationOptions::default().rtol));
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(c["drive"]["conditioning"], "spline");
    let run = dir.path().join("run");
    slushsim()
        .arg("run")
        .arg(out.join("fitted.toml"))
        .arg("--drive")
        .arg(&csv)
        .args(["-q", "--no-figures", "--out"])
        .arg(&run)
        .assert()
        .success();
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let (a, b) = (
        c["residual_rms"].as_f64().unwrap(),
        s["measurement"]["rms_difference"].as_f64().unwrap(),
    );
    assert!(
        (a - b).abs() < 1e-9 * a,
        "calibrate RMS {a} vs run --drive RMS {b}"
    );
    assert_eq!(s["measurement"]["drive"]["conditioning"], "spline");
    slushsim()
        .arg("report")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("report.html"));
    assert!(out.join("report.html").exists() && out.join("figures").is_dir());
}

/// A drum test written with t in ms and F_z in kN: the fit is hundreds of
/// times the noise, so the calibration fails naming the cause instead of
/// writing a result; nothing is written.
#[test]
fn a_measurement_in_wrong_units_fails_loudly_and_writes_nothing() {
    let dir = tempdir();
    let (_, csv) = twin_files(dir.path());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let mut out = String::new();
    let header: Vec<&str>;
    loop {
        let l = lines.next().unwrap();
        out.push_str(l);
        out.push('\n');
        if !l.starts_with('#') {
            header = l.split(',').collect();
            break;
        }
    }
    let (it, iz) = (
        header.iter().position(|h| *h == "t").unwrap(),
        header.iter().position(|h| *h == "F_z").unwrap(),
    );
    for l in lines {
        let mut v: Vec<String> = l.split(',').map(str::to_string).collect();
        v[it] = format!("{}", v[it].parse::<f64>().unwrap() * 1000.0);
        v[iz] = format!("{}", v[iz].parse::<f64>().unwrap() / 1000.0);
        out.push_str(&v.join(","));
        out.push('\n');
    }
    let bad = write(dir.path(), "units.csv", &out);
    let res = dir.path().join("cal");
    slushsim()
        .arg("calibrate")
        .arg("--drive")
        .arg(&bad)
        .args(["--fit", "friction.mu_v0=0.2:0.5", "--no-figures", "--out"])
        .arg(&res)
        .assert()
        .failure()
        .stderr(
            // the measurement's own warnings, their hints in flags
            predicate::str::contains("times the noise")
                .and(predicate::str::contains("the measurement itself warns"))
                .and(predicate::str::contains(
                    "if the time stamps are milliseconds, give --unit t=ms",
                ))
                .and(predicate::str::contains("give --unit F_z=kN"))
                .and(predicate::str::contains("[measurement]").not()),
        );
    assert!(!res.join("fitted.toml").exists() && !res.join("calibration.json").exists());
}

/// A gap in the measurement is warned about by calibrate too, on standard
/// error also with -q (which keeps warnings; before, the calibration's
/// warnings were summary lines that -q dropped) and in calibration.json
/// (the import's warnings reach the result).
#[test]
fn a_gap_in_the_measurement_is_a_calibration_warning() {
    let dir = tempdir();
    let (sc, csv) = twin_files(dir.path());
    let text = std::fs::read_to_string(&csv).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_none_or(|t| !(1.0..1.3).contains(&t))
        })
        .collect();
    let gap = write(dir.path(), "gap.csv", &(kept.join("\n") + "\n"));
    let out = dir.path().join("cal");
    slushsim()
        .arg("calibrate")
        .arg(&sc)
        .arg("--drive")
        .arg(&gap)
        .args([
            "--fit",
            "friction.mu_v0=0.2:0.5",
            "--no-figures",
            "-q",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout("")
        .stderr(
            predicate::str::contains("slushsim: warning: ").and(predicate::str::contains("gap")),
        );
    let c = std::fs::read_to_string(out.join("calibration.json")).unwrap();
    assert!(c.contains("gap"), "no gap in calibration.json");
}

/// The conditioned drive of a twin (noise on every channel) moves the
/// breakaway (the peak of F_T/F_n) by less than 5 ms against the run driven
/// by the twin's own noise-free drive, and each spline leaves the channel's
/// noise as its residual (it neither follows the noise nor cuts the signal).
#[test]
fn the_conditioned_drive_of_a_twin_keeps_the_breakaway_within_5_ms() {
    let dir = tempdir();
    let truth = write(
        dir.path(),
        "truth.toml",
        "[friction]\nmu_v0 = 0.35\ngamma_v = 0.8\n",
    );
    let csv = dir.path().join("twin.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&truth)
        .args(["--seed", "3", "--out"])
        .arg(&csv)
        .assert()
        .success();
    let peak = |args: &[&std::ffi::OsStr], out: &str| -> serde_json::Value {
        let o = dir.path().join(out);
        slushsim()
            .arg("run")
            .args(args)
            .args(["-q", "--no-figures", "--out"])
            .arg(&o)
            .assert()
            .success();
        serde_json::from_str(&std::fs::read_to_string(o.join("summary.json")).unwrap()).unwrap()
    };
    let own = peak(&[truth.as_os_str()], "own");
    let driven = peak(
        &[truth.as_os_str(), "--drive".as_ref(), csv.as_os_str()],
        "driven",
    );
    let (a, b) = (
        own["peak_time"].as_f64().unwrap(),
        driven["peak_time"].as_f64().unwrap(),
    );
    assert!(
        (a - b).abs() < 5e-3,
        "breakaway {a} s vs {b} s driven by the twin"
    );
    for ch in driven["measurement"]["drive"]["channels"]
        .as_array()
        .unwrap()
    {
        if ch["method"] != "spline" {
            continue;
        }
        let ratio = ch["residual_sd"].as_f64().unwrap() / ch["noise_sd"].as_f64().unwrap();
        assert!(
            (0.8..1.2).contains(&ratio),
            "{}: residual/noise {ratio}",
            ch["channel"]
        );
    }
}

/// The defaults docs/guide/calibration.md states are the code's
/// (`CalibrationOptions::default`, the enums' defaults by their scenario
/// names): a changed default fails here instead of misleading a reader.
#[test]
fn the_calibration_guide_states_the_codes_defaults() {
    use slushsim::calibrate::{CalibrationOptions, DEFAULT_BANDWIDTH_HZ};
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/guide/calibration.md"
    );
    let text = std::fs::read_to_string(path).unwrap();
    // the guide's line breaks and indentation as single spaces
    let guide = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let d = CalibrationOptions::default();
    let name = |v: String| v.trim_matches('"').to_string();
    let conditioning = name(
        serde_json::to_string(&slushsim::measure::condition::Conditioning::default()).unwrap(),
    );
    let target = name(serde_json::to_string(&d.target).unwrap());
    let jacobian = name(serde_json::to_string(&d.jacobian).unwrap());
    for stated in [
        format!("(`--conditioning {conditioning}`, the default;"),
        format!("(`--target {target}`, default)"),
        format!("(`--bandwidth {DEFAULT_BANDWIDTH_HZ}`, default)"),
        format!(
            "`--starts` best distinct design points (default {})",
            d.starts
        ),
        format!("(`--jacobian {jacobian}`,"),
        format!("`--drive-draws` (default {})", d.drive_draws),
        format!("`--rtol {:e} --atol {:e}`", d.rtol, d.atol),
    ] {
        assert!(
            guide.contains(&stated),
            "docs/guide/calibration.md does not state {stated:?}"
        );
    }
}
