//! A synthetic drum test made by the model itself (`measure synth
//! --from-model`): the scenario is run, and its wheel load, transmitted
//! force, tire and drum speeds are written as a drum-test CSV with seeded
//! noise, so that a calibration can be checked against known parameters
//! (a twin experiment).
//!
//! Channels, from the run's samples (docs/model.md §7, 10):
//!
//! ```text
//! F_z = F_z(t) + ε_z          F_x = (F_T/F_n)·F_z(t) + ε_x
//! ω_T = V_T/R_dyn + ε_T        ω_dr = V_dr/R_drum + ε_dr       R_dyn = R_dyn(t)
//! ```
//!
//! with independent normal noise of the standard deviations of
//! [`TwinOptions::noise`] (the same as the synthetic reference test of
//! [`super::synth`], and the same SplitMix64/Box–Muller generator). The file
//! says in its header that it is synthetic, and lists the parameters it was
//! made with.
//!
//! With `contact.mode = "rolling"` the rolling contact is run instead and
//! F_x = μ̄(t)·F_z, μ̄(t) the passages' mean force coefficient interpolated
//! between passage midpoints (what a drum measures of a rolling tire).

use super::synth::Rng;
use crate::model::{ContactMode, Model};
use crate::rolling::{RollingError, rolling};
use crate::run::{Observer, ObserverError, RunError, Sample, run};
use crate::scenario::{Scenario, ScenarioError};

/// Relative tolerance of a continuous twin's run when `solver.rtol` is unset [-].
pub(crate) const TWIN_RTOL: f64 = 1e-10;
/// Absolute tolerance of a continuous twin's run when `solver.atol` is unset [m, m/s].
pub(crate) const TWIN_ATOL: f64 = 1e-12;

/// Settings of [`from_model`].
#[derive(Debug, Clone, PartialEq)]
pub struct TwinOptions {
    /// Seed of the noise (default: 1).
    pub seed: u64,
    /// Sampling rate \[Hz\] (default: 1000).
    pub rate_hz: f64,
    /// Noise standard deviations: F_z \[N\], F_x \[N\], ω_T and ω_dr [rad/s]
    /// (default: 25, 8, 0.02, 0.005, as the synthetic reference test).
    pub noise: [f64; 4],
}

impl Default for TwinOptions {
    fn default() -> Self {
        TwinOptions {
            seed: 1,
            rate_hz: 1000.0,
            noise: [25.0, 8.0, 0.02, 0.005],
        }
    }
}

/// Why the twin could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The continuous model run failed.
    #[error("the model run failed: {0}")]
    Run(#[from] RunError),
    /// The rolling run failed.
    #[error("the rolling run failed: {0}")]
    Rolling(#[from] RollingError),
    /// The sampling rate is not a finite number > 0 giving at least 2 samples; carries it \[Hz\].
    #[error("rate {0} Hz: must be a finite number > 0 giving at least 2 samples")]
    Rate(f64),
    /// A noise standard deviation is negative or not finite; carries all four.
    #[error("noise {0:?}: every standard deviation must be finite and ≥ 0")]
    Noise([f64; 4]),
}

/// The noise-free channels at every sample.
#[derive(Default)]
struct Channels {
    t: Vec<f64>,
    fz: Vec<f64>,
    mu: Vec<f64>,
    omega_t: Vec<f64>,
    omega_dr: Vec<f64>,
    r_dyn: Vec<f64>,
    drum_radius: f64,
}

impl Observer for Channels {
    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        let inp = &s.obs.inputs;
        self.t.push(s.t);
        self.fz.push(inp.wheel_load);
        self.mu.push(s.obs.contact.force / inp.load);
        self.omega_t.push(inp.omega);
        self.omega_dr
            .push(inp.drum_speed / model.params().drive.drum_radius);
        self.r_dyn.push(inp.radius);
        self.drum_radius = model.params().drive.drum_radius;
        Ok(())
    }
}

