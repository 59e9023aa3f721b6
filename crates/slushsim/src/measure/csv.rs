//! Reading a drum-test time series from CSV text, with user-mapped column
//! names and units, and writing derived series back as CSV text.
//!
//! Channels and their default column names: `t` \[s\], `F_z` \[N\], `F_x` \[N\],
//! `omega_T` [rad/s] (or `V_T` [m/s]), `omega_dr` [rad/s] (or `V_dr` [m/s]),
//! `R_dyn` \[m\] (optional: a constant radius is used when the column is
//! absent), `alpha` \[deg\] and `F_y` \[N\] (optional: slip angle and lateral
//! force of a cornering test, ISO 8855). Lines starting with `#` are comments; a comment containing
//! `SYNTHETIC` marks the file as synthetic.
//!
//! Units: time `s`, `ms`; force `N`, `kN`; angular velocity `rad/s`, `rpm`,
//! `deg/s`; speed `m/s`, `km/h`; length `m`, `mm`; angle `deg`, `rad`.

pub use super::ImportOptions;
use super::dialect::Dialect;
pub use super::error::ImportError;
use super::plausible::{self, unit_factor};
use super::{Analysis, Measurement, find_gaps};
use crate::model::Num;

/// The channels a file can provide.
pub const CHANNELS: [&str; 10] = [
    "t", "F_z", "F_x", "omega_T", "V_T", "omega_dr", "V_dr", "R_dyn", "alpha", "F_y",
];

/// Where each channel is in the file, and its factor to SI.
struct Columns {
    header: Vec<String>,
    t: (usize, f64),
    wheel_load: (usize, f64),
    longitudinal_force: (usize, f64),
    /// Tire channel; `true` when it is ω_T (times R_dyn), `false` for V_T.
    tire: (usize, f64, bool),
    /// Drum channel; `true` when it is ω_dr (times R_drum), `false` for V_dr.
    drum: (usize, f64, bool),
    dynamic_radius: Option<(usize, f64)>,
    /// Optional slip angle \[deg\] and lateral force \[N\] (docs/model.md §18).
    slip_angle: Option<(usize, f64)>,
    lateral_force: Option<(usize, f64)>,
}

/// The options make sense on their own (before the file is read).
fn check_options(o: &ImportOptions) -> Result<(), ImportError> {
    if let Some(k) = unknown_channel(o.columns.keys().chain(o.units.keys())) {
        return Err(ImportError::UnknownChannel(k.clone()));
    }
    if let Some((what, value)) = bad_radius(o.dynamic_radius, o.drum_radius) {
        return Err(ImportError::BadRadius { what, value });
    }
    // every unit given must be valid, also for an optional channel the
    // file turns out not to have (R_dyn, alpha, F_y)
    for (ch, u) in &o.units {
        unit_factor(ch, Some(u))?;
    }
    Ok(())
}

/// The first name that is not one of [`CHANNELS`] (the file import's and
/// the arrays' check).
pub(super) fn unknown_channel<'a>(
    mut names: impl Iterator<Item = &'a String>,
) -> Option<&'a String> {
    names.find(|k| !CHANNELS.contains(&k.as_str()))
}

/// The first radius \[m\] that is not finite and > 0, with its name.
pub(super) fn bad_radius(dynamic_radius: f64, drum_radius: f64) -> Option<(&'static str, f64)> {
    [
        ("dynamic radius", dynamic_radius),
        ("drum radius", drum_radius),
    ]
    .into_iter()
    .find(|&(_, r)| !(r.is_finite() && r > 0.0))
}

