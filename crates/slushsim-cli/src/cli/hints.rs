//! An error as the command line prints it: the chain of causes on one line,
//! and the flag to change where the library's message names a setting in
//! its own terms (the library, which Python users see too, never names a
//! command-line flag; issue 27).

use std::error::Error;

use slushsim::calibrate::CalibrateError;
use slushsim::convergence::ConvergenceError;
use slushsim::measure::csv::ImportError;
use slushsim::output::resultdir::OutputError;
use slushsim::rolling::set::RollingSetError;
use slushsim::setup::SetupError;
use slushsim::study::StudyError;

/// `e` and its causes joined by `: `, a cause left out where the message
/// before already ends with it (a library error that prints its source),
/// then the flag hint of the first cause that has one, in parentheses.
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
    match e.chain().find_map(flag) {
        Some(f) => format!("{text} ({f})"),
        None => text,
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

fn import(e: &ImportError) -> Option<&'static str> {
    match e {
        ImportError::MissingColumn { .. } => Some("--column CHANNEL=NAME"),
        ImportError::BadDelimiter { .. } => Some("--delimiter , ; or tab"),
        ImportError::DecimalCommaWithCommaDelimiter { .. } => {
            Some("--delimiter ';' or --delimiter tab")
        }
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
}