/// The channels of a rolling run (docs/model.md §17): the drive inputs
/// at every sample, and μ_x(t) the passages' μ̄_k interpolated linearly
/// between the passage midpoints `t_k + t_c/2` (constant before the first
/// and after the last): the tire's force coefficient is the passage mean
/// at the slip of the moment.
fn rolling_channels(model: &Model, sc: &Scenario, rate_hz: f64) -> Result<Channels, TwinError> {
    let r = rolling(model, &sc.contact, &sc.solver, sc.run.duration)?;
    let mids: Vec<f64> = r
        .passages
        .iter()
        .map(|p| p.start + 0.5 * p.duration)
        .collect();
    let mus: Vec<f64> = r.passages.iter().map(|p| p.mu_bar).collect();
    let n = (sc.run.duration * rate_hz + 1e-9).floor() as usize + 1;
    let mut ch = Channels {
        drum_radius: model.params().drive.drum_radius,
        ..Channels::default()
    };
    for k in 0..n {
        let t = k as f64 / rate_hz;
        let inp = model.inputs(t);
        let j = mids.partition_point(|&m| m < t);
        let mu = if j == 0 {
            mus[0]
        } else if j == mids.len() {
            mus[j - 1]
        } else {
            let w = (t - mids[j - 1]) / (mids[j] - mids[j - 1]);
            mus[j - 1] + w * (mus[j] - mus[j - 1])
        };
        ch.t.push(t);
        ch.fz.push(inp.wheel_load);
        ch.mu.push(mu);
        ch.omega_t.push(inp.omega);
        ch.omega_dr.push(inp.drum_speed / ch.drum_radius);
        ch.r_dyn.push(inp.radius);
    }
    Ok(ch)
}

/// The noise-free truth of a twin: the model's force coefficient.
pub struct Twin {
    /// The CSV text (SYNTHETIC header, columns t, F_z, F_x, omega_T, omega_dr, R_dyn).
    pub csv: String,
    /// Time \[s\] and the model's F_T/F_n [-] at every sample (no noise).
    pub t: Vec<f64>,
    /// The model's F_T/F_n at every sample [-] (no noise).
    pub force_coefficient: Vec<f64>,
}

/// Runs `scenario` (named `name` in the header) and writes its drum test.
pub fn from_model(scenario: &Scenario, name: &str, o: &TwinOptions) -> Result<Twin, TwinError> {
    if !(o.rate_hz.is_finite() && o.rate_hz > 0.0 && scenario.run.duration * o.rate_hz >= 1.0) {
        return Err(TwinError::Rate(o.rate_hz));
    }
    if !o.noise.iter().all(|v| v.is_finite() && *v >= 0.0) {
        return Err(TwinError::Noise(o.noise));
    }
    let mut sc = scenario.clone();
    sc.run.output_interval = 1.0 / o.rate_hz;
    // the twin is the truth: integrated 100 times tighter than a run's
    // default, so that its own integration error (at the stick–slip of a
    // breakaway 8e-3 in F_T/F_n at rtol 1e-8, 1e-4 at 1e-10) is not part
    // of the data a calibration is checked against
    if sc.contact.mode == ContactMode::Continuous {
        sc.solver = sc.solver.with_default_tolerances(TWIN_RTOL, TWIN_ATOL);
    }
    let model = sc.build(name)?;
    let ch = match sc.contact.mode {
        ContactMode::Continuous => {
            let mut ch = Channels::default();
            run(&model, &sc.run, &sc.solver, &mut ch)?;
            ch
        }
        ContactMode::Rolling => rolling_channels(&model, &sc, o.rate_hz)?,
    };
    let mut rng = Rng(o.seed);
    let mut csv = header(&sc, name, o);
    csv.push_str("t,F_z,F_x,omega_T,omega_dr,R_dyn\n");
    let mut b = ryu::Buffer::new();
    for k in 0..ch.t.len() {
        let fx = ch.mu[k] * ch.fz[k] + o.noise[1] * rng.normal();
        let fz = ch.fz[k] + o.noise[0] * rng.normal();
        let wt = ch.omega_t[k] + o.noise[2] * rng.normal();
        let wd = ch.omega_dr[k] + o.noise[3] * rng.normal();
        crate::output::push_csv_row(&mut csv, &[ch.t[k], fz, fx, wt, wd, ch.r_dyn[k]], &mut b);
    }
    Ok(Twin {
        csv,
        t: ch.t,
        force_coefficient: ch.mu,
    })
}

