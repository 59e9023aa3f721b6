//! The noise level of a sampled signal, estimated from the samples alone.
//!
//! For white noise of standard deviation σ on a smooth signal, the second
//! differences `d_k = x_{k+1} − 2x_k + x_{k−1}` have variance 6σ² (a linear
//! trend drops out, curvature adds `x''·Δt²`, negligible at a drum test's
//! sampling rate). The estimate is robust: `σ = 1.4826·MAD(d)/√6`, the
//! median absolute deviation scaled to σ for normal noise, so the few
//! differences across a jump (the breakaway) do not count.

/// Standard deviation of white noise on a smooth signal `x` (0 for fewer
/// than 3 samples).
pub fn noise_sd(x: &[f64]) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let mut d: Vec<f64> = x.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let med = median(&mut d);
    let mut dev: Vec<f64> = d.iter().map(|v| (v - med).abs()).collect();
    1.4826 * median(&mut dev) / 6f64.sqrt()
}

/// Median of `v` (sorted in place); the mean of the two middle values for
/// an even count.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::synth::Rng;

    /// σ = 0.02 on a ramp with one jump: the estimate is within 3 % (its
    /// sampling error at n = 20 000 is ≈ 1 %), the jump does not count.
    #[test]
    fn the_noise_of_a_ramp_with_a_jump() {
        let mut rng = Rng(3);
        let x: Vec<f64> = (0..20_000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                0.5 * t + if t > 7.0 { -0.3 } else { 0.0 } + 0.02 * rng.normal()
            })
            .collect();
        let s = noise_sd(&x);
        assert!((s / 0.02 - 1.0).abs() < 0.03, "{s}");
        assert_eq!(noise_sd(&[1.0, 2.0]), 0.0);
        assert_eq!(median(&mut [3.0, 1.0, 2.0, 10.0]), 2.5);
    }
}
