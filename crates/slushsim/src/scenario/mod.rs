//! Scenario files (TOML): every parameter of the model, the run and the
//! solver, each optional, the reference value (docs/model.md §11) where it
//! is left out. Unknown keys and wrong types are rejected by the parser with
//! the key and its line; ranges are checked by [`Scenario::build`], naming
//! the key, the value and what is allowed.

use serde::{Deserialize, Serialize};

use crate::measure::ImportOptions;
use crate::model::{
    ColumnParams, ContactParams, DriveParams, FrictionParams, InitialParams, LayerDampingParams,
    Model, ModelParams, SubBlockParams, ThermalParams, ViscosityParams,
};
use crate::run::RunOptions;

mod error;
pub mod keys;
mod resolve;

use crate::solver::SolverOptions;
pub use error::{KeyError, ScenarioError};

/// A complete scenario.
///
/// The physics sections repeat the fields of [`ModelParams`] instead of
/// embedding it with `#[serde(flatten)]`, because serde cannot combine
/// `flatten` with `deny_unknown_fields`, and an unknown key must be an error;
/// [`Scenario::model_params`] is the one place that maps them across.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// `[run]`: duration and output interval.
    pub run: RunOptions,
    /// `[solver]`: the integrator and its tolerances (docs/model.md §14).
    pub solver: SolverOptions,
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
    /// Melting and liquid water (docs/model.md §16).
    pub thermal: ThermalParams,
    /// A measurement that drives the run (replaces the drive signals).
    pub measurement: Option<MeasurementSource>,
    /// Contact mode: continuous (the paper) or rolling (docs/model.md §17).
    pub contact: ContactParams,
    /// What `slushsim calibrate` fits (ignored by `run`).
    pub calibration: Option<crate::calibrate::options::CalibrationOptions>,
    /// The matrix of the virtual tire test (docs/model.md §19; ignored by
    /// `run`).
    pub tire_test: Option<crate::tiretest::spec::TireTestSpec>,
}

/// `[measurement]`: a drum-test CSV whose V_dr(t), V_T(t), F_z(t) and
/// R_dyn(t) drive the model (monotone cubic between samples); the run then
/// lasts as long as the measurement, and the output carries its μ_x.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasurementSource {
    /// CSV file; relative paths are relative to the scenario file.
    pub file: String,
    /// Channel → column name (see `slushsim measure analyze --help`).
    #[serde(default)]
    pub columns: std::collections::BTreeMap<String, String>,
    /// Channel → unit.
    #[serde(default)]
    pub units: std::collections::BTreeMap<String, String>,
    /// R_dyn \[m\] when the file has no R_dyn column (default: 0.30).
    #[serde(default)]
    pub dynamic_radius: Option<f64>,
    /// Zero-phase low-pass cut-off \[Hz\] applied to the channels before they drive the model.
    #[serde(default)]
    pub cutoff_hz: Option<f64>,
    /// Field delimiter `","`, `";"` or `"\t"` (default: detected from the header).
    #[serde(default)]
    pub delimiter: Option<char>,
    /// Numbers written with a decimal comma, `0,5` (default: detected).
    #[serde(default)]
    pub decimal_comma: Option<bool>,
    /// Start of the comparison with the measured μ_x \[s\] (default: 0.01,
    /// as a calibration's window): the start-up before it is left out (see
    /// `output::compare`).
    #[serde(default)]
    pub compare_from: Option<f64>,
    /// How the drive channels become drive signals: `spline` (default: a
    /// GCV smoothing spline of each channel) or `raw` (the samples, PCHIP
    /// between them; the filtered ones with `cutoff_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conditioning: Option<crate::measure::condition::Conditioning>,
}

/// Default start of a driven run's comparison with its measurement \[s\].
/// The same start as a calibration's window (`calibrate::SETTLING_TIME`):
/// one default everywhere a model is compared with a measurement.
pub const DEFAULT_COMPARE_FROM: f64 = 0.01;

impl MeasurementSource {
    /// Import options for this source with the scenario's drum radius.
    pub fn import_options(&self, drum_radius: f64) -> ImportOptions {
        ImportOptions {
            columns: self.columns.clone(),
            units: self.units.clone(),
            dynamic_radius: self
                .dynamic_radius
                .unwrap_or(ImportOptions::default().dynamic_radius),
            drum_radius,
            delimiter: self.delimiter,
            decimal_comma: self.decimal_comma,
        }
    }
}

