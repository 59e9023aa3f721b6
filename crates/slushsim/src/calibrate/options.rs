//! What to fit and how: the `[calibration]` section of a scenario file, with
//! every default in one place ([`CalibrationOptions::default`]): the command
//! line's help prints each flag's default from it, the Python package's
//! docstring reads it as JSON (`CALIBRATION_DEFAULTS`), and a test checks
//! the defaults the calibration guide states against it.
//!
//! Plain data that imports nothing of the crate: the scenario holds this
//! section, and the calibration (which runs scenarios) reads it, so the
//! section sits below both (no import circle, issue 27).

use serde::{Deserialize, Serialize};

/// The model quantity compared with the measurement (default: by the
/// scenario's `contact.mode`, see [`CalibrationOptions::compared_for`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum Compared {
    /// The model's `F_T/F_n` at each sample time against the measured
    /// `μ_x = F_x/F_z` of that sample (default).
    #[default]
    ForceCoefficient,
    /// The rolling contact's mean force coefficient per passage `μ̄_k`
    /// (docs/model.md §17, [`crate::rolling`](mod@crate::rolling)) against the mean of the
    /// measured μ_x over that passage's contact time `[t_k, t_k + t_c]`:
    /// what a drum measures, the tire's force coefficient over slip.
    #[cfg_attr(
        feature = "clap",
        value(
            help = "The rolling contact's mean force coefficient per passage μ̄_k against the mean measured μ_x over that passage's contact time [t_k, t_k + t_c] (docs/model.md §17)"
        )
    )]
    MuBar,
}

/// Which measured μ_x is the target.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum Target {
    /// The measured F_x of every sample over the wheel load of the drive
    /// the model runs with, `F_x,k / F̂_z(t_k)` (default): the model's
    /// force against the measured force, in μ units. The ratio of two
    /// noisy channels `F_x,k/F_z,k` is biased, `E[1/F_z] > 1/E[F_z]` (by
    /// `σ_z²/F_z²` relatively: 3.9e-5 for 25 N on 4000 N, which moved γ_v
    /// by one standard error on the 14 s twin, docs/decisions.md), and
    /// noisier by the load channel's noise.
    #[default]
    Force,
    /// The raw samples `F_x,k/F_z,k`: their noise is independent from
    /// sample to sample, which the standard errors assume.
    Raw,
    /// The low-pass filtered samples (needs a cut-off): smoother, but the
    /// filtered noise is correlated, so the intervals come out too narrow.
    Filtered,
}

/// Weights of the residuals (before the drive-uncertainty weights).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum Weighting {
    /// Every sample alike (default).
    #[default]
    Uniform,
    /// `w_k = F_z,k / mean(F_z)`: μ_x's noise from the F_x channel is
    /// `σ_Fx/F_z`, so samples at a higher load are more precise.
    Load,
}

/// How a parameter is searched and sampled between its bounds.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Uniform in the value (default).
    #[default]
    Linear,
    /// Uniform in the logarithm (for a parameter spanning decades; needs lower > 0).
    Log,
}

/// One free parameter of a calibration.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FitParameter {
    /// Scenario key path, e.g. `friction.mu_v0`.
    pub key: String,
    /// Lower bound (in the key's unit).
    pub lower: f64,
    /// Upper bound (in the key's unit).
    pub upper: f64,
    /// Start value of the first start (default: the middle of the bounds, geometric for `log`).
    #[serde(default)]
    pub start: Option<f64>,
    /// Whether the search is in the value or its logarithm (default: linear).
    #[serde(default)]
    pub scale: Scale,
}

impl FitParameter {
    /// The bounds in search coordinates `u` (the value, or its logarithm).
    pub(crate) fn u_bounds(&self) -> (f64, f64) {
        match self.scale {
            Scale::Linear => (self.lower, self.upper),
            Scale::Log => (self.lower.ln(), self.upper.ln()),
        }
    }
    /// Value → unit-box coordinate `z ∈ [0, 1]`.
    pub fn to_unit(&self, value: f64) -> f64 {
        let (a, b) = self.u_bounds();
        let u = match self.scale {
            Scale::Linear => value,
            Scale::Log => value.ln(),
        };
        (u - a) / (b - a)
    }
    /// Unit-box coordinate → value.
    pub fn from_unit(&self, z: f64) -> f64 {
        let (a, b) = self.u_bounds();
        let u = a + z * (b - a);
        match self.scale {
            Scale::Linear => u,
            Scale::Log => u.exp(),
        }
    }
    /// The start value (given, or the middle of the bounds).
    pub(crate) fn start_value(&self) -> f64 {
        self.start.unwrap_or_else(|| self.from_unit(0.5))
    }
    /// The last part of the key (`mu_v0` of `friction.mu_v0`).
    pub(crate) fn short_name(&self) -> &str {
        self.key.rsplit('.').next().unwrap_or(&self.key)
    }
}

