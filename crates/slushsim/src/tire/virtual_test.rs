//! The longitudinal part of the virtual tire test (MODEL.md section 19,
//! docs/model.md §19): the scenario's sub-block on the rolling contact of
//! section 17, held at each condition (wheel load × longitudinal slip, α =
//! 0) until the passage means are steady, its μ̄ scaled to the tire by
//! `F_x = μ̄·F_z`, and the pure longitudinal MF 6.1 group fitted over the
//! loads ([`super::fit_mf61`]). The slip-angle lists come with the planar
//! model.
//!
//! A condition at load factor l and slip κ is the scenario with
//! - `contact.mode = "rolling"`, `drive.slip = κ` and `drive.wheel_load =
//!   l·F_z0` constant, F_z0 the scenario's wheel load at t = 0 (`FNOMIN`);
//! - the slush held at the scenario's column at t = 0 (height constant: a
//!   steady test, not the run's squeezing-out);
//! - by default ([`PatchGrowth::Pressure`]) the print area, and with it the
//!   contact length, grown in proportion to the load (`A_print ∝ F_z`, the
//!   mean print pressure and F_n unchanged, the contact time ∝ F_z); with
//!   [`PatchGrowth::Area`] the print kept (`F_n ∝ F_z`, the friction law's
//!   pressure factor then carries the load).
//!
//! It runs 2 passages, then 4, 8, … up to `max_passages`, until the last
//! passage's μ̄ differs from the one before by less than `tolerance`. Every
//! passage starts from the entry state on the same column, so a condition
//! is steady from its second passage unless the drive varies in time.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::TireFitError;
use super::fit::{FitOptions, Mf61Fit, TirePoint, fit_mf61};
use crate::model::{ContactMode, HeightProfile, SignalSpec};
use crate::rolling::{RollingError, rolling};
use crate::scenario::{Scenario, ScenarioError};

/// How the print grows with the load (MODEL.md section 19).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum PatchGrowth {
    /// `A_print ∝ F_z`: the mean print pressure stays (default).
    #[default]
    Pressure,
    /// `A_print` fixed: `F_n ∝ F_z`.
    Area,
}

/// `[tire_test]` of a scenario: the matrix of the virtual test.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TireTestSpec {
    /// Wheel loads as factors of `FNOMIN` [-] (default: 0.5, 0.75, 1, 1.25, 1.5).
    pub loads: Vec<f64>,
    /// Longitudinal slips κ at α = 0 [-] (default: −0.3 to 0.3 in steps of 0.025).
    pub kappa: Vec<f64>,
    /// How the print grows with the load (default: `pressure`).
    pub patch: PatchGrowth,
    /// Steady when a passage's μ̄ differs from the one before by less than this [-] (default: 1e-4).
    pub tolerance: f64,
    /// Most passages of a condition [-] (default: 16).
    pub max_passages: usize,
}

impl Default for TireTestSpec {
    fn default() -> Self {
        TireTestSpec {
            loads: vec![0.5, 0.75, 1.0, 1.25, 1.5],
            kappa: (-12..=12).map(|i| 0.025 * i as f64).collect(),
            patch: PatchGrowth::Pressure,
            tolerance: 1e-4,
            max_passages: 16,
        }
    }
}

/// Why a virtual test could not run.
#[derive(Debug, Error)]
pub enum TireTestError {
    #[error("tire_test.{key} = {value}: must be {valid}")]
    Spec {
        key: &'static str,
        value: String,
        valid: &'static str,
    },
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("condition F_z = {fz} N, kappa = {kappa}: {source}")]
    Rolling {
        fz: f64,
        kappa: f64,
        #[source]
        source: RollingError,
    },
}

impl TireTestSpec {
    /// Checks the matrix: at least one load and one slip, loads finite and
    /// positive, slips finite and above −1 (a rolling tire), a positive
    /// tolerance, at least 2 passages.
    pub fn validate(&self) -> Result<(), TireTestError> {
        let bad = |key, value: String, valid| Err(TireTestError::Spec { key, value, valid });
        if self.loads.is_empty() || self.kappa.is_empty() {
            return bad(
                if self.loads.is_empty() {
                    "loads"
                } else {
                    "kappa"
                },
                "[]".into(),
                "a non-empty list: a matrix with no condition tests nothing",
            );
        }
        if let Some(l) = self.loads.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
            return bad("loads", format!("[.., {l}, ..]"), "finite load factors > 0");
        }
        if let Some(k) = self.kappa.iter().find(|k| !(k.is_finite() && **k > -1.0)) {
            return bad(
                "kappa",
                format!("[.., {k}, ..]"),
                "finite slips > -1 (the tire must roll)",
            );
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad(
                "tolerance",
                self.tolerance.to_string(),
                "a finite number > 0",
            );
        }
        if self.max_passages < 2 {
            return bad("max_passages", self.max_passages.to_string(), "at least 2");
        }
        Ok(())
    }
}

