//! The rule every peak the tool reports follows (docs/decisions.md, "Peak
//! by magnitude, with its sign"): the value of largest magnitude, kept with
//! its sign (a braking run's peak is < 0), at the first of equal magnitudes.
//! One function for the series held whole (a recorder's samples, a
//! measurement, the rolling passages); the streaming trackers (claims,
//! comparison, convergence) keep the same rule point by point.
#![warn(missing_docs)]

/// Index of the first value of largest magnitude in `values`; `None` when
/// there are none. A NaN at the start is kept, one later never wins (the
/// series the tool passes are finite).
pub fn index(values: impl IntoIterator<Item = f64>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, v) in values.into_iter().enumerate() {
        if best.is_none_or(|(_, b)| v.abs() > b) {
            best = Some((i, v.abs()));
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_value_of_largest_magnitude_with_its_sign() {
        assert_eq!(index([0.1, -0.3, 0.2, 0.3, -0.3]), Some(1));
        assert_eq!(index([0.1, 0.3, -0.2]), Some(1));
        assert_eq!(index([0.0, -0.0]), Some(0));
        assert_eq!(index(Vec::<f64>::new()), None);
        assert_eq!(index([f64::NAN, 1.0]), Some(0));
        assert_eq!(index([1.0, f64::NAN, 2.0]), Some(2));
    }
}
