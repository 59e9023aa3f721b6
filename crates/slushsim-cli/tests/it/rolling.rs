//! Rolling contact from the command line (docs/model.md §17): the files it
//! writes, the report and the figures, the measured comparison, and bad input.

use predicates::prelude::*;

use crate::{tempdir, write};

use slushsim_testkit::slushsim;

const SHORT: &str = "[run]\nduration = 1.5\n[contact]\nmode = \"rolling\"\n";

#[test]
fn rolling_run_writes_passages_summary_figures_and_a_report() {
    let dir = tempdir();
    let sc = write(dir.path(), "r.toml", SHORT);
    let out = dir.path().join("res");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .args(["--passages", "0,5"])
        .assert()
        .success()
        .stdout(predicate::str::contains("13 passages of 13 revolutions"))
        .stdout(predicate::str::contains(
            "offset of the ground-referenced layer damping",
        ));
    let csv = std::fs::read_to_string(out.join("passages.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[..11],
        [
            "index",
            "t_start",
            "t_c",
            "S_x",
            "V_dr",
            "V_T",
            "F_n_mean",
            "h",
            "mu_bar",
            "mu_peak",
            "sliding_fraction"
        ]
    );
    assert!(header.contains(&"E_9") && header.contains(&"energy_residual"));
    assert_eq!(csv.lines().count(), 1 + 13);
    let p5 = std::fs::read_to_string(out.join("passage_5.csv")).unwrap();
    assert_eq!(p5.lines().count(), 1 + 201);
    assert!(p5.starts_with("t,tau,F_n,F_T,mu_T,dv,v_1,"));
    assert!(!out.join("passage_12.csv").exists() && !out.join("timeseries.csv").exists());
    let s = crate::summary(&out);
    assert_eq!(s["mode"], "rolling");
    assert_eq!(s["recorded_passages"], serde_json::json!([0, 5]));
    // no [solver] tolerances in the file: rolling mode's defaults, recorded
    // as run in the solver's record and in the scenario's
    assert_eq!(s["solver"]["rtol"], 1e-7);
    assert_eq!(s["solver"]["atol"], 1e-9);
    assert_eq!(s["scenario"]["solver"]["rtol"], 1e-7);
    assert_eq!(s["scenario"]["solver"]["atol"], 1e-9);
    assert!(s["max_relative_residual"].as_f64().unwrap() < 1e-6);
    let zero = s["mu_bar_at_zero_slip"].as_f64().unwrap();
    assert!(zero > 0.09 && zero < 0.13, "{zero}");
    for f in [
        "rolling_mu_slip",
        "rolling_passage_force_coefficient",
        "rolling_passage_5_velocities",
    ] {
        assert!(out.join(format!("figures/{f}.png")).exists(), "{f}");
        assert!(out.join(format!("figures/{f}.svg")).exists(), "{f}");
    }
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Zero-slip offset") && html.contains("data:image/png;base64,"));
    slushsim()
        .arg("plot")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("drew 5 figures"));
}

#[test]
fn driven_rolling_run_compares_with_the_measured_mu_x() {
    let dir = tempdir();
    let m = dir.path().join("synth.csv");
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&m)
        .assert()
        .success();
    let out = dir.path().join("res");
    slushsim()
        .args(["run", "--contact", "rolling", "--no-figures", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "against the measurement (synthetic): RMS(mu_bar - mu_x)",
        ));
    let s = crate::summary(&out);
    let c = &s["measurement"];
    // the synthetic test's Magic Formula peaks at 0.30 near S_x = 0.10
    assert!(
        (c["measured_peak"].as_f64().unwrap() - 0.30).abs() < 0.01,
        "{c}"
    );
    let diff = c["peak_difference"].as_f64().unwrap();
    assert!(
        (s["mu_bar_peak"].as_f64().unwrap() - c["measured_peak"].as_f64().unwrap() - diff).abs()
            < 1e-12
    );
    assert!(c["rms_difference"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(out.join("passages.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",mu_x_measured"));
    assert!(
        std::fs::read_to_string(out.join("mu_bar.tir"))
            .unwrap()
            .contains("[LONGITUDINAL_COEFFICIENTS]")
    );
}

/// A bad rolling invocation: exit code 2, stderr names the problem, nothing written.
fn rejects(scenario: &str, extra: &[&str], needles: &[&str]) {
    let dir = tempdir();
    let f = write(dir.path(), "bad.toml", scenario);
    let out = dir.path().join("out");
    let a = slushsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    for n in needles {
        assert!(err.contains(n), "missing {n:?} in: {err}");
    }
    assert!(!out.join("passages.csv").exists() && !out.join("summary.json").exists());
}

#[test]
fn bad_rolling_input_is_named() {
    rejects(
        SHORT,
        &["--passages", "13"],
        &[
            "recorded passage 13: no such passage",
            "(--passages)",
            "passages 0 to 12",
        ],
    );
    rejects(
        &format!("{SHORT}every = 0\n"),
        &[],
        &["contact.every", ">= 1"],
    );
    rejects(
        &format!("{SHORT}length = -0.1\n"),
        &[],
        &["contact.length", "> 0"],
    );
    rejects(
        "[contact]\nmode = \"sliding\"\n",
        &[],
        &["sliding", "rolling"],
    );
    rejects(
        &format!("{SHORT}[initial]\ndeflection = 1e-4\n"),
        &[],
        &["initial", "entry state"],
    );
    rejects(
        "[run]\nduration = 0.1\n",
        &["--passages", "0"],
        &["--passages needs rolling contact"],
    );
}

use slushsim_testkit::names;

/// Rolling output goes through the all-or-nothing result set of `run --out`:
/// a new run replaces the whole set (no passage_K.csv of an earlier run
/// survives), a run failing after the solve leaves the set as it was, and
/// no temporary directory is left either way.
#[test]
fn a_rolling_run_replaces_its_whole_set_or_leaves_it_as_it_was() {
    let dir = tempdir();
    let sc = write(dir.path(), "r.toml", SHORT);
    let out = dir.path().join("res");
    let run = |passages: &str| {
        let mut c = slushsim();
        c.arg("run").arg(&sc).arg("--out").arg(&out).args([
            "--no-figures",
            "-q",
            "--passages",
            passages,
        ]);
        c
    };
    run("0,5").assert().success();
    assert!(names(&out).contains(&"passage_5.csv".to_string()));
    run("1").assert().success();
    let second = names(&out);
    assert_eq!(
        second,
        [
            "mu_bar.tir",
            "passage_1.csv",
            "passages.csv",
            "summary.json"
        ]
    );
    let summary = std::fs::read(out.join("summary.json")).unwrap();
    // fails after the solve (no passage 99): the set stays as it was
    let a = run("99").assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("recorded passage 99: no such passage") && err.contains("(--passages)"),
        "{err}"
    );
    assert_eq!(names(&out), second);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary);
    assert_eq!(
        names(dir.path()),
        ["r.toml", "res"],
        "a temporary directory was left behind"
    );
    // a directory holding anything else is refused before the solve
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let a = run("1").assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("notes.txt"), "{err}");
}

