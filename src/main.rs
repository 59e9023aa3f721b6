//! The `slushsim` command line: parse (clap) → build the scenario → run →
//! write results. Errors become one message on stderr and exit code 2.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

mod cli;

use slushsim::figures::{Columns, PlotOptions, Results, render_all};
use slushsim::measure::csv::{ImportOptions, derived_csv, parse};
use slushsim::measure::fit::{fit_magic_formula, tir_block};
use slushsim::measure::synth::{SynthOptions, generate};
use slushsim::measure::{AnalysisOptions, Measurement};
use slushsim::model::Model;
use slushsim::output::{Comparison, Summary, timeseries_csv, write_atomic, write_results};
use slushsim::run::{Observer, Recorder, Sample, run};
use slushsim::scenario::{MeasurementSource, REFERENCE_TOML, Scenario};
use slushsim::solver::Method;

#[derive(Parser)]
#[command(
    name = "slushsim",
    version,
    about = "Tire tread force transmission through slush: the sub-block – slush layers – drum model",
    after_help = "The model, equation by equation with units and options: docs/model.md in the slushsim repository."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (default: the built-in reference) and write timeseries.csv and summary.json.
    Run(Box<RunArgs>),
    /// Print the reference scenario as a commented TOML file to copy and edit.
    Scenario {
        /// Write it to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Redraw the figures of a results directory into DIR/figures.
    Plot {
        /// Results directory (timeseries.csv and summary.json).
        dir: PathBuf,
        #[command(flatten)]
        plot: PlotArgs,
    },
    /// Write DIR/report.html: figures, scenario, summary, solver statistics, energy budget, claims C1–C4 (of a study directory: design, indices, figures, failures).
    Report {
        /// Results directory (timeseries.csv and summary.json).
        dir: PathBuf,
        #[command(flatten)]
        plot: PlotArgs,
    },
    /// Drum-test measurements: analyze, fit a Magic Formula, make a synthetic test.
    #[command(subcommand)]
    Measure(MeasureCommand),
    /// Parameter sweeps and Sobol' sensitivity: run a study file, `study template`, `study merge DIR`.
    Study(cli::study::StudyArgs),
    /// Fit scenario parameters to a drum test: values, 95 % intervals, correlations, identifiability.
    Calibrate(cli::calibrate::CalibrateArgs),
    /// Run a scenario at several layer counts N and report how its results converge (MODEL.md §15).
    Convergence(cli::convergence::ConvergenceArgs),
}

#[derive(Subcommand)]
enum MeasureCommand {
    /// Derived quantities (V_dr, V_T, S_x, mu_x, F_n) and a summary: DIR/derived.csv, DIR/measurement.json.
    Analyze {
        /// Measurement CSV.
        file: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, default_value = "measurement")]
        out: PathBuf,
        #[command(flatten)]
        import: ImportArgs,
        /// Sub-block contact area A \[m²\] for F_n.
        #[arg(long, allow_hyphen_values = true, default_value_t = 1.0e-4)]
        contact_area: f64,
        /// Tire print area A_print \[m²\] for F_n.
        #[arg(long, allow_hyphen_values = true, default_value_t = 0.0191)]
        print_area: f64,
    },
    /// Least-squares Magic Formula fit of mu_x(S_x); prints B, C, D, E and a [LONGITUDINAL_COEFFICIENTS] block.
    Fit {
        /// Measurement CSV.
        file: PathBuf,
        #[command(flatten)]
        import: ImportArgs,
        /// Also fit the horizontal and vertical shifts S_h, S_v.
        #[arg(long)]
        shifts: bool,
        /// Write the fit as JSON and the .tir block into this directory too.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a synthetic reference drum test (paper conditions), seeded and deterministic.
    Synth {
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Make the test by running this scenario (the model itself, with seeded noise on F_x, F_z and the speeds).
        #[arg(long, value_name = "SCENARIO")]
        from_model: Option<PathBuf>,
        /// Sampling rate of --from-model \[Hz\] [default: 1000].
        #[arg(long, requires = "from_model")]
        rate: Option<f64>,
    },
}

