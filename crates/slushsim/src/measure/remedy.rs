//! The settings a hint of the measurement import names, apart from how a
//! caller spells them (issue 27; docs/decisions.md, "Hints without
//! command-line words").
//!
//! A file that reads badly ([`super::error::ImportError`]) or whose numbers look
//! like a wrong unit ([`super::plausible::ImportWarning`]) says which
//! setting of the import may fix it: the delimiter, the decimal comma, a
//! channel's unit, a radius. The library names each [`Remedy`] as the
//! scenario's `[measurement]` section (and [`super::ImportOptions`]) spell
//! it, `delimiter = ";" in [measurement]`; a front end spells the same
//! value in its own words (the command line `--delimiter ';'`, the Python
//! package `delimiter=";"`) with [`Hint::spelt`] or the `message_with` of
//! the error or warning that carries the hint.

use std::fmt;

/// One setting of the measurement import that a hint names, with the value
/// that may fix the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Remedy {
    /// The field delimiter, `,`, `;` or a tab ([`super::ImportOptions::delimiter`]).
    Delimiter(char),
    /// Whether numbers are read with a decimal comma, `0,5` (`true`), or a
    /// decimal point (`false`) ([`super::ImportOptions::decimal_comma`]).
    DecimalComma(bool),
    /// The mapping of a channel to a column name
    /// ([`super::ImportOptions::columns`]), in general.
    Column,
    /// `channel` read in `unit` ([`super::ImportOptions::units`]), e.g.
    /// F_z in kN.
    Unit {
        /// The channel, e.g. `F_z`.
        channel: &'static str,
        /// The unit, e.g. `kN`.
        unit: &'static str,
    },
    /// The unit of `channel`, one of `allowed`.
    UnitOf {
        /// The channel, e.g. `t`.
        channel: &'static str,
        /// The units the channel accepts, e.g. `["s", "ms"]`.
        allowed: &'static [&'static str],
    },
    /// The units of the channels, in general.
    Units,
    /// The constant dynamic radius R_dyn \[m\] used when the file has no
    /// R_dyn column ([`super::ImportOptions::dynamic_radius`]).
    DynamicRadius,
    /// The drum radius R_drum \[m\] that turns ω_dr into V_dr
    /// ([`super::ImportOptions::drum_radius`]; `drive.drum_radius` of a
    /// scenario).
    DrumRadius,
}

/// A delimiter as a TOML (and Python) string literal's content: `\t` for a tab.
pub fn escaped(c: char) -> String {
    match c {
        '\t' => "\\t".into(),
        c => c.to_string(),
    }
}

impl fmt::Display for Remedy {
    /// The setting as a scenario's `[measurement]` section spells it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Remedy::Delimiter(c) => write!(f, "delimiter = \"{}\" in [measurement]", escaped(c)),
            Remedy::DecimalComma(b) => write!(f, "decimal_comma = {b} in [measurement]"),
            Remedy::Column => f.write_str("columns = { CHANNEL = \"NAME\" } in [measurement]"),
            Remedy::Unit { channel, unit } => {
                write!(f, "units = {{ {channel} = \"{unit}\" }} in [measurement]")
            }
            Remedy::UnitOf { channel, allowed } => write!(
                f,
                "units = {{ {channel} = {} }} in [measurement]",
                quoted_alternatives(allowed)
            ),
            Remedy::Units => f.write_str("units in [measurement]"),
            Remedy::DynamicRadius => f.write_str("dynamic_radius in [measurement]"),
            Remedy::DrumRadius => f.write_str("drive.drum_radius"),
        }
    }
}

/// `"s" | "ms"`: the units a channel accepts as string literals.
pub fn quoted_alternatives(allowed: &[&str]) -> String {
    allowed
        .iter()
        .map(|u| format!("\"{u}\""))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// A piece of a hint: its words, or a setting that the printer spells.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    Text(String),
    Setting(Remedy),
}

/// The words of a hint with the settings they name: `if F_z is in kN, give
/// ` then [`Remedy::Unit`]. [`fmt::Display`] spells the settings as the
/// library does ([`Remedy`]'s own); [`Hint::spelt`] in a front end's words.
/// An empty hint prints nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hint(Vec<Part>);

impl Hint {
    /// A hint that starts with `words`.
    pub(crate) fn text(words: impl Into<String>) -> Hint {
        Hint(vec![Part::Text(words.into())])
    }

