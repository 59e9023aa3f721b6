//! Physical parameters of the sub-block – slush layers – drum model, with the
//! reference values of docs/model.md §11 as defaults.
//!
//! These structs are plain data (they derive serde so that the scenario edge can
//! read and echo them; the core itself never touches a file). Every field states
//! its unit and its default. [`ModelParams::validate`] checks ranges and names
//! the offending key the way a scenario file spells it.

use serde::{Deserialize, Serialize};

pub use super::error::{Num, ParamError, ParamValue};

/// A time signal as written in a scenario (compiled into [`super::Signal`]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalSpec {
    /// `value` at all times.
    Constant {
        /// The value, in the quantity's unit.
        value: f64,
    },
    /// `from` until `t_start` \[s\] (default 0), linear to `to` at `t_end` \[s\]
    /// (default: the run duration), then `to`.
    Ramp {
        /// The value before the ramp, in the quantity's unit.
        from: f64,
        /// The value after the ramp.
        to: f64,
        /// Start of the ramp \[s\] (default: 0).
        #[serde(default)]
        t_start: f64,
        /// End of the ramp \[s\] (default: the run duration).
        #[serde(default)]
        t_end: Option<f64>,
    },
    /// Samples `(t[k], values[k])`, monotone cubic (PCHIP) in between.
    Table {
        /// Sample times \[s\], increasing.
        t: Vec<f64>,
        /// The values at those times, in the quantity's unit.
        values: Vec<f64>,
    },
    /// A C² cubic spline by its knots `t` \[s\], its `values` and its second
    /// derivatives `curvatures` [unit/s²] there (what the conditioning of a
    /// measured drive makes of a channel, docs/model.md; the end values are
    /// held outside).
    Spline {
        /// Knot times \[s\], increasing.
        t: Vec<f64>,
        /// The values at the knots, in the quantity's unit.
        values: Vec<f64>,
        /// The second derivatives at the knots [unit/s²].
        curvatures: Vec<f64>,
    },
}

impl SignalSpec {
    /// A constant signal of `value`.
    pub fn constant(value: f64) -> Self {
        SignalSpec::Constant { value }
    }
}

/// Shape of the slush height `h(t)` (docs/model.md §2).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HeightProfile {
    /// `h0 → h1` linearly over `height_change_time` (default: the run), then `h1`.
    Linear,
    /// `h(t) = h1 + (h0 − h1)·exp(−t/τ_h)`.
    Exponential,
    /// `height_table` samples, PCHIP in between.
    Table,
}

/// How the column's damping and inertial number scale with the layer
/// thickness (docs/model.md §15).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// The paper: damping `c_i` per layer, inertial number as in
    /// `viscosity.inertial_number`. Results depend on N.
    #[default]
    Paper,
    /// Mesh-consistent: damping per unit height `c_i = c_h·Δh(t)`
    /// (`layer_damping.per_height`) and the `granular` inertial number,
    /// whatever `viscosity.inertial_number` says. Results converge as N grows.
    Consistent,
}

/// Slush column: layers, height profile, compaction (docs/model.md §2).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ColumnParams {
    /// Number of slush layers N [-] (default: 9, paper).
    pub layers: usize,
    /// `paper` or `consistent` (docs/model.md §15; default: `paper`).
    pub formulation: Formulation,
    /// Initial slush height h0 \[m\] (default: 0.040, paper).
    pub height_initial: f64,
    /// Final slush height h1 \[m\] (default: 0.020, paper).
    pub height_final: f64,
    /// Height profile (default: `linear`).
    pub height_profile: HeightProfile,
    /// Duration of the linear height change \[s\] (default: the run duration).
    pub height_change_time: Option<f64>,
    /// Time constant τ_h of the exponential profile \[s\] (default: 5.0, assumed).
    pub height_time_constant: f64,
    /// `(t [s], h [m])` samples of the `table` profile (default: none).
    pub height_table: Option<HeightTable>,
    /// Slush density at the initial height ρ0 [kg/m³] (default: 850, derived).
    pub density_initial: f64,
    /// Largest density of compacted slush ρ_max [kg/m³] (default: 950, assumed).
    pub density_max: f64,
    /// Compaction exponent κ in `ρ = min(ρ_max, ρ0 (h0/h)^κ)` [-] (default: 0).
    pub compaction_exponent: f64,
}