/// How the Jacobian's columns are differenced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum JacobianKind {
    /// Central differences of adaptive runs (default): robust where the
    /// objective is rough on the scale of the step (a stick–slip transient).
    #[default]
    Central,
    /// Forward differences of adaptive runs: half the runs of `central`,
    /// a secant of the step's length (the global phase's local search).
    Forward,
    /// Forward differences that replay the nominal run's steps: smooth in
    /// the parameters and half the runs, for objectives that are smooth.
    Replay,
}

/// The default compared bandwidth \[Hz\] ([`CalibrationOptions::bandwidth_hz`]).
pub const DEFAULT_BANDWIDTH_HZ: f64 = 20.0;

/// `bandwidth_hz` in a file: a number, or `"none"` for no filter.
mod bandwidth {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => s.serialize_f64(*x),
            None => s.serialize_str("none"),
        }
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum V {
            N(f64),
            S(String),
        }
        match V::deserialize(d)? {
            V::N(x) => Ok(Some(x)),
            V::S(s) if s == "none" => Ok(None),
            V::S(s) => Err(serde::de::Error::custom(format!(
                "bandwidth_hz = \"{s}\": expected a cut-off in Hz (e.g. 20) or \"none\""
            ))),
        }
    }
}

/// What to fit and how: the `[calibration]` section of a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationOptions {
    /// The free parameters (`[[calibration.parameters]]`).
    pub parameters: Vec<FitParameter>,
    /// Points of the global phase: a seeded Latin hypercube over the bounds
    /// with the start values as its first point, one model run each
    /// (default: 0, meaning max(16, 8·p) for p parameters).
    pub design: usize,
    /// Local Levenberg–Marquardt refinements, from the best distinct points
    /// of the global phase (default: 2).
    pub starts: usize,
    /// Seed of the Latin hypercube and of the drive draws (default: 1).
    pub seed: u64,
    /// Draws of the drive's conditioning error, run at the fit to weight
    /// the samples by how much the drive's uncertainty moves them and to
    /// add it to the intervals (errors in variables; default: 12; 0: the
    /// drive is taken as exact, and the intervals are the plain
    /// linearised ones).
    pub drive_draws: usize,
    /// Compared time window [t_start, t_end] \[s\] of model time (0 = the first sample)
    /// (default: [`super::SETTLING_TIME`] to the last sample).
    pub window: Option<[f64; 2]>,
    /// The compared quantity (default: `mu_bar` when `contact.mode = "rolling"`,
    /// else `force_coefficient`).
    pub compared: Option<Compared>,
    /// The compared bandwidth \[Hz\]: model and measured μ_x are compared
    /// after the same zero-phase low-pass at this cut-off (default: 20;
    /// `None`, `bandwidth_hz = "none"` in a file: sample by sample; see
    /// `compare`). Not used with `compared = "mu_bar"`.
    #[serde(with = "bandwidth")]
    pub bandwidth_hz: Option<f64>,
    /// The measured μ_x compared: `force` (default: F_x over the drive's
    /// F_z), `raw` (F_x/F_z sample by sample) or `filtered`.
    pub target: Target,
    /// Sample weights: `uniform` (default) or `load`.
    pub weighting: Weighting,
    /// Relative tolerance of the model runs inside the fit (default: 1e-9;
    /// docs/decisions.md, "Calibration").
    pub rtol: f64,
    /// Absolute tolerance of the model runs inside the fit (default: 1e-11).
    pub atol: f64,
    /// Difference step in unit-box coordinates, a fraction of each
    /// parameter's range (default: 1e-2: a secant over the roughness a
    /// stick–slip transient gives the objective, docs/decisions.md).
    pub fd_step: f64,
    /// How the Jacobian is differenced: `central` (default) or `replay`.
    pub jacobian: JacobianKind,
    /// Levenberg–Marquardt iterations per start (default: 30).
    pub max_iterations: usize,
    /// Also compute profile-likelihood intervals (default: false).
    pub profile: bool,
    /// Replicates of the parametric bootstrap that refits re-synthesised
    /// tests (default: 0, none; the default intervals already count the
    /// drive's uncertainty, see `drive_error`).
    pub bootstrap: usize,
    /// Warn of a near-singular Jacobian above this condition number (default: 100).
    pub condition_warning: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            parameters: Vec::new(),
            design: 0,
            starts: 2,
            seed: 1,
            drive_draws: 12,
            window: None,
            compared: None,
            bandwidth_hz: Some(DEFAULT_BANDWIDTH_HZ),
            target: Target::Force,
            weighting: Weighting::Uniform,
            rtol: 1e-9,
            atol: 1e-11,
            fd_step: 1e-2,
            jacobian: JacobianKind::Central,
            max_iterations: 30,
            profile: false,
            bootstrap: 0,
            condition_warning: 100.0,
        }
    }
}

impl CalibrationOptions {
    /// Points of the global phase for `p` parameters.
    pub(crate) fn design_points(&self) -> usize {
        if self.design > 0 {
            self.design
        } else {
            (8 * self.parameters.len()).max(16)
        }
    }
}
