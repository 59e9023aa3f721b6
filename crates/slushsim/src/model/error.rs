//! The error of an invalid model parameter, and how its value is shown:
//! below every file of `model/` that validates (params.rs, thermal.rs,
//! column.rs), so none of them imports another for it.

use thiserror::Error;

/// One invalid parameter: which key, what it was, what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("invalid `{key}` = {value}: {allowed}")]
pub struct ParamError {
    /// Dotted key as in the scenario file, e.g. `sub_block.mass`.
    pub key: String,
    /// The value as given.
    pub value: String,
    /// What would be valid.
    pub allowed: String,
}

impl ParamError {
    /// `value` is shown as a user wrote it: numbers far from 1 in
    /// scientific notation ([`Num`]), never as 300 digits.
    pub fn new(key: impl Into<String>, value: impl ParamValue, allowed: impl Into<String>) -> Self {
        ParamError {
            key: key.into(),
            value: value.shown(),
            allowed: allowed.into(),
        }
    }
}

/// A number in a message: as written (`0.001`, `950`) between 1e-4 and 1e6,
/// in scientific notation (`1e300`, `-2.5e-7`) outside, each in its shortest
/// form that reads back to the same value. Rust's `{}` would print `1e300`
/// as 301 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() || v == 0.0 || (1e-4..1e6).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// What a [`ParamError`] can show as the offending value.
pub trait ParamValue {
    /// The value as the message shows it.
    fn shown(&self) -> String;
}

impl ParamValue for f64 {
    fn shown(&self) -> String {
        Num(*self).to_string()
    }
}

impl ParamValue for &f64 {
    fn shown(&self) -> String {
        Num(**self).to_string()
    }
}

macro_rules! shown_by_display {
    ($($t:ty),*) => {$(
        impl ParamValue for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
shown_by_display!(usize, u64, i32, &str, String);
