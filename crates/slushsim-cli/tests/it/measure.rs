//! Drum-test measurements (issue 3): synthetic round trips, the Magic Formula
//! fit, bad data through the CLI, and the model driven by a measurement.

use predicates::prelude::*;

use slushsim::measure::AnalysisOptions;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::measure::fit::fit_magic_formula;
use slushsim::measure::synth::{SynthOptions, generate};

use crate::{tempdir, write};

use slushsim_testkit::slushsim;

#[test]
fn synth_then_analyze_gives_back_the_generators_peak_and_slip() {
    let s = generate(&SynthOptions::default());
    let csv = s.to_csv();
    let m = parse(&csv, "synth.csv", &ImportOptions::default()).unwrap();
    assert!(m.synthetic);
    let a = m
        .analyze(&AnalysisOptions {
            cutoff_hz: Some(5.0),
            ..AnalysisOptions::default()
        })
        .unwrap();
    // truth: D = 0.30 at B·S = tan(π/(2C)) → S = 0.0998, t = 14·S/0.3 = 4.66 s
    let s_peak = (std::f64::consts::PI / (2.0 * 1.65)).tan() / 14.0;
    let sum = &a.summary;
    assert!((sum.peak_force_coefficient - 0.30).abs() < 0.005, "{sum:?}");
    assert!((sum.peak_slip - s_peak).abs() < 0.01, "{sum:?}");
    assert!(
        (sum.peak_time_s - 14.0 * s_peak / 0.3).abs() < 0.5,
        "{sum:?}"
    );
    assert!((sum.wheel_load_mean_n - 4000.0).abs() < 5.0);
    assert!((sum.drum_speed_mean_km_h - 48.0).abs() < 0.01);
    assert!((sum.duration_s - 14.0).abs() < 1e-12);
    assert_eq!(sum.samples, 14001);
    // raw and filtered both kept
    assert!(a.filtered.is_some());
    assert_eq!(a.raw.force_coefficient.len(), 14001);
}

#[test]
fn the_fit_recovers_the_generators_magic_formula() {
    let s = generate(&SynthOptions::default());
    let m = parse(&s.to_csv(), "synth.csv", &ImportOptions::default()).unwrap();
    let a = m.analyze(&AnalysisOptions::default()).unwrap();
    let f = fit_magic_formula(&a.raw.slip, &a.raw.force_coefficient, false).unwrap();
    let c = f.coefficients;
    let e = f.standard_errors;
    assert!((c.b - 14.0).abs() < 0.2, "{c:?}");
    assert!((c.c - 1.65).abs() < 0.02, "{c:?}");
    assert!((c.d - 0.30).abs() < 0.002, "{c:?}");
    assert!(c.e.abs() < 0.05, "{c:?}");
    // the standard errors are honest: the truth lies within 4 of them
    assert!(
        (c.b - 14.0).abs() < 4.0 * e.b && (c.d - 0.30).abs() < 4.0 * e.d,
        "{c:?} ± {e:?}"
    );
    // noise of F_x (8 N) over F_z (4000 N) plus slip noise: RMS ≈ 0.0027
    assert!(f.rms > 0.001 && f.rms < 0.005, "{}", f.rms);
}

#[test]
fn the_cli_writes_synth_analysis_and_fit() {
    let dir = tempdir();
    let f = dir.path().join("syn.csv");
    slushsim()
        .args(["measure", "synth", "--seed", "3", "--out"])
        .arg(&f)
        .assert()
        .success();
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.starts_with("# SYNTHETIC"));
    let out = dir.path().join("an");
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .args(["--cutoff", "5"])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("(SYNTHETIC)")
                .and(predicate::str::contains("peak mu_x = 0.30")),
        );
    let derived = std::fs::read_to_string(out.join("derived.csv")).unwrap();
    assert!(derived.starts_with("# SYNTHETIC"));
    let header = derived.lines().nth(1).unwrap();
    for c in [
        "t",
        "V_dr",
        "V_T",
        "S_x",
        "mu_x",
        "F_n",
        "mu_x_filtered",
        "S_x_filtered",
    ] {
        assert!(header.split(',').any(|h| h == c), "{c} missing in {header}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("measurement.json")).unwrap())
            .unwrap();
    assert_eq!(summary["synthetic"], true);
    assert_eq!(summary["cutoff_hz"], 5.0);
    let fit_dir = dir.path().join("fit");
    slushsim()
        .args(["measure", "fit"])
        .arg(&f)
        .arg("--out")
        .arg(&fit_dir)
        .assert()
        .success()
        .stdout(
            predicate::str::contains("[LONGITUDINAL_COEFFICIENTS]")
                .and(predicate::str::contains("PDX1")),
        );
    let tir = std::fs::read_to_string(fit_dir.join("longitudinal.tir")).unwrap();
    assert!(tir.contains("PCX1") && tir.contains("PKX1"));
}

#[test]
fn synthetic_files_are_the_same_for_a_seed() {
    let dir = tempdir();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&a)
        .assert()
        .success();
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&b)
        .assert()
        .success();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn bad_data_is_named_and_writes_nothing() {
    let dir = tempdir();
    let cases = [
        (
            "t,F_z,F_x,omega_T\n0,4000,0,44\n",
            "missing column `omega_dr`",
        ),
        (
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,4000,zero,44,7\n",
            "line 3, column `F_x`: `zero` is not a number",
        ),
        (
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,4000,0,nan,7\n",
            "line 3, column `omega_T`",
        ),
        (
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0,4000,0,44,7\n",
            "duplicate time stamp",
        ),
        ("", "no data rows"),
    ];
    for (text, needle) in cases {
        let f = write(dir.path(), "bad.csv", text);
        let out = dir.path().join("out");
        slushsim()
            .args(["measure", "analyze"])
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains("bad.csv").and(predicate::str::contains(needle)));
        assert!(!out.exists());
    }
    // a unit the channel cannot have
    let f = write(
        dir.path(),
        "ok.csv",
        "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n1,4000,0,44,7\n",
    );
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .args(["--unit", "F_z=kg"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("allowed: N, kN"));
}

