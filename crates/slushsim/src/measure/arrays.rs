//! A measurement built from arrays in memory (a notebook's NumPy arrays)
//! instead of a CSV file: the same channels, units and checks as
//! [`super::csv::parse`] (finite numbers, time strictly increasing,
//! positive wheel load, dynamic radius and drum speed, at least two
//! samples), with errors naming the channel and the sample index (0-based;
//! a [`super::Gap`]'s `line` is then the index of the sample after the gap).

use std::collections::BTreeMap;

use thiserror::Error;

use super::{Measurement, find_gaps};

/// The channels of a test, each one value per sample, in SI units: `t` \[s\],
/// `F_z`, `F_x` \[N\], tire and drum either as angular velocity `omega_*`
/// [rad/s] or as surface speed `V_*` [m/s], optionally `R_dyn` \[m\], the
/// slip angle `alpha` \[deg\] and the lateral force `F_y` \[N\].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Channels {
    /// Channel name (one of [`super::csv::CHANNELS`]) → values.
    pub series: BTreeMap<String, Vec<f64>>,
}

/// Why arrays do not make a measurement.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ArrayError {
    /// A key of [`Channels::series`] is not a channel name.
    #[error(
        "{source_name}: unknown channel `{channel}` (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn, alpha, F_y)"
    )]
    UnknownChannel {
        /// The name of the measurement in messages.
        source_name: String,
        /// The unknown key.
        channel: String,
    },
    /// A required channel is absent.
    #[error("{source_name}: missing channel {channel}")]
    Missing {
        /// The name of the measurement in messages.
        source_name: String,
        /// The channel, e.g. `F_x` or `omega_T (or V_T)`.
        channel: &'static str,
    },
    /// A speed is given both as angular velocity and as surface speed.
    #[error("{source_name}: give either {a} or {b}, not both")]
    Both {
        /// The name of the measurement in messages.
        source_name: String,
        /// The angular-velocity channel, e.g. `omega_T`.
        a: &'static str,
        /// The surface-speed channel, e.g. `V_T`.
        b: &'static str,
    },
    /// A channel has not as many samples as `t`.
    #[error("{source_name}: channel {channel} has {got} samples, t has {expected}")]
    Length {
        /// The name of the measurement in messages.
        source_name: String,
        /// The channel.
        channel: String,
        /// Its number of samples.
        got: usize,
        /// The number of samples of `t`.
        expected: usize,
    },
    /// Fewer than 2 samples.
    #[error("{source_name}: a time series needs at least 2 samples, got {got}")]
    TooShort {
        /// The name of the measurement in messages.
        source_name: String,
        /// The number of samples given.
        got: usize,
    },
    /// A sample is NaN or infinite.
    #[error(
        "{source_name}, sample {index}, channel {channel}: {value} is not finite (NaN or infinite values are not allowed)"
    )]
    NotFinite {
        /// The name of the measurement in messages.
        source_name: String,
        /// 0-based index of the sample.
        index: usize,
        /// The channel.
        channel: String,
        /// The value, in the channel's SI unit.
        value: f64,
    },
    /// `t` does not strictly increase.
    #[error(
        "{source_name}, sample {index}: time {t} s does not increase (previous sample {prev} s)"
    )]
    TimeNotIncreasing {
        /// The name of the measurement in messages.
        source_name: String,
        /// 0-based index of the sample.
        index: usize,
        /// Its time \[s\].
        t: f64,
        /// The previous sample's time \[s\].
        prev: f64,
    },
    /// A channel that must be positive (wheel load, dynamic radius, drum speed) has a sample ≤ 0.
    #[error("{source_name}, sample {index}, channel {channel}: must be > 0, got {value}")]
    NotPositive {
        /// The name of the measurement in messages.
        source_name: String,
        /// 0-based index of the sample.
        index: usize,
        /// The channel.
        channel: &'static str,
        /// The value, in the channel's SI unit.
        value: f64,
    },
    /// The dynamic or drum radius argument is not a finite number > 0.
    #[error("invalid {what} {value}: must be a finite number > 0 (m)")]
    BadRadius {
        /// `"dynamic radius"` or `"drum radius"`.
        what: &'static str,
        /// The value given \[m\].
        value: f64,
    },
    /// A slip angle is NaN or outside −90 .. 90 deg.
    #[error(
        "{source_name}, sample {index}, channel alpha: slip angle {value} deg must lie within -90 .. 90 deg"
    )]
    SlipAngle {
        /// The name of the measurement in messages.
        source_name: String,
        /// 0-based index of the sample.
        index: usize,
        /// The slip angle \[deg\].
        value: f64,
    },
}