/// Samples of a height table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeightTable {
    /// Times \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// Heights \[m\], positive.
    pub h: Vec<f64>,
}

impl Default for ColumnParams {
    fn default() -> Self {
        ColumnParams {
            layers: 9,
            formulation: Formulation::Paper,
            height_initial: 0.040,
            height_final: 0.020,
            height_profile: HeightProfile::Linear,
            height_change_time: None,
            height_time_constant: 5.0,
            height_table: None,
            density_initial: 850.0,
            density_max: 950.0,
            compaction_exponent: 0.0,
        }
    }
}

/// Which inertial number enters the viscosity law (docs/model.md §3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InertialNumber {
    /// Eq. 2: `I = |γ̇|·sqrt(m/p0)` (unit m^½, absorbed by `a`).
    Paper,
    /// GDR MiDi: `I = |γ̇|·d_g·sqrt(ρ_s/p)`, dimensionless.
    Granular,
}

/// Confining pressure `p` of the granular inertial number.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ConfiningPressure {
    /// `p = p0` (`reference_pressure`).
    Reference,
    /// `p = F_n / A`, the sub-block contact pressure.
    Contact,
}

/// Slush viscosity law `μ = μ0 + a·I^b` (eq. 1–2, docs/model.md §3).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ViscosityParams {
    /// Base viscosity μ0 [Pa·s] (default: 200, assumed).
    pub mu0: f64,
    /// Coefficient a [Pa·s per unit of I^b] (default: 5000, assumed).
    pub a: f64,
    /// Exponent b [-], > 0 (default: 0.5, assumed).
    pub b: f64,
    /// Form of the inertial number (default: `paper`).
    pub inertial_number: InertialNumber,
    /// Reference pressure p0 \[Pa\] (default: 1e5, paper).
    pub reference_pressure: f64,
    /// Grain diameter d_g of the `granular` form \[m\] (default: 1e-3, assumed).
    pub grain_diameter: f64,
    /// Grain (ice) density ρ_s of the `granular` form [kg/m³] (default: 917).
    pub grain_density: f64,
    /// Confining pressure of the `granular` form (default: `reference`).
    pub confining_pressure: ConfiningPressure,
}

impl Default for ViscosityParams {
    fn default() -> Self {
        ViscosityParams {
            mu0: 200.0,
            a: 5000.0,
            b: 0.5,
            inertial_number: InertialNumber::Paper,
            reference_pressure: 1e5,
            grain_diameter: 1e-3,
            grain_density: 917.0,
            confining_pressure: ConfiningPressure::Reference,
        }
    }
}

/// Velocity the layer damping acts against (docs/model.md §6).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DampingReference {
    /// `v_ref = 0` (the paper).
    Ground,
    /// `v_ref = V_dr`.
    Drum,
}

/// Layer damping `c_i (v_i − v_ref)` (eq. 4, 7, 8).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct LayerDampingParams {
    /// Damping coefficient c_i of every layer [N·s/m] (default: 0.04, assumed).
    pub coefficient: f64,
    /// Reference velocity (default: `ground`).
    pub reference: DampingReference,
    /// Damping per unit height c_h [N·s/m²] of the `consistent` column,
    /// `c_i = c_h·Δh(t)` (default: 9.0 = 0.04·9/0.040, the paper's c_i at
    /// N = 9 and h = h0).
    pub per_height: f64,
}

impl Default for LayerDampingParams {
    fn default() -> Self {
        LayerDampingParams {
            coefficient: 0.04,
            reference: DampingReference::Ground,
            per_height: 9.0,
        }
    }
}

