//! Time signals that drive the model: drum speed `V_dr(t)`, tire speed `V_T(t)`
//! or slip `S_x(t)`, wheel load `F_z(t)`, dynamic radius `R_dyn(t)` and the
//! slush height `h(t)` of a `table` profile (docs/model.md §2, 6, 11).
//!
//! A signal is a constant, a linear ramp, or a table of `(t, value)` samples.
//! Tables are interpolated with the monotone piecewise-cubic Hermite scheme of
//! Fritsch & Carlson (PCHIP). Why PCHIP and not straight lines: the stiff
//! integrator takes steps across many samples and wants a drive whose first
//! derivative is continuous (piecewise-linear drive makes `∂f/∂t` jump at every
//! sample and costs rejected steps), and, unlike a natural cubic spline, PCHIP
//! never overshoots the data, so a speed, load or height that is positive in the
//! table stays positive between samples. Outside the table the end values are
//! held constant.
//!
//! ## References
//! - Fritsch F. N., Carlson R. E. Monotone piecewise cubic interpolation.
//!   SIAM J. Numer. Anal. 17, 238–246 (1980).

use thiserror::Error;

use super::params::Num;

/// Why a signal could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SignalError {
    /// A table has fewer than 2 samples; carries the count.
    #[error("table needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// A table's time and value lists differ in length.
    #[error("table has {t} time values but {v} signal values; they must be equal")]
    LengthMismatch {
        /// Number of times.
        t: usize,
        /// Number of values.
        v: usize,
    },
    /// A table's times do not increase strictly.
    #[error("table time must increase strictly, but t[{index}] = {} follows t[{prev}] = {}", Num(*.t1), Num(*.t0), prev = index - 1)]
    NotIncreasing {
        /// Index of the later time.
        index: usize,
        /// The earlier time `t[index − 1]` \[s\].
        t0: f64,
        /// The later time `t[index]` \[s\].
        t1: f64,
    },
    /// A time or value is NaN or infinite.
    #[error("value {} at index {index} is not a finite number", Num(*.value))]
    NotFinite {
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A ramp's end is not after its start.
    #[error("ramp must end after it starts, got t_start = {} s, t_end = {} s", Num(*.t_start), Num(*.t_end))]
    BadRamp {
        /// Start \[s\].
        t_start: f64,
        /// End \[s\].
        t_end: f64,
    },
}

/// A scalar function of time with its exact first derivative.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// The same value at all times.
    Constant(f64),
    /// `from` until `t_start`, then linear to `to` at `t_end` \[s\], then `to`.
    Ramp {
        /// The value before the ramp.
        from: f64,
        /// The value after it.
        to: f64,
        /// Start of the ramp \[s\].
        t_start: f64,
        /// End of the ramp \[s\].
        t_end: f64,
    },
    /// Monotone cubic Hermite interpolation of samples.
    Table(Pchip),
    /// A C² cubic spline given by its knots (a conditioned measurement
    /// channel, [`crate::measure::smooth`]).
    Spline(KnotSpline),
}

impl Signal {
    /// Whether the signal never rises (PCHIP keeps monotone samples monotone).
    pub(crate) fn is_non_increasing(&self) -> bool {
        match self {
            Signal::Constant(_) => true,
            Signal::Ramp { from, to, .. } => to <= from,
            Signal::Table(p) => p.v.windows(2).all(|w| w[1] <= w[0]),
            Signal::Spline(s) => s.slope_range().1 <= 0.0,
        }
    }

    /// A ramp, checked.
    pub fn ramp(from: f64, to: f64, t_start: f64, t_end: f64) -> Result<Self, SignalError> {
        for (i, v) in [from, to, t_start, t_end].into_iter().enumerate() {
            if !v.is_finite() {
                return Err(SignalError::NotFinite { index: i, value: v });
            }
        }
        if t_end <= t_start {
            return Err(SignalError::BadRamp { t_start, t_end });
        }
        Ok(Signal::Ramp {
            from,
            to,
            t_start,
            t_end,
        })
    }

    /// A table signal, checked (see [`Pchip::new`]).
    pub fn table(t: Vec<f64>, v: Vec<f64>) -> Result<Self, SignalError> {
        Ok(Signal::Table(Pchip::new(t, v)?))
    }

    /// Value at time `t` \[s\].
    pub fn value(&self, t: f64) -> f64 {
        self.eval(t).0
    }

