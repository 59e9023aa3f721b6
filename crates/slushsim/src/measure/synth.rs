//! A synthetic drum test with the paper's conditions (docs/model.md §10):
//! 48 km/h drum (R_drum = 1.9 m), 2.2 bar, wheel load ≈ 4000 N with a
//! once-per-revolution fluctuation and noise, one 14 s acceleration run with
//! the slip rising linearly from 0 to 0.30, and μ_x following a Magic Formula
//! that peaks at 0.30 (at S_x = 0.10) and falls as the tire spins up.
//!
//! The paper's measured curves are only figures, so this generator is the
//! project's reference test. Deterministic for a seed (SplitMix64 and
//! Box–Muller, written out here so the sequence never changes with a crate
//! version), and every file written from it says that it is synthetic.

use super::Measurement;
use super::fit::MagicFormula;

/// The generator's settings and ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    /// Seed of the noise (default: 1).
    pub seed: u64,
    /// Sampling rate \[Hz\] (default: 1000).
    pub rate_hz: f64,
    /// Duration \[s\] (default: 14).
    pub duration: f64,
    /// Drum speed [m/s] (default: 48 km/h).
    pub drum_speed: f64,
    /// Drum radius \[m\] (default: 1.9).
    pub drum_radius: f64,
    /// Mean wheel load \[N\] (default: 4000).
    pub wheel_load: f64,
    /// Slip at the end of the run [-] (default: 0.30).
    pub final_slip: f64,
    /// True μ_x(S_x) (default: B = 14, C = 1.65, D = 0.30, E = 0).
    pub truth: MagicFormula,
    /// Noise standard deviations: F_z \[N\], F_x \[N\], ω_T and ω_dr [rad/s].
    pub noise: [f64; 4],
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            seed: 1,
            rate_hz: 1000.0,
            duration: 14.0,
            drum_speed: 48.0 / 3.6,
            drum_radius: 1.9,
            wheel_load: 4000.0,
            final_slip: 0.30,
            truth: MagicFormula {
                b: 14.0,
                c: 1.65,
                d: 0.30,
                e: 0.0,
                sh: 0.0,
                sv: 0.0,
            },
            noise: [25.0, 8.0, 0.02, 0.005],
        }
    }
}

/// SplitMix64 with Box–Muller normals.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub(crate) fn uniform(&mut self) -> f64 {
        // (0, 1]
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    pub(crate) fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Generated test: the measurement and its angular velocities as written.
pub struct Synthetic {
    /// The measurement, with the SI channels.
    pub measurement: Measurement,
    /// ω_T [rad/s] and ω_dr [rad/s] per sample.
    pub omega_tire: Vec<f64>,
    /// Drum angular velocity ω_dr per sample [rad/s].
    pub omega_drum: Vec<f64>,
    /// The settings it was generated with.
    pub options: SynthOptions,
}

/// Generates the synthetic test.
pub fn generate(o: &SynthOptions) -> Synthetic {
    let mut rng = Rng(o.seed);
    let n = (o.duration * o.rate_hz).round() as usize + 1;
    let mut m = Measurement {
        source: format!("synthetic (seed {})", o.seed),
        synthetic: true,
        t: Vec::with_capacity(n),
        wheel_load: Vec::with_capacity(n),
        longitudinal_force: Vec::with_capacity(n),
        tire_speed: Vec::with_capacity(n),
        drum_speed: Vec::with_capacity(n),
        dynamic_radius: Vec::with_capacity(n),
        slip_angle: None,
        lateral_force: None,
        gaps: Vec::new(),
        warnings: Vec::new(),
    };
    let (mut wt, mut wd) = (Vec::with_capacity(n), Vec::with_capacity(n));
    // R_dyn shrinks with load through a 250 kN/m vertical stiffness
    let r0 = 0.30;
    let mut phase = 0.0;
    for k in 0..n {
        let t = k as f64 / o.rate_hz;
        let slip = o.final_slip * t / o.duration;
        let vt_true = o.drum_speed * (1.0 + slip);
        // once per wheel revolution (≈ 7–9 Hz) plus its second harmonic
        phase += vt_true / r0 / o.rate_hz;
        let fz = o.wheel_load * (1.0 + 0.012 * phase.sin() + 0.004 * (2.0 * phase + 0.7).sin())
            + o.noise[0] * rng.normal();
        let r = r0 - (fz - o.wheel_load) / 250e3;
        let fx = o.truth.eval(slip) * fz + o.noise[1] * rng.normal();
        let omega_t = vt_true / r + o.noise[2] * rng.normal();
        let omega_d = o.drum_speed / o.drum_radius + o.noise[3] * rng.normal();
        m.t.push(t);
        m.wheel_load.push(fz);
        m.longitudinal_force.push(fx);
        m.dynamic_radius.push(r);
        m.tire_speed.push(omega_t * r);
        m.drum_speed.push(omega_d * o.drum_radius);
        wt.push(omega_t);
        wd.push(omega_d);
    }
    // t_k = k / rate: evenly spaced, so `m.gaps` stays empty (a gap is a
    // step over 1.5 times the median one, measure::find_gaps)
    Synthetic {
        measurement: m,
        omega_tire: wt,
        omega_drum: wd,
        options: o.clone(),
    }
}

