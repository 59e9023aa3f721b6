//! Reading a drum-test time series from CSV text, with user-mapped column
//! names and units, and writing derived series back as CSV text.
//!
//! Channels and their default column names: `t` \[s\], `F_z` \[N\], `F_x` \[N\],
//! `omega_T` [rad/s] (or `V_T` [m/s]), `omega_dr` [rad/s] (or `V_dr` [m/s]),
//! `R_dyn` \[m\] (optional: a constant radius is used when the column is
//! absent). Lines starting with `#` are comments; a comment containing
//! `SYNTHETIC` marks the file as synthetic.
//!
//! Units: time `s`, `ms`; force `N`, `kN`; angular velocity `rad/s`, `rpm`,
//! `deg/s`; speed `m/s`, `km/h`; length `m`, `mm`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{Analysis, Measurement, find_gaps};

/// The channels a file can provide.
pub const CHANNELS: [&str; 8] = [
    "t", "F_z", "F_x", "omega_T", "V_T", "omega_dr", "V_dr", "R_dyn",
];

/// How to read a file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ImportOptions {
    /// Channel → column name, where it differs from the channel name.
    pub columns: BTreeMap<String, String>,
    /// Channel → unit, where it is not SI.
    pub units: BTreeMap<String, String>,
    /// R_dyn \[m\] when the file has no R_dyn column (default: 0.30).
    pub dynamic_radius: f64,
    /// R_drum \[m\] for ω_dr → V_dr (default: 1.9).
    pub drum_radius: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            columns: BTreeMap::new(),
            units: BTreeMap::new(),
            dynamic_radius: 0.30,
            drum_radius: 1.9,
        }
    }
}

/// Why a file could not be read; every variant names the file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ImportError {
    #[error("{file}: the file has no data rows (it is empty, or holds only a header or comments)")]
    Empty { file: String },
    #[error(
        "{file}: missing column `{column}` for channel {channel} (columns present: {present}); map a column with --column CHANNEL=NAME"
    )]
    MissingColumn {
        file: String,
        column: String,
        channel: String,
        present: String,
    },
    #[error("{file}, line {line}, column `{column}`: `{value}` is not a number")]
    NotANumber {
        file: String,
        line: u64,
        column: String,
        value: String,
    },
    #[error(
        "{file}, line {line}, column `{column}`: {value} is not finite (NaN or infinite values are not allowed)"
    )]
    NotFinite {
        file: String,
        line: u64,
        column: String,
        value: f64,
    },
    #[error("{file}, line {line}: time {t} s does not increase (previous sample {prev} s){dup}")]
    TimeNotIncreasing {
        file: String,
        line: u64,
        t: f64,
        prev: f64,
        dup: &'static str,
    },
    #[error("{file}, line {line}, column `{column}`: {what} must be > 0, got {value}")]
    NotPositive {
        file: String,
        line: u64,
        column: String,
        what: &'static str,
        value: f64,
    },
    #[error("{file}, line {line}: {message}")]
    Csv {
        file: String,
        line: u64,
        message: String,
    },
    #[error("unknown channel `{0}` (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn)")]
    UnknownChannel(String),
    #[error("unit `{unit}` is not allowed for channel {channel}; allowed: {allowed}")]
    BadUnit {
        channel: String,
        unit: String,
        allowed: &'static str,
    },
    #[error("invalid {what} {value}: must be a finite number > 0 (m)")]
    BadRadius { what: &'static str, value: f64 },
}

