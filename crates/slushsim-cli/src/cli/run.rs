//! `slushsim run`: scenario → checks → run streaming into a temporary
//! result set → summary and figures → the set moved into place.
//!
//! In order: [`plan`] reads the scenario, applies `--set` and the
//! flags (and, with a measurement, its drive); [`preflight`] checks what
//! could otherwise only fail after the solve (figure options, the output's
//! size, the solver's memory, a writable `--out`); [`execute`] runs with the
//! CSV streamed to disk and a bounded copy kept for the figures;
//! [`write_set`] adds `summary.json` and the figures; then the set replaces
//! `--out` as a whole.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use slushsim::figures::render_all;
use slushsim::model::Model;
use slushsim::output::stream::{CsvStream, FigureData, estimate_csv_bytes};
use slushsim::output::{ComparisonTracker, LateralTracker, Summary, TableShape, columns_of};
use slushsim::run::{Observer, Observers, RunError, RunResult, Sample};
use slushsim::scenario::Scenario;
use slushsim::setup::RunSetup;
use slushsim::solver::{Method, working_memory_bytes, working_memory_parts};

use super::import::{DriveArgs, ImportArgs};
use super::plot::{PlotArgs, write_figures};
use super::{Interrupted, OutDir, check_interrupt, num};

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML); without it the reference scenario of docs/model.md §11 runs.
    scenario: Option<PathBuf>,
    /// Directory for the results; a run replaces the whole directory (an existing one must hold only an earlier run's results).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Set a scenario key, SECTION.KEY=VALUE (repeatable; e.g. --set friction.mu_v0=0.35 --set column.layers=18), validated as in a file.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Override solver.method.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Override solver.rtol (from 1e-14 to 1e-2), or `default` to unset it: the contact mode's default (1e-8, rolling contact 1e-7).
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance)]
    rtol: Option<Tolerance>,
    /// Override solver.atol (state units m, m/s; from 1e-20 to 1e-3), or `default` to unset it (1e-10, rolling contact 1e-9).
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance)]
    atol: Option<Tolerance>,
    /// Override solver.dt, the rk4 step (s).
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Override run.duration (s); with a measurement, run only its first DURATION seconds.
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// Drive the model with this measurement CSV (as [measurement] file = ... in a scenario).
    #[arg(long)]
    drive: Option<PathBuf>,
    #[command(flatten)]
    import: ImportArgs,
    #[command(flatten)]
    conditioning: DriveArgs,
    /// With a measurement: compare model and measured mu_x from this time on (s) [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    compare_from: Option<f64>,
    /// Refuse runs whose timeseries.csv would exceed this size (GB).
    #[arg(long, default_value_t = 4.0)]
    max_output_gb: f64,
    /// Refuse runs whose solver would need more working memory than this (GB).
    #[arg(long, default_value_t = 4.0)]
    max_memory_gb: f64,
    /// Print nothing but warnings and errors (and no progress bar).
    #[arg(long, short)]
    quiet: bool,
    /// Do not draw DIR/figures.
    #[arg(long)]
    no_figures: bool,
    #[command(flatten)]
    plot: PlotArgs,
    /// Override contact.mode: continuous (the paper) or rolling (one passage per wheel revolution).
    #[arg(long, value_enum)]
    contact: Option<slushsim::model::ContactMode>,
    /// Rolling contact: passages (revolution indices) to write as passage_K.csv [default: first, nearest the mu_bar peak, last].
    #[arg(long, value_delimiter = ',')]
    passages: Option<Vec<usize>>,
}

/// The file's scenario with `--set` and the flags applied, in that order.
fn scenario_with_overrides(a: &RunArgs) -> Result<(Scenario, String)> {
    let (mut sc, name) = super::load_scenario(a.scenario.as_deref(), &a.set)?;
    if let Some(m) = a.method {
        sc.solver.method = m;
    }
    if let Some(v) = a.rtol {
        sc.solver.rtol = v.value();
    }
    if let Some(v) = a.atol {
        sc.solver.atol = v.value();
    }
    if let Some(v) = a.dt {
        sc.solver.dt = v;
    }
    if let Some(v) = a.drum_radius() {
        sc.drive.drum_radius = v;
    }
    if let Some(c) = a.contact {
        sc.contact.mode = c;
    }
    if let Some(f) = &a.drive {
        sc.measurement = Some(slushsim::setup::file_source(&f.display().to_string()));
    }
    if a.import.is_set() || a.compare_from.is_some() || a.conditioning.conditioning.is_some() {
        let Some(ms) = sc.measurement.as_mut() else {
            bail!(
                "--column, --unit, --dynamic-radius, --drum-radius, --cutoff, --conditioning and \
                 --compare-from need a measurement (--drive FILE)"
            );
        };
        let o = a.import.options()?;
        ms.columns.extend(o.columns);
        ms.units.extend(o.units);
        ms.dynamic_radius = a.import.dynamic_radius.or(ms.dynamic_radius);
        ms.cutoff_hz = a.import.cutoff.or(ms.cutoff_hz);
        ms.compare_from = a.compare_from.or(ms.compare_from);
        ms.delimiter = o.delimiter.or(ms.delimiter);
        ms.decimal_comma = o.decimal_comma.or(ms.decimal_comma);
        a.conditioning.apply(ms);
    }
    Ok((sc, name))
}