/// The tread sub-block (docs/model.md §7, eq. 9–10).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SubBlockParams {
    /// Sub-block mass m_b \[kg\] (default: 0.88e-3, paper).
    pub mass: f64,
    /// Stiffness k_e [N/m] (default: 19e3, paper).
    pub stiffness: f64,
    /// Damping c_e [N·s/m] (default: 2.0, paper).
    pub damping: f64,
    /// Contact area A of the sub-block and of the slush column under it \[m²\]
    /// (default: 1.0e-4, assumed).
    pub contact_area: f64,
    /// Net tire print area A_print for `F_n = F_z·A/A_print` \[m²\]
    /// (default: 0.0191 = 4200 N / 2.2 bar, assumed).
    pub print_area: f64,
    /// Whether the centrifugal term `m_b ω_T² R_dyn sin γ` acts (default: true).
    pub centrifugal: bool,
    /// Lateral stiffness k_y of the planar model [N/m] (docs/model.md §18;
    /// default: unset, the longitudinal `stiffness` k_e: a square block).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral_stiffness: Option<f64>,
    /// Lateral damping c_y of the planar model [N·s/m] (default: unset, the
    /// longitudinal `damping` c_e).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral_damping: Option<f64>,
}

impl SubBlockParams {
    /// k_y [N/m]: `lateral_stiffness`, or k_e when it is unset.
    pub fn lateral_stiffness(&self) -> f64 {
        self.lateral_stiffness.unwrap_or(self.stiffness)
    }
    /// c_y [N·s/m]: `lateral_damping`, or c_e when it is unset.
    pub fn lateral_damping(&self) -> f64 {
        self.lateral_damping.unwrap_or(self.damping)
    }
}

impl Default for SubBlockParams {
    fn default() -> Self {
        SubBlockParams {
            mass: 0.88e-3,
            stiffness: 19e3,
            damping: 2.0,
            contact_area: 1.0e-4,
            print_area: 0.0191,
            centrifugal: true,
            lateral_stiffness: None,
            lateral_damping: None,
        }
    }
}

/// Regularisation of the sign function in the friction law.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SignLaw {
    /// `s = tanh(Δv/ε_v)`.
    Tanh,
    /// `s = clamp(Δv/ε_v, −1, 1)`.
    Linear,
}

/// Argument of the second factor of the friction law.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PressureFactorArgument {
    /// `exp(−γ_p·p)`, `p = F_n/A` (the restoration of docs/model.md §5 and §12).
    Pressure,
    /// `exp(−γ_p·|Δv|)`, the printed eq. 11.
    SlipVelocity,
}

/// Tire–slush friction law (eq. 11 restored, docs/model.md §5).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionParams {
    /// μ_v0, velocity factor at zero slip [-] (default: 0.32, assumed).
    pub mu_v0: f64,
    /// μ_v1, velocity factor at large slip [-] (default: 0.20, assumed).
    pub mu_v1: f64,
    /// γ_v [s/m] (default: 0.5, assumed).
    pub gamma_v: f64,
    /// μ_p0, pressure factor at zero pressure [-] (default: 1.0, assumed).
    pub mu_p0: f64,
    /// μ_p1, pressure factor at large pressure [-] (default: 0.8, assumed).
    pub mu_p1: f64,
    /// γ_p [1/Pa] with `pressure`, [s/m] with `slip_velocity` (default: 2e-6).
    pub gamma_p: f64,
    /// Regularisation velocity ε_v [m/s] (default: 1e-3, assumed).
    pub epsilon_v: f64,
    /// Sign regularisation (default: `tanh`).
    pub sign: SignLaw,
    /// Argument of the pressure factor (default: `pressure`).
    pub pressure_factor_argument: PressureFactorArgument,
}

impl Default for FrictionParams {
    fn default() -> Self {
        FrictionParams {
            mu_v0: 0.32,
            mu_v1: 0.20,
            gamma_v: 0.5,
            mu_p0: 1.0,
            mu_p1: 0.8,
            gamma_p: 2e-6,
            epsilon_v: 1e-3,
            sign: SignLaw::Tanh,
            pressure_factor_argument: PressureFactorArgument::Pressure,
        }
    }
}

