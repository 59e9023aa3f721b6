//! `slushsim tire-test`: a small matrix writes tire.tir, tire_test.csv,
//! figures and the report; `--compare` draws a second tire; bad input
//! (no condition, a load ≤ 0, a slip angle beyond ±60°, a file that is not
//! MF 6.1) is a clear error and writes nothing; a Slurm array shard and
//! `--merge` give the single run's files.

use assert_cmd::Command;
use predicates::prelude::*;

use crate::{tempdir, write};

fn slushsim() -> Command {
    let mut c = Command::cargo_bin("slushsim").unwrap();
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c
}

const SMALL: &str = "[tire_test]\nloads = [0.75, 1.0]\n\
    kappa = [-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2]\n\
    alpha = [-8.0, -4.0, -2.0, 2.0, 4.0, 8.0]\n\
    combined_alpha = [4.0]\ncombined_kappa = [-0.2, -0.1, -0.05, 0.05, 0.1, 0.2]\n";

#[test]
fn a_small_matrix_writes_the_tire_file_the_table_and_the_figures() {
    let d = tempdir();
    let sc = write(d.path(), "t.toml", SMALL);
    let out = d.path().join("tt");
    slushsim()
        .args(["tire-test"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("38 conditions"))
        .stdout(predicate::str::contains("MF 6.1:"))
        .stdout(predicate::str::contains("wrote tire.tir, tire_test.csv"));
    let tir = std::fs::read_to_string(out.join("tire.tir")).unwrap();
    assert!(tir.contains("FITTYP                   = 61"), "{tir}");
    assert!(tir.contains("of the scenario "), "{tir}");
    let csv = std::fs::read_to_string(out.join("tire_test.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(
        head.starts_with("index,sweep,load_factor,F_z,kappa,alpha_deg,mu_bar_x,mu_bar_y,M_z_bar"),
        "{head}"
    );
    assert!(head.contains(",steady,"), "{head}");
    assert_eq!(csv.lines().count(), 39);
    for f in [
        "tire_fx_kappa",
        "tire_fy_alpha",
        "tire_mz_alpha",
        "tire_friction_ellipse",
    ] {
        assert!(out.join(format!("figures/{f}.png")).is_file(), "{f}");
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("virtual tire test") && report.contains("MF 6.1 fit"));
    // --compare: the test's own file again (the same directory resumes: no
    // condition runs again)
    let copy = d.path().join("copy.tir");
    std::fs::copy(out.join("tire.tir"), &copy).unwrap();
    slushsim()
        .args(["tire-test"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .arg("--compare")
        .arg(&copy)
        .assert()
        .success();
    let svg = std::fs::read_to_string(out.join("figures/tire_fx_kappa.svg")).unwrap();
    assert!(
        svg.contains("copy.tir"),
        "the compared tire is in the legend"
    );
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let d = tempdir();
    let not_mf61 = write(
        d.path(),
        "mf62.tir",
        "[MODEL]\nFITTYP = 62\n[UNITS]\nLENGTH = 'meter'\n",
    );
    for (toml, extra, want) in [
        (
            "[tire_test]\nkappa = []\nalpha = []\ncombined_alpha = []\n",
            None,
            "tire_test.kappa = []: must be a matrix with at least one condition",
        ),
        (
            "[tire_test]\nloads = [1.0, 0.0]\n",
            None,
            "tire_test.loads = [.., 0, ..]: must be finite load factors > 0",
        ),
        (
            "[tire_test]\nalpha = [4.0, 65.0]\n",
            None,
            "tire_test.alpha = [.., 65, ..]: must be finite slip angles within ±60 (deg)",
        ),
        (
            "[tire_test]\nloads = [1.0]\nkappa = [0.0]\n",
            Some(&not_mf61),
            "FITTYP = 62",
        ),
        ("[tire_test]\nslip = [0.1]\n", None, "unknown field `slip`"),
    ] {
        let sc = write(d.path(), "bad.toml", toml);
        let out = d.path().join("o");
        let mut c = slushsim();
        c.args(["tire-test"]).arg(&sc).arg("--out").arg(&out);
        if let Some(p) = extra {
            c.arg("--compare").arg(p);
        }
        c.assert().code(2).stderr(predicate::str::contains(want));
        assert!(!out.exists(), "{want}: nothing written");
    }
}

#[test]
fn a_slurm_array_shard_and_the_merge_give_the_single_runs_files() {
    let d = tempdir();
    let sc = write(d.path(), "t.toml", SMALL);
    let one = d.path().join("one");
    slushsim()
        .args(["tire-test", "-q"])
        .arg(&sc)
        .arg("--out")
        .arg(&one)
        .arg("--no-figures")
        .assert()
        .success();
    let sharded = d.path().join("sharded");
    for k in ["1", "2", "3"] {
        slushsim()
            .args(["tire-test"])
            .arg(&sc)
            .arg("--out")
            .arg(&sharded)
            .arg("--no-figures")
            .env("SLURM_ARRAY_TASK_ID", k)
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .assert()
            .success()
            .stdout(predicate::str::contains("--merge"));
    }
    assert!(sharded.join("shards/2-of-3.csv").is_file());
    assert!(!sharded.join("tire.tir").exists());
    slushsim()
        .args(["tire-test", "-q"])
        .arg(&sc)
        .arg("--out")
        .arg(&sharded)
        .arg("--merge")
        .arg("--no-figures")
        .assert()
        .success();
    for f in ["tire_test.csv", "tire.tir"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(sharded.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// Each warning is printed once, and the file's header carries each once:
/// the guide's small matrix, whose combined F_x group meets a singular
/// direction among its core coefficients in several rounds of its fit
/// (it was printed once per round).
#[test]
fn each_warning_is_printed_once() {
    let d = tempdir();
    let sc = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/tire_test/quick.toml");
    let out = d.path().join("tt");
    let a = slushsim()
        .args(["tire-test"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .arg("--no-figures")
        .assert()
        .success();
    let stderr = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("slushsim: warning: "))
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("combined slip, F_x: the points do not determine the shape")),
        "the case of the duplicate is not met: {stderr}"
    );
    for w in &warnings {
        let n = warnings.iter().filter(|v| *v == w).count();
        assert_eq!(n, 1, "{w} printed {n} times:\n{stderr}");
    }
    let tir = std::fs::read_to_string(out.join("tire.tir")).unwrap();
    let marked: Vec<&str> = tir.lines().filter(|l| l.starts_with("$ ***   ")).collect();
    assert_eq!(marked.len(), warnings.len(), "{tir}");
    for m in &marked {
        assert_eq!(
            marked.iter().filter(|v| *v == m).count(),
            1,
            "{m} in\n{tir}"
        );
    }
}
