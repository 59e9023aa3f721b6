//! Result files: `timeseries.csv` (streamed as the run goes, [`stream`];
//! its columns defined once in [`columns`]) and `summary.json`
//! ([`Summary`]), written into a temporary directory next to the target and
//! moved into place when complete ([`resultdir`]), so a failed or interrupted
//! run never leaves a half-written or mixed result set; single files are
//! written atomically ([`write_atomic`]).

pub mod calibration;
pub mod columns;
pub mod compare;
pub mod convergence;
pub mod lateral;
pub mod measurement;
pub mod melt;
pub mod resultdir;
pub mod stream;
pub mod table;

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::claims::{ClaimCheck, Direction};
use crate::run::{Budget, Recorder, RunResult};

use crate::scenario::Scenario;
use crate::solver::Stats;
pub use columns::{BUDGET_COLUMNS, Quantity, TableShape, columns_of, csv_header};
pub use compare::{Comparison, ComparisonTracker, MeasuredMu};
pub use lateral::{LateralRunSummary, LateralTracker};
pub use melt::MeltSummary;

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

/// Writes the figures into `dir/figures` (created if missing), each as
/// `NAME.png` and `NAME.svg`, each file atomically; returns how many figures.
pub fn write_figures(dir: &Path, figs: &[crate::figures::Figure]) -> std::io::Result<usize> {
    let fdir = dir.join("figures");
    fs::create_dir_all(&fdir).map_err(|e| {
        std::io::Error::new(e.kind(), format!("cannot create {}: {e}", fdir.display()))
    })?;
    for f in figs {
        write_atomic(&fdir.join(format!("{}.png", f.name)), &f.png)?;
        write_atomic(&fdir.join(format!("{}.svg", f.name)), f.svg.as_bytes())?;
    }
    Ok(figs.len())
}

/// Appends one CSV row of numbers, each in the shortest form that reads back
/// to the same f64 (ryu: several times faster than `core::fmt` on the 770 000
/// numbers of a reference run).
pub(crate) fn push_csv_row(s: &mut String, row: &[f64], fmt: &mut ryu::Buffer) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        s.push_str(fmt.format(*v));
    }
    s.push('\n');
}

/// The time series of a [`Recorder`] as CSV text (the columns of
/// [`columns::timeseries_columns`]); `measured` adds a `mu_x_measured`
/// column. For runs of any length, stream with [`stream::CsvStream`] instead.
pub(crate) fn timeseries_csv(rec: &Recorder, measured: Option<&[f64]>) -> String {
    let n = rec.v.len();
    let cols = columns::timeseries_columns(n);
    let mut s = String::with_capacity(rec.len() * cols.len() * 20);
    s.push_str(&csv_header(n).join(","));
    if measured.is_some() {
        s.push_str(",mu_x_measured");
    }
    s.push('\n');
    let mut fmt = crate::csvfmt::Numbers::new();
    let mut row: Vec<f64> = Vec::with_capacity(cols.len() + 1);
    for k in 0..rec.len() {
        row.clear();
        row.extend(cols.iter().map(|c| recorded(rec, c.quantity, k)));
        if let Some(m) = measured {
            row.push(m[k]);
        }
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            s.push_str(fmt.format(*v));
        }
        s.push('\n');
    }
    s
}

/// Sample `k` of a quantity as a [`Recorder`] holds it.
fn recorded(rec: &Recorder, q: Quantity, k: usize) -> f64 {
    use Quantity::*;
    match q {
        Time => rec.t[k],
        LayerVelocity(i) => rec.v[i][k],
        SubBlockVelocity => rec.v_b[k],
        TireSpeed => rec.tire_speed[k],
        DrumSpeed => rec.drum_speed[k],
        SubBlockLoad => rec.load[k],
        FrictionForce => rec.friction_force[k],
        ForceCoefficient => rec.force_coefficient[k],
        HeatFlow(i) => rec.heat_flow[i][k],
        Heat(i) => rec.heat[i][k],
        Height => rec.height[k],
        Density => rec.density[k],
        EnergyResidual => rec.energy_residual[k],
        Slip => rec.slip[k],
        WheelLoad => rec.wheel_load[k],
        SubBlockPosition => rec.q_b[k],
        Deflection => rec.deflection[k],
        LayerPosition(i) => rec.q[i][k],
        Budget(j) => rec.budget[k][j],
        MechanicalEnergy => rec.mechanical_energy[k],
        InterfaceHeat(j) => rec.interface_heat[j][k],
        ContactHeat => rec.contact_heat[k],
        Ice(i) => rec.ice[i][k],
        Temperature(i) => rec.temperature[i][k],
        MeltedMass => rec.melted_mass[k],
        HeatCarriedOut => rec.heat_out[k],
        // a Recorder keeps the 1D columns only (timeseries_csv writes those);
        // a planar run's lateral columns are in a TableRecorder or the stream
        SlipAngle
        | LayerLateralVelocity(_)
        | SubBlockLateralVelocity
        | LateralForce
        | LateralCoefficient
        | LateralSlipVelocity
        | LateralDeflection
        | SubBlockLateralPosition => f64::NAN,
    }
}

/// Solver name and work.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SolverSummary {
    /// The integrator's name (`solver.method`).
    pub name: String,
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance (in the state's units).
    pub atol: f64,
    /// Fixed step \[s\] (rk4 only).
    pub dt: Option<f64>,
    /// Work done: steps, rejections, evaluations (flattened into the object).
    #[serde(flatten)]
    pub stats: Stats,
}

