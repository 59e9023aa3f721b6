//! The MF 6.1 tire property file (`.tir`, the TeimOrbit layout of MF-Tyre
//! and the MDI/ADAMS tools; docs/model.md §19): a writer of the one layout
//! slushsim writes ([`write_tir`]) and a reader of such files and of
//! third-party MF 6.1 files ([`read_tir`]).
//!
//! The layout: `$` and `!` start comment lines (and `$` a comment after a
//! value), `[SECTION]` lines open sections, `KEY = value` lines give
//! numbers or quoted strings; keys and section names are read
//! case-insensitively. The header comment of a written file names the
//! source, the coefficients fitted and those left neutral, the residual
//! per channel and load, and — first in the file — a `DO NOT USE AS IS`
//! mark with the reasons when the fit should not be trusted.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::coefficients::{Coefficients, Mf61, Section};
use super::error::TirError;

/// A force or moment channel of the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Longitudinal force F_x \[N\].
    Fx,
    /// Lateral force F_y \[N\].
    Fy,
    /// Aligning moment M_z \[N·m\].
    Mz,
}

impl Channel {
    /// `F_x`, `F_y`, `M_z`.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Fx => "F_x",
            Channel::Fy => "F_y",
            Channel::Mz => "M_z",
        }
    }
    /// `N` or `N m`.
    pub fn unit(self) -> &'static str {
        match self {
            Channel::Mz => "N m",
            _ => "N",
        }
    }
}

/// The residual of one channel at one load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// The channel, e.g. F_x.
    pub channel: Channel,
    /// The load of these points \[N\].
    pub fz: f64,
    /// Points of the channel at this load [-].
    pub points: usize,
    /// RMS of (file − data) \[N\] or \[N·m\].
    pub rms: f64,
    /// `rms / F_z` [-] (forces) or `rms / (F_z R_0)` [-] (M_z).
    pub rms_normalised: f64,
}

/// The data's range: the file's `[LONG_SLIP_RANGE]`, `[SLIP_ANGLE_RANGE]`
/// and `[VERTICAL_FORCE_RANGE]`, where the coefficients were fitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ranges {
    /// κ from, to [-].
    pub kappa: (f64, f64),
    /// α from, to \[rad\].
    pub alpha: (f64, f64),
    /// F_z from, to \[N\].
    pub fz: (f64, f64),
}

/// What the header comment of a written file says.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Lines naming the source (scenario, model, test matrix or
    /// measurement).
    pub source: Vec<String>,
    /// The fitted coefficients with their standard errors, if known.
    pub fitted: BTreeMap<String, Option<f64>>,
    /// Why a coefficient of the model was left neutral (not determined);
    /// those of the model not listed here or in `fitted` are "not
    /// determined: no data for its group".
    pub not_determined: BTreeMap<String, String>,
    /// The residual per channel and load.
    pub residuals: Vec<Residual>,
    /// Why the file should not be used as is; non-empty marks the file
    /// `DO NOT USE AS IS`.
    pub warnings: Vec<String>,
    /// Cautions that do not make the file unusable within the data's range
    /// (a coefficient the data do not pin down, a peak outside the data).
    #[serde(default)]
    pub cautions: Vec<String>,
}

/// A tire property file: the tire, the data's range and the header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TireFile {
    /// The tire: its coefficients and nominal values.
    pub tire: Mf61,
    /// Where the coefficients were fitted (the file's range sections).
    pub ranges: Ranges,
    /// What the header comment says.
    pub header: Header,
}

/// The mark of a file that should not be used as is.
pub(crate) const DO_NOT_USE: &str = "DO NOT USE AS IS";

fn rule(s: &mut String, name: &str) {
    let _ = writeln!(s, "${:->69}", name);
}

fn kv(s: &mut String, key: &str, value: &str, comment: &str) {
    if comment.is_empty() {
        let _ = writeln!(s, "{key:<25}= {value}");
    } else {
        let _ = writeln!(s, "{key:<25}= {value:<20}$ {comment}");
    }
}