/// One steady condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Load factor l [-] and wheel load F_z = l·F_z0 \[N\].
    pub load_factor: f64,
    pub fz: f64,
    /// Longitudinal slip κ [-].
    pub kappa: f64,
    /// μ̄ of the last passage [-].
    pub mu_bar: f64,
    /// Passages run [-].
    pub passages: usize,
    /// |μ̄_last − μ̄_before| [-].
    pub change: f64,
    /// Whether `change` < the tolerance.
    pub steady: bool,
}

/// The virtual test and its fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TireTestResult {
    /// The conditions, load by load, in the order of `kappa`.
    pub conditions: Vec<Condition>,
    /// `FNOMIN` \[N\], `UNLOADED_RADIUS` (the dynamic radius) \[m\] and
    /// `LONGVL` (the drum speed) [m/s] at t = 0.
    pub fnomin: f64,
    pub radius: f64,
    pub speed: f64,
    /// The MF 6.1 fit (pure longitudinal group), if it could be made.
    pub fit: Option<Mf61Fit>,
    /// Why it could not.
    pub fit_error: Option<String>,
    /// Passages over all conditions [-].
    pub passages: usize,
}

/// Runs the longitudinal virtual test of `scenario` (named `name` in
/// messages) over `spec`'s matrix and fits the pure longitudinal group.
pub fn run_longitudinal(
    scenario: &Scenario,
    spec: &TireTestSpec,
    name: &str,
) -> Result<TireTestResult, TireTestError> {
    spec.validate()?;
    if scenario.drive.sub_block_load.is_some() {
        return Err(TireTestError::Spec {
            key: "loads",
            value: "(drive.sub_block_load)".into(),
            valid: "factors of the wheel load: give drive.wheel_load, not drive.sub_block_load",
        });
    }
    let base = scenario.build(name)?;
    let inp = base.inputs(0.0);
    let (fz0, radius, speed) = (inp.wheel_load, inp.radius, inp.drum_speed);
    let h = inp.column.height;
    let mut conditions = Vec::new();
    let mut total = 0;
    for &l in &spec.loads {
        for &kappa in &spec.kappa {
            let mut s = scenario.clone();
            s.measurement = None;
            s.calibration = None;
            s.contact.mode = ContactMode::Rolling;
            s.drive.slip = Some(SignalSpec::constant(kappa));
            s.drive.tire_speed = None;
            s.drive.wheel_load = Some(SignalSpec::constant(l * fz0));
            s.column.height_initial = h;
            s.column.height_final = h;
            s.column.height_profile = HeightProfile::Linear;
            s.column.height_table = None;
            s.column.height_change_time = None;
            if spec.patch == PatchGrowth::Pressure {
                s.contact.length = Some(s.contact.contact_length(s.sub_block.print_area) * l);
                s.sub_block.print_area *= l;
            }
            let v_t = speed * (1.0 + kappa);
            let length = s.contact.contact_length(s.sub_block.print_area);
            let mut n = 2;
            let c = loop {
                // n passages: n − 1 revolutions and a contact time
                let period = 2.0 * std::f64::consts::PI * radius / v_t;
                s.run.duration = (n - 1) as f64 * period + length / v_t * (1.0 + 1e-6);
                let model = s.build(name)?;
                let solver = crate::rolling::solver_options(&s.solver);
                let res =
                    rolling(&model, &s.contact, &solver, s.run.duration).map_err(|source| {
                        TireTestError::Rolling {
                            fz: l * fz0,
                            kappa,
                            source,
                        }
                    })?;
                let k = res.passages.len();
                let last = res.passages[k - 1].mu_bar;
                let change = if k >= 2 {
                    (last - res.passages[k - 2].mu_bar).abs()
                } else {
                    f64::INFINITY
                };
                let steady = change < spec.tolerance;
                if steady || n >= spec.max_passages {
                    total += k;
                    break Condition {
                        load_factor: l,
                        fz: l * fz0,
                        kappa,
                        mu_bar: last,
                        passages: k,
                        change,
                        steady,
                    };
                }
                total += k;
                n = (2 * n).min(spec.max_passages);
            };
            conditions.push(c);
        }
    }
    let points: Vec<TirePoint> = conditions
        .iter()
        .map(|c| TirePoint {
            fz: c.fz,
            kappa: c.kappa,
            alpha: 0.0,
            fx: Some(c.mu_bar * c.fz),
            fy: None,
            mz: None,
        })
        .collect();
    let fit: Result<Mf61Fit, TireFitError> =
        fit_mf61(&points, &FitOptions::new(fz0, radius, speed));
    Ok(TireTestResult {
        conditions,
        fnomin: fz0,
        radius,
        speed,
        fit_error: fit.as_ref().err().map(|e| e.to_string()),
        fit: fit.ok(),
        passages: total,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tire_test_section_of_a_scenario_is_read_and_checked() {
        let s = Scenario::from_toml(
            "[tire_test]\nloads = [0.5, 1.0]\nkappa = [0.0, 0.1]\npatch = \"area\"\n",
            "t.toml",
        )
        .unwrap();
        let t = s.tire_test.unwrap();
        assert_eq!(
            (t.loads, t.kappa, t.patch),
            (vec![0.5, 1.0], vec![0.0, 0.1], PatchGrowth::Area)
        );
        assert_eq!((t.tolerance, t.max_passages), (1e-4, 16));
        let e = Scenario::from_toml("[tire_test]\nalpha = [0.1]\n", "t.toml").unwrap_err();
        assert!(e.to_string().contains("unknown field `alpha`"), "{e}");
        assert_eq!(Scenario::default().tire_test, None);
    }

    #[test]
    fn a_matrix_with_no_condition_or_a_bad_load_is_refused() {
        let s = Scenario::default();
        for (spec, want) in [
            (
                TireTestSpec {
                    loads: vec![],
                    ..TireTestSpec::default()
                },
                "tire_test.loads = []: must be a non-empty list",
            ),
            (
                TireTestSpec {
                    kappa: vec![],
                    ..TireTestSpec::default()
                },
                "tire_test.kappa = []",
            ),
            (
                TireTestSpec {
                    loads: vec![1.0, 0.0],
                    ..TireTestSpec::default()
                },
                "tire_test.loads = [.., 0, ..]: must be finite load factors > 0",
            ),
            (
                TireTestSpec {
                    kappa: vec![-1.0],
                    ..TireTestSpec::default()
                },
                "tire_test.kappa = [.., -1, ..]",
            ),
        ] {
            let e = run_longitudinal(&s, &spec, "ref").unwrap_err().to_string();
            assert!(e.starts_with(want), "{e}");
        }
    }

    /// The reference scenario at 3 loads × 9 slips: every condition steady
    /// after 2 passages (each starts from the entry state on the same
    /// column), the fitted file reproduces the model's own peak of μ̄(κ) at
    /// the nominal load within the fit's residual, and with the print kept
    /// (`patch = area`, F_n ∝ F_z) μ falls with the load, as the pressure
    /// factor of the friction law gives (μ_p0 = 1 > μ_p1 = 0.8, γ_p > 0).
    #[test]
    fn the_reference_scenarios_longitudinal_test_is_steady_and_its_file_holds_the_peak() {
        let s = Scenario::default();
        let spec = TireTestSpec {
            loads: vec![0.5, 1.0, 1.5],
            kappa: (0..=8).map(|i| 0.0375 * i as f64).collect(),
            ..TireTestSpec::default()
        };
        let r = run_longitudinal(&s, &spec, "ref").unwrap();
        assert_eq!(r.conditions.len(), 27);
        assert!(
            r.conditions.iter().all(|c| c.steady && c.passages == 2),
            "{:?}",
            r.conditions
        );
        assert_eq!(r.passages, 54);
        assert_eq!((r.fnomin, r.radius), (4000.0, 0.30));
        let f = r
            .fit
            .as_ref()
            .unwrap_or_else(|| panic!("{:?}", r.fit_error));
        let nominal: Vec<&Condition> = r
            .conditions
            .iter()
            .filter(|c| c.load_factor == 1.0)
            .collect();
        let peak = nominal.iter().map(|c| c.mu_bar).fold(f64::MIN, f64::max);
        let file_peak = nominal
            .iter()
            .map(|c| {
                super::super::evaluate(&f.tire, c.kappa, 0.0, 4000.0)
                    .unwrap()
                    .fx
                    / 4000.0
            })
            .fold(f64::MIN, f64::max);
        let rms = f
            .residuals
            .iter()
            .find(|q| q.fz == 4000.0)
            .unwrap()
            .rms_normalised;
        assert!(
            (file_peak - peak).abs() <= 3.0 * rms.max(1e-4),
            "{file_peak} {peak} {rms}"
        );
        for n in ["PCX1", "PDX1", "PKX1", "PEX1"] {
            assert!(f.fitted.contains_key(n), "{n}: {:?}", f.not_determined);
        }

        let area = TireTestSpec {
            patch: PatchGrowth::Area,
            ..spec
        };
        let a = run_longitudinal(&s, &area, "ref").unwrap();
        let mu: Vec<f64> = a
            .conditions
            .iter()
            .filter(|c| c.kappa == 0.15)
            .map(|c| c.mu_bar)
            .collect();
        assert!(mu[0] > mu[1] && mu[1] > mu[2], "{mu:?}");
        let fa = a.fit.as_ref().unwrap();
        assert!(
            fa.fitted.contains_key("PDX2") && fa.tire.coefficients.PDX2 < 0.0,
            "PDX2 = {} ({:?})",
            fa.tire.coefficients.PDX2,
            fa.not_determined.get("PDX2")
        );
        // by default F_n is the same at every load: the load acts through
        // the contact time only
        let p: Vec<f64> = r
            .conditions
            .iter()
            .filter(|c| c.kappa == 0.15)
            .map(|c| c.mu_bar)
            .collect();
        assert_ne!(p, mu, "the two patch laws differ");
    }
}
