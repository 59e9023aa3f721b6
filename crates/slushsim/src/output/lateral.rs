//! The lateral characteristic of a planar continuous run (docs/model.md
//! §18), from its samples: the peak of μ_y = F_y/F_n and the cornering
//! stiffness per unit load at α → 0, for `summary.json`.
//!
//! The cornering stiffness is the slope `dμ_y/dα` [1/rad] of the
//! least-squares line of μ_y against α (in rad) through the samples with
//! |α| ≤ 1° ([`crate::rolling::curve::CORNERING_ANGLE_WINDOW`]), accumulated
//! as sums while the run streams. It needs a slip angle that passes through
//! that window (a ramp or table from 0); at a constant α it is `None`.
//! Negative in ISO 8855 (F_y < 0 for α > 0), as PKY1 in a `.tir` file.

use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::rolling::curve::CORNERING_ANGLE_WINDOW;
use crate::run::{Observer, ObserverError, Sample};

/// `summary.json`'s record of a planar run's lateral force.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LateralRunSummary {
    /// μ_y = F_y/F_n of largest magnitude over the samples, with its sign [-].
    pub peak_mu_y: f64,
    /// Its time \[s\], slip angle \[deg\] and longitudinal slip κ [-].
    pub peak_time: f64,
    /// Slip angle at the peak \[deg\].
    pub peak_slip_angle: f64,
    /// Longitudinal slip κ at the peak [-].
    pub peak_slip: f64,
    /// Cornering stiffness per unit load `C_Fα/F_z = dμ_y/dα` at α → 0
    /// [1/rad] (see the module docs); `None` without samples at |α| ≤ 1° that
    /// spread in α.
    pub cornering_stiffness: Option<f64>,
    /// μ_y of that line at α = 0 [-].
    pub mu_y_at_zero_angle: Option<f64>,
    /// Samples in that fit [-].
    pub stiffness_samples: usize,
    /// Largest |κ| among those samples [-]: the stiffness is the pure
    /// cornering one only where this is ≈ 0.
    pub stiffness_max_slip: f64,
}

/// Collects [`LateralRunSummary`] from the samples of a run (an
/// [`Observer`]; a no-op on a 1D model).
#[derive(Debug, Clone, Default)]
pub struct LateralTracker {
    peak: Option<(f64, f64, f64, f64)>,
    /// n, Σx, Σy, Σx², Σxy of the small-angle samples (x = α \[rad\], y = μ_y).
    sums: [f64; 5],
    max_slip: f64,
}

impl LateralTracker {
    /// A tracker that has seen no sample.
    pub fn new() -> Self {
        LateralTracker::default()
    }

    /// The summary (`None` if no planar sample was seen).
    pub fn finish(&self) -> Option<LateralRunSummary> {
        let (peak_mu_y, peak_time, peak_slip_angle, peak_slip) = self.peak?;
        let [n, sx, sy, sxx, sxy] = self.sums;
        let line = (n >= 3.0)
            .then(|| {
                let (mx, my) = (sx / n, sy / n);
                let var = sxx / n - mx * mx;
                // spread in α of at least 1e-6 rad, beyond the sums' rounding
                (var > 1e-12 && var > 1e-9 * mx * mx).then(|| {
                    let slope = (sxy / n - mx * my) / var;
                    (my - slope * mx, slope)
                })
            })
            .flatten();
        Some(LateralRunSummary {
            peak_mu_y,
            peak_time,
            peak_slip_angle,
            peak_slip,
            cornering_stiffness: line.map(|l| l.1),
            mu_y_at_zero_angle: line.map(|l| l.0),
            stiffness_samples: n as usize,
            stiffness_max_slip: self.max_slip,
        })
    }

