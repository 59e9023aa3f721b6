//! What a rolling run writes (as text; files are written by the caller):
//! `passages.csv`, one row per passage; `passage_K.csv`, the time series of
//! passage K; and the `summary.json` record [`RollingSummary`].

use serde::{Deserialize, Serialize};

use super::curve::MeasuredComparison;
use super::{PassageSeries, RollingResult};
use crate::measure::fit::FitResult;
use crate::output::push_csv_row;
use crate::scenario::Scenario;
use crate::solver::Stats;

/// The columns a planar run adds to `passages.csv`, after the 1D ones
/// (whose `mu_bar` is then μ̄_x): α \[deg\], μ̄_y [-], M̄_z \[m\] and the
/// pneumatic trail t_p \[m\] (empty where μ̄_y = 0).
pub(crate) const PLANAR_PASSAGE_COLUMNS: [&str; 4] = ["alpha", "mu_bar_y", "M_z_bar", "trail"];

/// Header of `passages.csv` for N layers, planar or not.
pub(crate) fn passages_header_for(n: usize, measured: bool, planar: bool) -> Vec<String> {
    let mut h: Vec<String> = [
        "index",
        "t_start",
        "t_c",
        "S_x",
        "V_dr",
        "V_T",
        "F_n_mean",
        "h",
        "mu_bar",
        "mu_peak",
        "sliding_fraction",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    h.extend((1..=n).map(|i| format!("E_{i}")));
    h.extend(
        ["E_contact", "energy_residual", "relative_residual", "steps"]
            .iter()
            .map(|s| s.to_string()),
    );
    if planar {
        h.extend(PLANAR_PASSAGE_COLUMNS.iter().map(|s| s.to_string()));
    }
    if measured {
        h.push("mu_x_measured".into());
    }
    h
}

/// `passages.csv`: one row per passage (units in the README).
pub fn passages_csv(r: &RollingResult, measured: Option<&[f64]>) -> String {
    let n = r.passages.first().map_or(0, |p| p.heat_per_layer.len());
    let mut s = passages_header_for(n, measured.is_some(), r.planar).join(",");
    s.push('\n');
    let mut fmt = ryu::Buffer::new();
    let mut row = Vec::new();
    for (k, p) in r.passages.iter().enumerate() {
        row.clear();
        row.extend([
            p.index as f64,
            p.start,
            p.duration,
            p.slip,
            p.drum_speed,
            p.tire_speed,
            p.mean_load,
            p.height,
            p.mu_bar,
            p.peak_coefficient,
            p.sliding_fraction,
        ]);
        row.extend(&p.heat_per_layer);
        row.extend([
            p.contact_heat,
            p.energy_residual,
            p.relative_residual,
            p.stats.steps as f64,
        ]);
        if r.planar {
            row.extend([
                p.slip_angle,
                p.mu_bar_y,
                p.aligning_moment,
                p.trail.unwrap_or(f64::NAN),
            ]);
        }
        if let Some(m) = measured {
            row.push(m[k]);
        }
        push_csv_row(&mut s, &row, &mut fmt);
    }
    s
}

/// `passage_K.csv`: the passage's time series, `tau = t − t_k`.
pub(crate) fn passage_csv(series: &PassageSeries, start: f64) -> String {
    let n = series.layer_velocity.len();
    let mut h: Vec<String> = ["t", "tau", "F_n", "F_T", "mu_T", "dv"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend((1..=n).map(|i| format!("v_{i}")));
    h.extend(["v_b", "deflection", "P_T"].iter().map(|s| s.to_string()));
    if series.lateral.is_some() {
        // the planar passage: the columns above are the x components
        h.extend(["F_y", "mu_y", "dv_y"].iter().map(|s| s.to_string()));
        h.extend((1..=n).map(|i| format!("v_{i}_y")));
        h.extend(
            ["v_b_y", "deflection_y", "x_p", "M_z"]
                .iter()
                .map(|s| s.to_string()),
        );
    }
    let mut s = h.join(",");
    s.push('\n');
    let mut fmt = ryu::Buffer::new();
    let mut row = Vec::new();
    for k in 0..series.t.len() {
        row.clear();
        row.extend([
            series.t[k],
            series.t[k] - start,
            series.load[k],
            series.force[k],
            series.coefficient[k],
            series.slip_velocity[k],
        ]);
        row.extend(series.layer_velocity.iter().map(|v| v[k]));
        row.extend([
            series.sub_block_velocity[k],
            series.deflection[k],
            series.contact_heat_flow[k],
        ]);
        if let Some(l) = &series.lateral {
            row.extend([l.force[k], l.coefficient[k], l.slip_velocity[k]]);
            row.extend(l.layer_velocity.iter().map(|v| v[k]));
            row.extend([
                l.sub_block_velocity[k],
                l.deflection[k],
                l.position[k],
                l.moment[k],
            ]);
        }
        push_csv_row(&mut s, &row, &mut fmt);
    }
    s
}

/// Solver settings and work of a rolling run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RollingSolver {
    /// The integrator's name.
    pub name: String,
    /// Relative tolerance of the passages [-].
    pub rtol: f64,
    /// Absolute tolerance of the passages.
    pub atol: f64,
    /// Summed over all passages.
    pub stats: Stats,
}

/// The measured comparison as recorded.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RollingMeasurement {
    /// Measurement file.
    pub file: String,
    /// Whether the file says it is synthetic.
    pub synthetic: bool,
    /// RMS of μ̄_k − μ_x(t_k) [-].
    pub rms_difference: f64,
    /// Peak of the measurement's Magic Formula fit over the passages' slips [-].
    pub measured_peak: f64,
    /// Slip of the measured peak [-].
    pub measured_peak_slip: f64,
    /// Model peak − measured peak [-].
    pub peak_difference: f64,
    /// Model peak slip − measured peak slip [-].
    pub peak_slip_difference: f64,
    /// The measurement's fit (B, C, D, E, S_h, S_v); null where it did not
    /// converge or does not determine its coefficients (the peak is then the
    /// largest measured μ_x at the passages).
    pub measured_fit: Option<crate::measure::fit::MagicFormula>,
}

