//! The model's force coefficient over slip, `μ̄(S_x)`, from the passages of
//! a rolling run (docs/model.md §17): its peak, its slope near zero slip,
//! its value at zero slip (the offset of ground-referenced layer damping), a
//! Magic Formula fit (reusing [`crate::measure::fit`]) and the comparison
//! with a measured `μ_x(S_x)`.

use serde::{Deserialize, Serialize};

use super::{Passage, RollingResult};
use crate::measure::fit::{FitError, FitResult, MagicFormula, fit_magic_formula};

/// Slip range from zero over which the slip stiffness is fitted [-].
pub(crate) const STIFFNESS_SLIP_WINDOW: f64 = 0.02;

/// Peak and small-slip behaviour of `μ̄(S_x)`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CurveSummary {
    /// Peak of μ̄ over the passages [-]: the μ̄ of largest magnitude, with
    /// its sign (negative for a braking ramp), at the first of equal
    /// magnitudes; as a sliding run's `peak_force_coefficient`.
    pub peak_mu_bar: f64,
    /// Slip of that passage [-].
    pub peak_slip: f64,
    /// Revolution index of that passage [-].
    pub peak_index: usize,
    /// Slip stiffness dμ̄/dS_x near zero slip [-]: slope of the least-squares
    /// line through the passages with |S_x| ≤ 0.02 (at least the three of
    /// smallest |S_x|); `None` with fewer than two passages.
    pub slip_stiffness: Option<f64>,
    /// μ̄ at S_x = 0 of that line [-]: 0 without ground-referenced layer
    /// damping, its offset with it.
    pub mu_bar_at_zero_slip: Option<f64>,
    /// Passages in that fit [-].
    pub stiffness_points: usize,
}

impl CurveSummary {
    /// From the passages (in any order).
    pub fn new(passages: &[Passage]) -> Self {
        let (peak_mu_bar, peak_slip, peak_index) =
            crate::peak::index(passages.iter().map(|p| p.mu_bar))
                .map(|k| &passages[k])
                .map(|p| (p.mu_bar, p.slip, p.index))
                .unwrap_or((f64::NAN, f64::NAN, 0));
        let mut near: Vec<&Passage> = passages
            .iter()
            .filter(|p| p.slip.abs() <= STIFFNESS_SLIP_WINDOW)
            .collect();
        if near.len() < 3 {
            near = passages.iter().collect();
            near.sort_by(|a, b| a.slip.abs().total_cmp(&b.slip.abs()));
            near.truncate(3);
        }
        let line = least_squares_line(
            &near.iter().map(|p| p.slip).collect::<Vec<_>>(),
            &near.iter().map(|p| p.mu_bar).collect::<Vec<_>>(),
        );
        CurveSummary {
            peak_mu_bar,
            peak_slip,
            peak_index,
            slip_stiffness: line.map(|l| l.1),
            mu_bar_at_zero_slip: line.map(|l| l.0),
            stiffness_points: near.len(),
        }
    }
}

/// Slip-angle range from zero over which the cornering stiffness is
/// fitted \[deg\] (docs/model.md §18).
pub const CORNERING_ANGLE_WINDOW: f64 = 1.0;

/// The lateral characteristic of a planar rolling run (docs/model.md §18):
/// peak μ̄_y and the cornering stiffness per unit load at α → 0.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LateralSummary {
    /// μ̄_y of largest magnitude over the passages, with its sign [-].
    pub peak_mu_bar_y: f64,
    /// Slip angle of that passage \[deg\].
    pub peak_slip_angle: f64,
    /// Revolution index of that passage [-].
    pub peak_index: usize,
    /// Cornering stiffness per unit load `C_Fα/F_z = dμ̄_y/dα` at α → 0
    /// [1/rad]: slope of the least-squares line of μ̄_y against α (in rad)
    /// through the passages with |α| ≤ 1° (at least the three of smallest
    /// |α|). Negative in ISO 8855 (F_y < 0 for α > 0), as PKY1 in a `.tir`
    /// file. `None` when the passages' slip angles do not spread.
    pub cornering_stiffness: Option<f64>,
    /// μ̄_y of that line at α = 0 [-].
    pub mu_bar_y_at_zero_angle: Option<f64>,
    /// Passages in that fit [-].
    pub stiffness_points: usize,
    /// Largest |κ| among those passages [-]: the stiffness is the pure
    /// cornering one only where this is ≈ 0.
    pub stiffness_max_slip: f64,
    /// Largest |α| among those passages \[deg\]: beyond
    /// [`CORNERING_ANGLE_WINDOW`] (fewer than three passages inside it) the
    /// slope is a secant of the saturating curve, not the slope at α → 0.
    #[serde(default)]
    pub stiffness_max_angle: f64,
}

