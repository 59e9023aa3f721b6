//! `slushsim calibrate`: fit scenario parameters to a drum test
//! ([`slushsim::calibrate`]), and `slushsim measure synth --from-model`
//! ([`slushsim::measure::twin`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Result, bail};

use slushsim::calibrate::{
    CalibrateError, Calibration, CalibrationOptions, Compared, FittedParameter, Target, Weighting,
    calibrate,
};
use slushsim::output::calibration::write_calibration;
use slushsim::scenario::{MeasurementSource, Scenario};
use slushsim::setup::{CalibrationInput, file_source};

use super::import::ImportArgs;

/// The library's defaults, written once ([`CalibrationOptions::default`]).
static D: std::sync::LazyLock<CalibrationOptions> =
    std::sync::LazyLock::new(CalibrationOptions::default);

/// A flag's help with the library's default value.
fn with_default(text: &str, value: impl std::fmt::Display) -> String {
    format!("{text} [default: {value}]")
}

/// Arguments of `slushsim calibrate`.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Scenario file (TOML): the parameters not fitted, the model options, and optionally [measurement] and [calibration].
    scenario: Option<PathBuf>,
    /// Set a scenario key, SECTION.KEY=VALUE (repeatable; as in run), before --fit and the measurement apply.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Measurement CSV that drives the model and is fitted (instead of [measurement] file = ...).
    #[arg(long)]
    drive: Option<PathBuf>,
    /// Free parameters KEY=LOWER:UPPER[:log][:START], comma-separated or repeated (replace those of [calibration]).
    #[arg(long, value_name = "KEY=LO:HI[:log][:START]")]
    fit: Vec<String>,
    #[arg(long, help = with_default("Local refinements from the best distinct points of the global phase", D.starts))]
    starts: Option<usize>,
    #[arg(long, help = with_default("Seed of the global phase's Latin hypercube and the drive draws", D.seed))]
    seed: Option<u64>,
    /// Compared window of model time T0:T1 in seconds (0 = the first sample) [default: all].
    #[arg(long, value_name = "T0:T1", allow_hyphen_values = true)]
    window: Option<String>,
    /// Compared model quantity: F_T/F_n at every sample, or the rolling contact's mean force coefficient per passage [default: mu_bar with contact.mode = "rolling", else force_coefficient].
    #[arg(long, value_enum)]
    compare: Option<Compared>,
    #[arg(long, value_name = "HZ|none", help = with_default("Compared bandwidth (Hz): model and measured mu_x compared after the same zero-phase low-pass, or `none` to compare sample by sample", slushsim::calibrate::DEFAULT_BANDWIDTH_HZ))]
    bandwidth: Option<String>,
    #[arg(long, help = with_default("Points of the global phase (a Latin hypercube over the bounds, the start values first; 0: max(16, 8 per parameter))", D.design))]
    design: Option<usize>,
    #[arg(long, help = with_default("Draws of the drive's conditioning error (weights and intervals; 0: the drive taken as exact)", D.drive_draws))]
    drive_draws: Option<usize>,
    /// Measured mu_x to fit: F_x over the drive's conditioned F_z, F_x/F_z sample by sample, or the low-pass filtered one [default: force].
    #[arg(long, value_enum)]
    target: Option<Target>,
    /// Weights of the residuals [default: uniform].
    #[arg(long, value_enum)]
    weighting: Option<Weighting>,
    /// Also compute profile-likelihood 95 % intervals.
    #[arg(long)]
    profile: bool,
    #[arg(long, value_name = "N", help = with_default("Parametric-bootstrap 95 % intervals from N refits to re-synthesised noise and drive (0: none)", D.bootstrap))]
    bootstrap: Option<usize>,
    #[arg(long, allow_hyphen_values = true, help = with_default("Relative tolerance of the model runs inside the fit", format!("{:e}", D.rtol)))]
    rtol: Option<f64>,
    #[arg(long, allow_hyphen_values = true, help = with_default("Absolute tolerance of the model runs inside the fit (m, m/s)", format!("{:e}", D.atol)))]
    atol: Option<f64>,
    #[arg(long, allow_hyphen_values = true, help = with_default("Finite-difference step as a fraction of each parameter's range", format!("{:e}", D.fd_step)))]
    fd_step: Option<f64>,
    /// How the final refinement's Jacobian is differenced: central differences of adaptive runs, forward ones, or forward ones replaying the nominal run's steps [default: central].
    #[arg(long, value_enum)]
    jacobian: Option<slushsim::calibrate::objective::JacobianKind>,
    #[arg(long, help = with_default("Levenberg-Marquardt iterations per refinement", D.max_iterations))]
    max_iterations: Option<usize>,
    /// How to read the measurement CSV and filter its drive channels (as in measure analyze).
    #[command(flatten)]
    import: ImportArgs,
    /// Output directory: calibration.json, fitted.toml, figures/, report.html.
    #[arg(long, default_value = "calibration")]
    out: PathBuf,
    /// Do not draw figures (and no report).
    #[arg(long)]
    no_figures: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