/// Which layers and instants the figures show.
#[derive(clap::Args, Clone, Default)]
struct PlotArgs {
    /// Layers of the velocity figure, comma-separated, 1-based [default: N-1,N].
    #[arg(long, value_delimiter = ',')]
    layers: Option<Vec<usize>>,
    /// Layers of the heat-flow figure [default: N-1,N/2].
    #[arg(long, value_delimiter = ',')]
    heat_layers: Option<Vec<usize>>,
    /// Instants of the velocity profile \[s\] [default: 0.1 t_end, peak, 0.75 t_end, t_end].
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    instants: Option<Vec<f64>>,
}

impl PlotArgs {
    fn options(&self) -> PlotOptions {
        PlotOptions {
            velocity_layers: self.layers.clone(),
            heat_layers: self.heat_layers.clone(),
            instants: self.instants.clone(),
        }
    }
}

fn load_results(dir: &Path) -> Result<Results> {
    let csv_path = dir.join("timeseries.csv");
    let json_path = dir.join("summary.json");
    let csv = std::fs::read_to_string(&csv_path)
        .with_context(|| format!("cannot read {}", csv_path.display()))?;
    let json = std::fs::read_to_string(&json_path)
        .with_context(|| format!("cannot read {}", json_path.display()))?;
    let summary: Summary = serde_json::from_str(&json)
        .with_context(|| format!("{} is not a slushsim summary", json_path.display()))?;
    let columns =
        Columns::parse(&csv, &csv_path.display().to_string()).map_err(anyhow::Error::msg)?;
    Ok(Results { columns, summary })
}

fn write_figures(dir: &Path, r: &Results, o: &PlotOptions) -> Result<usize> {
    let figs = render_all(r, o).map_err(anyhow::Error::msg)?;
    let fdir = dir.join("figures");
    std::fs::create_dir_all(&fdir).with_context(|| format!("cannot create {}", fdir.display()))?;
    for f in &figs {
        write_atomic(&fdir.join(format!("{}.png", f.name)), &f.png)?;
        write_atomic(&fdir.join(format!("{}.svg", f.name)), f.svg.as_bytes())?;
    }
    Ok(figs.len())
}