    /// Value and time derivative at `t` \[s\].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            Signal::Constant(c) => (*c, 0.0),
            Signal::Ramp {
                from,
                to,
                t_start,
                t_end,
            } => {
                // the derivative from the right at the corners: the run
                // integrates forward, and a stiff integrator's ∂f/∂t at
                // t = t_start must see the ramp it is about to step into
                if t < *t_start {
                    (*from, 0.0)
                } else if t >= *t_end {
                    (*to, 0.0)
                } else {
                    let slope = (to - from) / (t_end - t_start);
                    (from + slope * (t - t_start), slope)
                }
            }
            Signal::Table(p) => p.eval(t),
            Signal::Spline(s) => s.eval(t),
        }
    }

    /// Smallest and largest value the signal takes on `[t0, t1]`.
    ///
    /// Exact for constants and ramps; for tables the sample values bound the
    /// interpolant because PCHIP does not overshoot.
    pub fn range(&self, t0: f64, t1: f64) -> (f64, f64) {
        match self {
            Signal::Constant(c) => (*c, *c),
            Signal::Ramp { .. } => {
                let a = self.value(t0);
                let b = self.value(t1);
                (a.min(b), a.max(b))
            }
            Signal::Table(Pchip { t, v, .. }) => {
                let value = |x| self.value(x);
                let mut lo = value(t0).min(value(t1));
                let mut hi = value(t0).max(value(t1));
                for (&ti, &vi) in t.iter().zip(v) {
                    if ti > t0 && ti < t1 {
                        lo = lo.min(vi);
                        hi = hi.max(vi);
                    }
                }
                (lo, hi)
            }
            Signal::Spline(s) => s.range(t0, t1),
        }
    }

    /// Times inside `(t0, t1)` where the signal's first or second
    /// derivative jumps (a ramp's corners, the samples of a PCHIP table,
    /// which is only C¹), sorted; none for a constant or a C² spline. A run
    /// ends its steps there instead of stepping across them, where the
    /// error control would reject the steps that do.
    pub fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let inside = |v: &[f64]| v.iter().copied().filter(|&x| x > t0 && x < t1).collect();
        match self {
            Signal::Constant(_) | Signal::Spline(_) => Vec::new(),
            Signal::Ramp { t_start, t_end, .. } => inside(&[*t_start, *t_end]),
            Signal::Table(p) => inside(&p.t),
        }
    }

    /// `∫₀ᵗ value dt` exactly (used for the tire position `x_T`).
    pub fn integral(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(c) => c * t,
            Signal::Ramp {
                from,
                to,
                t_start,
                t_end,
            } => {
                let seg = |a: f64, b: f64| -> f64 {
                    // integral of the ramp from a to b, both inside [t_start, t_end]
                    let va = self.value(a);
                    let vb = self.value(b);
                    0.5 * (va + vb) * (b - a)
                };
                if t <= *t_start {
                    from * t
                } else if t <= *t_end {
                    from * t_start + seg(*t_start, t)
                } else {
                    from * t_start + seg(*t_start, *t_end) + to * (t - t_end)
                }
            }
            Signal::Table(p) => p.integral(t),
            Signal::Spline(s) => s.integral(t),
        }
    }
}

/// A C² cubic spline in the knot form: values and second derivatives at
/// the knots (`SignalSpec::Spline`; a conditioned measurement channel of
/// [`crate::measure::smooth`]). On `[t_k, t_{k+1}]`, with `h = t_{k+1} − t_k`,
/// `a = (t_{k+1} − t)/h`, `b = 1 − a`:
///
/// ```text
/// s(t) = a y_k + b y_{k+1} + [(a³ − a) M_k + (b³ − b) M_{k+1}] h²/6
/// ```
///
/// (the form of a natural spline's construction, de Boor 1978, ch. IV;
/// any C² cubic spline is one). Outside the knots the end values are held.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotSpline {
    /// Knot times \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// Values at the knots [unit of the signal].
    pub values: Vec<f64>,
    /// Second derivatives at the knots [unit/s²].
    pub curvatures: Vec<f64>,
    /// `∫_{t_0}^{t_k}` of the spline, for the exact integral.
    cum: Vec<f64>,
    /// Knots per second of the mean spacing, `(n − 1)/(t_{n−1} − t_0)`
    /// [1/s], for [`segment_of`].
    per_second: f64,
    /// Segment k as `c0 + c1 s + c2 s² + c3 s³` in `s = x − t_k` \[s\]: the
    /// right-hand side of a driven run evaluates four of these splines, and
    /// the knot form's three divisions per evaluation were most of the cost
    /// of a drive channel once the segment is found in O(1).
    poly: Vec<[f64; 4]>,
}

