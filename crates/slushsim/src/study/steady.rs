//! What a study's design point runs ([`Runner`]): the continuous run of the
//! paper and its metrics ([`super::metrics()`], the default), or steady rolling
//! (docs/model.md §19): the point's scenario held at its constant wheel load
//! `drive.wheel_load`, slip `drive.slip` and slip angle `drive.slip_angle`
//! on the rolling contact until the passage means are steady
//! ([`crate::rolling::steady_state`]). The virtual tire test
//! ([`crate::tiretest`]) runs its conditions as such points, so they are
//! parallel, restartable and shardable like any study's.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::model::SignalSpec;
use crate::rolling::{SteadyCondition, SteadyError, SteadyOptions, steady_state};
use crate::scenario::Scenario;

/// What every point of a study runs.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Runner {
    /// The continuous run (the paper's contact) and [`super::metrics()`] (default).
    #[default]
    Continuous,
    /// Steady rolling at the point's constant drive, with these steadiness options.
    Steady(SteadyOptions),
}

/// The metric columns of a steady point, with their units.
pub fn steady_metric_names() -> Vec<(String, &'static str)> {
    [
        ("mu_bar_x", "-"),
        ("mu_bar_y", "-"),
        ("aligning_moment", "m"),
        ("trail", "m"),
        ("passages", "-"),
        ("steady", "-"),
        ("change", "-"),
        ("contact_length", "m"),
        ("steps", "-"),
        ("rejected_steps", "-"),
        ("rhs_evals", "-"),
        ("wall_s", "s"),
    ]
    .into_iter()
    .map(|(n, u)| (n.to_string(), u))
    .collect()
}

/// The constant value of a drive signal named `key`, if it is one.
fn constant(spec: &Option<SignalSpec>, key: &str) -> Result<f64, (&'static str, String)> {
    match spec {
        Some(SignalSpec::Constant { value }) => Ok(*value),
        _ => Err((
            "invalid",
            format!("a steady point needs a constant {key} (kind = \"constant\")"),
        )),
    }
}

/// Runs the steady point of scenario `sc`: the values in the order of
/// [`steady_metric_names`] (`steady` 1 or 0, the trail NaN where μ̄_y = 0),
/// or the error's kind and message.
pub(crate) fn steady_point(
    sc: &Scenario,
    opts: &SteadyOptions,
    started: Instant,
) -> Result<Vec<f64>, (&'static str, String)> {
    let cond = SteadyCondition {
        wheel_load: constant(&sc.drive.wheel_load, "drive.wheel_load")?,
        slip: constant(&sc.drive.slip, "drive.slip")?,
        slip_angle: constant(&sc.drive.slip_angle, "drive.slip_angle")?,
    };
    let r = steady_state(sc, &cond, opts).map_err(|e| {
        let kind = match &e {
            SteadyError::Rolling(crate::rolling::RollingError::Solver { .. }) => "solver",
            _ => "invalid",
        };
        (kind, e.to_string())
    })?;
    Ok(vec![
        r.mu_bar_x,
        r.mu_bar_y,
        r.aligning_moment,
        r.trail.unwrap_or(f64::NAN),
        r.passages as f64,
        if r.steady { 1.0 } else { 0.0 },
        r.change,
        r.contact_length,
        r.stats.steps as f64,
        r.stats.rejected_steps as f64,
        r.stats.rhs_evals as f64,
        started.elapsed().as_secs_f64(),
    ])
}
