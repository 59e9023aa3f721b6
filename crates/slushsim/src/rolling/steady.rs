//! Steady rolling at one operating point: the entry point of a virtual tire
//! test (docs/model.md §19; steady rolling: docs/model.md §18).
//!
//! [`steady_state`] holds the wheel load F_z, the longitudinal slip κ and the
//! slip angle α constant, runs the rolling contact of a scenario passage by
//! passage (every revolution, from t = 0), and stops at the first passage
//! whose means changed from the passage before by less than the tolerance:
//!
//! ```text
//! change_k = max(|μ̄_x,k − μ̄_x,k−1|, |μ̄_y,k − μ̄_y,k−1|, |M̄_z,k − M̄_z,k−1| / L_c)
//! ```
//!
//! A passage starts from the entry state of docs/model.md §17, so it
//! remembers nothing of the one before; what changes from passage to passage
//! is the column of the scenario's height profile at t_k. With a constant
//! height (`column.height_final = column.height_initial`) the second passage
//! is already steady; with the reference profile (40 → 20 mm over the run)
//! the means drift with the height and the result says it did not settle.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{Passage, RollingError, schedule, summarise};
use crate::model::{ContactMode, ParamError, SignalSpec};
use crate::scenario::{Scenario, ScenarioError};
use crate::solver::Stats;

/// The operating point.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct SteadyCondition {
    /// Wheel load F_z \[N\], > 0 (the sub-block carries F_z·A/A_print).
    pub wheel_load: f64,
    /// Longitudinal slip κ [-], > −1: `V_T = V_dr cos α (1 + κ)`.
    pub slip: f64,
    /// Slip angle α \[deg\], within −90 .. 90 (ISO 8855).
    pub slip_angle: f64,
}

/// When the passage means count as steady.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SteadyOptions {
    /// Largest change of μ̄_x, μ̄_y and M̄_z/L_c from one passage to the next
    /// that counts as steady [-] (default: 1e-4, ten times the rolling
    /// tolerance's error in μ̄).
    pub tolerance: f64,
    /// Fewest passages [-] (default: 2, the fewest that show a change).
    pub min_passages: usize,
    /// Most passages before giving up [-] (default: 50).
    pub max_passages: usize,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        SteadyOptions {
            tolerance: 1e-4,
            min_passages: 2,
            max_passages: 50,
        }
    }
}

/// The steady passage means.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SteadyResult {
    /// The operating point as run.
    pub condition: SteadyCondition,
    /// μ̄_x of the last passage [-] (F_x/F_z of the tire, ISO 8855).
    pub mu_bar_x: f64,
    /// μ̄_y of the last passage [-] (F_y/F_z).
    pub mu_bar_y: f64,
    /// M̄_z of the last passage \[m\] (M_z/F_z about the patch centre).
    pub aligning_moment: f64,
    /// Pneumatic trail −M̄_z/μ̄_y \[m\] (`None` where μ̄_y = 0).
    pub trail: Option<f64>,
    /// Passages simulated [-].
    pub passages: usize,
    /// Whether the last change was within the tolerance.
    pub steady: bool,
    /// The last change [-] (infinite after a single passage).
    pub change: f64,
    /// Contact length L_c \[m\].
    pub contact_length: f64,
    /// The last passage, in full.
    pub last: Passage,
    /// Solver work over all passages.
    pub stats: Stats,
}

/// Why a steady rolling run failed.
#[derive(Debug, Error)]
pub enum SteadyError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The rolling run failed.
    #[error(transparent)]
    Rolling(#[from] RollingError),
    /// A condition or option is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
}

impl SteadyCondition {
    fn validate(&self) -> Result<(), ParamError> {
        if !(self.wheel_load.is_finite() && self.wheel_load > 0.0) {
            return Err(ParamError::new(
                "wheel_load",
                self.wheel_load,
                "must be a finite load > 0 (N)",
            ));
        }
        if !(self.slip.is_finite() && self.slip > -1.0) {
            return Err(ParamError::new(
                "slip",
                self.slip,
                "must be a finite slip > -1 (-): the tire must roll forward",
            ));
        }
        if self.slip_angle.is_nan() || self.slip_angle.abs() >= 90.0 {
            return Err(ParamError::new(
                "slip_angle",
                self.slip_angle,
                "must lie within -90 .. 90 (deg)",
            ));
        }
        Ok(())
    }
}

