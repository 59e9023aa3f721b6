//! The steps and files of `slushsim measure`, shared by the command line
//! and the Python package: the Magic Formula fit of a measurement as
//! `measure fit` makes it ([`fit_measured`]), and the files of `measure
//! analyze --out` ([`write_analysis`]) and `measure fit --out`
//! ([`write_fit`]), each written atomically into a directory created if
//! missing.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::measure::csv::derived_csv;
use crate::measure::fit::{FitError, FitResult, fit_magic_formula};
use crate::measure::{Analysis, AnalysisError, AnalysisOptions, AnalysisSummary, Measurement};
use crate::tire::measured::{PlainNominal, slip_range};

/// The fit as a complete MF 6.1 property file (docs/model.md §19,
/// [`crate::tire::measured`]; here rather than beside the fit, which the
/// tire module reads): the pure longitudinal coefficients at the
/// nominal load, every other coefficient neutral and listed as such, the
/// fit's warnings marking it `DO NOT USE AS IS`.
pub fn tir_file(fit: &FitResult, nominal: &PlainNominal) -> String {
    crate::tire::write_tir(&crate::tire::measured::plain_tire_file(fit, nominal))
}

/// Why a measurement's fit or files could not be made.
#[derive(Debug, Error)]
pub enum MeasurementOutputError {
    /// The measurement's analysis failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The Magic Formula fit failed.
    #[error("Magic Formula fit of the measurement {file}: {error}")]
    Fit {
        /// Where the measurement came from ([`Measurement::source`]).
        file: String,
        /// Why the fit failed.
        #[source]
        error: FitError,
    },
    /// A file cannot be written.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        error: std::io::Error,
    },
    /// The JSON cannot be serialised.
    #[error("{0}")]
    Json(#[from] serde_json::Error),
}

/// A measurement's Magic Formula fit and the load it is nominal at.
#[derive(Debug, Clone)]
pub struct MeasuredFit {
    /// The Magic Formula fit of μ_x(S_x).
    pub fit: FitResult,
    /// Mean wheel load of the measurement \[N\]: `FNOMIN` of the `.tir` file.
    pub fz_nominal: f64,
    /// What the `.tir` file is nominal at (FNOMIN, mean R_dyn, mean drum
    /// speed, the slip range) and its source.
    pub nominal: PlainNominal,
}

impl MeasuredFit {
    /// The fit as a complete MF 6.1 property file.
    pub fn tir(&self) -> String {
        tir_file(&self.fit, &self.nominal)
    }
}

/// What the `.tir` file of a fit of `m` is nominal at: the mean load,
/// dynamic radius and drum speed, and the slip range of `slip`.
fn nominal_of(m: &Measurement, s: &AnalysisSummary, slip: &[f64], filtered: bool) -> PlainNominal {
    let r = m.dynamic_radius.iter().sum::<f64>() / m.dynamic_radius.len().max(1) as f64;
    PlainNominal {
        fnomin: s.wheel_load_mean_n,
        unloaded_radius: r,
        longvl: s.drum_speed_mean_m_s,
        kappa_range: slip_range(slip),
        source: vec![
            format!(
                "source: the measurement {}{} (mu_x(S_x) of {} samples{}), fitted by slushsim measure",
                m.source,
                if m.synthetic { ", SYNTHETIC" } else { "" },
                s.samples,
                if filtered { ", low-passed" } else { "" }
            ),
            "FNOMIN, UNLOADED_RADIUS (the dynamic radius) and LONGVL (the drum speed): the measurement's means".into(),
        ],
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
        nominal: nominal_of(m, &an.summary, &d.slip, an.filtered.is_some()),
    })
}

/// `measurement.json`: the analysis summary and the Magic Formula fit of
/// μ_x(S_x) that `measure analyze` makes (as `measure fit` without shifts),
/// or why there is none.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AnalysisRecord<'a> {
    /// The analysis summary (its fields at the top level of the JSON).
    #[serde(flatten)]
    pub summary: &'a AnalysisSummary,
    /// The Magic Formula fit, if it could be made.
    pub magic_formula: Option<&'a FitResult>,
    /// Why it could not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magic_formula_error: Option<String>,
}

