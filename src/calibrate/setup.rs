//! From a scenario, a measurement and the options to the objective: the
//! compared samples (window, target, weights) and the driven scenario.

use std::sync::atomic::AtomicUsize;

use super::objective::Objective;
use super::{CalibrateError, CalibrationOptions, SETTLING_TIME, Target, Weighting};
use crate::measure::{AnalysisOptions, Measurement, median_step};
use crate::run::RunOptions;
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
}

fn samples(
    m: &Measurement,
    an: &crate::measure::Analysis,
    o: &CalibrationOptions,
) -> Result<Samples, CalibrateError> {
    let d = match o.target {
        Target::Raw => &an.raw,
        Target::Filtered => an.filtered.as_ref().ok_or_else(|| CalibrateError::Option {
            key: "target",
            value: "filtered".into(),
            why: "needs a low-pass cut-off ([measurement] cutoff_hz or --cutoff)".into(),
        })?,
    };
    let t0 = m.t[0];
    let t_last = m.t[m.t.len() - 1] - t0;
    let [a, b] = o
        .window
        .unwrap_or([SETTLING_TIME.min(0.5 * t_last), t_last]);
    let fz_mean = d.wheel_load.iter().sum::<f64>() / d.wheel_load.len() as f64;
    let mut s = Samples {
        times: Vec::new(),
        target: Vec::new(),
        weights: Vec::new(),
        slip: Vec::new(),
        window: [a, b.min(t_last)],
    };
    for k in 0..m.t.len() {
        let t = m.t[k] - t0;
        if t < a || t > b {
            continue;
        }
        s.times.push(t);
        s.target.push(d.force_coefficient[k]);
        s.slip.push(d.slip[k]);
        s.weights.push(match o.weighting {
            Weighting::Uniform => 1.0,
            Weighting::Load => d.wheel_load[k] / fz_mean,
        });
    }
    let p = o.parameters.len();
    let need = (10 * p).max(20);
    if s.times.len() < need {
        return Err(CalibrateError::TooShort {
            samples: s.times.len(),
            need,
            parameters: p,
            window: o
                .window
                .map(|[a, b]| format!(" in the window [{a}, {b}] s"))
                .unwrap_or_default(),
        });
    }
    Ok(s)
}

/// The objective of a calibration of `scenario` on `m`.
pub(super) fn objective(
    scenario: &Scenario,
    m: &Measurement,
    o: &CalibrationOptions,
) -> Result<(Objective, Samples, Option<f64>), CalibrateError> {
    let cutoff_hz = scenario.measurement.as_ref().and_then(|s| s.cutoff_hz);
    if m.t.len() < 2 {
        return Err(CalibrateError::TooShort {
            samples: m.t.len(),
            need: (10 * o.parameters.len()).max(20),
            parameters: o.parameters.len(),
            window: String::new(),
        });
    }
    let an = m.analyze(&AnalysisOptions {
        cutoff_hz,
        contact_area: scenario.sub_block.contact_area,
        print_area: scenario.sub_block.print_area,
    })?;
    let s = samples(m, &an, o)?;
    let mut base = scenario.with_measured_drive(m, an.filtered.as_ref());
    if base.solver.method != Method::Rk4 {
        base.solver.rtol = o.rtol;
        base.solver.atol = o.atol;
    }
    let run_opts = RunOptions {
        duration: *s.times.last().expect("checked: enough samples"),
        output_interval: median_step(&m.t),
    };
    let obj = Objective {
        base,
        params: o.parameters.clone(),
        times: s.times.clone(),
        target: s.target.clone(),
        weights: s.weights.clone(),
        run_opts,
        fd_step: o.fd_step,
        evaluations: AtomicUsize::new(0),
        failures: AtomicUsize::new(0),
    };
    Ok((obj, s, cutoff_hz))
}