impl Measurement {
    /// A measurement from `channels` (named `source_name` in messages and in
    /// the results), with `dynamic_radius` \[m\] when there is no `R_dyn`
    /// channel and `drum_radius` \[m\] for ω_dr → V_dr.
    pub fn from_arrays(
        source_name: &str,
        channels: &Channels,
        dynamic_radius: f64,
        drum_radius: f64,
        synthetic: bool,
    ) -> Result<Measurement, ArrayError> {
        let src = || source_name.to_string();
        check_names_and_radii(source_name, channels, dynamic_radius, drum_radius)?;
        let get = |ch: &'static str| channels.series.get(ch);
        let need = |ch: &'static str| {
            get(ch).ok_or(ArrayError::Missing {
                source_name: src(),
                channel: ch,
            })
        };
        let either = |omega: &'static str, speed: &'static str| match (get(omega), get(speed)) {
            (Some(_), Some(_)) => Err(ArrayError::Both {
                source_name: src(),
                a: omega,
                b: speed,
            }),
            (Some(w), None) => Ok((omega, w)),
            (None, Some(v)) => Ok((speed, v)),
            (None, None) => Err(ArrayError::Missing {
                source_name: src(),
                channel: if omega == "omega_T" {
                    "omega_T (or V_T)"
                } else {
                    "omega_dr (or V_dr)"
                },
            }),
        };
        let t = need("t")?;
        let fz = need("F_z")?;
        let fx = need("F_x")?;
        let (tire_ch, tire) = either("omega_T", "V_T")?;
        let (drum_ch, drum) = either("omega_dr", "V_dr")?;
        let n = t.len();
        if n < 2 {
            return Err(ArrayError::TooShort {
                source_name: src(),
                got: n,
            });
        }
        check_samples(source_name, channels, t)?;
        let radius = match get("R_dyn") {
            Some(r) => r.clone(),
            None => vec![dynamic_radius; n],
        };
        let positive = |channel: &'static str, v: &[f64]| match v.iter().position(|x| *x <= 0.0) {
            Some(index) => Err(ArrayError::NotPositive {
                source_name: src(),
                index,
                channel,
                value: v[index],
            }),
            None => Ok(()),
        };
        positive("F_z", fz)?;
        positive("R_dyn", &radius)?;
        positive(drum_ch, drum)?;
        let tire_speed = if tire_ch == "omega_T" {
            tire.iter().zip(&radius).map(|(w, r)| w * r).collect()
        } else {
            tire.clone()
        };
        let drum_speed = if drum_ch == "omega_dr" {
            drum.iter().map(|w| w * drum_radius).collect()
        } else {
            drum.clone()
        };
        let index: Vec<u64> = (0..n as u64).collect();
        let mut m = Measurement {
            source: source_name.to_string(),
            synthetic,
            t: t.clone(),
            wheel_load: fz.clone(),
            longitudinal_force: fx.clone(),
            tire_speed,
            drum_speed,
            dynamic_radius: radius,
            slip_angle: get("alpha").cloned(),
            lateral_force: get("F_y").cloned(),
            gaps: find_gaps(t, &index),
            warnings: Vec::new(),
        };
        // SI units: the checks of a file whose units are not mapped
        m.warnings = super::plausible::check(&m, |_| None);
        Ok(m)
    }
}

/// Every channel name known, both radii finite and > 0.
fn check_names_and_radii(
    source_name: &str,
    channels: &Channels,
    dynamic_radius: f64,
    drum_radius: f64,
) -> Result<(), ArrayError> {
    if let Some(k) = super::csv::unknown_channel(channels.series.keys()) {
        return Err(ArrayError::UnknownChannel {
            source_name: source_name.to_string(),
            channel: k.clone(),
        });
    }
    if let Some((what, value)) = super::csv::bad_radius(dynamic_radius, drum_radius) {
        return Err(ArrayError::BadRadius { what, value });
    }
    Ok(())
}

