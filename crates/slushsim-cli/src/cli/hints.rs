//! An error as the command line prints it: the chain of causes on one line,
//! and the flag to change where the library's message names a setting in
//! its own terms (the library, which Python users see too, never names a
//! command-line flag; issue 27). A measurement's hints are typed
//! ([`Remedy`]): the command line spells each as its flag ([`flag_of`]).

use std::error::Error;

use slushsim::calibrate::CalibrateError;
use slushsim::convergence::ConvergenceError;
use slushsim::measure::csv::ImportError;
use slushsim::measure::plausible::ImportWarning;
use slushsim::measure::remedy::Remedy;
use slushsim::output::resultdir::OutputError;
use slushsim::rolling::set::RollingSetError;
use slushsim::setup::SetupError;
use slushsim::study::StudyError;
use slushsim::tiretest::TireTestError;

/// `e` and its causes joined by `: `, a cause left out where the message
/// before already ends with it (a library error that prints its source),
/// a measurement's hints spelt as flags, then the flag hint of the first
/// cause that has one, in parentheses.
pub fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let m = cause.to_string();
        if text.ends_with(&m) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&m);
    }
    // an import error's text may stand inside an outer one's
    for ie in e.chain().filter_map(import_error) {
        text = text.replace(&ie.to_string(), &ie.message_with(&flag_of));
    }
    match e.chain().find_map(flag) {
        Some(f) => format!("{text} ({f})"),
        None => text,
    }
}

/// A setting of the measurement import as the command line's flag
/// (crates/slushsim-cli/src/cli/import.rs).
pub fn flag_of(r: &Remedy) -> String {
    match *r {
        Remedy::Delimiter(c) => format!(
            "--delimiter {}",
            match c {
                '\t' => "tab".to_string(),
                ';' => "';'".to_string(),
                c => c.to_string(),
            }
        ),
        Remedy::DecimalComma(true) => "--decimal-comma".into(),
        Remedy::DecimalComma(false) => "--decimal-comma=false".into(),
        Remedy::Column => "--column CHANNEL=NAME".into(),
        Remedy::Unit { channel, unit } => format!("--unit {channel}={unit}"),
        Remedy::UnitOf { channel, allowed } => format!("--unit {channel}={}", allowed.join("|")),
        Remedy::Units => "--unit".into(),
        Remedy::DynamicRadius => "--dynamic-radius".into(),
        Remedy::DrumRadius => "--drum-radius".into(),
    }
}

/// An import warning as the command line prints it: its hint in flags.
pub fn warning(w: &ImportWarning) -> String {
    w.message_with(&flag_of)
}

/// `text` (a library message that may quote a measurement's `warnings`,
/// e.g. a calibration's) with each quoted warning's hint in flags.
pub fn with_flags(text: &str, warnings: &[ImportWarning]) -> String {
    warnings.iter().fold(text.to_string(), |t, w| {
        t.replace(&w.to_string(), &warning(w))
    })
}

