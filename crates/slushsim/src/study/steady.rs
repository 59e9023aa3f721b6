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

#[cfg(test)]
mod tests {
    use super::*;

    /// A steady point's values are the steady rolling result's, each under
    /// its own name and unit (steady_state run independently here); a
    /// drive that is not constant is an invalid point naming the key.
    #[test]
    fn a_steady_points_values_are_the_steady_results_under_their_names() {
        let mut sc = Scenario::default();
        sc.column.height_final = sc.column.height_initial;
        sc.drive.wheel_load = Some(SignalSpec::constant(4000.0));
        sc.drive.slip = Some(SignalSpec::constant(0.05));
        sc.drive.slip_angle = Some(SignalSpec::constant(4.0));
        let opts = SteadyOptions::default();
        let values = steady_point(&sc, &opts, Instant::now()).unwrap();
        let cond = SteadyCondition {
            wheel_load: 4000.0,
            slip: 0.05,
            slip_angle: 4.0,
        };
        let r = steady_state(&sc, &cond, &opts).unwrap();
        let names = steady_metric_names();
        assert_eq!(names.len(), values.len());
        let by_name: std::collections::BTreeMap<&str, (f64, &str)> = names
            .iter()
            .zip(&values)
            .map(|((n, u), v)| (n.as_str(), (*v, *u)))
            .collect();
        assert_eq!(by_name.len(), names.len(), "names are unique: {names:?}");
        let expect = [
            ("mu_bar_x", r.mu_bar_x, "-"),
            ("mu_bar_y", r.mu_bar_y, "-"),
            ("aligning_moment", r.aligning_moment, "m"),
            ("trail", r.trail.unwrap(), "m"),
            ("passages", r.passages as f64, "-"),
            ("steady", 1.0, "-"),
            ("change", r.change, "-"),
            ("contact_length", r.contact_length, "m"),
            ("steps", r.stats.steps as f64, "-"),
            ("rejected_steps", r.stats.rejected_steps as f64, "-"),
            ("rhs_evals", r.stats.rhs_evals as f64, "-"),
        ];
        for (name, want, unit) in expect {
            let (got, u) = by_name[name];
            assert_eq!((got, u), (want, unit), "{name}");
        }
        assert!(r.steady && r.mu_bar_x > 0.0 && r.mu_bar_y < 0.0, "{r:?}");
        let (wall, unit) = by_name["wall_s"];
        assert!(wall > 0.0 && wall.is_finite() && unit == "s", "{wall}");
        // the reference drive's slip is a ramp
        let mut ramp = sc.clone();
        ramp.drive.slip = Scenario::default().drive.slip;
        let e = steady_point(&ramp, &opts, Instant::now()).unwrap_err();
        assert_eq!(
            e,
            (
                "invalid",
                "a steady point needs a constant drive.slip (kind = \"constant\")".to_string()
            )
        );
    }
}
