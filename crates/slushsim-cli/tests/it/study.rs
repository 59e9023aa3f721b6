//! `slushsim study`: results independent of threads and shards, restart
//! after a real kill, merge checks, failures as rows, kept outputs, errors
//! before anything runs, the report of a study directory.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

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

/// A small Sobol' study: 8 base samples of 2 parameters = 32 runs of 2 s.
const SOBOL: &str = r#"
[run]
duration = 2.0
output_interval = 0.02
[design]
kind = "sobol"
n = 8
seed = 3
[analysis]
bootstrap = 50
[[parameter]]
key = "drive.drum_speed"
from = 8.0
to = 20.0
[[parameter]]
key = "friction.mu_v0"
distribution = "normal"
mean = 0.32
sd = 0.03
"#;

/// runs.csv without the wall-time column (the one measured, not computed).
fn rows_without_wall(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head = rd.headers().unwrap().clone();
    let w = head.iter().position(|h| h == "wall_s").unwrap();
    let mut out = String::new();
    for r in std::iter::once(Ok(head)).chain(rd.records()) {
        let r = r.unwrap();
        let f: Vec<&str> = r
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != w)
            .map(|x| x.1)
            .collect();
        out.push_str(&f.join("|"));
        out.push('\n');
    }
    out
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let dir = tempdir();
    let plan = write(dir.path(), "plan.toml", SOBOL);
    let run = |out: &str, extra: &[&str]| {
        slushsim()
            .arg("study")
            .arg(&plan)
            .args(["--no-figures", "-q", "--out"])
            .arg(dir.path().join(out))
            .args(extra)
            .assert()
            .success();
    };
    run("one", &["--threads", "1"]);
    run("two", &["--threads", "2"]);
    // three shards, each told its shard a different way
    let sh = dir.path().join("sharded");
    run("sharded", &["--shard", "0/3"]);
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["-q", "--out"])
        .arg(&sh)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .assert()
        .success();
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["-q", "--shard-count", "3", "--out"])
        .arg(&sh)
        .env("JOB_COMPLETION_INDEX", "2")
        .assert()
        .success();
    for k in 0..3 {
        assert!(sh.join(format!("shards/{k}-of-3.csv")).exists());
    }
    slushsim()
        .args(["study", "merge", "--no-figures"])
        .arg(&sh)
        .assert()
        .success()
        .stdout(predicate::str::contains("3 shards, 32 design points"));
    let one = rows_without_wall(&dir.path().join("one"));
    assert_eq!(one.lines().count(), 33);
    assert!(one.lines().skip(1).all(|l| l.ends_with("|ok|")), "{one}");
    assert_eq!(one, rows_without_wall(&dir.path().join("two")));
    assert_eq!(one, rows_without_wall(&sh));
    let s1 = std::fs::read_to_string(dir.path().join("one/sensitivity.csv")).unwrap();
    assert_eq!(
        s1,
        std::fs::read_to_string(sh.join("sensitivity.csv")).unwrap()
    );
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sh.join("study.json")).unwrap()).unwrap();
    assert_eq!(info["points"], 32);
    assert_eq!(info["ok"], 32);
    assert_eq!(info["shards"], 3);
}

#[test]
fn merge_names_the_missing_points_and_their_shard() {
    let dir = tempdir();
    let plan = write(dir.path(), "plan.toml", SOBOL);
    let out = dir.path().join("out");
    for k in ["0/4", "1/4", "3/4"] {
        slushsim()
            .arg("study")
            .arg(&plan)
            .args(["-q", "--shard", k, "--out"])
            .arg(&out)
            .assert()
            .success();
    }
    slushsim()
        .args(["study", "merge"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "8 of 32 design points are missing: shard 2/4: 2, 6, 10, 14, 18, 22, 26, 30",
        ));
    assert!(!out.join("runs.csv").exists());
}