/// Drum-bench drive signals (docs/model.md §1, 7, 10, 11).
///
/// Give exactly one of `slip` and `tire_speed`, and at most one of
/// `wheel_load` and `sub_block_load`; what is left out takes the reference
/// (slip ramp 0 → 0.30 over the run, wheel load 4000 N).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DriveParams {
    /// Drum surface speed V_dr [m/s] (default: constant 48 km/h = 13.333 m/s).
    pub drum_speed: SignalSpec,
    /// Longitudinal slip S_x [-], `V_T = V_dr (1 + S_x)` (default: ramp 0 → 0.30 over the run).
    pub slip: Option<SignalSpec>,
    /// Tire circumferential speed V_T [m/s] (instead of `slip`).
    pub tire_speed: Option<SignalSpec>,
    /// Wheel load F_z \[N\] (default: constant 4000).
    pub wheel_load: Option<SignalSpec>,
    /// Sub-block load F_n \[N\] (instead of `wheel_load`).
    pub sub_block_load: Option<SignalSpec>,
    /// Dynamic radius R_dyn \[m\] (default: constant 0.30, assumed).
    pub dynamic_radius: SignalSpec,
    /// Drum radius R_drum \[m\] (default: 1.9, paper). Used for ω_dr only.
    pub drum_radius: f64,
    /// Slip angle α \[deg\] (docs/model.md §18; default: unset, 0): the drum
    /// surface moves at α to the wheel plane, ISO 8855 sign (α > 0 gives
    /// F_y < 0). A signal like the others, so a sweep is one run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slip_angle: Option<SignalSpec>,
    /// Run the planar model even where the slip angle is 0 throughout
    /// (default: false: the planar model runs only when `slip_angle` is
    /// non-zero somewhere in the run, the 1D model of sections 1–9 otherwise).
    pub planar: bool,
}

/// Reference drum speed: 48 km/h [m/s].
pub const REFERENCE_DRUM_SPEED: f64 = 48.0 / 3.6;

impl Default for DriveParams {
    fn default() -> Self {
        DriveParams {
            drum_speed: SignalSpec::constant(REFERENCE_DRUM_SPEED),
            slip: None,
            tire_speed: None,
            wheel_load: None,
            sub_block_load: None,
            dynamic_radius: SignalSpec::constant(0.30),
            drum_radius: 1.9,
            slip_angle: None,
            planar: false,
        }
    }
}

/// Initial state (docs/model.md §6).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct InitialParams {
    /// Velocity of every layer at t = 0 [m/s] (default: V_dr(0)).
    pub layer_velocity: Option<f64>,
    /// Sub-block velocity at t = 0 [m/s] (default: V_T(0)).
    pub sub_block_velocity: Option<f64>,
    /// Sub-block deflection q_b − x_T at t = 0 \[m\] (default: 0).
    pub deflection: f64,
}

/// Everything the physics needs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    /// `[column]`: the slush column's height, density and layers (docs/model.md §2).
    pub column: ColumnParams,
    /// `[viscosity]`: the slush viscosity law (docs/model.md §3).
    pub viscosity: ViscosityParams,
    /// `[layer_damping]`: the layers' damping c_i (docs/model.md §6).
    pub layer_damping: LayerDampingParams,
    /// `[sub_block]`: the tread sub-block's mass, stiffness, damping and areas (docs/model.md §6–7).
    pub sub_block: SubBlockParams,
    /// `[friction]`: the tire–slush friction law (docs/model.md §5).
    pub friction: FrictionParams,
    /// `[drive]`: the drum, tire and load signals.
    pub drive: DriveParams,
    /// `[initial]`: the state at t = 0.
    pub initial: InitialParams,
    /// `[thermal]`: the melting model's heat parameters.
    pub thermal: super::thermal::ThermalParams,
}

