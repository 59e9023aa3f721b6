//! The columns of `timeseries.csv`: the one table that says what a row
//! holds, in which order, with which unit (README.md lists the same).
//! The CSV writer, the figures' decimated copy and any other per-sample
//! output take their columns from [`timeseries_columns`]; a new quantity is
//! one [`Quantity`] variant, its arm in [`Quantity::value`] and its place in
//! [`timeseries_columns`]. A planar run (docs/model.md §18) has the 1D
//! columns (their x components) and, after them, its lateral ones
//! ([`planar_columns`]); a 1D run's file is unchanged.

use crate::claims::force_coefficient;
use crate::model::Model;
use crate::run::Sample;

/// What a column holds; `usize` is a 0-based layer or interface index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Model time `t` \[s\].
    Time,
    /// Velocity `v_i` of layer i [m/s].
    LayerVelocity(usize),
    /// Sub-block velocity `v_b` [m/s].
    SubBlockVelocity,
    /// Tire surface speed `V_T` [m/s].
    TireSpeed,
    /// Drum surface speed `V_dr` [m/s].
    DrumSpeed,
    /// Sub-block load `F_n` \[N\] (docs/model.md §7).
    SubBlockLoad,
    /// Transmitted friction force `F_T` = F_T·s(Δv) \[N\].
    FrictionForce,
    /// Force coefficient `mu_T` = F_T·s(Δv)/F_n [-].
    ForceCoefficient,
    /// Heat flow `Q_i` into layer i \[W\] (docs/model.md §8).
    HeatFlow(usize),
    /// Cumulative heat `E_i` of layer i \[J\].
    Heat(usize),
    /// Slush column height `h` \[m\] (docs/model.md §2).
    Height,
    /// Slush density `rho` [kg/m³].
    Density,
    /// Energy-budget residual `energy_residual` \[J\] (docs/model.md §9).
    EnergyResidual,
    /// Longitudinal slip `S_x` [-].
    Slip,
    /// Wheel load `F_z` \[N\].
    WheelLoad,
    /// Sub-block position `q_b` \[m\].
    SubBlockPosition,
    /// Deflection `d` = q_b − x_T \[m\].
    Deflection,
    /// Displacement `q_i` of layer i \[m\].
    LayerPosition(usize),
    /// Budget integral `k` in [`QuadLayout`](crate::model::QuadLayout) budget order (0..7).
    Budget(usize),
    /// Mechanical energy K + U \[J\] (docs/model.md §9).
    MechanicalEnergy,
    /// Heat flow `P_j` of viscous interface j \[W\] (docs/model.md §8).
    InterfaceHeat(usize),
    /// Heat flow `P_T` of the tire contact \[W\].
    ContactHeat,
    /// Ice mass fraction of layer i (docs/model.md §16).
    Ice(usize),
    /// Temperature of layer i.
    Temperature(usize),
    /// Ice melted since t = 0 `melted_mass` \[kg\].
    MeltedMass,
    /// Sensible heat the slush that left the column took along.
    HeatCarriedOut,
    /// Slip angle α \[deg\] (planar).
    SlipAngle,
    /// Lateral velocity v_iy of layer i (planar).
    LayerLateralVelocity(usize),
    /// Lateral sub-block velocity v_by (planar).
    SubBlockLateralVelocity,
    /// Lateral force F_y = F_T,y (planar).
    LateralForce,
    /// μ_y = F_y/F_n (planar).
    LateralCoefficient,
    /// Lateral slip velocity Δv_y = v_by − v_Ny (planar).
    LateralSlipVelocity,
    /// Lateral deflection d_y (planar).
    LateralDeflection,
    /// Lateral sub-block position q_by = d_y + ∫ V_belt,y dt (planar).
    SubBlockLateralPosition,
}

/// Which columns a time series has: the layer count and whether the run is
/// planar. A bare layer count is the 1D model's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableShape {
    /// Number of slush layers N.
    pub layers: usize,
    /// Whether the run is planar (has the lateral columns).
    pub planar: bool,
}