impl RollingMeasurement {
    /// The record of the comparison `c` with the measurement `file`.
    pub fn new(file: &str, synthetic: bool, c: &MeasuredComparison) -> Self {
        RollingMeasurement {
            file: file.to_string(),
            synthetic,
            rms_difference: c.rms_difference,
            measured_peak: c.measured_peak,
            measured_peak_slip: c.measured_peak_slip,
            peak_difference: c.peak_difference,
            peak_slip_difference: c.peak_slip_difference,
            measured_fit: c.measured_fit,
        }
    }
}

/// `summary.json` of a rolling run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RollingSummary {
    /// Always `"rolling"` (tells `plot` and `report` what the directory holds).
    pub mode: String,
    /// The version of slushsim that ran.
    pub slushsim_version: String,
    /// Every parameter as run.
    pub scenario: Scenario,
    /// Contact length L_c \[m\].
    pub contact_length: f64,
    /// Revolutions in the run and passages simulated [-].
    pub revolutions: usize,
    /// Passages simulated [-].
    pub passages: usize,
    /// Peak of μ̄(S_x) [-], its slip [-] and revolution index.
    pub mu_bar_peak: f64,
    /// Slip of the peak [-].
    pub mu_bar_peak_slip: f64,
    /// Revolution index of the peak's passage.
    pub mu_bar_peak_index: usize,
    /// dμ̄/dS_x near zero slip [-] and the line's μ̄ at S_x = 0 [-].
    pub slip_stiffness: Option<f64>,
    /// μ̄ of the near-zero-slip line at S_x = 0 [-].
    pub mu_bar_at_zero_slip: Option<f64>,
    /// Largest |energy residual / gross energy| of any passage [-].
    pub max_relative_residual: f64,
    /// Solver settings and work.
    pub solver: RollingSolver,
    /// Wall time of all passages \[s\].
    pub solve_wall_s: f64,
    /// Revolution indices written as passage_K.csv.
    pub recorded_passages: Vec<usize>,
    /// Magic Formula fit of the model's μ̄(S_x) (with S_h, S_v), if it converged.
    pub magic_formula: Option<FitResult>,
    /// Why the fit failed, if it did.
    pub magic_formula_error: Option<String>,
    /// The comparison with a measurement that drove the run.
    pub measurement: Option<RollingMeasurement>,
    /// Everything the run warned about: a passage whose energy budget does
    /// not close, tables that do not cover the run, a measurement without a
    /// Magic Formula fit (absent in summaries written before it existed).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// A planar run's peak μ̄_y and cornering stiffness (docs/model.md §18;
    /// absent for a 1D run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<crate::rolling::LateralSummary>,
}

impl RollingSummary {
    /// The summary of the rolling result `r` of `sc`, run with the integrator `solver_name`.
    pub fn new(sc: &Scenario, r: &RollingResult, solver_name: &str) -> Self {
        let c = &r.curve;
        let solver = crate::rolling::solver_options(&sc.solver);
        RollingSummary {
            mode: "rolling".into(),
            slushsim_version: env!("CARGO_PKG_VERSION").into(),
            scenario: sc.clone(),
            contact_length: r.contact_length,
            revolutions: r.revolutions,
            passages: r.passages.len(),
            mu_bar_peak: c.peak_mu_bar,
            mu_bar_peak_slip: c.peak_slip,
            mu_bar_peak_index: c.peak_index,
            slip_stiffness: c.slip_stiffness,
            mu_bar_at_zero_slip: c.mu_bar_at_zero_slip,
            max_relative_residual: r.max_relative_residual(),
            solver: RollingSolver {
                name: solver_name.into(),
                rtol: solver.rtol(),
                atol: solver.atol(),
                stats: r.stats,
            },
            solve_wall_s: r.solve_wall_s,
            recorded_passages: Vec::new(),
            magic_formula: None,
            magic_formula_error: None,
            measurement: None,
            warnings: residual_warnings(r, &solver)
                .into_iter()
                .chain(lateral_warnings(r))
                .collect(),
            lateral: r.lateral.clone(),
        }
    }
}