fn window(text: &str) -> Result<[f64; 2]> {
    let parse = |s: &str| s.trim().parse::<f64>().ok();
    match text.split_once(':').map(|(a, b)| (parse(a), parse(b))) {
        Some((Some(a), Some(b))) => Ok([a, b]),
        _ => bail!("--window {text}: expected T0:T1 in seconds, e.g. --window 0.5:14"),
    }
}

/// The command line's calibration options over `o` (the scenario's
/// [calibration], its parameters already replaced by `--fit`).
fn options(a: &CalibrateArgs, mut o: CalibrationOptions) -> Result<CalibrationOptions> {
    if let Some(v) = a.starts {
        o.starts = v;
    }
    if let Some(v) = a.design {
        o.design = v;
    }
    if let Some(v) = a.drive_draws {
        o.drive_draws = v;
    }
    if let Some(b) = &a.bandwidth {
        o.bandwidth_hz = if b == "none" {
            None
        } else {
            Some(
                b.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && *v > 0.0)
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--bandwidth {b}: expected a cut-off in Hz > 0 (e.g. 20) or `none`"
                        )
                    })?,
            )
        };
    }
    if let Some(v) = a.seed {
        o.seed = v;
    }
    if let Some(w) = &a.window {
        o.window = Some(window(w)?);
    }
    if let Some(c) = a.compare {
        o.compared = Some(c);
    }
    if let Some(t) = a.target {
        o.target = t;
    }
    if let Some(w) = a.weighting {
        o.weighting = w;
    }
    o.profile |= a.profile;
    o.bootstrap = a.bootstrap.unwrap_or(o.bootstrap);
    o.rtol = a.rtol.unwrap_or(o.rtol);
    o.atol = a.atol.unwrap_or(o.atol);
    o.fd_step = a.fd_step.unwrap_or(o.fd_step);
    if let Some(j) = a.jacobian {
        o.jacobian = j;
    }
    o.max_iterations = a.max_iterations.unwrap_or(o.max_iterations);
    Ok(o)
}

/// The scenario's [measurement] with the command line's settings over it
/// (`--drive` names the file as given; the library resolves a scenario's
/// file relative to the scenario file and reads it).
fn with_measurement_args(a: &CalibrateArgs, sc: &mut Scenario) -> Result<()> {
    if let Some(f) = &a.drive {
        let file = f.display().to_string();
        sc.measurement = Some(match sc.measurement.take() {
            Some(ms) => MeasurementSource { file, ..ms },
            None => file_source(&file),
        });
    }
    let Some(ms) = sc.measurement.as_mut() else {
        return Ok(());
    };
    a.import.apply_to(ms)?;
    Ok(())
}

/// One fitted parameter's line: value, standard errors, the intervals and
/// what to note (at a bound, cut interval, not determined).
fn print_parameter(p: &FittedParameter) {
    let prof = p.profile_ci95.as_ref().map_or(String::new(), |pi| {
        format!(
            ", profile [{:.6}{}, {:.6}{}]",
            pi.lower,
            if pi.lower_open { " open" } else { "" },
            pi.upper,
            if pi.upper_open { " open" } else { "" }
        )
    });
    let boot = p.bootstrap_ci95.as_ref().map_or(String::new(), |b| {
        format!(", bootstrap [{:.6}, {:.6}]", b.ci95[0], b.ci95[1])
    });
    let mut notes = Vec::new();
    if let Some(b) = &p.at_bound {
        notes.push(format!("at {b} bound"));
    }
    if let Some(cl) = &p.clipped {
        notes.push(format!("interval cut at the {cl} bound"));
    }
    if !p.determined {
        notes.push("NOT DETERMINED".to_string());
    }
    outln!(
        "  {:<28} = {:<12.6} ± {:.2e} (noise {:.1e}, drive {:.1e})  95 % [{:.6}, {:.6}]{prof}{boot}{}",
        p.key,
        p.value,
        p.standard_error,
        p.standard_error_noise,
        p.standard_error_drive,
        p.ci95[0],
        p.ci95[1],
        if notes.is_empty() {
            String::new()
        } else {
            format!("  ({})", notes.join(", "))
        }
    );
}

fn print_summary(c: &Calibration, out: &Path, figures: usize) {
    outln!(
        "slushsim calibrate: {} parameters on {}{}, {} {} of t = {:.3}..{:.3} s",
        c.parameters.len(),
        c.measurement,
        if c.synthetic { " (SYNTHETIC)" } else { "" },
        c.samples,
        match c.compared {
            Compared::ForceCoefficient => "samples (F_T/F_n against mu_x)",
            Compared::MuBar => "passages (mu_bar against the mean mu_x over each contact time)",
        },
        c.window[0],
        c.window[1]
    );
    for p in &c.parameters {
        print_parameter(p);
    }
    let compared = match c.bandwidth_hz {
        Some(f) => format!("compared below {f} Hz ({} residuals)", c.compared_residuals),
        None => "compared sample by sample".to_string(),
    };
    outln!(
        "  residual RMS {:.6} sample by sample; {compared}: {:.2} times the noise of the data ({:.2e} in mu_x); condition number {:.3e}",
        c.residual_rms,
        c.residual_to_noise,
        c.noise_sd,
        c.condition_number
    );
    let worse = c.minima.len().saturating_sub(1);
    outln!(
        "  global phase {} points, {} local refinements: {} {}{}; {} iterations at the best",
        c.design.len(),
        c.starts.len(),
        c.minima.len(),
        if c.minima.len() == 1 {
            "minimum"
        } else {
            "minima"
        },
        if worse > 0 {
            format!(
                " (the best, and {worse} worse by Δχ² ≥ {:.0})",
                c.minima[1..]
                    .iter()
                    .map(|m| m.delta_chi2)
                    .fold(f64::INFINITY, f64::min)
            )
        } else {
            String::new()
        },
        c.iterations
    );
    print_drive_and_runs(c);
    outln!(
        "  wrote {0}/calibration.json, {0}/fitted.toml{1}",
        out.display(),
        if figures > 0 {
            format!(", {figures} figures (PNG and SVG) and report.html")
        } else {
            String::new()
        }
    );
}