/// The header row; a column name that appears twice is an error, since a
/// channel could then be read from either.
fn read_header(
    rdr: &mut ::csv::Reader<&[u8]>,
    text: &str,
    file: &str,
) -> Result<Vec<String>, ImportError> {
    let rec = rdr.headers().map_err(|e| csv_error(file, e))?;
    let header: Vec<String> = rec.iter().map(String::from).collect();
    // the reader's position of the header does not count comment lines
    let line = text
        .lines()
        .position(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map_or(1, |k| k as u64 + 1);
    for (j, h) in header.iter().enumerate() {
        if let Some(k) = header[..j].iter().position(|g| g == h && !g.is_empty()) {
            return Err(ImportError::DuplicateColumn {
                file: file.into(),
                line,
                column: h.clone(),
                first: k + 1,
                second: j + 1,
            });
        }
    }
    Ok(header)
}

fn csv_error(file: &str, e: ::csv::Error) -> ImportError {
    ImportError::Csv {
        file: file.into(),
        line: e.position().map(|p| p.line()).unwrap_or(0),
        message: e.to_string(),
    }
}

impl Columns {
    /// Finds every channel in `header`.
    fn locate(
        header: Vec<String>,
        o: &ImportOptions,
        file: &str,
        dialect: &Dialect,
    ) -> Result<Columns, ImportError> {
        let name = |ch: &str| o.columns.get(ch).cloned().unwrap_or_else(|| ch.to_string());
        let find = |ch: &str| header.iter().position(|h| *h == name(ch));
        let unit = |ch: &str| unit_factor(ch, o.units.get(ch).map(String::as_str));
        let missing = |ch: &str, label: &str| ImportError::MissingColumn {
            file: file.into(),
            column: name(ch),
            channel: label.into(),
            present: header.join(", "),
            hint: super::error::missing_column_hint(dialect.header_hint(&header)),
        };
        let required = |ch: &str| -> Result<(usize, f64), ImportError> {
            Ok((find(ch).ok_or_else(|| missing(ch, ch))?, unit(ch)?))
        };
        // explicitly mapped channels win; otherwise the angular velocity
        let pick = |omega: &str, speed: &str| -> Result<(usize, f64, bool), ImportError> {
            let prefer_speed = o.columns.contains_key(speed) && !o.columns.contains_key(omega);
            match (find(omega), find(speed)) {
                (Some(i), _) if !prefer_speed => Ok((i, unit(omega)?, true)),
                (_, Some(i)) => Ok((i, unit(speed)?, false)),
                (Some(i), None) => Ok((i, unit(omega)?, true)),
                (None, None) => Err(missing(omega, &format!("{omega} (or {speed})"))),
            }
        };
        Ok(Columns {
            t: required("t")?,
            wheel_load: required("F_z")?,
            longitudinal_force: required("F_x")?,
            tire: pick("omega_T", "V_T")?,
            drum: pick("omega_dr", "V_dr")?,
            dynamic_radius: match find("R_dyn") {
                Some(i) => Some((i, unit("R_dyn")?)),
                None => None,
            },
            slip_angle: match find("alpha") {
                Some(i) => Some((i, unit("alpha")?)),
                None => None,
            },
            lateral_force: match find("F_y") {
                Some(i) => Some((i, unit("F_y")?)),
                None => None,
            },
            header,
        })
    }
}

/// One data row being read: its fields, the file line, how to read numbers.
struct Row<'a> {
    rec: &'a ::csv::StringRecord,
    line: u64,
    file: &'a str,
    header: &'a [String],
    dialect: &'a Dialect,
}

impl Row<'_> {
    /// Field `i` as a finite number in SI units.
    fn number(&self, (i, factor): (usize, f64)) -> Result<f64, ImportError> {
        let raw = self.rec.get(i).unwrap_or("");
        let column = || self.header[i].clone();
        let v = self
            .dialect
            .number(raw)
            .ok_or_else(|| ImportError::NotANumber {
                file: self.file.into(),
                line: self.line,
                column: column(),
                value: raw.into(),
                hint: self.dialect.hint_for(raw),
            })?;
        if !v.is_finite() {
            return Err(ImportError::NotFinite {
                file: self.file.into(),
                line: self.line,
                column: column(),
                value: v,
            });
        }
        // a finite value in a large unit may still overflow to infinity
        let v = v * factor;
        if !v.is_finite() {
            return Err(ImportError::NotFinite {
                file: self.file.into(),
                line: self.line,
                column: column(),
                value: v,
            });
        }
        Ok(v)
    }

    /// Field `i` as a number > 0.
    fn positive(&self, col: (usize, f64), what: &'static str) -> Result<f64, ImportError> {
        let v = self.number(col)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(ImportError::NotPositive {
                file: self.file.into(),
                line: self.line,
                column: self.header[col.0].clone(),
                what,
                value: v,
            })
        }
    }
}