    /// The warnings the summary's numbers need: a cornering stiffness taken
    /// away from κ = 0 (combined slip).
    pub fn warnings(&self) -> Vec<String> {
        match self.finish() {
            Some(s) if s.cornering_stiffness.is_some() && s.stiffness_max_slip > 0.01 => {
                vec![format!(
                    "the cornering stiffness dmu_y/dalpha at alpha -> 0 is taken at a longitudinal slip up to \
                     |kappa| = {:.3}, not at kappa = 0: it is that of combined slip, not the pure cornering stiffness",
                    s.stiffness_max_slip
                )]
            }
            _ => Vec::new(),
        }
    }
}

impl Observer for LateralTracker {
    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        if !model.is_planar() {
            return Ok(());
        }
        let inp = &s.obs.inputs;
        let mu_y = s.obs.lateral.contact_force / inp.load;
        let alpha = inp.slip_angle.to_degrees();
        if self.peak.is_none_or(|(p, ..)| mu_y.abs() > p.abs()) {
            self.peak = Some((mu_y, s.t, alpha, inp.slip));
        }
        if alpha.abs() <= CORNERING_ANGLE_WINDOW {
            let x = inp.slip_angle;
            let [n, sx, sy, sxx, sxy] = &mut self.sums;
            *n += 1.0;
            *sx += x;
            *sy += mu_y;
            *sxx += x * x;
            *sxy += x * mu_y;
            self.max_slip = self.max_slip.max(inp.slip.abs());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ModelParams, SignalSpec};
    use crate::run::{RunOptions, run};
    use crate::solver::SolverOptions;

    /// A slow α ramp from 0 at κ = 0: the peak is the sample of largest
    /// |μ_y|, negative for α > 0, and the small-angle slope is negative and
    /// that of the samples' own line (by hand from the recorded columns).
    #[test]
    fn the_cornering_stiffness_is_the_slope_of_the_small_angle_samples() {
        let mut p = ModelParams::default();
        p.drive.slip = Some(SignalSpec::constant(0.0));
        p.drive.slip_angle = Some(SignalSpec::Ramp {
            from: 0.0,
            to: 6.0,
            t_start: 0.0,
            t_end: None,
        });
        let ro = RunOptions {
            duration: 6.0,
            output_interval: 1e-2,
        };
        let m = Model::new(p, ro.duration).unwrap();
        let mut lat = LateralTracker::new();
        let mut rec =
            crate::output::table::TableRecorder::new(crate::output::TableShape::of(&m), Vec::new());
        let list: Vec<&mut dyn Observer> = vec![&mut lat, &mut rec];
        run(
            &m,
            &ro,
            &SolverOptions::default(),
            &mut crate::run::Observers(list),
        )
        .unwrap();
        let s = lat.finish().unwrap();
        let t = rec.finish();
        let (a, mu) = (t.get("alpha").unwrap(), t.get("mu_y").unwrap());
        let k = (0..mu.len())
            .max_by(|&i, &j| mu[i].abs().total_cmp(&mu[j].abs()))
            .unwrap();
        assert_eq!((s.peak_mu_y, s.peak_slip_angle), (mu[k], a[k]));
        assert!(s.peak_mu_y < -0.05, "{}", s.peak_mu_y);
        let near: Vec<usize> = (0..a.len()).filter(|&i| a[i].abs() <= 1.0).collect();
        assert_eq!(s.stiffness_samples, near.len());
        let x: Vec<f64> = near.iter().map(|&i| a[i].to_radians()).collect();
        let y: Vec<f64> = near.iter().map(|&i| mu[i]).collect();
        let (mx, my) = (
            x.iter().sum::<f64>() / x.len() as f64,
            y.iter().sum::<f64>() / y.len() as f64,
        );
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
        let want = sxy / sxx;
        let got = s.cornering_stiffness.unwrap();
        assert!(
            want < 0.0 && (got - want).abs() < 1e-9 * want.abs(),
            "{got} vs {want}"
        );
        assert_eq!(s.stiffness_max_slip, 0.0);
        assert!(lat.warnings().is_empty());
    }
}
