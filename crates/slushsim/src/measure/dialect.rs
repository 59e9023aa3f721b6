//! How a measurement file is written: its field delimiter (`,`, `;` or a
//! tab) and its decimal separator (`0.5` or, on many European test rigs,
//! `0,5`). Either is given ([`super::ImportOptions`]) or detected: the
//! delimiter from the header row, the decimal comma from the first data rows.

use super::error::ImportError;
use super::remedy::{Hint, Remedy};

/// The delimiters a file may use.
pub(crate) const DELIMITERS: [char; 3] = [',', ';', '\t'];

/// How many data rows the decimal-comma detection looks at.
const SNIFF_ROWS: usize = 20;

/// A file's delimiter and decimal separator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Dialect {
    /// The field delimiter: `,`, `;` or a tab.
    pub delimiter: char,
    /// Whether numbers use a decimal comma.
    pub decimal_comma: bool,
    /// Whether each was detected rather than given (for the error hints).
    pub delimiter_detected: bool,
    /// Whether the decimal comma was detected rather than given.
    pub decimal_comma_detected: bool,
}

/// A delimiter as a message names it: `` `,` ``, `` `;` `` or `tab`.
pub(crate) fn delimiter_name(c: char) -> &'static str {
    match c {
        ',' => "`,`",
        ';' => "`;`",
        '\t' => "tab",
        _ => "?",
    }
}

/// The lines that are neither blank nor `#` comments: the header, then data.
fn content_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
}

/// The delimiter occurring most often in the header row, the first of
/// [`DELIMITERS`] on a tie; `,` if none occurs (a one-column file then fails
/// on its missing columns).
fn detect_delimiter(header: &str) -> char {
    let mut best = (',', 0);
    for d in DELIMITERS {
        let n = header.matches(d).count();
        if n > best.1 {
            best = (d, n);
        }
    }
    best.0
}

/// A decimal comma when some field of the first data rows holds a comma
/// (possible only when the delimiter is not a comma).
fn detect_decimal_comma<'a>(rows: impl Iterator<Item = &'a str>, delimiter: char) -> bool {
    delimiter != ','
        && rows
            .take(SNIFF_ROWS)
            .any(|r| r.split(delimiter).any(|f| f.contains(',')))
}

impl Dialect {
    /// The dialect of `text` under options `delimiter` and `decimal_comma`
    /// (`None`: detect).
    pub fn of(
        text: &str,
        file: &str,
        delimiter: Option<char>,
        decimal_comma: Option<bool>,
    ) -> Result<Dialect, ImportError> {
        if let Some(d) = delimiter
            && !DELIMITERS.contains(&d)
        {
            return Err(ImportError::BadDelimiter { delimiter: d });
        }
        let mut lines = content_lines(text);
        let header = lines.next().unwrap_or("");
        let d = delimiter.unwrap_or_else(|| detect_delimiter(header));
        let comma = decimal_comma.unwrap_or_else(|| detect_decimal_comma(lines, d));
        if comma && d == ',' {
            return Err(ImportError::DecimalCommaWithCommaDelimiter { file: file.into() });
        }
        Ok(Dialect {
            delimiter: d,
            decimal_comma: comma,
            delimiter_detected: delimiter.is_none(),
            decimal_comma_detected: decimal_comma.is_none(),
        })
    }

    /// Reads one field as a number (`None` if it is not one).
    pub fn number(&self, raw: &str) -> Option<f64> {
        if self.decimal_comma {
            if raw.contains('.') {
                return None;
            }
            raw.replace(',', ".").parse().ok()
        } else {
            raw.parse().ok()
        }
    }

    /// Why a field that is not a number may have failed, for the message
    /// (empty when the decimal separator is not the likely cause).
    pub(crate) fn hint_for(&self, raw: &str) -> Hint {
        if !self.decimal_comma && raw.contains(',') {
            Hint::text(" (a decimal comma? give ")
                .setting(Remedy::DecimalComma(true))
                .then(")")
        } else if self.decimal_comma && raw.contains('.') {
            Hint::text(format!(
                " (the file is read with decimal commas{}; give ",
                if self.decimal_comma_detected {
                    ", detected from its first rows"
                } else {
                    ""
                }
            ))
            .setting(Remedy::DecimalComma(false))
            .then(" for decimal points)")
        } else {
            Hint::default()
        }
    }