#[test]
fn gaps_are_reported_by_analyze() {
    let dir = tempdir();
    let mut text = String::from("t,F_z,F_x,omega_T,omega_dr\n");
    for t in [0.0, 0.001, 0.002, 0.009, 0.010] {
        text.push_str(&format!("{t},4000,100,45,7\n"));
    }
    let f = write(dir.path(), "gap.csv", &text);
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "gap in the sampling before line 5",
        ));
}

#[test]
fn a_run_driven_by_a_constant_measurement_equals_the_constant_drive() {
    let dir = tempdir();
    let (vd, vt, fz, r) = (13.0, 14.0, 4100.0, 0.31);
    let mut text = String::from("t,F_z,F_x,omega_T,omega_dr,R_dyn\n");
    for k in 0..=20 {
        text.push_str(&format!(
            "{},{fz},0,{},{},{r}\n",
            k as f64 * 0.05,
            vt / r,
            vd / 1.9
        ));
    }
    let m = write(dir.path(), "const.csv", &text);
    let sc = write(
        dir.path(),
        "const.toml",
        &format!(
            "[run]\nduration = 1.0\n[drive]\ndrum_speed = {{ kind = \"constant\", value = {vd} }}\n\
             tire_speed = {{ kind = \"constant\", value = {vt} }}\nwheel_load = {{ kind = \"constant\", value = {fz} }}\n\
             dynamic_radius = {{ kind = \"constant\", value = {r} }}\n"
        ),
    );
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    // the two drives agree to rounding (V_T = ω_T·R_dyn, PCHIP of constants);
    // tight tolerances keep the integration error below the comparison's 1e-8
    let tight = ["--rtol", "1e-12", "--atol", "1e-14"];
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&a)
        .args(tight)
        .assert()
        .success();
    slushsim()
        .arg("run")
        .args(tight)
        .arg("--drive")
        .arg(&m)
        .arg("--out")
        .arg(&b)
        .assert()
        .success()
        .stdout(predicate::str::contains("driven by"));
    let read = |d: &std::path::Path| -> (Vec<String>, Vec<Vec<f64>>) {
        let t = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
        let mut l = t.lines();
        let h: Vec<String> = l.next().unwrap().split(',').map(String::from).collect();
        (
            h,
            l.map(|r| r.split(',').map(|x| x.parse().unwrap()).collect())
                .collect(),
        )
    };
    let (ha, ra) = read(&a);
    let (hb, rb) = read(&b);
    assert_eq!(hb.last().unwrap(), "mu_x_measured");
    assert_eq!(ra.len(), rb.len());
    for (x, y) in ra.iter().zip(&rb) {
        for j in 0..ha.len() {
            // F_T = F_n μ tanh(Δv/ε_v) magnifies Δv by F_n μ/ε_v ≈ 6e3 N·s/m: an
            // integration difference of 1e-11 m/s (rtol 1e-12 of 13 m/s) is 6e-8 N
            let tol = if ha[j] == "F_T" { 1e-7 } else { 1e-8 };
            assert!(
                (x[j] - y[j]).abs() <= tol * x[j].abs().max(1.0),
                "{}: {} vs {}",
                ha[j],
                x[j],
                y[j]
            );
        }
        assert_eq!(*y.last().unwrap(), 0.0);
    }
    let s = crate::summary(&b);
    assert!(s["measurement"]["rms_difference"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_scenario_can_name_its_measurement_relative_to_itself() {
    let dir = tempdir();
    let sub = dir.path().join("tests");
    std::fs::create_dir(&sub).unwrap();
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(sub.join("syn.csv"))
        .assert()
        .success();
    let sc = write(
        &sub,
        "s.toml",
        "[measurement]\nfile = \"syn.csv\"\ncutoff_hz = 20.0\n",
    );
    let out = dir.path().join("o");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "against the measurement (synthetic)",
        ));
    let s = crate::summary(&out);
    assert_eq!(s["measurement"]["synthetic"], true);
    assert_eq!(s["scenario"]["measurement"]["file"], "syn.csv");
    assert_eq!(s["samples"], 14001);
}
