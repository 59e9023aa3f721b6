//! The scenario as run: every default that depends on the run made
//! explicit, so that `summary.json`'s record re-runs identically.

use crate::model::{ContactMode, HeightProfile, SignalSpec};
use crate::solver::{DEFAULT_ATOL, DEFAULT_RTOL};

use super::{Scenario, ScenarioError};

/// A ramp without `t_end` ends at the end of the run.
fn resolve_signal(s: &mut SignalSpec, duration: f64) {
    if let SignalSpec::Ramp { t_end, .. } = s
        && t_end.is_none()
    {
        *t_end = Some(duration);
    }
}

impl Scenario {
    /// A copy with every implicit value made explicit: the slip ramp and
    /// the wheel load of the reference when no tire speed or load is given,
    /// ramps' `t_end` (the run duration), the span of a linear height
    /// change, the initial velocities (V_dr(0) and V_T(0)), the lateral
    /// stiffness and damping of the block (k_e and c_e when unset) and the solver
    /// tolerances of the contact mode (rolling: [`crate::rolling::ROLLING_RTOL`]
    /// and [`crate::rolling::ROLLING_ATOL`] unless set). Validates
    /// as [`Scenario::build`] does.
    ///
    /// # Example
    /// ```
    /// use slushsim::scenario::Scenario;
    /// let r = Scenario::default().resolved("reference").unwrap();
    /// assert!(r.drive.slip.is_some() && r.drive.wheel_load.is_some());
    /// assert_eq!(r.column.height_change_time, Some(14.0));
    /// ```
    pub fn resolved(&self, source_name: &str) -> Result<Scenario, ScenarioError> {
        let model = self.build(source_name)?;
        let mut s = self.clone();
        let t = s.run.duration;
        let d = &mut s.drive;
        if d.tire_speed.is_none() && d.slip.is_none() {
            d.slip = Some(SignalSpec::Ramp {
                from: 0.0,
                to: 0.30,
                t_start: 0.0,
                t_end: Some(t),
            });
        }
        if d.wheel_load.is_none() && d.sub_block_load.is_none() {
            d.wheel_load = Some(SignalSpec::constant(4000.0));
        }
        resolve_signal(&mut d.drum_speed, t);
        resolve_signal(&mut d.dynamic_radius, t);
        for s in [
            &mut d.slip,
            &mut d.tire_speed,
            &mut d.wheel_load,
            &mut d.sub_block_load,
            &mut d.slip_angle,
        ]
        .into_iter()
        .flatten()
        {
            resolve_signal(s, t);
        }
        if s.column.height_profile == HeightProfile::Linear && s.column.height_change_time.is_none()
        {
            s.column.height_change_time = Some(t);
        }
        s.solver = match s.contact.mode {
            ContactMode::Continuous => s.solver.with_default_tolerances(DEFAULT_RTOL, DEFAULT_ATOL),
            ContactMode::Rolling => crate::rolling::solver_options(&s.solver),
        };
        let sb = &mut s.sub_block;
        sb.lateral_stiffness = Some(sb.lateral_stiffness());
        sb.lateral_damping = Some(sb.lateral_damping());
        // the speeds of the initial state (V_dr(0), V_T(0)); in the planar
        // model the initial velocities lie along the drum and the wheel
        let inp = model.inputs(0.0);
        let ini = &mut s.initial;
        ini.layer_velocity = Some(ini.layer_velocity.unwrap_or(inp.drum_speed));
        ini.sub_block_velocity = Some(ini.sub_block_velocity.unwrap_or(inp.tire_speed));
        Ok(s)
    }
}