/// A number as the shortest text that reads back to the same f64.
fn num(v: f64) -> String {
    let t = format!("{v:?}");
    t.strip_suffix(".0").map(str::to_string).unwrap_or(t)
}

/// Wraps `items` into comment lines of at most ~78 characters after `lead`.
fn wrapped(s: &mut String, lead: &str, items: &[String]) {
    let mut line = format!("$ {lead}");
    for it in items {
        if line.len() + it.len() + 1 > 78 {
            let _ = writeln!(s, "{line}");
            line = "$    ".into();
        }
        line.push(' ');
        line.push_str(it);
    }
    let _ = writeln!(s, "{line}");
}

/// The file's text (SI units, `FITTYP = 61`). The values are written in
/// full (shortest round-trip form), so [`read_tir`] gives back the same
/// numbers.
pub fn write_tir(f: &TireFile) -> String {
    let h = &f.header;
    let mut s = String::new();
    if !h.warnings.is_empty() {
        let _ = writeln!(s, "$ *** {DO_NOT_USE}: the fit should not be trusted ***");
        for w in &h.warnings {
            let _ = writeln!(s, "$ ***   {w}");
        }
    }
    s.push_str("[MDI_HEADER]\n");
    kv(&mut s, "FILE_TYPE", "'tir'", "");
    kv(&mut s, "FILE_VERSION", "3.0", "");
    kv(&mut s, "FILE_FORMAT", "'ASCII'", "");
    let _ = writeln!(s, "! : TIRE_VERSION : MF-Tyre 6.1");
    let _ = writeln!(
        s,
        "! : COMMENT : written by slushsim {}",
        env!("CARGO_PKG_VERSION")
    );
    write_header(&mut s, h);
    for (rule_name, section, entries) in operating_sections(f) {
        if let Some(r) = rule_name {
            rule(&mut s, r);
        }
        let _ = writeln!(s, "[{section}]");
        for (key, value, comment) in entries {
            kv(&mut s, key, &value, comment);
        }
    }
    write_coefficients(&mut s, &f.tire, h);
    s
}

/// The header comment: the model, the source, the coefficients fitted and
/// left neutral (grouped by reason), the residuals, the cautions and the
/// verdict on the fit's quality.
fn write_header(s: &mut String, h: &Header) {
    rule(s, "header");
    let _ = writeln!(
        s,
        "$ Magic Formula 6.1 (Pacejka, Tire and Vehicle Dynamics, 3rd ed., 4.3.2),"
    );
    let _ = writeln!(
        s,
        "$ camber and turn slip zero, scaling factors 1, ISO signs, SI units."
    );
    for l in &h.source {
        let _ = writeln!(s, "$ {l}");
    }
    let fitted: Vec<String> = h
        .fitted
        .iter()
        .map(|(k, e)| match e {
            Some(e) => format!("{k}(±{e:.2e})"),
            None => k.clone(),
        })
        .collect();
    if fitted.is_empty() {
        let _ = writeln!(s, "$ fitted: none");
    } else {
        wrapped(s, "fitted (± standard error):", &fitted);
    }
    for (why, names) in &neutral_by_reason(h) {
        wrapped(s, &format!("neutral, not determined ({why}):"), names);
    }
    let _ = writeln!(
        s,
        "$ neutral, outside the model: camber, turn slip, M_x, M_y and pressure"
    );
    let _ = writeln!(s, "$   terms (the coefficients marked 'outside' below).");
    if !h.residuals.is_empty() {
        let _ = writeln!(s, "$ residual RMS (file - data) per channel and load:");
        for r in &h.residuals {
            let _ = writeln!(
                s,
                "$   {} at F_z = {:.1} N: {:.4e} {} ({:.3e} of F_z{}), {} points",
                r.channel.name(),
                r.fz,
                r.rms,
                r.channel.unit(),
                r.rms_normalised,
                if r.channel == Channel::Mz { " R_0" } else { "" },
                r.points
            );
        }
    }
    for c in &h.cautions {
        let _ = writeln!(s, "$ caution: {c}");
    }
    if h.warnings.is_empty() {
        let _ = writeln!(
            s,
            "$ quality: the fit follows its data within their noise (or 2 % of the peak)."
        );
    } else {
        let _ = writeln!(s, "$ {DO_NOT_USE}:");
        for w in &h.warnings {
            let _ = writeln!(s, "$   {w}");
        }
    }
}