impl Synthetic {
    /// The test as CSV text in the default column names and SI units.
    pub fn to_csv(&self) -> String {
        let o = &self.options;
        let m = &self.measurement;
        let mut s = format!(
            "# SYNTHETIC drum test generated by slushsim {} (seed {}): not a measurement.\n\
             # Conditions: drum {:.3} m/s ({:.1} km/h), R_drum {} m, wheel load {} N mean, slip 0 -> {} over {} s, {} Hz.\n\
             # Truth: mu_x = D sin(C atan(B S - E (B S - atan(B S)))) with B = {}, C = {}, D = {}, E = {}.\n\
             # Columns: t [s], F_z [N], F_x [N], omega_T [rad/s], omega_dr [rad/s], R_dyn [m]\n",
            env!("CARGO_PKG_VERSION"),
            o.seed,
            o.drum_speed,
            o.drum_speed * 3.6,
            o.drum_radius,
            o.wheel_load,
            o.final_slip,
            o.duration,
            o.rate_hz,
            o.truth.b,
            o.truth.c,
            o.truth.d,
            o.truth.e
        );
        s.push_str("t,F_z,F_x,omega_T,omega_dr,R_dyn\n");
        let mut b = ryu::Buffer::new();
        for k in 0..m.t.len() {
            let row = [
                m.t[k],
                m.wheel_load[k],
                m.longitudinal_force[k],
                self.omega_tire[k],
                self.omega_drum[k],
                m.dynamic_radius[k],
            ];
            crate::csvfmt::push_csv_row(&mut s, &row, &mut b);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64 from seed 0 gives the published reference sequence
    /// (Vigna's splitmix64.c: e220a8397b1dcdaf 6e789e6aa1b965f4
    /// 06c45d188009454f, which a three-line Python loop mod 2^64 also prints).
    #[test]
    fn the_generator_is_splitmix64() {
        let mut r = Rng(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
        // uniform in (0, 1]: (top 53 bits + 1)/2^53, so 0 never comes out
        // (the normals take its logarithm)
        let mut r = Rng(0);
        assert_eq!(
            r.uniform(),
            ((0xE220_A839_7B1D_CDAFu64 >> 11) + 1) as f64 / 2f64.powi(53)
        );
        assert_eq!(r.uniform(), 0.431_527_997_048_510_1);
    }

    /// Without noise, by hand: at 1 kHz the wheel's phase after sample k is
    /// φ_k = Σ_{j≤k} V_T(t_j)/(0.30 m)/1000 with V_T = V_dr (1 + S(t_j)) (the
    /// rate of a 0.30 m wheel, so once per revolution plus its second harmonic), and
    /// F_z = W (1 + 0.012 sin φ + 0.004 sin(2φ + 0.7)), R_dyn = 0.30 −
    /// (F_z − W)/250 kN/m, F_x = μ_MF(S) F_z.
    #[test]
    fn the_noise_free_test_by_hand() {
        let o = SynthOptions {
            noise: [0.0; 4],
            duration: 0.01,
            ..SynthOptions::default()
        };
        let m = generate(&o).measurement;
        assert_eq!(m.t.len(), 11);
        let (vdr, w) = (48.0 / 3.6, 4000.0);
        let mut phase = 0.0;
        for k in 0..m.t.len() {
            let t = k as f64 * 1e-3;
            // the slip ramp reaches final_slip 0.30 at the end, t = 0.01 s
            let slip = 0.30 * t / 0.01;
            phase += vdr * (1.0 + slip) / 0.30 / 1000.0;
            let fz = w * (1.0 + 0.012 * phase.sin() + 0.004 * (2.0 * phase + 0.7).sin());
            assert!((m.wheel_load[k] - fz).abs() < 1e-9, "F_z at sample {k}");
            let r = 0.30 - (fz - w) / 250e3;
            assert!(
                (m.dynamic_radius[k] - r).abs() < 1e-15,
                "R_dyn at sample {k}"
            );
            let mu = o.truth.eval(slip);
            assert!(
                (m.longitudinal_force[k] - mu * fz).abs() < 1e-9,
                "F_x at sample {k}"
            );
            assert!((m.tire_speed[k] - vdr * (1.0 + slip)).abs() < 1e-12);
            assert!((m.drum_speed[k] - vdr).abs() < 1e-12);
        }
    }

    #[test]
    fn deterministic_for_a_seed_and_different_across_seeds() {
        let a = generate(&SynthOptions::default()).to_csv();
        let b = generate(&SynthOptions::default()).to_csv();
        assert_eq!(a, b);
        let c = generate(&SynthOptions {
            seed: 2,
            ..SynthOptions::default()
        })
        .to_csv();
        assert_ne!(a, c);
        assert!(a.starts_with("# SYNTHETIC"));
    }

    #[test]
    fn normals_have_unit_variance() {
        let mut r = Rng(5);
        let x: Vec<f64> = (0..100_000).map(|_| r.normal()).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
    }
}
