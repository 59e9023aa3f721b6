//! Issue 7, results and resources: each test reproduces a defect a new
//! user found (braking, non-finite runs, output-interval dependent peaks,
//! driven runs, the scenario record, output size, reused directories,
//! late failures, messages) and checks it is fixed.

use std::path::Path;

use predicates::prelude::*;

use slushsim::model::{Model, ModelParams};
use slushsim::run::{Recorder, RunOptions, run};
use slushsim::solver::SolverOptions;

use crate::{summary, tempdir, write};

use slushsim_testkit::slushsim;

use slushsim_testkit::names;

#[test]
fn braking_and_traction_are_summarised_by_magnitude_with_sign() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "brake.toml",
        "[drive]\nslip = { kind = \"ramp\", from = 0.0, to = -0.3 }\n",
    );
    let out = dir.path().join("b");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "peak F_T/F_n = -0.2978 (braking) at t = 11.028 s",
        ));
    let s = summary(&out);
    assert_eq!(s["peak_direction"], "braking");
    assert!((s["peak_force_coefficient"].as_f64().unwrap() + 0.2978).abs() < 1e-4);
    let c = s["claims"].as_array().unwrap();
    for k in [0, 1, 3] {
        assert_eq!(c[k]["pass"], true, "{}", c[k]["detail"]);
    }
    assert_eq!(c[2]["applicable"], false);
    assert!(c[2]["detail"].as_str().unwrap().contains("braking"));
    // the report says so
    slushsim()
        .arg("report")
        .arg(&out)
        .arg("-q")
        .assert()
        .success()
        .stdout("");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("-0.2978</b> (braking)"), "report");

    let out = dir.path().join("t");
    slushsim()
        .args(["run", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "peak F_T/F_n = 0.2978 (traction) at t = 6.792",
        ));
    let s = summary(&out);
    assert!(
        s["claims"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["pass"] == true)
    );
}

#[test]
fn peak_and_claims_do_not_depend_on_the_output_interval() {
    let solve = |interval: f64| {
        let o = RunOptions {
            duration: 14.0,
            output_interval: interval,
        };
        let m = Model::new(ModelParams::default(), o.duration).unwrap();
        run(&m, &o, &SolverOptions::default(), &mut Recorder::default()).unwrap()
    };
    let fine = solve(1e-3);
    assert!(
        (fine.peak.force_coefficient - 0.2978).abs() < 5e-5,
        "{:?}",
        fine.peak
    );
    assert!((fine.peak.t - 6.792).abs() < 5e-4, "{:?}", fine.peak);
    for interval in [0.3, 20.0] {
        let r = solve(interval);
        assert_eq!(r.peak, fine.peak, "output interval {interval}");
        assert_eq!(r.claims, fine.claims, "output interval {interval}");
        assert!(r.claims.iter().all(|c| c.pass));
    }
}

#[test]
fn non_finite_runs_fail_and_write_nothing() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "nf.toml",
        "[run]\nduration = 0.5\n[initial]\nsub_block_velocity = 1e300\n",
    );
    let out = dir.path().join("o");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not finite"))
        .stderr(predicate::str::contains("no results were written"));
    assert!(!out.exists());
    assert_eq!(names(dir.path()), ["nf.toml"], "no temporary left");
}

