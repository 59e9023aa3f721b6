//! Drum-test measurements (docs/model.md §7 and 10): the measured channels,
//! the derived quantities, optional zero-phase filtering, summary figures,
//! the Magic Formula fit of μ_x(S_x), a synthetic reference test, and the
//! drive signals that let the model run on a measurement.
//!
//! Derived, for every sample:
//!
//! ```text
//! V_dr = ω_dr·R_drum      V_T = ω_T·R_dyn      S_x = (V_T − V_dr)/V_dr
//! μ_x = F_x/F_z           F_n = F_z·A/A_print
//! ```
//!
//! Parsing of CSV text lives in [`csv`]; this module only computes.

pub mod arrays;
pub mod condition;
pub mod csv;
pub mod dialect;
pub mod error;
pub mod filter;
pub mod fit;
pub mod noise;
pub mod plausible;
pub mod remedy;
pub mod smooth;
pub mod synth;
pub mod twin;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::model::Signal;

/// How to read a measurement file ([`csv::parse`]); a scenario's
/// `[measurement]` section and the command line both fill it in.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ImportOptions {
    /// Channel → column name, where it differs from the channel name.
    pub columns: BTreeMap<String, String>,
    /// Channel → unit, where it is not SI.
    pub units: BTreeMap<String, String>,
    /// R_dyn \[m\] when the file has no R_dyn column (default: 0.30).
    pub dynamic_radius: f64,
    /// R_drum \[m\] for ω_dr → V_dr (default: 1.9).
    pub drum_radius: f64,
    /// Field delimiter: `,`, `;` or a tab (default: `None`, detected from
    /// the header row).
    pub delimiter: Option<char>,
    /// Whether numbers are written with a decimal comma, `0,5` (default:
    /// `None`, detected: only possible when the delimiter is not `,`).
    pub decimal_comma: Option<bool>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            columns: BTreeMap::new(),
            units: BTreeMap::new(),
            dynamic_radius: 0.30,
            drum_radius: 1.9,
            delimiter: None,
            decimal_comma: None,
        }
    }
}

/// Measured channels in SI units, time strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Where it came from (file name).
    pub source: String,
    /// Whether the file declares itself synthetic.
    pub synthetic: bool,
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Wheel load F_z \[N\].
    pub wheel_load: Vec<f64>,
    /// Longitudinal force F_x \[N\].
    pub longitudinal_force: Vec<f64>,
    /// Tire speed V_T [m/s] (ω_T·R_dyn, or measured directly).
    pub tire_speed: Vec<f64>,
    /// Drum speed V_dr [m/s] (ω_dr·R_drum, or measured directly).
    pub drum_speed: Vec<f64>,
    /// Dynamic radius R_dyn \[m\].
    pub dynamic_radius: Vec<f64>,
    /// Slip angle α \[deg\] (ISO 8855), when the file has the channel
    /// (docs/model.md §18): it then drives the planar model.
    pub slip_angle: Option<Vec<f64>>,
    /// Lateral force F_y \[N\] (ISO 8855), when the file has the channel.
    pub lateral_force: Option<Vec<f64>>,
    /// Where the sampling has gaps (reported, never filled in).
    pub gaps: Vec<Gap>,
    /// Channels whose numbers look like a wrong unit ([`plausible::check`]).
    pub warnings: Vec<plausible::ImportWarning>,
}

/// A step in time larger than 1.5 × the median step.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Gap {
    /// File line of the sample after the gap.
    pub line: u64,
    /// Time before and after \[s\].
    pub from: f64,
    /// Time after the gap \[s\].
    pub to: f64,
}

/// Median time step \[s\].
pub(crate) fn median_step(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    d[d.len() / 2]
}

/// Gaps of `t` (with the file line of each sample in `lines`).
pub(crate) fn find_gaps(t: &[f64], lines: &[u64]) -> Vec<Gap> {
    let m = median_step(t);
    t.windows(2)
        .enumerate()
        .filter(|(_, w)| w[1] - w[0] > 1.5 * m)
        .map(|(k, w)| Gap {
            line: lines[k + 1],
            from: w[0],
            to: w[1],
        })
        .collect()
}

/// Settings of the analysis.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct AnalysisOptions {
    /// Low-pass cut-off \[Hz\]; `None`: no filtering.
    pub cutoff_hz: Option<f64>,
    /// Sub-block contact area A \[m²\].
    pub contact_area: f64,
    /// Tire print area A_print \[m²\].
    pub print_area: f64,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            cutoff_hz: None,
            contact_area: 1.0e-4,
            print_area: 0.0191,
        }
    }
}

