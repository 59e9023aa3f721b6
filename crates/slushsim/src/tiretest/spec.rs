//! `[tire_test]` of a scenario: the matrix of steady conditions of the
//! virtual tire test (docs/model.md §19) and its checks.

use serde::{Deserialize, Serialize};

use thiserror::Error;

/// An invalid entry of the `[tire_test]` section: which key, what it was,
/// what would be valid. Defined beside the section (not in tiretest/mod.rs,
/// which runs scenarios), so that the scenario, which holds the section,
/// does not import the test's runner.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("tire_test.{key} = {value}: must be {valid}")]
pub struct SpecError {
    /// The key under `[tire_test]`, e.g. `loads`.
    pub key: &'static str,
    /// The value as given.
    pub value: String,
    /// What would be valid.
    pub valid: &'static str,
}

/// How the print grows with the load (docs/model.md §19).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum PatchGrowth {
    /// `A_print ∝ F_z`: the mean print pressure and F_n stay, the contact
    /// length and time grow with the load (default).
    #[default]
    Pressure,
    /// `A_print` fixed: `F_n ∝ F_z`, the friction law's pressure factor
    /// carries the load.
    Area,
}

impl PatchGrowth {
    /// How the file's header says it.
    pub fn describe(self) -> &'static str {
        match self {
            PatchGrowth::Pressure => {
                "patch = pressure: A_print and L_c grow with F_z, the block's F_n and the mean print pressure stay"
            }
            PatchGrowth::Area => {
                "patch = area: A_print and L_c fixed, the block's F_n grows with F_z"
            }
        }
    }
}

/// Largest |slip angle| of a condition \[deg\] (the MF 6.1 evaluator's limit,
/// [`crate::tire::MAX_SLIP_ANGLE`]).
pub(crate) const MAX_SLIP_ANGLE_DEG: f64 = 60.0;

/// `[tire_test]`: the matrix of the virtual test. Every list may be empty,
/// but not all of `kappa`, `alpha` and `combined_alpha` (a matrix with no
/// condition).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TireTestSpec {
    /// Wheel loads as factors of `FNOMIN`, the scenario's wheel load at
    /// t = 0 [-] (default: 0.5, 0.75, 1, 1.25, 1.5).
    pub loads: Vec<f64>,
    /// Longitudinal slips κ of the sweep at α = 0 [-] (default: −0.3 to 0.3
    /// in steps of 0.05).
    pub kappa: Vec<f64>,
    /// Slip angles α of the sweep at κ = 0 \[deg\] (default: −12 to 12 in
    /// steps of 2).
    pub alpha: Vec<f64>,
    /// Slip angles of the combined-slip κ sweeps \[deg\] (default: 2, 4, 8).
    pub combined_alpha: Vec<f64>,
    /// The κ of those sweeps [-] (default: `kappa` without 0).
    pub combined_kappa: Option<Vec<f64>>,
    /// How the print grows with the load (default: `pressure`).
    pub patch: PatchGrowth,
    /// Steady when μ̄_x, μ̄_y and M̄_z/L_c change by less than this from one
    /// passage to the next [-] (default: 1e-4).
    pub tolerance: f64,
    /// Most passages of a condition [-] (default: 16).
    pub max_passages: usize,
}

impl Default for TireTestSpec {
    fn default() -> Self {
        TireTestSpec {
            loads: vec![0.5, 0.75, 1.0, 1.25, 1.5],
            kappa: (-6..=6).map(|i| f64::from(i) / 20.0).collect(),
            alpha: (-6..=6).map(|i| 2.0 * f64::from(i)).collect(),
            combined_alpha: vec![2.0, 4.0, 8.0],
            combined_kappa: None,
            patch: PatchGrowth::Pressure,
            tolerance: 1e-4,
            max_passages: 16,
        }
    }
}

/// Which sweep of the matrix a condition belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// κ at α = 0.
    Longitudinal,
    /// α at κ = 0.
    Lateral,
    /// κ at α ≠ 0.
    Combined,
}

