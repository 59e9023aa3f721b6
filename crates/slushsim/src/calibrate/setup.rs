//! From a scenario, a measurement and the options to the objective: the
//! compared samples (window, target, weights) and the driven scenario.

use super::compare::Comparison;
use super::objective::Objective;
use super::spec::{start_values, with_params};
use super::{CalibrateError, CalibrationOptions, Compared, SETTLING_TIME, Target, Weighting};
use crate::measure::noise::noise_sd;
use crate::measure::{Analysis, AnalysisOptions, Derived, Measurement};
use crate::rolling::{Passage, rolling};
use crate::scenario::Scenario;
use crate::solver::Method;

pub(super) fn check_options(o: &CalibrationOptions) -> Result<(), CalibrateError> {
    let bad = |key: &'static str, value: String, why: &str| {
        Err(CalibrateError::Option {
            key,
            value,
            why: why.to_string(),
        })
    };
    if o.starts == 0 {
        return bad("starts", "0".into(), "must be at least 1");
    }
    if !(o.fd_step > 0.0 && o.fd_step <= 0.1) {
        return bad("fd_step", o.fd_step.to_string(), "must be in (0, 0.1]");
    }
    if !(o.rtol > 0.0 && o.rtol < 1.0) {
        return bad("rtol", o.rtol.to_string(), "must be in (0, 1)");
    }
    if !(o.atol > 0.0 && o.atol.is_finite()) {
        return bad("atol", o.atol.to_string(), "must be a finite number > 0");
    }
    if o.max_iterations == 0 {
        return bad("max_iterations", "0".into(), "must be at least 1");
    }
    if let Some([a, b]) = o.window
        && !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b)
    {
        return bad(
            "window",
            format!("[{a}, {b}]"),
            "must be [t_start, t_end] with 0 ≤ t_start < t_end (s of model time)",
        );
    }
    Ok(())
}

/// The compared samples: model times, target, weights, slip.
pub(super) struct Samples {
    pub times: Vec<f64>,
    pub target: Vec<f64>,
    pub weights: Vec<f64>,
    pub slip: Vec<f64>,
    pub window: [f64; 2],
    /// Index of each compared sample in the measurement (empty with `Compared::MuBar`).
    pub indices: Vec<usize>,
    /// Noise standard deviation of the measured μ_x from its second
    /// differences ([`noise_sd`]), divided by the square root of the
    /// samples a passage averages with `Compared::MuBar` [-].
    pub noise_raw: f64,
    /// Noise standard deviation of a compared residual [-]: `noise_raw`,
    /// times √energy of the compared bandwidth's filter.
    pub noise: f64,
    /// The sample weights of the compared residuals.
    pub compared_weights: Vec<f64>,
    /// Model times of the compared residuals \[s\].
    pub compared_times: Vec<f64>,
}

// Here rather than beside the options: it reads the scenario, which the
// `[calibration]` section must not import (options.rs).
impl CalibrationOptions {
    /// The compared quantity for `scenario`: the option, or by its contact
    /// mode (the rolling contact's μ̄ per passage, else F_T/F_n).
    pub fn compared_for(&self, scenario: &Scenario) -> Compared {
        self.compared.unwrap_or(match scenario.contact.mode {
            crate::model::ContactMode::Rolling => Compared::MuBar,
            crate::model::ContactMode::Continuous => Compared::ForceCoefficient,
        })
    }
}

impl Samples {
    fn empty(window: [f64; 2]) -> Samples {
        Samples {
            times: Vec::new(),
            target: Vec::new(),
            weights: Vec::new(),
            slip: Vec::new(),
            window,
            indices: Vec::new(),
            noise_raw: f64::NAN,
            noise: f64::NAN,
            compared_weights: Vec::new(),
            compared_times: Vec::new(),
        }
    }
}

/// The objective of a calibration and what it was made from.
pub(super) struct Setup {
    pub obj: Objective,
    pub samples: Samples,
    pub cutoff_hz: Option<f64>,
    pub analysis: Analysis,
    /// What the conditioning did to each drive channel.
    pub drive: crate::measure::condition::DriveReport,
}