/// The import error `e` is or wraps, where it is one.
fn import_error<'a>(e: &'a (dyn Error + 'static)) -> Option<&'a ImportError> {
    match e.downcast_ref::<SetupError>() {
        Some(SetupError::Import(ie)) => Some(ie),
        _ => e.downcast_ref::<ImportError>(),
    }
}

/// The command-line flag that sets what `e` is about, where one does.
fn flag(e: &(dyn Error + 'static)) -> Option<&'static str> {
    if let Some(e) = e.downcast_ref::<OutputError>() {
        return output(e);
    }
    if let Some(e) = e.downcast_ref::<ImportError>() {
        return import(e);
    }
    if let Some(e) = e.downcast_ref::<CalibrateError>() {
        return calibrate(e);
    }
    if let Some(e) = e.downcast_ref::<SetupError>() {
        return match e {
            SetupError::TooLong { .. } => Some("--duration"),
            SetupError::CompareFrom(_) => Some("--compare-from"),
            SetupError::NoMeasurement => Some("--drive FILE.csv"),
            SetupError::Import(e) => import(e),
            SetupError::Calibration(e) => calibrate(e),
            _ => None,
        };
    }
    if let Some(TireTestError::DifferentTest { .. }) = e.downcast_ref::<TireTestError>() {
        return Some("--out");
    }
    if let Some(RollingSetError::NoSuchPassage { .. }) = e.downcast_ref::<RollingSetError>() {
        return Some("--passages");
    }
    if let Some(e) = e.downcast_ref::<StudyError>() {
        return match e {
            StudyError::DifferentStudy { .. } => Some("--out"),
            StudyError::Io { message, .. }
                if message.starts_with("exists and is not a directory") =>
            {
                Some("--out")
            }
            StudyError::Shard { message } if message.contains("JOB_COMPLETION_INDEX") => {
                Some("--shard-count N")
            }
            StudyError::Shard { message } if message.contains("is not K/N") => Some("--shard K/N"),
            _ => None,
        };
    }
    if let Some(ConvergenceError::Rolling) = e.downcast_ref::<ConvergenceError>() {
        return Some("slushsim run --set column.layers=N");
    }
    None
}

fn output(e: &OutputError) -> Option<&'static str> {
    match e {
        OutputError::NotADirectory(_)
        | OutputError::Foreign { .. }
        | OutputError::BelowFile { .. } => Some("--out"),
        _ => None,
    }
}

/// The flag of an import error whose message names no typed setting (those
/// that do are spelt in flags where they stand, [`flag_of`]).
fn import(e: &ImportError) -> Option<&'static str> {
    match e {
        ImportError::BadDelimiter { .. } => Some("--delimiter , ; or tab"),
        _ => None,
    }
}

fn calibrate(e: &CalibrateError) -> Option<&'static str> {
    match e {
        CalibrateError::NoParameters => Some("--fit KEY=LOWER:UPPER"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("outer: {0}")]
    struct Outer(#[source] std::io::Error);

    #[test]
    fn a_cause_the_message_already_holds_is_not_repeated() {
        let io = std::io::Error::other("disk full");
        let e = anyhow::Error::new(Outer(io)).context("writing x");
        assert_eq!(message(&e), "writing x: outer: disk full");
    }

    #[test]
    fn a_library_error_gets_the_flag_that_sets_it() {
        let e = anyhow::Error::new(OutputError::NotADirectory("f".into())).context("run");
        let m = message(&e);
        assert!(
            m.starts_with("run: the output directory f exists and is not a directory")
                && m.ends_with(" (--out)"),
            "{m}"
        );
        let e = anyhow::Error::new(SetupError::Calibration(CalibrateError::NoParameters));
        assert!(
            message(&e).ends_with("(--fit KEY=LOWER:UPPER)"),
            "{}",
            message(&e)
        );
    }

    /// Each typed setting as the flag that sets it (the flags of
    /// cli/import.rs), and an import error, also inside the set-up's, with
    /// its hint in flags and no scenario key left.
    #[test]
    fn a_measurement_hint_is_spelt_as_the_flag() {
        let cases = [
            (Remedy::Delimiter(';'), "--delimiter ';'"),
            (Remedy::Delimiter('\t'), "--delimiter tab"),
            (Remedy::Delimiter(','), "--delimiter ,"),
            (Remedy::DecimalComma(true), "--decimal-comma"),
            (Remedy::DecimalComma(false), "--decimal-comma=false"),
            (Remedy::Column, "--column CHANNEL=NAME"),
            (
                Remedy::Unit {
                    channel: "F_z",
                    unit: "kN",
                },
                "--unit F_z=kN",
            ),
            (
                Remedy::UnitOf {
                    channel: "t",
                    allowed: &["s", "ms"],
                },
                "--unit t=s|ms",
            ),
            (Remedy::Units, "--unit"),
            (Remedy::DynamicRadius, "--dynamic-radius"),
            (Remedy::DrumRadius, "--drum-radius"),
        ];
        for (r, flag) in cases {
            assert_eq!(flag_of(&r), flag);
        }
        let ie = ImportError::DecimalCommaWithCommaDelimiter {
            file: "f.csv".into(),
        };
        let want = "f.csv: a decimal comma needs a delimiter other than `,` (give --delimiter ';' or --delimiter tab)";
        assert_eq!(message(&anyhow::Error::new(ie.clone())), want);
        let e = anyhow::Error::new(SetupError::Import(ie)).context("run");
        assert_eq!(message(&e), format!("run: {want}"));
    }
}