    /// The hint followed by `words`.
    pub(crate) fn then(mut self, words: impl Into<String>) -> Hint {
        self.0.push(Part::Text(words.into()));
        self
    }

    /// The hint followed by the setting `r`.
    pub(crate) fn setting(mut self, r: Remedy) -> Hint {
        self.0.push(Part::Setting(r));
        self
    }

    /// The hint followed by `other`.
    pub(crate) fn and(mut self, other: Hint) -> Hint {
        self.0.extend(other.0);
        self
    }

    /// Whether the hint says nothing.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The settings the hint names, in order.
    pub fn remedies(&self) -> Vec<Remedy> {
        self.0
            .iter()
            .filter_map(|p| match p {
                Part::Setting(r) => Some(*r),
                Part::Text(_) => None,
            })
            .collect()
    }

    /// The hint with each setting spelt by `spell` (a front end's flag or
    /// keyword for it).
    pub fn spelt(&self, spell: &dyn Fn(&Remedy) -> String) -> String {
        self.0
            .iter()
            .map(|p| match p {
                Part::Text(t) => t.clone(),
                Part::Setting(r) => spell(r),
            })
            .collect()
    }
}

impl fmt::Display for Hint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.spelt(&|r| r.to_string()))
    }
}

impl serde::Serialize for Hint {
    /// As its text in the library's words.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// `message` (which ends with `hint` in the library's words) with the hint
/// spelt by `spell`; `message` as it is where it does not end with the hint.
pub(crate) fn respelt(message: String, hint: &Hint, spell: &dyn Fn(&Remedy) -> String) -> String {
    match message.strip_suffix(&hint.to_string()) {
        Some(body) => format!("{body}{}", hint.spelt(spell)),
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each setting in the library's words: the scenario's key and value,
    /// never a command-line flag.
    #[test]
    fn the_library_spells_each_setting_as_the_scenario_does() {
        let cases = [
            (Remedy::Delimiter(';'), "delimiter = \";\" in [measurement]"),
            (
                Remedy::Delimiter('\t'),
                "delimiter = \"\\t\" in [measurement]",
            ),
            (
                Remedy::DecimalComma(false),
                "decimal_comma = false in [measurement]",
            ),
            (
                Remedy::Column,
                "columns = { CHANNEL = \"NAME\" } in [measurement]",
            ),
            (
                Remedy::Unit {
                    channel: "F_z",
                    unit: "kN",
                },
                "units = { F_z = \"kN\" } in [measurement]",
            ),
            (
                Remedy::UnitOf {
                    channel: "t",
                    allowed: &["s", "ms"],
                },
                "units = { t = \"s\" | \"ms\" } in [measurement]",
            ),
            (Remedy::Units, "units in [measurement]"),
            (Remedy::DynamicRadius, "dynamic_radius in [measurement]"),
            (Remedy::DrumRadius, "drive.drum_radius"),
        ];
        for (r, text) in cases {
            assert_eq!(r.to_string(), text);
            assert!(!text.contains("--"), "{text}");
        }
    }

    /// A hint keeps its words and spells only its settings another way;
    /// a message that ends with the hint is respelt, another is kept.
    #[test]
    fn a_hint_is_respelt_setting_by_setting() {
        let h = Hint::text("give ")
            .setting(Remedy::Delimiter(';'))
            .then(" or ")
            .setting(Remedy::DrumRadius);
        assert_eq!(
            h.to_string(),
            "give delimiter = \";\" in [measurement] or drive.drum_radius"
        );
        let flag = |r: &Remedy| format!("<{r:?}>");
        assert_eq!(h.spelt(&flag), "give <Delimiter(';')> or <DrumRadius>");
        assert_eq!(h.remedies(), [Remedy::Delimiter(';'), Remedy::DrumRadius]);
        let m = format!("f.csv: bad; {h}");
        assert_eq!(
            respelt(m, &h, &flag),
            "f.csv: bad; give <Delimiter(';')> or <DrumRadius>"
        );
        assert_eq!(respelt("other".into(), &h, &flag), "other");
        assert_eq!(respelt("plain".into(), &Hint::default(), &flag), "plain");
        assert!(Hint::default().is_empty() && !h.is_empty());
        assert_eq!(
            serde_json::to_value(&h).unwrap(),
            serde_json::json!(h.to_string())
        );
    }
}