/// Range checks, in the order a reader of the file meets the keys.
struct Check(Vec<ParamError>);

impl Check {
    fn positive(&mut self, key: &str, v: f64, unit: &str) {
        if !(v.is_finite() && v > 0.0) {
            self.0.push(ParamError::new(
                key,
                v,
                format!("must be a finite number > 0 ({unit})"),
            ));
        }
    }
    fn non_negative(&mut self, key: &str, v: f64, unit: &str) {
        if !(v.is_finite() && v >= 0.0) {
            self.0.push(ParamError::new(
                key,
                v,
                format!("must be a finite number >= 0 ({unit})"),
            ));
        }
    }
    fn finite(&mut self, key: &str, v: f64, unit: &str) {
        if !v.is_finite() {
            self.0.push(ParamError::new(
                key,
                v,
                format!("must be a finite number ({unit})"),
            ));
        }
    }
}

impl ModelParams {
    /// Checks every range; returns the first problem found (in the order
    /// column, viscosity and damping, sub-block, friction, drive and
    /// initial state).
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut c = Check(Vec::new());
        self.check_column(&mut c);
        self.check_viscosity_and_damping(&mut c);
        self.check_sub_block(&mut c);
        self.check_friction(&mut c);
        self.check_drive_and_initial(&mut c);
        match c.0.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Layer count, heights, height table, densities, compaction.
    fn check_column(&self, c: &mut Check) {
        let col = &self.column;
        if !(1..=10_000).contains(&col.layers) {
            c.0.push(ParamError::new(
                "column.layers",
                col.layers,
                "must be a whole number from 1 to 10000",
            ));
        }
        c.positive("column.height_initial", col.height_initial, "m");
        c.positive("column.height_final", col.height_final, "m");
        if let Some(tc) = col.height_change_time {
            c.positive("column.height_change_time", tc, "s");
        }
        c.positive("column.height_time_constant", col.height_time_constant, "s");
        if col.height_profile == HeightProfile::Table {
            match &col.height_table {
                None => c.0.push(ParamError::new(
                    "column.height_table",
                    "(missing)",
                    "must be given as { t = [...], h = [...] } when height_profile = \"table\"",
                )),
                Some(tab) => {
                    for (i, &h) in tab.h.iter().enumerate() {
                        if !(h.is_finite() && h > 0.0) {
                            c.0.push(ParamError::new(
                                format!("column.height_table.h[{i}]"),
                                h,
                                "must be a finite height > 0 (m)",
                            ));
                        }
                    }
                }
            }
        }
        c.positive("column.density_initial", col.density_initial, "kg/m³");
        c.positive("column.density_max", col.density_max, "kg/m³");
        // the initial density is the one out of range when the maximum is
        // the reference value (the usual case: a user raised ρ0); otherwise
        // the pair is named
        if col.density_max.is_finite() && col.density_max < col.density_initial {
            c.0.push(if col.density_max == ColumnParams::default().density_max {
                ParamError::new(
                    "column.density_initial",
                    col.density_initial,
                    format!(
                        "must be <= column.density_max = {} (kg/m³; raise column.density_max for a denser slush)",
                        Num(col.density_max)
                    ),
                )
            } else {
                ParamError::new(
                    "column.density_max",
                    col.density_max,
                    format!(
                        "must be >= column.density_initial = {} (kg/m³)",
                        Num(col.density_initial)
                    ),
                )
            });
        }
        c.non_negative("column.compaction_exponent", col.compaction_exponent, "-");
    }