/// Derived series of one kind (raw or filtered).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Derived {
    /// Wheel load F_z \[N\].
    pub wheel_load: Vec<f64>,
    /// Longitudinal force F_x \[N\].
    pub longitudinal_force: Vec<f64>,
    /// Tire surface speed V_T [m/s].
    pub tire_speed: Vec<f64>,
    /// Drum surface speed V_dr [m/s].
    pub drum_speed: Vec<f64>,
    /// S_x [-].
    pub slip: Vec<f64>,
    /// μ_x [-].
    pub force_coefficient: Vec<f64>,
    /// F_n \[N\].
    pub sub_block_load: Vec<f64>,
}

fn derive(fz: &[f64], fx: &[f64], vt: &[f64], vd: &[f64], o: &AnalysisOptions) -> Derived {
    Derived {
        wheel_load: fz.to_vec(),
        longitudinal_force: fx.to_vec(),
        tire_speed: vt.to_vec(),
        drum_speed: vd.to_vec(),
        slip: vt.iter().zip(vd).map(|(a, b)| (a - b) / b).collect(),
        force_coefficient: fx.iter().zip(fz).map(|(a, b)| a / b).collect(),
        sub_block_load: fz
            .iter()
            .map(|f| f * o.contact_area / o.print_area)
            .collect(),
    }
}

/// Summary figures of a test (`measurement.json`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct AnalysisSummary {
    /// The measurement's source (file name or label).
    pub source: String,
    /// Whether the measurement is synthetic (its file declares itself so, or it was generated).
    pub synthetic: bool,
    /// Number of samples.
    pub samples: usize,
    /// t_last − t_first \[s\].
    pub duration_s: f64,
    /// Median sampling rate \[Hz\].
    pub sample_rate_hz: f64,
    /// Cut-off of the zero-phase filter \[Hz\], if used; the peak is then taken from the filtered series.
    pub cutoff_hz: Option<f64>,
    /// Largest |μ_x| [-], with its sign (negative for a braking test); of
    /// equal ones, the first sample's.
    pub peak_force_coefficient: f64,
    /// Slip at the peak [-].
    pub peak_slip: f64,
    /// Time of the peak \[s\].
    pub peak_time_s: f64,
    /// Mean wheel load \[N\].
    pub wheel_load_mean_n: f64,
    /// Smallest wheel load \[N\].
    pub wheel_load_min_n: f64,
    /// Largest wheel load \[N\].
    pub wheel_load_max_n: f64,
    /// Mean drum speed [m/s] and [km/h].
    pub drum_speed_mean_m_s: f64,
    /// Mean drum speed [km/h].
    pub drum_speed_mean_km_h: f64,
    /// Gaps in the sampling.
    pub gaps: Vec<Gap>,
    /// Channels whose numbers look like a wrong unit (the import's warnings).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// A complete analysis.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The derived series of the samples as read.
    pub raw: Derived,
    /// The same of the zero-phase filtered channels, with a cut-off.
    pub filtered: Option<Derived>,
    /// The summary (`measurement.json`).
    pub summary: AnalysisSummary,
}

/// Why an analysis could not be made.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum AnalysisError {
    /// Filtering a channel failed (a cut-off not below the Nyquist frequency, or too few samples).
    #[error("filtering {channel}: {error}")]
    Filter {
        /// The channel, e.g. `F_x`.
        channel: &'static str,
        /// What failed.
        error: filter::FilterError,
    },
    /// The measured μ_x could not be made a signal (for the comparison).
    #[error("the measured mu_x as a signal: {0}")]
    Signal(crate::model::SignalError),
}