impl Scenario {
    /// Parses TOML text; `source_name` names the file in messages.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            source_name: source_name.to_string(),
            message: plain_words(e.to_string().trim_end()),
        })
    }

    /// The physics part.
    pub fn model_params(&self) -> ModelParams {
        ModelParams {
            column: self.column.clone(),
            viscosity: self.viscosity.clone(),
            layer_damping: self.layer_damping.clone(),
            sub_block: self.sub_block.clone(),
            friction: self.friction.clone(),
            drive: self.drive.clone(),
            initial: self.initial.clone(),
            thermal: self.thermal.clone(),
        }
    }

    /// Validates everything and compiles the model.
    pub fn build(&self, source_name: &str) -> Result<Model, ScenarioError> {
        let invalid = |error| ScenarioError::Invalid {
            source_name: source_name.to_string(),
            error,
        };
        self.run.validate().map_err(invalid)?;
        self.solver.validate().map_err(invalid)?;
        self.contact.validate().map_err(invalid)?;
        Model::new(self.model_params(), self.run.duration).map_err(invalid)
    }

    /// A copy whose drive signals and duration come from a measurement,
    /// conditioned as its `[measurement] conditioning` says (default: the
    /// spline), with the report of what was done to each channel.
    pub fn with_measured_drive(
        &self,
        m: &crate::measure::Measurement,
        filtered: Option<&crate::measure::Derived>,
    ) -> Result<
        (Scenario, crate::measure::condition::DriveReport),
        crate::measure::condition::ConditionError,
    > {
        let how = self
            .measurement
            .as_ref()
            .and_then(|ms| ms.conditioning)
            .unwrap_or_default();
        let cutoff = self.measurement.as_ref().and_then(|ms| ms.cutoff_hz);
        let c = m.conditioned_drive(&self.drive, how, filtered.zip(cutoff))?;
        let mut s = self.clone();
        s.drive = c.drive;
        s.run.duration = c.duration;
        Ok((s, c.report))
    }

    /// The scenario as TOML (for summary.json's record of what was run).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// What a signal is, in the words of a scenario file.
const SIGNAL_WORDS: &str = "a signal table { kind = \"constant\", value = ... } | { kind = \"ramp\", from = ..., to = ... } | { kind = \"table\", t = [...], values = [...] }";

/// The parser's words for what it expected, in a user's words: serde names
/// the Rust types (`usize`, `f64`, `struct HeightTable`, `internally tagged
/// enum SignalSpec`), which mean nothing to someone writing a TOML file.
pub(crate) fn plain_words(message: &str) -> String {
    let mut m = message
        .replace(
            "expected internally tagged enum SignalSpec",
            &format!("expected {SIGNAL_WORDS}"),
        )
        .replace(
            "expected struct HeightTable",
            "expected a table { t = [...], h = [...] } (times [s], heights [m])",
        )
        .replace("expected usize", "expected a whole number >= 0")
        .replace("expected u64", "expected a whole number >= 0")
        .replace("expected u32", "expected a whole number >= 0")
        .replace("expected f64", "expected a number (e.g. 0.5, 4000 or 1e-3)")
        .replace("expected a sequence", "expected an array [a, b, ...]")
        .replace(
            "expected a map",
            "expected a table { key = \"value\", ... }",
        )
        .replace(
            "expected a character",
            "expected one character (\",\", \";\" or \"\\t\")",
        )
        .replace("floating point `", "number `");
    // any other section: `expected struct RunOptions`
    while let Some(i) = m.find("expected struct ") {
        let rest = &m[i + "expected struct ".len()..];
        let end = rest
            .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .unwrap_or(rest.len());
        let tail = rest[end..].to_string();
        m = format!(
            "{}expected a table of keys (a [section], or {{ key = value, ... }}){tail}",
            &m[..i]
        );
    }
    m
}

/// The reference scenario as a commented file a user can copy and edit.
pub const REFERENCE_TOML: &str = r#"# slushsim scenario: the reference run of docs/model.md §11.
# Every key is optional; a key left out takes the value shown here.
# SI units throughout. Signals are { kind = "constant", value = ... },
# { kind = "ramp", from = ..., to = ..., t_start = 0.0, t_end = <run.duration> }
# or { kind = "table", t = [...], values = [...] } (monotone cubic in between).

