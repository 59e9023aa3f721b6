//! `slushsim run` with `contact.mode = "rolling"` (docs/model.md §17), and
//! `plot` / `report` of a rolling results directory: a thin front over
//! [`slushsim::rolling`].

use std::path::Path;

use anyhow::{Context, Result};

use slushsim::figures::Columns;
use slushsim::figures::rolling::{RollingData, render_rolling};
use slushsim::measure::Measurement;
use slushsim::model::{Model, Signal};
use slushsim::output::write_atomic;
use slushsim::rolling::RollingResult;
use slushsim::rolling::output::RollingSummary;
use slushsim::rolling::set::{RollingInputs, RollingSet};
use slushsim::scenario::Scenario;

use super::{OutDir, check_interrupt};

/// Everything `run` has prepared for a rolling run.
pub struct RollingRun<'a> {
    /// Name of the scenario for messages.
    pub name: &'a str,
    /// The scenario as given (recorded in summary.json).
    pub scenario: &'a Scenario,
    /// The scenario as run (drive and duration from a measurement, if any).
    pub run_scenario: &'a Scenario,
    pub model: &'a Model,
    /// The measurement and its μ_x(t), when one drives the run.
    pub measured: Option<(&'a Measurement, &'a Signal)>,
    pub out: &'a Path,
    /// `--passages`: revolution indices to record.
    pub passages: Option<&'a [usize]>,
    pub quiet: bool,
    pub no_figures: bool,
    /// The plan's warnings (e.g. a table that does not cover the run).
    pub warnings: &'a [String],
}

/// Runs the rolling contact and writes passages.csv, passage_K.csv,
/// summary.json, mu_bar.tir and the figures ([`RollingSet`]): into a
/// temporary result set moved into place when complete ([`OutDir`], as
/// `run --out`), so a failed or interrupted rolling run leaves `--out` as
/// it was, and a new one replaces the whole set.
pub fn run(a: RollingRun) -> Result<()> {
    let dir = OutDir::prepare(a.out)?;
    let set = RollingSet::new(&RollingInputs {
        name: a.name,
        scenario: a.scenario,
        run_scenario: a.run_scenario,
        model: a.model,
        measured: a.measured,
        passages: a.passages,
        warnings: a.warnings,
    })?;
    set.write_files(dir.path())
        .with_context(|| format!("cannot write into {}", dir.path().display()))?;
    let figures = if a.no_figures {
        None
    } else {
        check_interrupt(" before the figures")?;
        Some(write_figures(dir.path(), &set.figure_data()?)?)
    };
    check_interrupt(" before the results were moved into place")?;
    dir.commit()?;
    super::print_warnings(&set.summary.warnings);
    // the fit's quality (a poor fit, structured residuals, a missed peak,
    // E > 1) marks mu_bar.tir: say so (summary.json has them in magic_formula)
    if let Some(f) = set.summary.magic_formula.as_ref().filter(|f| f.poor()) {
        let lines: Vec<String> = f
            .warnings
            .iter()
            .map(|w| format!("the Magic Formula fit of mu_bar(S_x): {w}"))
            .chain(["mu_bar.tir is marked DO NOT USE AS IS".to_string()])
            .collect();
        super::print_warnings(&lines);
    }
    if !a.quiet {
        print_summary(
            &a,
            &set.result,
            &set.summary,
            &set.summary.recorded_passages,
            figures,
        );
    }
    Ok(())
}

fn print_summary(
    a: &RollingRun,
    r: &RollingResult,
    s: &RollingSummary,
    picks: &[usize],
    figures: Option<usize>,
) {
    match a.measured {
        Some((m, _)) => outln!(
            "slushsim: {}, rolling contact, driven by {}{}",
            a.name,
            m.source,
            if m.synthetic { " (SYNTHETIC)" } else { "" }
        ),
        None => outln!("slushsim: {}, rolling contact", a.name),
    }
    let st = &r.stats;
    outln!(
        "  {} passages of {} revolutions (contact length {:.4} m); solver {}: {} steps ({} rejected), {} rhs, {} Jacobian evaluations, {:.4} s",
        r.passages.len(),
        r.revolutions,
        r.contact_length,
        s.solver.name,
        st.steps,
        st.rejected_steps,
        st.rhs_evals,
        st.jacobian_evals,
        r.solve_wall_s
    );
    outln!(
        "  peak mu_bar = {:.4} at S_x = {:.4} (passage {})",
        s.mu_bar_peak,
        s.mu_bar_peak_slip,
        s.mu_bar_peak_index
    );
    if let Some(l) = &s.lateral {
        outln!(
            "  peak mu_bar_y = {:.4} at alpha = {:.3} deg (passage {}); cornering stiffness at alpha -> 0: {}",
            l.peak_mu_bar_y,
            l.peak_slip_angle,
            l.peak_index,
            match l.cornering_stiffness {
                Some(k) => format!(
                    "dmu_bar_y/dalpha = {k:.4} 1/rad ({} passages)",
                    l.stiffness_points
                ),
                None => "none (the passages' slip angles do not spread)".into(),
            }
        );
        if let Some(p) = r.passages.iter().find(|p| p.index == l.peak_index) {
            outln!(
                "  at that passage: mu_bar_x = {:.4}, M_z_bar = {:.4e} m, pneumatic trail {}",
                p.mu_bar,
                p.aligning_moment,
                p.trail
                    .map_or("none".to_string(), |t| format!("{:.3} mm", t * 1e3))
            );
        }
    }
    if let (Some(k), Some(z)) = (s.slip_stiffness, s.mu_bar_at_zero_slip) {
        outln!(
            "  slip stiffness near zero slip {k:.4}, mu_bar at S_x = 0: {z:.4}{}",
            if z.abs() > 0.01 {
                " (offset of the ground-referenced layer damping)"
            } else {
                ""
            }
        );
    }
    print_fit_and_measurement(s);
    outln!(
        "  energy budget: largest relative residual of a passage {:.3e}",
        s.max_relative_residual
    );
    let names: Vec<String> = picks.iter().map(|k| format!("passage_{k}.csv")).collect();
    outln!(
        "  wrote {}/passages.csv, {}, summary.json{}",
        a.out.display(),
        names.join(", "),
        if s.magic_formula.is_some() {
            ", mu_bar.tir"
        } else {
            ""
        }
    );
    if let Some(k) = figures {
        outln!(
            "  drew {k} figures into {}/figures (PNG and SVG)",
            a.out.display()
        );
    }
}

