//! What a run melted (docs/model.md §16), for summary.json and the report.

use serde::{Deserialize, Serialize};

use crate::model::ThermalCoupling;
use crate::model::column::Column;
use crate::model::thermal::Thermal;
use crate::run::RunResult;
use crate::scenario::Scenario;

/// What the run melted (docs/model.md §16).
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
        let mut text = format!(
            "Melting ({coupling}): {which}. {:.2} mg of the {:.2} mg of ice melted; {:.3} J of sensible heat left the column with the slush.",
            self.melted_mass * 1e6,
            self.ice_mass_initial * 1e6,
            self.heat_carried_out
        );
        // the hottest layer that melted out: water the model goes on heating
        let hottest = out
            .iter()
            .filter_map(|&(i, _)| Some((i, *self.final_temperature.get(i - 1)?)))
            .filter(|(_, t)| t.is_finite() && *t > 0.5)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((i, t)) = hottest {
            text.push_str(&format!(
                " A layer that melted out is water, which the model goes on heating with its share of the \
                 frictional heat (no heat to the tread, the drum or the air, no evaporation): layer {i} ends at \
                 {t:.1} °C, an upper bound of the water's temperature, not a prediction."
            ));
        }
        text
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

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(melt_out: Vec<Option<f64>>, final_temperature: Vec<f64>) -> MeltSummary {
        MeltSummary {
            coupling: ThermalCoupling::None,
            ice_fraction_initial: 0.5,
            ice_mass_initial: 2e-6,
            melt_out_time: melt_out,
            melted_mass: 1e-6,
            heat_carried_out: 0.1,
            final_temperature,
        }
    }

    /// The report's sentence names the hottest melted-out layer and says
    /// what its temperature is (issue 27: 76.5 °C without a word); a layer
    /// still holding ice is at 0 °C and gets no such sentence.
    #[test]
    fn a_melted_out_layers_temperature_is_explained() {
        let s = summary(vec![None, Some(3.7), Some(5.0)], vec![0.0, 76.5, 20.0]);
        let d = s.describe();
        assert!(d.starts_with("Melting (one-way, the mechanics unchanged): 2 of 3 layers melt out: layer 2 at 3.700 s, layer 3 at 5.000 s."), "{d}");
        assert!(
            d.contains("layer 2 ends at 76.5 °C, an upper bound of the water's temperature"),
            "{d}"
        );
        let frozen = summary(vec![None, None], vec![0.0, 0.0]);
        assert!(!frozen.describe().contains("upper bound"));
    }
}
