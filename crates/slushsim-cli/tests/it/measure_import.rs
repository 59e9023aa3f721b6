//! Measurement files as test rigs write them (issue 7, item 11): `;` and tab
//! delimiters, decimal commas, a duplicated header, and units that look
//! wrong, through the command line.

use predicates::prelude::*;

use crate::{tempdir, write};

use slushsim_testkit::slushsim;

/// `n` rows `dt` apart, F_z and F_x as given, written with `delim` and,
/// with `comma`, decimal commas.
/// Stdout without a warning other than the Magic Formula fit's that
/// `measure analyze` makes (these rig files hold one slip, which no curve
/// fits).
fn no_import_warning() -> impl predicates::Predicate<str> {
    predicate::function(|out: &str| {
        out.lines()
            .all(|l| !l.contains("warning") || l.contains("warning (Magic Formula fit)"))
    })
}

fn rig_file(n: usize, dt: f64, fz: f64, fx: f64, delim: &str, comma: bool) -> String {
    let mut s = ["t", "F_z", "F_x", "omega_T", "omega_dr"].join(delim) + "\n";
    for k in 0..n {
        let row = [k as f64 * dt, fz, fx * k as f64 / n as f64, 44.9, 7.0]
            .map(|v| {
                let v = format!("{v}");
                if comma { v.replace('.', ",") } else { v }
            })
            .join(delim);
        s.push_str(&row);
        s.push('\n');
    }
    s
}

#[test]
fn a_european_semicolon_file_with_decimal_commas_is_read_as_its_decimal_point_twin() {
    let dir = tempdir();
    let eu = write(
        dir.path(),
        "eu.csv",
        &rig_file(200, 1e-3, 4000.5, 1200.0, ";", true),
    );
    let us = write(
        dir.path(),
        "us.csv",
        &rig_file(200, 1e-3, 4000.5, 1200.0, ",", false),
    );
    let run = |f: &std::path::Path, out: &str| {
        slushsim()
            .args(["measure", "analyze"])
            .arg(f)
            .arg("--out")
            .arg(dir.path().join(out))
            .assert()
            .success()
            .stdout(no_import_warning());
        std::fs::read_to_string(dir.path().join(out).join("derived.csv")).unwrap()
    };
    assert_eq!(run(&eu, "eu"), run(&us, "us"));
    // the same with the dialect given, tab-delimited
    let tab = write(
        dir.path(),
        "tab.csv",
        &rig_file(200, 1e-3, 4000.5, 1200.0, "\t", true),
    );
    slushsim()
        .args([
            "measure",
            "analyze",
            "--delimiter",
            "tab",
            "--decimal-comma",
        ])
        .arg(&tab)
        .arg("--out")
        .arg(dir.path().join("tab"))
        .assert()
        .success();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("tab/derived.csv")).unwrap(),
        run(&us, "us")
    );
}

#[test]
fn a_duplicated_header_and_a_wrong_delimiter_are_errors_naming_the_option() {
    let dir = tempdir();
    let f = write(
        dir.path(),
        "dup.csv",
        "t,F_z,F_x,omega_T,omega_dr,F_x\n0,4000,0,44,7,1\n0.001,4000,0,44,7,1\n",
    );
    let out = dir.path().join("o");
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "dup.csv, line 1: column `F_x` appears twice in the header (columns 3 and 6)",
        ));
    assert!(!out.exists());
    let f = write(
        dir.path(),
        "semi.csv",
        &rig_file(5, 1e-3, 4000.0, 10.0, ";", false),
    );
    slushsim()
        .args(["measure", "fit", "--delimiter", ","])
        .arg(&f)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--delimiter ';'"));
    slushsim()
        .args(["measure", "analyze", "--delimiter", "|"])
        .arg(&f)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("must be `,`, `;` or `tab`"));
}

/// A comma in a text column makes the detection read decimal commas; the
/// error's hint names the flag that turns them off, and that flag reads
/// the file.
#[test]
fn a_detected_decimal_comma_is_turned_off_by_the_flag_its_hint_names() {
    let dir = tempdir();
    let mut text = String::from("t;F_z;F_x;omega_T;omega_dr;note\n");
    for k in 0..50 {
        let note = if k == 0 { "new tire, warm" } else { "" };
        text.push_str(&format!("{};4000;1200;44.4;7.0;{note}\n", k as f64 * 1e-3));
    }
    let f = write(dir.path(), "note.csv", &text);
    let out = dir.path().join("o");
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "line 2, column `omega_T`: `44.4` is not a number (the file is read with decimal commas, detected from its first rows; give --decimal-comma=false for decimal points)",
        ));
    slushsim()
        .args(["measure", "analyze", "--decimal-comma=false"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("50 samples"));
}

