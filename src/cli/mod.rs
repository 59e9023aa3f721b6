//! The subcommands of the `slushsim` binary, one file each; `main.rs` only
//! parses and dispatches. Each is a thin front over a library module.

pub mod calibrate;
pub mod convergence;
pub mod measure;
pub mod plot;
pub mod rolling;
pub mod run;
pub mod scenario;
pub mod study;

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use anyhow::{Context, Result, bail};

/// Set by the SIGINT/SIGTERM handler; long work polls it and stops.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// How many signals arrived (a second one ends the process at once).
static SIGNALS: AtomicI32 = AtomicI32::new(0);

/// The error of a run stopped by Ctrl-C or SIGTERM (exit code 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted{0}")]
pub struct Interrupted(pub String);

/// Installs the Ctrl-C / SIGTERM handler (once): the first signal sets a
/// flag the run checks after every step, so it stops, removes its
/// temporary output and leaves the output directory as it was; a second
/// signal exits at once.
pub fn catch_interrupts() {
    let _ = ctrlc::set_handler(|| {
        INTERRUPTED.store(true, Ordering::SeqCst);
        if SIGNALS.fetch_add(1, Ordering::SeqCst) >= 1 {
            std::process::exit(130);
        }
    });
}

/// Whether an interrupt arrived.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Fails with [`Interrupted`] if an interrupt arrived.
pub fn check_interrupt(what: &str) -> Result<()> {
    if interrupted() {
        return Err(Interrupted(what.to_string()).into());
    }
    Ok(())
}

/// Writes `bytes` to the file `path` atomically, refusing to replace an
/// existing file unless `force`.
pub fn write_new_file(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    if path.is_dir() {
        bail!("--out {} is a directory; give a file name", path.display());
    }
    if path.exists() && !force {
        bail!(
            "--out {} exists; add --force to overwrite it, or choose another name",
            path.display()
        );
    }
    slushsim::output::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

pub use slushsim::plan::num;