impl LateralSummary {
    /// From the passages of a planar run (in any order).
    pub fn new(passages: &[Passage]) -> Self {
        let (peak_mu_bar_y, peak_slip_angle, peak_index) =
            crate::peak::index(passages.iter().map(|p| p.mu_bar_y))
                .map(|k| &passages[k])
                .map(|p| (p.mu_bar_y, p.slip_angle, p.index))
                .unwrap_or((f64::NAN, f64::NAN, 0));
        let (a, mu) = (
            passages.iter().map(|p| p.slip_angle).collect::<Vec<_>>(),
            passages.iter().map(|p| p.mu_bar_y).collect::<Vec<_>>(),
        );
        let (line, near) = small_angle_line(&a, &mu);
        let stiffness_max_slip = near
            .iter()
            .map(|&k| passages[k].slip.abs())
            .fold(0.0, f64::max);
        let stiffness_max_angle = near
            .iter()
            .map(|&k| passages[k].slip_angle.abs())
            .fold(0.0, f64::max);
        LateralSummary {
            stiffness_max_slip,
            stiffness_max_angle,
            peak_mu_bar_y,
            peak_slip_angle,
            peak_index,
            cornering_stiffness: line.map(|l| l.1),
            mu_bar_y_at_zero_angle: line.map(|l| l.0),
            stiffness_points: near.len(),
        }
    }
}

/// The least-squares line `(intercept, slope per rad)` of `mu` against the
/// slip angles `alpha` \[deg\] with |α| ≤ [`CORNERING_ANGLE_WINDOW`] (at least
/// the three of smallest |α|), and the indices of the points it has.
pub(crate) fn small_angle_line(alpha: &[f64], mu: &[f64]) -> (Option<(f64, f64)>, Vec<usize>) {
    let mut near: Vec<usize> = (0..alpha.len())
        .filter(|&k| alpha[k].abs() <= CORNERING_ANGLE_WINDOW)
        .collect();
    if near.len() < 3 {
        near = (0..alpha.len()).collect();
        near.sort_by(|&a, &b| alpha[a].abs().total_cmp(&alpha[b].abs()));
        near.truncate(3);
    }
    let x: Vec<f64> = near.iter().map(|&k| alpha[k].to_radians()).collect();
    let y: Vec<f64> = near.iter().map(|&k| mu[k]).collect();
    (least_squares_line(&x, &y), near)
}

/// `(intercept, slope)` of the least-squares line, `None` if `x` does not
/// spread.
fn least_squares_line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    if x.len() < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx <= 1e-30 {
        return None;
    }
    let slope = sxy / sxx;
    Some((my - slope * mx, slope))
}

/// Magic Formula fit of the run's `μ̄(S_x)`; `shifts` also fits S_h, S_v
/// (the zero-slip offset of ground-referenced layer damping is an S_v).
/// Passages whose slips do not spread (a slip-angle sweep at constant κ)
/// determine no curve: [`FitError::Singular`], not a fit to noise.
pub fn fit(result: &RollingResult, shifts: bool) -> Result<FitResult, FitError> {
    let (s, mu) = result.mu_slip();
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if s.len() > 1 && ((hi - lo).is_nan() || hi - lo <= 1e-6) {
        return Err(FitError::Singular);
    }
    fit_magic_formula(&s, &mu, shifts)
}