impl TableShape {
    /// The shape of `model`'s time series.
    pub fn of(model: &Model) -> Self {
        TableShape {
            layers: model.layers(),
            planar: model.is_planar(),
        }
    }
}

impl From<usize> for TableShape {
    fn from(layers: usize) -> Self {
        TableShape {
            layers,
            planar: false,
        }
    }
}

/// One column: header name, unit, quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Header name, e.g. `v_1`.
    pub name: String,
    /// Unit as written in the docs, e.g. `m/s` (`-` when dimensionless).
    pub unit: &'static str,
    /// What the column holds.
    pub quantity: Quantity,
}

impl Quantity {
    /// The value of this quantity in a sample.
    #[inline]
    pub fn value(self, model: &Model, s: &Sample) -> f64 {
        let l = model.quad_layout();
        let inp = &s.obs.inputs;
        match self {
            Quantity::Time => s.t,
            Quantity::LayerVelocity(i) => s.y[model.iv(i)],
            Quantity::SubBlockVelocity => s.y[model.ivb()],
            Quantity::TireSpeed => inp.tire_speed,
            Quantity::DrumSpeed => inp.drum_speed,
            Quantity::SubBlockLoad => inp.load,
            Quantity::FrictionForce => s.obs.contact.force,
            Quantity::ForceCoefficient => force_coefficient(s.obs),
            Quantity::HeatFlow(i) => s.obs.heat[i],
            Quantity::Heat(i) => s.quad[l.heat(i)],
            Quantity::Height => inp.column.height,
            Quantity::Density => inp.column.density,
            Quantity::EnergyResidual => s.energy_residual,
            Quantity::Slip => inp.slip,
            Quantity::WheelLoad => inp.wheel_load,
            Quantity::SubBlockPosition => s.sub_block_position,
            Quantity::Deflection => s.y[model.id()],
            Quantity::LayerPosition(i) => s.quad[l.position(i)],
            Quantity::Budget(k) => s.quad[l.budget(k)],
            Quantity::MechanicalEnergy => s.mechanical_energy,
            Quantity::InterfaceHeat(j) => s.obs.interface_heat[j],
            Quantity::ContactHeat => s.obs.contact_heat,
            Quantity::Ice(i) => s.melt.ice[i],
            Quantity::Temperature(i) => s.melt.temperature[i],
            Quantity::MeltedMass => s.melt.melted_mass,
            Quantity::HeatCarriedOut => s.melt.heat_out,
            Quantity::SlipAngle => inp.slip_angle.to_degrees(),
            Quantity::LayerLateralVelocity(i) => s.y[model.layout().ivy(i)],
            Quantity::SubBlockLateralVelocity => s.y[model.layout().ivby()],
            Quantity::LateralForce => s.obs.lateral.contact_force,
            Quantity::LateralCoefficient => s.obs.lateral.contact_force / inp.load,
            Quantity::LateralSlipVelocity => s.obs.lateral.slip_velocity[1],
            Quantity::LateralDeflection => s.y[model.layout().idy()],
            Quantity::SubBlockLateralPosition => {
                s.y[model.layout().idy()] + s.quad[l.tire_position_y()]
            }
        }
    }
}

/// Cumulative budget integrals \[J\] (docs/model.md §9), in [`QuadLayout`](crate::model::QuadLayout)
/// budget order, then the mechanical energy K + U \[J\].
pub const BUDGET_COLUMNS: [&str; 8] = [
    "W_drum",
    "W_carcass",
    "W_centrifugal",
    "W_sub_block_damping",
    "W_layer_damping",
    "W_mass_change",
    "W_gross",
    "mechanical_energy",
];