impl SteadyOptions {
    fn validate(&self) -> Result<(), ParamError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(ParamError::new(
                "tolerance",
                self.tolerance,
                "must be a finite number > 0 (-)",
            ));
        }
        if self.min_passages < 1 || self.max_passages < self.min_passages {
            return Err(ParamError::new(
                "max_passages",
                self.max_passages,
                format!("must be >= min_passages = {} >= 1", self.min_passages),
            ));
        }
        Ok(())
    }
}

/// Runs the rolling contact of `sc` at the constant operating point `cond`
/// until the passage means are steady (see the module docs). The
/// scenario's drive signals, `[measurement]`, `contact.mode` and
/// `contact.every` are replaced (constant drive, rolling, every passage);
/// everything else (slush, block, friction law, height profile, contact
/// length, load distribution, solver) is the scenario's.
///
/// # Example
/// ```
/// use slushsim::rolling::{steady_state, SteadyCondition, SteadyOptions};
/// use slushsim::scenario::Scenario;
/// let mut sc = Scenario::default();
/// sc.column.height_final = sc.column.height_initial; // a steady slush
/// let cond = SteadyCondition { wheel_load: 4000.0, slip: 0.05, slip_angle: 4.0 };
/// let r = steady_state(&sc, &cond, &SteadyOptions::default()).unwrap();
/// assert!(r.steady && r.passages == 2);
/// assert!(r.mu_bar_x > 0.0 && r.mu_bar_y < 0.0); // traction, α > 0 (ISO 8855)
/// ```
pub fn steady_state(
    sc: &Scenario,
    cond: &SteadyCondition,
    opts: &SteadyOptions,
) -> Result<SteadyResult, SteadyError> {
    cond.validate()?;
    opts.validate()?;
    let mut s = sc.clone();
    s.measurement = None;
    s.contact.mode = ContactMode::Rolling;
    s.contact.every = 1;
    let d = &mut s.drive;
    d.wheel_load = Some(SignalSpec::constant(cond.wheel_load));
    d.sub_block_load = None;
    d.slip = Some(SignalSpec::constant(cond.slip));
    d.tire_speed = None;
    d.slip_angle = Some(SignalSpec::constant(cond.slip_angle));
    let base = s.build("steady rolling")?;
    super::validate(&base, &s.contact).map_err(RollingError::from)?;
    s.solver.validate()?;
    // unset tolerances take the rolling contact's defaults, as a rolling run's
    let solver = super::solver_options(&s.solver);
    let revs = schedule(&base, &s.contact, s.run.duration)?;
    let contact_length = s.contact.contact_length(s.sub_block.print_area);
    let mut model = base.clone();
    let mut stats = Stats::default();
    let mut last: Option<Passage> = None;
    let (mut change, mut count) = (f64::INFINITY, 0);
    for rev in revs.iter().take(opts.max_passages) {
        model.set_passage(Some(rev.window));
        let (out, _) = super::passage::simulate(&model, &solver, None).map_err(|source| {
            RollingError::Solver {
                index: rev.index,
                t: rev.window.start,
                source,
            }
        })?;
        super::add(&mut stats, &out.stats);
        let p = summarise(&base, rev, &out);
        count += 1;
        if let Some(q) = &last {
            change = (p.mu_bar - q.mu_bar)
                .abs()
                .max((p.mu_bar_y - q.mu_bar_y).abs())
                .max((p.aligning_moment - q.aligning_moment).abs() / contact_length);
        }
        last = Some(p);
        if count >= opts.min_passages && change <= opts.tolerance {
            break;
        }
    }
    let last = last.expect("schedule gives at least one passage");
    Ok(SteadyResult {
        condition: *cond,
        mu_bar_x: last.mu_bar,
        mu_bar_y: last.mu_bar_y,
        aligning_moment: last.aligning_moment,
        trail: last.trail,
        passages: count,
        steady: count >= opts.min_passages && change <= opts.tolerance,
        change,
        contact_length,
        last,
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steady_slush() -> Scenario {
        let mut sc = Scenario::default();
        sc.column.height_final = sc.column.height_initial;
        sc
    }

    /// A constant slush gives the same passage every revolution: steady at
    /// the second, and the means are those of a rolling run's first passage
    /// at that operating point.
    #[test]
    fn a_constant_slush_is_steady_at_the_second_passage_and_matches_a_rolling_run() {
        let sc = steady_slush();
        let cond = SteadyCondition {
            wheel_load: 4000.0,
            slip: 0.05,
            slip_angle: 4.0,
        };
        let r = steady_state(&sc, &cond, &SteadyOptions::default()).unwrap();
        assert!(r.steady && r.passages == 2, "{r:?}");
        // the same passage a revolution later: equal to the integration
        // error (the step control sees the absolute time)
        assert!(r.change < 1e-5, "{}", r.change);
        // the same operating point as a rolling run's first passage
        let mut s = sc.clone();
        s.contact.mode = ContactMode::Rolling;
        s.drive.slip = Some(SignalSpec::constant(0.05));
        s.drive.slip_angle = Some(SignalSpec::constant(4.0));
        s.run.duration = 0.2;
        let rr = crate::rolling::from_scenario(&s, "x").unwrap();
        let p = &rr.passages[0];
        // (to the integration error: the result is the second passage's)
        assert!((p.mu_bar - r.mu_bar_x).abs() < 1e-5);
        assert!((p.mu_bar_y - r.mu_bar_y).abs() < 1e-5);
        assert!((p.aligning_moment - r.aligning_moment).abs() < 1e-7);
        // the trail is the ratio of the impulses, M̄_z and μ̄_y each that
        // impulse over the passage: the same quotient up to rounding
        let trail = -r.aligning_moment / r.mu_bar_y;
        assert!(
            (r.trail.unwrap() - trail).abs() <= 1e-12 * trail.abs(),
            "{r:?}"
        );
    }

    /// The reference's falling height changes every passage by more than a
    /// tight tolerance: the result says it did not settle.
    #[test]
    fn a_drifting_slush_is_reported_as_not_steady() {
        let opts = SteadyOptions {
            tolerance: 1e-7,
            max_passages: 4,
            ..SteadyOptions::default()
        };
        let cond = SteadyCondition {
            wheel_load: 4000.0,
            slip: 0.1,
            slip_angle: 0.0,
        };
        let r = steady_state(&Scenario::default(), &cond, &opts).unwrap();
        assert!(!r.steady && r.passages == 4 && r.change > 1e-7, "{r:?}");
        assert_eq!((r.mu_bar_y, r.aligning_moment, r.trail), (0.0, 0.0, None));
    }

    #[test]
    fn bad_conditions_and_options_are_named() {
        let sc = steady_slush();
        let ok = SteadyCondition {
            wheel_load: 4000.0,
            slip: 0.0,
            slip_angle: 1.0,
        };
        for (c, key) in [
            (
                SteadyCondition {
                    wheel_load: 0.0,
                    ..ok
                },
                "wheel_load",
            ),
            (SteadyCondition { slip: -1.0, ..ok }, "slip"),
            (
                SteadyCondition {
                    slip_angle: f64::NAN,
                    ..ok
                },
                "slip_angle",
            ),
        ] {
            let e = steady_state(&sc, &c, &SteadyOptions::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("`{key}`")), "{e}");
        }
        let o = SteadyOptions {
            min_passages: 5,
            max_passages: 3,
            ..SteadyOptions::default()
        };
        let e = steady_state(&sc, &ok, &o).unwrap_err().to_string();
        assert!(
            e.contains("max_passages") && e.contains("min_passages = 5"),
            "{e}"
        );
    }
}
