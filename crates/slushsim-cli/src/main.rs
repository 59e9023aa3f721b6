//! The `slushsim` command line: parse (clap) and dispatch to the
//! subcommands in `crates/slushsim-cli/src/cli/`. Errors become one message on stderr and exit
//! code 2; an interrupted run exits with 130.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    /// Run a scenario (default: the built-in reference) and write timeseries.csv, summary.json and the figures.
    Run(Box<cli::run::RunArgs>),
    /// Print the reference scenario as a commented TOML file to copy and edit.
    Scenario(cli::scenario::ScenarioArgs),
    /// Redraw the figures of a results directory into DIR/figures, or draw chosen columns of one or more runs.
    Plot(cli::plot::PlotCmd),
    /// Write DIR/report.html: figures, scenario, summary, solver statistics, energy budget, claims C1–C4 (of a study directory: design, indices, figures, failures).
    Report(cli::report::ReportCmd),
    /// Drum-test measurements: analyze, fit a Magic Formula, make a synthetic test.
    #[command(subcommand)]
    Measure(cli::measure::MeasureCommand),
    /// Parameter sweeps and Sobol' sensitivity: run a study file, `study template`, `study merge DIR`.
    Study(cli::study::StudyArgs),
    /// Fit scenario parameters to a drum test: values, 95 % intervals, correlations, identifiability.
    Calibrate(Box<cli::calibrate::CalibrateArgs>),
    /// Run a scenario at several layer counts N and report how its results converge (docs/model.md §15).
    Convergence(cli::convergence::ConvergenceArgs),
    /// Virtual tire test: the [tire_test] matrix of steady rolling conditions, its MF 6.1 fit as tire.tir, tire_test.csv, figures.
    TireTest(cli::tiretest::TireTestArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Run(a) => cli::run::run(*a),
        Command::Scenario(a) => cli::scenario::run(a),
        Command::Plot(a) => cli::plot::run(a),
        Command::Report(a) => cli::report::run(a),
        Command::Measure(c) => cli::measure::run(c),
        Command::Study(a) => cli::study::run(a),
        Command::Calibrate(a) => cli::calibrate::run(*a),
        Command::Convergence(a) => cli::convergence::run(a),
        Command::TireTest(a) => cli::tiretest::run(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if cli::study::is_interrupted(&e) => {
            // what was kept and how to resume, from the study's error
            eprintln!("slushsim: {e:#}");
            ExitCode::from(130)
        }
        Err(e) if e.downcast_ref::<cli::Interrupted>().is_some() => {
            eprintln!("slushsim: {e:#}; nothing was written, the output directory is as it was");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("slushsim: error: {}", cli::hints::message(&e));
            ExitCode::from(2)
        }
    }
}
