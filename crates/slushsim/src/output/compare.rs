//! The driven run's comparison, model F_T/F_n against the measured
//! μ_x = F_x/F_z, accumulated sample by sample (bounded state).
//!
//! Two stretches are left out of the RMS and the largest difference, and
//! counted: the gaps of the measurement (between two samples further apart
//! than 1.5 median steps the measured μ_x is not known, only interpolated;
//! the CSV leaves its cell empty there), and the start-up `t < compare_from`
//! (the model starts from the state of docs/model.md §6 with the
//! measured V_T(0) ≠ V_dr(0): the contact starts in full slide and needs
//! a moment to settle into the measured state; see docs/decisions.md).

use serde::{Deserialize, Serialize};

use crate::claims::force_coefficient;
use crate::measure::Gap;
use crate::measure::condition::DriveReport;
use crate::model::{Model, Signal};
use crate::run::{Observer, ObserverError, Sample};

/// Model force coefficient F_T/F_n against the measured μ_x = F_x/F_z.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Comparison {
    /// The measurement's source.
    pub file: String,
    /// Whether the measurement is synthetic.
    pub synthetic: bool,
    /// The low-pass cut-off of the measured μ_x \[Hz\], if one was set.
    pub cutoff_hz: Option<f64>,
    /// RMS of (F_T/F_n − μ_x) over the compared samples [-].
    pub rms_difference: f64,
    /// Largest |F_T/F_n − μ_x| over them [-].
    pub max_abs_difference: f64,
    /// Its time \[s\].
    #[serde(default)]
    pub max_abs_difference_time: f64,
    /// Extreme of the measured μ_x by magnitude, with its sign [-].
    pub measured_peak: f64,
    /// The start-up left out: samples before this time are not compared \[s\].
    #[serde(default)]
    pub compare_from: f64,
    /// Samples compared, and samples left out (start-up and gaps).
    #[serde(default)]
    pub compared_samples: usize,
    /// Samples left out: before `compare_from` and inside gaps.
    #[serde(default)]
    pub excluded_samples: usize,
    /// Gaps of the measurement (file time), never compared.
    #[serde(default)]
    pub gaps: Vec<Gap>,
    /// The compared μ_x: F_x over the conditioned drive's F_z (docs/guide/calibration.md).
    #[serde(default)]
    pub target: String,
    /// What the conditioning did to the drive channels (absent in summaries
    /// written before conditioning existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveReport>,
}

/// The measured μ_x as a function of model time, unknown inside gaps.
#[derive(Debug, Clone)]
pub struct MeasuredMu {
    signal: Signal,
    /// Gaps in model time (open intervals).
    gaps: Vec<(f64, f64)>,
}

impl MeasuredMu {
    /// `signal` in model time; `gaps` in file time, shifted by `t0` (the
    /// file's first time stamp, model time 0).
    pub fn new(signal: Signal, gaps: &[Gap], t0: f64) -> Self {
        MeasuredMu {
            signal,
            gaps: gaps.iter().map(|g| (g.from - t0, g.to - t0)).collect(),
        }
    }

    /// μ_x at model time `t`, or `None` inside a gap.
    pub fn at(&self, t: f64) -> Option<f64> {
        if self.gaps.iter().any(|&(a, b)| t > a && t < b) {
            None
        } else {
            Some(self.signal.value(t))
        }
    }
}

/// Accumulates the comparison over the samples of a run.
pub struct ComparisonTracker {
    mu: MeasuredMu,
    compare_from: f64,
    sum_sq: f64,
    max: (f64, f64),
    peak: f64,
    compared: usize,
    excluded: usize,
}

impl ComparisonTracker {
    /// A tracker of the measured `mu` that compares from model time `compare_from` \[s\].
    pub fn new(mu: MeasuredMu, compare_from: f64) -> Self {
        ComparisonTracker {
            mu,
            compare_from,
            sum_sq: 0.0,
            max: (0.0, 0.0),
            peak: 0.0,
            compared: 0,
            excluded: 0,
        }
    }

    /// The comparison so far.
    pub fn finish(
        &self,
        file: &str,
        synthetic: bool,
        cutoff_hz: Option<f64>,
        gaps: &[Gap],
    ) -> Comparison {
        Comparison {
            file: file.to_string(),
            synthetic,
            cutoff_hz,
            rms_difference: (self.sum_sq / self.compared.max(1) as f64).sqrt(),
            max_abs_difference: self.max.0,
            max_abs_difference_time: self.max.1,
            measured_peak: self.peak,
            compare_from: self.compare_from,
            compared_samples: self.compared,
            excluded_samples: self.excluded,
            gaps: gaps.to_vec(),
            target: "F_x over the conditioned drive's F_z".to_string(),
            drive: None,
        }
    }
}

impl Observer for ComparisonTracker {
    fn on_sample(&mut self, _model: &Model, s: &Sample) -> Result<(), ObserverError> {
        match self.mu.at(s.t) {
            Some(m) if s.t >= self.compare_from => {
                let d = force_coefficient(s.obs) - m;
                self.sum_sq += d * d;
                if d.abs() > self.max.0 {
                    self.max = (d.abs(), s.t);
                }
                if m.abs() > self.peak.abs() {
                    self.peak = m;
                }
                self.compared += 1;
            }
            _ => self.excluded += 1,
        }
        Ok(())
    }
}