/// Every channel as long as `t` and finite; `t` increasing.
fn check_samples(source_name: &str, channels: &Channels, t: &[f64]) -> Result<(), ArrayError> {
    let src = || source_name.to_string();
    let n = t.len();
    for (ch, v) in &channels.series {
        if v.len() != n {
            return Err(ArrayError::Length {
                source_name: src(),
                channel: ch.clone(),
                got: v.len(),
                expected: n,
            });
        }
        if let Some(index) = v.iter().position(|x| !x.is_finite()) {
            return Err(ArrayError::NotFinite {
                source_name: src(),
                index,
                channel: ch.clone(),
                value: v[index],
            });
        }
    }
    if let Some(a) = channels.series.get("alpha")
        && let Some(index) = a.iter().position(|x| x.is_nan() || x.abs() >= 90.0)
    {
        return Err(ArrayError::SlipAngle {
            source_name: src(),
            index,
            value: a[index],
        });
    }
    if let Some(k) = (1..n).find(|&k| t[k] <= t[k - 1]) {
        return Err(ArrayError::TimeNotIncreasing {
            source_name: src(),
            index: k,
            t: t[k],
            prev: t[k - 1],
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::csv::{ImportOptions, parse};

    fn channels(pairs: &[(&str, Vec<f64>)]) -> Channels {
        Channels {
            series: pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
        }
    }

    #[test]
    fn arrays_give_the_measurement_the_csv_gives() {
        let text = "t,F_z,F_x,omega_T,omega_dr\n0,4000,100,44.5,7.0\n0.001,4010,110,44.6,7.01\n0.002,3990,120,44.7,7.02\n";
        let from_csv = parse(text, "x", &ImportOptions::default()).unwrap();
        let c = channels(&[
            ("t", vec![0.0, 0.001, 0.002]),
            ("F_z", vec![4000.0, 4010.0, 3990.0]),
            ("F_x", vec![100.0, 110.0, 120.0]),
            ("omega_T", vec![44.5, 44.6, 44.7]),
            ("omega_dr", vec![7.0, 7.01, 7.02]),
        ]);
        let from_arrays = Measurement::from_arrays("x", &c, 0.30, 1.9, false).unwrap();
        assert_eq!(from_arrays, from_csv);
    }

    type Pairs = Vec<(&'static str, Vec<f64>)>;

    #[test]
    fn bad_arrays_are_named_by_channel_and_sample() {
        let base = || -> Pairs {
            vec![
                ("t", vec![0.0, 0.1, 0.2]),
                ("F_z", vec![4000.0, 4000.0, 4000.0]),
                ("F_x", vec![1.0, 2.0, 3.0]),
                ("V_T", vec![13.0, 13.5, 14.0]),
                ("V_dr", vec![13.3, 13.3, 13.3]),
            ]
        };
        let err = |edit: &dyn Fn(&mut Pairs)| {
            let mut p = base();
            edit(&mut p);
            Measurement::from_arrays("arrays", &channels(&p), 0.3, 1.9, false)
                .unwrap_err()
                .to_string()
        };
        let e = err(&|p| p[2].1[1] = f64::NAN);
        assert!(
            e.contains("sample 1") && e.contains("F_x") && e.contains("NaN"),
            "{e}"
        );
        let e = err(&|p| p[0].1[2] = 0.05);
        assert!(
            e.contains("sample 2: time 0.05 s does not increase (previous sample 0.1 s)"),
            "{e}"
        );
        let e = err(&|p| p[1].1[0] = -1.0);
        assert!(e.contains("F_z") && e.contains("> 0"), "{e}");
        let e = err(&|p| p[3].1.pop().map(|_| ()).unwrap());
        assert!(e.contains("V_T") && e.contains("2 samples"), "{e}");
        let e = err(&|p| p.push(("omega_T", vec![1.0, 1.0, 1.0])));
        assert!(e.contains("omega_T or V_T"), "{e}");
        let e = err(&|p| p.push(("Fz", vec![1.0, 1.0, 1.0])));
        assert!(e.contains("unknown channel `Fz`"), "{e}");
        let e = err(&|p| {
            p.remove(1);
        });
        assert!(e.contains("missing channel F_z"), "{e}");
        // at least two samples: one is refused by name, two are a series
        let e = err(&|p| p.iter_mut().for_each(|(_, v)| v.truncate(1)));
        assert_eq!(e, "arrays: a time series needs at least 2 samples, got 1");
        let mut two = base();
        two.iter_mut().for_each(|(_, v)| v.truncate(2));
        let m = Measurement::from_arrays("arrays", &channels(&two), 0.3, 1.9, false).unwrap();
        assert_eq!(m.t, vec![0.0, 0.1]);
        // neither speed nor angular speed: each wheel named with both ways
        let e = err(&|p| {
            p.remove(3);
        });
        assert_eq!(e, "arrays: missing channel omega_T (or V_T)");
        let e = err(&|p| {
            p.remove(4);
        });
        assert_eq!(e, "arrays: missing channel omega_dr (or V_dr)");
        // both radii finite and > 0, each named; the smallest positive is valid
        let c = channels(&base());
        for r in [0.0, -0.0, -0.3, f64::NAN, f64::INFINITY] {
            for (what, radii) in [("dynamic radius", (r, 1.9)), ("drum radius", (0.3, r))] {
                let e = Measurement::from_arrays("arrays", &c, radii.0, radii.1, false)
                    .unwrap_err()
                    .to_string();
                assert!(
                    e.contains(&format!("invalid {what}")) && e.contains("finite number > 0 (m)"),
                    "{what} = {r}: {e}"
                );
            }
        }
        assert!(Measurement::from_arrays("arrays", &c, 0.3, f64::MIN_POSITIVE, false).is_ok());
    }
}
