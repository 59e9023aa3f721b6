//! The files of `slushsim convergence --out DIR`, written by the command
//! line and the Python package alike: `convergence.json`,
//! `convergence.csv` and `figures/*.png|svg`, each atomically.

use thiserror::Error;

use crate::convergence::ConvergenceResult;

/// Why [`write_convergence`] failed.
#[derive(Debug, Error)]
pub enum ConvergenceWriteError {
    /// A file cannot be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing the figures failed; the drawing's error is the source.
    #[error("cannot draw the figures: {0}")]
    Figures(#[source] crate::figures::FigureError),
}

/// Writes `dir/convergence.json`, `dir/convergence.csv` and, with
/// `figures`, `dir/figures/*.png|svg` (what `slushsim convergence --out dir`
/// writes, each file atomically); returns how many figures.
pub fn write_convergence(
    dir: &std::path::Path,
    r: &ConvergenceResult,
    figures: bool,
) -> Result<usize, ConvergenceWriteError> {
    let io = |p: &std::path::Path| {
        let path = p.display().to_string();
        move |source| ConvergenceWriteError::Io { path, source }
    };
    let figs = if figures {
        crate::figures::convergence::render(r).map_err(ConvergenceWriteError::Figures)?
    } else {
        Vec::new()
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let json = serde_json::to_string_pretty(r).unwrap_or_default();
    let p = dir.join("convergence.json");
    crate::output::write_atomic(&p, json.as_bytes()).map_err(io(&p))?;
    let p = dir.join("convergence.csv");
    crate::output::write_atomic(&p, crate::convergence::to_csv(r).as_bytes()).map_err(io(&p))?;
    if figures {
        crate::output::write_figures(dir, &figs).map_err(io(&dir.join("figures")))?;
    }
    Ok(figs.len())
}