/// The model's coefficients that were not fitted, grouped by why.
fn neutral_by_reason(h: &Header) -> BTreeMap<&str, Vec<String>> {
    let mut by_reason: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for i in Coefficients::INFO
        .iter()
        .filter(|i| i.used && i.section != Section::Scaling)
    {
        if h.fitted.contains_key(i.name) {
            continue;
        }
        let why = h
            .not_determined
            .get(i.name)
            .map(String::as_str)
            .unwrap_or("no data for its group");
        by_reason.entry(why).or_default().push(i.name.to_string());
    }
    by_reason
}

/// One section before the coefficients: the rule above it (if any), its
/// name, and its `(key, value, comment)` lines.
type FixedSection = (
    Option<&'static str>,
    &'static str,
    Vec<(&'static str, String, &'static str)>,
);

/// The sections of units, model, dimensions, operating conditions, load
/// and the data's ranges, in file order.
fn operating_sections(f: &TireFile) -> Vec<FixedSection> {
    let t = &f.tire;
    let r = &f.ranges;
    let text = |v: &str| v.to_string();
    vec![
        (
            Some("units"),
            "UNITS",
            vec![
                ("LENGTH", text("'meter'"), ""),
                ("FORCE", text("'newton'"), ""),
                ("ANGLE", text("'radian'"), ""),
                ("MASS", text("'kg'"), ""),
                ("TIME", text("'second'"), ""),
            ],
        ),
        (
            Some("model"),
            "MODEL",
            vec![
                ("FITTYP", text("61"), "Magic Formula 6.1"),
                (
                    "TYRESIDE",
                    text("'LEFT'"),
                    "coefficients as fitted, not mirrored",
                ),
                ("LONGVL", num(t.longvl), "reference speed [m/s]"),
            ],
        ),
        (
            Some("dimensions"),
            "DIMENSION",
            vec![("UNLOADED_RADIUS", num(t.unloaded_radius), "R_0 [m]")],
        ),
        (
            Some("operating conditions"),
            "OPERATING_CONDITIONS",
            vec![
                ("INFLPRES", num(t.inflpres), "inflation pressure [Pa]"),
                ("NOMPRES", num(t.nompres), "nominal pressure [Pa]"),
            ],
        ),
        (
            Some("vertical"),
            "VERTICAL",
            vec![("FNOMIN", num(t.fnomin), "nominal wheel load F_z0 [N]")],
        ),
        (
            Some("ranges of the data"),
            "LONG_SLIP_RANGE",
            vec![
                ("KPUMIN", num(r.kappa.0), "smallest kappa of the data [-]"),
                ("KPUMAX", num(r.kappa.1), "largest kappa of the data [-]"),
            ],
        ),
        (
            None,
            "SLIP_ANGLE_RANGE",
            vec![
                ("ALPMIN", num(r.alpha.0), "smallest alpha of the data [rad]"),
                ("ALPMAX", num(r.alpha.1), "largest alpha of the data [rad]"),
            ],
        ),
        (
            None,
            "INCLINATION_ANGLE_RANGE",
            vec![
                ("CAMMIN", text("0"), "camber is zero [rad]"),
                ("CAMMAX", text("0"), "camber is zero [rad]"),
            ],
        ),
        (
            None,
            "VERTICAL_FORCE_RANGE",
            vec![
                ("FZMIN", num(r.fz.0), "smallest load of the data [N]"),
                ("FZMAX", num(r.fz.1), "largest load of the data [N]"),
            ],
        ),
    ]
}