#[test]
fn a_killed_study_resumes_without_losing_or_repeating_a_point() {
    let dir = tempdir();
    let plan = write(
        dir.path(),
        "plan.toml",
        r#"
[run]
duration = 2.0
output_interval = 0.02
[design]
kind = "lhs"
n = 400
seed = 9
[[parameter]]
key = "column.height_initial"
distribution = "uniform"
low = 0.02
high = 0.06
"#,
    );
    let out = dir.path().join("out");
    let runs = out.join("runs.csv");
    let bin = assert_cmd::cargo::cargo_bin("slushsim");
    let mut child = std::process::Command::new(&bin)
        .arg("study")
        .arg(&plan)
        .args(["--threads", "1", "-q", "--no-figures", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let rows = loop {
        let n = std::fs::read_to_string(&runs).map_or(0, |t| t.lines().count());
        if n > 20 {
            break n;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the study never wrote rows"
        );
        std::thread::sleep(Duration::from_millis(2));
    };
    let pid = child.id();
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    // the killed writer's lock is still there, naming it
    let lock = std::fs::read_to_string(out.join("runs.csv.lock")).unwrap();
    assert!(lock.contains(&format!("\"pid\":{pid}")), "{lock}");
    let before = std::fs::read_to_string(&runs).unwrap();
    let done = before.lines().count() - 1;
    assert!(
        rows <= done + 1 && done < 400,
        "killed after {done} of 400 runs"
    );
    // a torn write: a row cut off in the middle
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&runs)
        .unwrap();
    std::io::Write::write_all(&mut f, b"399,0.03").unwrap();
    drop(f);
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["--threads", "2", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(format!(
            "resumed: {done} already done"
        )))
        .stdout(predicate::str::contains(
            "dropped an incomplete last line (8 bytes)",
        ))
        .stdout(predicate::str::contains(format!("ran {}", 400 - done)))
        .stdout(predicate::str::contains(format!(
            "removed the stale lock of pid {pid} on host "
        )));
    assert!(!out.join("runs.csv.lock").exists());
    let after = rows_without_wall(&out);
    let idx: Vec<usize> = after
        .lines()
        .skip(1)
        .map(|l| l.split('|').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(idx, (0..400).collect::<Vec<_>>());
    // the rows are those of an uninterrupted study
    let clean = dir.path().join("clean");
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["-q", "--no-figures", "--out"])
        .arg(&clean)
        .assert()
        .success();
    assert_eq!(after, rows_without_wall(&clean));
}

#[test]
fn failed_runs_are_rows_and_chosen_runs_keep_their_outputs() {
    let dir = tempdir();
    let plan = write(
        dir.path(),
        "plan.toml",
        r#"
keep = [2]
[run]
duration = 1.0
output_interval = 0.01
[design]
kind = "grid"
[[parameter]]
key = "sub_block.mass"
values = [0.00088, -0.001, 0.001]
[[parameter]]
key = "layer_damping.reference"
values = ["ground", "drum"]
"#,
    );
    let out = dir.path().join("out");
    slushsim()
        .arg("study")
        .arg(&plan)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("4 ok, 2 failed"))
        .stdout(predicate::str::contains("run 2 invalid"))
        .stdout(predicate::str::contains("drew 5 figures"));
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let row2 = text.lines().nth(3).unwrap();
    assert!(row2.starts_with("2,-0.001,ground,,"), "{row2}");
    assert!(
        row2.contains("invalid") && row2.contains("sub_block.mass"),
        "{row2}"
    );
    assert!(
        text.lines()
            .nth(2)
            .unwrap()
            .starts_with("1,0.00088,drum,0.2")
    );
    assert!(!out.join("runs/2").exists() && !out.join("runs/0").exists());
    let kept = dir.path().join("k");
    let plan2 = write(
        dir.path(),
        "keep.toml",
        &std::fs::read_to_string(&plan)
            .unwrap()
            .replace("keep = [2]", "keep = [1]"),
    );
    slushsim()
        .arg("study")
        .arg(&plan2)
        .args(["-q", "--no-figures", "--out"])
        .arg(&kept)
        .assert()
        .success();
    let ts = std::fs::read_to_string(kept.join("runs/1/timeseries.csv")).unwrap();
    assert_eq!(ts.lines().count(), 102);
    assert!(kept.join("runs/1/summary.json").exists() && !kept.join("runs/0").exists());
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(info["failed"], 2);
    assert_eq!(info["failures"][0]["index"], 2);
    assert_eq!(info["failures"][0]["status"], "invalid");
    // the heat map of the two-parameter grid, and the report
    assert!(
        out.join("figures/heatmap_peak_force_coefficient.png")
            .exists()
    );
    assert!(
        out.join("figures/heatmap_peak_force_coefficient.svg")
            .exists()
    );
    // the slip is a ramp in time: peak_slip is peak_time up to a linear
    // map, so its figures (the same picture) are left out, and said so
    assert!(out.join("figures/scatter_peak_time.png").exists());
    assert!(!out.join("figures/scatter_peak_slip.png").exists());
    slushsim()
        .arg("report")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("(study)"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("slushsim study report") && html.contains("Failures (2)"));
    assert!(html.contains("data:image/png;base64,") && html.contains("sub_block.mass"));
    assert!(
        html.contains("peak_slip is an affine function of peak_time over these runs"),
        "the report says why peak_slip has no figure"
    );
}

#[test]
fn a_different_plan_in_the_same_directory_is_refused() {
    let dir = tempdir();
    let plan = write(dir.path(), "plan.toml", SOBOL);
    let out = dir.path().join("out");
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["-q", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success();
    let other = write(
        dir.path(),
        "other.toml",
        &SOBOL.replace("seed = 3", "seed = 4"),
    );
    slushsim()
        .arg("study")
        .arg(&other)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("holds another study"));
}

