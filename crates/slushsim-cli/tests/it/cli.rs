//! The `slushsim` command line: the reference run, the scenario template,
//! and every kind of bad input (clear message, exit code 2, no output file).

use predicates::prelude::*;

use crate::{tempdir, write};

use slushsim_testkit::slushsim;

#[test]
fn reference_run_writes_csv_and_summary() {
    let dir = tempdir();
    let out = dir.path().join("res");
    slushsim()
        .args(["run", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("peak F_T/F_n = 0.29"))
        .stdout(predicate::str::contains("C4 pass"));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut want = vec!["t".to_string()];
    want.extend((1..=9).map(|i| format!("v_{i}")));
    want.extend(["v_b", "V_T", "V_dr", "F_n", "F_T", "mu_T"].map(String::from));
    want.extend((1..=9).map(|i| format!("Q_{i}")));
    want.extend((1..=9).map(|i| format!("E_{i}")));
    want.extend(["h", "rho", "energy_residual"].map(String::from));
    assert_eq!(
        &header[..want.len()],
        &want.iter().map(|s| s.as_str()).collect::<Vec<_>>()[..]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 14001);
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows.last().unwrap()[0], 14.0);
    assert!(
        rows.iter()
            .all(|r| r.len() == header.len() && r.iter().all(|x| x.is_finite()))
    );
    let summary = crate::summary(&out);
    let peak = summary["peak_force_coefficient"].as_f64().unwrap();
    assert!((0.27..0.33).contains(&peak));
    assert_eq!(summary["solver"]["name"], "rodas4");
    assert!(summary["solve_wall_s"].as_f64().unwrap() > 0.0);
    assert!(summary["solver"]["steps"].as_u64().unwrap() > 0);
    assert_eq!(summary["heat_per_layer"].as_array().unwrap().len(), 9);
    assert!(
        summary["energy_budget"]["relative_residual"]
            .as_f64()
            .unwrap()
            .abs()
            < 1e-6
    );
    assert_eq!(summary["scenario"]["column"]["layers"], 9);
    assert_eq!(summary["claims"].as_array().unwrap().len(), 4);
    // no temporary files are left behind
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["figures", "summary.json", "timeseries.csv"]);
    let partial = std::fs::read_dir(out.join("figures"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("partial")
        })
        .count();
    assert_eq!(partial, 0);
}

#[test]
fn scenario_template_round_trips_through_run() {
    let dir = tempdir();
    let out = slushsim()
        .arg("scenario")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("[sub_block]") && text.contains("# m_b [kg]"));
    // a shortened copy of the template runs
    let edited = text.replace("duration = 14.0", "duration = 0.2");
    let f = write(dir.path(), "s.toml", &edited);
    slushsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .success();
    let csv = std::fs::read_to_string(dir.path().join("o/timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 201);
}

/// Runs a bad scenario: exit code 2, stderr contains every `needle`, no output.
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
    assert!(!out.join("timeseries.csv").exists() && !out.join("summary.json").exists());
}

#[test]
fn malformed_toml_is_an_error_with_its_line() {
    rejects("[run\nduration = 1\n", &[], &["bad.toml", "line 1"]);
}

#[test]
fn unknown_key_is_named() {
    rejects(
        "[friction]\nmu_static = 0.3\n",
        &[],
        &["mu_static", "mu_v0"],
    );
}

#[test]
fn wrong_type_is_named() {
    rejects(
        "[sub_block]\nmass = \"light\"\n",
        &[],
        &["mass", "expected a number"],
    );
}

#[test]
fn negative_mass_is_named_with_the_allowed_range() {
    rejects(
        "[sub_block]\nmass = -0.00088\n",
        &[],
        &["sub_block.mass", "-0.00088", "> 0"],
    );
}

#[test]
fn nan_is_rejected() {
    rejects(
        "[viscosity]\nmu0 = nan\n",
        &[],
        &["viscosity.mu0", "NaN", "finite"],
    );
}

#[test]
fn unstable_step_is_a_clear_error() {
    rejects(
        "[run]\nduration = 1.0\n[solver]\nmethod = \"rk4\"\ndt = 1e-5\n",
        &[],
        &[
            "unstable",
            "t = 0",
            "dt = 1.000e-5 s",
            "stability limit",
            "no results were written",
        ],
    );
}

#[test]
fn unstable_step_from_the_command_line_is_a_clear_error() {
    rejects(
        "",
        &["--method", "rk4", "--dt", "1e-5"],
        &["unstable", "stability limit"],
    );
}

