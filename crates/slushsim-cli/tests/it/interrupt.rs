//! A real SIGINT or SIGTERM sent to a real `slushsim run` leaves its output
//! directory as it was before the run (issue 7, item 8).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::tempdir;

fn partials(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".partial")
        })
        .count()
}

fn interrupt_with(signal: libc::c_int) {
    let dir = tempdir();
    let out = dir.path().join("o");
    // an earlier run's results, which must survive
    let bin = env!("CARGO_BIN_EXE_slushsim");
    let ok = Command::new(bin)
        .args(["run", "--duration", "0.2", "--no-figures", "-q", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(ok.success());
    let before = std::fs::read(out.join("summary.json")).unwrap();
    // dopri5 over 14 s takes half a minute: plenty of time to interrupt
    let mut child = Command::new(bin)
        .args(["run", "--method", "dopri5", "--no-figures", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the temporary result set appears once the handler is installed and
    // the checks have passed: the run is under way
    let start = Instant::now();
    while partials(dir.path()) == 0 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: sending a signal to our own child process
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.json", "timeseries.csv"]);
    assert_eq!(partials(dir.path()), 0, "a temporary was left behind");
}

#[test]
fn sigint_leaves_the_output_directory_as_it_was() {
    interrupt_with(libc::SIGINT);
}

#[test]
fn sigterm_leaves_the_output_directory_as_it_was() {
    interrupt_with(libc::SIGTERM);
}

#[test]
fn an_interrupted_calibration_says_nothing_was_written_and_how_to_start_again() {
    let dir = tempdir();
    let bin = env!("CARGO_BIN_EXE_slushsim");
    let sc = dir.path().join("twin.toml");
    std::fs::write(
        &sc,
        "[run]\nduration = 3.0\n[drive]\nslip = { kind = \"ramp\", from = 0.0, to = 0.3, t_start = 0.0, t_end = 3.0 }\n",
    )
    .unwrap();
    let csv = dir.path().join("twin.csv");
    let ok = Command::new(bin)
        .args(["measure", "synth", "--from-model"])
        .arg(&sc)
        .args(["--rate", "200", "--out"])
        .arg(&csv)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(ok.success());
    let out = dir.path().join("cal");
    // 40 starts of two parameters and a bootstrap of 200 refits: far
    // longer than the wait below (40 starts alone once finished first)
    let mut child = Command::new(bin)
        .arg("calibrate")
        .arg(&sc)
        .arg("--drive")
        .arg(&csv)
        .args([
            "--fit",
            "friction.mu_v0=0.2:0.5,viscosity.mu0=50:500:log",
            "--starts",
            "40",
            "--bootstrap",
            "200",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: a signal to our own child
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) },
        0
    );
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(
        err.contains("calibrate interrupted after")
            && err.contains("nothing was written")
            && err.contains("does not resume part-way: run `")
            && err.contains("--starts 40"),
        "{err}"
    );
    assert!(!out.exists(), "nothing was written");
}
