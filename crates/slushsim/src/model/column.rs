//! The slush column under the sub-block: height `h(t)`, density `ρ(t)`, layer
//! mass `m_i = ρ·A·h/N` and its exact rate `ṁ_i = (ρ̇·h + ρ·ḣ)·A/N`
//! (eq. 3 and 5, docs/model.md §2).

use super::error::ParamError;
use super::params::{ColumnParams, HeightProfile};
use super::signal::Signal;

/// Height law `h(t)` \[m\] with exact derivative.
#[derive(Debug, Clone)]
enum Height {
    Signal(Signal),
    Exponential { h0: f64, h1: f64, tau: f64 },
}

/// State of the column at one time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ColumnState {
    /// Slush height h \[m\].
    pub height: f64,
    /// dh/dt [m/s].
    pub height_rate: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
    /// dρ/dt [kg/(m³·s)].
    pub density_rate: f64,
    /// Mass of each layer m_i \[kg\].
    pub layer_mass: f64,
    /// dm_i/dt [kg/s].
    pub layer_mass_rate: f64,
    /// Layer thickness Δh = h/N \[m\].
    pub layer_thickness: f64,
}

/// Compiled column model.
#[derive(Debug, Clone)]
pub struct Column {
    layers: usize,
    area: f64,
    height: Height,
    h_start: f64,
    rho0: f64,
    rho_max: f64,
    kappa: f64,
}

impl Column {
    /// `duration` \[s\] is the run length, the default span of the linear profile.
    pub fn new(p: &ColumnParams, area: f64, duration: f64) -> Result<Self, ParamError> {
        let height = match p.height_profile {
            HeightProfile::Linear => {
                let span = p.height_change_time.unwrap_or(duration);
                Height::Signal(
                    Signal::ramp(p.height_initial, p.height_final, 0.0, span).map_err(|e| {
                        ParamError::new("column.height_change_time", span, e.to_string())
                    })?,
                )
            }
            HeightProfile::Exponential => Height::Exponential {
                h0: p.height_initial,
                h1: p.height_final,
                tau: p.height_time_constant,
            },
            HeightProfile::Table => {
                let tab = p.height_table.as_ref().ok_or_else(|| {
                    ParamError::new(
                        "column.height_table",
                        "(missing)",
                        "must be given when height_profile = \"table\"",
                    )
                })?;
                Height::Signal(Signal::table(tab.t.clone(), tab.h.clone()).map_err(|e| {
                    ParamError::new("column.height_table", "(table)", e.to_string())
                })?)
            }
        };
        let mut c = Column {
            layers: p.layers,
            area,
            height,
            h_start: 0.0,
            rho0: p.density_initial,
            rho_max: p.density_max,
            kappa: p.compaction_exponent,
        };
        c.h_start = c.height_at(0.0).0;
        Ok(c)
    }

    /// Whether the layer mass can never grow: the height never rises
    /// (`h1 ≤ h0` for the linear and exponential profiles, non-increasing
    /// samples for a table, which PCHIP keeps monotone) and `κ ≤ 1`, so that
    /// `ṁ = A/N·ρ ḣ (1 − κ) ≤ 0` (and `ρ̇ = 0` at ρ_max). The exact one-way
    /// melting solution needs this (docs/model.md §16).
    pub(crate) fn never_gains_mass(&self) -> bool {
        let falling = match &self.height {
            Height::Signal(s) => s.is_non_increasing(),
            Height::Exponential { h0, h1, .. } => h1 <= h0,
        };
        falling && self.kappa <= 1.0
    }

    fn height_at(&self, t: f64) -> (f64, f64) {
        match &self.height {
            Height::Signal(s) => s.eval(t),
            Height::Exponential { h0, h1, tau } => {
                let e = (-t / tau).exp();
                (h1 + (h0 - h1) * e, -(h0 - h1) / tau * e)
            }
        }
    }

    /// Column state at time `t` \[s\].
    #[inline]
    pub fn at(&self, t: f64) -> ColumnState {
        let (h, hdot) = self.height_at(t);
        let (rho, rhodot) = if self.kappa == 0.0 {
            (self.rho0.min(self.rho_max), 0.0)
        } else {
            let free = self.rho0 * (self.h_start / h).powf(self.kappa);
            if free < self.rho_max {
                // d/dt [ρ0 (h0/h)^κ] = −κ ρ ḣ / h
                (free, -self.kappa * free * hdot / h)
            } else {
                (self.rho_max, 0.0)
            }
        };
        let n = self.layers as f64;
        ColumnState {
            height: h,
            height_rate: hdot,
            density: rho,
            density_rate: rhodot,
            layer_mass: rho * self.area * h / n,
            layer_mass_rate: (rhodot * h + rho * hdot) * self.area / n,
            layer_thickness: h / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn column(kappa: f64, profile: HeightProfile) -> Column {
        let p = ColumnParams {
            compaction_exponent: kappa,
            height_profile: profile,
            density_max: 2000.0,
            ..ColumnParams::default()
        };
        Column::new(&p, 1e-4, 14.0).unwrap()
    }

    #[test]
    fn mass_rate_is_the_exact_derivative() {
        for kappa in [0.0, 0.5, 1.0] {
            for prof in [HeightProfile::Linear, HeightProfile::Exponential] {
                let c = column(kappa, prof);
                for t in [0.5, 3.0, 9.0] {
                    let h = 1e-5;
                    let fd = (c.at(t + h).layer_mass - c.at(t - h).layer_mass) / (2.0 * h);
                    let an = c.at(t).layer_mass_rate;
                    assert!(
                        (fd - an).abs() <= 1e-7 * an.abs() + 1e-13,
                        "{kappa} {prof:?} {t}: {fd} {an}"
                    );
                }
            }
        }
    }

    /// A slush already at ρ_max when it starts to compact: ρ_0 (h_0/h)^κ
    /// equals ρ_max exactly at t = 0 and exceeds it after, so ρ stays at
    /// ρ_max and its rate is 0 from the start (the column's mass is squeezed
    /// out at ρ_max A ḣ / N).
    #[test]
    fn a_column_starting_at_rho_max_has_no_density_rate() {
        let p = ColumnParams {
            compaction_exponent: 0.5,
            density_initial: 950.0,
            density_max: 950.0,
            ..ColumnParams::default()
        };
        let c = Column::new(&p, 1e-4, 14.0).unwrap();
        for t in [0.0, 0.5, 13.0] {
            let s = c.at(t);
            assert!(s.height_rate < 0.0, "the default column compacts");
            assert_eq!((s.density, s.density_rate), (950.0, 0.0), "t = {t}");
            let n = p.layers as f64;
            assert_eq!(s.layer_mass_rate, 950.0 * s.height_rate * 1e-4 / n);
        }
    }

    #[test]
    fn kappa_one_keeps_mass_until_rho_max() {
        let c = column(1.0, HeightProfile::Linear);
        let m0 = c.at(0.0).layer_mass;
        assert!((c.at(10.0).layer_mass - m0).abs() < 1e-15);
        let p = ColumnParams {
            compaction_exponent: 1.0,
            ..ColumnParams::default()
        };
        let c = Column::new(&p, 1e-4, 14.0).unwrap();
        // ρ reaches 950 at h = 0.040·850/950 = 35.8 mm, then mass is squeezed out
        assert_eq!(c.at(13.0).density, 950.0);
        assert!(c.at(13.0).layer_mass_rate < 0.0);
    }
}
