//! Units of the measured channels: the conversion factors to SI, and the
//! plausibility checks that catch a unit left at its default when the file
//! used another (time stamps in ms read as s, kN read as N, rpm read as
//! rad/s, mm read as m). Such a file imports without error but gives
//! numbers off by a factor of 1000 or 10; the checks turn it into a warning
//! that names the channel and the setting that fixes it (a [`Hint`], which
//! a front end spells as its flag or keyword).
//!
//! The ranges are those of a passenger-tire drum test (docs/model.md §10:
//! F_z ≈ 4 kN, V_dr ≈ 13 m/s, sampled at hundreds of Hz over seconds), wide
//! enough that any real test of a tire lies inside.

use serde::Serialize;

use super::Measurement;
use super::error::ImportError;
use super::remedy::{self, Hint, Remedy};

/// Conversion factor of `unit` to SI for `channel` (`None`: SI already).
pub(crate) fn unit_factor(channel: &str, unit: Option<&str>) -> Result<f64, ImportError> {
    let Some(u) = unit else {
        return Ok(1.0);
    };
    let bad = |allowed| ImportError::BadUnit {
        channel: channel.into(),
        unit: u.into(),
        allowed,
    };
    match channel {
        "t" => match u {
            "s" => Ok(1.0),
            "ms" => Ok(1e-3),
            _ => Err(bad("s, ms")),
        },
        "F_z" | "F_x" | "F_y" => match u {
            "N" => Ok(1.0),
            "kN" => Ok(1e3),
            _ => Err(bad("N, kN")),
        },
        "omega_T" | "omega_dr" => match u {
            "rad/s" => Ok(1.0),
            "rpm" => Ok(2.0 * std::f64::consts::PI / 60.0),
            "deg/s" => Ok(std::f64::consts::PI / 180.0),
            _ => Err(bad("rad/s, rpm, deg/s")),
        },
        "V_T" | "V_dr" => match u {
            "m/s" => Ok(1.0),
            "km/h" => Ok(1.0 / 3.6),
            _ => Err(bad("m/s, km/h")),
        },
        "R_dyn" => match u {
            "m" => Ok(1.0),
            "mm" => Ok(1e-3),
            _ => Err(bad("m, mm")),
        },
        // the slip angle is kept in degrees, the unit of drive.slip_angle
        "alpha" => match u {
            "deg" => Ok(1.0),
            "rad" => Ok(180.0 / std::f64::consts::PI),
            _ => Err(bad("deg, rad")),
        },
        other => Err(ImportError::UnknownChannel(other.into())),
    }
}

/// Slowest plausible sampling of a drum test \[Hz\].
pub(crate) const MIN_SAMPLE_RATE_HZ: f64 = 10.0;
/// Fastest plausible sampling \[Hz\].
pub(crate) const MAX_SAMPLE_RATE_HZ: f64 = 1.0e6;
/// Plausible mean wheel load \[N\]: a bicycle to a heavy truck tire.
pub(crate) const WHEEL_LOAD_RANGE_N: (f64, f64) = (100.0, 1.0e5);
/// Largest plausible |F_x/F_z| [-] (racing slicks on dry asphalt reach ≈ 2).
pub(crate) const MAX_FORCE_RATIO: f64 = 3.0;
/// Fastest plausible drum surface speed [m/s] (360 km/h).
pub const MAX_DRUM_SPEED_M_S: f64 = 100.0;
/// Largest plausible median |S_x| [-].
pub const MAX_MEDIAN_SLIP: f64 = 1.0;
/// Plausible dynamic radius \[m\].
pub(crate) const DYNAMIC_RADIUS_RANGE_M: (f64, f64) = (0.1, 2.0);

