//! `slushsim measure`: drum-test measurements (analyze, fit, synthesize),
//! a front over `slushsim::measure`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Subcommand;

use slushsim::measure::AnalysisOptions;
use slushsim::measure::synth::{SynthOptions, generate};
use slushsim::measure::twin::{TwinOptions, from_model};
use slushsim::output::measurement::{fit_measured, write_analysis, write_fit};

use super::import::{ImportArgs, read_measurement};

#[derive(Subcommand)]
pub enum MeasureCommand {
    /// Derived quantities (V_dr, V_T, S_x, mu_x, F_n), a summary with the Magic Formula fit of mu_x(S_x): DIR/derived.csv, DIR/measurement.json, DIR/longitudinal.tir.
    Analyze {
        /// Measurement CSV.
        file: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, default_value = "measurement")]
        out: PathBuf,
        #[command(flatten)]
        import: ImportArgs,
        /// Sub-block contact area A (m²) for F_n.
        #[arg(long, allow_hyphen_values = true, default_value_t = 1.0e-4)]
        contact_area: f64,
        /// Tire print area A_print (m²) for F_n.
        #[arg(long, allow_hyphen_values = true, default_value_t = 0.0191)]
        print_area: f64,
    },
    /// Least-squares Magic Formula fit of mu_x(S_x); prints B, C, D, E and the MF 6.1 tire property file (.tir).
    Fit {
        /// Measurement CSV.
        file: PathBuf,
        #[command(flatten)]
        import: ImportArgs,
        /// Also fit the horizontal and vertical shifts S_h, S_v.
        #[arg(long)]
        shifts: bool,
        /// Write the fit as JSON and the .tir file into this directory too.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a synthetic reference drum test (paper conditions), seeded and deterministic.
    Synth {
        /// Output CSV file (an existing file needs --force).
        #[arg(long)]
        out: PathBuf,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Overwrite an existing --out file.
        #[arg(long)]
        force: bool,
        /// Make the test by running this scenario (the model itself, with seeded noise on F_x, F_z and the speeds).
        #[arg(long, value_name = "SCENARIO")]
        from_model: Option<PathBuf>,
        /// Sampling rate of --from-model (Hz) [default: 1000].
        #[arg(long, requires = "from_model")]
        rate: Option<f64>,
        /// Noise standard deviations of --from-model, F_z (N), F_x (N), omega_T (rad/s), omega_dr (rad/s) [default: 25,8,0.02,0.005].
        #[arg(
            long,
            requires = "from_model",
            value_name = "FZ,FX,WT,WD",
            allow_hyphen_values = true
        )]
        noise: Option<String>,
    },
}

pub fn run(c: MeasureCommand) -> Result<()> {
    match c {
        MeasureCommand::Analyze {
            file,
            out,
            import,
            contact_area,
            print_area,
        } => analyze(&file, &out, &import, contact_area, print_area),
        MeasureCommand::Fit {
            file,
            import,
            shifts,
            out,
        } => fit(&file, &import, shifts, out.as_deref()),
        MeasureCommand::Synth {
            out,
            seed,
            force,
            from_model: Some(sc),
            rate,
            noise,
        } => synth_from_model(&sc, &out, seed, rate, noise.as_deref(), force),
        MeasureCommand::Synth {
            out, seed, force, ..
        } => {
            let s = generate(&SynthOptions {
                seed,
                ..SynthOptions::default()
            });
            super::write_new_file(&out, s.to_csv().as_bytes(), force)?;
            outln!(
                "slushsim measure synth: wrote {} (SYNTHETIC, seed {seed}, {} samples)",
                out.display(),
                s.measurement.t.len()
            );
            Ok(())
        }
    }
}

/// `slushsim measure synth --from-model SCENARIO`.
pub fn synth_from_model(
    scenario: &Path,
    out: &Path,
    seed: u64,
    rate: Option<f64>,
    noise: Option<&str>,
    force: bool,
) -> Result<()> {
    let (sc, name) = super::load_scenario(Some(scenario), &[])?;
    let mut o = TwinOptions {
        seed,
        rate_hz: rate.unwrap_or(TwinOptions::default().rate_hz),
        ..TwinOptions::default()
    };
    if let Some(text) = noise {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow::anyhow!("--noise {text}: expected four numbers FZ,FX,WT,WD, e.g. --noise 25,8,0.02,0.005"))?;
        let [fz, fx, wt, wd] = v[..] else {
            bail!(
                "--noise {text}: expected four numbers FZ,FX,WT,WD (N, N, rad/s, rad/s), got {}",
                v.len()
            );
        };
        o.noise = [fz, fx, wt, wd];
    }
    let tw =
        from_model(&sc, &name, &o).with_context(|| format!("measure synth --from-model {name}"))?;
    super::write_new_file(out, tw.csv.as_bytes(), force)?;
    outln!(
        "slushsim measure synth: wrote {} (SYNTHETIC, from the model {name}, seed {seed}, {} samples)",
        out.display(),
        tw.t.len()
    );
    Ok(())
}