impl Measurement {
    /// Derived quantities, filtered copies and summary.
    pub fn analyze(&self, o: &AnalysisOptions) -> Result<Analysis, AnalysisError> {
        let raw = derive(
            &self.wheel_load,
            &self.longitudinal_force,
            &self.tire_speed,
            &self.drum_speed,
            o,
        );
        let dt = median_step(&self.t);
        let fs = 1.0 / dt;
        let filtered = match o.cutoff_hz {
            None => None,
            Some(fc) => {
                let f = |channel: &'static str, x: &[f64]| {
                    filter::lowpass_zero_phase(x, fs, fc)
                        .map_err(|error| AnalysisError::Filter { channel, error })
                };
                Some(derive(
                    &f("F_z", &self.wheel_load)?,
                    &f("F_x", &self.longitudinal_force)?,
                    &f("V_T", &self.tire_speed)?,
                    &f("V_dr", &self.drum_speed)?,
                    o,
                ))
            }
        };
        let src = filtered.as_ref().unwrap_or(&raw);
        // the peak is the largest |μ_x|, with its sign (a braking test's
        // μ_x < 0), at the first of equal samples
        let p = crate::peak::index(src.force_coefficient.iter().copied()).unwrap_or(0);
        let n = self.t.len();
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let vd = mean(&self.drum_speed);
        let summary = AnalysisSummary {
            source: self.source.clone(),
            synthetic: self.synthetic,
            samples: n,
            duration_s: self.t[n - 1] - self.t[0],
            sample_rate_hz: fs,
            cutoff_hz: o.cutoff_hz,
            peak_force_coefficient: src.force_coefficient[p],
            peak_slip: src.slip[p],
            peak_time_s: self.t[p],
            wheel_load_mean_n: mean(&self.wheel_load),
            wheel_load_min_n: self
                .wheel_load
                .iter()
                .cloned()
                .fold(f64::INFINITY, f64::min),
            wheel_load_max_n: self
                .wheel_load
                .iter()
                .cloned()
                .fold(f64::NEG_INFINITY, f64::max),
            drum_speed_mean_m_s: vd,
            drum_speed_mean_km_h: vd * 3.6,
            gaps: self.gaps.clone(),
            warnings: self.warnings.iter().map(|w| w.to_string()).collect(),
        };
        Ok(Analysis {
            raw,
            filtered,
            summary,
        })
    }

    /// `F_x,k / load_k` at every sample: the measured force over a load
    /// (the drive's conditioned F_z, [`drive_load`]) [-].
    pub(crate) fn force_over_load(&self, load: &[f64]) -> Vec<f64> {
        self.longitudinal_force
            .iter()
            .zip(load)
            .map(|(f, l)| f / l)
            .collect()
    }

    /// Measured μ_x as a signal of model time (first sample at t = 0).
    pub fn force_coefficient_signal(&self, filtered: Option<&Derived>) -> Signal {
        let t0 = self.t[0];
        let t: Vec<f64> = self.t.iter().map(|x| x - t0).collect();
        let mu = match filtered {
            Some(d) => d.force_coefficient.clone(),
            None => self
                .longitudinal_force
                .iter()
                .zip(&self.wheel_load)
                .map(|(a, b)| a / b)
                .collect(),
        };
        Signal::table(t, mu).expect("validated on import")
    }
}

/// The wheel load the model `model` runs with at every sample time of `m`
/// (model time from the first sample) \[N\].
pub(crate) fn drive_load(model: &crate::model::Model, m: &Measurement) -> Vec<f64> {
    m.t.iter()
        .map(|t| model.inputs(t - m.t[0]).wheel_load)
        .collect()
}

/// A steady drum test of `n` samples at 100 Hz from t = 0 (the unit
/// tests' fixture of the measurement's readers and writers): F_z = 4 kN,
/// F_x = 1.6 kN (μ_x = 0.4), V_T = 14.3 m/s on V_dr = 13 m/s (S_x = 0.1),
/// R_dyn = 0.3 m; every channel inside the plausible ranges of
/// [`plausible::check`].
#[cfg(test)]
pub(crate) fn steady_drum_test(n: usize) -> Measurement {
    Measurement {
        source: "test".into(),
        synthetic: true,
        t: (0..n).map(|i| i as f64 * 0.01).collect(),
        wheel_load: vec![4000.0; n],
        longitudinal_force: vec![1600.0; n],
        tire_speed: vec![14.3; n],
        drum_speed: vec![13.0; n],
        dynamic_radius: vec![0.3; n],
        slip_angle: None,
        lateral_force: None,
        gaps: Vec::new(),
        warnings: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gap is a step *larger* than 1.5 × the median step, by hand: with a
    /// median of 1 s (exact in binary), a step of exactly 1.5 s is none, one
    /// a float above it is one, named by the file line of the sample after
    /// it; the median of an even count of steps is the upper middle one.
    #[test]
    fn a_gap_is_a_step_larger_than_one_and_a_half_median_steps() {
        let lines = [10, 11, 12, 13, 14, 15];
        let t = [0.0, 1.0, 2.0, 3.5, 4.5, 5.5];
        assert_eq!(median_step(&t), 1.0);
        assert!(find_gaps(&t, &lines).is_empty());
        let past = 3.5_f64.next_up();
        let t = [0.0, 1.0, 2.0, past, past + 1.0, past + 2.0];
        assert_eq!(
            find_gaps(&t, &lines),
            vec![Gap {
                line: 13,
                from: 2.0,
                to: past
            }]
        );
        // steps 1, 1, 3, 1: sorted 1, 1, 1, 3, the middle at index 2
        assert_eq!(median_step(&[0.0, 1.0, 2.0, 5.0, 6.0]), 1.0);
        assert_eq!(median_step(&[0.0, 2.0, 3.0, 7.0]), 2.0);
        assert!(median_step(&[1.0]).is_nan());
    }
}
