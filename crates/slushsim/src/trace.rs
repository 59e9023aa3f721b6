//! A lean integration for fitting: the force coefficient `F_T/F_n` at given
//! times and nothing else (no heat, budget or claims quadratures, which
//! [`crate::run::run`] integrates on every step), with the run's accepted
//! step sequence so that a run at nearby parameters can replay it.
//!
//! Why a replay: a finite-difference derivative of an adaptive run's output
//! mixes the parameter's effect with the change of the step sequence (the
//! error controller places other steps at the perturbed parameters), an
//! error of the order of the tolerance divided by the difference step that
//! jitters from parameter to parameter. Replaying the nominal run's steps
//! makes the perturbed run the same discretisation of the equations, a
//! smooth function of the parameters, so the difference is the derivative
//! of one discrete map (docs/decisions.md, "Calibration").

use thiserror::Error;

use crate::model::Model;
use crate::run::Stops;
use crate::solver::{SolverError, SolverOptions, Stats, make_stepper};

/// How the trace steps.
#[derive(Debug, Clone, Copy)]
pub enum Steps<'a> {
    /// With error control (ending steps at the drive's breakpoints).
    Adaptive,
    /// Exactly the given accepted step ends \[s\] of another trace (see
    /// [`Trace::steps`]), without error control.
    Replay(&'a [f64]),
}

/// The force coefficient at the requested times, and how it was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// `F_T/F_n` [-] at each requested time.
    pub values: Vec<f64>,
    /// Ends of the accepted steps \[s\], in order (the last one is the last
    /// requested time).
    pub steps: Vec<f64>,
    /// Work of the integrator.
    pub stats: Stats,
}

/// Why a trace failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TraceError {
    /// The integrator failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// F_T/F_n is NaN or infinite at a requested time.
    #[error("F_T/F_n is not finite at t = {t} s")]
    NotFinite {
        /// The time \[s\].
        t: f64,
    },
    /// The requested times are not finite, ≥ 0 and increasing.
    #[error("the requested times must be finite, >= 0 and increasing (time {index} is {t} s)")]
    Times {
        /// Index of the first bad time.
        index: usize,
        /// The time \[s\].
        t: f64,
    },
}

/// Integrates `model` from 0 to the last of `times` (increasing, ≥ 0) and
/// returns `F_T/F_n` at every one of them.
///
/// # Example
/// ```
/// use slushsim::model::{Model, ModelParams};
/// use slushsim::solver::SolverOptions;
/// use slushsim::trace::{force_coefficient, Steps};
/// let model = Model::new(ModelParams::default(), 1.0).unwrap();
/// let times = [0.0, 0.5, 1.0];
/// let a = force_coefficient(&model, &SolverOptions::default(), &times, Steps::Adaptive).unwrap();
/// // the same discretisation replayed gives the same numbers
/// let b = force_coefficient(&model, &SolverOptions::default(), &times, Steps::Replay(&a.steps)).unwrap();
/// assert!((a.values[2] - b.values[2]).abs() < 1e-9);
/// ```
pub fn force_coefficient(
    model: &Model,
    solver: &SolverOptions,
    times: &[f64],
    steps: Steps<'_>,
) -> Result<Trace, TraceError> {
    for (index, &t) in times.iter().enumerate() {
        if !(t.is_finite() && t >= 0.0) || (index > 0 && t < times[index - 1]) {
            return Err(TraceError::Times { index, t });
        }
    }
    let mut values = Vec::with_capacity(times.len());
    let mut taken = Vec::new();
    let Some(&t_end) = times.last() else {
        return Ok(Trace {
            values,
            steps: taken,
            stats: Stats::default(),
        });
    };
    let y0 = model.initial_state();
    let mut y = y0.clone();
    let mut next = 0;
    let sample = |t: f64, y: &[f64], values: &mut Vec<f64>| {
        let mu = model.force_coefficient_at(t, y);
        if mu.is_finite() {
            values.push(mu);
            Ok(())
        } else {
            Err(TraceError::NotFinite { t })
        }
    };
    while next < times.len() && times[next] <= 0.0 {
        sample(times[next], &y0, &mut values)?;
        next += 1;
    }
    let mut stepper = make_stepper(solver, model, 0.0, &y0);
    let mut stops = Stops::new(model, solver, t_end);
    let replay: &[f64] = match steps {
        Steps::Replay(s) => s,
        Steps::Adaptive => &[],
    };
    let mut r = 0;
    while stepper.t() < t_end {
        while r < replay.len() && replay[r] <= stepper.t() {
            r += 1;
        }
        match replay.get(r) {
            // a replay ends at the last requested time; past it, or past
            // the replayed sequence, the trace goes on adaptively
            Some(&t_next) if t_next <= t_end => stepper.step_exact(model, t_next)?,
            _ => stepper.step(model, stops.next(stepper.t()))?,
        }
        let t = stepper.t();
        taken.push(t);
        while next < times.len() && times[next] <= t {
            stepper.dense(times[next], &mut y);
            sample(times[next], &y, &mut values)?;
            next += 1;
        }
    }
    Ok(Trace {
        values,
        steps: taken,
        stats: stepper.stats(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelParams;
    use crate::run::{Recorder, RunOptions, run};

    /// The trace gives the run's F_T/F_n at the output times (the same
    /// integrator, the same steps, the same dense output), and a replay of
    /// its steps reproduces it to rounding.
    #[test]
    fn the_trace_is_the_runs_force_coefficient_and_replays_itself() {
        let opts = RunOptions {
            duration: 2.0,
            output_interval: 0.01,
        };
        let model = Model::new(ModelParams::default(), opts.duration).unwrap();
        let solver = SolverOptions::default();
        let mut rec = Recorder::default();
        let res = run(&model, &opts, &solver, &mut rec).unwrap();
        let times = opts.sample_times();
        let a = force_coefficient(&model, &solver, &times, Steps::Adaptive).unwrap();
        assert_eq!(a.stats.steps, res.stats.steps);
        assert_eq!(a.steps.len() as u64, res.stats.steps);
        assert_eq!(a.values, rec.force_coefficient);
        let b = force_coefficient(&model, &solver, &times, Steps::Replay(&a.steps)).unwrap();
        assert_eq!(b.stats.rejected_steps, 0);
        assert_eq!(b.steps.len(), a.steps.len());
        // the same steps to rounding (a replayed step is t_next − t, which
        // may differ from the adaptive step in its last bit): within 1e-9
        let worst = (0..times.len())
            .map(|k| (a.values[k] - b.values[k]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
    }

    /// Times that are not increasing are refused by index.
    #[test]
    fn bad_times_are_refused() {
        let model = Model::new(ModelParams::default(), 1.0).unwrap();
        let e = force_coefficient(
            &model,
            &SolverOptions::default(),
            &[0.0, 0.5, 0.4],
            Steps::Adaptive,
        )
        .unwrap_err();
        assert_eq!(e, TraceError::Times { index: 2, t: 0.4 });
    }
}