impl RunArgs {
    fn drum_radius(&self) -> Option<f64> {
        self.import.drum_radius
    }
}

/// The run's plan: the CLI's scenario (file, `--set`, flags) planned by the
/// library ([`RunSetup::new`], the same steps the Python package takes).
fn plan(a: &RunArgs) -> Result<RunSetup> {
    let (sc, name) = scenario_with_overrides(a)?;
    let base = a
        .scenario
        .as_deref()
        .and_then(Path::parent)
        .unwrap_or(Path::new(""));
    let plan = RunSetup::new(sc, name, base, a.drive.is_some(), a.duration)?;
    if let Some(d) = &plan.driven {
        for w in &d.m.warnings {
            eprintln!(
                "slushsim: warning: {}: {}",
                d.m.source,
                super::hints::warning(w)
            );
        }
    }
    Ok(plan)
}

/// `x` rounded up to two significant digits.
fn round_up(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor() - 1.0);
    let r = (x / p).ceil() * p;
    format!("{r:.12e}").parse().unwrap_or(r)
}

/// A size in bytes for messages: GB, MB or kB with one decimal (so that a
/// need and a limit below 1 MB do not both print as 0.1 MB).
fn size_text(bytes: f64) -> String {
    if bytes >= 1e9 {
        format!("{:.1} GB", bytes / 1e9)
    } else if bytes >= 1e6 {
        format!("{:.1} MB", bytes / 1e6)
    } else {
        format!("{:.1} kB", bytes / 1e3)
    }
}

/// What can only fail after the solve, checked before it.
fn preflight(a: &RunArgs, p: &RunSetup) -> Result<OutDir> {
    let n = p.model.layers();
    let ro = &p.run_sc.run;
    if !a.no_figures {
        a.plot
            .options()
            .validate(n, ro.duration)
            .map_err(|e| anyhow::anyhow!(super::plot::flag_message(&e)))?;
    }
    let dim = p.model.dim();
    let mem = working_memory_bytes(p.run_sc.solver.method, dim) as f64;
    if mem > a.max_memory_gb * 1e9 {
        bail!(
            "the {} solver would need about {} of working memory for {} layers ({dim} states: {}); \
             the limit is {} (--max-memory-gb): use fewer layers (column.layers) or raise the limit",
            p.run_sc.solver.method.name(),
            size_text(mem),
            n,
            working_memory_parts(p.run_sc.solver.method),
            size_text(a.max_memory_gb * 1e9)
        );
    }
    let dir = OutDir::prepare(&a.out)?;
    let rows = ro.sample_count();
    let cols = columns_of(TableShape::of(&p.model)).len() + usize::from(p.driven.is_some());
    let est = estimate_csv_bytes(rows, cols) as f64;
    let limit = a.max_output_gb * 1e9;
    let free = dir.free_bytes().map(|b| b as f64 * 0.95);
    let room = free.map_or(limit, |f| f.min(limit));
    if est > room {
        let interval = round_up(ro.output_interval * est / room);
        let why = match free {
            Some(f) if f < limit => {
                format!(
                    "the {} free on the disk of {}",
                    size_text(f),
                    a.out.display()
                )
            }
            _ => format!("the limit of {} (--max-output-gb)", size_text(limit)),
        };
        bail!(
            "timeseries.csv would be about {} ({rows} rows of {cols} columns: run.duration {} s every \
             run.output_interval {} s), more than {why}; choose run.output_interval >= {} s or a shorter \
             run.duration (e.g. --set run.output_interval={}), or raise --max-output-gb",
            size_text(est),
            num(ro.duration),
            num(ro.output_interval),
            num(interval),
            num(interval)
        );
    }
    Ok(dir)
}