fn unit_factor(channel: &str, unit: Option<&str>) -> Result<f64, ImportError> {
    let bad = |allowed| ImportError::BadUnit {
        channel: channel.into(),
        unit: unit.unwrap_or("").into(),
        allowed,
    };
    let u = match unit {
        None => return Ok(1.0),
        Some(u) => u,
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

/// Parses CSV `text` from `file` (named in errors) into a [`Measurement`].
pub fn parse(text: &str, file: &str, o: &ImportOptions) -> Result<Measurement, ImportError> {
    for k in o.columns.keys().chain(o.units.keys()) {
        if !CHANNELS.contains(&k.as_str()) {
            return Err(ImportError::UnknownChannel(k.clone()));
        }
    }
    for (what, r) in [
        ("dynamic radius", o.dynamic_radius),
        ("drum radius", o.drum_radius),
    ] {
        if !(r.is_finite() && r > 0.0) {
            return Err(ImportError::BadRadius { what, value: r });
        }
    }
    if text
        .lines()
        .all(|l| l.trim().is_empty() || l.starts_with('#'))
    {
        return Err(ImportError::Empty { file: file.into() });
    }
    let synthetic = text
        .lines()
        .take_while(|l| l.starts_with('#') || l.trim().is_empty())
        .any(|l| l.contains("SYNTHETIC"));
    let mut rdr = ::csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let csv_err = |e: ::csv::Error| ImportError::Csv {
        file: file.into(),
        line: e.position().map(|p| p.line()).unwrap_or(0),
        message: e.to_string(),
    };
    let header: Vec<String> = rdr
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(String::from)
        .collect();
    let name = |ch: &str| o.columns.get(ch).cloned().unwrap_or_else(|| ch.to_string());
    let find = |ch: &str| header.iter().position(|h| *h == name(ch));
    let missing = |ch: &str, label: &str| ImportError::MissingColumn {
        file: file.into(),
        column: name(ch),
        channel: label.into(),
        present: header.join(", "),
    };
    let it = find("t").ok_or_else(|| missing("t", "t"))?;
    let ifz = find("F_z").ok_or_else(|| missing("F_z", "F_z"))?;
    let ifx = find("F_x").ok_or_else(|| missing("F_x", "F_x"))?;
    // explicitly mapped channels win; otherwise the angular velocity
    let pick = |omega: &str, speed: &str| -> Result<(usize, &'static str), ImportError> {
        let prefer_speed = o.columns.contains_key(speed) && !o.columns.contains_key(omega);
        match (find(omega), find(speed)) {
            (Some(i), _) if !prefer_speed => Ok((i, "omega")),
            (_, Some(i)) => Ok((i, "speed")),
            (Some(i), None) => Ok((i, "omega")),
            (None, None) => Err(missing(omega, &format!("{omega} (or {speed})"))),
        }
    };
    let (itire, tire_kind) = pick("omega_T", "V_T")?;
    let (idrum, drum_kind) = pick("omega_dr", "V_dr")?;
    let ir = find("R_dyn");
    let tire_ch = if tire_kind == "omega" {
        "omega_T"
    } else {
        "V_T"
    };
    let drum_ch = if drum_kind == "omega" {
        "omega_dr"
    } else {
        "V_dr"
    };
    let f_t = unit_factor("t", o.units.get("t").map(String::as_str))?;
    let f_fz = unit_factor("F_z", o.units.get("F_z").map(String::as_str))?;
    let f_fx = unit_factor("F_x", o.units.get("F_x").map(String::as_str))?;
    let f_tire = unit_factor(tire_ch, o.units.get(tire_ch).map(String::as_str))?;
    let f_drum = unit_factor(drum_ch, o.units.get(drum_ch).map(String::as_str))?;
    let f_r = unit_factor("R_dyn", o.units.get("R_dyn").map(String::as_str))?;

    let mut m = Measurement {
        source: file.into(),
        synthetic,
        t: Vec::new(),
        wheel_load: Vec::new(),
        longitudinal_force: Vec::new(),
        tire_speed: Vec::new(),
        drum_speed: Vec::new(),
        dynamic_radius: Vec::new(),
        gaps: Vec::new(),
    };
    let mut lines = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let get = |i: usize, factor: f64| -> Result<f64, ImportError> {
            let raw = rec.get(i).unwrap_or("");
            let v: f64 = raw.parse().map_err(|_| ImportError::NotANumber {
                file: file.into(),
                line,
                column: header[i].clone(),
                value: raw.into(),
            })?;
            if !v.is_finite() {
                return Err(ImportError::NotFinite {
                    file: file.into(),
                    line,
                    column: header[i].clone(),
                    value: v,
                });
            }
            Ok(v * factor)
        };
        let positive = |i: usize, v: f64, what: &'static str| -> Result<f64, ImportError> {
            if v > 0.0 {
                Ok(v)
            } else {
                Err(ImportError::NotPositive {
                    file: file.into(),
                    line,
                    column: header[i].clone(),
                    what,
                    value: v,
                })
            }
        };
        let t = get(it, f_t)?;
        if let Some(&prev) = m.t.last()
            && t <= prev
        {
            let dup = if t == prev {
                " (duplicate time stamp)"
            } else {
                ""
            };
            return Err(ImportError::TimeNotIncreasing {
                file: file.into(),
                line,
                t,
                prev,
                dup,
            });
        }
        let fz = positive(ifz, get(ifz, f_fz)?, "the wheel load")?;
        let fx = get(ifx, f_fx)?;
        let r = match ir {
            Some(i) => positive(i, get(i, f_r)?, "the dynamic radius")?,
            None => o.dynamic_radius,
        };
        let tire = get(itire, f_tire)?;
        let drum = positive(idrum, get(idrum, f_drum)?, "the drum speed")?;
        m.t.push(t);
        m.wheel_load.push(fz);
        m.longitudinal_force.push(fx);
        m.tire_speed
            .push(if tire_kind == "omega" { tire * r } else { tire });
        m.drum_speed.push(if drum_kind == "omega" {
            drum * o.drum_radius
        } else {
            drum
        });
        m.dynamic_radius.push(r);
        lines.push(line);
    }
    if m.t.is_empty() {
        return Err(ImportError::Empty { file: file.into() });
    }
    if m.t.len() < 2 {
        return Err(ImportError::Csv {
            file: file.into(),
            line: lines[0],
            message: "a time series needs at least 2 samples".into(),
        });
    }
    m.gaps = find_gaps(&m.t, &lines);
    Ok(m)
}