#[test]
fn negative_numbers_on_the_command_line_reach_the_range_check() {
    rejects("", &["--duration", "-1"], &["run.duration", "-1", "> 0"]);
    rejects("", &["--rtol", "nan"], &["solver.rtol", "NaN", "finite"]);
}

#[test]
fn conflicting_drive_is_an_error() {
    rejects(
        "[drive]\ntire_speed = { kind = \"constant\", value = 14.0 }\nslip = { kind = \"constant\", value = 0.1 }\n",
        &[],
        &["drive.tire_speed", "not both"],
    );
}

#[test]
fn bad_signal_table_is_named() {
    rejects(
        "[drive]\nwheel_load = { kind = \"table\", t = [0.0, 2.0, 1.0], values = [4000.0, 4100.0, 3900.0] }\n",
        &[],
        &["drive.wheel_load", "increase"],
    );
}

#[test]
fn missing_scenario_file_is_an_error() {
    let dir = tempdir();
    slushsim()
        .arg("run")
        .arg(dir.path().join("nope.toml"))
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot read scenario file"));
}

#[test]
fn a_failed_run_keeps_earlier_results_intact() {
    let dir = tempdir();
    let out = dir.path().join("o");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("summary.json"), "{\"old\": true}").unwrap();
    let f = write(
        dir.path(),
        "bad.toml",
        "[solver]\nmethod = \"rk4\"\ndt = 1e-5\n",
    );
    slushsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        "{\"old\": true}"
    );
}

/// The library's messages name settings in their own terms (Python users
/// read them too); the command line adds the flag that sets each.
#[test]
fn library_errors_end_with_the_flag_that_sets_what_they_name() {
    let dir = tempdir();
    let csv = write(dir.path(), "m.csv", "t,F_z,F_x,omega_T\n0,4000,0,44\n");
    let a = slushsim()
        .args(["measure", "analyze"])
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("missing column `omega_dr`")
            && err
                .trim_end()
                .ends_with("; map a column to the channel with --column CHANNEL=NAME")
            && !err.contains("[measurement]"),
        "{err}"
    );
    let file = write(dir.path(), "f", "x");
    let a = slushsim()
        .args(["run", "--duration", "0.01", "--no-figures", "--out"])
        .arg(&file)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("exists and is not a directory") && err.trim_end().ends_with("(--out)"),
        "{err}"
    );
    let a = slushsim()
        .args(["run", "--set", "friction", "--out"])
        .arg(dir.path().join("r"))
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains(
            "--set friction: scenario assignment: `friction` is not of the form section.key=value"
        ),
        "{err}"
    );
}

/// The command line's choices are the library enums' own (`clap::ValueEnum`
/// behind the library's `clap` feature): each flag's names are the
/// scenario file's names of the same values, and a wrong one is refused
/// with the list.
#[test]
fn choice_flags_take_the_scenario_files_names() {
    use clap::ValueEnum;
    use serde::Serialize;
    fn names<T: ValueEnum + Serialize>() -> Vec<(String, String)> {
        T::value_variants()
            .iter()
            .map(|v| {
                let clap = v.to_possible_value().unwrap().get_name().to_string();
                let serde = serde_json::to_string(v)
                    .unwrap()
                    .trim_matches('"')
                    .to_string();
                (clap, serde)
            })
            .collect()
    }
    let all = [
        names::<slushsim::solver::Method>(),
        names::<slushsim::model::ContactMode>(),
        names::<slushsim::calibrate::Compared>(),
        names::<slushsim::calibrate::Target>(),
        names::<slushsim::calibrate::Weighting>(),
        names::<slushsim::calibrate::objective::JacobianKind>(),
        names::<slushsim::measure::condition::Conditioning>(),
    ];
    for (clap, serde) in all.iter().flatten() {
        assert_eq!(clap, serde);
    }
    assert_eq!(
        all[0].iter().map(|p| p.0.as_str()).collect::<Vec<_>>(),
        ["rk4", "dopri5", "rodas4", "rodas5p"]
    );
    let out = assert_cmd::Command::cargo_bin("slushsim")
        .unwrap()
        .args(["calibrate", "--compare", "mu-bar"])
        .assert()
        .failure()
        .get_output()
        .clone();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("invalid value 'mu-bar' for '--compare <COMPARE>'")
            && err.contains("[possible values: force_coefficient, mu_bar]"),
        "{err}"
    );
}
