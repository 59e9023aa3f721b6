//! What one fuzz input does: the harnesses of the libFuzzer targets
//! (`fuzz/fuzz_targets/`) and of the property tests of the default suite
//! (`crates/slushsim-testkit/tests/fuzz_props.rs`), which both call this
//! module, so they exercise exactly the same path. Every function here must
//! return (an error or a checked result) and never panic, whatever the
//! input.

use slushsim::measure::csv::parse;
use slushsim::measure::fit::fit_magic_formula;
use slushsim::measure::{AnalysisOptions, ImportOptions};
use slushsim::run::{Recorder, run};
use slushsim::scenario::Scenario;
use slushsim::solver::Method;

/// Longest simulated time of one input \[s\]: a few hundred steps at most.
pub const MAX_DURATION: f64 = 2e-3;
/// Most layers of one input.
pub const MAX_LAYERS: usize = 12;
/// Most solver steps of one input.
pub const MAX_STEPS: u64 = 4000;

/// Caps a parsed scenario so that its run takes milliseconds. Values that
/// validation must reject (NaN, ≤ 0, …) are left as they are, so the caps
/// never hide an invalid input.
pub fn cap(s: &mut Scenario) {
    let d = s.run.duration;
    if d.is_finite() && d > MAX_DURATION {
        s.run.duration = MAX_DURATION;
    }
    let d = s.run.duration;
    let oi = s.run.output_interval;
    if d.is_finite() && d > 0.0 && oi.is_finite() && oi > 0.0 && oi < d / 50.0 {
        s.run.output_interval = d / 50.0;
    }
    s.column.layers = s.column.layers.min(MAX_LAYERS);
    s.solver.max_steps = s.solver.max_steps.min(MAX_STEPS);
    let dt = s.solver.dt;
    if s.solver.method == Method::Rk4 && dt.is_finite() && dt > 0.0 && d.is_finite() && d > 0.0 {
        s.solver.dt = dt.max(d / MAX_STEPS as f64);
    }
    // a measurement is a file: the CSV target covers the import
    s.measurement = None;
}

/// Scenario text → parse → cap → validate and build → run. `Ok(samples)` of
/// a finished run, `Err(message)` for any rejected input.
pub fn scenario_text(text: &str) -> Result<usize, String> {
    let mut s = Scenario::from_toml(text, "fuzz.toml").map_err(|e| e.to_string())?;
    cap(&mut s);
    let model = s.build("fuzz.toml").map_err(|e| e.to_string())?;
    let mut rec = Recorder::default();
    let res = run(&model, &s.run, &s.solver, &mut rec).map_err(|e| e.to_string())?;
    assert_eq!(res.samples, rec.len(), "every sample reaches the observer");
    assert!(res.samples >= 2, "a run has its first and last sample");
    Ok(res.samples)
}

/// Arbitrary bytes as a scenario (the CLI reads files as UTF-8 text).
pub fn scenario_bytes(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        check_message(scenario_text(text));
    }
}

/// Import options steered by the first byte, so the fuzzer reaches every
/// delimiter and decimal-separator path.
pub fn import_options(flags: u8) -> ImportOptions {
    let mut o = ImportOptions {
        delimiter: match flags & 3 {
            0 => None,
            1 => Some(','),
            2 => Some(';'),
            _ => Some('\t'),
        },
        decimal_comma: match (flags >> 2) & 3 {
            0 => None,
            1 => Some(false),
            _ => Some(true),
        },
        ..ImportOptions::default()
    };
    if flags & 16 != 0 {
        o.units.insert("t".into(), "ms".into());
        o.units.insert("F_z".into(), "kN".into());
    }
    o
}

/// CSV text → import → analysis (raw and filtered) → fit → drive tables →
/// model. `Ok(samples)` when the file was read, `Err(message)` when not.
pub fn measurement_text(text: &str, o: &ImportOptions) -> Result<usize, String> {
    let m = parse(text, "fuzz.csv", o).map_err(|e| e.to_string())?;
    let n = m.t.len();
    assert!(n >= 2, "an imported series has at least 2 samples");
    assert!(m.t.windows(2).all(|w| w[1] > w[0]), "time increases");
    for x in [
        &m.wheel_load,
        &m.longitudinal_force,
        &m.tire_speed,
        &m.drum_speed,
    ] {
        assert_eq!(x.len(), n);
        assert!(x.iter().all(|v| v.is_finite()), "channels are finite");
    }
    for cutoff in [None, Some(20.0)] {
        let a = AnalysisOptions {
            cutoff_hz: cutoff,
            ..AnalysisOptions::default()
        };
        // a cut-off above Nyquist is a typed error, not a panic
        let Ok(an) = m.analyze(&a) else { continue };
        let d = an.filtered.as_ref().unwrap_or(&an.raw);
        let _ = fit_magic_formula(&d.slip, &d.force_coefficient, false);
        let _ = slushsim::measure::csv::derived_csv(&m, &an);
        // conditioning a measurement is a typed error or a drive, never a panic
        if let Ok((sc, _)) = Scenario::default().with_measured_drive(&m, an.filtered.as_ref()) {
            let _ = sc.build("fuzz.csv");
        }
        let _ = m.force_coefficient_signal(an.filtered.as_ref());
    }
    Ok(n)
}

/// Arbitrary bytes as a measurement file: the first byte picks the options.
pub fn measurement_csv_bytes(data: &[u8]) {
    let Some((&flags, rest)) = data.split_first() else {
        return;
    };
    if let Ok(text) = std::str::from_utf8(rest) {
        check_message(measurement_text(text, &import_options(flags)));
    }
}

/// A rejected input has a message to show.
fn check_message(r: Result<usize, String>) {
    if let Err(m) = r {
        assert!(!m.trim().is_empty(), "an error has a message");
    }
}
