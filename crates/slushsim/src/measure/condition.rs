//! From a measurement's drive channels to the model's drive signals
//! (docs/model.md §10; docs/decisions.md, "Drive conditioning").
//!
//! - [`Conditioning::Spline`] (default): each channel (drum speed, tire
//!   speed, wheel load, dynamic radius) becomes the GCV smoothing spline of
//!   its raw samples ([`super::smooth`]), a C² function of time that the
//!   integrator evaluates itself; a channel whose samples are all equal
//!   becomes that constant. The low-pass cut-off of the analysis does not
//!   enter: GCV assumes independent noise, which filtered samples are not.
//! - [`Conditioning::Raw`]: the samples as they are (the low-pass filtered
//!   ones with a cut-off), monotone cubic (PCHIP) between them; the run
//!   ends a step at every sample instead of rejecting steps across it.
//!   (Straight lines between the samples were measured worse: 231 968
//!   steps with 60 003 rejected against PCHIP's 287 921 and 9 312 for the
//!   14 s, 1 kHz twin, twice the time, because each kink restarts the
//!   fast layer and contact transients.)
//!
//! The compared μ_x is never conditioned: it is the data.

use serde::{Deserialize, Serialize};

use super::smooth::{SmoothError, SmoothFit, SmoothOptions, smoothing_spline};
use super::{Derived, Measurement};
use crate::model::{DriveParams, SignalSpec};

/// How a measurement's drive channels become drive signals.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum Conditioning {
    /// A GCV smoothing spline of every channel (default).
    #[default]
    Spline,
    /// The samples (or the low-pass filtered samples), PCHIP in between.
    Raw,
}

impl Conditioning {
    /// The word of scenario files and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Conditioning::Spline => "spline",
            Conditioning::Raw => "raw",
        }
    }
}

/// What was done to one channel (summary.json, calibration.json).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ChannelReport {
    /// `V_dr`, `V_T`, `F_z`, `R_dyn` or `alpha`.
    pub channel: String,
    /// `spline`, `constant` (every sample equal), `raw` or `filtered`.
    pub method: String,
    /// Knots of the spline (samples of a table) [-].
    pub knots: usize,
    /// The smoothing parameter λ [unit²·s³] (spline only).
    pub lambda: Option<f64>,
    /// Equivalent degrees of freedom of the spline [-] (2: a straight line).
    pub degrees_of_freedom: Option<f64>,
    /// Residual standard deviation of the samples about the spline [unit].
    pub residual_sd: Option<f64>,
    /// Noise level estimated from the raw samples' second differences [unit].
    pub noise_sd: f64,
    /// Whether the spline is a straight line to within 0.1 degree of
    /// freedom (tr A < 2.1): GCV found no curvature above the noise.
    pub straight: bool,
}

/// What conditioning was applied to a measured drive.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DriveReport {
    /// How the channels were conditioned (`[measurement] conditioning`).
    pub conditioning: Conditioning,
    /// The low-pass cut-off of the raw drive's filtered channels \[Hz\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
    /// What was done to each channel.
    pub channels: Vec<ChannelReport>,
}

/// A drive made from a measurement: the signals, the run duration \[s\]
/// (first sample at t = 0) and what was done to each channel.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionedDrive {
    /// The drive signals, time from the first sample.
    pub drive: DriveParams,
    /// The run duration: the last sample's time minus the first's \[s\].
    pub duration: f64,
    /// What was done to each channel.
    pub report: DriveReport,
}