/// Index k with `t_k <= x < t_{k+1}`, clamped to `0..=n − 2`, of strictly
/// increasing knots `t` whose mean density is `per_second` \[1/s\].
///
/// A driven run evaluates its four drive channels at every right-hand side,
/// each a spline of up to a thousand knots: a binary search there was a
/// third of a calibration's time (cache misses over the knot arrays, an
/// unpredictable branch per halving). The knots of a measurement are
/// (nearly) evenly spaced, so the index is guessed from the mean spacing and
/// corrected by a few steps to the neighbours; uneven knots (a gap, a
/// table of a few hand-written points) fall back to the binary search on the
/// part that is left. The same index as `partition_point`, always.
#[inline]
fn segment_of(t: &[f64], per_second: f64, x: f64) -> usize {
    let n = t.len();
    let last = n.saturating_sub(2);
    let guess = (x - t[0]) * per_second;
    // NaN and negative guesses go to 0 by the saturating cast
    let mut k = (guess as usize).min(last);
    for _ in 0..4 {
        if t[k] > x {
            if k == 0 {
                return 0;
            }
            k -= 1;
        } else if k < last && t[k + 1] <= x {
            k += 1;
        } else {
            return k;
        }
    }
    if t[k] > x {
        t[..=k].partition_point(|&a| a <= x).max(1) - 1
    } else {
        (k + t[k..].partition_point(|&a| a <= x)).clamp(1, n - 1) - 1
    }
}

/// `(n − 1)/(t_{n−1} − t_0)` of knots `t` [1/s] (0 for fewer than 2).
fn knot_density(t: &[f64]) -> f64 {
    match (t.first(), t.last()) {
        (Some(a), Some(b)) if b > a => (t.len() - 1) as f64 / (b - a),
        _ => 0.0,
    }
}

impl KnotSpline {
    /// A checked spline: at least 2 knots, `t` strictly increasing, every
    /// number finite, three arrays of one length.
    pub fn new(t: Vec<f64>, values: Vec<f64>, curvatures: Vec<f64>) -> Result<Self, SignalError> {
        for other in [values.len(), curvatures.len()] {
            if other != t.len() {
                return Err(SignalError::LengthMismatch {
                    t: t.len(),
                    v: other,
                });
            }
        }
        if t.len() < 2 {
            return Err(SignalError::TooFewSamples(t.len()));
        }
        for (i, ((&ti, &vi), &mi)) in t.iter().zip(&values).zip(&curvatures).enumerate() {
            for v in [ti, vi, mi] {
                if !v.is_finite() {
                    return Err(SignalError::NotFinite { index: i, value: v });
                }
            }
            if i > 0 && ti <= t[i - 1] {
                return Err(SignalError::NotIncreasing {
                    index: i,
                    t0: t[i - 1],
                    t1: ti,
                });
            }
        }
        Ok(Self::from_parts(t, values, curvatures))
    }

    /// A spline of parts already checked (a smoothing fit's own).
    pub(crate) fn from_parts(t: Vec<f64>, values: Vec<f64>, curvatures: Vec<f64>) -> Self {
        let n = t.len();
        let per_second = knot_density(&t);
        let mut s = KnotSpline {
            t,
            values,
            curvatures,
            cum: vec![0.0; n],
            per_second,
            poly: Vec::with_capacity(n.saturating_sub(1)),
        };
        for k in 1..n {
            s.cum[k] = s.cum[k - 1] + s.segment_integral(k - 1, s.t[k]);
            let (y0, y1, m0, m1, h) = s.parts(k - 1);
            // the knot form's Taylor coefficients at t_k: v = y0,
            // v' = (y1 − y0)/h − h (2 M0 + M1)/6, v'' = M0, v''' = (M1 − M0)/h
            s.poly.push([
                y0,
                (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0,
                0.5 * m0,
                (m1 - m0) / (6.0 * h),
            ]);
        }
        s
    }

    /// Index k with `t_k <= x < t_{k+1}` (clamped to the last interval).
    fn segment(&self, x: f64) -> usize {
        segment_of(&self.t, self.per_second, x)
    }

    /// `(y_k, y_{k+1}, M_k, M_{k+1}, h)` of segment k.
    fn parts(&self, k: usize) -> (f64, f64, f64, f64, f64) {
        (
            self.values[k],
            self.values[k + 1],
            self.curvatures[k],
            self.curvatures[k + 1],
            self.t[k + 1] - self.t[k],
        )
    }

    /// Value and first derivative at `x`; the end values are held outside
    /// (from the last knot on, and before the first; at the first knot the
    /// derivative from the right, since a run integrates forward from it).
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.t.len();
        if x.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        if x < self.t[0] {
            return (self.values[0], 0.0);
        }
        if x >= self.t[n - 1] {
            return (self.values[n - 1], 0.0);
        }
        let k = self.segment(x);
        let [c0, c1, c2, c3] = self.poly[k];
        let s = x - self.t[k];
        let v = c0 + s * (c1 + s * (c2 + s * c3));
        let dv = c1 + s * (2.0 * c2 + s * (3.0 * c3));
        (v, dv)
    }