/// A cornering stiffness taken from passages away from κ = 0 (combined
/// slip) or beyond the small-angle window (a secant, not the slope at 0).
fn lateral_warnings(r: &RollingResult) -> Vec<String> {
    let Some(l) = r
        .lateral
        .as_ref()
        .filter(|l| l.cornering_stiffness.is_some())
    else {
        return Vec::new();
    };
    let mut w = Vec::new();
    if l.stiffness_max_slip > 0.01 {
        w.push(format!(
            "the cornering stiffness dmu_bar_y/dalpha at alpha -> 0 comes from passages at a longitudinal \
             slip up to |kappa| = {:.3}, not at kappa = 0: it is that of combined slip, not the pure \
             cornering stiffness",
            l.stiffness_max_slip
        ));
    }
    if l.stiffness_max_angle > crate::rolling::curve::CORNERING_ANGLE_WINDOW {
        w.push(format!(
            "the cornering stiffness dmu_bar_y/dalpha at alpha -> 0 comes from passages up to |alpha| = \
             {:.2} deg (fewer than three within {} deg): a secant of the lateral curve, lower in \
             magnitude than the slope at alpha = 0 once the curve saturates",
            l.stiffness_max_angle,
            crate::rolling::curve::CORNERING_ANGLE_WINDOW
        ));
    }
    w
}

/// The passages whose energy budget does not close to the integration
/// error (the continuous run's limit, [`crate::run::residual_limit`]).
pub(crate) fn residual_warnings(
    r: &RollingResult,
    solver: &crate::solver::SolverOptions,
) -> Vec<String> {
    let limit = crate::run::residual_limit(solver);
    let bad: Vec<&crate::rolling::Passage> = r
        .passages
        .iter()
        .filter(|p| p.relative_residual.is_nan() || p.relative_residual.abs() > limit)
        .collect();
    let Some(worst) = bad.iter().copied().max_by(|a, b| {
        a.relative_residual
            .abs()
            .total_cmp(&b.relative_residual.abs())
    }) else {
        return Vec::new();
    };
    vec![format!(
        "the energy budget does not close in {} of {} passages: largest relative residual {:.3e} \
         (passage {}), far above the integration error (limit {limit:.0e} for solver.rtol = {:e}); \
         those passages cannot be trusted: tighten solver.rtol/atol or check the parameters for extreme values",
        bad.len(),
        r.passages.len(),
        worst.relative_residual,
        worst.index,
        solver.rtol()
    )]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rolling::{CurveSummary, LateralSummary};

    /// The cornering stiffness warns when it is not the pure small-angle
    /// slope: passages beyond 1° (a secant) or away from κ = 0.
    #[test]
    fn a_cornering_stiffness_beyond_the_small_angle_window_or_at_slip_warns() {
        let result = |max_angle: f64, max_slip: f64, stiffness: Option<f64>| RollingResult {
            passages: Vec::new(),
            revolutions: 0,
            contact_length: 0.1,
            stats: Default::default(),
            solve_wall_s: 0.0,
            curve: CurveSummary::new(&[]),
            planar: true,
            lateral: Some(LateralSummary {
                peak_mu_bar_y: -0.1,
                peak_slip_angle: 8.0,
                peak_index: 3,
                cornering_stiffness: stiffness,
                mu_bar_y_at_zero_angle: stiffness.map(|_| 0.0),
                stiffness_points: 3,
                stiffness_max_slip: max_slip,
                stiffness_max_angle: max_angle,
            }),
        };
        assert!(lateral_warnings(&result(1.0, 0.0, Some(-0.6))).is_empty());
        let w = lateral_warnings(&result(4.0, 0.0, Some(-0.6)));
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("|alpha| = 4.00 deg") && w[0].contains("secant"),
            "{w:?}"
        );
        let w = lateral_warnings(&result(0.5, 0.2, Some(-0.6)));
        assert!(w.len() == 1 && w[0].contains("|kappa| = 0.200"), "{w:?}");
        assert_eq!(lateral_warnings(&result(4.0, 0.2, Some(-0.6))).len(), 2);
        // no stiffness, nothing to warn about
        assert!(lateral_warnings(&result(4.0, 0.2, None)).is_empty());
    }
}
