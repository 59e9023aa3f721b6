//! The drive is measured too: how much its uncertainty moves the model's
//! compared quantity, sample by sample, and what that does to the fitted
//! parameters (a first-order errors-in-variables treatment).
//!
//! The model is driven by the conditioned drive channels, which differ from
//! the true drive by the conditioning's error (for the spline, the smoother
//! applied to the channel's noise). Where the model output is sensitive to
//! the drive, that error is a model error of the compared quantity: at the
//! breakaway of a velocity-weakening contact the stick–slip transient
//! follows the breakaway instant, which a drive error of 0.03 σ moves by
//! milliseconds, and the model's F_T/F_n there moves by several times the
//! measurement noise (docs/decisions.md, "Calibration").
//!
//! `R` draws `d_r` of the drive from its error distribution
//! ([`crate::measure::Measurement::perturbed_drive`]) are run at the
//! current parameters; their deviations `δ_r = μ(θ; d_r) − μ(θ; d)` give
//!
//! - the drive's variance at each sample, `σ_d,k² = (1/R) Σ_r δ_r,k²`, and
//!   the weights `w_k = b_k / √(1 + σ_d,k²/σ_ε²)` (b_k the sample weight,
//!   σ_ε the measurement noise of μ_x): a sample that the drive's
//!   uncertainty moves by more than the noise counts less, but it is never
//!   left out;
//! - the parameters' deviations `Δu_r = (JᵀJ)⁻¹ Jᵀ (w ∘ δ_r)` (J the
//!   weighted Jacobian in search coordinates): their covariance
//!   `(1/R) Σ_r Δu_r Δu_rᵀ` is the drive's part of the parameters'
//!   uncertainty, with the correlation along the run that an independent
//!   per-sample variance would miss.
//!
//! ## References
//! - Seber G. A. F., Wild C. J. Nonlinear Regression. Wiley 1989, ch. 10
//!   (errors in the explanatory variables).

use rayon::prelude::*;

use super::error::EvalError;
use super::objective::Objective;
use super::result::DriveWeights;
use crate::measure::Measurement;
use crate::measure::condition::DriveReport;

/// The draws' deviations at the compared residuals.
pub(super) struct DriveEffect {
    /// `D F δ_r` of every successful draw (through the compared
    /// bandwidth, not weighted), one vector per draw.
    pub deviations: Vec<Vec<f64>>,
    /// Draws whose drive or model run failed.
    pub failed: usize,
    /// `σ_d,k²` per compared residual.
    pub variance: Vec<f64>,
}

/// Seed of draw `r` of a calibration seeded `seed`.
fn draw_seed(seed: u64, r: usize) -> u64 {
    seed.wrapping_mul(0x2545_F491_4F6C_DD1D)
        .wrapping_add(0x9E37_79B9 * (r as u64 + 1))
}

/// Runs `draws` drive draws at unit-box point `z` of `obj`.
pub(super) fn drive_effect(
    obj: &Objective,
    m: &Measurement,
    report: &DriveReport,
    z: &[f64],
    draws: usize,
    seed: u64,
) -> Result<DriveEffect, EvalError> {
    let theta = obj.values(z);
    let nominal = obj.model_mu(&theta)?;
    let results: Vec<Option<Vec<f64>>> = (0..draws)
        .into_par_iter()
        .map(|r| {
            let d = m
                .perturbed_drive(&obj.base.drive, report, draw_seed(seed, r))
                .ok()?;
            let e = obj.evaluate(&theta, Some(&d), None).ok()?;
            let delta: Vec<f64> = e.mu.iter().zip(&nominal).map(|(a, b)| a - b).collect();
            Some(obj.project(&delta))
        })
        .collect();
    let failed = results.iter().filter(|r| r.is_none()).count();
    let deviations: Vec<Vec<f64>> = results.into_iter().flatten().collect();
    let n = obj.weights.len();
    let mut variance = vec![0.0; n];
    if !deviations.is_empty() {
        for d in &deviations {
            for k in 0..n {
                variance[k] += d[k] * d[k];
            }
        }
        let r = deviations.len() as f64;
        variance.iter_mut().for_each(|v| *v /= r);
    }
    Ok(DriveEffect {
        deviations,
        failed,
        variance,
    })
}

/// The weights `b_k / √(1 + σ_d,k²/σ_ε²)` and their summary.
pub(super) fn weights(
    base: &[f64],
    effect: &DriveEffect,
    noise: f64,
    times: &[f64],
    draws: usize,
) -> (Vec<f64>, DriveWeights) {
    let s2 = noise.max(f64::MIN_POSITIVE).powi(2);
    let w: Vec<f64> = base
        .iter()
        .zip(&effect.variance)
        .map(|(b, v)| b / (1.0 + v / s2).sqrt())
        .collect();
    let low: Vec<usize> = (0..w.len()).filter(|&k| w[k] < 0.5 * base[k]).collect();
    let n = w.len().max(1) as f64;
    let summary = DriveWeights {
        draws,
        failed: effect.failed,
        downweighted: low.len(),
        min_weight: w.iter().cloned().fold(f64::INFINITY, f64::min),
        span: low
            .first()
            .zip(low.last())
            .map(|(&a, &b)| [times[a], times[b]]),
        rms_effect: (effect.variance.iter().sum::<f64>() / n).sqrt(),
    };
    (w, summary)
}

/// The measurement noise σ_ε left in the residuals [-]: the weighted sum
/// of squares less the drive's expected share, over the noise's degrees of
/// freedom, `√((S − Σ w_k² σ_d,k²) / (Σ (w_k/b_k)² − p))` (with no drive
/// draws `√(S/(n − p))`, the plain residual standard deviation).
pub(super) fn residual_noise(
    residuals: &[f64],
    weights: &[f64],
    base: &[f64],
    variance: &[f64],
    p: usize,
) -> f64 {
    let s: f64 = residuals.iter().map(|r| r * r).sum();
    let drive: f64 = weights.iter().zip(variance).map(|(w, v)| w * w * v).sum();
    let share: f64 = weights.iter().zip(base).map(|(w, b)| (w / b).powi(2)).sum();
    ((s - drive).max(0.0) / (share - p as f64).max(1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample the drive moves by 3 σ_ε gets weight 1/√10, one it does not
    /// move keeps its sample weight; the summary names the span.
    #[test]
    fn weights_fall_with_the_drive_variance() {
        let effect = DriveEffect {
            deviations: Vec::new(),
            failed: 1,
            variance: vec![0.0, 9e-6, 0.0, 1e-6],
        };
        let (w, s) = weights(
            &[1.0, 1.0, 2.0, 1.0],
            &effect,
            1e-3,
            &[0.0, 0.1, 0.2, 0.3],
            8,
        );
        assert_eq!(w[0], 1.0);
        assert!((w[1] - 1.0 / 10f64.sqrt()).abs() < 1e-12);
        assert_eq!(w[2], 2.0);
        assert!((w[3] - 1.0 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(s.downweighted, 1);
        assert_eq!(s.span, Some([0.1, 0.1]));
        assert_eq!((s.draws, s.failed), (8, 1));
        assert!((s.rms_effect - (10e-6f64 / 4.0).sqrt()).abs() < 1e-15);
    }
}