#[test]
fn a_rolling_runs_warnings_are_printed_and_recorded() {
    let dir = tempdir();
    let text = format!(
        "{SHORT}[drive]\nwheel_load = {{ kind = \"table\", t = [0.0, 1.0], values = [4000.0, 4100.0] }}\n"
    );
    let sc = write(dir.path(), "w.toml", &text);
    let out = dir.path().join("res");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .arg("--no-figures")
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "slushsim: warning: the table drive.wheel_load covers only t = 0 .. 1 s",
        ));
    let s = crate::summary(&out);
    let w = s["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].as_str().unwrap().contains("drive.wheel_load"));
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Warning: the table drive.wheel_load"));
}

#[test]
fn a_measurement_without_a_magic_formula_fit_is_compared_by_passage_with_a_warning() {
    // a drum test at one slip: its Magic Formula is not determined
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "c.toml",
        "[run]\nduration = 1.5\n[drive]\nslip = { kind = \"constant\", value = 0.1 }\n",
    );
    let csv = dir.path().join("c.csv");
    slushsim()
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .arg("--out")
        .arg(&csv)
        .assert()
        .success();
    let out = dir.path().join("res");
    slushsim()
        .args(["run", "--contact", "rolling", "--no-figures", "--drive"])
        .arg(&csv)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "the rolling comparison uses the measured mu_x at the passages without a Magic Formula curve",
        ));
    let s = crate::summary(&out);
    let w = s["warnings"][0].as_str().unwrap();
    assert!(w.contains("Magic Formula fit of the measurement"), "{w}");
    // the fit converges (from one of its six starts) but fixes nothing
    assert!(w.contains("so the data do not determine B"), "{w}");
    let m = &s["measurement"];
    assert!(m["measured_fit"].is_null());
    // the measured peak is the largest measured mu_x at the passages, at S_x = 0.1
    assert!(
        (m["measured_peak_slip"].as_f64().unwrap() - 0.1).abs() < 1e-3,
        "{m}"
    );
    assert!(m["rms_difference"].as_f64().unwrap() > 0.0);
}

#[test]
fn rtol_default_unsets_a_files_tolerance_and_the_record_holds_the_modes_default() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "r.toml",
        &format!("{SHORT}[solver]\nrtol = 1e-9\natol = 1e-11\n"),
    );
    let solver = |extra: &[&str], out: &str| {
        let o = dir.path().join(out);
        slushsim()
            .arg("run")
            .arg(&sc)
            .args(["--no-figures", "-q", "--out"])
            .arg(&o)
            .args(extra)
            .assert()
            .success();
        crate::summary(&o)["scenario"]["solver"].clone()
    };
    let set = solver(&[], "set");
    assert_eq!(
        (set["rtol"].as_f64(), set["atol"].as_f64()),
        (Some(1e-9), Some(1e-11))
    );
    // `default` unsets them: the rolling contact's own defaults are recorded
    let unset = solver(&["--rtol", "default", "--atol", "default"], "unset");
    assert_eq!(
        (unset["rtol"].as_f64(), unset["atol"].as_f64()),
        (Some(1e-7), Some(1e-9))
    );
    slushsim()
        .args(["run", "--rtol", "tight"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "`tight` is not a number or `default`",
        ));
}