    /// A hint for a header that has none of the expected columns: it may
    /// be split at the wrong delimiter (empty when no name holds another).
    pub(crate) fn header_hint(&self, header: &[String]) -> Hint {
        let other = DELIMITERS
            .iter()
            .find(|&&d| d != self.delimiter && header.iter().any(|h| h.contains(d)));
        match other {
            Some(&d) => Hint::text(format!(
                "; the header was split at {}{} but holds {}: give ",
                delimiter_name(self.delimiter),
                if self.delimiter_detected {
                    " (detected)"
                } else {
                    ""
                },
                delimiter_name(d),
            ))
            .setting(Remedy::Delimiter(d)),
            None => Hint::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hint for a field that is not a number names the decimal comma
    /// only when it is the likely cause: a comma read with decimal points,
    /// or a point read with decimal commas; other junk gets no hint.
    #[test]
    fn a_bad_field_hint_names_the_decimal_separator_only_when_it_fits() {
        let points = Dialect {
            delimiter: ';',
            decimal_comma: false,
            delimiter_detected: false,
            decimal_comma_detected: false,
        };
        let commas = Dialect {
            decimal_comma: true,
            ..points
        };
        let h = points.hint_for("1,5");
        assert_eq!(
            h.to_string(),
            " (a decimal comma? give decimal_comma = true in [measurement])"
        );
        assert_eq!(h.remedies(), [Remedy::DecimalComma(true)]);
        assert!(points.hint_for("n/a").is_empty());
        let h = commas.hint_for("1.5");
        assert_eq!(
            h.to_string(),
            " (the file is read with decimal commas; give decimal_comma = false in [measurement] for decimal points)"
        );
        assert_eq!(h.remedies(), [Remedy::DecimalComma(false)]);
        let detected = Dialect {
            decimal_comma_detected: true,
            ..commas
        };
        assert!(
            detected
                .hint_for("1.5")
                .to_string()
                .contains("decimal commas, detected from its first rows;")
        );
        assert!(commas.hint_for("1,5,2").is_empty());
        assert!(commas.hint_for("n/a").is_empty());
    }

    #[test]
    fn detects_delimiter_from_the_header_and_decimal_comma_from_the_data() {
        let d = Dialect::of("# c\nt;F_z;F_x\n0,5;4000;1,5\n", "f", None, None).unwrap();
        assert_eq!((d.delimiter, d.decimal_comma), (';', true));
        let d = Dialect::of("t\tF_z\n0.5\t4000\n", "f", None, None).unwrap();
        assert_eq!((d.delimiter, d.decimal_comma), ('\t', false));
        let d = Dialect::of("t,F_z\n0.5,4000\n", "f", None, None).unwrap();
        assert_eq!((d.delimiter, d.decimal_comma), (',', false));
        assert_eq!(d.number("1.5"), Some(1.5));
        let d = Dialect::of("t;F_z\n0,5;4000\n", "f", None, None).unwrap();
        assert_eq!(d.number("-1,25"), Some(-1.25));
        assert_eq!(d.number("1.25"), None);
    }

    #[test]
    fn a_header_without_a_delimiter_reads_as_commas_and_a_tie_goes_to_the_first() {
        assert_eq!(detect_delimiter("time"), ',');
        assert_eq!(detect_delimiter(""), ',');
        // one `;` and one tab: `;` comes first in DELIMITERS
        assert_eq!(detect_delimiter("t;F_z\tF_x"), ';');
        assert_eq!(detect_delimiter("t\tF_z;F_x"), ';');
        assert_eq!(detect_delimiter("t,F_z;F_x\tR"), ',');
        // more tabs than commas
        assert_eq!(detect_delimiter("t\tF_z\tF,x"), '\t');
    }

    #[test]
    fn a_decimal_comma_with_a_comma_delimiter_is_an_error() {
        let e = Dialect::of("t,F_z\n0,1\n", "f.csv", None, Some(true)).unwrap_err();
        // the library names the setting; the command line adds its flag
        let m = e.to_string();
        assert!(
            m.contains("f.csv") && m.contains("delimiter = \";\"") && !m.contains("--"),
            "{m}"
        );
        let e = Dialect::of("t,F_z\n", "f.csv", Some('|'), None).unwrap_err();
        assert!(e.to_string().contains("tab"), "{e}");
    }

    /// A header with none of the expected columns gets a delimiter hint only
    /// when one of its names holds another delimiter, and the hint names
    /// that one; a header that is merely wrong gets none.
    #[test]
    fn the_header_hint_names_a_delimiter_the_header_holds_and_only_then() {
        let comma = Dialect {
            delimiter: ',',
            decimal_comma: false,
            delimiter_detected: true,
            decimal_comma_detected: false,
        };
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(comma.header_hint(&names(&["time", "force"])).is_empty());
        let h = comma.header_hint(&names(&["t;F_z;F_x"]));
        assert_eq!(
            h.to_string(),
            "; the header was split at `,` (detected) but holds `;`: give delimiter = \";\" in [measurement]"
        );
        assert_eq!(h.remedies(), [Remedy::Delimiter(';')]);
        let h = comma.header_hint(&names(&["t\tF_z"]));
        assert_eq!(h.remedies(), [Remedy::Delimiter('\t')]);
        assert!(
            h.to_string()
                .ends_with("holds tab: give delimiter = \"\\t\" in [measurement]"),
            "{h}"
        );
        let tab = Dialect {
            delimiter: '\t',
            ..comma
        };
        let h = tab.header_hint(&names(&["t;F_z"])).to_string();
        assert!(
            h.starts_with("; the header was split at tab (detected) but holds `;`"),
            "{h}"
        );
        assert_eq!(delimiter_name('|'), "?");
        let semicolon = Dialect {
            delimiter: ';',
            delimiter_detected: false,
            ..comma
        };
        assert!(semicolon.header_hint(&names(&["t F_z"])).is_empty());
        let h = semicolon.header_hint(&names(&["t,F_z"]));
        assert_eq!(h.remedies(), [Remedy::Delimiter(',')]);
        assert!(h.to_string().contains("split at `;` but holds `,`"), "{h}");
    }
}