#[test]
fn bad_study_files_fail_before_anything_runs() {
    let dir = tempdir();
    let cases: [(&str, &[&str]); 7] = [
        (
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"column.hieght_initial\"\nvalues = [0.03]\n",
            &["column.hieght_initial", "height_initial"],
        ),
        (
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"drive.drum_speed\"\nfrom = 20.0\nto = 8.0\nsteps = 3\n",
            &["drive.drum_speed", "wrong order"],
        ),
        (
            "[design]\nkind = \"grid\"\n[[parameter]]\nkey = \"drive.drum_speed\"\nfrom = 8.0\nto = 8.0\nsteps = 3\n",
            &["drive.drum_speed", "empty range"],
        ),
        (
            "[design]\nkind = \"lhs\"\nn = 4\n[[parameter]]\nkey = \"friction.mu_v0\"\ndistribution = \"uniform\"\nlow = 0.4\nhigh = 0.3\n",
            &["friction.mu_v0", "low = 0.4 must be < high = 0.3"],
        ),
        (
            "[design]\nkind = \"sobol\"\n[[parameter]]\nkey = \"friction.mu_v0\"\nfrom = 0.2\nto = 0.4\n",
            &["design.n", "need n"],
        ),
        (
            "[design]\nkind = \"grid\"\nseeds = 1\n",
            &["seeds", "unknown field"],
        ),
        (
            "[design]\nkind = \"grid\"\n[frction]\nmu_v0 = 0.3\n",
            &["frction", "friction"],
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let plan = write(dir.path(), &format!("bad{k}.toml"), text);
        let out = dir.path().join(format!("out{k}"));
        let mut a = slushsim()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        for w in *want {
            a = a.stderr(predicate::str::contains(*w));
        }
        assert!(!out.exists(), "case {k} created {}", out.display());
    }
    let ok = write(dir.path(), "ok.toml", SOBOL);
    slushsim()
        .arg("study")
        .arg(&ok)
        .args(["--shard", "4/4", "--out"])
        .arg(dir.path().join("o"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`4/4` is not K/N"));
    assert!(!dir.path().join("o").exists());
}

#[test]
fn the_template_is_a_valid_study() {
    let dir = tempdir();
    let out = slushsim().args(["study", "template"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let plan = slushsim::study::parse_study(&text, "template", dir.path()).unwrap();
    let plan = slushsim::study::Plan::new(&plan).unwrap();
    assert_eq!(plan.len(), 64 * 6);
    assert_eq!(plan.parameters.len(), 4);
}

/// A study of 400 runs of 2 s on one thread (several seconds), started in
/// the background; returns the child once it has written rows.
fn start_long_study(plan: &Path, out: &Path, stdout: Stdio) -> std::process::Child {
    let bin = assert_cmd::cargo::cargo_bin("slushsim");
    let child = std::process::Command::new(&bin)
        .arg("study")
        .arg(plan)
        .args(["--threads", "1", "--no-figures", "--out"])
        .arg(out)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while std::fs::read_to_string(out.join("runs.csv")).map_or(0, |t| t.lines().count()) < 5 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the study never wrote rows"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

const LONG: &str = r#"
[run]
duration = 2.0
output_interval = 0.02
[design]
kind = "lhs"
n = 400
seed = 9
[[parameter]]
key = "column.height_initial"
distribution = "uniform"
low = 0.02
high = 0.06
"#;

#[test]
fn a_second_writer_of_the_same_directory_is_refused_with_the_holder_named() {
    let dir = tempdir();
    let plan = write(dir.path(), "plan.toml", LONG);
    let out = dir.path().join("out");
    let mut first = start_long_study(&plan, &out, Stdio::null());
    let pid = first.id();
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["--no-figures", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "runs.csv is being written by another process",
        ))
        .stderr(predicate::str::contains(format!("pid {pid} on host ")))
        .stderr(predicate::str::contains("started 20"))
        .stderr(predicate::str::contains("still running"));
    first.kill().unwrap();
    first.wait().unwrap();
}

#[test]
fn an_interrupted_study_without_a_terminal_says_what_it_kept_and_resumes() {
    let dir = tempdir();
    let plan = write(dir.path(), "plan.toml", LONG);
    let out = dir.path().join("out");
    let mut child = start_long_study(&plan, &out, Stdio::piped());
    // SAFETY: a signal to our own child
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) },
        0
    );
    let status = child.wait().unwrap();
    let (mut o, mut e) = (String::new(), String::new());
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut o).unwrap();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut e).unwrap();
    assert_eq!(status.code(), Some(130), "{e}");
    // the start line, though standard output is no terminal
    assert!(o.starts_with("slushsim study: "), "{o}");
    assert!(o.contains("(400 design points) into"), "{o}");
    let kept = std::fs::read_to_string(out.join("runs.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(
        e.contains(&format!(
            "interrupted: {kept} of 400 design points are done and kept in"
        )) && e.contains("runs.csv; run the same study again to resume"),
        "{e}"
    );
    assert!(!out.join("runs.csv.lock").exists(), "the lock is released");
    slushsim()
        .arg("study")
        .arg(&plan)
        .args(["--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(format!(
            "resumed: {kept} already done"
        )));
}