impl Measurement {
    fn empty(source: &str, synthetic: bool) -> Self {
        Measurement {
            source: source.into(),
            synthetic,
            t: Vec::new(),
            wheel_load: Vec::new(),
            longitudinal_force: Vec::new(),
            tire_speed: Vec::new(),
            drum_speed: Vec::new(),
            dynamic_radius: Vec::new(),
            slip_angle: None,
            lateral_force: None,
            gaps: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// Reads one row into the channels.
    fn push_row(&mut self, row: &Row, c: &Columns, o: &ImportOptions) -> Result<(), ImportError> {
        let t = row.number(c.t)?;
        if let Some(&prev) = self.t.last()
            && t <= prev
        {
            return Err(ImportError::TimeNotIncreasing {
                file: row.file.into(),
                line: row.line,
                t,
                prev,
                dup: if t == prev {
                    " (duplicate time stamp)"
                } else {
                    ""
                },
            });
        }
        let fz = row.positive(c.wheel_load, "the wheel load")?;
        let fx = row.number(c.longitudinal_force)?;
        let r = match c.dynamic_radius {
            Some(col) => row.positive(col, "the dynamic radius")?,
            None => o.dynamic_radius,
        };
        let tire = row.number((c.tire.0, c.tire.1))?;
        let drum = row.positive((c.drum.0, c.drum.1), "the drum speed")?;
        self.t.push(t);
        self.wheel_load.push(fz);
        self.longitudinal_force.push(fx);
        self.tire_speed.push(if c.tire.2 { tire * r } else { tire });
        self.drum_speed
            .push(if c.drum.2 { drum * o.drum_radius } else { drum });
        self.dynamic_radius.push(r);
        if let Some(col) = c.slip_angle {
            let a = row.number(col)?;
            if a.is_nan() || a.abs() >= 90.0 {
                return Err(ImportError::Csv {
                    file: row.file.into(),
                    line: row.line,
                    message: format!(
                        "column `{}`: slip angle {} deg must lie within -90 .. 90 deg",
                        row.header[col.0],
                        Num(a)
                    ),
                });
            }
            self.slip_angle.get_or_insert_with(Vec::new).push(a);
        }
        if let Some(col) = c.lateral_force {
            let f = row.number(col)?;
            self.lateral_force.get_or_insert_with(Vec::new).push(f);
        }
        Ok(())
    }
}

/// Parses CSV `text` from `file` (named in errors) into a [`Measurement`],
/// with the warnings of [`plausible::check`] in [`Measurement::warnings`].
pub fn parse(text: &str, file: &str, o: &ImportOptions) -> Result<Measurement, ImportError> {
    check_options(o)?;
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
    let dialect = Dialect::of(text, file, o.delimiter, o.decimal_comma)?;
    let mut rdr = ::csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .delimiter(dialect.delimiter as u8)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = read_header(&mut rdr, text, file)?;
    let cols = Columns::locate(header, o, file, &dialect)?;
    let mut m = Measurement::empty(file, synthetic);
    let mut lines = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| csv_error(file, e))?;
        let row = Row {
            line: rec.position().map(|p| p.line()).unwrap_or(0),
            rec: &rec,
            file,
            header: &cols.header,
            dialect: &dialect,
        };
        m.push_row(&row, &cols, o)?;
        lines.push(row.line);
    }
    if m.t.len() < 2 {
        return Err(match lines.first() {
            None => ImportError::Empty { file: file.into() },
            Some(&line) => ImportError::Csv {
                file: file.into(),
                line,
                message: "a time series needs at least 2 samples".into(),
            },
        });
    }
    m.gaps = find_gaps(&m.t, &lines);
    m.warnings = plausible::check(&m, |ch| o.units.get(ch).map(String::as_str));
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
        crate::csvfmt::push_csv_row(&mut s, &row, &mut buf);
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