/// A file that imported but whose numbers look like a wrong unit. Each
/// message ends with its [`ImportWarning::hint`]; serialized, the hint is
/// its text in the library's words.
#[derive(Debug, Clone, Serialize, PartialEq, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ImportWarning {
    /// The median sampling rate lies outside what a drum test uses (often time stamps in ms read as s).
    #[error(
        "sampling at {rate_hz:.3e} Hz over {duration_s:.4e} s is implausible for a drum test (expected {MIN_SAMPLE_RATE_HZ} Hz to {MAX_SAMPLE_RATE_HZ:e} Hz); {hint}"
    )]
    SampleRate {
        /// Median sampling rate \[Hz\].
        rate_hz: f64,
        /// Duration of the file \[s\].
        duration_s: f64,
        /// Which time unit the file may use.
        hint: Hint,
    },
    /// The mean wheel load lies outside the plausible range (often kN read as N).
    #[error(
        "mean wheel load F_z = {mean_n:.4e} N is implausible (expected {} N to {:e} N); {hint}",
        WHEEL_LOAD_RANGE_N.0,
        WHEEL_LOAD_RANGE_N.1
    )]
    WheelLoad {
        /// Mean wheel load F_z \[N\].
        mean_n: f64,
        /// Which unit the load may be in.
        hint: Hint,
    },
    /// |F_x/F_z| exceeds what a tire gives (about 2): F_x and F_z may be in different units.
    #[error(
        "|F_x/F_z| reaches {max:.4e} (a tire gives at most about 2); {}",
        force_ratio_hint()
    )]
    ForceRatio {
        /// Largest |F_x/F_z| [-].
        max: f64,
    },
    /// The mean drum speed exceeds [`MAX_DRUM_SPEED_M_S`] (a wrong speed unit or drum radius).
    #[error(
        "mean drum speed V_dr = {mean_m_s:.4e} m/s is implausible (above {MAX_DRUM_SPEED_M_S} m/s = 360 km/h); {}",
        drum_speed_hint()
    )]
    DrumSpeed {
        /// Mean drum speed V_dr [m/s].
        mean_m_s: f64,
    },
    /// The median |S_x| exceeds [`MAX_MEDIAN_SLIP`] (a wrong speed unit or radius).
    #[error(
        "median slip |S_x| = {median:.4e} is implausible (above {MAX_MEDIAN_SLIP}); {}",
        slip_hint()
    )]
    Slip {
        /// Median |S_x| [-].
        median: f64,
    },
    /// The mean dynamic radius lies outside the plausible range (often mm read as m).
    #[error(
        "mean dynamic radius R_dyn = {mean_m:.4e} m is implausible (expected {} m to {} m); {hint}",
        DYNAMIC_RADIUS_RANGE_M.0,
        DYNAMIC_RADIUS_RANGE_M.1
    )]
    DynamicRadius {
        /// Mean dynamic radius R_dyn \[m\].
        mean_m: f64,
        /// Which unit the radius may be in.
        hint: Hint,
    },
}

fn in_unit(channel: &'static str, unit: &'static str) -> Remedy {
    Remedy::Unit { channel, unit }
}

fn force_ratio_hint() -> Hint {
    Hint::text("are F_x and F_z in different units? (")
        .setting(in_unit("F_x", "kN"))
        .then(" or ")
        .setting(in_unit("F_z", "kN"))
        .then(")")
}

fn drum_speed_hint() -> Hint {
    Hint::text("is omega_dr in rpm or deg/s (")
        .setting(in_unit("omega_dr", "rpm"))
        .then("), V_dr in km/h (")
        .setting(in_unit("V_dr", "km/h"))
        .then("), or the drum radius wrong (")
        .setting(Remedy::DrumRadius)
        .then(")?")
}

fn slip_hint() -> Hint {
    Hint::text("check the units of omega_T or V_T and of omega_dr or V_dr (")
        .setting(Remedy::Units)
        .then("), the dynamic radius (")
        .setting(Remedy::DynamicRadius)
        .then(") and the drum radius (")
        .setting(Remedy::DrumRadius)
        .then(")")
}

/// "if the time stamps are milliseconds, give" `channel = unit`; "if … are
/// seconds, drop" it; or "check the unit of" the channel.
fn give(condition: &str, channel: &'static str, u: &'static str) -> Hint {
    Hint::text(format!("if {condition}, give ")).setting(in_unit(channel, u))
}

fn drop_unit(condition: &str, channel: &'static str, u: &'static str) -> Hint {
    Hint::text(format!("if {condition}, drop ")).setting(in_unit(channel, u))
}

