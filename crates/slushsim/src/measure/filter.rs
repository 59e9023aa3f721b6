//! Zero-phase low-pass filtering: a 2nd-order Butterworth section (bilinear
//! transform with pre-warping) run forward and backward, as SciPy's
//! `filtfilt`. The forward–backward pass cancels the phase and squares the
//! magnitude response: `|H(f)|² = 1/(1 + (f/f_c)⁴)` per pass, so the
//! combined gain at the cut-off is 1/2 (−6 dB) and the roll-off −80 dB/decade.
//! Ends are padded by odd reflection so that the filter starts and ends
//! without a jump: [`DEFAULT_PADDING`] = 18 samples, which is SciPy's
//! `filtfilt(b, a, x, padlen=18)`. SciPy's own default for a biquad is
//! `padlen = 3·max(len(a), len(b)) = 9`; [`lowpass_zero_phase_padded`] takes
//! the padding as an argument (9 reproduces SciPy's default). Both are tested
//! against SciPy's output (crates/slushsim/tests/it/scipy.rs, values from
//! tests/reference/scipy_known.py); 18 stays the default so that existing
//! analyses do not change (docs/decisions.md).

use thiserror::Error;

/// Why a channel could not be low-pass filtered.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    /// The cut-off is not a finite number > 0 below the Nyquist frequency.
    #[error(
        "cut-off {} Hz must be a finite number > 0 and below the Nyquist frequency {nyquist:.3} Hz of the sampling", crate::model::Num(*.cutoff)
    )]
    BadCutoff {
        /// The cut-off given \[Hz\].
        cutoff: f64,
        /// Half the sampling rate \[Hz\].
        nyquist: f64,
    },
    /// Too few samples for the filter.
    #[error("filtering needs at least {need} samples, got {got}")]
    TooShort {
        /// Samples needed.
        need: usize,
        /// Samples given.
        got: usize,
    },
}

/// Biquad coefficients `b0, b1, b2, a1, a2` (a0 = 1).
fn butterworth2(cutoff: f64, fs: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * cutoff / fs).tan();
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let norm = 1.0 / (1.0 + k / q + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - k / q + k * k) * norm,
    ]
}

fn pass(c: &[f64; 5], x: &[f64]) -> Vec<f64> {
    let [b0, b1, b2, a1, a2] = *c;
    let mut y = vec![0.0; x.len()];
    // steady-state initial conditions for a constant input x[0]
    let (mut z1, mut z2);
    {
        let x0 = x[0];
        // direct form II transposed steady state: y = x0 (DC gain 1)
        z1 = x0 - b0 * x0;
        z2 = b2 * x0 - a2 * x0;
    }
    for (i, &xi) in x.iter().enumerate() {
        let yi = b0 * xi + z1;
        z1 = b1 * xi - a1 * yi + z2;
        z2 = b2 * xi - a2 * yi;
        y[i] = yi;
    }
    y
}

/// Odd-reflection padding of [`lowpass_zero_phase`] at each end \[samples\].
pub const DEFAULT_PADDING: usize = 18;

/// Zero-phase Butterworth low-pass of `x` sampled at `fs` \[Hz\], cut-off
/// `cutoff` \[Hz\], with [`DEFAULT_PADDING`].
pub fn lowpass_zero_phase(x: &[f64], fs: f64, cutoff: f64) -> Result<Vec<f64>, FilterError> {
    lowpass_zero_phase_padded(x, fs, cutoff, DEFAULT_PADDING)
}

