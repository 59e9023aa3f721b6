//! Numbers as CSV text, shared by every writer of a CSV file (the time
//! series in [`crate::output`], derived measurement series in
//! [`crate::measure::csv`], the synthetic test). A leaf module: it depends
//! on nothing of the crate, so the measurement code does not reach into the
//! run's output module (and, through it, the scenario).

/// Appends one CSV row of numbers, each in the shortest form that reads back
/// to the same f64 (ryu: several times faster than `core::fmt` on the 770 000
/// numbers of a reference run).
pub fn push_csv_row(s: &mut String, row: &[f64], fmt: &mut ryu::Buffer) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        s.push_str(fmt.format(*v));
    }
    s.push('\n');
}