[run]
duration = 14.0            # t_end [s] (paper: one ~14 s acceleration run)
output_interval = 0.001    # sampling of timeseries.csv [s]

[solver]
method = "rodas4"          # "rodas4" (stiff, default) | "rodas5p" (stiff, order 5) | "dopri5" | "rk4"
# rtol = 1e-8              # relative tolerance (adaptive methods; default: 1e-8, rolling contact 1e-7)
# atol = 1e-10             # absolute tolerance [m, m/s] (default: 1e-10, rolling contact 1e-9)
dt = 1e-7                  # fixed step of rk4 [s]; the paper's 1e-5 is unstable here
initial_step = 1e-6        # first trial step [s]
max_step = 0.1             # largest step [s]
max_steps = 100000000      # give up after this many steps

[column]
layers = 9                 # N slush layers (paper)
formulation = "paper"      # "paper": c_i per layer, inertial number as below; results depend on N
                           # "consistent": c_i = per_height * dh(t) and the granular inertial number; converges in N
height_initial = 0.040     # h0 [m] (paper: 40 mm)
height_final = 0.020       # h1 [m] (paper: 20 mm)
height_profile = "linear"  # "linear" | "exponential" | "table"
# height_change_time = 14.0  # span of the linear profile [s] (default: run.duration)
height_time_constant = 5.0 # tau_h of the exponential profile [s]
# height_table = { t = [0.0, 7.0, 14.0], h = [0.040, 0.028, 0.020] }  # for "table"
density_initial = 850.0    # rho0 [kg/m^3] (110 l water + 22 l snow)
density_max = 950.0        # rho_max [kg/m^3]
compaction_exponent = 0.0  # kappa: 0 = constant density, 1 = constant mass

[viscosity]                # mu = mu0 + a * I^b
mu0 = 200.0                # [Pa s]
a = 5000.0                 # [Pa s per unit of I^b]
b = 0.5                    # [-], > 0
inertial_number = "paper"  # "paper": I = |dv/dh| sqrt(m/p0); "granular": I = |dv/dh| d_g sqrt(rho_s/p)
reference_pressure = 1e5   # p0 [Pa]
grain_diameter = 0.001     # d_g [m] (granular form)
grain_density = 917.0      # rho_s [kg/m^3] (ice; granular form)
confining_pressure = "reference"  # granular form: "reference" (p0) | "contact" (F_n/A)

[layer_damping]
coefficient = 0.04         # c_i of every layer [N s/m]
reference = "ground"       # "ground" (v_ref = 0, paper) | "drum" (v_ref = V_dr)
per_height = 9.0           # c_h [N s/m^2] of the consistent column, c_i = c_h * dh(t) (0.04 * 9 / 0.040)

[sub_block]
mass = 0.00088             # m_b [kg] (paper: 0.88 g)
stiffness = 19000.0        # k_e [N/m] (paper)
damping = 2.0              # c_e [N s/m] (paper)
contact_area = 1.0e-4      # A [m^2] (10 mm x 10 mm)
print_area = 0.0191        # A_print [m^2], F_n = F_z A / A_print
centrifugal = true         # include m_b omega_T^2 R_dyn sin(gamma)
# lateral_stiffness = 19000.0  # k_y [N/m] of the planar model (default: stiffness, a square block)
# lateral_damping = 2.0      # c_y [N s/m] of the planar model (default: damping)

[friction]                 # mu_f = [mu_v1 + (mu_v0-mu_v1) e^(-gamma_v |dv|)] [mu_p1 + (mu_p0-mu_p1) e^(-gamma_p p)]
mu_v0 = 0.32
mu_v1 = 0.20
gamma_v = 0.5              # [s/m]
mu_p0 = 1.0
mu_p1 = 0.8
gamma_p = 2e-6             # [1/Pa] ([s/m] with pressure_factor_argument = "slip_velocity")
epsilon_v = 0.001          # regularisation velocity [m/s]
sign = "tanh"              # "tanh" | "linear"
pressure_factor_argument = "pressure"  # "pressure" | "slip_velocity" (the printed eq. 11)