/// The summary's lines on the Magic Formula fit of μ̄ and the measurement.
fn print_fit_and_measurement(s: &RollingSummary) {
    match &s.magic_formula {
        Some(f) => {
            let c = &f.coefficients;
            outln!(
                "  Magic Formula fit of mu_bar: B = {:.3}, C = {:.3}, D = {:.4}, E = {:.3}, S_h = {:.5}, S_v = {:.4} (RMS {:.5})",
                c.b,
                c.c,
                c.d,
                c.e,
                c.sh,
                c.sv,
                f.rms
            );
        }
        None => outln!(
            "  Magic Formula fit of mu_bar failed: {}",
            s.magic_formula_error.as_deref().unwrap_or("")
        ),
    }
    if let Some(m) = &s.measurement {
        outln!(
            "  against the measurement{}: RMS(mu_bar - mu_x) = {:.4}; peaks: model {:.4} at S_x = {:.4}, measured fit {:.4} at S_x = {:.4} (difference {:+.4})",
            if m.synthetic { " (synthetic)" } else { "" },
            m.rms_difference,
            s.mu_bar_peak,
            s.mu_bar_peak_slip,
            m.measured_peak,
            m.measured_peak_slip,
            m.peak_difference
        );
    }
}

fn write_figures(dir: &Path, data: &RollingData) -> Result<usize> {
    let figs = render_rolling(data)?;
    let fdir = dir.join("figures");
    std::fs::create_dir_all(&fdir).with_context(|| format!("cannot create {}", fdir.display()))?;
    for f in &figs {
        write_atomic(&fdir.join(format!("{}.png", f.name)), &f.png)?;
        write_atomic(&fdir.join(format!("{}.svg", f.name)), f.svg.as_bytes())?;
    }
    Ok(figs.len())
}

/// Whether `dir/summary.json` is a rolling run's.
pub fn is_rolling_dir(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("mode").and_then(|m| m.as_str()) == Some("rolling"))
}

fn read(dir: &Path, name: &str) -> Result<String> {
    let p = dir.join(name);
    std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))
}

fn load(dir: &Path) -> Result<RollingData> {
    let summary: RollingSummary = serde_json::from_str(&read(dir, "summary.json")?)
        .with_context(|| format!("{}/summary.json is not a rolling summary", dir.display()))?;
    let passages = Columns::parse(&read(dir, "passages.csv")?, "passages.csv")?;
    let mut series = Vec::new();
    for &k in &summary.recorded_passages {
        let name = format!("passage_{k}.csv");
        series.push((k, Columns::parse(&read(dir, &name)?, &name)?));
    }
    Ok(RollingData {
        summary,
        passages,
        series,
    })
}

/// `slushsim plot DIR` of a rolling run.
pub fn plot(dir: &Path) -> Result<()> {
    let k = write_figures(dir, &load(dir)?)?;
    outln!(
        "slushsim plot: drew {k} figures into {}/figures (PNG and SVG)",
        dir.display()
    );
    Ok(())
}

/// `slushsim report DIR` of a rolling run.
pub fn report(dir: &Path) -> Result<()> {
    let data = load(dir)?;
    let figs = render_rolling(&data)?;
    let tir = std::fs::read_to_string(dir.join("mu_bar.tir")).ok();
    let html = slushsim::report::rolling_html(&data.summary, tir.as_deref(), &figs);
    let path = dir.join("report.html");
    write_atomic(&path, html.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    outln!("slushsim report: wrote {}", path.display());
    Ok(())
}
