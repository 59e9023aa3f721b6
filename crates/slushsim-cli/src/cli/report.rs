//! `slushsim report DIR`: the HTML report of a results directory, a
//! rolling run, a study or a calibration (a front over `slushsim::report`
//! and the result types' own reports).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use slushsim::figures::render_all;
use slushsim::output::write_atomic;

use super::plot::{PlotArgs, load_results};

#[derive(clap::Args)]
pub struct ReportCmd {
    /// Results directory (timeseries.csv and summary.json).
    dir: PathBuf,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

/// Writes `DIR/report.html` for whatever `DIR` holds.
pub fn run(a: ReportCmd) -> Result<()> {
    if super::rolling::is_rolling_dir(&a.dir) {
        return super::rolling::report(&a.dir);
    }
    if a.dir.join("plan.json").exists() {
        return super::study::report(&a.dir);
    }
    if a.dir.join("calibration.json").exists() {
        return calibration_report(&a.dir, a.quiet);
    }
    let r = load_results(&a.dir)?;
    let figs = render_all(&r, &a.plot.options())?;
    let path = a.dir.join("report.html");
    write_atomic(&path, slushsim::report::html(&r, &figs).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    if !a.quiet {
        outln!("slushsim report: wrote {}", path.display());
    }
    Ok(())
}

/// `slushsim report DIR` of a calibration: the figures and report.html
/// drawn again from its calibration.json.
fn calibration_report(dir: &Path, quiet: bool) -> Result<()> {
    let path = dir.join("calibration.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let c: slushsim::calibrate::Calibration = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a calibration result", path.display()))?;
    let n = slushsim::output::calibration::write_calibration(dir, &c, None, true)?;
    if !quiet {
        outln!(
            "slushsim report: wrote {} and {n} figures",
            dir.join("report.html").display()
        );
    }
    Ok(())
}
