//! What a run melted (MODEL.md section 16), for summary.json and the report.

use serde::{Deserialize, Serialize};

use crate::model::ThermalCoupling;
use crate::model::column::Column;
use crate::model::thermal::Thermal;
use crate::run::RunResult;
use crate::scenario::Scenario;

/// What the run melted (MODEL.md section 16).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct MeltSummary {
    /// `thermal.coupling` of the run.
    pub coupling: ThermalCoupling,
    /// Initial ice mass fraction φ0 [-].
    pub ice_fraction_initial: f64,
    /// Ice in the column at t = 0 \[kg\].
    pub ice_mass_initial: f64,
    /// Melt-out time of every layer 1..N \[s\] (the ice fraction reaches
    /// 1e-6·φ0), `null` where the layer still holds ice at the end.
    pub melt_out_time: Vec<Option<f64>>,
    /// Ice melted over the run \[kg\].
    pub melted_mass: f64,
    /// Sensible heat carried out by the slush that left the column \[J\].
    pub heat_carried_out: f64,
    /// Final temperature of every layer \[°C\].
    pub final_temperature: Vec<f64>,
}

impl MeltSummary {
    /// One plain sentence: which layers melt out and when, what melted.
    pub fn describe(&self) -> String {
        let n = self.melt_out_time.len();
        let mut out: Vec<(usize, f64)> = self
            .melt_out_time
            .iter()
            .enumerate()
            .filter_map(|(i, t)| t.map(|t| (i + 1, t)))
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        let coupling = match self.coupling {
            ThermalCoupling::None => "one-way, the mechanics unchanged",
            ThermalCoupling::Viscosity => "viscosity coupled",
        };
        let which = if out.is_empty() {
            format!("no layer of {n} melts out")
        } else {
            let list: Vec<String> = out
                .iter()
                .map(|(i, t)| format!("layer {i} at {t:.3} s"))
                .collect();
            format!("{} of {n} layers melt out: {}", out.len(), list.join(", "))
        };
        format!(
            "Melting ({coupling}): {which}. {:.2} mg of the {:.2} mg of ice melted; {:.3} J of sensible heat left the column with the slush.",
            self.melted_mass * 1e6,
            self.ice_mass_initial * 1e6,
            self.heat_carried_out
        )
    }

    /// From a run of `scenario`.
    pub fn new(scenario: &Scenario, res: &RunResult) -> Self {
        let law = Thermal::new(&scenario.thermal);
        // the column the run started from: h(0) of its height profile (a
        // table's first height, not `column.height_initial`, which a table
        // replaces) and ρ(0), so m0 = φ0·ρ(0)·A·h(0) (docs/model.md §2)
        let m0 = Column::new(
            &scenario.column,
            scenario.sub_block.contact_area,
            scenario.run.duration,
        )
        .map_or(f64::NAN, |c| {
            let s = c.at(0.0);
            scenario.thermal.ice_fraction * s.density * scenario.sub_block.contact_area * s.height
        });
        let m = &res.melting;
        MeltSummary {
            coupling: scenario.thermal.coupling,
            ice_fraction_initial: law.phi0,
            ice_mass_initial: m0,
            melt_out_time: m.melt_out_time.clone(),
            melted_mass: m.last.melted_mass,
            heat_carried_out: m.last.heat_out,
            final_temperature: m.last.temperature.clone(),
        }
    }
}