/// Every coefficient section, each coefficient with its status (fitted,
/// neutral and why) and what it is.
fn write_coefficients(s: &mut String, t: &Mf61, h: &Header) {
    let c = &t.coefficients;
    for sec in Section::ALL {
        rule(s, &sec.name().to_lowercase());
        let _ = writeln!(s, "[{}]", sec.name());
        for i in Coefficients::INFO.iter().filter(|i| i.section == sec) {
            let v = c.get(i.name).expect("INFO names are fields");
            let status = if sec == Section::Scaling {
                "1"
            } else if h.fitted.contains_key(i.name) {
                "fitted"
            } else if i.used {
                "neutral: not determined"
            } else {
                "neutral: outside"
            };
            let what = i.what.trim_end_matches('.');
            kv(s, i.name, &num(v), &format!("{status}; {what}"));
        }
    }
}

/// A value of the file: a number or a quoted string.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Number(f64),
    Text(String),
}

/// What [`read_tir`] gives back.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadTire {
    /// The tire: its coefficients and nominal values.
    pub tire: Mf61,
    /// The ranges, when the file has all four of KPUMIN/MAX, ALPMIN/MAX and
    /// FZMIN/MAX.
    pub ranges: Option<Ranges>,
    /// Whether the file is marked `DO NOT USE AS IS` in a comment.
    pub do_not_use: bool,
}

struct Entry {
    value: Value,
    raw: String,
    line: usize,
}

/// Sections whose every non-comment line must be `KEY = value`; others
/// (`[SHAPE]` tables, …) may hold other lines, which are skipped.
const STRICT: [&str; 12] = [
    "MDI_HEADER",
    "UNITS",
    "MODEL",
    "DIMENSION",
    "OPERATING_CONDITIONS",
    "VERTICAL",
    "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS",
    "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ROLLING_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
];

fn parse_value(v: &str) -> Option<(Value, String)> {
    let v = v.trim();
    if let Some(q) = v.chars().next().filter(|c| *c == '\'' || *c == '"') {
        let rest = &v[1..];
        let end = rest.find(q)?;
        return Some((
            Value::Text(rest[..end].to_string()),
            v[..end + 2].to_string(),
        ));
    }
    // a number, up to a trailing comment
    let end = v.find(['$', '!']).unwrap_or(v.len());
    let t = v[..end].trim();
    let n: f64 = t.replace(['D', 'd'], "e").parse().ok()?;
    Some((Value::Number(n), t.to_string()))
}

/// Reads an MF 6.1 property file named `file` (for the messages). Refuses,
/// naming the line: a file whose `FITTYP` is not 61 (MF 5.2 files, 6 or 21,
/// and MF 6.2 ones, 62, have other equations), units other than SI, a
/// scaling factor other than 1 (the evaluator has none), a missing
/// section or key that the equations use, and lines it cannot read.
pub fn read_tir(text: &str, file: &str) -> Result<ReadTire, TirError> {
    let (entries, do_not_use) = parse(text, file)?;
    let e = Entries { entries, file };
    // the version first: a file of another version fails on that, not on
    // a key it does not have
    e.check_version()?;
    e.check_units()?;
    let fnomin = e.positive("VERTICAL", "FNOMIN", true)?.expect("required");
    let unloaded_radius = e
        .positive("DIMENSION", "UNLOADED_RADIUS", true)?
        .expect("required");
    let longvl = e.positive("MODEL", "LONGVL", true)?.expect("required");
    let nompres = e
        .positive("OPERATING_CONDITIONS", "NOMPRES", true)?
        .expect("required");
    let inflpres = e
        .positive("OPERATING_CONDITIONS", "INFLPRES", false)?
        .unwrap_or(nompres);
    let coefficients = e.coefficients()?;
    let ranges = e.ranges()?;
    Ok(ReadTire {
        tire: Mf61 {
            fnomin,
            unloaded_radius,
            longvl,
            nompres,
            inflpres,
            coefficients,
        },
        ranges,
        do_not_use,
    })
}

