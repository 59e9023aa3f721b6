//! Units of the measured channels: the conversion factors to SI, and the
//! plausibility checks that catch a unit left at its default when the file
//! used another (time stamps in ms read as s, kN read as N, rpm read as
//! rad/s, mm read as m). Such a file imports without error but gives
//! numbers off by a factor of 1000 or 10; the checks turn it into a warning
//! that names the channel and the option that fixes it.
//!
//! The ranges are those of a passenger-tire drum test (MODEL.md section 10:
//! F_z ≈ 4 kN, V_dr ≈ 13 m/s, sampled at hundreds of Hz over seconds), wide
//! enough that any real test of a tire lies inside.

use serde::{Deserialize, Serialize};

use super::Measurement;
use super::csv::ImportError;

/// Conversion factor of `unit` to SI for `channel` (`None`: SI already).
pub fn unit_factor(channel: &str, unit: Option<&str>) -> Result<f64, ImportError> {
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
        "F_z" | "F_x" => match u {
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
        other => Err(ImportError::UnknownChannel(other.into())),
    }
}

/// Slowest plausible sampling of a drum test \[Hz\].
pub const MIN_SAMPLE_RATE_HZ: f64 = 10.0;
/// Fastest plausible sampling \[Hz\].
pub const MAX_SAMPLE_RATE_HZ: f64 = 1.0e6;
/// Plausible mean wheel load \[N\]: a bicycle to a heavy truck tire.
pub const WHEEL_LOAD_RANGE_N: (f64, f64) = (100.0, 1.0e5);
/// Largest plausible |F_x/F_z| [-] (racing slicks on dry asphalt reach ≈ 2).
pub const MAX_FORCE_RATIO: f64 = 3.0;
/// Fastest plausible drum surface speed [m/s] (360 km/h).
pub const MAX_DRUM_SPEED_M_S: f64 = 100.0;
/// Largest plausible median |S_x| [-].
pub const MAX_MEDIAN_SLIP: f64 = 1.0;
/// Plausible dynamic radius \[m\].
pub const DYNAMIC_RADIUS_RANGE_M: (f64, f64) = (0.1, 2.0);

/// A file that imported but whose numbers look like a wrong unit.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ImportWarning {
    #[error(
        "sampling at {rate_hz:.3e} Hz over {duration_s:.4e} s is implausible for a drum test (expected {MIN_SAMPLE_RATE_HZ} Hz to {MAX_SAMPLE_RATE_HZ:e} Hz); {hint}"
    )]
    SampleRate {
        rate_hz: f64,
        duration_s: f64,
        hint: String,
    },
    #[error(
        "mean wheel load F_z = {mean_n:.4e} N is implausible (expected {} N to {:e} N); {hint}",
        WHEEL_LOAD_RANGE_N.0,
        WHEEL_LOAD_RANGE_N.1
    )]
    WheelLoad { mean_n: f64, hint: String },
    #[error(
        "|F_x/F_z| reaches {max:.4e} (a tire gives at most about 2); are F_x and F_z in different units? (--unit F_x=kN or --unit F_z=kN)"
    )]
    ForceRatio { max: f64 },
    #[error(
        "mean drum speed V_dr = {mean_m_s:.4e} m/s is implausible (above {MAX_DRUM_SPEED_M_S} m/s = 360 km/h); is omega_dr in rpm or deg/s (--unit omega_dr=rpm), V_dr in km/h (--unit V_dr=km/h), or --drum-radius wrong?"
    )]
    DrumSpeed { mean_m_s: f64 },
    #[error(
        "median slip |S_x| = {median:.4e} is implausible (above {MAX_MEDIAN_SLIP}); check the units of omega_T or V_T and of omega_dr or V_dr (--unit), the dynamic radius and --drum-radius"
    )]
    Slip { median: f64 },
    #[error(
        "mean dynamic radius R_dyn = {mean_m:.4e} m is implausible (expected {} m to {} m); {hint}",
        DYNAMIC_RADIUS_RANGE_M.0,
        DYNAMIC_RADIUS_RANGE_M.1
    )]
    DynamicRadius { mean_m: f64, hint: String },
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
        "if the time stamps are milliseconds, give --unit t=ms (or units = { t = \"ms\" } in [measurement])"
    } else if rate > MAX_SAMPLE_RATE_HZ && t_unit == Some("ms") {
        "if the time stamps are seconds, drop --unit t=ms"
    } else {
        "check the unit of t (--unit t=s|ms)"
    };
    (!(MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&rate)).then(|| {
        ImportWarning::SampleRate {
            rate_hz: rate,
            duration_s,
            hint: hint.into(),
        }
    })
}

fn wheel_load(m: &Measurement, unit: Option<&str>) -> Option<ImportWarning> {
    let mean_n = mean(&m.wheel_load);
    let (lo, hi) = WHEEL_LOAD_RANGE_N;
    let hint = if mean_n < lo && unit != Some("kN") {
        "if F_z is in kN, give --unit F_z=kN"
    } else if mean_n > hi && unit == Some("kN") {
        "if F_z is in N, drop --unit F_z=kN"
    } else {
        "check the unit of F_z (--unit F_z=N|kN)"
    };
    (!(lo..=hi).contains(&mean_n)).then(|| ImportWarning::WheelLoad {
        mean_n,
        hint: hint.into(),
    })
}

fn dynamic_radius(m: &Measurement, unit: Option<&str>) -> Option<ImportWarning> {
    let mean_m = mean(&m.dynamic_radius);
    let (lo, hi) = DYNAMIC_RADIUS_RANGE_M;
    let hint = if mean_m > hi && unit != Some("mm") {
        "if R_dyn is in mm, give --unit R_dyn=mm"
    } else {
        "check the unit of R_dyn (--unit R_dyn=m|mm) or --dynamic-radius"
    };
    (!(lo..=hi).contains(&mean_m)).then(|| ImportWarning::DynamicRadius {
        mean_m,
        hint: hint.into(),
    })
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