/// Shows a progress bar on a terminal for runs that take more than a
/// moment, and stops the run on Ctrl-C / SIGTERM.
struct Progress {
    show: bool,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Observer for Progress {
    fn on_sample(
        &mut self,
        _model: &Model,
        _sample: &Sample,
    ) -> Result<(), slushsim::run::ObserverError> {
        Ok(())
    }
    fn on_progress(&mut self, t: f64, t_end: f64) {
        if !self.show {
            return;
        }
        if self.bar.is_none() && self.started.elapsed().as_secs_f64() > 0.5 {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(1000),
                indicatif::ProgressDrawTarget::stderr(),
            );
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "  {bar:40} {percent:>3}%  {msg}  elapsed {elapsed}, remaining ~{eta}",
                )
                .expect("valid template"),
            );
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * t / t_end) as u64);
            b.set_message(format!("t = {t:.4} of {t_end} s"));
        }
    }
    fn interrupted(&self) -> bool {
        super::interrupted()
    }
}

/// What the run produced besides the files.
struct Outcome {
    res: RunResult,
    figures: Option<FigureData>,
    comparison: Option<ComparisonTracker>,
    lateral: Option<LateralTracker>,
    csv_bytes: u64,
}

/// The run, with the CSV streamed into the temporary set.
fn execute(a: &RunArgs, p: &RunSetup, dir: &OutDir) -> Result<Outcome> {
    let shape = TableShape::of(&p.model);
    let path = dir.path().join("timeseries.csv");
    let mut csv = CsvStream::create(&path, shape, p.extra())
        .with_context(|| format!("cannot write {}", path.display()))?;
    let mut figures = (!a.no_figures).then(|| FigureData::new(shape, p.extra()));
    let mut comparison = p.comparison();
    let mut lateral = p.lateral();
    let mut progress = Progress {
        show: !a.quiet && std::io::stderr().is_terminal(),
        started: Instant::now(),
        bar: None,
    };
    let res = {
        let mut list: Vec<&mut dyn Observer> = vec![&mut csv, &mut progress];
        if let Some(f) = figures.as_mut() {
            list.push(f);
        }
        if let Some(c) = comparison.as_mut() {
            list.push(c);
        }
        if let Some(l) = lateral.as_mut() {
            list.push(l);
        }
        slushsim::run::run(
            &p.model,
            &p.run_sc.run,
            &p.run_sc.solver,
            &mut Observers(list),
        )
    };
    progress.finish();
    let res = match res {
        Err(RunError::Interrupted { t }) => {
            return Err(Interrupted(format!(" at t = {t:.4} s")).into());
        }
        r => r.with_context(|| format!("run of {} failed; no results were written", p.name))?,
    };
    let csv_bytes = csv
        .finish()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(Outcome {
        res,
        figures,
        comparison,
        lateral,
        csv_bytes,
    })
}

/// `summary.json` and the figures, into the temporary set.
fn write_set(
    p: &RunSetup,
    dir: &OutDir,
    o: &Outcome,
    plot: &PlotArgs,
) -> Result<(Summary, Option<usize>)> {
    let summary = p.summary(&o.res, o.comparison.as_ref(), o.lateral.as_ref());
    std::fs::write(dir.path().join("summary.json"), summary.to_json())
        .context("cannot write summary.json")?;
    if let Some(f) = &o.figures {
        check_interrupt(" before the figures")?;
        let r = slushsim::figures::Results {
            columns: f.columns(),
            summary: summary.clone(),
        };
        let figs = render_all(&r, &plot.options())?;
        check_interrupt(" while drawing the figures")?;
        let k = write_figures(dir.path(), &figs)?;
        return Ok((summary, Some(k)));
    }
    Ok((summary, None))
}

/// `--rtol` / `--atol`: a number, or `default` (unset: the contact mode's default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    Default,
    Value(f64),
}

impl Tolerance {
    fn value(self) -> Option<f64> {
        match self {
            Tolerance::Default => None,
            Tolerance::Value(v) => Some(v),
        }
    }
}

fn tolerance(s: &str) -> std::result::Result<Tolerance, String> {
    if s.trim() == "default" {
        return Ok(Tolerance::Default);
    }
    s.trim().parse().map(Tolerance::Value).map_err(|_| {
        format!("`{s}` is not a number or `default` (the contact mode's default tolerance)")
    })
}

