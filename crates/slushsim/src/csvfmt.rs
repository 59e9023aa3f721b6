//! Numbers as CSV text, shared by every writer of a CSV file (the time
//! series in [`crate::output`], derived measurement series in
//! [`crate::measure::csv`], the synthetic test). A leaf module: it depends
//! on nothing of the crate, so the measurement code does not reach into the
//! run's output module (and, through it, the scenario).
#![warn(missing_docs)]

/// Appends one CSV row of numbers, each in the shortest form that reads back
/// to the same f64 (ryu: several times faster than `core::fmt` on the 770 000
/// numbers of a reference run).
pub(crate) fn push_csv_row(s: &mut String, row: &[f64], fmt: &mut ryu::Buffer) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        s.push_str(fmt.format(*v));
    }
    s.push('\n');
}

/// Formats numbers exactly as [`ryu::Buffer::format`] does (the shortest
/// text that reads back to the same f64; `1e16`, `1e-7`, `0.001`, `14.0`,
/// `NaN`, `inf`) with zmij, which finds the same shortest digits in about a
/// third of ryu's time: the time series of a reference run is 1.2 million
/// numbers, and formatting them was most of the CLI run's time. zmij writes
/// positive exponents as `e+16`; the `+` is dropped (values of magnitude
/// 1e16 and above, the only ones printed with a positive exponent).
#[derive(Default)]
pub struct Numbers {
    buf: zmij::Buffer,
    /// Room for the exponent form without its `+`.
    tmp: [u8; 32],
}

impl Numbers {
    /// A formatter with its own buffers.
    pub fn new() -> Self {
        Numbers {
            buf: zmij::Buffer::new(),
            tmp: [0; 32],
        }
    }

    /// The text of `v`, as ryu writes it.
    #[inline]
    pub fn format(&mut self, v: f64) -> &str {
        if v.abs() < 1e16 || !v.is_finite() {
            return self.buf.format(v);
        }
        let s = self.buf.format(v).as_bytes();
        let mut n = 0;
        for &c in s {
            if c != b'+' {
                self.tmp[n] = c;
                n += 1;
            }
        }
        std::str::from_utf8(&self.tmp[..n]).expect("ASCII digits")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn same(v: f64, z: &mut Numbers, r: &mut ryu::Buffer) {
        assert_eq!(z.format(v), r.format(v), "{v:e} (bits {:#x})", v.to_bits());
    }

    #[test]
    fn numbers_are_written_as_ryu_writes_them() {
        let (mut z, mut r) = (Numbers::new(), ryu::Buffer::new());
        // the edges of the fixed notation, integers, signs, the extremes
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            14.0,
            0.009,
            1e-3,
            1e-4,
            1e-5,
            1e-6,
            1e-7,
            9.999e-6,
            1e15,
            9.999_999_999_999_998e15,
            1e16,
            -1e16,
            1.5e16,
            1e17,
            1e21,
            1e22,
            1e100,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            0.1 + 0.2,
            214.667,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            same(v, &mut z, &mut r);
        }
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for _ in 0..200_000 {
            // any bit pattern, and numbers of the magnitudes a run writes
            same(f64::from_bits(rng.random::<u64>()), &mut z, &mut r);
            let e = rng.random_range(-30..30);
            let m: f64 = rng.random_range(-10.0..10.0);
            same(m * 10f64.powi(e), &mut z, &mut r);
        }
        for e in -324..=308 {
            for m in [1.0, 1.25, 9.999_999] {
                same(m * 10f64.powi(e), &mut z, &mut r);
            }
        }
    }
}