impl Sweep {
    /// The sweep's name in files and messages.
    pub fn name(self) -> &'static str {
        match self {
            Sweep::Longitudinal => "longitudinal",
            Sweep::Lateral => "lateral",
            Sweep::Combined => "combined",
        }
    }
}

/// One condition of the matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Load factor l [-]: F_z = l·FNOMIN.
    pub load_factor: f64,
    /// Longitudinal slip κ [-].
    pub kappa: f64,
    /// Slip angle α \[deg\].
    pub alpha_deg: f64,
    /// The sweep it belongs to.
    pub sweep: Sweep,
}

impl TireTestSpec {
    /// The κ of the combined sweeps.
    pub fn combined_kappa(&self) -> Vec<f64> {
        match &self.combined_kappa {
            Some(k) => k.clone(),
            None => self.kappa.iter().copied().filter(|k| *k != 0.0).collect(),
        }
    }

    /// Checks the matrix: loads given, finite and > 0; at least one
    /// condition; slips finite and > −1; slip angles within ±60°; a
    /// positive tolerance; at least 2 passages.
    pub fn validate(&self) -> Result<(), SpecError> {
        let bad = |key, value: String, valid| Err(SpecError { key, value, valid });
        if self.loads.is_empty() {
            return bad(
                "loads",
                "[]".into(),
                "a non-empty list of load factors: a matrix with no load tests nothing",
            );
        }
        if let Some(l) = self.loads.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
            return bad(
                "loads",
                format!("[.., {l}, ..]"),
                "finite load factors > 0 (F_z = factor × FNOMIN must be > 0 N)",
            );
        }
        let combined_kappa = self.combined_kappa();
        for (key, list) in [("kappa", &self.kappa), ("combined_kappa", &combined_kappa)] {
            if let Some(k) = list.iter().find(|k| !(k.is_finite() && **k > -1.0)) {
                return bad(
                    key,
                    format!("[.., {k}, ..]"),
                    "finite slips > -1 (the tire must roll)",
                );
            }
        }
        for (key, list) in [
            ("alpha", &self.alpha),
            ("combined_alpha", &self.combined_alpha),
        ] {
            if let Some(a) = list
                .iter()
                .find(|a| !(a.is_finite() && a.abs() <= MAX_SLIP_ANGLE_DEG))
            {
                return bad(
                    key,
                    format!("[.., {a}, ..]"),
                    "finite slip angles within ±60 (deg)",
                );
            }
        }
        if self.kappa.is_empty()
            && self.alpha.is_empty()
            && (self.combined_alpha.is_empty() || combined_kappa.is_empty())
        {
            return bad(
                "kappa",
                "[]".into(),
                "a matrix with at least one condition: give kappa, alpha or combined_alpha (with combined_kappa)",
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

    /// The conditions, load by load: the κ sweep at α = 0, the α sweep at
    /// κ = 0, then the κ sweep of each combined α; a (κ, α) already in the
    /// matrix at that load is not repeated.
    pub fn conditions(&self) -> Vec<Condition> {
        let mut out: Vec<Condition> = Vec::new();
        let combined_kappa = self.combined_kappa();
        for &l in &self.loads {
            let start = out.len();
            let mut push = |kappa: f64, alpha_deg: f64, sweep| {
                if !out[start..]
                    .iter()
                    .any(|c| c.kappa == kappa && c.alpha_deg == alpha_deg)
                {
                    out.push(Condition {
                        load_factor: l,
                        kappa,
                        alpha_deg,
                        sweep,
                    });
                }
            };
            for &k in &self.kappa {
                push(k, 0.0, Sweep::Longitudinal);
            }
            for &a in &self.alpha {
                push(
                    0.0,
                    a,
                    if a == 0.0 {
                        Sweep::Longitudinal
                    } else {
                        Sweep::Lateral
                    },
                );
            }
            for &a in &self.combined_alpha {
                for &k in &combined_kappa {
                    let sweep = match (k == 0.0, a == 0.0) {
                        (_, true) => Sweep::Longitudinal,
                        (true, false) => Sweep::Lateral,
                        (false, false) => Sweep::Combined,
                    };
                    push(k, a, sweep);
                }
            }
        }
        out
    }

    /// The matrix in one line (the file's header and the report).
    pub fn describe(&self) -> String {
        let list = |v: &[f64]| {
            if v.is_empty() {
                "none".to_string()
            } else if v.len() > 4 {
                format!("{} values {} .. {}", v.len(), v[0], v[v.len() - 1])
            } else {
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        format!(
            "loads {} x FNOMIN; kappa at alpha = 0: {}; alpha [deg] at kappa = 0: {}; combined: kappa {} at alpha [deg] {}",
            list(&self.loads),
            list(&self.kappa),
            list(&self.alpha),
            list(&self.combined_kappa()),
            list(&self.combined_alpha),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_matrix_is_five_loads_of_61_conditions() {
        let s = TireTestSpec::default();
        assert_eq!(s.kappa.len(), 13);
        assert_eq!((s.kappa[0], s.kappa[6], s.kappa[12]), (-0.3, 0.0, 0.3));
        assert_eq!((s.alpha[0], s.alpha[6], s.alpha[12]), (-12.0, 0.0, 12.0));
        let c = s.conditions();
        // 13 κ, 12 more α (α = 0 is κ = 0 of the first sweep), 3 × 12 combined
        assert_eq!(c.len(), 5 * 61);
        let per = |sw| c.iter().filter(|c| c.sweep == sw).count();
        assert_eq!(
            (
                per(Sweep::Longitudinal),
                per(Sweep::Lateral),
                per(Sweep::Combined)
            ),
            (65, 60, 180)
        );
        assert!(
            c.iter()
                .all(|c| (c.kappa == 0.0) || (c.sweep != Sweep::Lateral))
        );
        assert_eq!(s.validate().unwrap(), ());
    }

    #[test]
    fn bad_matrices_are_refused_naming_the_key() {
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
                    loads: vec![1.0, 0.0],
                    ..TireTestSpec::default()
                },
                "tire_test.loads = [.., 0, ..]: must be finite load factors > 0",
            ),
            (
                TireTestSpec {
                    loads: vec![-0.5],
                    ..TireTestSpec::default()
                },
                "tire_test.loads = [.., -0.5, ..]",
            ),
            (
                TireTestSpec {
                    kappa: vec![],
                    alpha: vec![],
                    combined_alpha: vec![],
                    ..TireTestSpec::default()
                },
                "tire_test.kappa = []: must be a matrix with at least one condition",
            ),
            (
                TireTestSpec {
                    alpha: vec![4.0, 61.0],
                    ..TireTestSpec::default()
                },
                "tire_test.alpha = [.., 61, ..]: must be finite slip angles within ±60 (deg)",
            ),
            (
                TireTestSpec {
                    combined_alpha: vec![-75.0],
                    ..TireTestSpec::default()
                },
                "tire_test.combined_alpha = [.., -75, ..]",
            ),
            (
                TireTestSpec {
                    kappa: vec![-1.0],
                    ..TireTestSpec::default()
                },
                "tire_test.kappa = [.., -1, ..]: must be finite slips > -1",
            ),
            (
                TireTestSpec {
                    tolerance: 0.0,
                    ..TireTestSpec::default()
                },
                "tire_test.tolerance = 0",
            ),
            (
                TireTestSpec {
                    max_passages: 1,
                    ..TireTestSpec::default()
                },
                "tire_test.max_passages = 1: must be at least 2",
            ),
        ] {
            let e = spec.validate().unwrap_err().to_string();
            assert!(e.starts_with(want), "{e}");
        }
        // ±60° itself is allowed; only κ sweeps is a matrix
        let ok = TireTestSpec {
            alpha: vec![-60.0, 60.0],
            combined_alpha: vec![],
            ..TireTestSpec::default()
        };
        assert!(ok.validate().is_ok());
    }
}