/// Derived series as CSV text (raw and, if filtered, `*_filtered` columns).
pub fn derived_csv(m: &Measurement, a: &Analysis) -> String {
    let mut head = vec![
        "t", "F_z", "F_x", "R_dyn", "V_dr", "V_T", "S_x", "mu_x", "F_n",
    ];
    if a.filtered.is_some() {
        head.extend([
            "F_z_filtered",
            "F_x_filtered",
            "V_dr_filtered",
            "V_T_filtered",
            "S_x_filtered",
            "mu_x_filtered",
            "F_n_filtered",
        ]);
    }
    let mut s = String::new();
    if m.synthetic {
        s.push_str("# SYNTHETIC: derived from a synthetic drum test, not a measurement\n");
    }
    s.push_str(&head.join(","));
    s.push('\n');
    let mut buf = ryu::Buffer::new();
    let r = &a.raw;
    for k in 0..m.t.len() {
        let mut row = vec![
            m.t[k],
            r.wheel_load[k],
            r.longitudinal_force[k],
            m.dynamic_radius[k],
            r.drum_speed[k],
            r.tire_speed[k],
            r.slip[k],
            r.force_coefficient[k],
            r.sub_block_load[k],
        ];
        if let Some(f) = &a.filtered {
            row.extend([
                f.wheel_load[k],
                f.longitudinal_force[k],
                f.drum_speed[k],
                f.tire_speed[k],
                f.slip[k],
                f.force_coefficient[k],
                f.sub_block_load[k],
            ]);
        }
        crate::output::push_csv_row(&mut s, &row, &mut buf);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44.4,7.0\n0.001,4001,10,44.5,7.0\n0.002,3999,20,44.6,7.0\n";

    fn err(text: &str, o: &ImportOptions) -> String {
        parse(text, "m.csv", o).unwrap_err().to_string()
    }

    #[test]
    fn reads_default_columns_and_derives_speeds() {
        let m = parse(GOOD, "m.csv", &ImportOptions::default()).unwrap();
        assert_eq!(m.t, vec![0.0, 0.001, 0.002]);
        assert!((m.tire_speed[0] - 44.4 * 0.30).abs() < 1e-12);
        assert!((m.drum_speed[0] - 7.0 * 1.9).abs() < 1e-12);
        assert!(!m.synthetic && m.gaps.is_empty());
    }

    #[test]
    fn maps_columns_and_converts_units() {
        let text = "# bench export\ntime_ms;Fz;Fx;n_T;v_drum\n0;4.0;0.1;424.0;48.0\n1;4.0;0.2;425.0;48.0\n";
        let mut o = ImportOptions::default();
        for (c, n) in [
            ("t", "time_ms"),
            ("F_z", "Fz"),
            ("F_x", "Fx"),
            ("omega_T", "n_T"),
            ("V_dr", "v_drum"),
        ] {
            o.columns.insert(c.into(), n.into());
        }
        for (c, u) in [
            ("t", "ms"),
            ("F_z", "kN"),
            ("F_x", "kN"),
            ("omega_T", "rpm"),
            ("V_dr", "km/h"),
        ] {
            o.units.insert(c.into(), u.into());
        }
        let text = text.replace(';', ",");
        let m = parse(&text, "m.csv", &o).unwrap();
        assert_eq!(m.t[1], 1e-3);
        assert_eq!(m.wheel_load[0], 4000.0);
        assert!((m.longitudinal_force[1] - 200.0).abs() < 1e-9);
        assert!((m.tire_speed[0] - 424.0 * 2.0 * std::f64::consts::PI / 60.0 * 0.30).abs() < 1e-12);
        assert!((m.drum_speed[0] - 48.0 / 3.6).abs() < 1e-12);
        let mut o = ImportOptions::default();
        o.units.insert("t".into(), "h".into());
        assert!(err(GOOD, &o).contains("allowed: s, ms"));
    }

    #[test]
    fn each_kind_of_bad_data_names_file_line_and_column() {
        let o = ImportOptions::default();
        let e = err("t,F_x,omega_T,omega_dr\n0,0,44,7\n", &o);
        assert!(
            e.contains("m.csv")
                && e.contains("missing column `F_z`")
                && e.contains("t, F_x, omega_T, omega_dr"),
            "{e}"
        );
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,40x0,0,44,7\n",
            &o,
        );
        assert!(
            e.contains("line 3") && e.contains("`F_z`") && e.contains("`40x0` is not a number"),
            "{e}"
        );
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,4000,NaN,44,7\n",
            &o,
        );
        assert!(
            e.contains("line 3") && e.contains("`F_x`") && e.contains("not finite"),
            "{e}"
        );
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,4000,0,inf,7\n",
            &o,
        );
        assert!(e.contains("`omega_T`") && e.contains("not finite"), "{e}");
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.002,4000,0,44,7\n0.001,4000,0,44,7\n",
            &o,
        );
        assert!(
            e.contains("line 4") && e.contains("does not increase"),
            "{e}"
        );
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0,4000,0,44,7\n",
            &o,
        );
        assert!(e.contains("duplicate time stamp"), "{e}");
        let e = err("", &o);
        assert!(e.contains("m.csv"), "{e}");
        let e = err("t,F_z,F_x,omega_T,omega_dr\n", &o);
        assert!(e.contains("no data rows"), "{e}");
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n0.001,4000,0,44\n",
            &o,
        );
        assert!(e.contains("line 3"), "{e}");
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr\n0,-5,0,44,7\n0.001,4000,0,44,7\n",
            &o,
        );
        assert!(e.contains("wheel load must be > 0"), "{e}");
    }

    #[test]
    fn gaps_are_reported_not_filled() {
        let mut text = String::from("t,F_z,F_x,omega_T,omega_dr\n");
        for t in [0.0, 0.001, 0.002, 0.003, 0.010, 0.011] {
            text.push_str(&format!("{t},4000,0,44,7\n"));
        }
        let m = parse(&text, "m.csv", &ImportOptions::default()).unwrap();
        assert_eq!(m.t.len(), 6);
        assert_eq!(m.gaps.len(), 1);
        assert_eq!(m.gaps[0].line, 6);
        assert_eq!((m.gaps[0].from, m.gaps[0].to), (0.003, 0.010));
    }
}
