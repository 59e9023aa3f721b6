//! Scenario keys named by their path (`friction.mu_v0`, `drive.slip.to`):
//! the one mechanism behind `run --set section.key=value`, a study's
//! parameters and a calibration's free parameters. A key set this way is
//! validated exactly as in a file: the scenario is re-read from the edited
//! TOML tree, so an unknown key or a wrong type is the parser's error, and
//! [`Scenario::build`] checks the ranges.
//!
//! A drive signal (`drive.drum_speed`, `drive.slip`, …) set to a bare number
//! becomes the constant signal `{ kind = "constant", value = x }`.

use super::{KeyError, Scenario, ScenarioError};

/// Drive keys that hold a signal table rather than a number.
const SIGNAL_KEYS: [&str; 7] = [
    "drum_speed",
    "slip",
    "tire_speed",
    "wheel_load",
    "sub_block_load",
    "dynamic_radius",
    "slip_angle",
];

/// Splits `section.key=value` into the key path and its value. The value is
/// read as TOML (`0.35`, `"drum"`, `true`, `{ kind = "ramp", from = 0, to = 0.2 }`);
/// a bare word that is not TOML is taken as a string (`reference=drum`).
pub fn parse_assignment(text: &str) -> Result<(String, toml::Value), ScenarioError> {
    let bad = |error: KeyError| ScenarioError::Key {
        source_name: "assignment".to_string(),
        error,
    };
    let (path, value) = text.split_once('=').ok_or_else(|| {
        bad(KeyError::NotAnAssignment {
            text: text.to_string(),
        })
    })?;
    let path = path.trim();
    check_path(path).map_err(bad)?;
    let value = value.trim();
    if value.is_empty() {
        return Err(bad(KeyError::NoValue {
            path: path.to_string(),
        }));
    }
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    Ok((path.to_string(), parsed))
}

/// A key path is two or more dot-separated names of letters, digits and `_`.
fn check_path(path: &str) -> Result<(), KeyError> {
    let parts: Vec<&str> = path.split('.').collect();
    let ok = parts.len() >= 2
        && parts
            .iter()
            .all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
    if ok {
        Ok(())
    } else {
        Err(KeyError::NotAPath {
            path: path.to_string(),
        })
    }
}

impl Scenario {
    /// A copy with the keys set (in order), validated as in a file: an
    /// unknown key or a wrong type is a [`ScenarioError::Parse`] naming the
    /// key. Ranges are checked later by [`Scenario::build`], as for a file.
    ///
    /// # Example
    /// ```
    /// use slushsim::scenario::Scenario;
    /// let s = Scenario::default()
    ///     .with_values(&[("friction.mu_v0".into(), toml::Value::Float(0.35))])
    ///     .unwrap();
    /// assert_eq!(s.friction.mu_v0, 0.35);
    /// ```
    pub fn with_values(&self, values: &[(String, toml::Value)]) -> Result<Scenario, ScenarioError> {
        let mut tree = toml::Value::try_from(self).map_err(|e| ScenarioError::Parse {
            source_name: "scenario".to_string(),
            message: e.to_string(),
        })?;
        for (path, value) in values {
            set_in_tree(&mut tree, path, value.clone()).map_err(|error| ScenarioError::Key {
                source_name: format!("key {path}"),
                error,
            })?;
        }
        let keys: Vec<&str> = values.iter().map(|(p, _)| p.as_str()).collect();
        tree.try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Parse {
                source_name: format!("key {}", keys.join(", ")),
                message: super::plain_words(e.message().trim_end()),
            })
    }

    /// The value at a key path as the scenario holds it (`None` where the
    /// key is absent, e.g. an unset optional signal).
    pub fn value_at(&self, path: &str) -> Option<toml::Value> {
        let tree = toml::Value::try_from(self).ok()?;
        let mut node = &tree;
        for part in path.split('.') {
            node = node.as_table()?.get(part)?;
        }
        Some(node.clone())
    }
}

fn set_in_tree(tree: &mut toml::Value, path: &str, value: toml::Value) -> Result<(), KeyError> {
    check_path(path)?;
    let parts: Vec<&str> = path.split('.').collect();
    let (last, parents) = parts.split_last().expect("checked: two or more parts");
    let mut node = tree;
    for (depth, part) in parents.iter().enumerate() {
        let table = node.as_table_mut().ok_or_else(|| KeyError::NotASection {
            section: parts[..depth].join("."),
        })?;
        let missing = !table.contains_key(*part);
        if missing && depth + 1 < parents.len() {
            return Err(KeyError::ParentNotSet {
                section: parts[..=depth].join("."),
                path: path.to_string(),
            });
        }
        node = table
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    }
    let table = node.as_table_mut().ok_or_else(|| KeyError::NotASection {
        section: parents.join("."),
    })?;
    let is_signal = parents == ["drive"] && SIGNAL_KEYS.contains(last);
    let value = match value {
        toml::Value::Integer(_) | toml::Value::Float(_) if is_signal => {
            let mut t = toml::Table::new();
            t.insert("kind".into(), toml::Value::String("constant".into()));
            t.insert("value".into(), value);
            toml::Value::Table(t)
        }
        v => v,
    };
    table.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SignalSpec;

    #[test]
    fn assignment_reads_toml_values_and_bare_words() {
        let (p, v) = parse_assignment("friction.mu_v0=0.35").unwrap();
        assert_eq!(
            (p.as_str(), v),
            ("friction.mu_v0", toml::Value::Float(0.35))
        );
        let (_, v) = parse_assignment("layer_damping.reference=drum").unwrap();
        assert_eq!(v, toml::Value::String("drum".into()));
        let (_, v) = parse_assignment("column.layers = 18").unwrap();
        assert_eq!(v, toml::Value::Integer(18));
        for bad in [
            "friction",
            "mu_v0=1",
            "friction.mu_v0",
            "friction.mu_v0=",
            "a..b=1",
        ] {
            assert!(parse_assignment(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn values_are_set_and_signals_take_bare_numbers() {
        let s = Scenario::default()
            .with_values(&[
                ("column.layers".into(), toml::Value::Integer(18)),
                ("drive.drum_speed".into(), toml::Value::Float(20.0)),
                (
                    "layer_damping.reference".into(),
                    toml::Value::String("drum".into()),
                ),
            ])
            .unwrap();
        assert_eq!(s.column.layers, 18);
        assert_eq!(s.drive.drum_speed, SignalSpec::constant(20.0));
        assert_eq!(
            s.value_at("layer_damping.reference"),
            Some(toml::Value::String("drum".into()))
        );
        // Everything else is untouched.
        assert_eq!(s.friction, Scenario::default().friction);
    }

    #[test]
    fn unknown_key_and_wrong_type_are_named() {
        let e = Scenario::default()
            .with_values(&[("friction.mu_v00".into(), toml::Value::Float(0.3))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("friction.mu_v00") && e.contains("mu_v00"), "{e}");
        let e = Scenario::default()
            .with_values(&[("column.layers".into(), toml::Value::String("nine".into()))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("column.layers"), "{e}");
        let e = Scenario::default()
            .with_values(&[("nosuch.key".into(), toml::Value::Float(1.0))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("nosuch"), "{e}");
    }
}
