//! The convergence study in N (docs/model.md §15): first order with the
//! consistent column, no convergence with the paper's, and the command's
//! files and messages.

use assert_cmd::Command;
use predicates::prelude::*;

use slushsim::convergence::{Metric, study};
use slushsim::model::Formulation;
use slushsim::scenario::Scenario;

use crate::{tempdir, write};

fn coarse(f: Formulation) -> Scenario {
    let mut s = Scenario::default();
    s.column.formulation = f;
    // the peak time is refined between samples, so 10 ms output suffices
    s.run.output_interval = 1e-2;
    s
}

#[test]
fn consistent_column_converges_at_first_order() {
    let r = study(&coarse(Formulation::Consistent), "test", &[9, 18, 36]).unwrap();
    assert!(r.converges, "{}", r.verdict);
    for m in [Metric::PeakTime, Metric::FrictionHeat] {
        let s = r.metrics.iter().find(|s| s.metric == m).unwrap();
        let p = s.order.unwrap();
        assert!((0.8..2.2).contains(&p), "{m:?}: order {p} ({:?})", s.values);
        assert!(s.own_error.unwrap() > 0.0);
    }
}

#[test]
fn paper_column_does_not_converge_and_the_command_says_so() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "s.toml",
        "[run]\noutput_interval = 0.01\n[column]\nformulation = \"paper\"\n",
    );
    let out = dir.path().join("conv");
    Command::cargo_bin("slushsim")
        .unwrap()
        .arg("convergence")
        .arg(&sc)
        .args(["--layers", "9,18,36", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("do not converge"))
        .stdout(predicate::str::contains("peak_time"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("convergence.json")).unwrap())
            .unwrap();
    assert_eq!(json["converges"], false);
    let csv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    assert!(csv.starts_with("metric,unit,N=9,N=18,N=36,observed_order"));
    assert_eq!(csv.lines().count(), 8);
    for f in ["convergence_peak_time", "convergence_heat_profile"] {
        for ext in ["png", "svg"] {
            assert!(out.join("figures").join(format!("{f}.{ext}")).exists());
        }
    }
}

#[test]
fn bad_layer_lists_and_values_are_clear_errors() {
    let dir = tempdir();
    let out = dir.path().join("conv");
    for (layers, msg) in [
        ("36,18,9", "strictly increasing"),
        ("9,18", "at least three"),
    ] {
        Command::cargo_bin("slushsim")
            .unwrap()
            .args(["convergence", "--layers", layers, "--out"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(msg));
    }
    for (set, key) in [
        ("layer_damping.per_height=-1.0", "layer_damping.per_height"),
        ("thermal.ice_fraction=1.5", "thermal.ice_fraction"),
        (
            "thermal.water_heat_capacity=-4186.0",
            "thermal.water_heat_capacity",
        ),
        ("column.formulation=fine", "formulation"),
    ] {
        Command::cargo_bin("slushsim")
            .unwrap()
            .args(["convergence", "--layers", "9,18,36", "--set", set, "--out"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(key));
    }
    assert!(!out.exists(), "nothing is written on an error");
}