#[test]
fn an_energy_budget_that_does_not_close_is_a_loud_warning() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "mu.toml",
        "[run]\nduration = 0.5\n[viscosity]\nmu0 = 1e300\n",
    );
    let out = dir.path().join("o");
    slushsim()
        .arg("run")
        .arg(&sc)
        .args(["-q", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "warning: the energy budget does not close",
        ));
    let s = summary(&out);
    assert!(s["warnings"][0].as_str().unwrap().contains("energy budget"));
    // the reference has none
    let out = dir.path().join("r");
    slushsim()
        .args(["run", "--duration", "1", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stderr("");
    assert_eq!(summary(&out)["warnings"], serde_json::json!([]));
}

#[test]
fn tolerances_outside_a_sane_range_are_rejected_with_the_range() {
    for (flag, v) in [("--rtol", "10"), ("--rtol", "1e300"), ("--atol", "1")] {
        slushsim()
            .args(["run", flag, v, "--out"])
            .arg(tempdir().path().join("o"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("must be from"));
    }
}

#[test]
fn times_print_as_the_multiples_of_the_interval() {
    let dir = tempdir();
    let out = dir.path().join("o");
    slushsim()
        .args(["run", "--duration", "0.05", "--no-figures", "-q", "--out"])
        .arg(&out)
        .assert()
        .success();
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let t: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(&t[..4], ["0.0", "0.001", "0.002", "0.003"]);
    assert_eq!(t[9], "0.009");
    assert_eq!(t[50], "0.05");
    for (k, s) in t.iter().enumerate() {
        assert!(s.len() <= 5, "row {k}: {s}");
    }
}

#[test]
fn the_scenario_in_the_summary_is_resolved_and_reruns_identically() {
    let dir = tempdir();
    let a = dir.path().join("a");
    slushsim()
        .args(["run", "--duration", "2", "--no-figures", "-q", "--out"])
        .arg(&a)
        .assert()
        .success();
    let s: slushsim::output::Summary =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    let json = summary(&a);
    let d = &json["scenario"]["drive"];
    assert_eq!(d["slip"]["t_end"], 2.0);
    assert_eq!(d["wheel_load"]["value"], 4000.0);
    assert_eq!(json["scenario"]["column"]["height_change_time"], 2.0);
    let toml = toml::to_string(&s.scenario).unwrap();
    assert!(!toml.contains("null"));
    let sc = write(dir.path(), "again.toml", &toml);
    let b = dir.path().join("b");
    slushsim()
        .arg("run")
        .arg(&sc)
        .args(["--no-figures", "-q", "--out"])
        .arg(&b)
        .assert()
        .success();
    let csv = |d: &Path| std::fs::read(d.join("timeseries.csv")).unwrap();
    assert!(csv(&a) == csv(&b), "the re-run differs");
    assert_eq!(summary(&b)["scenario"], json["scenario"]);
}

/// `slushsim run ARGS --out DIR` exits 2 before writing anything (the
/// temporary directory stays empty), its message holding each of `says`.
fn refused_before_it_starts(args: &[&str], says: &[&str]) {
    let dir = tempdir();
    let mut cmd = slushsim();
    cmd.arg("run")
        .args(args)
        .arg("--out")
        .arg(dir.path().join("o"));
    let mut a = cmd.assert().code(2);
    for s in says {
        a = a.stderr(predicate::str::contains(*s));
    }
    assert_eq!(names(dir.path()), Vec::<String>::new());
}

#[test]
fn a_run_too_large_for_the_limit_is_refused_before_it_starts() {
    refused_before_it_starts(
        &[
            "--set",
            "run.duration=1e6",
            "--set",
            "run.output_interval=0.02",
        ],
        &[
            "timeseries.csv would be about 92.4 GB",
            "run.output_interval >= 0.47 s",
            "--max-output-gb",
        ],
    );
}

/// `--max-memory-gb`: 100 layers (102 states) need 2·8·102² B = 166.5 kB
/// for rodas4's dense Jacobian and LU; with a limit of 100 kB the run is
/// refused before anything is written, naming the need, what it holds, the
/// limit and the two ways out; dopri5 holds one Jacobian, 8·102² B =
/// 83.2 kB, refused at 50 kB.
#[test]
fn a_run_whose_solver_needs_more_memory_than_the_limit_is_refused() {
    refused_before_it_starts(
        &["--set", "column.layers=100", "--max-memory-gb", "1e-4"],
        &[
            "the rodas4 solver would need about 166.5 kB of working memory for 100 layers (102 states: \
             a dense Jacobian and its LU)",
            "the limit is 100.0 kB (--max-memory-gb): use fewer layers (column.layers) or raise the limit",
        ],
    );
    refused_before_it_starts(
        &[
            "--set",
            "column.layers=100",
            "--set",
            "solver.method=\"dopri5\"",
            "--max-memory-gb",
            "5e-5",
        ],
        &[
            "the dopri5 solver would need about 83.2 kB of working memory for 100 layers (102 \
             states: the one dense Jacobian of its stability check)",
            "the limit is 50.0 kB (--max-memory-gb)",
        ],
    );
}

/// A study and a convergence study run the continuous contact: a rolling
/// scenario is refused (exit 2, the mode named, nothing written) instead of
/// being run as the continuous contact, as both did before.
#[test]
fn a_study_or_convergence_study_of_rolling_contact_is_refused() {
    let dir = tempdir();
    let study = write(
        dir.path(),
        "s.toml",
        "[contact]\nmode = \"rolling\"\n[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.35]\n",
    );
    let scenario = write(dir.path(), "r.toml", "[contact]\nmode = \"rolling\"\n");
    for (command, file, says) in [
        (
            "study",
            &study,
            "contact.mode: \"rolling\": a study runs the continuous contact",
        ),
        (
            "convergence",
            &scenario,
            "contact.mode = \"rolling\": a convergence study runs the continuous contact",
        ),
    ] {
        slushsim()
            .arg(command)
            .arg(file)
            .arg("--out")
            .arg(dir.path().join("o"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(says));
    }
    assert_eq!(names(dir.path()), vec!["r.toml", "s.toml"]);
}

/// A base setting out of range that no parameter changes makes every
/// point invalid: the study is refused before anything runs (exit 2, no
/// output), naming the setting, instead of a rows file of 2 failures that
/// ended with exit 0. A parameter that leaves some points valid keeps the
/// invalid ones as failed rows, as before, with a warning that says so.
#[test]
fn a_study_none_of_whose_points_can_run_is_refused_before_it_runs() {
    let dir = tempdir();
    let grid = "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.35]\n";
    let study = write(
        dir.path(),
        "s.toml",
        &format!("[run]\nduration = 0.01\n[solver]\nrtol = 0.5\n{grid}"),
    );
    slushsim()
        .arg("study")
        .arg(&study)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains(
                "solver.rtol: none of the 2 design points can run; the first: scenario run 0: invalid `solver.rtol` = 0.5: must be from 1e-14 to 1e-2",
            )
            .and(predicate::str::contains(
                "Correct the base scenario's setting, or make it a [[parameter]]",
            )),
        );
    assert_eq!(names(dir.path()), vec!["s.toml"]);
    // every value of a parameter out of range: the advice is the parameter's
    let negative = write(
        dir.path(),
        "n.toml",
        "[run]\nduration = 0.01\n[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [-1.0, -2.0]\n",
    );
    slushsim()
        .arg("study")
        .arg(&negative)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("friction.mu_v0: none of the 2 design points can run")
                .and(predicate::str::contains(
                    "Give this [[parameter]] values in range",
                ))
                .and(predicate::str::contains("Correct the base").not()),
        );
    assert_eq!(names(dir.path()), vec!["n.toml", "s.toml"]);
    let some = write(
        dir.path(),
        "some.toml",
        "[run]\nduration = 0.01\n[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"solver.rtol\"\nvalues = [0.5, 1e-8]\n",
    );
    slushsim()
        .arg("study")
        .arg(&some)
        .arg("--out")
        .arg(dir.path().join("p"))
        .args(["--no-figures", "-q"])
        .assert()
        .success()
        // the failed point is a warning, also with -q
        .stderr(predicate::str::contains(
            "slushsim: warning: 1 of 2 runs failed (the first: run 0 invalid: scenario run 0: invalid `solver.rtol` = 0.5",
        ));
    let rows = std::fs::read_to_string(dir.path().join("p/runs.csv")).unwrap();
    assert!(
        rows.contains(",invalid,") && rows.contains(",ok,"),
        "{rows}"
    );
}

/// A study every run of which fails while it runs (here the solver gives up
/// at once) is complete: its rows and study.json are written and read back
/// (the figures read study.json), and the report says no run finished.
/// Before, the mean run wall time of no run was NaN, written as `null`, and
/// reading it back failed: the command ended with exit 2 after writing.
#[test]
fn a_study_whose_every_run_fails_is_written_and_read_back() {
    let dir = tempdir();
    let study = write(
        dir.path(),
        "s.toml",
        "[run]\nduration = 0.01\n[solver]\nmax_steps = 1\n[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nvalues = [0.3, 0.35]\n",
    );
    let out = dir.path().join("o");
    slushsim()
        .arg("study")
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("0 ok, 2 failed"));
    let info = slushsim::study::load(&out).unwrap().info;
    assert_eq!((info.ok, info.failed), (0, 2));
    assert!(info.run_wall_mean_s.is_nan());
    assert_eq!(info.run_wall_total_s.to_bits(), 0.0f64.to_bits());
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("the runs took 0.00 s in all, none of them finished."),
        "{html}"
    );
}