[drive]
drum_radius = 1.9          # R_drum [m] (3.8 m drum)
drum_speed = { kind = "constant", value = 13.333333333333332 }   # V_dr [m/s] = 48 km/h
slip = { kind = "ramp", from = 0.0, to = 0.30 }                   # S_x [-]; V_T = V_dr (1 + S_x)
# tire_speed = { kind = "constant", value = 14.0 }                # V_T [m/s], instead of slip
wheel_load = { kind = "constant", value = 4000.0 }                # F_z [N]
# sub_block_load = { kind = "constant", value = 20.9 }            # F_n [N], instead of wheel_load
dynamic_radius = { kind = "constant", value = 0.30 }              # R_dyn [m]
# slip_angle = { kind = "constant", value = 4.0 }                 # slip angle alpha [deg] (ISO 8855: alpha > 0 gives F_y < 0);
                           # a signal, so { kind = "ramp", from = 0, to = 12 } sweeps it in one run; with it
                           # (non-zero) the planar model runs: velocities, deflection and forces in the plane,
                           # kappa = (V_T - V_dr cos alpha)/(V_dr cos alpha) and V_T = V_dr cos(alpha) (1 + slip)
planar = false             # run the planar model even where the slip angle is 0 throughout

# [measurement]            # drive the model with a drum-test CSV instead of the signals above
# file = "drum-test.csv"   # relative to this file
# columns = { t = "time", F_z = "Fz" }  # channel = column name, where they differ
# units = { t = "ms", F_z = "kN" }      # channel = unit, where not SI
# dynamic_radius = 0.30    # R_dyn [m] if the file has no R_dyn column
# cutoff_hz = 20.0         # zero-phase low-pass of the channels [Hz]
# compare_from = 0.01      # compare model and measured mu_x (F_x over the drive's F_z) from this time on [s] (start-up left out)

[contact]                  # docs/model.md §17
mode = "continuous"        # "continuous" (the paper) | "rolling" (one passage per wheel revolution)
# length = 0.119375        # contact length L_c [m] (default: sub_block.print_area / 0.16 m)
pressure_distribution = "parabolic"  # "parabolic" (1.5 (1 - xi^2)) | "uniform"
every = 1                  # simulate only every k-th passage
passage_samples = 201      # samples of a recorded passage's passage_K.csv

[thermal]                  # melting of the slush's ice by the frictional heat (docs/model.md §16)
ice_fraction = 0.02        # phi0, ice mass fraction of the slush [-] in [0, 1] (110 l water + 22 l snow)
coupling = "none"          # "none": melting follows, the mechanics are unchanged
                           # "viscosity": mu -> water's as the ice melts, mu = mu_w + (mu0 + a I^b - mu_w) (phi/phi0)^n
viscosity_exponent = 1.0   # n_phi of the viscosity coupling [-]
latent_heat = 333550.0     # L_f [J/kg]
water_heat_capacity = 4186.0  # c_w [J/(kg K)]
water_viscosity = 0.00179  # mu_w [Pa s] at 0 deg C
switch_width = 1e-6        # eps_phi of the switch H = phi/(phi + eps_phi) [-]