fn write_report(dir: &Path, r: &Results, o: &PlotOptions) -> Result<PathBuf> {
    let figs = render_all(r, o).map_err(anyhow::Error::msg)?;
    let path = dir.join("report.html");
    write_atomic(&path, slushsim::report::html(r, &figs).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// How to read a measurement CSV.
#[derive(clap::Args, Clone, Default)]
struct ImportArgs {
    /// Map a channel to a column name, CHANNEL=NAME (channels: t, F_z, F_x, omega_T, V_T, omega_dr, V_dr, R_dyn; default names are the channel names).
    #[arg(long = "column", value_name = "CHANNEL=NAME")]
    columns: Vec<String>,
    /// Unit of a channel, CHANNEL=UNIT (t: s|ms; F_z, F_x: N|kN; omega_*: rad/s|rpm|deg/s; V_*: m/s|km/h; R_dyn: m|mm).
    #[arg(long = "unit", value_name = "CHANNEL=UNIT")]
    units: Vec<String>,
    /// Constant dynamic radius \[m\] when the file has no R_dyn column [default: 0.30].
    #[arg(long, allow_hyphen_values = true)]
    dynamic_radius: Option<f64>,
    /// Drum radius \[m\] [default: 1.9].
    #[arg(long, allow_hyphen_values = true)]
    drum_radius: Option<f64>,
    /// Zero-phase Butterworth low-pass of the channels, cut-off \[Hz\].
    #[arg(long, allow_hyphen_values = true)]
    cutoff: Option<f64>,
    /// Field delimiter: `,` `;` or `tab` [default: detected from the header row].
    #[arg(long, value_parser = parse_delimiter)]
    delimiter: Option<char>,
    /// Numbers are written with a decimal comma (0,5) [default: detected when the delimiter is not `,`].
    #[arg(long)]
    decimal_comma: bool,
}

fn parse_delimiter(s: &str) -> Result<char, String> {
    match s {
        "," | "comma" => Ok(','),
        ";" | "semicolon" => Ok(';'),
        "tab" | "\\t" | "\t" => Ok('\t'),
        _ => Err(format!("`{s}`: the delimiter must be `,`, `;` or `tab`")),
    }
}

fn pairs(v: &[String], what: &str) -> Result<std::collections::BTreeMap<String, String>> {
    let mut m = std::collections::BTreeMap::new();
    for p in v {
        let Some((k, val)) = p.split_once('=') else {
            bail!("--{what} {p}: expected CHANNEL=VALUE, e.g. --{what} t=time_ms");
        };
        m.insert(k.trim().to_string(), val.trim().to_string());
    }
    Ok(m)
}

impl ImportArgs {
    fn options(&self) -> Result<ImportOptions> {
        let d = ImportOptions::default();
        Ok(ImportOptions {
            columns: pairs(&self.columns, "column")?,
            units: pairs(&self.units, "unit")?,
            dynamic_radius: self.dynamic_radius.unwrap_or(d.dynamic_radius),
            drum_radius: self.drum_radius.unwrap_or(d.drum_radius),
            delimiter: self.delimiter,
            decimal_comma: self.decimal_comma.then_some(true),
        })
    }
    fn is_set(&self) -> bool {
        !self.columns.is_empty()
            || !self.units.is_empty()
            || self.dynamic_radius.is_some()
            || self.cutoff.is_some()
            || self.delimiter.is_some()
            || self.decimal_comma
    }
}

fn read_measurement(path: &Path, o: &ImportOptions) -> Result<Measurement> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read measurement file {name}"))?;
    let m = parse(&text, &name, o)?;
    for w in &m.warnings {
        eprintln!("slushsim: warning: {name}: {w}");
    }
    Ok(m)
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (TOML); without it the reference scenario of MODEL.md section 11 runs.
    scenario: Option<PathBuf>,
    /// Directory for the results (created if missing).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Override solver.method.
    #[arg(long, value_parser = ["rodas4", "dopri5", "rk4"])]
    method: Option<String>,
    /// Override solver.rtol.
    #[arg(long, allow_hyphen_values = true)]
    rtol: Option<f64>,
    /// Override solver.atol.
    #[arg(long, allow_hyphen_values = true)]
    atol: Option<f64>,
    /// Override solver.dt (rk4 step) \[s\].
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Override run.duration \[s\].
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// Drive the model with this measurement CSV (as [measurement] file = ... in a scenario).
    #[arg(long)]
    drive: Option<PathBuf>,
    #[command(flatten)]
    import: ImportArgs,
    /// Print nothing but errors (and no progress bar).
    #[arg(long, short)]
    quiet: bool,
    /// Do not draw DIR/figures.
    #[arg(long)]
    no_figures: bool,
    #[command(flatten)]
    plot: PlotArgs,
    /// Override contact.mode: continuous (the paper) or rolling (one passage per wheel revolution).
    #[arg(long, value_parser = ["continuous", "rolling"])]
    contact: Option<String>,
    /// Rolling contact: passages (revolution indices) to write as passage_K.csv [default: first, nearest the mu_bar peak, last].
    #[arg(long, value_delimiter = ',')]
    passages: Option<Vec<usize>>,
}

/// Records samples and shows a progress bar on a terminal for runs that
/// take more than a moment.
struct Progress {
    rec: Recorder,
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
    fn on_start(&mut self, model: &Model, samples: usize) {
        self.rec.on_start(model, samples)
    }
    fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), String> {
        self.rec.on_sample(model, sample)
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
}

fn load_scenario(path: Option<&Path>) -> Result<(Scenario, String)> {
    match path {
        None => Ok((Scenario::default(), "(built-in reference)".to_string())),
        Some(p) => {
            let name = p.display().to_string();
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read scenario file {name}"))?;
            Ok((Scenario::from_toml(&text, &name)?, name))
        }
    }
}

fn cmd_run(a: RunArgs) -> Result<()> {
    let (mut sc, name) = load_scenario(a.scenario.as_deref())?;
    if let Some(m) = &a.method {
        sc.solver.method = match m.as_str() {
            "rk4" => Method::Rk4,
            "dopri5" => Method::Dopri5,
            _ => Method::Rodas4,
        };
    }
    if let Some(v) = a.rtol {
        sc.solver.rtol = v;
    }
    if let Some(v) = a.atol {
        sc.solver.atol = v;
    }
    if let Some(v) = a.dt {
        sc.solver.dt = v;
    }
    if let Some(v) = a.duration {
        sc.run.duration = v;
    }
    if let Some(c) = &a.contact {
        sc.contact.mode = match c.as_str() {
            "rolling" => slushsim::model::ContactMode::Rolling,
            _ => slushsim::model::ContactMode::Continuous,
        };
    }
    if let Some(f) = &a.drive {
        sc.measurement = Some(MeasurementSource {
            file: f.display().to_string(),
            columns: Default::default(),
            units: Default::default(),
            dynamic_radius: None,
            cutoff_hz: None,
            delimiter: None,
            decimal_comma: None,
        });
    }
    if a.import.is_set() {
        let Some(ms) = sc.measurement.as_mut() else {
            bail!(
                "--column, --unit, --dynamic-radius and --cutoff need a measurement (--drive FILE)"
            );
        };
        let o = a.import.options()?;
        ms.columns.extend(o.columns);
        ms.units.extend(o.units);
        if a.import.dynamic_radius.is_some() {
            ms.dynamic_radius = a.import.dynamic_radius;
        }
        if a.import.cutoff.is_some() {
            ms.cutoff_hz = a.import.cutoff;
        }
        ms.delimiter = o.delimiter.or(ms.delimiter);
        ms.decimal_comma = o.decimal_comma.or(ms.decimal_comma);
    }
    // a measurement replaces the drive signals; the scenario as given is recorded
    let mut measured = None;
    let run_sc = match &sc.measurement {
        None => sc.clone(),
        Some(ms) => {
            let base = a
                .scenario
                .as_deref()
                .and_then(Path::parent)
                .unwrap_or(Path::new(""));
            let path = if Path::new(&ms.file).is_absolute() || a.drive.is_some() {
                PathBuf::from(&ms.file)
            } else {
                base.join(&ms.file)
            };
            let m = read_measurement(&path, &ms.import_options(sc.drive.drum_radius))?;
            let an = m
                .analyze(&AnalysisOptions {
                    cutoff_hz: ms.cutoff_hz,
                    contact_area: sc.sub_block.contact_area,
                    print_area: sc.sub_block.print_area,
                })
                .with_context(|| format!("measurement {}", path.display()))?;
            let mu = m.force_coefficient_signal(an.filtered.as_ref());
            let driven = sc.with_measured_drive(&m, an.filtered.as_ref());
            measured = Some((m, mu));
            driven
        }
    };
    let model = run_sc.build(&name)?;
    if run_sc.contact.mode == slushsim::model::ContactMode::Rolling {
        return cli::rolling::run(cli::rolling::RollingRun {
            name: &name,
            scenario: &sc,
            run_scenario: &run_sc,
            model: &model,
            measured: measured.as_ref().map(|(m, mu)| (m, mu)),
            out: &a.out,
            passages: a.passages.as_deref(),
            quiet: a.quiet,
            no_figures: a.no_figures,
        });
    }
    if a.passages.is_some() {
        bail!("--passages needs rolling contact (contact.mode = \"rolling\" or --contact rolling)");
    }
    if a.out.exists() && !a.out.is_dir() {
        bail!("--out {} exists and is not a directory", a.out.display());
    }
    let show = !a.quiet && std::io::stderr().is_terminal();
    let mut obs = Progress {
        rec: Recorder::default(),
        show,
        started: Instant::now(),
        bar: None,
    };
    let res = run(&model, &run_sc.run, &run_sc.solver, &mut obs);
    obs.finish();
    let res = res.with_context(|| format!("run of {name} failed; no results were written"))?;
    let rec = obs.rec;
    let claims = slushsim::claims::check(&rec);
    let mut summary = Summary::new(&sc, &rec, &res, claims);
    summary.scenario.run.duration = run_sc.run.duration;
    let mu_measured: Option<Vec<f64>> = measured
        .as_ref()
        .map(|(_, mu)| rec.t.iter().map(|&t| mu.value(t)).collect());
    if let (Some((m, _)), Some(mu)) = (&measured, &mu_measured) {
        summary.measurement = Some(Comparison::new(
            &m.source,
            m.synthetic,
            sc.measurement.as_ref().and_then(|s| s.cutoff_hz),
            &rec.force_coefficient,
            mu,
        ));
    }
    let csv = timeseries_csv(&rec, mu_measured.as_deref());
    write_results(&a.out, &csv, &summary)
        .with_context(|| format!("cannot write results into {}", a.out.display()))?;
    let figures = if a.no_figures {
        None
    } else {
        let r = Results {
            columns: Columns::parse(&csv, "timeseries.csv").map_err(anyhow::Error::msg)?,
            summary: summary.clone(),
        };
        Some(
            write_figures(&a.out, &r, &a.plot.options()).with_context(|| {
                format!("results are in {}, but the figures failed", a.out.display())
            })?,
        )
    };
    if !a.quiet {
        let b = &summary.energy_budget;
        match &measured {
            Some((m, _)) => println!(
                "slushsim: {name}, driven by {}{}",
                m.source,
                if m.synthetic { " (SYNTHETIC)" } else { "" }
            ),
            None => println!("slushsim: {name}"),
        }
        println!(
            "  solver {}: {} steps ({} rejected), {} rhs, {} Jacobian evaluations, {:.4} s",
            res.solver,
            res.stats.steps,
            res.stats.rejected_steps,
            res.stats.rhs_evals,
            res.stats.jacobian_evals,
            res.solve_wall_s
        );
        println!(
            "  peak F_T/F_n = {:.4} at t = {:.3} s (slip {:.4})",
            summary.peak_force_coefficient, summary.peak_time, summary.peak_slip
        );
        let e = &summary.heat_per_layer;
        println!(
            "  frictional heat {:.3} J (layer 1: {:.3} J, layer {}: {:.3} J)",
            b.friction_heat,
            e[0],
            e.len(),
            e[e.len() - 1]
        );
        println!(
            "  energy budget residual {:.3e} J, {:.3e} of the {:.3} J exchanged",
            b.residual, b.relative_residual, b.gross_input
        );
        for c in &summary.claims {
            println!("  {} {}: {}", c.id, c.verdict(), c.detail);
        }
        if let Some(c) = &summary.measurement {
            println!(
                "  against the measurement{}: RMS(F_T/F_n - mu_x) = {:.4}, max |difference| = {:.4}, measured peak mu_x = {:.4}",
                if c.synthetic { " (synthetic)" } else { "" },
                c.rms_difference,
                c.max_abs_difference,
                c.measured_peak
            );
        }
        println!(
            "  wrote {}/timeseries.csv ({} rows) and summary.json",
            a.out.display(),
            res.samples
        );
        if let Some(k) = figures {
            println!(
                "  drew {k} figures into {}/figures (PNG and SVG)",
                a.out.display()
            );
        }
    }
    Ok(())
}

fn cmd_measure(c: MeasureCommand) -> Result<()> {
    match c {
        MeasureCommand::Analyze {
            file,
            out,
            import,
            contact_area,
            print_area,
        } => {
            for (k, v) in [
                ("--contact-area", contact_area),
                ("--print-area", print_area),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    bail!(
                        "{k} {}: must be a finite number > 0 (m²)",
                        slushsim::model::Num(v)
                    );
                }
            }
            let m = read_measurement(&file, &import.options()?)?;
            let an = m.analyze(&AnalysisOptions {
                cutoff_hz: import.cutoff,
                contact_area,
                print_area,
            })?;
            std::fs::create_dir_all(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            write_atomic(&out.join("derived.csv"), derived_csv(&m, &an).as_bytes())?;
            let json = serde_json::to_string_pretty(&an.summary)?;
            write_atomic(&out.join("measurement.json"), json.as_bytes())?;
            let s = &an.summary;
            println!(
                "slushsim measure: {}{}",
                s.source,
                if s.synthetic { " (SYNTHETIC)" } else { "" }
            );
            println!(
                "  {} samples over {:.3} s at {:.1} Hz{}",
                s.samples,
                s.duration_s,
                s.sample_rate_hz,
                s.cutoff_hz
                    .map(|c| format!(", low-pass {c} Hz"))
                    .unwrap_or_default()
            );
            println!(
                "  peak mu_x = {:.4} at t = {:.3} s, slip {:.4}",
                s.peak_force_coefficient, s.peak_time_s, s.peak_slip
            );
            println!(
                "  F_z mean {:.1} N (range {:.1} .. {:.1} N); drum {:.3} m/s = {:.2} km/h",
                s.wheel_load_mean_n,
                s.wheel_load_min_n,
                s.wheel_load_max_n,
                s.drum_speed_mean_m_s,
                s.drum_speed_mean_km_h
            );
            for g in &s.gaps {
                println!(
                    "  warning: gap in the sampling before line {}: {} s -> {} s (not filled in)",
                    g.line, g.from, g.to
                );
            }
            for w in &s.warnings {
                println!("  warning: {w}");
            }
            println!("  wrote {}/derived.csv and measurement.json", out.display());
            Ok(())
        }
        MeasureCommand::Fit {
            file,
            import,
            shifts,
            out,
        } => {
            let m = read_measurement(&file, &import.options()?)?;
            let an = m.analyze(&AnalysisOptions {
                cutoff_hz: import.cutoff,
                ..AnalysisOptions::default()
            })?;
            let d = an.filtered.as_ref().unwrap_or(&an.raw);
            let f = fit_magic_formula(&d.slip, &d.force_coefficient, shifts)?;
            let c = &f.coefficients;
            let e = &f.standard_errors;
            println!(
                "slushsim measure fit: {}{}",
                m.source,
                if m.synthetic { " (SYNTHETIC)" } else { "" }
            );
            println!(
                "  mu_x = D sin(C atan(B S - E (B S - atan(B S)))){}",
                if shifts { " + S_v, S = S_x + S_h" } else { "" }
            );
            println!("  B = {:.6} ± {:.2e}", c.b, e.b);
            println!("  C = {:.6} ± {:.2e}", c.c, e.c);
            println!("  D = {:.6} ± {:.2e}", c.d, e.d);
            println!("  E = {:.6} ± {:.2e}", c.e, e.e);
            if shifts {
                println!("  S_h = {:.6} ± {:.2e}", c.sh, e.sh);
                println!("  S_v = {:.6} ± {:.2e}", c.sv, e.sv);
            }
            println!(
                "  RMS residual {:.5} over {} points ({} iterations)",
                f.rms, f.points, f.iterations
            );
            for w in &f.warnings {
                println!("  warning: {w}");
                eprintln!("slushsim: warning: the fit is not determined: {w}");
            }
            let fz = an.summary.wheel_load_mean_n;
            let block = tir_block(&f, fz);
            println!();
            print!("{block}");
            if let Some(dir) = out {
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                write_atomic(
                    &dir.join("fit.json"),
                    serde_json::to_string_pretty(&f)?.as_bytes(),
                )?;
                write_atomic(&dir.join("longitudinal.tir"), block.as_bytes())?;
            }
            Ok(())
        }
        MeasureCommand::Synth {
            out,
            seed,
            from_model: Some(sc),
            rate,
        } => cli::calibrate::synth_from_model(&sc, &out, seed, rate),
        MeasureCommand::Synth { out, seed, .. } => {
            let s = generate(&SynthOptions {
                seed,
                ..SynthOptions::default()
            });
            write_atomic(&out, s.to_csv().as_bytes())
                .with_context(|| format!("cannot write {}", out.display()))?;
            println!(
                "slushsim measure synth: wrote {} (SYNTHETIC, seed {seed}, {} samples)",
                out.display(),
                s.measurement.t.len()
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run(a) => cmd_run(*a),
        Command::Scenario { out: None } => {
            print!("{REFERENCE_TOML}");
            Ok(())
        }
        Command::Scenario { out: Some(p) } => write_atomic(&p, REFERENCE_TOML.as_bytes())
            .with_context(|| format!("cannot write {}", p.display())),
        Command::Measure(c) => cmd_measure(c),
        Command::Plot { dir, .. } if cli::rolling::is_rolling_dir(&dir) => cli::rolling::plot(&dir),
        Command::Report { dir, .. } if cli::rolling::is_rolling_dir(&dir) => {
            cli::rolling::report(&dir)
        }
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Convergence(a) => cli::convergence::run(a),
        Command::Plot { dir, plot } => load_results(&dir).and_then(|r| {
            let k = write_figures(&dir, &r, &plot.options())?;
            println!(
                "slushsim plot: drew {k} figures into {}/figures (PNG and SVG)",
                dir.display()
            );
            Ok(())
        }),
        Command::Study(a) => cli::study::cmd(a),
        Command::Report { dir, .. } if dir.join("plan.json").exists() => cli::study::report(&dir),
        Command::Report { dir, plot } => load_results(&dir).and_then(|r| {
            let p = write_report(&dir, &r, &plot.options())?;
            println!("slushsim report: wrote {}", p.display());
            Ok(())
        }),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("slushsim: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