    /// The viscosity law, the layer damping and the thermal section.
    fn check_viscosity_and_damping(&self, c: &mut Check) {
        let v = &self.viscosity;
        c.positive("viscosity.mu0", v.mu0, "Pa·s");
        c.non_negative("viscosity.a", v.a, "Pa·s per unit of I^b");
        c.positive("viscosity.b", v.b, "-; b > 0 so that I = 0 gives μ = μ0");
        c.positive("viscosity.reference_pressure", v.reference_pressure, "Pa");
        c.positive("viscosity.grain_diameter", v.grain_diameter, "m");
        c.positive("viscosity.grain_density", v.grain_density, "kg/m³");

        c.non_negative(
            "layer_damping.coefficient",
            self.layer_damping.coefficient,
            "N·s/m",
        );
        c.non_negative(
            "layer_damping.per_height",
            self.layer_damping.per_height,
            "N·s/m²",
        );
        if let Err(e) = self.thermal.validate() {
            c.0.push(e);
        }
    }

    /// Mass, spring, damper and the areas (contact within print).
    fn check_sub_block(&self, c: &mut Check) {
        let s = &self.sub_block;
        c.positive("sub_block.mass", s.mass, "kg");
        c.positive("sub_block.stiffness", s.stiffness, "N/m");
        c.non_negative("sub_block.damping", s.damping, "N·s/m");
        if let Some(k) = s.lateral_stiffness {
            c.positive("sub_block.lateral_stiffness", k, "N/m");
        }
        if let Some(d) = s.lateral_damping {
            c.non_negative("sub_block.lateral_damping", d, "N·s/m");
        }
        c.positive("sub_block.contact_area", s.contact_area, "m²");
        c.positive("sub_block.print_area", s.print_area, "m²");
        if s.contact_area > s.print_area {
            c.0.push(ParamError::new(
                "sub_block.contact_area",
                s.contact_area,
                format!(
                    "must be <= sub_block.print_area = {} (m²): the sub-block is part of the tire print, \
                     and F_n = F_z·A/A_print would exceed the wheel load",
                    s.print_area
                ),
            ));
        }
    }

    /// The friction law's coefficients.
    fn check_friction(&self, c: &mut Check) {
        let f = &self.friction;
        for (k, x) in [
            ("friction.mu_v0", f.mu_v0),
            ("friction.mu_v1", f.mu_v1),
            ("friction.mu_p0", f.mu_p0),
            ("friction.mu_p1", f.mu_p1),
        ] {
            c.non_negative(k, x, "-");
        }
        c.non_negative("friction.gamma_v", f.gamma_v, "s/m");
        c.non_negative("friction.gamma_p", f.gamma_p, "1/Pa");
        c.positive("friction.epsilon_v", f.epsilon_v, "m/s");
    }

    /// Drum radius, exclusive drive signals, the initial state.
    fn check_drive_and_initial(&self, c: &mut Check) {
        let d = &self.drive;
        c.positive("drive.drum_radius", d.drum_radius, "m");
        if d.slip.is_some() && d.tire_speed.is_some() {
            c.0.push(ParamError::new(
                "drive.tire_speed",
                "(given together with drive.slip)",
                "give either drive.slip or drive.tire_speed, not both",
            ));
        }
        if d.wheel_load.is_some() && d.sub_block_load.is_some() {
            c.0.push(ParamError::new(
                "drive.sub_block_load",
                "(given together with drive.wheel_load)",
                "give either drive.wheel_load or drive.sub_block_load, not both",
            ));
        }
        let i = &self.initial;
        if let Some(x) = i.layer_velocity {
            c.finite("initial.layer_velocity", x, "m/s");
        }
        if let Some(x) = i.sub_block_velocity {
            c.finite("initial.sub_block_velocity", x, "m/s");
        }
        c.finite("initial.deflection", i.deflection, "m");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A number in a message: as written between 1e-4 and 1e6, zero as 0,
    /// non-finite values as Rust names them, scientific notation outside.
    #[test]
    fn numbers_in_messages_by_hand() {
        for (v, shown) in [
            (0.0, "0"),
            (-0.0, "-0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (1e-4, "0.0001"),
            (0.001, "0.001"),
            (950.0, "950"),
            (999_999.5, "999999.5"),
            (1e6, "1e6"),
            (1e300, "1e300"),
            (9.9e-5, "9.9e-5"),
            (-2.5e-7, "-2.5e-7"),
        ] {
            assert_eq!(Num(v).to_string(), shown, "{v:?}");
        }
    }

    #[test]
    fn reference_parameters_are_valid() {
        ModelParams::default().validate().unwrap();
    }

    #[test]
    fn negative_mass_names_the_key_and_the_range() {
        let mut p = ModelParams::default();
        p.sub_block.mass = -1.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.key, "sub_block.mass");
        assert!(e.to_string().contains("> 0"), "{e}");
    }

    /// Every range of `validate` at its edge: a `> 0` key rejects 0, a
    /// `>= 0` key accepts 0 and rejects −1, both reject NaN and ±∞, and the
    /// error names the key.
    /// A constant drive signal that is not finite is refused with its key
    /// and its value as given.
    #[test]
    fn a_constant_signal_that_is_not_finite_shows_its_value() {
        for (v, shown) in [
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "NaN"),
        ] {
            let mut p = ModelParams::default();
            p.drive.tire_speed = Some(SignalSpec::Constant { value: v });
            let Err(e) = crate::model::Model::new(p, 14.0) else {
                panic!("{v} accepted")
            };
            let e = e.to_string();
            assert!(
                e.contains("`drive.tire_speed.value` =")
                    && e.contains(shown)
                    && e.contains("finite"),
                "{v}: {e}"
            );
        }
    }