/// The rolling contact against a measurement: each passage's μ̄ against
/// the measured μ_x averaged over that passage's contact time
/// `[t_k, t_k + t_c]` (the nearest sample where none falls inside), as a
/// drum measures a rolling tire and as `calibrate --compare mu_bar` fits
/// it. The measured peak is the data's (of those means), not a curve's.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredComparison {
    /// Measured μ_x averaged over each passage's contact time, in passage order [-].
    pub measured: Vec<f64>,
    /// RMS of μ̄_k − (measured mean)_k over the passages [-].
    pub rms_difference: f64,
    /// Noise of a passage's measured mean: the noise of μ_x from its second
    /// differences over the square root of the samples a passage averages [-].
    pub noise: f64,
    /// Peak of the measured passage means: the value of largest magnitude
    /// with its sign, as [`CurveSummary::peak_mu_bar`] [-].
    pub measured_peak: f64,
    /// Its slip [-].
    pub measured_peak_slip: f64,
    /// Model peak μ̄ − measured peak [-].
    pub peak_difference: f64,
    /// Slip of the model's peak − slip of the measured peak [-].
    pub peak_slip_difference: f64,
    /// The measurement's Magic Formula fit (over all its samples), drawn as
    /// a curve through the data; `None` where that fit did not converge or
    /// does not determine its coefficients.
    pub measured_fit: Option<MagicFormula>,
}

