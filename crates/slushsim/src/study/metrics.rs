//! Per-run scalar metrics of a study: the one place they are computed. The
//! peak is the run's own (the extreme of |F_T/F_n| with its sign, located on
//! the solution's dense output, not on the samples), so a study's peaks do
//! not depend on its output interval.
//! The run keeps no time series: [`MetricsObserver`] holds a handful of
//! numbers, so a study's memory does not grow with the output interval.
//!
//! Hook for the modes beyond the paper (rolling contact, docs/model.md §17; melt
//! water, docs/model.md §16): their scalars are appended to [`metric_names`] and,
//! in the same order, to the values in [`metrics`].

use std::time::Instant;

use crate::model::Model;
use crate::run::{Observer, ObserverError, Recorder, RunError, RunResult, Sample, run};
use crate::scenario::Scenario;

/// The metrics that describe the integration, not the physics: the energy
/// budget's residual (integration error), the step counts and the wall
/// time. Their variation over a design is numerical noise, so their Sobol'
/// indices do not rank the parameters ([`crate::study::analysis::precision_warning`]
/// leaves them out).
pub const SOLVER_METRICS: [&str; 6] = [
    "energy_residual",
    "relative_energy_residual",
    "steps",
    "rejected_steps",
    "rhs_evals",
    "wall_s",
];

/// Metric columns of runs.csv for heat columns of `layers` layers, with the unit of each.
pub fn metric_names(layers: usize) -> Vec<(String, &'static str)> {
    let mut m: Vec<(String, &'static str)> = vec![
        ("peak_force_coefficient".into(), "-"),
        ("peak_time".into(), "s"),
        ("peak_slip".into(), "-"),
        ("final_force_coefficient".into(), "-"),
        ("friction_heat".into(), "J"),
        ("contact_heat".into(), "J"),
    ];
    m.extend((1..=layers).map(|i| (format!("heat_layer_{i}"), "J")));
    m.extend([
        ("energy_residual".into(), "J"),
        ("relative_energy_residual".into(), "-"),
        ("steps".into(), "-"),
        ("rejected_steps".into(), "-"),
        ("rhs_evals".into(), "-"),
        ("wall_s".into(), "s"),
    ]);
    m
}

/// The last F_T/F_n of the output samples (the run itself finds the peak).
#[derive(Debug, Clone)]
pub struct MetricsObserver {
    last: f64,
    /// Also record everything (for runs whose outputs are kept).
    pub recorder: Option<Recorder>,
}

impl MetricsObserver {
    /// An observer that also records every sample when `record`.
    pub fn new(record: bool) -> Self {
        MetricsObserver {
            last: f64::NAN,
            recorder: record.then(Recorder::default),
        }
    }
}

impl Observer for MetricsObserver {
    fn on_start(&mut self, model: &Model, samples: usize) {
        if let Some(r) = &mut self.recorder {
            r.on_start(model, samples);
        }
    }
    fn on_sample(&mut self, model: &Model, s: &Sample) -> Result<(), ObserverError> {
        self.last = s.obs.contact.force / s.obs.inputs.load;
        match &mut self.recorder {
            Some(r) => r.on_sample(model, s),
            None => Ok(()),
        }
    }
    /// The metrics hold no melting column: without a recorder the run skips
    /// the one-way melting (the same rows to the bit, an eighth less work).
    fn wants_melting(&self) -> bool {
        self.recorder.is_some()
    }
}

/// What one run of a study gives.
#[derive(Debug, Clone)]
pub struct RunMetrics {
    /// In the order of [`metric_names`]; NaN where a column does not apply
    /// (heat of a layer a run does not have).
    pub values: Vec<f64>,
    /// The run's result.
    pub result: RunResult,
    /// The full record, when asked for.
    pub recorder: Option<Recorder>,
}

/// Runs `scenario` (already built into `model`) and computes its metrics,
/// with heat columns for `layers` layers. `started` is when the run's work
/// began (scenario set-up included) for the wall-time column.
pub fn metrics(
    scenario: &Scenario,
    model: &Model,
    layers: usize,
    record: bool,
    started: Instant,
) -> Result<RunMetrics, RunError> {
    let mut obs = MetricsObserver::new(record);
    let res = run(model, &scenario.run, &scenario.solver, &mut obs)?;
    let b = &res.budget;
    let mut v = vec![
        res.peak.force_coefficient,
        res.peak.t,
        res.peak.slip,
        obs.last,
        b.friction_heat,
        b.contact_heat,
    ];
    v.extend((0..layers).map(|i| res.heat_per_layer.get(i).copied().unwrap_or(f64::NAN)));
    v.extend([
        b.residual,
        b.relative_residual,
        res.stats.steps as f64,
        res.stats.rejected_steps as f64,
        res.stats.rhs_evals as f64,
        started.elapsed().as_secs_f64(),
    ]);
    Ok(RunMetrics {
        values: v,
        result: res,
        recorder: obs.recorder,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_match_the_recorded_run() {
        let mut sc = Scenario::default();
        sc.run.duration = 2.0;
        sc.run.output_interval = 0.01;
        let model = sc.build("t").unwrap();
        let m = metrics(&sc, &model, 9, true, Instant::now()).unwrap();
        let names = metric_names(9);
        assert_eq!(m.values.len(), names.len());
        let rec = m.recorder.as_ref().unwrap();
        let p = rec.peak_index();
        let get = |n: &str| m.values[names.iter().position(|x| x.0 == n).unwrap()];
        // the run's peak, located on the dense output: at least the largest
        // sample, within one output interval of it
        assert_eq!(
            get("peak_force_coefficient"),
            m.result.peak.force_coefficient
        );
        assert_eq!(get("peak_time"), m.result.peak.t);
        assert_eq!(get("peak_slip"), m.result.peak.slip);
        assert!(get("peak_force_coefficient").abs() >= rec.force_coefficient[p].abs());
        assert!((get("peak_time") - rec.t[p]).abs() <= 0.01);
        assert_eq!(
            get("final_force_coefficient"),
            *rec.force_coefficient.last().unwrap()
        );
        assert_eq!(get("heat_layer_9"), m.result.heat_per_layer[8]);
        assert_eq!(get("friction_heat"), m.result.budget.friction_heat);
        assert!(get("friction_heat") > 0.0 && get("wall_s") > 0.0);
    }
}
