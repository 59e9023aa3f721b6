//! How the command line reads a measurement: the import flags shared by
//! `measure`, `run --drive` and `calibrate` ([`ImportArgs`], [`DriveArgs`])
//! and the reading of a file with the warnings printed.

use std::path::Path;

use anyhow::{Context, Result, bail};
use slushsim::measure::Measurement;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::scenario::MeasurementSource;

/// How to read a measurement CSV.
#[derive(clap::Args, Clone, Default)]
pub struct ImportArgs {
    /// Map a channel to a column name, CHANNEL=NAME (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn; default names are the channel names).
    #[arg(long = "column", value_name = "CHANNEL=NAME")]
    pub columns: Vec<String>,
    /// Unit of a channel, CHANNEL=UNIT (t: s|ms; F_z, F_x: N|kN; omega_*: rad/s|rpm|deg/s; V_*: m/s|km/h; R_dyn: m|mm).
    #[arg(long = "unit", value_name = "CHANNEL=UNIT")]
    pub units: Vec<String>,
    /// Constant dynamic radius (m) when the file has no R_dyn column [default: 0.30].
    #[arg(long, allow_hyphen_values = true)]
    pub dynamic_radius: Option<f64>,
    /// Drum radius (m) [default: 1.9].
    #[arg(long, allow_hyphen_values = true)]
    pub drum_radius: Option<f64>,
    /// Zero-phase Butterworth low-pass of the channels, cut-off (Hz).
    #[arg(long, allow_hyphen_values = true)]
    pub cutoff: Option<f64>,
    /// Field delimiter: `,` `;` or `tab` [default: detected from the header row].
    #[arg(long, value_parser = parse_delimiter)]
    pub delimiter: Option<char>,
    /// Numbers are written with a decimal comma (0,5); --decimal-comma=false reads decimal points (0.5) even where a field of the first rows holds a comma [default: detected when the delimiter is not `,`].
    #[arg(
        long,
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "true",
        value_name = "BOOL"
    )]
    pub decimal_comma: Option<bool>,
}

/// How a measurement drives the model (`run --drive`, `calibrate`).
#[derive(clap::Args, Default)]
pub struct DriveArgs {
    /// How the measured drive channels (V_dr, V_T, F_z, R_dyn) become the model's drive: a GCV smoothing spline of each channel, or the samples as they are (PCHIP between them; the low-pass filtered ones with --cutoff) [default: spline].
    #[arg(long, value_enum)]
    pub conditioning: Option<slushsim::measure::condition::Conditioning>,
}

impl DriveArgs {
    /// The choice into a scenario's `[measurement]`.
    pub fn apply(&self, ms: &mut slushsim::scenario::MeasurementSource) {
        if let Some(c) = self.conditioning {
            ms.conditioning = Some(c);
        }
    }
}

fn parse_delimiter(s: &str) -> Result<char, String> {
    match s {
        "," | "comma" => Ok(','),
        ";" | "semicolon" => Ok(';'),
        "tab" | "\\t" | "\t" => Ok('\t'),
        _ => Err(format!("`{s}`: the delimiter must be `,`, `;` or `tab`")),
    }
}

fn pairs(v: &[String], what: &str) -> Result<std::collections::BTreeMap<String, String>> {
    let mut m = std::collections::BTreeMap::new();
    for p in v {
        let Some((k, val)) = p.split_once('=') else {
            bail!("--{what} {p}: expected CHANNEL=VALUE, e.g. --{what} t=time_ms");
        };
        m.insert(k.trim().to_string(), val.trim().to_string());
    }
    Ok(m)
}

impl ImportArgs {
    pub fn options(&self) -> Result<ImportOptions> {
        let d = ImportOptions::default();
        Ok(ImportOptions {
            columns: pairs(&self.columns, "column")?,
            units: pairs(&self.units, "unit")?,
            dynamic_radius: self.dynamic_radius.unwrap_or(d.dynamic_radius),
            drum_radius: self.drum_radius.unwrap_or(d.drum_radius),
            delimiter: self.delimiter,
            decimal_comma: self.decimal_comma,
        })
    }
    /// Sets the options given on the command line in a scenario's
    /// `[measurement]` section (the others stay as the scenario has them).
    pub fn apply_to(&self, ms: &mut MeasurementSource) -> Result<()> {
        let o = self.options()?;
        ms.columns.extend(o.columns);
        ms.units.extend(o.units);
        ms.dynamic_radius = self.dynamic_radius.or(ms.dynamic_radius);
        ms.cutoff_hz = self.cutoff.or(ms.cutoff_hz);
        ms.delimiter = o.delimiter.or(ms.delimiter);
        ms.decimal_comma = o.decimal_comma.or(ms.decimal_comma);
        Ok(())
    }
    pub fn is_set(&self) -> bool {
        !self.columns.is_empty()
            || !self.units.is_empty()
            || self.dynamic_radius.is_some()
            || self.drum_radius.is_some()
            || self.cutoff.is_some()
            || self.delimiter.is_some()
            || self.decimal_comma.is_some()
    }
}

pub fn read_measurement(path: &Path, o: &ImportOptions) -> Result<Measurement> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read measurement file {name}"))?;
    let m = parse(&text, &name, o)?;
    for w in &m.warnings {
        eprintln!("slushsim: warning: {name}: {}", super::hints::warning(w));
    }
    Ok(m)
}