/// The measured series compared: raw or filtered, or with
/// [`Target::Force`] the raw series with μ_x = F_x/F̂_z, F̂_z the wheel load
/// of the drive the model runs with (`base`).
fn target_series(
    an: &Analysis,
    m: &Measurement,
    base: &Scenario,
    o: &CalibrationOptions,
) -> Result<Derived, CalibrateError> {
    match o.target {
        Target::Raw => Ok(an.raw.clone()),
        Target::Filtered => an.filtered.clone().ok_or_else(|| CalibrateError::Option {
            key: "target",
            value: "filtered".into(),
            why: "needs a low-pass cut-off ([measurement] cutoff_hz)".into(),
        }),
        Target::Force => {
            let model = base
                .build("calibration")
                .map_err(|e| CalibrateError::Compared(e.to_string()))?;
            let mut d = an.raw.clone();
            d.force_coefficient = m.force_over_load(&crate::measure::drive_load(&model, m));
            Ok(d)
        }
    }
}

/// The compared window [a, b] of model time \[s\].
fn window(m: &Measurement, o: &CalibrationOptions, compared: Compared) -> [f64; 2] {
    let t_last = m.t[m.t.len() - 1] - m.t[0];
    let settle = match compared {
        Compared::ForceCoefficient => SETTLING_TIME.min(0.5 * t_last),
        // every passage starts from the entry state: no start-up to leave out
        Compared::MuBar => 0.0,
    };
    let [a, b] = o.window.unwrap_or([settle, t_last]);
    [a, b.min(t_last)]
}

/// Every measured sample in the window (`Compared::ForceCoefficient`).
fn sample_points(m: &Measurement, d: &Derived, w: [f64; 2], weighting: Weighting) -> Samples {
    let fz_mean = d.wheel_load.iter().sum::<f64>() / d.wheel_load.len() as f64;
    let mut s = Samples::empty(w);
    for k in 0..m.t.len() {
        let t = m.t[k] - m.t[0];
        if t < w[0] || t > w[1] {
            continue;
        }
        s.times.push(t);
        s.indices.push(k);
        s.target.push(d.force_coefficient[k]);
        s.slip.push(d.slip[k]);
        s.weights.push(match weighting {
            Weighting::Uniform => 1.0,
            Weighting::Load => d.wheel_load[k] / fz_mean,
        });
    }
    s.noise_raw = noise_sd(&d.force_coefficient);
    s
}

/// The compared residuals' times, sample weights and noise level.
fn compared_samples(s: &mut Samples, c: Option<&Comparison>) {
    match c {
        Some(c) => {
            s.compared_times = c.kept.iter().map(|&k| s.times[k]).collect();
            s.compared_weights = c.kept.iter().map(|&k| s.weights[k]).collect();
            s.noise = s.noise_raw * c.energy.sqrt();
        }
        None => {
            s.compared_times = s.times.clone();
            s.compared_weights = s.weights.clone();
            s.noise = s.noise_raw;
        }
    }
}

/// One point per passage inside the window (`Compared::MuBar`): the mean of
/// the measured samples over the passage's contact time [t_k, t_k + t_c]
/// (the nearest sample when none falls inside), at its midpoint.
fn passage_points(
    m: &Measurement,
    d: &Derived,
    w: [f64; 2],
    weighting: Weighting,
    passages: &[Passage],
) -> (Samples, Vec<usize>) {
    let fz_mean = d.wheel_load.iter().sum::<f64>() / d.wheel_load.len() as f64;
    let t: Vec<f64> = m.t.iter().map(|x| x - m.t[0]).collect();
    let mut s = Samples::empty(w);
    let mut revs = Vec::new();
    let mut per_passage = Vec::new();
    for p in passages {
        let (t0, t1) = (p.start, p.start + p.duration);
        if t0 < w[0] || t1 > w[1] * (1.0 + 1e-12) {
            continue;
        }
        let mut ks: Vec<usize> = (t.partition_point(|&x| x < t0)..t.len())
            .take_while(|&k| t[k] <= t1)
            .collect();
        if ks.is_empty() {
            let mid = 0.5 * (t0 + t1);
            let k = t.partition_point(|&x| x < mid).min(t.len() - 1);
            ks.push(if k > 0 && mid - t[k - 1] < t[k] - mid {
                k - 1
            } else {
                k
            });
        }
        let mean = |x: &[f64]| ks.iter().map(|&k| x[k]).sum::<f64>() / ks.len() as f64;
        s.times.push(0.5 * (t0 + t1));
        s.target.push(mean(&d.force_coefficient));
        s.slip.push(mean(&d.slip));
        s.weights.push(match weighting {
            Weighting::Uniform => 1.0,
            Weighting::Load => mean(&d.wheel_load) / fz_mean,
        });
        revs.push(p.index);
        per_passage.push(ks.len() as f64);
    }
    let mean_count = per_passage.iter().sum::<f64>() / per_passage.len().max(1) as f64;
    s.noise_raw = noise_sd(&d.force_coefficient) / mean_count.max(1.0).sqrt();
    (s, revs)
}