impl MeasuredComparison {
    /// Compares the passages with the measured μ_x at the sample times `t`
    /// (model time) and values `mu_x`, and keeps the measurement's Magic
    /// Formula fit for the figure, if there is one.
    pub fn new(
        result: &RollingResult,
        t: &[f64],
        mu_x: &[f64],
        measured_fit: Option<MagicFormula>,
    ) -> Self {
        let mut counts = Vec::with_capacity(result.passages.len());
        let measured: Vec<f64> = result
            .passages
            .iter()
            .map(|p| {
                let (a, b) = (p.start, p.start + p.duration);
                let from = t.partition_point(|&x| x < a);
                let to = t.partition_point(|&x| x <= b);
                if to > from {
                    counts.push((to - from) as f64);
                    mu_x[from..to].iter().sum::<f64>() / (to - from) as f64
                } else {
                    counts.push(1.0);
                    let mid = 0.5 * (a + b);
                    let k = t.partition_point(|&x| x < mid).min(t.len() - 1);
                    let k = if k > 0 && mid - t[k - 1] < t[k] - mid {
                        k - 1
                    } else {
                        k
                    };
                    mu_x[k]
                }
            })
            .collect();
        let n = measured.len().max(1) as f64;
        let rms = (result
            .passages
            .iter()
            .zip(&measured)
            .map(|(p, m)| (p.mu_bar - m).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        let mean_count = counts.iter().sum::<f64>() / n;
        let noise = crate::measure::noise::noise_sd(mu_x) / mean_count.max(1.0).sqrt();
        let lo = result
            .passages
            .iter()
            .map(|p| p.slip)
            .fold(f64::INFINITY, f64::min);
        // the peak by magnitude with its sign, as the model's (braking: < 0),
        // the first of equal magnitudes (crate::peak); NaN without passages
        let (peak, peak_slip) = crate::peak::index(measured.iter().copied())
            .map_or((f64::NAN, lo), |k| (measured[k], result.passages[k].slip));
        MeasuredComparison {
            measured,
            rms_difference: rms,
            noise,
            measured_peak: peak,
            measured_peak_slip: peak_slip,
            peak_difference: result.curve.peak_mu_bar - peak,
            peak_slip_difference: result.curve.peak_slip - peak_slip,
            measured_fit,
        }
    }

    /// A warning when the model's μ̄ differs from the measured means by
    /// more than 3 times their noise (RMS), or its peak by more than 3
    /// times it.
    pub fn warning(&self) -> Option<String> {
        let ratio = self.rms_difference / self.noise.max(1e-5);
        (ratio > 3.0).then(|| {
            format!(
                "the model's mu_bar differs from the measured mu_x (averaged over each passage's contact time) by RMS {:.4}, {ratio:.0} times the noise of those means ({:.1e}); its peak {:+.4} from the measured {:.4}: the model does not reproduce this test",
                self.rms_difference, self.noise, self.peak_difference, self.measured_peak
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A passage's measured value is the mean of the samples inside its
    /// contact time [t_k, t_k + t_c], by hand: samples 0.10, 0.20, 0.30 at
    /// 0, 0.004, 0.008 s inside the first passage (0 to 0.01 s) give 0.2;
    /// a passage with no sample inside takes the nearest one; RMS, noise
    /// and the warning follow.
    #[test]
    fn a_passage_is_compared_with_the_mean_of_its_samples() {
        let passages = vec![passage(0, 0.0, 0.2), passage(1, 0.1, 0.5)];
        let result = RollingResult {
            passages: passages.clone(),
            revolutions: 2,
            contact_length: 0.1,
            stats: Default::default(),
            solve_wall_s: 0.0,
            curve: CurveSummary::new(&passages),
            planar: false,
            lateral: None,
        };
        let t = [0.0, 0.004, 0.008, 0.5, 1.3];
        let mu = [0.1, 0.2, 0.3, 0.9, 0.3];
        let c = MeasuredComparison::new(&result, &t, &mu, None);
        assert!((c.measured[0] - 0.2).abs() < 1e-15);
        // passage 1 is 1.0 to 1.01 s: no sample inside, the nearest is 1.3
        assert_eq!(c.measured[1], 0.3);
        assert!((c.rms_difference - 0.02f64.sqrt()).abs() < 1e-12);
        // the warning from 3 times the noise of a passage mean on
        let quiet = MeasuredComparison {
            noise: 0.05,
            ..c.clone()
        };
        assert!(quiet.warning().is_none(), "{quiet:?}");
        let noisy = MeasuredComparison {
            noise: 0.04,
            ..c.clone()
        };
        assert!(
            noisy.warning().unwrap().contains("4 times the noise"),
            "{:?}",
            noisy.warning()
        );
    }

    #[test]
    fn line_through_exact_points() {
        let x = [0.0, 0.01, 0.02];
        let y: Vec<f64> = x.iter().map(|s| 0.1 + 0.5 * s).collect();
        let (a, b) = least_squares_line(&x, &y).unwrap();
        assert!((a - 0.1).abs() < 1e-14 && (b - 0.5).abs() < 1e-12);
        assert!(least_squares_line(&[0.01, 0.01], &[1.0, 2.0]).is_none());
    }

    fn passage(index: usize, slip: f64, mu_bar: f64) -> Passage {
        Passage {
            index,
            start: index as f64,
            duration: 0.01,
            slip,
            drum_speed: 10.0,
            tire_speed: 10.0 * (1.0 + slip),
            mean_load: 100.0,
            height: 0.04,
            mu_bar,
            slip_angle: 0.0,
            mu_bar_y: 0.0,
            aligning_moment: 0.0,
            trail: None,
            peak_coefficient: mu_bar,
            sliding_fraction: 0.0,
            heat_per_layer: vec![],
            contact_heat: 0.0,
            energy_residual: 0.0,
            relative_residual: 0.0,
            stats: Default::default(),
        }
    }

    /// The cornering stiffness is the slope per rad of μ̄_y against α over
    /// |α| ≤ 1° (a line by hand: μ̄_y = 0.002 − 3.0·α[rad]), the peak the
    /// μ̄_y of largest magnitude with its sign.
    #[test]
    fn cornering_stiffness_is_the_small_angle_slope_per_radian() {
        let line = |a: f64| 0.002 - 3.0 * a.to_radians();
        let angles = [-0.8, -0.2, 0.0, 0.5, 1.0, 4.0, 8.0];
        let passages: Vec<Passage> = angles
            .iter()
            .enumerate()
            .map(|(k, &a)| Passage {
                slip_angle: a,
                // saturating beyond the window, which the fit must not see
                mu_bar_y: if a > 1.0 { -0.05 - 0.001 * a } else { line(a) },
                ..passage(k, 0.0, 0.1)
            })
            .collect();
        let s = LateralSummary::new(&passages);
        assert_eq!((s.stiffness_points, s.stiffness_max_angle), (5, 1.0));
        assert!((s.cornering_stiffness.unwrap() + 3.0).abs() < 1e-12);
        assert!((s.mu_bar_y_at_zero_angle.unwrap() - 0.002).abs() < 1e-15);
        assert_eq!(
            (s.peak_mu_bar_y, s.peak_slip_angle, s.peak_index),
            (-0.058, 8.0, 6)
        );
        // no spread in α: no stiffness
        let flat: Vec<Passage> = (0..3).map(|k| passage(k, 0.0, 0.1)).collect();
        assert!(LateralSummary::new(&flat).cornering_stiffness.is_none());
        // fewer than three passages inside 1°: the three of smallest |α|,
        // and the summary says how far out they reach
        let far: Vec<Passage> = [0.5, 4.0, 8.0, -6.0]
            .iter()
            .enumerate()
            .map(|(k, &a)| Passage {
                slip_angle: a,
                mu_bar_y: line(a),
                ..passage(k, 0.0, 0.1)
            })
            .collect();
        let s = LateralSummary::new(&far);
        assert_eq!((s.stiffness_points, s.stiffness_max_angle), (3, 6.0));
        assert!((s.cornering_stiffness.unwrap() + 3.0).abs() < 1e-12);
    }

    /// A braking ramp (S_x < 0, μ̄ < 0) peaks at its μ̄ of largest magnitude,
    /// negative, as a sliding run's `peak_force_coefficient`; the mirrored
    /// driving ramp at the same |μ̄| with a + sign; of two equal magnitudes the
    /// first passage counts. The same rule for the measured peak, with and
    /// without a fit.
    #[test]
    fn the_peak_of_a_braking_ramp_is_its_largest_magnitude_with_its_sign() {
        // (slip, μ̄): a rise to |μ̄| = 0.3 at |S| = 0.1, a fall, and the same
        // magnitude again later
        let curve = [(0.0, 0.0), (0.05, 0.2), (0.1, 0.3), (0.2, 0.25), (0.3, 0.3)];
        for sign in [1.0, -1.0] {
            let passages: Vec<Passage> = curve
                .iter()
                .enumerate()
                .map(|(k, &(s, m))| passage(k, sign * s, sign * m))
                .collect();
            let c = CurveSummary::new(&passages);
            assert_eq!(
                (c.peak_mu_bar, c.peak_slip, c.peak_index),
                (sign * 0.3, sign * 0.1, 2),
                "sign {sign}"
            );
            let result = RollingResult {
                passages: passages.clone(),
                revolutions: passages.len(),
                contact_length: 0.1,
                stats: Default::default(),
                solve_wall_s: 0.0,
                curve: c.clone(),
                planar: false,
                lateral: None,
            };
            // measured μ_x at the passage starts t = 0, 1, …: 0.9·the model's
            let t: Vec<f64> = (0..passages.len()).map(|k| k as f64).collect();
            let mu: Vec<f64> = curve.iter().map(|&(_, m)| 0.9 * sign * m).collect();
            let cmp = MeasuredComparison::new(&result, &t, &mu, None);
            assert!((cmp.measured_peak - sign * 0.27).abs() < 1e-12, "{cmp:?}");
            assert_eq!(cmp.measured_peak_slip, sign * 0.1, "sign {sign}");
            assert!((cmp.peak_difference - sign * 0.03).abs() < 1e-12);
            // a Magic Formula fit is drawn, not compared: the measured peak
            // stays the data's (a poor fit's peak would misreport it)
            let fit = MagicFormula {
                b: 10.0,
                c: 1.6,
                d: 0.3,
                e: 0.0,
                sh: 0.0,
                sv: 0.0,
            };
            let with_fit = MeasuredComparison::new(&result, &t, &mu, Some(fit));
            assert_eq!(with_fit.measured_peak, cmp.measured_peak);
            assert_eq!(with_fit.measured_fit, Some(fit));
        }
    }
}
