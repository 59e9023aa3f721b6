//! A rolling run's result set, as `slushsim run` writes it with
//! `contact.mode = "rolling"` (docs/model.md §17):
//! the passages ([`super::rolling`]), the recorded passages' time series,
//! `summary.json`, the Magic Formula fit of μ̄(S_x) as `mu_bar.tir`, the
//! comparison with a driving measurement and the figures, assembled in
//! memory so that the command line and the Python package write the same
//! bytes. No I/O but [`RollingSet::write_files`].

use std::path::Path;

use thiserror::Error;

use super::curve::{self, MeasuredComparison};
use super::output::{RollingMeasurement, RollingSummary, passage_csv, passages_csv};
use super::{RollingError, RollingResult, record_passage, rolling};
use crate::figures::rolling::{RollingData, render_rolling};
use crate::figures::{Columns, FigureError};
use crate::measure::{AnalysisOptions, Measurement};
use crate::model::{Model, Signal};
use crate::output::measurement::{fit_measured, tir_file};
use crate::scenario::Scenario;

/// Why a rolling result set could not be made.
#[derive(Debug, Error)]
pub enum RollingSetError {
    /// The rolling run failed; nothing was written.
    #[error("rolling run of {name} failed; no results were written")]
    Run {
        /// The scenario's name.
        name: String,
        /// What failed.
        #[source]
        source: RollingError,
    },
    /// A passage asked to be recorded was not simulated.
    #[error(
        "recorded passage {asked}: no such passage; the run simulated passages 0 to {last}{steps}"
    )]
    NoSuchPassage {
        /// The revolution index asked for.
        asked: usize,
        /// The last passage simulated.
        last: usize,
        /// ` in steps of contact.every = K` when only every K-th passage is simulated, else empty.
        steps: String,
    },
    /// The passages' files cannot be read back, or their figures drawn.
    #[error("{0}")]
    Figures(#[source] FigureError),
}

/// What a rolling run needs: the set-up of `slushsim run` ([`crate::setup::RunSetup`]).
pub struct RollingInputs<'a> {
    /// Name of the scenario for messages.
    pub name: &'a str,
    /// The scenario as given (recorded in summary.json).
    pub scenario: &'a Scenario,
    /// The scenario as run (drive and duration from a measurement, if any).
    pub run_scenario: &'a Scenario,
    /// The model built from `run_scenario`.
    pub model: &'a Model,
    /// The measurement and its μ_x(t), when one drives the run.
    pub measured: Option<(&'a Measurement, &'a Signal)>,
    /// Revolution indices to record (default: first, nearest the μ̄ peak, last).
    pub passages: Option<&'a [usize]>,
    /// The plan's warnings (e.g. a table that does not cover the run).
    pub warnings: &'a [String],
}

/// Everything a rolling run writes, in memory.
#[derive(Debug, Clone)]
pub struct RollingSet {
    /// The passages and the μ̄(S_x) curve.
    pub result: RollingResult,
    /// `summary.json`.
    pub summary: RollingSummary,
    /// passages.csv.
    pub passages_csv: String,
    /// passage_K.csv of each recorded passage K.
    pub series: Vec<(usize, String)>,
    /// mu_bar.tir (None when the fit failed; the summary says why).
    pub tir: Option<String>,
}

/// First, nearest the μ̄ peak, last (the default `--passages`).
fn default_passages(r: &RollingResult) -> Vec<usize> {
    let mut v = vec![
        r.passages[0].index,
        r.curve.peak_index,
        r.passages[r.passages.len() - 1].index,
    ];
    v.sort_unstable();
    v.dedup();
    v
}

fn chosen(
    r: &RollingResult,
    asked: Option<&[usize]>,
    every: usize,
) -> Result<Vec<usize>, RollingSetError> {
    let Some(asked) = asked else {
        return Ok(default_passages(r));
    };
    let last = r.passages[r.passages.len() - 1].index;
    for &k in asked {
        if r.position(k).is_none() {
            return Err(RollingSetError::NoSuchPassage {
                asked: k,
                last,
                steps: if every > 1 {
                    format!(" in steps of contact.every = {every}")
                } else {
                    String::new()
                },
            });
        }
    }
    let mut v = asked.to_vec();
    v.sort_unstable();
    v.dedup();
    Ok(v)
}

/// The measured comparison: μ_x averaged over each passage (the data), the
/// measurement's own Magic Formula fit for the figure; and the warnings
/// when that fit fails or the model does not reproduce the data.
fn compare(
    sc: &Scenario,
    r: &RollingResult,
    m: &Measurement,
    mu: &Signal,
) -> (MeasuredComparison, Vec<String>) {
    let o = AnalysisOptions {
        cutoff_hz: sc.measurement.as_ref().and_then(|s| s.cutoff_hz),
        contact_area: sc.sub_block.contact_area,
        print_area: sc.sub_block.print_area,
    };
    // A measurement whose Magic Formula fit fails, or does not determine
    // its coefficients (e.g. a short drum test whose slip range cannot fix
    // the curve's shape), still compares sample by sample: the fit is only
    // the curve drawn through it, and its peak would be the curve's guess.
    let without = "the rolling comparison uses the measured mu_x at the passages without a Magic Formula curve";
    let (fit, warning) = match fit_measured(m, &o, false) {
        Ok(f) => match f.fit.undetermined() {
            None => (Some(f.fit.coefficients), None),
            Some(w) => (
                None,
                Some(format!(
                    "Magic Formula fit of the measurement {}: {w}; {without}",
                    m.source
                )),
            ),
        },
        Err(e) => (None, Some(format!("{e}; {without}"))),
    };
    let t: Vec<f64> = m.t.iter().map(|x| x - m.t[0]).collect();
    let mu_x: Vec<f64> = t.iter().map(|&x| mu.value(x)).collect();
    let c = MeasuredComparison::new(r, &t, &mu_x, fit);
    let warnings = warning.into_iter().chain(c.warning()).collect();
    (c, warnings)
}