impl Scenario {
    /// Warnings about tables that do not cover the run `[0, run.duration]`
    /// (outside a table its end values are held, which is rarely meant).
    pub(crate) fn coverage_warnings(&self) -> Vec<String> {
        let d = &self.drive;
        let mut tables: Vec<(&str, &[f64])> = Vec::new();
        let signals = [
            ("drive.drum_speed", Some(&d.drum_speed)),
            ("drive.slip", d.slip.as_ref()),
            ("drive.tire_speed", d.tire_speed.as_ref()),
            ("drive.wheel_load", d.wheel_load.as_ref()),
            ("drive.sub_block_load", d.sub_block_load.as_ref()),
            ("drive.dynamic_radius", Some(&d.dynamic_radius)),
            ("drive.slip_angle", d.slip_angle.as_ref()),
        ];
        for (key, s) in signals {
            if let Some(SignalSpec::Table { t, .. }) = s {
                tables.push((key, t));
            }
        }
        if self.column.height_profile == HeightProfile::Table
            && let Some(h) = &self.column.height_table
        {
            tables.push(("column.height_table", &h.t));
        }
        let end = self.run.duration;
        tables
            .into_iter()
            .filter_map(|(key, t)| {
                let (first, last) = (*t.first()?, *t.last()?);
                (first > 0.0 || last < end * (1.0 - 1e-12)).then(|| {
                    format!(
                        "the table {key} covers only t = {first} .. {last} s of the run's 0 .. {end} s; \
                         outside it its end values are held"
                    )
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_that_covers_part_of_the_run_is_reported() {
        let mut s = Scenario::default();
        s.drive.wheel_load = Some(SignalSpec::Table {
            t: vec![0.0, 5.0],
            values: vec![4000.0, 4100.0],
        });
        let w = s.coverage_warnings();
        assert!(
            w.len() == 1 && w[0].contains("drive.wheel_load") && w[0].contains("5"),
            "{w:?}"
        );
        s.run.duration = 5.0;
        assert!(s.coverage_warnings().is_empty());
    }

    #[test]
    fn resolved_reference_has_no_implicit_values_and_runs_the_same_model() {
        let s = Scenario::default();
        let r = s.resolved("ref").unwrap();
        assert_eq!(
            r.drive.slip,
            Some(SignalSpec::Ramp {
                from: 0.0,
                to: 0.30,
                t_start: 0.0,
                t_end: Some(14.0)
            })
        );
        assert_eq!(r.drive.wheel_load, Some(SignalSpec::constant(4000.0)));
        let (a, b) = (s.build("a").unwrap(), r.build("b").unwrap());
        assert_eq!(a.initial_state(), b.initial_state());
        for t in [0.0, 3.3, 14.0] {
            assert_eq!(a.inputs(t), b.inputs(t));
        }
        assert_eq!((r.solver.rtol, r.solver.atol), (Some(1e-8), Some(1e-10)));
        // the lateral block takes the longitudinal values, recorded
        assert_eq!(
            (r.sub_block.lateral_stiffness, r.sub_block.lateral_damping),
            (Some(19e3), Some(2.0))
        );
        // resolving twice changes nothing
        assert_eq!(r.resolved("r").unwrap(), r);
    }

    /// A planar scenario resolves to the same model: the slip angle ramp's
    /// end, the lateral block and the initial speeds along the drum and the
    /// wheel are recorded, and the recorded scenario runs the same inputs
    /// and initial state.
    #[test]
    fn a_planar_scenario_resolves_to_the_same_model() {
        let mut s = Scenario::default();
        s.drive.slip_angle = Some(SignalSpec::Ramp {
            from: 0.0,
            to: 8.0,
            t_start: 1.0,
            t_end: None,
        });
        s.sub_block.lateral_stiffness = Some(11e3);
        let r = s.resolved("planar").unwrap();
        assert_eq!(
            r.drive.slip_angle,
            Some(SignalSpec::Ramp {
                from: 0.0,
                to: 8.0,
                t_start: 1.0,
                t_end: Some(14.0)
            })
        );
        assert_eq!(
            (r.sub_block.lateral_stiffness, r.sub_block.lateral_damping),
            (Some(11e3), Some(2.0))
        );
        let (a, b) = (s.build("a").unwrap(), r.build("b").unwrap());
        assert!(a.is_planar() && b.is_planar());
        assert_eq!(a.initial_state(), b.initial_state());
        for t in [0.0, 3.3, 14.0] {
            assert_eq!(a.inputs(t), b.inputs(t));
        }
        assert_eq!(r.resolved("r").unwrap(), r);
    }

    #[test]
    fn the_tolerances_left_unset_resolve_to_the_contact_modes_defaults() {
        let mut s = Scenario::default();
        s.contact.mode = ContactMode::Rolling;
        let r = s.resolved("rolling").unwrap();
        assert_eq!((r.solver.rtol, r.solver.atol), (Some(1e-7), Some(1e-9)));
        // one set is kept, the other takes the mode's default
        s.solver.rtol = Some(3e-9);
        let r = s.resolved("rolling").unwrap();
        assert_eq!((r.solver.rtol, r.solver.atol), (Some(3e-9), Some(1e-9)));
        s.contact.mode = ContactMode::Continuous;
        let r = s.resolved("continuous").unwrap();
        assert_eq!((r.solver.rtol, r.solver.atol), (Some(3e-9), Some(1e-10)));
    }
}