#[test]
fn implausible_units_are_warned_about_in_the_output_and_measurement_json() {
    let dir = tempdir();
    // time stamps in ms read as s: 1999 samples 1 "s" apart
    let f = write(
        dir.path(),
        "ms.csv",
        &rig_file(1999, 1.0, 4000.0, 1200.0, ",", false),
    );
    let out = dir.path().join("o");
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(
            predicate::str::contains("warning: sampling at 1.000e0 Hz over 1.9980e3 s").and(
                predicate::str::contains("if the time stamps are milliseconds, give --unit t=ms\n"),
            ),
        );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("measurement.json")).unwrap())
            .unwrap();
    let w = j["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    // the file holds the library's words: the setting as a scenario spells it
    let w0 = w[0].as_str().unwrap();
    assert!(
        w0.contains("give units = { t = \"ms\" } in [measurement]") && !w0.contains("--"),
        "{w0}"
    );
    // with the unit given, no warning
    slushsim()
        .args(["measure", "analyze", "--unit", "t=ms"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(no_import_warning());
    // kN read as N, driving a run: the warning reaches stderr
    let f = write(
        dir.path(),
        "kn.csv",
        &rig_file(11, 1e-3, 4.0, 1.2, ",", false),
    );
    slushsim()
        .args(["run", "--no-figures", "--drive"])
        .arg(&f)
        .arg("--out")
        .arg(dir.path().join("r"))
        .assert()
        .stderr(
            predicate::str::contains("warning: ")
                .and(predicate::str::contains("kn.csv"))
                .and(predicate::str::contains("--unit F_z=kN")),
        );
}

#[test]
fn a_fit_to_data_that_never_reach_the_peak_warns_in_the_output_on_stderr_and_in_fit_json() {
    let dir = tempdir();
    // the synthetic test's first 2 s: slip up to 0.043, the peak is at 0.10
    let text: String = slushsim::measure::synth::generate(&Default::default())
        .to_csv()
        .lines()
        .take(2006)
        .map(|l| format!("{l}\n"))
        .collect();
    let f = write(dir.path(), "early.csv", &text);
    let out = dir.path().join("fit");
    slushsim()
        .args(["measure", "fit"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(
            predicate::str::contains("warning: D = ")
                .and(predicate::str::contains("the data never reach the peak")),
        )
        .stderr(predicate::str::contains(
            "slushsim: warning: the fit is not determined: D = ",
        ));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let kinds: Vec<&str> = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert!(
        kinds.contains(&"undetermined") && kinds.contains(&"peak_outside_data"),
        "{kinds:?}"
    );
    // the whole test reaches the peak: no warning
    let full = write(
        dir.path(),
        "full.csv",
        &slushsim::measure::synth::generate(&Default::default()).to_csv(),
    );
    slushsim()
        .args(["measure", "fit"])
        .arg(&full)
        .assert()
        .success()
        .stdout(predicate::str::contains("warning").not())
        .stderr(predicate::str::is_empty());
}

/// A drum test whose μ_x has a breakaway the Magic Formula cannot follow
/// (a rise to 0.33 at S_x = 0.15, a fall within ΔS ≈ 0.02 to 0.26, and
/// ±0.002 of deterministic scatter): `measure analyze` says the fit is poor,
/// records it in measurement.json and marks longitudinal.tir; the same file
/// read back is an MF 6.1 file with the fitted PDX1.
#[test]
fn a_poor_magic_formula_fit_is_warned_about_recorded_and_marks_the_tir_file() {
    let dir = tempdir();
    let mut s = String::from("t,F_z,F_x,omega_T,omega_dr\n");
    let n = 3000;
    for k in 0..n {
        let slip = 0.3 * k as f64 / n as f64;
        let mu = if slip < 0.15 {
            0.33 * (slip / 0.15).powf(0.7)
        } else {
            0.26 + 0.07 * (-(slip - 0.15) / 0.02).exp()
        };
        // scatter: a hash of k in [-1, 1]
        let h = ((k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11) as f64 / (1u64 << 53) as f64;
        let fx = 4000.0 * (mu + 0.004 * (h - 0.5));
        let v_dr = 13.3;
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            k as f64 * 1e-3,
            4000.0,
            fx,
            v_dr * (1.0 + slip) / 0.30,
            v_dr / 1.9
        ));
    }
    let f = write(dir.path(), "poor.csv", &s);
    let out = dir.path().join("o");
    slushsim()
        .args(["measure", "analyze"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(
            predicate::str::contains("warning (Magic Formula fit): poor fit")
                .and(predicate::str::contains("the residuals have structure"))
                .and(predicate::str::contains("the fit misses the peak"))
                .and(predicate::str::contains("(marked DO NOT USE AS IS)")),
        )
        .stderr(predicate::str::contains(
            "slushsim: warning: the fit does not represent the data: poor fit",
        ));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("measurement.json")).unwrap())
            .unwrap();
    let kinds: Vec<&str> = j["magic_formula"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["poor_fit", "structured_residuals", "peak_missed"]);
    let tir = std::fs::read_to_string(out.join("longitudinal.tir")).unwrap();
    assert!(tir.starts_with("$ *** DO NOT USE AS IS"), "{tir}");
    let t = slushsim::tire::read_tir(&tir, "longitudinal.tir").unwrap();
    assert!(t.do_not_use);
    let d = j["magic_formula"]["coefficients"]["d"].as_f64().unwrap();
    assert_eq!(t.tire.coefficients.PDX1, d);
    assert_eq!(t.tire.fnomin, 4000.0);
}