pub fn run(a: RunArgs) -> Result<()> {
    super::catch_interrupts();
    let plan = plan(&a)?;
    if plan.run_sc.contact.mode == slushsim::model::ContactMode::Rolling {
        return super::rolling::run(super::rolling::RollingRun {
            name: &plan.name,
            scenario: &plan.recorded,
            run_scenario: &plan.run_sc,
            model: &plan.model,
            measured: plan.driven.as_ref().map(|d| (&d.m, &d.mu_signal)),
            out: &a.out,
            passages: a.passages.as_deref(),
            quiet: a.quiet,
            no_figures: a.no_figures,
            warnings: &plan.warnings,
        });
    }
    if a.passages.is_some() {
        bail!("--passages needs rolling contact (contact.mode = \"rolling\" or --contact rolling)");
    }
    let dir = preflight(&a, &plan)?;
    let out = execute(&a, &plan, &dir)?;
    let (summary, figures) = write_set(&plan, &dir, &out, &a.plot)?;
    check_interrupt(" before the results were moved into place")?;
    dir.commit()?;
    super::print_warnings(&summary.warnings);
    if !a.quiet {
        print_summary(&a, &plan, &out, &summary, figures);
    }
    Ok(())
}

fn print_summary(a: &RunArgs, p: &RunSetup, o: &Outcome, s: &Summary, figures: Option<usize>) {
    let res = &o.res;
    let b = &s.energy_budget;
    match &p.driven {
        Some(d) => outln!(
            "slushsim: {}, driven by {}{}",
            p.name,
            d.m.source,
            if d.m.synthetic { " (SYNTHETIC)" } else { "" }
        ),
        None => outln!("slushsim: {}", p.name),
    }
    outln!(
        "  solver {}: {} steps ({} rejected), {} rhs, {} Jacobian evaluations, {:.4} s",
        res.solver,
        res.stats.steps,
        res.stats.rejected_steps,
        res.stats.rhs_evals,
        res.stats.jacobian_evals,
        res.solve_wall_s
    );
    outln!(
        "  peak F_T/F_n = {:.4} ({}) at t = {:.3} s (slip {:.4})",
        s.peak_force_coefficient,
        s.peak_direction.name(),
        s.peak_time,
        s.peak_slip
    );
    if let Some(l) = &s.lateral {
        outln!(
            "  peak mu_y = F_y/F_n = {:.4} at t = {:.3} s (alpha {:.3} deg, slip {:.4}); cornering stiffness at alpha -> 0: {}",
            l.peak_mu_y,
            l.peak_time,
            l.peak_slip_angle,
            l.peak_slip,
            match l.cornering_stiffness {
                Some(k) => format!(
                    "dmu_y/dalpha = {k:.4} 1/rad ({} samples)",
                    l.stiffness_samples
                ),
                None => "none (no samples with |alpha| <= 1 deg that spread in alpha)".into(),
            }
        );
    }
    let e = &s.heat_per_layer;
    let layers = if e.len() == 1 {
        format!("layer 1: {:.3} J", e[0])
    } else {
        format!(
            "layer 1: {:.3} J, layer {}: {:.3} J",
            e[0],
            e.len(),
            e[e.len() - 1]
        )
    };
    outln!("  frictional heat {:.3} J ({layers})", b.friction_heat);
    outln!(
        "  energy budget residual {:.3e} J, {:.3e} of the {:.3} J exchanged",
        b.residual,
        b.relative_residual,
        b.gross_input
    );
    for c in &s.claims {
        outln!("  {} {}: {}", c.id, c.verdict(), c.detail);
    }
    if let Some(c) = &s.measurement {
        outln!(
            "  against the measurement{}, from t = {} s on ({} samples compared, {} left out): \
             RMS(F_T/F_n - mu_x) = {:.4}, max |difference| = {:.4} at t = {:.3} s, measured peak mu_x = {:.4}",
            if c.synthetic { " (synthetic)" } else { "" },
            c.compare_from,
            c.compared_samples,
            c.excluded_samples,
            c.rms_difference,
            c.max_abs_difference,
            c.max_abs_difference_time,
            c.measured_peak
        );
    }
    outln!(
        "  wrote {}/timeseries.csv ({} rows, {}) and summary.json",
        a.out.display(),
        res.samples,
        size_text(o.csv_bytes as f64)
    );
    if let Some(k) = figures {
        outln!(
            "  drew {k} figures into {}/figures (PNG and SVG)",
            a.out.display()
        );
    }
}
