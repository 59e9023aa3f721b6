//! The `slushsim` command line: parse (clap) → build the scenario → run →
//! write results. Errors become one message on stderr and exit code 2.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

use slushsim::model::Model;
use slushsim::output::{Summary, write_atomic, write_results};
use slushsim::run::{Observer, Recorder, Sample, run};
use slushsim::scenario::{REFERENCE_TOML, Scenario};
use slushsim::solver::Method;

#[derive(Parser)]
#[command(
    name = "slushsim",
    version,
    about = "Tire tread force transmission through slush: the sub-block – slush layers – drum model"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (default: the built-in reference) and write timeseries.csv and summary.json.
    Run(RunArgs),
    /// Print the reference scenario as a commented TOML file to copy and edit.
    Scenario {
        /// Write it to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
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
    #[arg(long)]
    rtol: Option<f64>,
    /// Override solver.atol.
    #[arg(long)]
    atol: Option<f64>,
    /// Override solver.dt (rk4 step) [s].
    #[arg(long)]
    dt: Option<f64>,
    /// Override run.duration [s].
    #[arg(long)]
    duration: Option<f64>,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

/// Records samples and shows progress on a terminal.
struct Progress {
    rec: Recorder,
    show: bool,
    started: Instant,
    last: Instant,
}

impl Observer for Progress {
    fn on_start(&mut self, model: &Model, samples: usize) {
        self.rec.on_start(model, samples)
    }
    fn on_sample(&mut self, model: &Model, sample: &Sample) -> Result<(), String> {
        self.rec.on_sample(model, sample)
    }
    fn on_progress(&mut self, t: f64, t_end: f64) {
        if self.show && self.last.elapsed().as_secs_f64() > 0.25 {
            self.last = Instant::now();
            let el = self.started.elapsed().as_secs_f64();
            let frac = t / t_end;
            let eta = if frac > 0.0 {
                el * (1.0 - frac) / frac
            } else {
                0.0
            };
            eprint!(
                "\r  t = {t:8.4} s of {t_end} s  ({:5.1} %)  elapsed {el:6.1} s  remaining ~{eta:6.1} s ",
                100.0 * frac
            );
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
    let model = sc.build(&name)?;
    if a.out.exists() && !a.out.is_dir() {
        bail!("--out {} exists and is not a directory", a.out.display());
    }
    let show = !a.quiet && std::io::stderr().is_terminal();
    let mut obs = Progress {
        rec: Recorder::default(),
        show,
        started: Instant::now(),
        last: Instant::now(),
    };
    let res = run(&model, &sc.run, &sc.solver, &mut obs);
    if show {
        eprint!("\r{:100}\r", "");
    }
    let res = res.with_context(|| format!("run of {name} failed; no results were written"))?;
    let rec = obs.rec;
    let claims = slushsim::claims::check(&rec);
    let summary = Summary::new(&sc, &rec, &res, claims);
    write_results(&a.out, &rec, &summary)
        .with_context(|| format!("cannot write results into {}", a.out.display()))?;
    if !a.quiet {
        let b = &summary.energy_budget;
        println!("slushsim: {name}");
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
            println!(
                "  {} {}: {}",
                c.id,
                if c.pass { "pass" } else { "FAIL" },
                c.detail
            );
        }
        println!(
            "  wrote {}/timeseries.csv ({} rows) and summary.json",
            a.out.display(),
            res.samples
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run(a) => cmd_run(a),
        Command::Scenario { out: None } => {
            print!("{REFERENCE_TOML}");
            Ok(())
        }
        Command::Scenario { out: Some(p) } => write_atomic(&p, REFERENCE_TOML.as_bytes())
            .with_context(|| format!("cannot write {}", p.display())),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("slushsim: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