fn header(sc: &Scenario, name: &str, o: &TwinOptions) -> String {
    let f = &sc.friction;
    let v = &sc.viscosity;
    let mut s = format!(
        "# SYNTHETIC drum test generated by slushsim {} from the model (scenario {name}, seed {}): not a measurement.\n",
        env!("CARGO_PKG_VERSION"),
        o.seed
    );
    s.push_str(&format!(
        "# Noise (standard deviations): F_z {} N, F_x {} N, omega_T {} rad/s, omega_dr {} rad/s; {} Hz, {} s; R_drum {} m.\n",
        o.noise[0], o.noise[1], o.noise[2], o.noise[3], o.rate_hz, sc.run.duration, sc.drive.drum_radius
    ));
    s.push_str(&format!(
        "# Truth: friction mu_v0 = {}, mu_v1 = {}, gamma_v = {}, mu_p0 = {}, mu_p1 = {}, gamma_p = {}; viscosity mu0 = {}, a = {}, b = {}; layer_damping.coefficient = {}; column.layers = {}.\n",
        f.mu_v0, f.mu_v1, f.gamma_v, f.mu_p0, f.mu_p1, f.gamma_p, v.mu0, v.a, v.b, sc.layer_damping.coefficient, sc.column.layers
    ));
    s.push_str(&format!(
        "# Sub-block: contact area {} m^2, print area {} m^2 (F_n = F_z A / A_print).\n",
        sc.sub_block.contact_area, sc.sub_block.print_area
    ));
    s.push_str(
        "# Columns: t [s], F_z [N], F_x [N], omega_T [rad/s], omega_dr [rad/s], R_dyn [m]\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::csv::{ImportOptions, parse};

    #[test]
    fn a_rate_that_gives_less_than_one_sample_interval_is_refused() {
        let mut sc = Scenario::default();
        sc.run.duration = 0.01;
        let o = |rate_hz: f64| TwinOptions {
            rate_hz,
            ..TwinOptions::default()
        };
        // 0.01 s at 10 Hz is a tenth of a sample interval; at 100 Hz one
        assert!(matches!(
            from_model(&sc, "r", &o(10.0)),
            Err(TwinError::Rate(_))
        ));
        assert!(from_model(&sc, "r", &o(100.0)).is_ok());
    }

    /// Each noise level must be a finite standard deviation ≥ 0: a negative,
    /// NaN or infinite one in any channel is refused before the run and
    /// named; zero (no noise) is valid.
    #[test]
    fn a_negative_or_non_finite_noise_level_is_refused() {
        let mut sc = Scenario::default();
        sc.run.duration = 0.01;
        for k in 0..4 {
            for bad in [-1e-3, -f64::MIN_POSITIVE, f64::NAN, f64::INFINITY] {
                let mut o = TwinOptions {
                    rate_hz: 100.0,
                    ..TwinOptions::default()
                };
                o.noise[k] = bad;
                match from_model(&sc, "r", &o) {
                    Err(e @ TwinError::Noise(_)) => {
                        assert!(e.to_string().contains("finite and ≥ 0"), "{e}")
                    }
                    other => panic!("noise[{k}] = {bad}: {:?}", other.map(|t| t.t.len())),
                }
            }
        }
        let o = TwinOptions {
            rate_hz: 100.0,
            noise: [0.0; 4],
            ..TwinOptions::default()
        };
        assert!(from_model(&sc, "r", &o).is_ok());
    }

    #[test]
    fn the_rolling_twin_carries_the_drum_speed_and_the_passage_means() {
        let mut sc = Scenario::default();
        sc.contact.mode = ContactMode::Rolling;
        sc.run.duration = 0.3;
        let o = TwinOptions {
            rate_hz: 500.0,
            noise: [0.0; 4],
            ..TwinOptions::default()
        };
        let tw = from_model(&sc, "reference", &o).unwrap();
        let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).unwrap();
        assert_eq!(m.t.len(), 151);
        // ω_dr = V_dr/R_drum written, read back as the drum speed 48 km/h
        for k in [0, 75, 150] {
            assert!((m.drum_speed[k] - 48.0 / 3.6).abs() < 1e-9, "{k}");
        }
        // μ_x between the passage means, which are finite and below μ_f(0)
        assert!(
            tw.force_coefficient
                .iter()
                .all(|mu| mu.is_finite() && mu.abs() < 0.6)
        );
        // μ_x is μ̄_k at passage k's midpoint t_k + t_c/2, linear between the
        // midpoints and held outside them: 3 passages (t_k = 0, 0.14, 0.28 s)
        let model = sc.build("reference").unwrap();
        let r = crate::rolling::rolling(&model, &sc.contact, &sc.solver, 0.3).unwrap();
        let p = &r.passages;
        assert_eq!(p.len(), 3);
        let mid = |k: usize| p[k].start + p[k].duration / 2.0;
        assert!((mid(1) - 0.14).abs() < 0.01 && p[0].mu_bar != p[1].mu_bar);
        let at = |t: f64| tw.force_coefficient[(t * 500.0).round() as usize];
        assert_eq!(at(0.0), p[0].mu_bar);
        assert_eq!(at(0.3), p[2].mu_bar);
        let w = (0.07 - mid(0)) / (mid(1) - mid(0));
        let expect = p[0].mu_bar + w * (p[1].mu_bar - p[0].mu_bar);
        assert!(
            (at(0.07) - expect).abs() < 1e-12,
            "{} vs {expect}",
            at(0.07)
        );
        let w = (0.2 - mid(1)) / (mid(2) - mid(1));
        let expect = p[1].mu_bar + w * (p[2].mu_bar - p[1].mu_bar);
        assert!((at(0.2) - expect).abs() < 1e-12, "{} vs {expect}", at(0.2));
    }

    #[test]
    fn the_twin_reads_back_as_a_synthetic_measurement_of_the_run() {
        let mut sc = Scenario::default();
        sc.run.duration = 0.2;
        let o = TwinOptions {
            rate_hz: 500.0,
            noise: [0.0; 4],
            ..TwinOptions::default()
        };
        let tw = from_model(&sc, "reference", &o).unwrap();
        assert!(tw.csv.starts_with("# SYNTHETIC"));
        let m = parse(&tw.csv, "twin.csv", &ImportOptions::default()).unwrap();
        assert!(m.synthetic);
        assert_eq!(m.t.len(), 101);
        // without noise μ_x = F_x/F_z is the model's F_T/F_n, V_dr the drum
        // speed: against the run's own samples (a Recorder of the same run)
        let mut rec = crate::run::Recorder::default();
        let mut run_sc = sc.clone();
        run_sc.run.output_interval = 1.0 / o.rate_hz;
        // the twin's own tolerance, 100 times tighter than a run's default
        run_sc.solver = run_sc.solver.with_default_tolerances(TWIN_RTOL, TWIN_ATOL);
        let model = run_sc.build("reference").unwrap();
        run(&model, &run_sc.run, &run_sc.solver, &mut rec).unwrap();
        assert_eq!(rec.t.len(), 101);
        for k in [0, 50, 100] {
            let mu = m.longitudinal_force[k] / m.wheel_load[k];
            assert!((mu - tw.force_coefficient[k]).abs() < 1e-12);
            let own = rec.friction_force[k] / rec.load[k];
            assert!((tw.force_coefficient[k] - own).abs() < 1e-12, "k {k}");
            assert!((m.drum_speed[k] - 48.0 / 3.6).abs() < 1e-9);
        }
        assert!(
            tw.force_coefficient[100] > 0.1,
            "{:?}",
            tw.force_coefficient
        );
        let noisy = from_model(
            &sc,
            "reference",
            &TwinOptions {
                rate_hz: 500.0,
                ..TwinOptions::default()
            },
        )
        .unwrap();
        assert_ne!(noisy.csv, tw.csv);
        assert_eq!(
            noisy.csv,
            from_model(
                &sc,
                "reference",
                &TwinOptions {
                    rate_hz: 500.0,
                    ..TwinOptions::default()
                }
            )
            .unwrap()
            .csv
        );
    }

    /// The noise is the seeded generator's normals, drawn row by row in the
    /// order F_x, F_z, ω_T, ω_dr and added with the documented standard
    /// deviations: (noisy − clean)/σ gives back the draws of `Rng(seed)`.
    #[test]
    fn the_noise_is_the_seeded_normals_added_in_channel_order() {
        let mut sc = Scenario::default();
        sc.run.duration = 0.05;
        let clean = TwinOptions {
            rate_hz: 200.0,
            noise: [0.0; 4],
            seed: 7,
        };
        let noisy = TwinOptions {
            noise: [25.0, 8.0, 0.02, 0.005],
            ..clean.clone()
        };
        let rows = |o: &TwinOptions| -> Vec<Vec<f64>> {
            let csv = from_model(&sc, "reference", o).unwrap().csv;
            csv.lines()
                .filter(|l| !l.starts_with('#'))
                .skip(1)
                .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
                .collect()
        };
        let (a, b) = (rows(&clean), rows(&noisy));
        assert_eq!(a.len(), 11);
        let mut rng = Rng(7);
        // columns t, F_z, F_x, omega_T, omega_dr, R_dyn; draw order F_x, F_z, ω_T, ω_dr
        let (col, sigma) = ([2, 1, 3, 4], [8.0, 25.0, 0.02, 0.005]);
        for (ra, rb) in a.iter().zip(&b) {
            assert_eq!((ra[0], ra[5]), (rb[0], rb[5]), "t and R_dyn carry no noise");
            for (c, s) in col.iter().zip(sigma) {
                let z = rng.normal();
                let got = (rb[*c] - ra[*c]) / s;
                assert!(
                    (got - z).abs() < 1e-9,
                    "t = {}, column {c}: {got} != {z}",
                    ra[0]
                );
            }
        }
    }
}