/// `measure analyze`: derived quantities and a summary into `out`.
fn analyze(
    file: &Path,
    out: &Path,
    import: &ImportArgs,
    contact_area: f64,
    print_area: f64,
) -> Result<()> {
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
    let m = read_measurement(file, &import.options()?)?;
    let an = m.analyze(&AnalysisOptions {
        cutoff_hz: import.cutoff,
        contact_area,
        print_area,
    })?;
    let fit = write_analysis(out, &m, &an)?;
    let s = &an.summary;
    outln!(
        "slushsim measure: {}{}",
        s.source,
        if s.synthetic { " (SYNTHETIC)" } else { "" }
    );
    outln!(
        "  {} samples over {:.3} s at {:.1} Hz{}",
        s.samples,
        s.duration_s,
        s.sample_rate_hz,
        s.cutoff_hz
            .map(|c| format!(", low-pass {c} Hz"))
            .unwrap_or_default()
    );
    outln!(
        "  peak mu_x = {:.4} at t = {:.3} s, slip {:.4}",
        s.peak_force_coefficient,
        s.peak_time_s,
        s.peak_slip
    );
    outln!(
        "  F_z mean {:.1} N (range {:.1} .. {:.1} N); drum {:.3} m/s = {:.2} km/h",
        s.wheel_load_mean_n,
        s.wheel_load_min_n,
        s.wheel_load_max_n,
        s.drum_speed_mean_m_s,
        s.drum_speed_mean_km_h
    );
    for g in &s.gaps {
        outln!(
            "  warning: gap in the sampling before line {}: {} s -> {} s (not filled in)",
            g.line,
            g.from,
            g.to
        );
    }
    // the summary's warnings, the import's, with their hints in flags
    for w in &m.warnings {
        outln!("  warning: {}", super::hints::warning(w));
    }
    match &fit {
        Ok(f) => {
            let (c, r) = (&f.fit.coefficients, &f.fit);
            outln!(
                "  Magic Formula fit: B = {:.4}, C = {:.4}, D = {:.4}, E = {:.4}; RMS residual {:.5} ({:.1} x the noise {:.2e})",
                c.b,
                c.c,
                c.d,
                c.e,
                r.rms,
                r.rms / r.noise,
                r.noise
            );
            print_fit_warnings(&f.fit, "warning (Magic Formula fit)");
            outln!(
                "  wrote {}/derived.csv, measurement.json and longitudinal.tir{}",
                out.display(),
                if f.fit.warnings.is_empty() {
                    ""
                } else {
                    " (marked DO NOT USE AS IS)"
                }
            );
        }
        Err(e) => {
            outln!("  warning (Magic Formula fit): no fit: {e}");
            eprintln!("slushsim: warning: no Magic Formula fit: {e}");
            outln!("  wrote {}/derived.csv and measurement.json", out.display());
        }
    }
    Ok(())
}

/// The fit's warnings on standard output and standard error: that the
/// coefficients are not determined, or that the curve does not represent
/// the data.
fn print_fit_warnings(f: &slushsim::measure::fit::FitResult, lead: &str) {
    use slushsim::measure::fit::FitWarning;
    for w in &f.warnings {
        outln!("  {lead}: {w}");
        let what = match w {
            FitWarning::Undetermined { .. } | FitWarning::PeakOutsideData { .. } => {
                "the fit is not determined"
            }
            _ => "the fit does not represent the data",
        };
        eprintln!("slushsim: warning: {what}: {w}");
    }
}

/// `measure fit`: the Magic Formula fit of μ_x(S_x), printed and optionally written.
fn fit(file: &Path, import: &ImportArgs, shifts: bool, out: Option<&Path>) -> Result<()> {
    let m = read_measurement(file, &import.options()?)?;
    let mf = fit_measured(
        &m,
        &AnalysisOptions {
            cutoff_hz: import.cutoff,
            ..AnalysisOptions::default()
        },
        shifts,
    )?;
    let f = &mf.fit;
    let c = &f.coefficients;
    let e = &f.standard_errors;
    outln!(
        "slushsim measure fit: {}{}",
        m.source,
        if m.synthetic { " (SYNTHETIC)" } else { "" }
    );
    outln!(
        "  mu_x = D sin(C atan(B S - E (B S - atan(B S)))){}",
        if shifts { " + S_v, S = S_x + S_h" } else { "" }
    );
    outln!("  B = {:.6} ± {:.2e}", c.b, e.b);
    outln!("  C = {:.6} ± {:.2e}", c.c, e.c);
    outln!("  D = {:.6} ± {:.2e}", c.d, e.d);
    outln!("  E = {:.6} ± {:.2e}", c.e, e.e);
    if shifts {
        outln!("  S_h = {:.6} ± {:.2e}", c.sh, e.sh);
        outln!("  S_v = {:.6} ± {:.2e}", c.sv, e.sv);
    }
    outln!(
        "  RMS residual {:.5} over {} points ({} iterations); noise of the data {:.2e}",
        f.rms,
        f.points,
        f.iterations,
        f.noise
    );
    print_fit_warnings(f, "warning");
    outln!();
    out!("{}", mf.tir());
    if let Some(dir) = out {
        write_fit(dir, &mf)?;
    }
    Ok(())
}