#[test]
fn a_new_run_replaces_the_whole_result_set() {
    let dir = tempdir();
    let m = dir.path().join("syn.csv");
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&m)
        .assert()
        .success();
    let out = dir.path().join("d");
    slushsim()
        .args(["run", "--duration", "2", "-q", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    slushsim().arg("report").arg(&out).assert().success();
    assert!(out.join("report.html").exists() && out.join("figures/fig4b_mu_slip.png").exists());
    slushsim()
        .args(["run", "--duration", "1", "-q", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_eq!(names(&out), ["figures", "summary.json", "timeseries.csv"]);
    assert!(!out.join("figures/fig4b_mu_slip.png").exists());
    assert_eq!(names(dir.path()), ["d", "syn.csv"], "no temporary left");
    // a directory holding anything else is never replaced
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    slushsim()
        .args(["run", "--duration", "1", "-q", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("notes.txt"));
    assert!(out.join("notes.txt").exists());
}

#[test]
fn scenario_and_synth_do_not_overwrite_without_force() {
    let dir = tempdir();
    let f = write(dir.path(), "mine.toml", "# mine\n");
    slushsim()
        .args(["scenario", "--out"])
        .arg(&f)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--force"));
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "# mine\n");
    slushsim()
        .args(["scenario", "--force", "--out"])
        .arg(&f)
        .assert()
        .success();
    assert!(std::fs::read_to_string(&f).unwrap().contains("[run]"));
    let c = write(dir.path(), "m.csv", "mine\n");
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&c)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--force"));
    assert_eq!(std::fs::read_to_string(&c).unwrap(), "mine\n");
}

#[test]
fn arguments_that_would_fail_after_the_solve_fail_before_it() {
    let dir = tempdir();
    let file = write(dir.path(), "afile", "");
    for (args, needle) in [
        (vec!["--layers", "0"], "layer 0 does not exist"),
        (vec!["--instants", "20"], "20 s is outside the run"),
        (vec!["--heat-layers", "10"], "layer 10 does not exist"),
    ] {
        slushsim()
            .args(["run", "--out"])
            .arg(dir.path().join("o"))
            .args(args)
            .assert()
            .code(2)
            .stdout("")
            .stderr(predicate::str::contains(needle));
    }
    slushsim()
        .args(["run", "--out"])
        .arg(file.join("sub"))
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::contains("is a file, not a directory"));
    assert_eq!(names(dir.path()), ["afile"]);
}

#[test]
fn physically_inconsistent_scenarios_are_named() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "a.toml",
        "[sub_block]\ncontact_area = 0.05\nprint_area = 0.0191\n",
    );
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("sub_block.contact_area"))
        .stderr(predicate::str::contains("print_area"));
    let sc = write(
        dir.path(),
        "t.toml",
        "[run]\nduration = 1.0\n[drive]\nwheel_load = { kind = \"table\", t = [0.0, 0.5], values = [4000.0, 4100.0] }\n",
    );
    slushsim()
        .arg("run")
        .arg(&sc)
        .args(["-q", "--no-figures", "--out"])
        .arg(dir.path().join("t"))
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "drive.wheel_load covers only t = 0 .. 0.5 s",
        ));
}

