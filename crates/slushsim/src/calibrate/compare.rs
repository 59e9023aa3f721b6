//! The compared bandwidth: the model's force coefficient and the measured
//! one are compared after the same zero-phase low-pass (default 20 Hz),
//! the difference kept at every `step`-th sample.
//!
//! ```text
//! r = w ∘ D F (μ_model − μ_x)
//! ```
//!
//! `F` the zero-phase Butterworth of [`crate::measure::filter`] (linear in
//! its input, so `F μ_model − F μ_x`), `D` the decimation to ≈ 5 samples
//! per period of the cut-off. Why: past the breakaway a velocity-weakening
//! contact can stick and slip at ≈ 170 Hz (the reference block with
//! γ_v = 0.8), and compared sample by sample the phase of that oscillation
//! decides the objective; it follows the breakaway instant, which the
//! drive's uncertainty moves by milliseconds, so the objective is rough
//! on the scale of the parameters' standard errors and has its lowest
//! point away from the truth (measured on the 14 s twin with an exact
//! drive: the per-sample fit ended at γ_v = 0.777 with RMS 0.0026 where the
//! truth 0.8 leaves 0.0020, docs/decisions.md, "Calibration"). A tire's
//! measured F_x is the sum over many blocks in different phases, so that
//! oscillation is not in a measurement's content below tens of Hz, while
//! the rise to the peak, the breakaway and the sliding level are.
//!
//! The filtered noise is correlated: its variance per sample is
//! `σ²·Σ h_j²` (h the interior impulse response of `F`, [`Comparison::energy`]),
//! and the parameters' covariance is the sandwich
//! `σ² A⁻¹ Gᵀ G A⁻¹`, `G = Fᵀ Dᵀ (w ∘ J)`, with `Fᵀ = F` (filtfilt's
//! interior operator is symmetric Toeplitz; its ends differ over the
//! padding, which the compared residuals leave out).

use crate::measure::filter::lowpass_zero_phase_padded;

/// The comparison operator `D F` of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Comparison {
    /// Sampling rate of the compared samples \[Hz\].
    pub fs: f64,
    /// Cut-off \[Hz\].
    pub cutoff_hz: f64,
    /// Indices into the window's samples of the compared residuals.
    pub kept: Vec<usize>,
    /// Variance of filtered unit white noise per sample, `Σ h_j²` [-].
    pub energy: f64,
    /// Every how many compared residuals the filtered noise is nearly
    /// independent (autocorrelation below 0.05), for the runs test.
    pub independent_every: usize,
    /// Odd-reflection padding of the filter at each end \[samples\]: four
    /// periods of the cut-off, so that the filter's start-up has died out
    /// before the first compared residual.
    pub pad: usize,
}

impl Comparison {
    /// The comparison at `cutoff_hz` of `n` samples at `fs` \[Hz\]; `None`
    /// when the cut-off is not below a quarter of the sampling rate (the
    /// samples are then compared one by one) or the samples are too few.
    pub fn new(n: usize, fs: f64, cutoff_hz: f64) -> Option<Comparison> {
        if !(cutoff_hz > 0.0 && cutoff_hz < 0.25 * fs) || n < 200 {
            return None;
        }
        let step = ((fs / (5.0 * cutoff_hz)).floor() as usize).max(1);
        // the ends are left out over two periods of the cut-off: the
        // padding's odd reflection offsets the signal by twice its end value,
        // which the filter spreads into the data over a few time constants
        // 1/(2π f_c) (measured: 6 times the noise variance over the last
        // 0.5 s at 20 Hz without this; 2.6e-3 of a unit sine's amplitude one
        // period from the end, 1e-4 at two)
        let edge = (2.0 * fs / cutoff_hz).ceil() as usize;
        if n < 4 * edge + 20 * step {
            return None;
        }
        let kept: Vec<usize> = (edge..n - edge).step_by(step).collect();
        let pad = (2 * edge).min(n - 1);
        // the interior impulse response, from an impulse far from both ends
        let len = 4001.min(n.max(401));
        let mut e = vec![0.0; len];
        e[len / 2] = 1.0;
        let h = lowpass_zero_phase_padded(&e, fs, cutoff_hz, pad.min(len - 1)).ok()?;
        let energy: f64 = h.iter().map(|v| v * v).sum();
        let autocorr = |lag: usize| -> f64 {
            h.iter()
                .zip(&h[lag.min(h.len())..])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / energy
        };
        let independent_every = (1..=50)
            .find(|&j| autocorr(j * step).abs() < 0.05)
            .unwrap_or(50);
        Some(Comparison {
            fs,
            cutoff_hz,
            kept,
            energy,
            independent_every,
            pad,
        })
    }

    /// `D F x` for `x` of the window's length.
    pub(crate) fn project(&self, x: &[f64]) -> Vec<f64> {
        match lowpass_zero_phase_padded(x, self.fs, self.cutoff_hz, self.pad) {
            Ok(f) => self.kept.iter().map(|&k| f[k]).collect(),
            Err(_) => self.kept.iter().map(|&k| x[k]).collect(),
        }
    }

    /// `Fᵀ Dᵀ r` (with `Fᵀ = F`) for `r` of the compared residuals' length,
    /// into `n` samples.
    pub fn back(&self, r: &[f64], n: usize) -> Vec<f64> {
        let mut u = vec![0.0; n];
        for (j, &k) in self.kept.iter().enumerate() {
            u[k] = r[j];
        }
        lowpass_zero_phase_padded(&u, self.fs, self.cutoff_hz, self.pad).unwrap_or(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::synth::Rng;

    /// The filtered noise variance is σ²·energy (checked on 200 000 samples
    /// of white noise, within 3 %), a 170 Hz oscillation is gone, a 2 Hz
    /// one passes, and 1 kHz at 20 Hz keeps every 10th sample.
    #[test]
    fn filtered_noise_and_what_passes() {
        let fs = 1000.0;
        let c = Comparison::new(200_000, fs, 20.0).unwrap();
        assert_eq!(c.kept[1] - c.kept[0], 10);
        assert_eq!(c.kept[0], 100);
        let mut rng = Rng(9);
        let e: Vec<f64> = (0..200_000).map(|_| rng.normal()).collect();
        let f = c.project(&e);
        let var = f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64;
        assert!((var / c.energy - 1.0).abs() < 0.03, "{var} vs {}", c.energy);
        let small = Comparison::new(2000, fs, 20.0).unwrap();
        let osc: Vec<f64> = (0..2000)
            .map(|k| (2.0 * std::f64::consts::PI * 170.0 * k as f64 / fs).sin())
            .collect();
        let pr = small.project(&osc);
        let (k, worst) =
            pr.iter().enumerate().fold(
                (0, 0.0f64),
                |a, (k, v)| if v.abs() > a.1 { (k, v.abs()) } else { a },
            );
        assert!(
            worst < 1e-3,
            "170 Hz left at {worst} at {k} of {} (sample {})",
            pr.len(),
            small.kept[k]
        );
        let slow: Vec<f64> = (0..2000)
            .map(|k| (2.0 * std::f64::consts::PI * 2.0 * k as f64 / fs).sin())
            .collect();
        let p = small.project(&slow);
        for (j, &k) in small.kept.iter().enumerate().skip(10).take(150) {
            assert!((p[j] - slow[k]).abs() < 1e-3);
        }
        assert!(Comparison::new(2000, fs, 300.0).is_none());
    }
}
