//! The steps and files of `slushsim measure`, shared by the command line
//! and the Python package: the Magic Formula fit of a measurement as
//! `measure fit` makes it ([`fit_measured`]), and the files of `measure
//! analyze --out` ([`write_analysis`]) and `measure fit --out`
//! ([`write_fit`]), each written atomically into a directory created if
//! missing.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::measure::csv::derived_csv;
use crate::measure::fit::{FitError, FitResult, fit_magic_formula, tir_block};
use crate::measure::{Analysis, AnalysisError, AnalysisOptions, Measurement};

/// Why a measurement's fit or files could not be made.
#[derive(Debug, Error)]
pub enum MeasurementOutputError {
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error("Magic Formula fit of the measurement {file}: {error}")]
    Fit { file: String, error: FitError },
    #[error("cannot write {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{0}")]
    Json(#[from] serde_json::Error),
}

/// A measurement's Magic Formula fit and the load it is nominal at.
#[derive(Debug, Clone)]
pub struct MeasuredFit {
    pub fit: FitResult,
    /// Mean wheel load of the measurement \[N\]: `FNOMIN` of the `.tir` block.
    pub fz_nominal: f64,
}

impl MeasuredFit {
    /// The `[LONGITUDINAL_COEFFICIENTS]` block of the fit.
    pub fn tir(&self) -> String {
        tir_block(&self.fit, self.fz_nominal)
    }
}

/// The least-squares Magic Formula fit of μ_x(S_x) of `m`, as `measure fit`
/// makes it: on the low-passed series when `o.cutoff_hz` is set, else on the
/// raw ones; with `shifts` also S_h and S_v.
pub fn fit_measured(
    m: &Measurement,
    o: &AnalysisOptions,
    shifts: bool,
) -> Result<MeasuredFit, MeasurementOutputError> {
    let an = m.analyze(o)?;
    let d = an.filtered.as_ref().unwrap_or(&an.raw);
    let fit = fit_magic_formula(&d.slip, &d.force_coefficient, shifts).map_err(|error| {
        MeasurementOutputError::Fit {
            file: m.source.clone(),
            error,
        }
    })?;
    Ok(MeasuredFit {
        fit,
        fz_nominal: an.summary.wheel_load_mean_n,
    })
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), MeasurementOutputError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| MeasurementOutputError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let p = dir.join(name);
    super::write_atomic(&p, bytes).map_err(io(&p))
}

/// `dir/derived.csv` and `dir/measurement.json` of an analysis of `m`.
pub fn write_analysis(
    dir: &Path,
    m: &Measurement,
    an: &Analysis,
) -> Result<(), MeasurementOutputError> {
    let json = serde_json::to_string_pretty(&an.summary)?;
    write(dir, "derived.csv", derived_csv(m, an).as_bytes())?;
    write(dir, "measurement.json", json.as_bytes())
}

/// `dir/fit.json` and `dir/longitudinal.tir` of a fit.
pub fn write_fit(dir: &Path, f: &MeasuredFit) -> Result<(), MeasurementOutputError> {
    let json = serde_json::to_string_pretty(&f.fit)?;
    write(dir, "fit.json", json.as_bytes())?;
    write(dir, "longitudinal.tir", f.tir().as_bytes())
}