#[test]
fn small_ones_help_single_layer_report_quiet_tiny_duration() {
    let help = slushsim().args(["run", "--help"]).output().unwrap();
    let text = String::from_utf8(help.stdout).unwrap();
    assert!(!text.contains("\\["), "{text}");
    let dir = tempdir();
    let out = dir.path().join("one");
    slushsim()
        .args([
            "run",
            "--set",
            "column.layers=1",
            "--duration",
            "0.5",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("(layer 1: "))
        .stdout(predicate::str::contains("layer 1 ").not());
    slushsim()
        .args(["report", "-q"])
        .arg(&out)
        .assert()
        .success()
        .stdout("");
    for method in ["rodas4", "dopri5"] {
        slushsim()
            .args([
                "run",
                "--duration",
                "1e-6",
                "--no-figures",
                "-q",
                "--method",
                method,
                "--out",
            ])
            .arg(dir.path().join(method))
            .assert()
            .success();
    }
}

#[test]
fn set_overrides_any_key_validated_as_in_a_file() {
    let dir = tempdir();
    let out = dir.path().join("o");
    slushsim()
        .args([
            "run",
            "--set",
            "column.layers=5",
            "--set",
            "friction.mu_v0=0.35",
            "--set",
            "run.duration=0.5",
            "--no-figures",
            "-q",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let s = summary(&out);
    assert_eq!(s["scenario"]["column"]["layers"], 5);
    assert_eq!(s["scenario"]["friction"]["mu_v0"], 0.35);
    for (set, needle) in [
        ("friction.mu_v00=1", "mu_v00"),
        ("column.layers=nine", "column.layers"),
        ("sub_block.mass=-1", "sub_block.mass"),
        ("nonsense", "section.key=value"),
    ] {
        slushsim()
            .args(["run", "--set", set, "--out"])
            .arg(dir.path().join("x"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
}

#[test]
fn plot_draws_chosen_columns_of_several_runs_on_one_figure() {
    let dir = tempdir();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (d, mu) in [(&a, "0.32"), (&b, "0.36")] {
        slushsim()
            .args(["run", "--duration", "1", "--no-figures", "-q", "--set"])
            .arg(format!("friction.mu_v0={mu}"))
            .arg("--out")
            .arg(d)
            .assert()
            .success();
    }
    let cmp = dir.path().join("cmp.svg");
    slushsim()
        .arg("plot")
        .arg(&a)
        .arg(&b)
        .args(["--columns", "mu_T", "--out"])
        .arg(&cmp)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&cmp).unwrap();
    assert!(
        svg.contains(&format!("{}: mu_T", a.display())),
        "legend of a"
    );
    assert!(
        svg.contains(&format!("{}: mu_T", b.display())),
        "legend of b"
    );
    slushsim()
        .arg("plot")
        .arg(&a)
        .args(["--columns", "v_9,v_b"])
        .assert()
        .success();
    assert!(a.join("figures/columns_v_9_v_b.png").exists());
    slushsim()
        .arg("plot")
        .arg(&a)
        .args(["--columns", "v_99"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no column `v_99`"));
}

/// A synthetic drum test at 100 Hz over 2 s with a gap of 0.3 s at 1 s.
fn gappy_measurement(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("t,F_z,F_x,omega_T,omega_dr,R_dyn\n");
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        if t > 1.0 && t < 1.3 {
            continue;
        }
        let fx = 4000.0 * 0.2 * t / 2.0;
        text.push_str(&format!(
            "{t},4000,{fx},{},{},0.3\n",
            14.0 / 0.3,
            13.333 / 1.9
        ));
    }
    write(dir, "gap.csv", &text)
}

#[test]
fn driven_runs_never_compare_across_gaps_and_say_what_they_ignore() {
    let dir = tempdir();
    let m = gappy_measurement(dir.path());
    let out = dir.path().join("o");
    slushsim()
        .args(["run", "--no-figures", "-q", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("1 gap(s)"));
    let s = summary(&out);
    let c = &s["measurement"];
    assert_eq!(c["gaps"].as_array().unwrap().len(), 1);
    // the start of a calibration's window, one default everywhere
    assert_eq!(c["compare_from"], 0.01);
    // 2001 samples: 10 of the start-up and 299 inside the gap left out
    assert_eq!(c["excluded_samples"], 10 + 299);
    assert_eq!(c["compared_samples"], 2001 - 309);
    let t = c["max_abs_difference_time"].as_f64().unwrap();
    assert!(t >= 0.01 && !(t > 1.0 && t < 1.3), "{t}");
    assert!(s["warnings"][0].as_str().unwrap().contains("gap"));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let row = csv.lines().find(|l| l.starts_with("1.15,")).unwrap();
    assert!(
        row.ends_with(','),
        "mu_x_measured is empty in the gap: {row}"
    );

    // the scenario's drive and a longer --duration are not silently dropped
    let sc = write(
        dir.path(),
        "s.toml",
        "[drive]\nslip = { kind = \"constant\", value = 0.1 }\n",
    );
    slushsim()
        .arg("run")
        .arg(&sc)
        .args(["--no-figures", "-q", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("s"))
        .assert()
        .success()
        .stderr(predicate::str::contains("[drive] signals of"));
    slushsim()
        .args(["run", "--duration", "5", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("x"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("longer than the measurement"));
    slushsim()
        .args(["run", "--duration", "0.8", "--no-figures", "-q", "--drive"])
        .arg(&m)
        .arg("--out")
        .arg(dir.path().join("short"))
        .assert()
        .success();
    assert_eq!(summary(&dir.path().join("short"))["samples"], 801);
}

#[test]
fn the_drum_radius_of_a_driven_run_is_used() {
    let dir = tempdir();
    let m = gappy_measurement(dir.path());
    let mut v = Vec::new();
    for r in ["1.9", "3.8"] {
        let out = dir.path().join(r);
        slushsim()
            .args([
                "run",
                "--duration",
                "0.1",
                "--no-figures",
                "-q",
                "--drum-radius",
                r,
            ])
            .arg("--drive")
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        let mut l = csv.lines();
        let h: Vec<&str> = l.next().unwrap().split(',').collect();
        let j = h.iter().position(|c| *c == "V_dr").unwrap();
        let row: Vec<&str> = l.next().unwrap().split(',').collect();
        v.push(row[j].parse::<f64>().unwrap());
        assert_eq!(
            summary(&out)["scenario"]["drive"]["drum_radius"],
            r.parse::<f64>().unwrap()
        );
    }
    assert!((v[1] / v[0] - 2.0).abs() < 1e-12, "{v:?}");
}