    /// The options are checked on their own, before the file: a channel
    /// name that is not one of the ten, as a column or a unit key, and a
    /// radius that is not a finite positive length, each named.
    /// A cornering test's optional channels (docs/model.md §18): the slip
    /// angle in degrees (or radians, mapped to degrees) and F_y in N (or kN),
    /// named and unit-mapped like the others; absent, they are `None`; a
    /// slip angle outside ±90° names its line and column.
    #[test]
    fn slip_angle_and_lateral_force_are_optional_channels() {
        let m = parse(GOOD, "m.csv", &ImportOptions::default()).unwrap();
        assert_eq!((m.slip_angle, m.lateral_force), (None, None));
        let text = "t,F_z,F_x,omega_T,omega_dr,a,Fy\n0,4000,0,44.4,7.0,0.01,-0.1\n0.001,4001,10,44.5,7.0,0.02,-0.2\n";
        let mut o = ImportOptions::default();
        o.columns.insert("alpha".into(), "a".into());
        o.columns.insert("F_y".into(), "Fy".into());
        o.units.insert("alpha".into(), "rad".into());
        o.units.insert("F_y".into(), "kN".into());
        let m = parse(text, "m.csv", &o).unwrap();
        let a = m.slip_angle.unwrap();
        assert!((a[1] - 0.02f64.to_degrees()).abs() < 1e-12, "{a:?}");
        assert_eq!(m.lateral_force.unwrap(), [-100.0, -200.0]);
        let bad =
            "t,F_z,F_x,omega_T,omega_dr,alpha\n0,4000,0,44.4,7.0,1\n0.001,4001,10,44.5,7.0,95\n";
        let e = err(bad, &ImportOptions::default());
        assert!(
            e.contains("line 3") && e.contains("alpha") && e.contains("95"),
            "{e}"
        );
        let mut o = ImportOptions::default();
        o.units.insert("alpha".into(), "grad".into());
        let e = err(GOOD, &o);
        assert!(e.contains("deg, rad"), "{e}");
    }

    #[test]
    fn bad_options_are_named_before_the_file_is_read() {
        for (table, key) in [("columns", "Fz"), ("units", "omega"), ("columns", "")] {
            let mut o = ImportOptions::default();
            match table {
                "columns" => o.columns.insert(key.into(), "F_z".into()),
                _ => o.units.insert(key.into(), "N".into()),
            };
            let e = err(GOOD, &o);
            assert!(
                e.contains(&format!("unknown channel `{key}`")) && e.contains("omega_T, V_T"),
                "{table}.{key}: {e}"
            );
        }
        type Set = fn(&mut ImportOptions, f64);
        let radii: [(&str, Set); 2] = [
            ("dynamic radius", |o, r| o.dynamic_radius = r),
            ("drum radius", |o, r| o.drum_radius = r),
        ];
        for (what, set) in radii {
            for r in [0.0, -0.3, f64::NAN, f64::INFINITY, -0.0] {
                let mut o = ImportOptions::default();
                set(&mut o, r);
                let e = err(GOOD, &o);
                assert!(
                    e.contains(&format!("invalid {what}")) && e.contains("finite number > 0 (m)"),
                    "{what} = {r}: {e}"
                );
            }
        }
        // the smallest positive radius is valid
        let o = ImportOptions {
            drum_radius: f64::MIN_POSITIVE,
            ..ImportOptions::default()
        };
        assert!(parse(GOOD, "m.csv", &o).is_ok());
    }

    #[test]
    fn reads_default_columns_and_derives_speeds() {
        let m = parse(GOOD, "m.csv", &ImportOptions::default()).unwrap();
        assert_eq!(m.t, vec![0.0, 0.001, 0.002]);
        assert!((m.tire_speed[0] - 44.4 * 0.30).abs() < 1e-12);
        assert!((m.drum_speed[0] - 7.0 * 1.9).abs() < 1e-12);
        assert!(!m.synthetic && m.gaps.is_empty());
    }