[initial]
# layer_velocity = 13.333  # every layer [m/s] (default: V_dr(0))
# sub_block_velocity = 13.333  # [m/s] (default: V_T(0))
deflection = 0.0           # q_b - x_T at t = 0 [m]
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_template_is_the_reference_scenario() {
        let s = Scenario::from_toml(REFERENCE_TOML, "template").unwrap();
        let d = Scenario::default();
        assert_eq!(s.run, d.run);
        assert_eq!(s.solver, d.solver);
        assert_eq!(s.column, d.column);
        assert_eq!(s.viscosity, d.viscosity);
        assert_eq!(s.layer_damping, d.layer_damping);
        assert_eq!(s.sub_block, d.sub_block);
        assert_eq!(s.friction, d.friction);
        assert_eq!(s.initial, d.initial);
        assert_eq!(s.contact, d.contact);
        assert_eq!(s.thermal, d.thermal);
        let a = s.build("template").unwrap();
        let b = d.build("default").unwrap();
        for t in [0.0, 3.3, 7.0, 13.9, 14.0] {
            assert_eq!(a.inputs(t), b.inputs(t), "t = {t}");
        }
    }

    #[test]
    fn unknown_key_is_named_with_what_is_allowed() {
        let e = Scenario::from_toml("[sub_block]\nmas = 1.0\n", "x.toml").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("x.toml") && m.contains("mas") && m.contains("mass"),
            "{m}"
        );
    }

    #[test]
    fn wrong_type_is_named() {
        let e = Scenario::from_toml("[column]\nlayers = \"nine\"\n", "x.toml").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("layers")
                && m.contains("line 2")
                && m.contains("expected a whole number >= 0")
                && !m.contains("usize"),
            "{m}"
        );
    }

    #[test]
    fn unknown_signal_field_and_kind_are_rejected() {
        let e = Scenario::from_toml(
            "[drive]\ndrum_speed = { kind = \"constant\", value = 1.0, extra = 2 }\n",
            "x.toml",
        )
        .unwrap_err();
        assert!(e.to_string().contains("extra"), "{e}");
        let e = Scenario::from_toml(
            "[drive]\ndrum_speed = { kind = \"sine\", value = 1.0 }\n",
            "x.toml",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("sine") && e.to_string().contains("ramp"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_value_names_key_value_and_range() {
        let s = Scenario::from_toml("[sub_block]\nmass = -0.001\n", "x.toml").unwrap();
        let e = s.build("x.toml").unwrap_err().to_string();
        assert!(
            e.contains("sub_block.mass") && e.contains("-0.001") && e.contains("> 0"),
            "{e}"
        );
    }

    #[test]
    fn parse_errors_name_no_rust_types() {
        for (text, words) in [
            (
                "[solver]\nmax_steps = \"x\"\n",
                "expected a whole number >= 0",
            ),
            ("[sub_block]\nmass = \"x\"\n", "expected a number"),
            (
                "[drive]\ndrum_speed = 3\n",
                "expected a signal table { kind = \"constant\"",
            ),
            (
                "[column]\nheight_table = 5\n",
                "expected a table { t = [...], h = [...] }",
            ),
            ("run = 5\n", "expected a table of keys"),
            (
                "[drive]\ndrum_speed = { kind = \"table\", t = [0], values = 1 }\n",
                "expected an array",
            ),
            (
                "[measurement]\nfile = \"a\"\ncolumns = 3\n",
                "expected a table {",
            ),
            (
                "[measurement]\nfile = \"a\"\ndelimiter = \";;\"\n",
                "expected one character",
            ),
            ("[column]\nlayers = 2.5\n", "number `2.5`"),
        ] {
            let m = Scenario::from_toml(text, "x.toml").unwrap_err().to_string();
            assert!(m.contains(words), "{text}: {m}");
            for rust in [
                "usize",
                "u64",
                "f64",
                "struct",
                "enum",
                "SignalSpec",
                "floating point",
            ] {
                assert!(!m.contains(rust), "{text}: `{rust}` in {m}");
            }
        }
    }

    #[test]
    fn huge_and_tiny_numbers_are_shown_in_scientific_notation() {
        for (text, key, shown) in [
            (
                "[column]\ndensity_initial = 1e300\n",
                "`column.density_initial` = 1e300",
                "950",
            ),
            (
                "[drive]\ndrum_radius = -1e300\n",
                "`drive.drum_radius` = -1e300",
                "> 0",
            ),
            (
                "[run]\noutput_interval = 1e-300\n",
                "`run.output_interval` = 1e-300",
                "samples",
            ),
            (
                "[drive]\nslip = { kind = \"ramp\", from = 0, to = 0.3, t_end = -1e300 }\n",
                "`drive.slip`",
                "t_end = -1e300 s",
            ),
            (
                "[friction]\nmu_v0 = -2.5e-7\n",
                "`friction.mu_v0` = -2.5e-7",
                ">= 0",
            ),
            (
                "[sub_block]\nmass = -0.001\n",
                "`sub_block.mass` = -0.001",
                "> 0",
            ),
        ] {
            let s = Scenario::from_toml(text, "x.toml").unwrap();
            let m = s.build("x.toml").unwrap_err().to_string();
            assert!(m.contains(key) && m.contains(shown), "{text}: {m}");
            assert!(m.len() < 200, "{text}: {m}");
        }
        // a raised maximum with a higher initial density names the maximum
        let s = Scenario::from_toml("[column]\ndensity_initial = 1000\ndensity_max = 900\n", "x")
            .unwrap();
        let m = s.build("x").unwrap_err().to_string();
        assert!(
            m.contains("`column.density_max` = 900") && m.contains("1000"),
            "{m}"
        );
    }
}
