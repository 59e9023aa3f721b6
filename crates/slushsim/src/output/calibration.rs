//! The files of `slushsim calibrate --out DIR`, written by the command line
//! and the Python package alike: `calibration.json`, the fitted scenario
//! (its text is the caller's), `figures/*.png|svg` and `report.html`.
//! Everything is rendered before anything is written, and every file is
//! written atomically.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::calibrate::Calibration;

/// Why the files of a calibration could not be written.
#[derive(Debug, Error)]
pub enum CalibrationWriteError {
    /// A file cannot be written.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// Drawing the figures failed; the drawing's error is the source.
    #[error("cannot draw the calibration's figures: {0}")]
    Figures(#[source] crate::figures::FigureError),
    /// `calibration.json` cannot be serialised.
    #[error("calibration.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes `dir/calibration.json`, `dir/fitted.toml` (the text `fitted`,
/// when given) and, with `figures`, `dir/figures/*` and `dir/report.html`;
/// returns how many figures it drew. `dir` is created if missing.
pub fn write_calibration(
    dir: &Path,
    c: &Calibration,
    fitted: Option<&str>,
    figures: bool,
) -> Result<usize, CalibrationWriteError> {
    let json = serde_json::to_string_pretty(c)?;
    let figs = if figures {
        crate::figures::calibration::render(c).map_err(CalibrationWriteError::Figures)?
    } else {
        Vec::new()
    };
    let page = (!figs.is_empty()).then(|| crate::calibrate::report::page(c, &figs));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| CalibrationWriteError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        super::write_atomic(&p, bytes).map_err(io(&p))
    };
    write("calibration.json", json.as_bytes())?;
    if let Some(text) = fitted {
        write("fitted.toml", text.as_bytes())?;
    }
    if let Some(page) = page {
        super::write_figures(dir, &figs).map_err(io(&dir.join("figures")))?;
        write("report.html", page.as_bytes())?;
    }
    Ok(figs.len())
}
