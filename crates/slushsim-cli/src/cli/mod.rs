//! The subcommands of the `slushsim` binary, one file each; `main.rs` only
//! parses and dispatches. Each is a thin front over a library module.
//!
//! Standard output is written with [`outln!`] / [`out!`], never `outln!`:
//! a reader that goes away early (`slushsim scenario | head -1`) closes the
//! pipe, and `outln!` would panic on the broken pipe. These stop printing
//! instead and the command finishes its work (files are still written);
//! the exit status is the work's (0 on success), not 141.

/// `outln!` to standard output that stops printing, quietly, once the
/// reader has closed the pipe (see the module docs).
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` to standard output, quiet on a closed pipe like [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

pub mod calibrate;
pub mod convergence;
pub mod hints;
pub mod import;
pub mod measure;
pub mod plot;
pub mod report;
pub mod rolling;
pub mod run;
pub mod scenario;
pub mod study;
pub mod tiretest;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use anyhow::{Context, Result, bail};
use slushsim::output::resultdir::{OutputError, ResultDir};

/// Set once standard output is a closed pipe: nothing more is printed.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes to standard output; a broken pipe (the reader is gone) ends the
/// printing quietly, any other error is reported once on stderr.
pub fn write_stdout(args: std::fmt::Arguments) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut o = std::io::stdout().lock();
    if let Err(e) = o.write_fmt(args).and_then(|()| o.flush()) {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let _ = writeln!(
                std::io::stderr(),
                "slushsim: cannot write to standard output: {e}"
            );
        }
    }
}

/// Set by the SIGINT/SIGTERM handler; long work polls it and stops.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// How many signals arrived (a second one ends the process at once).
static SIGNALS: AtomicI32 = AtomicI32::new(0);

/// The error of a run stopped by Ctrl-C or SIGTERM (exit code 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted{0}")]
pub struct Interrupted(pub String);

/// The temporary directories of result sets being written ([`OutDir`]):
/// a second signal removes them before it ends the process. Held while a
/// set is moved into place or removed, so that a signal never cuts either short.
static PARTIAL: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn partial() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PARTIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Installs the Ctrl-C / SIGTERM handler (once): the first signal sets a
/// flag the run checks after every step, so it stops, removes its
/// temporary output and leaves the output directory as it was. A second
/// signal ends the process at once, but not the cleanup: it waits for a
/// result set being moved into place or removed, removes the temporary
/// directories still there, then exits with 130.
pub fn catch_interrupts() {
    let _ = ctrlc::set_handler(|| {
        INTERRUPTED.store(true, Ordering::SeqCst);
        if SIGNALS.fetch_add(1, Ordering::SeqCst) >= 1 {
            // held until exit: no set starts moving into place afterwards
            let dirs = partial();
            for d in dirs.iter() {
                remove_dir(d);
            }
            let _ = writeln!(
                std::io::stderr(),
                "slushsim: interrupted again; stopped at once, no temporary output is left"
            );
            std::process::exit(130);
        }
    });
}

/// Work the library cannot stop part-way (a calibration): the first
/// Ctrl-C / SIGTERM ends the process with 130 after printing `message()`
/// (what was kept, how to start again); it waits for the files being
/// written under [`hold_interrupts`] first, so that none is cut short.
pub fn exit_on_interrupt(message: impl Fn() -> String + Send + 'static) {
    let _ = ctrlc::set_handler(move || {
        let _held = partial();
        let _ = writeln!(std::io::stderr(), "slushsim: {}", message());
        std::process::exit(130);
    });
}

/// Holds an interrupt of [`exit_on_interrupt`] back while the guard lives.
pub fn hold_interrupts() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    partial()
}

/// Removes `d` and what is in it, retrying while the run may still be
/// creating files in it.
fn remove_dir(d: &Path) {
    for _ in 0..20 {
        if std::fs::remove_dir_all(d).is_ok() || !d.exists() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// A result set being written ([`ResultDir`]) whose temporary directory
/// the signal handler knows, so that no interrupt, however many, leaves it
/// behind (see [`catch_interrupts`]).
pub struct OutDir(Option<ResultDir>);

impl OutDir {
    /// [`ResultDir::prepare`], registered with the signal handler.
    pub fn prepare(target: &Path) -> Result<OutDir, OutputError> {
        let mut dirs = partial();
        let d = ResultDir::prepare(target)?;
        dirs.push(d.path().to_path_buf());
        Ok(OutDir(Some(d)))
    }

    fn dir(&self) -> &ResultDir {
        self.0
            .as_ref()
            .expect("an OutDir holds its set until commit or drop")
    }

    /// Where to write the files of the set.
    pub fn path(&self) -> &Path {
        self.dir().path()
    }

    /// Free bytes on the file system of the target, if known.
    pub fn free_bytes(&self) -> Option<u64> {
        self.dir().free_bytes()
    }

    /// [`ResultDir::commit`], which a second signal waits for.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let mut dirs = partial();
        let d = self.0.take().expect("not yet committed");
        let p = d.path().to_path_buf();
        dirs.retain(|x| *x != p);
        d.commit()
    }
}

impl Drop for OutDir {
    /// Removes the temporary directory (a set never committed), which a second signal waits for.
    fn drop(&mut self) {
        if let Some(d) = self.0.take() {
            let mut dirs = partial();
            let p = d.path().to_path_buf();
            drop(d);
            dirs.retain(|x| *x != p);
        }
    }
}

/// Prints a run's warnings on stderr, each as `slushsim: warning: …`.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("slushsim: warning: {w}");
    }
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

pub use slushsim::setup::num;

/// The scenario of `path` (the built-in reference without one) with the
/// `--set SECTION.KEY=VALUE` assignments applied and validated as in a file;
/// the name is the file's path as given.
pub fn load_scenario(
    path: Option<&Path>,
    set: &[String],
) -> Result<(slushsim::scenario::Scenario, String)> {
    use slushsim::scenario::Scenario;
    let (sc, name) = match path {
        None => (Scenario::default(), "(built-in reference)".to_string()),
        Some(p) => {
            let name = p.display().to_string();
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read scenario file {name}"))?;
            (Scenario::from_toml(&text, &name)?, name)
        }
    };
    let values = set
        .iter()
        .map(|s| {
            slushsim::scenario::keys::parse_assignment(s).with_context(|| format!("--set {s}"))
        })
        .collect::<Result<Vec<_>>>()?;
    if values.is_empty() {
        Ok((sc, name))
    } else {
        Ok((sc.with_values(&values)?, name))
    }
}