/// The entries of a file by (section, key), upper case.
type EntryMap = BTreeMap<(String, String), Entry>;

/// The `KEY = value` entries of `text` by section, and whether a comment
/// marks it `DO NOT USE AS IS`.
fn parse(text: &str, file: &str) -> Result<(EntryMap, bool), TirError> {
    let syntax = |line: usize, message: String| TirError::Syntax {
        file: file.to_string(),
        line,
        message,
    };
    let mut entries = EntryMap::new();
    let mut section: Option<String> = None;
    let mut do_not_use = false;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let l = raw.trim_start_matches('\u{feff}').trim();
        if l.is_empty() {
            continue;
        }
        if l.starts_with('$') || l.starts_with('!') {
            do_not_use |= l.contains(DO_NOT_USE);
            continue;
        }
        if let Some(rest) = l.strip_prefix('[') {
            let Some(end) = rest.find(']') else {
                return Err(syntax(line, format!("a section name without ']': {l}")));
            };
            section = Some(rest[..end].trim().to_uppercase());
            continue;
        }
        let strict = section.as_deref().is_some_and(|s| STRICT.contains(&s));
        let Some((key, value)) = l.split_once('=') else {
            if strict || section.is_none() {
                return Err(syntax(line, format!("expected KEY = value, got: {l}")));
            }
            continue;
        };
        let key = key.trim().to_uppercase();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            if strict || section.is_none() {
                return Err(syntax(line, format!("not a key: {}", key.trim())));
            }
            continue;
        }
        let Some(sec) = section.clone() else {
            return Err(syntax(line, format!("{key} before the first [SECTION]")));
        };
        let Some((value, raw_value)) = parse_value(value) else {
            if strict {
                return Err(syntax(
                    line,
                    format!(
                        "{key} = {}: not a number or a quoted string",
                        value.split(['$', '!']).next().unwrap_or("").trim()
                    ),
                ));
            }
            continue;
        };
        if let Some(prev) = entries.get(&(sec.clone(), key.clone())) {
            return Err(syntax(
                line,
                format!("{key} given twice in [{sec}] (first on line {})", prev.line),
            ));
        }
        entries.insert(
            (sec, key),
            Entry {
                value,
                raw: raw_value,
                line,
            },
        );
    }
    Ok((entries, do_not_use))
}

/// The parsed entries of the file named `file`, and the checks on them.
struct Entries<'a> {
    entries: EntryMap,
    file: &'a str,
}

/// The SI units a file may give, by key (the first is the one written).
const SI_UNITS: [(&str, &[&str]); 5] = [
    ("LENGTH", &["meter", "metre", "m"]),
    ("FORCE", &["newton", "n"]),
    ("ANGLE", &["radian", "radians", "rad"]),
    ("MASS", &["kg", "kilogram"]),
    ("TIME", &["second", "seconds", "s", "sec"]),
];