/// `summary.json`. Fields added after the first release carry
/// `#[serde(default)]`, so older summaries still read.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// The version of slushsim that ran.
    pub slushsim_version: String,
    /// The scenario as run, every parameter explicit (resolved: no value is
    /// left to a default), so that running it again gives the same results.
    pub scenario: Scenario,
    /// Extreme of F_T/F_n by magnitude, with its sign, located on the
    /// solution (accepted steps and their dense output) [-].
    pub peak_force_coefficient: f64,
    /// Its time \[s\].
    pub peak_time: f64,
    /// Slip S_x at the peak [-].
    pub peak_slip: f64,
    /// `traction` (F_T/F_n > 0 at the peak) or `braking`.
    #[serde(default)]
    pub peak_direction: Direction,
    /// Cumulative heat per layer E_1..E_N \[J\].
    pub heat_per_layer: Vec<f64>,
    /// Energy budget \[J\] and its relative residual.
    pub energy_budget: Budget,
    /// The integrator, its tolerances and its work.
    pub solver: SolverSummary,
    /// Wall time of the integration \[s\].
    pub solve_wall_s: f64,
    /// Number of rows in timeseries.csv.
    pub samples: usize,
    /// The paper's claims C1–C4 on this run.
    pub claims: Vec<ClaimCheck>,
    /// Doubts about this run (energy residual far above the integration
    /// error, a measurement with gaps, ignored settings); empty when none.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Model against measurement, when a measurement drove the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measurement: Option<Comparison>,
    /// Melting of the slush's ice (docs/model.md §16); absent in
    /// summaries written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub melting: Option<MeltSummary>,
    /// A planar run's peak μ_y and cornering stiffness (docs/model.md §18;
    /// absent for a 1D run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral: Option<LateralRunSummary>,
}

impl Summary {
    /// The summary of a run of `scenario` (recorded as given: pass the
    /// resolved scenario, [`Scenario::resolved`]).
    pub fn new(scenario: &Scenario, res: &RunResult) -> Self {
        let rk4 = res.solver == "rk4";
        Summary {
            slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.clone(),
            peak_force_coefficient: res.peak.force_coefficient,
            peak_time: res.peak.t,
            peak_slip: res.peak.slip,
            peak_direction: res.peak.direction,
            heat_per_layer: res.heat_per_layer.clone(),
            energy_budget: res.budget,
            solver: SolverSummary {
                name: res.solver.clone(),
                rtol: scenario.solver.rtol(),
                atol: scenario.solver.atol(),
                dt: rk4.then_some(scenario.solver.dt),
                stats: res.stats,
            },
            solve_wall_s: res.solve_wall_s,
            samples: res.samples,
            claims: res.claims.clone(),
            warnings: res.warnings.clone(),
            measurement: None,
            melting: Some(MeltSummary::new(scenario, res)),
            lateral: None,
        }
    }

    /// The summary as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Model, ModelParams};
    use crate::run::{Observer, Observers, RunOptions, run};
    use crate::solver::SolverOptions;

    /// The text of a [`Recorder`] (a study's kept `runs/<i>/timeseries.csv`)
    /// is, byte for byte, the file the stream writes for a plain run, and
    /// every row has one field per header name; `measured` adds its value
    /// as the last field of each row.
    #[test]
    fn a_recorders_timeseries_is_the_streamed_file_row_by_row() {
        let opts = RunOptions {
            duration: 0.02,
            output_interval: 1e-3,
        };
        let model = Model::new(ModelParams::default(), opts.duration).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("timeseries.csv");
        let mut stream =
            stream::CsvStream::create(&path, TableShape::of(&model), Vec::new()).unwrap();
        let mut rec = Recorder::default();
        {
            let list: Vec<&mut dyn Observer> = vec![&mut stream, &mut rec];
            run(
                &model,
                &opts,
                &SolverOptions::default(),
                &mut Observers(list),
            )
            .unwrap();
        }
        stream.finish().unwrap();
        let streamed = std::fs::read_to_string(&path).unwrap();
        let text = timeseries_csv(&rec, None);
        assert_eq!(rec.len(), 21);
        let (a, b): (Vec<&str>, Vec<&str>) = (text.lines().collect(), streamed.lines().collect());
        assert_eq!(a.len(), 22, "a header and 21 rows");
        assert_eq!(a.len(), b.len());
        let width = a[0].split(',').count();
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "line {}", k + 1);
            // no empty field: a misplaced comma would leave one
            assert!(
                x.split(',').count() == width && x.split(',').all(|f| !f.is_empty()),
                "line {}: {x}",
                k + 1
            );
        }
        assert_eq!(text, streamed);
        // the measured column: one more header name and one more field a row
        let m: Vec<f64> = (0..rec.len()).map(|k| 0.25 + k as f64).collect();
        let with = timeseries_csv(&rec, Some(&m));
        let lines: Vec<&str> = with.lines().collect();
        assert_eq!(lines[0], format!("{},mu_x_measured", b[0]));
        for (k, line) in lines[1..].iter().enumerate() {
            assert_eq!(*line, format!("{},{}", b[k + 1], 0.25 + k as f64));
        }
    }
}
