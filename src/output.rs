//! Result files: `timeseries.csv` and `summary.json`, written atomically
//! (to a temporary file in the same directory, then renamed), so a failed or
//! interrupted run never leaves a half-written result.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::claims::ClaimCheck;
use crate::run::{Budget, Recorder, RunResult};
use crate::scenario::Scenario;
use crate::solver::Stats;

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .prefix(".slushsim-")
        .suffix(".partial")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    // tempfile creates 0600; results are ordinary files
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(fs::Permissions::from_mode(0o644))?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

pub use crate::csvfmt::push_csv_row;

/// Column names of `timeseries.csv` for N layers, with units (README.md).
pub fn csv_header(n: usize) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    h.extend((1..=n).map(|i| format!("v_{i}")));
    h.extend(["v_b", "V_T", "V_dr", "F_n", "F_T", "mu_T"].map(String::from));
    h.extend((1..=n).map(|i| format!("Q_{i}")));
    h.extend((1..=n).map(|i| format!("E_{i}")));
    h.extend(
        [
            "h",
            "rho",
            "energy_residual",
            "S_x",
            "F_z",
            "q_b",
            "deflection",
        ]
        .map(String::from),
    );
    h.extend((1..=n).map(|i| format!("q_{i}")));
    h.extend(BUDGET_COLUMNS.map(String::from));
    h.extend((0..n).map(|j| format!("P_{j}")));
    h.push("P_T".to_string());
    h
}

/// Cumulative budget integrals \[J\] (MODEL.md section 9), in [`crate::model::QuadLayout`]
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

/// The time series as CSV text; `measured` adds a `mu_x_measured` column.
pub fn timeseries_csv(rec: &Recorder, measured: Option<&[f64]>) -> String {
    let n = rec.v.len();
    let mut s = String::with_capacity(rec.len() * (40 + 5 * n) * 12);
    s.push_str(&csv_header(n).join(","));
    if measured.is_some() {
        s.push_str(",mu_x_measured");
    }
    s.push('\n');
    let mut fmt = ryu::Buffer::new();
    let mut row: Vec<f64> = Vec::with_capacity(16 + 4 * n);
    for k in 0..rec.len() {
        row.clear();
        row.push(rec.t[k]);
        row.extend((0..n).map(|i| rec.v[i][k]));
        row.extend([
            rec.v_b[k],
            rec.tire_speed[k],
            rec.drum_speed[k],
            rec.load[k],
            rec.friction_force[k],
            rec.force_coefficient[k],
        ]);
        row.extend((0..n).map(|i| rec.heat_flow[i][k]));
        row.extend((0..n).map(|i| rec.heat[i][k]));
        row.extend([
            rec.height[k],
            rec.density[k],
            rec.energy_residual[k],
            rec.slip[k],
            rec.wheel_load[k],
            rec.q_b[k],
            rec.deflection[k],
        ]);
        row.extend((0..n).map(|i| rec.q[i][k]));
        row.extend(&rec.budget[k][..7]);
        row.push(rec.mechanical_energy[k]);
        row.extend((0..n).map(|j| rec.interface_heat[j][k]));
        row.push(rec.contact_heat[k]);
        if let Some(m) = measured {
            row.push(m[k]);
        }
        push_csv_row(&mut s, &row, &mut fmt);
    }
    s
}

/// Solver name and work.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SolverSummary {
    pub name: String,
    pub rtol: f64,
    pub atol: f64,
    /// Fixed step \[s\] (rk4 only).
    pub dt: Option<f64>,
    #[serde(flatten)]
    pub stats: Stats,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    pub slushsim_version: String,
    /// The scenario as run, every parameter explicit.
    pub scenario: Scenario,
    /// Largest F_T/F_n over the samples [-].
    pub peak_force_coefficient: f64,
    /// Its time \[s\].
    pub peak_time: f64,
    /// Slip S_x at the peak [-].
    pub peak_slip: f64,
    /// Cumulative heat per layer E_1..E_N \[J\].
    pub heat_per_layer: Vec<f64>,
    /// Energy budget \[J\] and its relative residual.
    pub energy_budget: Budget,
    pub solver: SolverSummary,
    /// Wall time of the integration \[s\].
    pub solve_wall_s: f64,
    /// Number of rows in timeseries.csv.
    pub samples: usize,
    /// The paper's claims C1–C4 on this run.
    pub claims: Vec<ClaimCheck>,
    /// Model against measurement, when a measurement drove the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measurement: Option<Comparison>,
}

/// Model force coefficient F_T/F_n against the measured μ_x = F_x/F_z.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Comparison {
    pub file: String,
    pub synthetic: bool,
    pub cutoff_hz: Option<f64>,
    /// RMS of (F_T/F_n − μ_x) over the output samples [-].
    pub rms_difference: f64,
    /// Largest |F_T/F_n − μ_x| [-].
    pub max_abs_difference: f64,
    /// Peak of the measured μ_x over the samples [-].
    pub measured_peak: f64,
}

impl Comparison {
    pub fn new(
        file: &str,
        synthetic: bool,
        cutoff_hz: Option<f64>,
        model: &[f64],
        measured: &[f64],
    ) -> Self {
        let n = model.len().max(1) as f64;
        let d: Vec<f64> = model.iter().zip(measured).map(|(a, b)| a - b).collect();
        Comparison {
            file: file.to_string(),
            synthetic,
            cutoff_hz,
            rms_difference: (d.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
            max_abs_difference: d.iter().fold(0.0, |a, x| a.max(x.abs())),
            measured_peak: measured.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

impl Summary {
    pub fn new(
        scenario: &Scenario,
        rec: &Recorder,
        res: &RunResult,
        claims: Vec<ClaimCheck>,
    ) -> Self {
        let p = rec.peak_index();
        let rk4 = res.solver == "rk4";
        Summary {
            slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.clone(),
            peak_force_coefficient: rec.force_coefficient[p],
            peak_time: rec.t[p],
            peak_slip: rec.slip[p],
            heat_per_layer: res.heat_per_layer.clone(),
            energy_budget: res.budget,
            solver: SolverSummary {
                name: res.solver.clone(),
                rtol: scenario.solver.rtol,
                atol: scenario.solver.atol,
                dt: rk4.then_some(scenario.solver.dt),
                stats: res.stats,
            },
            solve_wall_s: res.solve_wall_s,
            samples: res.samples,
            claims,
            measurement: None,
        }
    }
}

/// Writes `timeseries.csv` (the text of [`timeseries_csv`]) and
/// `summary.json` into `dir` (created if missing).
pub fn write_results(dir: &Path, csv: &str, summary: &Summary) -> std::io::Result<()> {
    fs::create_dir_all(dir)?;
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("timeseries.csv"), csv.as_bytes())?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    Ok(())
}