/// The Magic Formula fit of an analysis `an` of `m` (as [`fit_measured`]
/// without shifts, on the series `an` low-passed, if it did).
pub fn fit_analysis(m: &Measurement, an: &Analysis) -> Result<MeasuredFit, MeasurementOutputError> {
    let d = an.filtered.as_ref().unwrap_or(&an.raw);
    let fit = fit_magic_formula(&d.slip, &d.force_coefficient, false).map_err(|error| {
        MeasurementOutputError::Fit {
            file: m.source.clone(),
            error,
        }
    })?;
    Ok(MeasuredFit {
        fit,
        fz_nominal: an.summary.wheel_load_mean_n,
        nominal: nominal_of(m, &an.summary, &d.slip, an.filtered.is_some()),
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

/// `dir/derived.csv`, `dir/measurement.json` (the summary with the Magic
/// Formula fit of μ_x(S_x) and its warnings, or the fit's error) and, when
/// the fit was made, `dir/longitudinal.tir` of an analysis of `m`; returns
/// the fit or why there is none (a [`MeasurementOutputError::Fit`], not an
/// error of the analysis: the outer error is that of the files).
pub fn write_analysis(
    dir: &Path,
    m: &Measurement,
    an: &Analysis,
) -> Result<Result<MeasuredFit, MeasurementOutputError>, MeasurementOutputError> {
    let fit = fit_analysis(m, an);
    let record = AnalysisRecord {
        summary: &an.summary,
        magic_formula: fit.as_ref().ok().map(|f| &f.fit),
        magic_formula_error: fit.as_ref().err().map(|e| e.to_string()),
    };
    let json = serde_json::to_string_pretty(&record)?;
    write(dir, "derived.csv", derived_csv(m, an).as_bytes())?;
    if let Ok(f) = &fit {
        write(dir, "longitudinal.tir", f.tir().as_bytes())?;
    }
    write(dir, "measurement.json", json.as_bytes())?;
    Ok(fit)
}

/// `dir/fit.json` and `dir/longitudinal.tir` (the complete MF 6.1 file) of a fit.
pub fn write_fit(dir: &Path, f: &MeasuredFit) -> Result<(), MeasurementOutputError> {
    let json = serde_json::to_string_pretty(&f.fit)?;
    write(dir, "fit.json", json.as_bytes())?;
    write(dir, "longitudinal.tir", f.tir().as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three samples of a drum test (100 Hz, F_z = 4 kN, slip 0.1) whose
    /// F_x rises, from a file `three.csv`.
    fn three_samples() -> Measurement {
        Measurement {
            source: "three.csv".into(),
            synthetic: false,
            longitudinal_force: vec![1600.0, 1700.0, 1800.0],
            ..crate::measure::steady_drum_test(3)
        }
    }

    /// A fit that cannot be made is not an error of the files: the inner
    /// error names the measurement and keeps the fit's error as its
    /// source, and measurement.json says why there is no fit.
    #[test]
    fn an_analysis_without_a_fit_keeps_the_fits_error() {
        let m = three_samples();
        let an = m.analyze(&AnalysisOptions::default()).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let e = write_analysis(&dir, &m, &an)
            .unwrap()
            .expect_err("3 points cannot be fitted");
        let MeasurementOutputError::Fit { file, error } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(file, "three.csv");
        assert!(
            matches!(error, FitError::TooFewPoints { got: 3, .. }),
            "{error:?}"
        );
        let text = e.to_string();
        assert!(
            text.starts_with(
                "Magic Formula fit of the measurement three.csv: the fit needs at least"
            ),
            "{text}"
        );
        let source = std::error::Error::source(&e).expect("the fit's error");
        assert_eq!(source.downcast_ref::<FitError>(), Some(error));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("measurement.json")).unwrap())
                .unwrap();
        assert_eq!(json["magic_formula_error"].as_str(), Some(text.as_str()));
        assert!(!dir.join("longitudinal.tir").exists());
    }
}
