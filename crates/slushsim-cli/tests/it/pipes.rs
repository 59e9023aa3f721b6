//! The command line against an early-closing reader and repeated
//! interrupts: `slushsim scenario | head -1` and `slushsim measure fit … |
//! head` end quietly with status 0 (no panic on the broken pipe, the work
//! still done), and a second Ctrl-C never leaves a temporary result set.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::tempdir;

const BIN: &str = env!("CARGO_BIN_EXE_slushsim");

/// Runs `slushsim args` with standard output a pipe whose read end is
/// already closed (a reader that has gone, as `head` does after its
/// lines): every write fails with EPIPE, whatever the timing. (A live
/// `| head -1` would take the whole of these short outputs into the pipe's
/// buffer before closing, and never break the pipe.)
fn with_closed_stdout(args: &[&str]) -> (std::process::ExitStatus, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(BIN)
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_pipe_ends_printing_quietly_with_status_0() {
    let (status, err) = with_closed_stdout(&["scenario"]);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");

    let dir = tempdir();
    let csv = dir.path().join("m.csv");
    let st = Command::new(BIN)
        .args(["measure", "synth", "--out"])
        .arg(&csv)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let fit = dir.path().join("fit");
    let (status, err) = with_closed_stdout(&[
        "measure",
        "fit",
        csv.to_str().unwrap(),
        "--out",
        fit.to_str().unwrap(),
    ]);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(status.code(), Some(0), "{err}");
    // the work is done although nobody reads what it prints
    assert!(fit.join("longitudinal.tir").is_file());
}

fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial"))
        .collect()
}

/// Two SIGINTs back to back (an impatient user): the second ends the
/// process at once but not before the temporary result set is removed;
/// the earlier results are untouched.
#[test]
fn a_second_interrupt_leaves_no_temporary_behind() {
    let dir = tempdir();
    let out = dir.path().join("o");
    let ok = Command::new(BIN)
        .args(["run", "--duration", "0.2", "--no-figures", "-q", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(ok.success());
    let before = std::fs::read(out.join("summary.json")).unwrap();
    // the old handler (exit at the second signal) left a `.partial` in about
    // 2 of 5 such pairs; the pauses cover both arrivals before and after
    // the run noticed the first
    for pause_ms in [0u64, 0, 1, 2, 2, 5] {
        let child = Command::new(BIN)
            .args(["run", "--method", "dopri5", "--no-figures", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while partials(dir.path()).is_empty() {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the run never started"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        std::thread::sleep(Duration::from_millis(100));
        let pid = child.id() as libc::pid_t;
        // SAFETY: sending signals to our own child process
        assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
        std::thread::sleep(Duration::from_millis(pause_ms));
        // the child may have finished its cleanup and exited already
        unsafe { libc::kill(pid, libc::SIGINT) };
        let out_ = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out_.stderr);
        assert_eq!(out_.status.code(), Some(130), "{err}");
        assert!(err.contains("interrupted"), "{err}");
        assert!(
            partials(dir.path()).is_empty(),
            "left {:?} after a second interrupt {pause_ms} ms after the first",
            partials(dir.path())
        );
        assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    }
}