impl RollingSet {
    /// Runs the rolling contact and assembles its result set.
    pub fn new(a: &RollingInputs) -> Result<RollingSet, RollingSetError> {
        let sc = a.run_scenario;
        let r = rolling(a.model, &sc.contact, &sc.solver, sc.run.duration).map_err(|source| {
            RollingSetError::Run {
                name: a.name.to_string(),
                source,
            }
        })?;
        let picks = chosen(&r, a.passages, sc.contact.every)?;
        let mut series = Vec::new();
        for &k in &picks {
            let p = &r.passages[r.position(k).expect("checked")];
            let s = record_passage(
                a.model,
                &sc.contact,
                &sc.solver,
                p,
                sc.contact.passage_samples,
            )
            .map_err(|source| RollingSetError::Run {
                name: a.name.to_string(),
                source,
            })?;
            series.push((k, passage_csv(&s, p.start)));
        }
        let mut summary = RollingSummary::new(a.scenario, &r, sc.solver.method.name());
        summary.scenario.run.duration = sc.run.duration;
        summary.recorded_passages = picks;
        summary.warnings.extend(a.warnings.iter().cloned());
        let mean_fz = r.passages.iter().map(|p| p.mean_load).sum::<f64>() / r.passages.len() as f64
            * sc.sub_block.print_area
            / sc.sub_block.contact_area;
        let tir = match curve::fit(&r, true) {
            Ok(f) => {
                let n = r.passages.len() as f64;
                let radius = r
                    .passages
                    .iter()
                    .map(|p| a.model.inputs(p.start).radius)
                    .sum::<f64>()
                    / n;
                let speed = r.passages.iter().map(|p| p.drum_speed).sum::<f64>() / n;
                let slips: Vec<f64> = r.passages.iter().map(|p| p.slip).collect();
                let nominal = crate::tire::measured::PlainNominal {
                    fnomin: mean_fz,
                    unloaded_radius: radius,
                    longvl: speed,
                    kappa_range: crate::tire::measured::slip_range(&slips),
                    source: vec![
                        format!(
                            "source: the model's rolling-contact mu_bar(S_x) of the scenario {} ({} passages, solver {}), fitted by slushsim",
                            a.name,
                            r.passages.len(),
                            sc.solver.method.name()
                        ),
                        "FNOMIN: the mean wheel load F_n A_print/A; UNLOADED_RADIUS: the mean dynamic radius; LONGVL: the mean drum speed".into(),
                        "forces: F_x = mu_bar F_z (the block stands for the patch, docs/model.md section 19)".into(),
                    ],
                };
                let t = tir_file(&f, &nominal);
                summary.magic_formula = Some(f);
                Some(t)
            }
            Err(e) => {
                summary.magic_formula_error = Some(e.to_string());
                None
            }
        };
        let mut measured_mu = None;
        if let Some((m, mu)) = a.measured {
            let (c, warning) = compare(sc, &r, m, mu);
            summary.warnings.extend(warning);
            summary.measurement = Some(RollingMeasurement::new(&m.source, m.synthetic, &c));
            measured_mu = Some(c.measured);
        }
        let passages_csv = passages_csv(&r, measured_mu.as_deref());
        Ok(RollingSet {
            result: r,
            summary,
            passages_csv,
            series,
            tir,
        })
    }

    /// summary.json's text.
    pub(crate) fn summary_json(&self) -> String {
        serde_json::to_string_pretty(&self.summary).unwrap_or_default()
    }

    /// The figures' data, from the files' text as `plot` reads them back.
    pub fn figure_data(&self) -> Result<RollingData, RollingSetError> {
        let parse = |t: &str, name: &str| Columns::parse(t, name).map_err(RollingSetError::Figures);
        Ok(RollingData {
            summary: self.summary.clone(),
            passages: parse(&self.passages_csv, "passages.csv")?,
            series: self
                .series
                .iter()
                .map(|(k, t)| Ok((*k, parse(t, "passage.csv")?)))
                .collect::<Result<_, RollingSetError>>()?,
        })
    }

    /// The figures (PNG and SVG in memory).
    pub fn figures(&self) -> Result<Vec<crate::figures::Figure>, RollingSetError> {
        render_rolling(&self.figure_data()?).map_err(RollingSetError::Figures)
    }

    /// Writes passages.csv, passage_K.csv, mu_bar.tir and summary.json
    /// into `dir` (which exists).
    pub fn write_files(&self, dir: &Path) -> std::io::Result<()> {
        let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes);
        write("passages.csv", self.passages_csv.as_bytes())?;
        for (k, text) in &self.series {
            write(&format!("passage_{k}.csv"), text.as_bytes())?;
        }
        if let Some(t) = &self.tir {
            write("mu_bar.tir", t.as_bytes())?;
        }
        write("summary.json", self.summary_json().as_bytes())
    }
}
