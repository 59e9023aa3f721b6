//! The planar model from the command line (docs/model.md §18): a slip
//! angle in the scenario, the lateral columns, summary, figures and report
//! of a continuous run and of a rolling sweep, a measured slip angle, the
//! keys documented by `slushsim scenario`, and bad input.

use predicates::prelude::*;

use crate::{summary, tempdir, write};

use slushsim_testkit::slushsim;

#[test]
fn a_slip_angle_run_writes_the_lateral_columns_summary_figures_and_report() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "c.toml",
        "[run]\nduration = 3.0\noutput_interval = 0.01\n[drive]\nslip = { kind = \"constant\", value = 0.0 }\n\
         slip_angle = { kind = \"ramp\", from = 0.0, to = 6.0 }\n[sub_block]\nlateral_stiffness = 15000.0\n",
    );
    let out = dir.path().join("res");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("peak mu_y = F_y/F_n = -0."))
        .stdout(predicate::str::contains(
            "cornering stiffness at alpha -> 0: dmu_y/dalpha = -",
        ));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let tail: Vec<&str> = header[header.len() - 16..].to_vec();
    assert_eq!(tail[0], "alpha");
    assert_eq!(
        &tail[10..],
        ["v_b_y", "F_y", "mu_y", "dv_y", "deflection_y", "q_b_y"]
    );
    let s = summary(&out);
    let lat = &s["lateral"];
    assert!(lat["peak_mu_y"].as_f64().unwrap() < -0.05, "{lat}");
    assert!(lat["cornering_stiffness"].as_f64().unwrap() < 0.0);
    // the resolved scenario records the lateral block and the slip angle
    assert_eq!(s["scenario"]["sub_block"]["lateral_stiffness"], 15000.0);
    assert_eq!(s["scenario"]["sub_block"]["lateral_damping"], 2.0);
    assert_eq!(s["scenario"]["drive"]["slip_angle"]["t_end"], 3.0);
    for f in ["planar_mu_y", "planar_friction_ellipse"] {
        assert!(out.join("figures").join(format!("{f}.svg")).exists(), "{f}");
    }
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Slip angle and combined slip") && html.contains("cornering stiffness"));
    // the recorded scenario re-runs to the same lateral summary
    let again = dir.path().join("again");
    let rec = write(
        dir.path(),
        "rec.toml",
        &toml::to_string(
            &serde_json::from_value::<slushsim::scenario::Scenario>(s["scenario"].clone()).unwrap(),
        )
        .unwrap(),
    );
    slushsim()
        .arg("run")
        .arg(&rec)
        .arg("--out")
        .arg(&again)
        .arg("-q")
        .arg("--no-figures")
        .assert()
        .success();
    assert_eq!(summary(&again)["lateral"], s["lateral"]);
}

#[test]
fn a_rolling_slip_angle_sweep_writes_mu_bar_y_moment_and_trail() {
    let dir = tempdir();
    let sc = write(
        dir.path(),
        "r.toml",
        "[run]\nduration = 1.5\n[column]\nheight_final = 0.04\n[drive]\nslip = { kind = \"constant\", value = 0.0 }\n\
         slip_angle = { kind = \"ramp\", from = -6.0, to = 6.0 }\n[contact]\nmode = \"rolling\"\n",
    );
    let out = dir.path().join("res");
    slushsim()
        .arg("run")
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("peak mu_bar_y = "))
        .stdout(predicate::str::contains("pneumatic trail"))
        // a sweep at constant slip determines no mu_bar(S_x) curve
        .stdout(predicate::str::contains(
            "Magic Formula fit of mu_bar failed",
        ));
    let csv = std::fs::read_to_string(out.join("passages.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[header.len() - 4..],
        ["alpha", "mu_bar_y", "M_z_bar", "trail"]
    );
    let k = header.iter().position(|h| *h == "mu_bar_y").unwrap();
    let a = header.iter().position(|h| *h == "alpha").unwrap();
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        if v[a] > 0.5 {
            assert!(v[k] < 0.0, "alpha {} mu_bar_y {}", v[a], v[k]);
        }
    }
    let p0 = std::fs::read_to_string(out.join("passage_0.csv")).unwrap();
    let h0 = p0.lines().next().unwrap();
    assert!(h0.ends_with("v_b_y,deflection_y,x_p,M_z"), "{h0}");
    let s = summary(&out);
    assert!(s["lateral"]["cornering_stiffness"].as_f64().unwrap() < 0.0);
    for f in [
        "rolling_mu_y_alpha",
        "rolling_friction_ellipse",
        "rolling_trail_alpha",
    ] {
        assert!(out.join("figures").join(format!("{f}.png")).exists(), "{f}");
    }
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("pneumatic trail"));
}

#[test]
fn a_measured_slip_angle_drives_the_planar_model() {
    let dir = tempdir();
    let mut csv = String::from("time,F_z,F_x,V_T,V_dr,angle,F_y\n");
    for k in 0..=100 {
        let t = k as f64 * 0.01;
        csv.push_str(&format!(
            "{t},4000,400,13.0,13.0,{},{}\n",
            3.0 * t,
            -200.0 * t
        ));
    }
    let m = write(dir.path(), "m.csv", &csv);
    let out = dir.path().join("res");
    slushsim()
        .args(["run", "--drive"])
        .arg(&m)
        .args(["--column", "t=time", "--column", "alpha=angle", "--out"])
        .arg(&out)
        .args(["--no-figures", "-q"])
        .assert()
        .success();
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = ts.lines().next().unwrap().split(',').collect();
    let a = header.iter().position(|h| *h == "alpha").unwrap();
    let last: Vec<&str> = ts.lines().last().unwrap().split(',').collect();
    assert!((last[a].parse::<f64>().unwrap() - 3.0).abs() < 1e-9);
}

#[test]
fn the_planar_keys_are_documented_and_bad_values_named() {
    slushsim()
        .arg("scenario")
        .assert()
        .success()
        .stdout(predicate::str::contains("slip_angle = {"))
        .stdout(predicate::str::contains("alpha [deg]"))
        .stdout(predicate::str::contains(
            "lateral_stiffness = 19000.0  # k_y [N/m]",
        ))
        .stdout(predicate::str::contains("lateral_damping = 2.0"))
        .stdout(predicate::str::contains("planar = false"));
    let dir = tempdir();
    for (text, key) in [
        (
            "[drive]\nslip_angle = { kind = \"constant\", value = 120.0 }\n",
            "drive.slip_angle",
        ),
        (
            "[sub_block]\nlateral_stiffness = -5.0\n",
            "sub_block.lateral_stiffness",
        ),
    ] {
        let sc = write(dir.path(), "bad.toml", text);
        slushsim()
            .arg("run")
            .arg(&sc)
            .arg("--out")
            .arg(dir.path().join("x"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(key));
    }
    // --set takes a bare number for the slip angle signal
    let out = dir.path().join("set");
    slushsim()
        .args([
            "run",
            "--duration",
            "0.2",
            "--set",
            "drive.slip_angle=3",
            "--no-figures",
            "-q",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    assert!(summary(&out)["lateral"]["peak_mu_y"].as_f64().unwrap() < 0.0);
}