fn check_count(s: &Samples, o: &CalibrationOptions) -> Result<(), CalibrateError> {
    let p = o.parameters.len();
    let need = (10 * p).max(20);
    if s.compared_times.len() < need {
        return Err(CalibrateError::TooShort {
            samples: s.compared_times.len(),
            need,
            parameters: p,
            window: o
                .window
                .map(|[a, b]| format!(" in the window [{a}, {b}] s"))
                .unwrap_or_default(),
        });
    }
    Ok(())
}

/// The passages of the rolling run at the start values (their schedule
/// follows the drive, not the fitted parameters).
fn start_passages(
    base: &Scenario,
    o: &CalibrationOptions,
    duration: f64,
) -> Result<Vec<Passage>, CalibrateError> {
    let sc = with_params(base, &o.parameters, &start_values(&o.parameters))?;
    let failed = |e: String| {
        CalibrateError::Compared(format!(
            "compared = \"mu_bar\": the rolling run at the start values failed: {e}"
        ))
    };
    let model = sc
        .build("calibration start")
        .map_err(|e| failed(e.to_string()))?;
    let r =
        rolling(&model, &sc.contact, &sc.solver, duration).map_err(|e| failed(e.to_string()))?;
    Ok(r.passages)
}

/// The objective of a calibration of `scenario` on `m`.
pub(super) fn objective(
    scenario: &Scenario,
    m: &Measurement,
    o: &CalibrationOptions,
) -> Result<Setup, CalibrateError> {
    let cutoff_hz = scenario.measurement.as_ref().and_then(|s| s.cutoff_hz);
    let need = (10 * o.parameters.len()).max(20);
    if m.t.len() < need {
        return Err(CalibrateError::TooShort {
            samples: m.t.len(),
            need,
            parameters: o.parameters.len(),
            window: String::new(),
        });
    }
    let an = m.analyze(&AnalysisOptions {
        cutoff_hz,
        contact_area: scenario.sub_block.contact_area,
        print_area: scenario.sub_block.print_area,
    })?;
    let compared = o.compared_for(scenario);
    let w = window(m, o, compared);
    let (mut base, drive) = scenario.with_measured_drive(m, an.filtered.as_ref())?;
    let d = &target_series(&an, m, &base, o)?;
    if base.solver.method != Method::Rk4 {
        base.solver = base.solver.with_tolerances(o.rtol, o.atol);
    }
    let (s, passages, duration, comparison) = match compared {
        Compared::ForceCoefficient => {
            let mut s = sample_points(m, d, w, o.weighting);
            let fs = 1.0 / crate::measure::median_step(&m.t);
            let comparison = o
                .bandwidth_hz
                .and_then(|fc| Comparison::new(s.times.len(), fs, fc));
            compared_samples(&mut s, comparison.as_ref());
            check_count(&s, o)?;
            let end = *s.times.last().expect("checked: enough samples");
            (s, Vec::new(), end, comparison)
        }
        Compared::MuBar => {
            let all = start_passages(&base, o, w[1])?;
            let (mut s, revs) = passage_points(m, d, w, o.weighting, &all);
            compared_samples(&mut s, None);
            check_count(&s, o)?;
            let end = all
                .iter()
                .filter(|p| revs.contains(&p.index))
                .map(|p| p.start + p.duration)
                .fold(0.0, f64::max);
            (s, revs, end, None)
        }
    };
    base.run.duration = duration;
    let mut obj = Objective::new(
        base,
        o.parameters.clone(),
        compared,
        passages,
        s.times.clone(),
        s.target.clone(),
        comparison,
        s.compared_weights.clone(),
        o.fd_step,
    );
    obj.jacobian = o.jacobian;
    Ok(Setup {
        obj,
        samples: s,
        cutoff_hz,
        analysis: an,
        drive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn passage(index: usize, start: f64, duration: f64) -> Passage {
        Passage {
            index,
            start,
            duration,
            slip: 0.1,
            drum_speed: 10.0,
            tire_speed: 11.0,
            mean_load: 100.0,
            height: 0.04,
            mu_bar: 0.2,
            slip_angle: 0.0,
            mu_bar_y: 0.0,
            aligning_moment: 0.0,
            trail: None,
            peak_coefficient: 0.3,
            sliding_fraction: 0.0,
            heat_per_layer: Vec::new(),
            contact_heat: 0.0,
            energy_residual: 0.0,
            relative_residual: 0.0,
            stats: Default::default(),
        }
    }

    /// Samples every 0.1 s from t = 5 s (model time from the first sample),
    /// μ_x = k at sample k, F_z = 1000 + 100 k \[N\]. A passage with samples
    /// in its contact time takes their mean; one between two samples takes
    /// the sample nearest its midpoint, the earlier or the later one; one
    /// that leaves the window is not compared.
    #[test]
    fn a_passage_is_the_mean_of_its_samples_or_the_sample_nearest_its_midpoint() {
        let n = 11;
        // only the times of the measurement count; the rest comes with `d`
        let m = Measurement {
            source: "passages.csv".into(),
            t: (0..n).map(|k| 5.0 + 0.1 * k as f64).collect(),
            ..crate::measure::steady_drum_test(n)
        };
        let d = Derived {
            wheel_load: (0..n).map(|k| 1000.0 + 100.0 * k as f64).collect(),
            force_coefficient: (0..n).map(|k| k as f64).collect(),
            slip: (0..n).map(|k| 0.01 * k as f64).collect(),
            ..Derived::default()
        };
        let passages = [
            // [0.12, 0.17]: no sample; midpoint 0.145, 0.045 from sample 1
            passage(3, 0.12, 0.05),
            // [0.34, 0.38]: no sample; midpoint 0.36, 0.04 from sample 4
            passage(4, 0.34, 0.04),
            // [0.45, 0.75]: samples 5, 6, 7
            passage(5, 0.45, 0.3),
            // [0.95, 1.05]: past the window's end (1 s)
            passage(6, 0.95, 0.1),
        ];
        let (s, revs) = passage_points(&m, &d, [0.0, 1.0], Weighting::Load, &passages);
        assert_eq!(revs, vec![3, 4, 5]);
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
        };
        assert!(close(&s.times, &[0.145, 0.36, 0.6]), "{:?}", s.times);
        assert!(close(&s.target, &[1.0, 4.0, 6.0]), "{:?}", s.target);
        assert!(close(&s.slip, &[0.01, 0.04, 0.06]), "{:?}", s.slip);
        // F_z of those samples over the mean F_z of all, 1500 N
        let w = [1100.0 / 1500.0, 1400.0 / 1500.0, 1600.0 / 1500.0];
        assert!(close(&s.weights, &w), "{:?}", s.weights);
        let (u, _) = passage_points(&m, &d, [0.0, 1.0], Weighting::Uniform, &passages);
        assert_eq!(u.weights, vec![1.0; 3]);
        // a passage after the last sample (a window past it) takes the last
        let late = [passage(7, 1.05, 0.05)];
        let (s, revs) = passage_points(&m, &d, [0.0, 1.2], Weighting::Uniform, &late);
        assert_eq!((s.target, revs), (vec![10.0], vec![7]));
    }
}