/// A channel as a drive signal, by the spline.
fn spline_channel(
    name: &str,
    t: &[f64],
    y: &[f64],
) -> Result<(SignalSpec, ChannelReport), SmoothError> {
    let noise = super::noise::noise_sd(y);
    if y.iter().all(|v| *v == y[0]) {
        let report = ChannelReport {
            channel: name.into(),
            method: "constant".into(),
            knots: 0,
            lambda: None,
            degrees_of_freedom: None,
            residual_sd: Some(0.0),
            noise_sd: noise,
            straight: true,
        };
        return Ok((SignalSpec::constant(y[0]), report));
    }
    let fit: SmoothFit = smoothing_spline(t, y, &SmoothOptions::default())?;
    let report = ChannelReport {
        channel: name.into(),
        method: "spline".into(),
        knots: fit.spline.t.len(),
        lambda: Some(fit.lambda),
        degrees_of_freedom: Some(fit.edf),
        residual_sd: Some(fit.residual_sd),
        noise_sd: noise,
        straight: fit.edf < 2.1,
    };
    let sp = fit.spline;
    Ok((
        SignalSpec::Spline {
            t: sp.t,
            values: sp.values,
            curvatures: sp.curvatures,
        },
        report,
    ))
}

/// Why a drive could not be conditioned.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("conditioning the drive channel {channel}: {error}")]
pub struct ConditionError {
    /// The channel, e.g. `F_z`.
    pub channel: &'static str,
    /// Why its smoothing spline could not be made.
    pub error: SmoothError,
}

/// A drive channel: its name, raw samples and (for `raw`) filtered samples.
type Channel<'a> = (&'static str, &'a [f64], Option<&'a [f64]>);

/// A channel taken as sampled (or as low-passed, `filtered`): its table
/// signal and report, for [`Conditioning::Raw`].
fn raw_channel(
    name: &'static str,
    t: &[f64],
    raw: &[f64],
    filtered: Option<&[f64]>,
) -> (SignalSpec, ChannelReport) {
    let values = filtered.unwrap_or(raw).to_vec();
    let report = ChannelReport {
        channel: name.into(),
        method: if filtered.is_some() {
            "filtered"
        } else {
            "raw"
        }
        .into(),
        knots: values.len(),
        lambda: None,
        degrees_of_freedom: None,
        residual_sd: None,
        noise_sd: super::noise::noise_sd(raw),
        straight: false,
    };
    (
        SignalSpec::Table {
            t: t.to_vec(),
            values,
        },
        report,
    )
}

impl Measurement {
    /// The drive signals of this measurement (time shifted so that the
    /// first sample is t = 0), conditioned as `how` says; `filtered` (the
    /// low-pass analysis at `cutoff_hz`) is used by [`Conditioning::Raw`]
    /// only.
    pub fn conditioned_drive(
        &self,
        base: &DriveParams,
        how: Conditioning,
        filtered: Option<(&Derived, f64)>,
    ) -> Result<ConditionedDrive, ConditionError> {
        let (filtered, cutoff_hz) = match (how, filtered) {
            (Conditioning::Raw, Some((d, fc))) => (Some(d), Some(fc)),
            _ => (None, None),
        };
        let t0 = self.t[0];
        let t: Vec<f64> = self.t.iter().map(|x| x - t0).collect();
        let duration = t[t.len() - 1];
        let mut channels: Vec<Channel> = vec![
            (
                "V_dr",
                &self.drum_speed,
                filtered.map(|d| d.drum_speed.as_slice()),
            ),
            (
                "V_T",
                &self.tire_speed,
                filtered.map(|d| d.tire_speed.as_slice()),
            ),
            (
                "F_z",
                &self.wheel_load,
                filtered.map(|d| d.wheel_load.as_slice()),
            ),
            ("R_dyn", &self.dynamic_radius, None),
        ];
        // a measured slip angle drives the planar model, conditioned as the
        // others; without one the scenario's slip angle (if any) stays
        // (docs/decisions.md, "Planar model")
        if let Some(a) = &self.slip_angle {
            channels.push(("alpha", a, None));
        }
        let mut specs = Vec::with_capacity(channels.len());
        let mut reports = Vec::with_capacity(channels.len());
        for (name, raw, filt) in channels {
            let (spec, report) = match how {
                Conditioning::Spline => {
                    spline_channel(name, &t, raw).map_err(|error| ConditionError {
                        channel: name,
                        error,
                    })?
                }
                Conditioning::Raw => raw_channel(name, &t, raw, filt),
            };
            specs.push(spec);
            reports.push(report);
        }
        let mut specs = specs.into_iter();
        let mut next = || specs.next().expect("one signal per channel");
        let drum_speed = next();
        let tire_speed = next();
        let wheel_load = next();
        let dynamic_radius = next();
        let slip_angle = match self.slip_angle {
            Some(_) => Some(next()),
            None => base.slip_angle.clone(),
        };
        Ok(ConditionedDrive {
            drive: DriveParams {
                drum_speed,
                slip: None,
                tire_speed: Some(tire_speed),
                wheel_load: Some(wheel_load),
                sub_block_load: None,
                dynamic_radius,
                drum_radius: base.drum_radius,
                slip_angle,
                planar: base.planar,
            },
            duration,
            report: DriveReport {
                conditioning: how,
                cutoff_hz,
                channels: reports,
            },
        })
    }