/// The columns of `timeseries.csv` for `n` layers, in file order.
pub fn timeseries_columns(n: usize) -> Vec<Column> {
    use Quantity::*;
    let mut c = Vec::with_capacity(6 * n + 30);
    let mut one = |name: &str, unit: &'static str, quantity: Quantity| {
        c.push(Column {
            name: name.to_string(),
            unit,
            quantity,
        })
    };
    one("t", "s", Time);
    (0..n).for_each(|i| one(&format!("v_{}", i + 1), "m/s", LayerVelocity(i)));
    one("v_b", "m/s", SubBlockVelocity);
    one("V_T", "m/s", TireSpeed);
    one("V_dr", "m/s", DrumSpeed);
    one("F_n", "N", SubBlockLoad);
    one("F_T", "N", FrictionForce);
    one("mu_T", "-", ForceCoefficient);
    (0..n).for_each(|i| one(&format!("Q_{}", i + 1), "W", HeatFlow(i)));
    (0..n).for_each(|i| one(&format!("E_{}", i + 1), "J", Heat(i)));
    one("h", "m", Height);
    one("rho", "kg/m³", Density);
    one("energy_residual", "J", EnergyResidual);
    one("S_x", "-", Slip);
    one("F_z", "N", WheelLoad);
    one("q_b", "m", SubBlockPosition);
    one("deflection", "m", Deflection);
    (0..n).for_each(|i| one(&format!("q_{}", i + 1), "m", LayerPosition(i)));
    for (k, name) in BUDGET_COLUMNS[..7].iter().enumerate() {
        one(name, "J", Budget(k));
    }
    one(BUDGET_COLUMNS[7], "J", MechanicalEnergy);
    (0..n).for_each(|j| one(&format!("P_{j}"), "W", InterfaceHeat(j)));
    one("P_T", "W", ContactHeat);
    (0..n).for_each(|i| one(&format!("ice_{}", i + 1), "-", Ice(i)));
    (0..n).for_each(|i| one(&format!("T_{}", i + 1), "°C", Temperature(i)));
    one("melted_mass", "kg", MeltedMass);
    one("heat_carried_out", "J", HeatCarriedOut);
    c
}

/// The lateral columns of a planar run for `n` layers, after the 1D ones
/// (whose velocity, force and deflection columns are then the x components).
pub fn planar_columns(n: usize) -> Vec<Column> {
    use Quantity::*;
    let mut c = Vec::with_capacity(n + 7);
    let mut one = |name: &str, unit: &'static str, quantity: Quantity| {
        c.push(Column {
            name: name.to_string(),
            unit,
            quantity,
        })
    };
    one("alpha", "deg", SlipAngle);
    (0..n).for_each(|i| one(&format!("v_{}_y", i + 1), "m/s", LayerLateralVelocity(i)));
    one("v_b_y", "m/s", SubBlockLateralVelocity);
    one("F_y", "N", LateralForce);
    one("mu_y", "-", LateralCoefficient);
    one("dv_y", "m/s", LateralSlipVelocity);
    one("deflection_y", "m", LateralDeflection);
    one("q_b_y", "m", SubBlockLateralPosition);
    c
}

/// The columns of a time series of `shape`, in file order.
pub fn columns_of(shape: impl Into<TableShape>) -> Vec<Column> {
    let shape = shape.into();
    let mut c = timeseries_columns(shape.layers);
    if shape.planar {
        c.extend(planar_columns(shape.layers));
    }
    c
}

/// Column names of `timeseries.csv` for `n` layers (1D; [`columns_of`] for
/// a planar run).
pub fn csv_header(n: usize) -> Vec<String> {
    timeseries_columns(n).into_iter().map(|c| c.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_names_follow_the_1d_ones_and_are_unique() {
        let c: Vec<String> = columns_of(TableShape {
            layers: 9,
            planar: true,
        })
        .into_iter()
        .map(|c| c.name)
        .collect();
        assert_eq!(c[..7 * 9 + 25], csv_header(9)[..]);
        assert_eq!(c.len(), 7 * 9 + 25 + 9 + 7);
        for name in [
            "alpha",
            "F_y",
            "mu_y",
            "dv_y",
            "deflection_y",
            "v_9_y",
            "v_b_y",
            "q_b_y",
        ] {
            assert!(c.iter().any(|n| n == name), "{name}");
        }
        let mut s = c.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), c.len());
        assert_eq!(columns_of(9).len(), 7 * 9 + 25);
    }

    #[test]
    fn names_are_unique_and_start_with_time() {
        let c = csv_header(9);
        assert_eq!(c[0], "t");
        assert_eq!(c.len(), 7 * 9 + 25);
        let mut s = c.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), c.len());
    }
}