/// [`lowpass_zero_phase`] with `pad` samples of odd reflection at each end
/// (SciPy's `filtfilt(b, a, x, padlen=pad)`; `x` needs more than `pad` samples).
pub fn lowpass_zero_phase_padded(
    x: &[f64],
    fs: f64,
    cutoff: f64,
    pad: usize,
) -> Result<Vec<f64>, FilterError> {
    let nyquist = 0.5 * fs;
    if !(cutoff.is_finite() && cutoff > 0.0 && cutoff < nyquist) {
        return Err(FilterError::BadCutoff { cutoff, nyquist });
    }
    if x.len() < pad + 1 {
        return Err(FilterError::TooShort {
            need: pad + 1,
            got: x.len(),
        });
    }
    let n = x.len();
    let mut ext = Vec::with_capacity(n + 2 * pad);
    for i in (1..=pad).rev() {
        ext.push(2.0 * x[0] - x[i]);
    }
    ext.extend_from_slice(x);
    for i in 1..=pad {
        ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
    }
    let c = butterworth2(cutoff, fs);
    let mut f = pass(&c, &ext);
    f.reverse();
    let mut b = pass(&c, &f);
    b.reverse();
    Ok(b[pad..pad + n].to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, fs: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin())
            .collect()
    }

    fn amplitude(x: &[f64]) -> f64 {
        // RMS over the middle half, times √2
        let m = &x[x.len() / 4..3 * x.len() / 4];
        (m.iter().map(|v| v * v).sum::<f64>() / m.len() as f64).sqrt() * 2f64.sqrt()
    }

    #[test]
    fn a_sine_well_below_the_cutoff_passes_unchanged_in_phase() {
        let fs = 1000.0;
        let x = sine(2.0, fs, 5000);
        let y = lowpass_zero_phase(&x, fs, 50.0).unwrap();
        // gain 1/(1 + (2/50)^4) ≈ 1 - 2.6e-6, and no phase shift
        let worst = x[500..4500]
            .iter()
            .zip(&y[500..4500])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-4, "{worst}");
    }

    #[test]
    fn a_sine_above_the_cutoff_is_removed() {
        let fs = 1000.0;
        let x = sine(200.0, fs, 5000);
        let y = lowpass_zero_phase(&x, fs, 20.0).unwrap();
        // analogue prototype: 1/(1+(10)^4) ≈ 1e-4 (bilinear warping makes it smaller)
        assert!(amplitude(&y) < 2e-4, "{}", amplitude(&y));
    }

    #[test]
    fn the_cutoff_has_half_gain() {
        let fs = 1000.0;
        let x = sine(25.0, fs, 8000);
        let y = lowpass_zero_phase(&x, fs, 25.0).unwrap();
        assert!((amplitude(&y) - 0.5).abs() < 0.01, "{}", amplitude(&y));
    }

    #[test]
    fn constants_pass_and_bad_cutoffs_are_rejected() {
        let y = lowpass_zero_phase(&[3.0; 100], 100.0, 5.0).unwrap();
        assert!(y.iter().all(|v| (v - 3.0).abs() < 1e-12));
        assert!(matches!(
            lowpass_zero_phase(&[0.0; 100], 100.0, 60.0),
            Err(FilterError::BadCutoff { .. })
        ));
        assert!(matches!(
            lowpass_zero_phase(&[0.0; 5], 100.0, 6.0),
            Err(FilterError::TooShort { .. })
        ));
    }

    /// The reflection needs `pad` samples after the first: a signal of
    /// exactly `pad` samples (or none) is refused with the number needed, one
    /// of `pad + 1` is filtered (a constant passes unchanged).
    #[test]
    fn a_signal_needs_one_sample_more_than_its_padding() {
        for pad in [1, 9, 18, 60] {
            for n in [0, pad - 1, pad] {
                match lowpass_zero_phase_padded(&vec![1.0; n], 100.0, 5.0, pad) {
                    Err(FilterError::TooShort { need, got }) => {
                        assert_eq!((need, got), (pad + 1, n))
                    }
                    other => panic!("pad {pad}, {n} samples: {other:?}"),
                }
            }
            let y = lowpass_zero_phase_padded(&vec![2.0; pad + 1], 100.0, 5.0, pad).unwrap();
            assert_eq!(y.len(), pad + 1);
            assert!(
                y.iter().all(|v| (v - 2.0).abs() < 1e-12),
                "pad {pad}: {y:?}"
            );
        }
        let e = lowpass_zero_phase(&[0.0; 18], 100.0, 5.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("19") && e.contains("18"), "{e}");
    }
}