    /// `∫` of segment k from its start to `x`.
    fn segment_integral(&self, k: usize, x: f64) -> f64 {
        let (y0, y1, m0, m1, h) = self.parts(k);
        let b = ((x - self.t[k]) / h).clamp(0.0, 1.0);
        // with a = 1 − b and dt = h db: ∫ a = b − b²/2, ∫ b = b²/2,
        // ∫ (a³ − a) = (1 − (1−b)⁴)/4 − (b − b²/2), ∫ (b³ − b) = b⁴/4 − b²/2
        let ia = b - 0.5 * b * b;
        let ib = 0.5 * b * b;
        let ia3 = 0.25 * (1.0 - (1.0 - b).powi(4)) - ia;
        let ib3 = 0.25 * b.powi(4) - ib;
        h * (ia * y0 + ib * y1 + (ia3 * m0 + ib3 * m1) * h * h / 6.0)
    }

    /// `∫₀ˣ` of the spline, the end values held outside the knots.
    pub fn integral(&self, x: f64) -> f64 {
        let n = self.t.len();
        let t0 = self.t[0];
        if x <= t0 {
            return self.values[0] * x;
        }
        let rest = if x >= self.t[n - 1] {
            self.cum[n - 1] + self.values[n - 1] * (x - self.t[n - 1])
        } else {
            let k = self.segment(x);
            self.cum[k] + self.segment_integral(k, x)
        };
        self.values[0] * t0 + rest
    }

