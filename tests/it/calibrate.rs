//! Calibration (issue 9): twin experiments (data made by the model with
//! known parameters), an unidentifiable pair, a model that fails at trial
//! points, bad input, and the command line end to end.
//!
//! The twins are 3 s acceleration runs (slip 0 → 0.3, breakaway at 1.46 s)
//! sampled at 1 kHz with the noise of the synthetic reference test, so that
//! each test stays within a few seconds.

use assert_cmd::Command;
use predicates::prelude::*;

use slushsim::calibrate::{
    CalibrationOptions, FitParameter, Scale, WarningKind, calibrate, parse_fit_list,
};
use slushsim::measure::Measurement;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::twin::{TwinOptions, from_model};
use slushsim::scenario::{MeasurementSource, Scenario};

use crate::{tempdir, write};

fn slushsim() -> Command {
    Command::cargo_bin("slushsim").unwrap()
}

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
    assert!(c.starts[0].failed_trials > 0, "{:?}", c.starts[0]);
    assert!(c.failed_evaluations > 0);
    assert!(c.starts[0].stop.unwrap().converged());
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
    assert_eq!(c.starts.len(), 3);
    let grouped: usize = c.minima.iter().map(|m| m.starts.len()).sum();
    assert_eq!(grouped, 3);
    assert_eq!(c.minima[0].starts[0], c.best_start);
    assert!(c.minima.windows(2).all(|w| w[0].cost <= w[1].cost));
    if c.minima.len() > 1 {
        assert!(
            c.warnings
                .iter()
                .any(|w| w.kind == WarningKind::SeveralMinima)
        );
    }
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
    assert_eq!(j["starts"].as_array().unwrap().len(), 1);
    assert_eq!(j["window"][0], 0.05);
    let v = j["parameters"][0]["value"].as_f64().unwrap();
    assert!((v - 0.32).abs() < 0.003, "{v}");
}