    /// A drive as [`Measurement::conditioned_drive`] made it (`report`),
    /// but from samples with fresh noise of each channel's own level
    /// added (seeded by `seed`): a draw from the distribution of the
    /// conditioning's error. The smoothing keeps the λ of `report`, so for
    /// the spline the draw minus the nominal drive is the smoother applied
    /// to noise (linear in the samples), the error the conditioning leaves
    /// in the drive; for the raw drive it is the noise itself (low-passed
    /// with the filtered channels).
    pub(crate) fn perturbed_drive(
        &self,
        nominal: &DriveParams,
        report: &DriveReport,
        seed: u64,
    ) -> Result<DriveParams, ConditionError> {
        let t0 = self.t[0];
        let t: Vec<f64> = self.t.iter().map(|x| x - t0).collect();
        let mut rng = super::synth::Rng(seed);
        let raw: [(&'static str, &[f64]); 4] = [
            ("V_dr", &self.drum_speed),
            ("V_T", &self.tire_speed),
            ("F_z", &self.wheel_load),
            ("R_dyn", &self.dynamic_radius),
        ];
        let nominal_specs = [
            Some(&nominal.drum_speed),
            nominal.tire_speed.as_ref(),
            nominal.wheel_load.as_ref(),
            Some(&nominal.dynamic_radius),
        ];
        let mut out = Vec::with_capacity(4);
        for (((name, y), ch), spec) in raw.iter().zip(&report.channels).zip(nominal_specs) {
            let spec = spec.cloned().unwrap_or(SignalSpec::constant(0.0));
            let noise = |rng: &mut super::synth::Rng, sd: f64| -> Vec<f64> {
                (0..y.len()).map(|_| sd * rng.normal()).collect()
            };
            let fail = |error| ConditionError {
                channel: name,
                error,
            };
            let drawn = match (ch.method.as_str(), &spec) {
                ("spline", _) => {
                    let sd = ch.residual_sd.unwrap_or(ch.noise_sd);
                    let e = noise(&mut rng, sd);
                    let ys: Vec<f64> = y.iter().zip(&e).map(|(a, b)| a + b).collect();
                    let o = SmoothOptions {
                        lambda: ch.lambda,
                        ..SmoothOptions::default()
                    };
                    let fit = smoothing_spline(&t, &ys, &o).map_err(fail)?;
                    let sp = fit.spline;
                    SignalSpec::Spline {
                        t: sp.t,
                        values: sp.values,
                        curvatures: sp.curvatures,
                    }
                }
                ("raw" | "filtered", SignalSpec::Table { t: tt, values }) => {
                    let mut e = noise(&mut rng, ch.noise_sd);
                    if ch.method == "filtered"
                        && let Some(fc) = report.cutoff_hz
                    {
                        let fs = 1.0 / super::median_step(&self.t);
                        e = super::filter::lowpass_zero_phase(&e, fs, fc).unwrap_or(e);
                    }
                    SignalSpec::Table {
                        t: tt.clone(),
                        values: values.iter().zip(&e).map(|(a, b)| a + b).collect(),
                    }
                }
                // a constant channel (every sample equal) has no noise to draw
                _ => spec,
            };
            out.push(drawn);
        }
        let mut out = out.into_iter();
        let mut next = || out.next().expect("four channels");
        Ok(DriveParams {
            drum_speed: next(),
            tire_speed: Some(next()),
            wheel_load: Some(next()),
            dynamic_radius: next(),
            ..nominal.clone()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::synth::Rng;

    fn measurement(n: usize, seed: u64) -> (Measurement, Vec<f64>) {
        let mut rng = Rng(seed);
        let t: Vec<f64> = (0..n).map(|k| 0.5 + k as f64 * 1e-3).collect();
        // a drum speed with a slow swing, so that the spline has work to do
        let truth: Vec<f64> = t
            .iter()
            .map(|x| 13.3 + 0.2 * (2.0 * std::f64::consts::PI * 0.5 * x).sin())
            .collect();
        let m = Measurement {
            source: "test".into(),
            synthetic: true,
            t: t.clone(),
            wheel_load: t.iter().map(|_| 4000.0 + 25.0 * rng.normal()).collect(),
            longitudinal_force: vec![0.0; n],
            tire_speed: t
                .iter()
                .map(|x| 13.3 + 0.1 * x + 0.006 * rng.normal())
                .collect(),
            drum_speed: truth.iter().map(|v| v + 0.0095 * rng.normal()).collect(),
            dynamic_radius: vec![0.3; n],
            slip_angle: None,
            lateral_force: None,
            gaps: Vec::new(),
            warnings: Vec::new(),
        };
        (m, truth)
    }

    /// The spline drive: time from 0, a constant R_dyn stays constant, every
    /// noisy channel a spline within 0.3 σ of its truth, and the report
    /// names what was done; the raw drive keeps the samples.
    #[test]
    fn the_spline_drive_recovers_the_channels_and_says_how() {
        let (m, truth) = measurement(4000, 7);
        let c = m
            .conditioned_drive(&DriveParams::default(), Conditioning::Spline, None)
            .unwrap();
        assert!((c.duration - 3.999).abs() < 1e-12);
        assert_eq!(c.drive.dynamic_radius, SignalSpec::constant(0.3));
        let model_drive = crate::model::ModelParams {
            drive: c.drive.clone(),
            ..Default::default()
        };
        let model = crate::model::Model::new(model_drive, c.duration).unwrap();
        let mut se = 0.0;
        for (k, v) in truth.iter().enumerate() {
            se += (model.inputs(k as f64 * 1e-3).drum_speed - v).powi(2);
        }
        let rms = (se / truth.len() as f64).sqrt();
        assert!(rms < 0.3 * 0.0095, "V_dr rms error {rms}");
        let names: Vec<&str> = c
            .report
            .channels
            .iter()
            .map(|r| r.channel.as_str())
            .collect();
        assert_eq!(names, ["V_dr", "V_T", "F_z", "R_dyn"]);
        let vdr = &c.report.channels[0];
        assert_eq!(vdr.method, "spline");
        assert!(!vdr.straight, "a sine is not a line");
        assert!((vdr.residual_sd.unwrap() / 0.0095 - 1.0).abs() < 0.1);
        // the tire speed is a line in noise: straight, 2 degrees of freedom
        let vt = &c.report.channels[1];
        assert!(
            vt.straight && vt.degrees_of_freedom.unwrap() < 2.5,
            "{vt:?}"
        );
        assert_eq!(c.report.channels[3].method, "constant");
        let raw = m
            .conditioned_drive(&DriveParams::default(), Conditioning::Raw, None)
            .unwrap();
        match &raw.drive.drum_speed {
            SignalSpec::Table { t, values } => {
                assert_eq!(t[0], 0.0);
                assert_eq!(values, &m.drum_speed);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(raw.report.channels[0].method, "raw");
    }
}