    /// Smallest and largest value on `[t0, t1]`: the values at the window's
    /// ends, at the knots inside and at the stationary points of each
    /// segment (a cubic's derivative is a quadratic: its roots exactly).
    pub fn range(&self, t0: f64, t1: f64) -> (f64, f64) {
        let mut lo = self.eval(t0).0.min(self.eval(t1).0);
        let mut hi = self.eval(t0).0.max(self.eval(t1).0);
        let mut see = |x: f64| {
            if x > t0 && x < t1 {
                let v = self.eval(x).0;
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        for k in 0..self.t.len() - 1 {
            see(self.t[k]);
            for b in self.stationary(k) {
                see(self.t[k] + b * (self.t[k + 1] - self.t[k]));
            }
        }
        see(self.t[self.t.len() - 1]);
        (lo, hi)
    }

    /// Where in segment k (as b ∈ (0, 1)) the derivative vanishes.
    fn stationary(&self, k: usize) -> Vec<f64> {
        let (y0, y1, m0, m1, h) = self.parts(k);
        // ds/dt with a = 1 − b: (y1 − y0)/h − (3(1−b)² − 1) h m0/6 + (3b² − 1) h m1/6
        // = c2 b² + c1 b + c0
        let c2 = 0.5 * h * (m1 - m0);
        let c1 = h * m0;
        let c0 = (y1 - y0) / h - h * m0 / 3.0 - h * m1 / 6.0;
        let mut r = Vec::new();
        if c2.abs() < 1e-300 {
            if c1.abs() > 1e-300 {
                r.push(-c0 / c1);
            }
        } else {
            let disc = c1 * c1 - 4.0 * c2 * c0;
            if disc >= 0.0 {
                let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
                if q != 0.0 {
                    r.push(q / c2);
                    r.push(c0 / q);
                } else {
                    r.push(0.0);
                }
            }
        }
        r.retain(|b| *b > 0.0 && *b < 1.0);
        r
    }

    /// Smallest and largest slope over the knots' span [unit/s].
    pub(crate) fn slope_range(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for k in 0..self.t.len() - 1 {
            let (y0, y1, m0, m1, h) = self.parts(k);
            let secant = (y1 - y0) / h;
            // the slope is a quadratic in b: its ends and its vertex
            let mut cands = vec![
                secant - h * m0 / 3.0 - h * m1 / 6.0,
                secant + h * m0 / 6.0 + h * m1 / 3.0,
            ];
            if m1 != m0 {
                let b = -m0 / (m1 - m0);
                if b > 0.0 && b < 1.0 {
                    let x = self.t[k] + b * h;
                    cands.push(self.eval(x).1);
                }
            }
            for c in cands {
                lo = lo.min(c);
                hi = hi.max(c);
            }
        }
        (lo, hi)
    }
}

/// Monotone piecewise cubic Hermite interpolant (Fritsch–Carlson slopes).
#[derive(Debug, Clone, PartialEq)]
pub struct Pchip {
    t: Vec<f64>,
    v: Vec<f64>,
    /// Slopes at the knots.
    d: Vec<f64>,
    /// `∫_{t_0}^{t_k}` of the interpolant, for the exact integral.
    cum: Vec<f64>,
    /// Mean knot density [1/s], for [`segment_of`].
    per_second: f64,
}

/// Checks samples `(t_k, v_k)`: equal lengths, at least 2, finite, `t`
/// strictly increasing.
fn check_samples(t: &[f64], v: &[f64]) -> Result<(), SignalError> {
    if t.len() != v.len() {
        return Err(SignalError::LengthMismatch {
            t: t.len(),
            v: v.len(),
        });
    }
    if t.len() < 2 {
        return Err(SignalError::TooFewSamples(t.len()));
    }
    for (i, (&ti, &vi)) in t.iter().zip(v).enumerate() {
        for value in [ti, vi] {
            if !value.is_finite() {
                return Err(SignalError::NotFinite { index: i, value });
            }
        }
        if i > 0 && ti <= t[i - 1] {
            return Err(SignalError::NotIncreasing {
                index: i,
                t0: t[i - 1],
                t1: ti,
            });
        }
    }
    Ok(())
}

impl Pchip {
    /// Builds the interpolant; `t` must increase strictly and all values be finite.
    pub fn new(t: Vec<f64>, v: Vec<f64>) -> Result<Self, SignalError> {
        check_samples(&t, &v)?;
        let n = t.len();
        let h: Vec<f64> = (0..n - 1).map(|k| t[k + 1] - t[k]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|k| (v[k + 1] - v[k]) / h[k]).collect();
        let mut d = vec![0.0; n];
        if n == 2 {
            d[0] = delta[0];
            d[1] = delta[0];
        } else {
            for k in 1..n - 1 {
                if delta[k - 1] * delta[k] > 0.0 {
                    // weighted harmonic mean (Fritsch–Butland form used by SciPy/MATLAB)
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    d[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
                }
            }
            d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
            d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        let per_second = knot_density(&t);
        let mut p = Pchip {
            t,
            v,
            d,
            cum: vec![0.0; n],
            per_second,
        };
        for k in 1..n {
            p.cum[k] = p.cum[k - 1] + p.segment_integral(k - 1, p.t[k]);
        }
        Ok(p)
    }

    /// Value at `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.eval(t).0
    }

    fn segment(&self, t: f64) -> usize {
        // index k with t_k <= t < t_{k+1}
        segment_of(&self.t, self.per_second, t)
    }

    /// Value and derivative at `t`; constant extrapolation outside the table.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.t.len();
        if t.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        if t <= self.t[0] {
            return (self.v[0], 0.0);
        }
        if t >= self.t[n - 1] {
            return (self.v[n - 1], 0.0);
        }
        let k = self.segment(t);
        let h = self.t[k + 1] - self.t[k];
        let s = (t - self.t[k]) / h;
        let (y0, y1, d0, d1) = (self.v[k], self.v[k + 1], self.d[k] * h, self.d[k + 1] * h);
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        let val = h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1;
        let dh00 = 6.0 * s * (s - 1.0);
        let dh10 = (1.0 - s) * (1.0 - 3.0 * s);
        let dh01 = -dh00;
        let dh11 = s * (3.0 * s - 2.0);
        let der = (dh00 * y0 + dh10 * d0 + dh01 * y1 + dh11 * d1) / h;
        (val, der)
    }

    /// `∫_{t_k}^{x}` of segment k, `x` within the segment.
    fn segment_integral(&self, k: usize, x: f64) -> f64 {
        let h = self.t[k + 1] - self.t[k];
        let s = ((x - self.t[k]) / h).clamp(0.0, 1.0);
        let (y0, y1, d0, d1) = (self.v[k], self.v[k + 1], self.d[k] * h, self.d[k + 1] * h);
        // antiderivatives of the Hermite basis functions in s
        let s2 = s * s;
        let s3 = s2 * s;
        let s4 = s3 * s;
        let i00 = s - s3 + 0.5 * s4;
        let i10 = 0.5 * s2 - 2.0 / 3.0 * s3 + 0.25 * s4;
        let i01 = s3 - 0.5 * s4;
        let i11 = 0.25 * s4 - s3 / 3.0;
        h * (i00 * y0 + i10 * d0 + i01 * y1 + i11 * d1)
    }

    /// `∫₀ᵗ` of the interpolant, with the end values held outside the table.
    pub fn integral(&self, t: f64) -> f64 {
        let n = self.t.len();
        let t0 = self.t[0];
        if t <= t0 {
            return self.v[0] * t;
        }
        // ∫₀^{t_0} v_0 dt (negative when t_0 < 0) plus the interpolant from t_0 on
        let rest = if t >= self.t[n - 1] {
            self.cum[n - 1] + self.v[n - 1] * (t - self.t[n - 1])
        } else {
            let k = self.segment(t);
            self.cum[k] + self.segment_integral(k, t)
        };
        self.v[0] * t0 + rest
    }
}

fn end_slope(h0: f64, h1: f64, del0: f64, del1: f64) -> f64 {
    // shape-preserving three-point end condition
    let d = ((2.0 * h0 + h1) * del0 - h0 * del1) / (h0 + h1);
    if d.signum() != del0.signum() {
        0.0
    } else if del0.signum() != del1.signum() && d.abs() > (3.0 * del0).abs() {
        3.0 * del0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::{ModelParams, SignalSpec};

    /// The spline's power form gives the knot form's value and slope
    /// (de Boor's `a y0 + b y1 + ((a³ − a) M0 + (b³ − b) M1) h²/6`, written
    /// out here) to rounding, inside every segment and at the knots.
    #[test]
    fn the_power_form_is_the_knot_form() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        let n = 200;
        let mut t = vec![0.0];
        for _ in 1..n {
            let next = t[t.len() - 1] + rng.random_range(0.5e-3..1.5e-3);
            t.push(next);
        }
        let v: Vec<f64> = (0..n).map(|_| rng.random_range(10.0..14.0)).collect();
        let m: Vec<f64> = (0..n).map(|_| rng.random_range(-1e5..1e5)).collect();
        let sp = KnotSpline::new(t.clone(), v.clone(), m.clone()).unwrap();
        for k in 0..n - 1 {
            let h = t[k + 1] - t[k];
            for b in [0.0, 0.1, 0.37, 0.5, 0.81, 0.999] {
                let x = t[k] + b * h;
                let a = (t[k + 1] - x) / h;
                let b = 1.0 - a;
                let want = a * v[k]
                    + b * v[k + 1]
                    + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * h * h / 6.0;
                let slope = (v[k + 1] - v[k]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[k]
                    + (3.0 * b * b - 1.0) / 6.0 * h * m[k + 1];
                let (got, dgot) = sp.eval(x);
                assert!(
                    (got - want).abs() <= 1e-14 * want.abs(),
                    "v at {x}: {got} vs {want}"
                );
                // the slope is a difference of terms of size (v1 − v0)/h ≈ 4e3
                assert!(
                    (dgot - slope).abs() <= 1e-10 * (1.0 + slope.abs()),
                    "v' at {x}: {dgot} vs {slope}"
                );
            }
        }
        assert_eq!(sp.eval(t[0]).0, v[0]);
    }

    /// The guessed segment is the binary search's, on even knots, on knots
    /// with gaps and clusters, at the knots themselves, between them and
    /// outside: every k with `t_k <= x < t_{k+1}` (clamped).
    #[test]
    fn the_guessed_segment_is_the_binary_searchs() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let reference =
            |t: &[f64], x: f64| t.partition_point(|&a| a <= x).clamp(1, t.len() - 1) - 1;
        let mut sets: Vec<Vec<f64>> = vec![
            (0..1001).map(|i| i as f64 * 1e-3).collect(),
            vec![0.0, 1.0],
            vec![0.0, 1e-3, 2e-3, 10.0, 10.001, 14.0],
        ];
        for _ in 0..20 {
            let n = rng.random_range(2..300);
            let mut t = vec![rng.random_range(-5.0..5.0)];
            for _ in 1..n {
                // mostly even, sometimes a gap of up to 500 spacings
                let gap = if rng.random_bool(0.05) {
                    rng.random_range(1.0..500.0)
                } else {
                    rng.random_range(0.5..1.5)
                };
                let next = t[t.len() - 1] + 1e-3 * gap;
                t.push(next);
            }
            sets.push(t);
        }
        for t in &sets {
            let d = knot_density(t);
            let (a, b) = (t[0], t[t.len() - 1]);
            let mut xs: Vec<f64> = t.clone();
            xs.extend(t.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            xs.extend((0..500).map(|_| rng.random_range(a - 1.0..b + 1.0)));
            for x in xs {
                assert_eq!(
                    segment_of(t, d, x),
                    reference(t, x),
                    "x = {x} on {} knots",
                    t.len()
                );
            }
        }
    }

    /// A constant's value, zero derivative, range and integral c·t by hand
    /// (13.333 m/s held for 14 s: the drum's 48 km/h travel 186.667 m).
    #[test]
    fn constant_value_derivative_range_integral() {
        let v = 48.0 / 3.6;
        let s = Signal::Constant(v);
        assert_eq!(s.eval(3.0), (v, 0.0));
        assert_eq!(s.range(0.0, 14.0), (v, v));
        assert!((s.integral(14.0) - 186.666_666_666_666_66).abs() < 1e-12);
        assert_eq!(s.integral(0.0), 0.0);
        assert_eq!(Signal::Constant(0.0).integral(5.0), 0.0);
    }

    #[test]
    fn ramp_value_derivative_integral() {
        let s = Signal::ramp(0.0, 0.3, 0.0, 14.0).unwrap();
        assert_eq!(s.eval(7.0), (0.15, 0.3 / 14.0));
        assert_eq!(s.value(20.0), 0.3);
        // ∫0^14 0.3 t/14 = 0.3*14/2 = 2.1, then 0.3 per second
        assert!((s.integral(14.0) - 2.1).abs() < 1e-12);
        assert!((s.integral(16.0) - 2.7).abs() < 1e-12);
    }

    /// A table of v = t at t = 1, 2, 4 s: PCHIP reproduces a line (every
    /// secant and end slope is 1), so by hand ∫₀ᵗ is 1·1 (the first value
    /// held before the table) + (t² − 1)/2 inside it, and past its end
    /// 8.5 + 4 (t − 4) (the last value held).
    #[test]
    fn a_table_integral_by_hand_before_inside_at_and_past_its_ends() {
        let s = Signal::table(vec![1.0, 2.0, 4.0], vec![1.0, 2.0, 4.0]).unwrap();
        for (t, expect) in [
            (0.5, 0.5),
            (1.0, 1.0),
            (1.5, 1.625),
            (2.0, 2.5),
            (3.0, 5.0),
            (4.0, 8.5),
            (5.0, 12.5),
        ] {
            assert!(
                (s.integral(t) - expect).abs() < 1e-12,
                "t = {t}: {} vs {expect}",
                s.integral(t)
            );
            let v = t.clamp(1.0, 4.0);
            assert!((s.value(t) - v).abs() < 1e-12, "value at {t}");
        }
    }

    /// A ramp that starts late: from 1 at t = 2 s to 3 at t = 6 s (slope
    /// 0.5 /s); the integral by hand is 1·2 + (1 + 2)/2·2 = 5 to t = 4 and
    /// 2 + (1 + 3)/2·4 + 3·2 = 16 to t = 8.
    #[test]
    fn a_ramp_that_starts_late_by_hand() {
        let s = Signal::ramp(1.0, 3.0, 2.0, 6.0).unwrap();
        assert_eq!(s.eval(1.0), (1.0, 0.0));
        // the derivative from the right at the corners
        assert_eq!(s.eval(2.0), (1.0, 0.5));
        assert_eq!(s.eval(4.0), (2.0, 0.5));
        assert_eq!(s.eval(6.0), (3.0, 0.0));
        assert_eq!(s.eval(7.0), (3.0, 0.0));
        assert_eq!(s.integral(1.5), 1.5);
        assert!((s.integral(4.0) - 5.0).abs() < 1e-12, "{}", s.integral(4.0));
        assert!(
            (s.integral(6.0) - 10.0).abs() < 1e-12,
            "{}",
            s.integral(6.0)
        );
        assert!(
            (s.integral(8.0) - 16.0).abs() < 1e-12,
            "{}",
            s.integral(8.0)
        );
        assert_eq!(s.range(0.0, 4.0), (1.0, 2.0));
        assert_eq!(s.range(5.0, 9.0), (2.5, 3.0));
        // a falling one
        let s = Signal::ramp(3.0, 1.0, 2.0, 6.0).unwrap();
        assert_eq!(s.eval(4.0), (2.0, -0.5));
        assert_eq!(s.range(0.0, 9.0), (1.0, 3.0));
    }

    /// A table's range over a window counts the interpolant at the window's
    /// ends and the samples strictly inside it, not the samples outside: on
    /// [0.5, 2.5] of v = (−3, 2, 5, 1, −4) at t = 0..4 the top is the sample
    /// 5 at t = 2 and the bottom the interpolant at an end, far above −4.
    /// So a drum speed table that ends at 0 after the run is valid for the run.
    #[test]
    fn a_table_range_counts_only_the_samples_inside_the_window() {
        let s = Signal::table(
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![-3.0, 2.0, 5.0, 1.0, -4.0],
        )
        .unwrap();
        let (lo, hi) = s.range(0.5, 2.5);
        assert_eq!(hi, 5.0);
        assert_eq!(lo, s.value(0.5).min(s.value(2.5)), "{lo}");
        assert!(lo > -3.0, "{lo}");
        // window ends on samples: those count through the interpolant
        assert_eq!(s.range(1.0, 3.0), (1.0, 5.0));
        assert_eq!(s.range(0.0, 4.0), (-4.0, 5.0));
        let mut p = ModelParams::default();
        p.drive.drum_speed = SignalSpec::Table {
            t: vec![0.0, 14.0, 20.0],
            values: vec![13.0, 13.5, 0.0],
        };
        assert!(crate::model::Model::new(p.clone(), 14.0).is_ok());
        let e = crate::model::Model::new(p, 20.0).unwrap_err();
        assert_eq!(e.key, "drive.drum_speed");
    }

    #[test]
    fn pchip_reproduces_linear_data_and_integrates_exactly() {
        let t = vec![0.0, 1.0, 2.5, 4.0];
        let v: Vec<f64> = t.iter().map(|x| 2.0 + 3.0 * x).collect();
        let p = Pchip::new(t, v).unwrap();
        for x in [0.3, 1.7, 3.9] {
            let (val, der) = p.eval(x);
            assert!((val - (2.0 + 3.0 * x)).abs() < 1e-12);
            assert!((der - 3.0).abs() < 1e-12);
            assert!((p.integral(x) - (2.0 * x + 1.5 * x * x)).abs() < 1e-12);
        }
    }

    #[test]
    fn pchip_does_not_overshoot_a_step() {
        let p = Pchip::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap();
        for i in 0..=300 {
            let v = p.value(i as f64 * 0.01);
            assert!((-1e-15..=1.0 + 1e-15).contains(&v), "overshoot {v}");
        }
    }

    #[test]
    fn pchip_derivative_matches_finite_difference() {
        let p = Pchip::new(vec![0.0, 0.5, 1.2, 2.0, 3.1], vec![1.0, 1.4, 1.3, 2.0, 2.2]).unwrap();
        for x in [0.1, 0.7, 1.5, 2.9] {
            let h = 1e-6;
            let fd = (p.value(x + h) - p.value(x - h)) / (2.0 * h);
            assert!((fd - p.eval(x).1).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_tables_are_rejected() {
        assert_eq!(
            Pchip::new(vec![0.0], vec![1.0]).unwrap_err(),
            SignalError::TooFewSamples(1)
        );
        assert!(matches!(
            Pchip::new(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err(),
            SignalError::NotIncreasing { index: 2, .. }
        ));
        assert!(matches!(
            Pchip::new(vec![0.0, 1.0], vec![1.0, f64::NAN]).unwrap_err(),
            SignalError::NotFinite { index: 1, .. }
        ));
    }
}