impl Entries<'_> {
    fn get(&self, sec: &str, key: &str) -> Option<&Entry> {
        self.entries.get(&(sec.to_string(), key.to_string()))
    }

    fn missing(&self, sec: &str, key: &str) -> TirError {
        TirError::Missing {
            file: self.file.to_string(),
            section: sec.to_string(),
            key: key.to_string(),
        }
    }

    fn value_error(&self, e: &Entry, key: &str, message: &str) -> TirError {
        TirError::Value {
            file: self.file.to_string(),
            line: e.line,
            key: key.to_string(),
            value: e.raw.clone(),
            message: message.to_string(),
        }
    }

    /// The finite number at `key` of `sec`, if given.
    fn number(&self, sec: &str, key: &str) -> Result<Option<(f64, &Entry)>, TirError> {
        match self.get(sec, key) {
            None => Ok(None),
            Some(e) => match e.value {
                Value::Number(v) if v.is_finite() => Ok(Some((v, e))),
                _ => Err(self.value_error(e, key, "must be a finite number")),
            },
        }
    }

    /// The number > 0 at `key` of `sec`; an error if `required` and missing.
    fn positive(&self, sec: &str, key: &str, required: bool) -> Result<Option<f64>, TirError> {
        match self.number(sec, key)? {
            None if required => Err(self.missing(sec, key)),
            None => Ok(None),
            Some((v, _)) if v > 0.0 => Ok(Some(v)),
            Some((_, e)) => Err(self.value_error(e, key, "must be > 0")),
        }
    }

    /// `FITTYP = 61`, or why the file is not MF 6.1.
    fn check_version(&self) -> Result<(), TirError> {
        let Some(fittyp) = self.get("MODEL", "FITTYP") else {
            return Err(TirError::NotMf61 {
                file: self.file.to_string(),
                line: None,
                reason: "no FITTYP in [MODEL]".into(),
            });
        };
        if fittyp.value == Value::Number(61.0) {
            return Ok(());
        }
        let what = match fittyp.value {
            Value::Number(v) if v == 6.0 || v == 21.0 => " (MF 5.2)",
            Value::Number(62.0) => " (MF 6.2)",
            _ => "",
        };
        Err(TirError::NotMf61 {
            file: self.file.to_string(),
            line: Some(fittyp.line),
            reason: format!(
                "FITTYP = {}{what}; this reader reads MF 6.1 files, FITTYP = 61",
                fittyp.raw
            ),
        })
    }

    /// SI units in `[UNITS]` (MASS and TIME may be missing).
    fn check_units(&self) -> Result<(), TirError> {
        for (key, valid) in SI_UNITS {
            match self.get("UNITS", key) {
                None if ["MASS", "TIME"].contains(&key) => {}
                None => return Err(self.missing("UNITS", key)),
                Some(e) => {
                    let ok = matches!(&e.value, Value::Text(t) if valid.contains(&t.trim().to_lowercase().as_str()));
                    if !ok {
                        return Err(self.value_error(
                            e,
                            key,
                            &format!("only SI units are read ({})", valid[0]),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Every coefficient: those the equations use required, the scaling
    /// factors 1 and `LMUV` 0.
    fn coefficients(&self) -> Result<Coefficients, TirError> {
        let mut c = Coefficients::neutral();
        for i in Coefficients::INFO {
            let sec = i.section.name();
            match self.number(sec, i.name)? {
                Some((v, e)) => {
                    if i.section == Section::Scaling && v != 1.0 {
                        return Err(self.value_error(
                            e,
                            i.name,
                            "scaling factors other than 1 are not supported (the evaluator has lambda = 1)",
                        ));
                    }
                    *c.get_mut(i.name).expect("INFO names are fields") = v;
                }
                None if i.used && i.section != Section::Scaling => {
                    return Err(self.missing(sec, i.name));
                }
                None => {}
            }
        }
        if let Some((v, e)) = self.number("SCALING_COEFFICIENTS", "LMUV")?
            && v != 0.0
        {
            return Err(self.value_error(
                e,
                "LMUV",
                "a speed-dependent friction scaling is not supported (must be 0)",
            ));
        }
        Ok(c)
    }

    /// The ranges, when all four sections give both of their bounds.
    fn ranges(&self) -> Result<Option<Ranges>, TirError> {
        let pair = |sec: &str, a: &str, b: &str| -> Result<Option<(f64, f64)>, TirError> {
            Ok(match (self.number(sec, a)?, self.number(sec, b)?) {
                (Some((x, _)), Some((y, _))) => Some((x, y)),
                _ => None,
            })
        };
        Ok(
            match (
                pair("LONG_SLIP_RANGE", "KPUMIN", "KPUMAX")?,
                pair("SLIP_ANGLE_RANGE", "ALPMIN", "ALPMAX")?,
                pair("VERTICAL_FORCE_RANGE", "FZMIN", "FZMAX")?,
            ) {
                (Some(kappa), Some(alpha), Some(fz)) => Some(Ranges { kappa, alpha, fz }),
                _ => None,
            },
        )
    }
}