    #[test]
    fn every_range_is_checked_at_its_edge_and_names_its_key() {
        type Set = fn(&mut ModelParams, f64);
        let positive: &[(&str, Set)] = &[
            ("column.height_initial", |p, x| p.column.height_initial = x),
            ("column.height_final", |p, x| p.column.height_final = x),
            ("column.height_time_constant", |p, x| {
                p.column.height_time_constant = x
            }),
            ("column.density_initial", |p, x| {
                p.column.density_initial = x
            }),
            ("viscosity.mu0", |p, x| p.viscosity.mu0 = x),
            ("viscosity.b", |p, x| p.viscosity.b = x),
            ("viscosity.reference_pressure", |p, x| {
                p.viscosity.reference_pressure = x
            }),
            ("viscosity.grain_diameter", |p, x| {
                p.viscosity.grain_diameter = x
            }),
            ("viscosity.grain_density", |p, x| {
                p.viscosity.grain_density = x
            }),
            ("sub_block.mass", |p, x| p.sub_block.mass = x),
            ("sub_block.stiffness", |p, x| p.sub_block.stiffness = x),
            ("sub_block.contact_area", |p, x| {
                p.sub_block.contact_area = x
            }),
            ("friction.epsilon_v", |p, x| p.friction.epsilon_v = x),
            ("drive.drum_radius", |p, x| p.drive.drum_radius = x),
        ];
        let non_negative: &[(&str, Set)] = &[
            ("column.compaction_exponent", |p, x| {
                p.column.compaction_exponent = x
            }),
            ("viscosity.a", |p, x| p.viscosity.a = x),
            ("layer_damping.coefficient", |p, x| {
                p.layer_damping.coefficient = x
            }),
            ("layer_damping.per_height", |p, x| {
                p.layer_damping.per_height = x
            }),
            ("sub_block.damping", |p, x| p.sub_block.damping = x),
            ("friction.mu_v0", |p, x| p.friction.mu_v0 = x),
            ("friction.mu_v1", |p, x| p.friction.mu_v1 = x),
            ("friction.mu_p0", |p, x| p.friction.mu_p0 = x),
            ("friction.mu_p1", |p, x| p.friction.mu_p1 = x),
            ("friction.gamma_v", |p, x| p.friction.gamma_v = x),
            ("friction.gamma_p", |p, x| p.friction.gamma_p = x),
        ];
        let with = |set: Set, x: f64| {
            let mut p = ModelParams::default();
            set(&mut p, x);
            p.validate()
        };
        for &(key, set) in positive {
            for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let e = with(set, bad).unwrap_err();
                assert_eq!(e.key, key, "{key} = {bad}");
                assert!(e.to_string().contains("> 0"), "{e}");
            }
        }
        for &(key, set) in non_negative {
            with(set, 0.0).unwrap_or_else(|e| panic!("{key} = 0 rejected: {e}"));
            for bad in [-1.0, -1e-300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let e = with(set, bad).unwrap_err();
                assert_eq!(e.key, key, "{key} = {bad}");
                assert!(e.to_string().contains(">= 0"), "{e}");
            }
        }
        // the initial values need only be finite: negative ones are fine
        type SetInitial = fn(&mut ModelParams, f64);
        let finite: &[(&str, SetInitial)] = &[
            ("initial.layer_velocity", |p, x| {
                p.initial.layer_velocity = Some(x)
            }),
            ("initial.sub_block_velocity", |p, x| {
                p.initial.sub_block_velocity = Some(x)
            }),
            ("initial.deflection", |p, x| p.initial.deflection = x),
        ];
        for &(key, set) in finite {
            with(set, -1e-4).unwrap_or_else(|e| panic!("{key} = -1e-4 rejected: {e}"));
            for bad in [f64::NAN, f64::INFINITY] {
                assert_eq!(with(set, bad).unwrap_err().key, key, "{key} = {bad}");
            }
        }
    }

    #[test]
    fn layer_count_and_area_and_density_pairs_are_checked() {
        let mut p = ModelParams::default();
        for (layers, ok) in [(0, false), (1, true), (10_000, true), (10_001, false)] {
            p.column.layers = layers;
            assert_eq!(p.validate().is_ok(), ok, "layers = {layers}");
            if !ok {
                assert_eq!(p.validate().unwrap_err().key, "column.layers");
            }
        }
        // the contact area may equal the print area, not exceed it
        let mut p = ModelParams::default();
        p.sub_block.contact_area = p.sub_block.print_area;
        p.validate().unwrap();
        p.sub_block.contact_area = p.sub_block.print_area * 1.001;
        assert_eq!(p.validate().unwrap_err().key, "sub_block.contact_area");
        // a density above the reference maximum names the initial density;
        // a lowered maximum names the maximum; equal is fine
        let mut p = ModelParams::default();
        p.column.density_initial = p.column.density_max;
        p.validate().unwrap();
        p.column.density_initial = p.column.density_max * 1.01;
        assert_eq!(p.validate().unwrap_err().key, "column.density_initial");
        let mut p = ModelParams::default();
        p.column.density_max = p.column.density_initial * 0.99;
        assert_eq!(p.validate().unwrap_err().key, "column.density_max");
    }

    /// `height_profile = "table"`: the table must be there, and each height
    /// finite and > 0, named by its index.
    #[test]
    fn a_height_table_names_its_first_bad_height() {
        let mut p = ModelParams::default();
        p.column.height_profile = HeightProfile::Table;
        assert_eq!(p.validate().unwrap_err().key, "column.height_table");
        let table = |h1: f64| {
            Some(HeightTable {
                t: vec![0.0, 7.0, 14.0],
                h: vec![0.04, h1, 0.03],
            })
        };
        p.column.height_table = table(0.035);
        p.validate().unwrap();
        for bad in [0.0, -0.01, f64::INFINITY, f64::NAN] {
            p.column.height_table = table(bad);
            let e = p.validate().unwrap_err();
            assert_eq!(e.key, "column.height_table.h[1]", "{bad}");
            assert!(e.to_string().contains("finite height > 0"), "{e}");
        }
    }

    #[test]
    fn b_must_be_positive_and_nan_is_rejected() {
        let mut p = ModelParams::default();
        p.viscosity.b = 0.0;
        assert_eq!(p.validate().unwrap_err().key, "viscosity.b");
        let mut p = ModelParams::default();
        p.friction.epsilon_v = f64::NAN;
        assert_eq!(p.validate().unwrap_err().key, "friction.epsilon_v");
    }
}