/// `slushsim calibrate`.
pub fn run(a: CalibrateArgs) -> Result<()> {
    let (mut sc, name) = super::load_scenario(a.scenario.as_deref(), &a.set)?;
    if let Some(r) = a.import.drum_radius {
        sc.drive.drum_radius = r;
    }
    with_measurement_args(&a, &mut sc)?;
    let base = a
        .scenario
        .as_deref()
        .and_then(Path::parent)
        .unwrap_or(Path::new(""));
    let input = CalibrationInput::new(sc, base, a.drive.is_some(), None, &a.fit)?;
    let o = options(&a, input.options)?;
    let (sc, m) = (input.scenario, input.measurement);
    if a.out.exists() && !a.out.is_dir() {
        bail!("--out {} exists and is not a directory", a.out.display());
    }
    let started = std::time::Instant::now();
    let (out, written) = (
        a.out.display().to_string(),
        Arc::new(AtomicBool::new(false)),
    );
    let done = written.clone();
    let resume = std::env::args().collect::<Vec<_>>().join(" ");
    super::exit_on_interrupt(move || {
        if done.load(Ordering::SeqCst) {
            format!("calibrate interrupted; its results were written to {out} first")
        } else {
            format!(
                "calibrate interrupted after {:.1} s of fitting; nothing was written, {out} is as it was; a calibration does not resume part-way: run `{resume}` again to start it over",
                started.elapsed().as_secs_f64()
            )
        }
    });
    // a fit that failed may quote the measurement's warnings: in flags
    let c = calibrate(&sc, &m, &o).map_err(|e| match e {
        CalibrateError::FitFailed { .. } => {
            anyhow::anyhow!(super::hints::with_flags(&e.to_string(), &m.warnings))
        }
        e => e.into(),
    })?;
    let fitted = c.fitted_toml(&name)?;
    let figures = {
        // an interrupt waits until every file is in place
        let _held = super::hold_interrupts();
        let n = write_calibration(&a.out, &c, Some(&fitted), !a.no_figures)?;
        written.store(true, Ordering::SeqCst);
        n
    };
    if !a.quiet {
        print_summary(&c, &a.out, figures);
    }
    // on standard error, also with -q: what the result should not be trusted for
    let warnings: Vec<String> = c
        .warnings
        .iter()
        .map(|w| super::hints::with_flags(&w.message, &m.warnings))
        .collect();
    super::print_warnings(&warnings);
    Ok(())
}

/// The summary's lines on the drive, the model runs and the noise.
fn print_drive_and_runs(c: &Calibration) {
    let channels: Vec<String> = c
        .drive
        .channels
        .iter()
        .filter_map(|ch| {
            ch.degrees_of_freedom
                .map(|d| format!("{} {:.1}", ch.channel, d))
        })
        .collect();
    let dw = &c.drive_weights;
    outln!(
        "  drive: {}{}{}",
        c.drive.conditioning.name(),
        if channels.is_empty() {
            String::new()
        } else {
            format!(" (degrees of freedom {})", channels.join(", "))
        },
        match dw.span {
            Some([a, b]) if dw.draws > 0 => format!(
                "; its uncertainty ({} draws) halves the weight of {} compared residuals in t = {a:.3}..{b:.3} s",
                dw.draws, dw.downweighted
            ),
            _ if dw.draws > 0 => format!(
                "; its uncertainty ({} draws) moves no compared residual by more than the noise",
                dw.draws
            ),
            _ => "; taken as exact (no drive draws)".to_string(),
        }
    );
    outln!(
        "  {} model runs ({} failed) in {:.2} s (rtol {:e})",
        c.evaluations,
        c.failed_evaluations,
        c.wall_s,
        c.rtol
    );
    if let Some(n) = &c.noise {
        outln!(
            "  bootstrap: {} replicates ({} failed), noise estimated from the measurement: F_z {:.3} N, F_x {:.3} N, V_T {:.2e} m/s, V_dr {:.2e} m/s",
            c.bootstrap_replicates,
            c.bootstrap_failed,
            n.wheel_load,
            n.longitudinal_force,
            n.tire_speed,
            n.drum_speed
        );
    }
}