    /// A file with both a tire speed and an angular velocity: the angular
    /// velocity, unless only the speed is mapped (a mapped channel wins);
    /// with both mapped, the angular velocity again. Here ω_T·R_dyn =
    /// 44.4·0.30 = 13.32 m/s and V_T = 13.0 m/s.
    #[test]
    fn a_mapped_speed_wins_over_an_angular_velocity_unless_both_are_mapped() {
        let text =
            "t,F_z,F_x,omega_T,V_T,omega_dr\n0,4000,0,44.4,13.0,7.0\n0.001,4001,10,44.4,13.0,7.0\n";
        let map = |keys: &[&str]| {
            let mut o = ImportOptions::default();
            for k in keys {
                o.columns.insert((*k).into(), (*k).into());
            }
            parse(text, "m.csv", &o).unwrap().tire_speed[0]
        };
        assert!((map(&[]) - 13.32).abs() < 1e-12, "{}", map(&[]));
        assert_eq!(map(&["V_T"]), 13.0);
        assert!((map(&["omega_T"]) - 13.32).abs() < 1e-12);
        assert!((map(&["V_T", "omega_T"]) - 13.32).abs() < 1e-12);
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
                && e.contains("t, F_x, omega_T, omega_dr")
                && e.contains("columns = { CHANNEL = \"NAME\" } in [measurement]")
                && !e.contains("--column"),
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
        // only comments and blank lines (one of spaces): no data rows either
        let e = err("# SYNTHETIC\n\n# t,F_z,F_x,omega_T,omega_dr\n   \n", &o);
        assert!(e.contains("no data rows"), "{e}");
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
        // zero is not > 0 either: a wheel load, a drum speed, a radius
        for (row, what) in [
            ("0.001,0,0,44,7", "wheel load must be > 0, got 0"),
            ("0.001,4000,0,44,0", "drum speed must be > 0, got 0"),
        ] {
            let e = err(
                &format!("t,F_z,F_x,omega_T,omega_dr\n0,4000,0,44,7\n{row}\n"),
                &o,
            );
            assert!(e.contains("line 3") && e.contains(what), "{e}");
        }
        let e = err(
            "t,F_z,F_x,omega_T,omega_dr,R_dyn\n0,4000,0,44,7,0\n0.001,4000,0,44,7,0.3\n",
            &o,
        );
        assert!(e.contains("dynamic radius must be > 0, got 0"), "{e}");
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

    #[test]
    fn a_duplicated_header_is_an_error_naming_both_columns() {
        let e = err(
            "# c\nt,F_z,F_x,F_z,omega_T,omega_dr\n0,4000,0,1,44,7\n0.001,4000,0,1,44,7\n",
            &ImportOptions::default(),
        );
        assert!(
            e.contains("m.csv, line 2")
                && e.contains("`F_z` appears twice")
                && e.contains("columns 2 and 4"),
            "{e}"
        );
    }

    #[test]
    fn semicolon_and_tab_files_and_decimal_commas_are_detected() {
        let o = ImportOptions::default();
        let semi =
            "t;F_z;F_x;omega_T;omega_dr\n0,000;4000,5;10,25;44,4;7,0\n0,001;4001;-2,5;44,5;7\n";
        let m = parse(semi, "m.csv", &o).unwrap();
        assert_eq!(m.t, vec![0.0, 0.001]);
        assert_eq!(m.wheel_load, vec![4000.5, 4001.0]);
        assert_eq!(m.longitudinal_force, vec![10.25, -2.5]);
        let tab = GOOD.replace(',', "\t");
        let m = parse(&tab, "m.csv", &o).unwrap();
        assert_eq!(m.t, vec![0.0, 0.001, 0.002]);
        // a semicolon file with decimal points
        let m = parse(&GOOD.replace(',', ";"), "m.csv", &o).unwrap();
        assert_eq!(m.longitudinal_force, vec![0.0, 10.0, 20.0]);
    }

    #[test]
    fn delimiter_and_decimal_comma_can_be_given() {
        let o = ImportOptions {
            delimiter: Some(';'),
            decimal_comma: Some(true),
            ..ImportOptions::default()
        };
        let m = parse(
            "t;F_z;F_x;omega_T;omega_dr\n0;4000;1,5;44;7\n0,5;4000;2;44;7\n",
            "m.csv",
            &o,
        )
        .unwrap();
        assert_eq!(m.t, vec![0.0, 0.5]);
        assert_eq!(m.longitudinal_force, vec![1.5, 2.0]);
    }

    #[test]
    fn a_wrong_delimiter_or_decimal_separator_is_named_with_the_option() {
        // forced to `,` on a semicolon file: one column, and the hint
        let o = ImportOptions {
            delimiter: Some(','),
            ..ImportOptions::default()
        };
        let e = err(&GOOD.replace(',', ";"), &o);
        assert!(
            e.contains("missing column `t`")
                && e.contains("split at `,`")
                && e.ends_with("give delimiter = \";\" in [measurement]"),
            "{e}"
        );
        // a decimal comma in a comma file cannot be told from a delimiter:
        // the row has too many fields; in a file forced to no decimal comma
        // the value is named with the option
        let o = ImportOptions {
            decimal_comma: Some(false),
            ..ImportOptions::default()
        };
        let e = err(
            "t;F_z;F_x;omega_T;omega_dr\n0;4000;1,5;44;7\n1;4000;2;44;7\n",
            &o,
        );
        assert!(
            e.contains("`1,5` is not a number")
                && e.contains("give decimal_comma = true in [measurement]"),
            "{e}"
        );
        // decimal commas detected, then a decimal point
        let e = err(
            "t;F_z;F_x;omega_T;omega_dr\n0;4000;1,5;44;7\n1;4000;2.5;44;7\n",
            &ImportOptions::default(),
        );
        assert!(
            e.contains("line 3") && e.contains("`2.5`") && e.contains("decimal commas, detected"),
            "{e}"
        );
        let o = ImportOptions {
            decimal_comma: Some(true),
            ..ImportOptions::default()
        };
        assert!(err(GOOD, &o).contains("needs a delimiter other than `,`"));
    }

    /// A file of `n` samples `dt` apart with the given wheel load and
    /// longitudinal force.
    fn series(n: usize, dt: f64, fz: f64, fx: f64) -> String {
        let mut s = String::from("t,F_z,F_x,omega_T,omega_dr\n");
        for k in 0..n {
            s.push_str(&format!("{},{fz},{fx},44.4,7.0\n", k as f64 * dt));
        }
        s
    }

    #[test]
    fn a_plausible_file_has_no_warnings() {
        let m = parse(
            &series(50, 1e-3, 4000.0, 800.0),
            "m.csv",
            &ImportOptions::default(),
        )
        .unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn implausible_units_are_warned_about_with_the_option_that_fixes_them() {
        let o = ImportOptions::default();
        let text = |m: &Measurement| {
            m.warnings
                .iter()
                .map(|w| w.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        };
        // time stamps in ms read as s: "1.0 Hz over 1998 s"
        let m = parse(&series(1999, 1.0, 4000.0, 800.0), "m.csv", &o).unwrap();
        let w = text(&m);
        assert!(
            w.contains("1.000e0 Hz over 1.9980e3 s")
                && w.contains("give units = { t = \"ms\" } in [measurement]"),
            "{w}"
        );
        // kN read as N
        let m = parse(&series(50, 1e-3, 4.0, 0.8), "m.csv", &o).unwrap();
        let w = text(&m);
        assert!(
            w.contains("F_z = 4.0000e0 N") && w.contains("give units = { F_z = \"kN\" }"),
            "{w}"
        );
        // F_x in N, F_z in kN (the unit given for F_z only)
        let mut o2 = ImportOptions::default();
        o2.units.insert("F_z".into(), "kN".into());
        let m = parse(&series(50, 1e-3, 4.0, 800.0), "m.csv", &o2).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let m = parse(&series(50, 1e-3, 4000.0, 800.0), "m.csv", &o2).unwrap();
        let w = text(&m);
        assert!(w.contains("drop units = { F_z = \"kN\" }"), "{w}");
        // drum speed in rpm read as rad/s: 7 rad/s → 13 m/s, 67 rpm read as rad/s → 127 m/s
        let m = parse(
            "t,F_z,F_x,omega_T,omega_dr\n0,4000,0,420,67\n0.001,4000,0,420,67\n",
            "m.csv",
            &o,
        )
        .unwrap();
        let w = text(&m);
        assert!(
            w.contains("drum speed")
                && w.contains("(units = { omega_dr = \"rpm\" } in [measurement])"),
            "{w}"
        );
        // R_dyn in mm read as m
        let m = parse(
            "t,F_z,F_x,omega_T,omega_dr,R_dyn\n0,4000,0,44,7,300\n0.001,4000,0,44,7,300\n",
            "m.csv",
            &o,
        )
        .unwrap();
        let w = text(&m);
        assert!(w.contains("give units = { R_dyn = \"mm\" }"), "{w}");
        assert!(!w.contains("--"), "{w}");
    }
}
