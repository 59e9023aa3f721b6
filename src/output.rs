//! Result files: `timeseries.csv` and `summary.json`, written atomically
//! (to a temporary file in the same directory, then renamed), so a failed or
//! interrupted run never leaves a half-written result.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::claims::ClaimCheck;
use crate::model::ThermalCoupling;
use crate::model::thermal::{Thermal, melt_out_times};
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
    h.extend(melt_header(n));
    h
}

/// The melting columns (MODEL.md section 16): ice mass fraction `ice_i` [-]
/// and temperature `T_i` [°C] of every layer, `melted_mass` \[kg\], and
/// `heat_carried_out` \[J\], the sensible heat the slush that left took along.
pub fn melt_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = (1..=n).map(|i| format!("ice_{i}")).collect();
    h.extend((1..=n).map(|i| format!("T_{i}")));
    h.extend(["melted_mass", "heat_carried_out"].map(String::from));
    h
}

/// The melting values of sample `k`, in [`melt_header`] order.
pub fn push_melt_row(row: &mut Vec<f64>, rec: &Recorder, k: usize) {
    let n = rec.ice.len();
    row.extend((0..n).map(|i| rec.ice[i][k]));
    row.extend((0..n).map(|i| rec.temperature[i][k]));
    row.extend([rec.melted_mass[k], rec.heat_out[k]]);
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
        push_melt_row(&mut row, rec, k);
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
    /// Melting of the slush's ice (MODEL.md section 16); absent in
    /// summaries written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub melting: Option<MeltSummary>,
}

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

    /// From the recorded samples of a run of `scenario`.
    pub fn new(scenario: &Scenario, rec: &Recorder) -> Self {
        let law = Thermal::new(&scenario.thermal);
        let last = rec.len().saturating_sub(1);
        let c = &scenario.column;
        let m0 = scenario.thermal.ice_fraction
            * c.density_initial.min(c.density_max)
            * scenario.sub_block.contact_area
            * rec.height.first().copied().unwrap_or(c.height_initial);
        MeltSummary {
            coupling: scenario.thermal.coupling,
            ice_fraction_initial: law.phi0,
            ice_mass_initial: m0,
            melt_out_time: melt_out_times(&law, &rec.t, &rec.melt_progress),
            melted_mass: rec.melted_mass.get(last).copied().unwrap_or(0.0),
            heat_carried_out: rec.heat_out.get(last).copied().unwrap_or(0.0),
            final_temperature: rec
                .temperature
                .iter()
                .map(|t| t.get(last).copied().unwrap_or(0.0))
                .collect(),
        }
    }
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
            melting: Some(MeltSummary::new(scenario, rec)),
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