fn check_unit(channel: &'static str, allowed: &'static [&'static str]) -> Hint {
    Hint::text(format!("check the unit of {channel} ("))
        .setting(Remedy::UnitOf { channel, allowed })
        .then(")")
}

impl ImportWarning {
    /// The settings that may fix the file, in the words that end the message.
    pub fn hint(&self) -> Hint {
        match self {
            ImportWarning::SampleRate { hint, .. }
            | ImportWarning::WheelLoad { hint, .. }
            | ImportWarning::DynamicRadius { hint, .. } => hint.clone(),
            ImportWarning::ForceRatio { .. } => force_ratio_hint(),
            ImportWarning::DrumSpeed { .. } => drum_speed_hint(),
            ImportWarning::Slip { .. } => slip_hint(),
        }
    }

    /// The message with its hint's settings spelt by `spell` (a front end's
    /// flag or keyword; the [`std::fmt::Display`] message spells them as
    /// the scenario does).
    pub fn message_with(&self, spell: &dyn Fn(&Remedy) -> String) -> String {
        remedy::respelt(self.to_string(), &self.hint(), spell)
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn median_abs(x: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = x.map(f64::abs).collect();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

fn sample_rate(m: &Measurement, t_unit: Option<&str>) -> Option<ImportWarning> {
    let rate = 1.0 / super::median_step(&m.t);
    let duration_s = m.t[m.t.len() - 1] - m.t[0];
    let hint = if rate < MIN_SAMPLE_RATE_HZ && t_unit != Some("ms") {
        give("the time stamps are milliseconds", "t", "ms")
    } else if rate > MAX_SAMPLE_RATE_HZ && t_unit == Some("ms") {
        drop_unit("the time stamps are seconds", "t", "ms")
    } else {
        check_unit("t", &["s", "ms"])
    };
    (!(MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&rate)).then_some(
        ImportWarning::SampleRate {
            rate_hz: rate,
            duration_s,
            hint,
        },
    )
}

fn wheel_load(m: &Measurement, unit: Option<&str>) -> Option<ImportWarning> {
    let mean_n = mean(&m.wheel_load);
    let (lo, hi) = WHEEL_LOAD_RANGE_N;
    let hint = if mean_n < lo && unit != Some("kN") {
        give("F_z is in kN", "F_z", "kN")
    } else if mean_n > hi && unit == Some("kN") {
        drop_unit("F_z is in N", "F_z", "kN")
    } else {
        check_unit("F_z", &["N", "kN"])
    };
    (!(lo..=hi).contains(&mean_n)).then_some(ImportWarning::WheelLoad { mean_n, hint })
}

fn dynamic_radius(m: &Measurement, unit: Option<&str>) -> Option<ImportWarning> {
    let mean_m = mean(&m.dynamic_radius);
    let (lo, hi) = DYNAMIC_RADIUS_RANGE_M;
    let hint = if mean_m > hi && unit != Some("mm") {
        give("R_dyn is in mm", "R_dyn", "mm")
    } else {
        check_unit("R_dyn", &["m", "mm"])
            .then(" or the dynamic radius (")
            .setting(Remedy::DynamicRadius)
            .then(")")
    };
    (!(lo..=hi).contains(&mean_m)).then_some(ImportWarning::DynamicRadius { mean_m, hint })
}

/// Every implausible channel of `m`, read with the units `unit(channel)`.
pub fn check<'a>(m: &Measurement, unit: impl Fn(&str) -> Option<&'a str>) -> Vec<ImportWarning> {
    let mut w = Vec::new();
    w.extend(sample_rate(m, unit("t")));
    w.extend(wheel_load(m, unit("F_z")));
    let max = m
        .longitudinal_force
        .iter()
        .zip(&m.wheel_load)
        .map(|(x, z)| (x / z).abs())
        .fold(0.0, f64::max);
    if max > MAX_FORCE_RATIO {
        w.push(ImportWarning::ForceRatio { max });
    }
    let mean_m_s = mean(&m.drum_speed);
    if mean_m_s > MAX_DRUM_SPEED_M_S {
        w.push(ImportWarning::DrumSpeed { mean_m_s });
    }
    let median = median_abs(
        m.tire_speed
            .iter()
            .zip(&m.drum_speed)
            .map(|(t, d)| (t - d) / d),
    );
    if median > MAX_MEDIAN_SLIP {
        w.push(ImportWarning::Slip { median });
    }
    w.extend(dynamic_radius(m, unit("R_dyn")));
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plausible drum test: 100 Hz over 1 s, F_z = 4 kN, F_x = 0.4 F_z,
    /// V_dr = 13 m/s, slip 0.1, R_dyn = 0.3 m.
    fn plausible() -> Measurement {
        super::super::steady_drum_test(101)
    }

    fn kinds(m: &Measurement) -> Vec<String> {
        check(m, |_| None)
            .iter()
            .map(|w| {
                serde_json::to_value(w).unwrap()["kind"]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect()
    }

    #[test]
    fn a_plausible_test_has_no_warning() {
        assert!(kinds(&plausible()).is_empty(), "{:?}", kinds(&plausible()));
    }

    #[test]
    fn each_threshold_is_inclusive_and_one_step_beyond_warns() {
        // drum speed: the mean at exactly 100 m/s is plausible, above is not
        let mut m = plausible();
        m.drum_speed = vec![MAX_DRUM_SPEED_M_S; 101];
        m.tire_speed = vec![MAX_DRUM_SPEED_M_S * 1.1; 101];
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.drum_speed[0] = MAX_DRUM_SPEED_M_S * 1.01;
        assert_eq!(kinds(&m), ["drum_speed"]);
        // force ratio: |F_x/F_z| = 3 is plausible, above is not
        let mut m = plausible();
        m.longitudinal_force = vec![3.0 * 4000.0; 101];
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.longitudinal_force[50] = -3.01 * 4000.0;
        assert_eq!(kinds(&m), ["force_ratio"]);
        // median slip: exactly 1 ((26 − 13)/13, exact in binary) is
        // plausible, above is not
        let mut m = plausible();
        m.tire_speed = vec![2.0 * 13.0; 101];
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.tire_speed = vec![2.01 * 13.0; 101];
        assert_eq!(kinds(&m), ["slip"]);
    }

    #[test]
    fn the_median_slip_is_the_middle_sample_not_the_mean() {
        // 51 of 101 samples at |S| = 1.5, the rest at 0.1: the median is 1.5
        let mut m = plausible();
        for i in 0..51 {
            m.tire_speed[i] = 13.0 * (1.0 - 1.5);
        }
        assert_eq!(kinds(&m), ["slip"]);
        let w = check(&m, |_| None);
        assert_eq!(
            w[0],
            ImportWarning::Slip {
                median: (13.0 * (1.0 - 1.5) - 13.0f64).abs() / 13.0
            }
        );
        // 50 of them: the median is 0.1 (a mean would be 0.8, also plausible;
        // a few huge ones do not move the median either)
        let mut m = plausible();
        for i in 0..50 {
            m.tire_speed[i] = 13.0 * 1e3;
        }
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        assert_eq!(median_abs([3.0, -1.0, 2.0].into_iter()), 2.0);
        assert_eq!(median_abs([-4.0, 1.0, 3.0, 2.0].into_iter()), 3.0);
        assert_eq!(median_abs(std::iter::empty()), 0.0);
    }

    #[test]
    fn sample_rate_load_and_radius_ranges_hold_at_their_edges() {
        // 10.1 Hz (just above the slowest plausible) and 5 Hz
        let mut m = plausible();
        m.t = (0..101).map(|i| i as f64 * 0.099).collect();
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.t = (0..101).map(|i| i as f64 * 0.2).collect();
        assert_eq!(kinds(&m), ["sample_rate"]);
        // the warning gives the file's span, also when it does not start at 0
        m.t = (0..101).map(|i| 1000.0 + i as f64 * 0.2).collect();
        match &check(&m, |_| None)[..] {
            [
                ImportWarning::SampleRate {
                    rate_hz,
                    duration_s,
                    ..
                },
            ] => {
                assert!((rate_hz - 5.0).abs() < 1e-9, "{rate_hz}");
                assert!((duration_s - 20.0).abs() < 1e-9, "{duration_s}");
            }
            w => panic!("{w:?}"),
        }
        // wheel load at 100 N is plausible, just below is not
        let mut m = plausible();
        m.wheel_load = vec![100.0; 101];
        m.longitudinal_force = vec![40.0; 101];
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.wheel_load = vec![99.0; 101];
        assert_eq!(kinds(&m), ["wheel_load"]);
        // R_dyn from 0.1 m to 2 m
        let mut m = plausible();
        m.dynamic_radius = vec![2.0; 101];
        assert!(kinds(&m).is_empty(), "{:?}", kinds(&m));
        m.dynamic_radius = vec![2.01; 101];
        assert_eq!(kinds(&m), ["dynamic_radius"]);
        m.dynamic_radius = vec![0.099; 101];
        assert_eq!(kinds(&m), ["dynamic_radius"]);
    }

    #[test]
    fn hints_name_the_unit_that_fixes_the_file() {
        let hint = |w: &ImportWarning| w.to_string();
        let kn = [in_unit("F_z", "kN")];
        // kN read as N: a mean of 4 N; told kN and still huge: drop it
        let mut m = plausible();
        m.wheel_load = vec![4.0; 101];
        m.longitudinal_force = vec![1.6; 101];
        let w = &check(&m, |_| None)[0];
        assert!(
            hint(w).ends_with("; if F_z is in kN, give units = { F_z = \"kN\" } in [measurement]"),
            "{}",
            hint(w)
        );
        assert_eq!(w.hint().remedies(), kn);
        m.wheel_load = vec![4e6; 101];
        m.longitudinal_force = vec![1.6e6; 101];
        let w = check(&m, |c| (c == "F_z").then_some("kN"));
        assert!(
            hint(&w[0])
                .ends_with("; if F_z is in N, drop units = { F_z = \"kN\" } in [measurement]"),
            "{}",
            hint(&w[0])
        );
        assert_eq!(w[0].hint().remedies(), kn);
        // told kN and still tiny (40 N), or huge without a unit: neither
        // giving nor dropping kN brings it into range
        for (load, unit) in [(40.0, Some("kN")), (4e6, None)] {
            m.wheel_load = vec![load; 101];
            m.longitudinal_force = vec![0.4 * load; 101];
            let w = check(&m, |c| if c == "F_z" { unit } else { None });
            assert!(
                hint(&w[0]).contains("check the unit of F_z"),
                "{load} N, {unit:?}: {}",
                hint(&w[0])
            );
        }
        // ms read as s: a step of 10 s
        let mut m = plausible();
        m.t = (0..101).map(|i| i as f64 * 10.0).collect();
        let w = &check(&m, |_| None)[0];
        assert!(
            hint(w).contains("if the time stamps are milliseconds, give units = { t = \"ms\" }"),
            "{}",
            hint(w)
        );
        assert_eq!(w.hint().remedies(), [in_unit("t", "ms")]);
        let w = check(&m, |c| (c == "t").then_some("ms"));
        assert!(
            hint(&w[0]).contains("check the unit of t"),
            "{}",
            hint(&w[0])
        );
        // s read as ms: a step of 1e-7 s (10 MHz); without a ms unit there
        // is none to drop
        let mut m = plausible();
        m.t = (0..101).map(|i| i as f64 * 1e-7).collect();
        let w = check(&m, |c| (c == "t").then_some("ms"));
        assert!(
            hint(&w[0]).contains("if the time stamps are seconds, drop units = { t = \"ms\" }"),
            "{}",
            hint(&w[0])
        );
        let w = check(&m, |_| None);
        assert!(
            hint(&w[0]).contains("check the unit of t"),
            "{}",
            hint(&w[0])
        );
        // mm read as m
        let mut m = plausible();
        m.dynamic_radius = vec![300.0; 101];
        let w = &check(&m, |_| None)[0];
        assert!(
            hint(w).contains("if R_dyn is in mm, give units = { R_dyn = \"mm\" }"),
            "{}",
            hint(w)
        );
        // already in mm and still too large, or too small: no mm to give
        let w = check(&m, |c| (c == "R_dyn").then_some("mm"));
        assert!(
            hint(&w[0]).contains("check the unit of R_dyn"),
            "{}",
            hint(&w[0])
        );
        m.dynamic_radius = vec![0.03; 101];
        let w = check(&m, |_| None);
        assert!(
            hint(&w[0]).contains("check the unit of R_dyn"),
            "{}",
            hint(&w[0])
        );
    }

    /// Every warning ends with its hint, so that a front end spells all of
    /// it: no setting is left in the library's words, no word but the
    /// settings changes; the library's own words name no flag.
    #[test]
    fn every_warning_is_spelt_in_a_front_ends_words() {
        let warnings = [
            ImportWarning::SampleRate {
                rate_hz: 0.1,
                duration_s: 1e3,
                hint: check_unit("t", &["s", "ms"]),
            },
            ImportWarning::WheelLoad {
                mean_n: 4.0,
                hint: give("F_z is in kN", "F_z", "kN"),
            },
            ImportWarning::ForceRatio { max: 40.0 },
            ImportWarning::DrumSpeed { mean_m_s: 1e3 },
            ImportWarning::Slip { median: 5.0 },
            ImportWarning::DynamicRadius {
                mean_m: 0.03,
                hint: check_unit("R_dyn", &["m", "mm"]),
            },
        ];
        let flag = |r: &Remedy| format!("<{r:?}>");
        for w in &warnings {
            let (neutral, spelt) = (w.to_string(), w.message_with(&flag));
            assert!(
                !neutral.contains("--") && !neutral.contains('<'),
                "{neutral}"
            );
            assert!(
                !spelt.contains("[measurement]") && !spelt.contains("drive."),
                "{spelt}"
            );
            let n = w.hint().remedies().len();
            assert!(n > 0 && spelt.matches('<').count() == n, "{spelt}");
            let body = neutral.strip_suffix(&w.hint().to_string()).unwrap();
            assert!(spelt.starts_with(body), "{spelt}");
        }
        assert_eq!(
            warnings[3].hint().remedies(),
            [
                in_unit("omega_dr", "rpm"),
                in_unit("V_dr", "km/h"),
                Remedy::DrumRadius
            ]
        );
        assert_eq!(
            warnings[3].message_with(&flag),
            "mean drum speed V_dr = 1.0000e3 m/s is implausible (above 100 m/s = 360 km/h); is omega_dr in rpm or deg/s (<Unit { channel: \"omega_dr\", unit: \"rpm\" }>), V_dr in km/h (<Unit { channel: \"V_dr\", unit: \"km/h\" }>), or the drum radius wrong (<DrumRadius>)?"
        );
        // serialized, the hint is the library's text
        let j = serde_json::to_value(&warnings[1]).unwrap();
        assert_eq!(j["kind"], "wheel_load");
        assert_eq!(
            j["hint"],
            "if F_z is in kN, give units = { F_z = \"kN\" } in [measurement]"
        );
    }

    /// Every unit the import accepts, with its factor to SI by hand: the SI
    /// unit itself, spelt out in a file's units, is accepted with factor 1.
    /// A bad unit names the ones that would be valid for that channel.
    #[test]
    fn every_accepted_unit_has_its_factor_by_hand() {
        use std::f64::consts::PI;
        // (channels, [(unit, factor to SI)])
        type Units = &'static [(&'static str, f64)];
        let table: &[(&[&str], Units)] = &[
            (&["t"], &[("s", 1.0), ("ms", 1e-3)]),
            (&["F_z", "F_x", "F_y"], &[("N", 1.0), ("kN", 1e3)]),
            (
                &["omega_T", "omega_dr"],
                // 1 rpm = 2π rad / 60 s; 1 deg/s = π/180 rad/s
                &[("rad/s", 1.0), ("rpm", PI / 30.0), ("deg/s", PI / 180.0)],
            ),
            (&["V_T", "V_dr"], &[("m/s", 1.0), ("km/h", 1.0 / 3.6)]),
            (&["R_dyn"], &[("m", 1.0), ("mm", 1e-3)]),
            // the slip angle stays in degrees (drive.slip_angle's unit)
            (&["alpha"], &[("deg", 1.0), ("rad", 180.0 / PI)]),
        ];
        for (channels, units) in table {
            for ch in *channels {
                assert_eq!(unit_factor(ch, None).unwrap(), 1.0, "{ch} default");
                for (u, f) in *units {
                    let got =
                        unit_factor(ch, Some(u)).unwrap_or_else(|e| panic!("{ch} [{u}]: {e}"));
                    assert!((got - f).abs() <= 1e-15 * f, "{ch} [{u}]: {got} != {f}");
                }
                let allowed: Vec<&str> = units.iter().map(|(u, _)| *u).collect();
                let e = unit_factor(ch, Some("furlong")).unwrap_err().to_string();
                assert!(
                    e.contains(ch) && e.contains("furlong") && e.contains(&allowed.join(", ")),
                    "{e}"
                );
            }
        }
        assert!(matches!(
            unit_factor("F_q", Some("N")),
            Err(ImportError::UnknownChannel(c)) if c == "F_q"
        ));
    }
}
