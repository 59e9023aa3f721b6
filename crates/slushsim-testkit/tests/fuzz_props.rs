//! The fuzz harnesses as property tests (issue 7, "Fuzzing"): arbitrary
//! scenario text and measurement bytes never panic; each gives an error
//! with a message or a checked result. The coverage-guided version of the
//! same harnesses ([`slushsim_testkit::fuzz_cases`]) is `fuzz/`
//! (docs/guide/testing.md, "Fuzzing"); this one runs a few hundred cases in
//! the default suite.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use slushsim_testkit::fuzz_cases as cases;

/// Keys of every section, as a scenario file spells them.
const KEYS: &[(&str, &str)] = &[
    ("run", "duration"),
    ("run", "output_interval"),
    ("solver", "method"),
    ("solver", "rtol"),
    ("solver", "atol"),
    ("solver", "dt"),
    ("solver", "max_step"),
    ("solver", "initial_step"),
    ("column", "layers"),
    ("column", "height_initial"),
    ("column", "height_final"),
    ("column", "height_profile"),
    ("column", "height_table"),
    ("column", "density_initial"),
    ("column", "density_max"),
    ("column", "compaction_exponent"),
    ("viscosity", "mu0"),
    ("viscosity", "b"),
    ("viscosity", "inertial_number"),
    ("viscosity", "confining_pressure"),
    ("layer_damping", "reference"),
    ("sub_block", "mass"),
    ("sub_block", "contact_area"),
    ("sub_block", "centrifugal"),
    ("friction", "mu_v0"),
    ("friction", "epsilon_v"),
    ("friction", "sign"),
    ("drive", "drum_speed"),
    ("drive", "slip"),
    ("drive", "tire_speed"),
    ("drive", "wheel_load"),
    ("drive", "sub_block_load"),
    ("initial", "sub_block_velocity"),
    ("initial", "deflection"),
];

/// Values of every kind a key may be given, good and bad.
const VALUES: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "3",
    "0.5",
    "1e-3",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "13.3",
    "4000",
    "\"rk4\"",
    "\"dopri5\"",
    "\"rodas4\"",
    "\"rodas5p\"",
    "\"table\"",
    "\"exponential\"",
    "\"granular\"",
    "\"contact\"",
    "\"drum\"",
    "\"linear\"",
    "true",
    "\"x\"",
    "[]",
    "[1, 2]",
    "{ t = [0, 0.001], h = [0.04, 0.03] }",
    "{ kind = \"constant\", value = 13.3 }",
    "{ kind = \"ramp\", from = 0.0, to = -0.3 }",
    "{ kind = \"ramp\", from = 1, to = 2, t_start = 1e300, t_end = 0 }",
    "{ kind = \"table\", t = [0, 0.001], values = [13, 14] }",
    "{ kind = \"table\", t = [0, 0], values = [1, 2] }",
    "{ kind = \"sine\" }",
];

/// A scenario file of up to eight keys drawn from [`KEYS`] and [`VALUES`].
fn scenario_text() -> impl Strategy<Value = String> {
    prop::collection::vec((0..KEYS.len(), 0..VALUES.len()), 0..8).prop_map(|picks| {
        let mut by_section: Vec<(&str, Vec<String>)> = Vec::new();
        for (k, v) in picks {
            let (section, key) = KEYS[k];
            let line = format!("{key} = {}", VALUES[v]);
            match by_section.iter_mut().find(|(s, _)| *s == section) {
                Some((_, lines)) => lines.push(line),
                None => by_section.push((section, vec![line])),
            }
        }
        by_section
            .into_iter()
            .map(|(s, lines)| format!("[{s}]\n{}\n", lines.join("\n")))
            .collect()
    })
}

/// A measurement file: a header of known and unknown columns in any order,
/// rows of numbers (some bad), any delimiter, optionally decimal commas.
fn measurement_text() -> impl Strategy<Value = String> {
    let cols = prop::sample::subsequence(
        vec![
            "t", "F_z", "F_x", "omega_T", "V_T", "omega_dr", "V_dr", "R_dyn", "x", "t",
        ],
        0..10,
    )
    .prop_shuffle();
    let cell = prop_oneof![
        4 => (-1e4f64..1e4).prop_map(|v| v.to_string()),
        1 => Just("nan".to_string()),
        1 => Just(String::new()),
        1 => Just("1e400".to_string()),
        1 => Just("0".to_string()),
    ];
    let delim = prop::sample::select(vec![",", ";", "\t"]);
    (
        cols,
        prop::collection::vec(prop::collection::vec(cell, 0..10), 0..12),
        delim,
        any::<bool>(),
    )
        .prop_map(|(cols, rows, d, comma)| {
            let mut s = cols.join(d) + "\n";
            for (k, r) in rows.iter().enumerate() {
                let mut r = r.clone();
                if let Some(first) = r.first_mut() {
                    *first = format!("{}", k as f64 * 1e-3);
                }
                let line = r.join(d);
                s.push_str(&if comma && d != "," {
                    line.replace('.', ",")
                } else {
                    line
                });
                s.push('\n');
            }
            s
        })
}

proptest! {
    // failing cases are kept beside this file, in
    // fuzz_props.proptest-regressions (this crate's tests have no main.rs
    // for proptest's default place), and replayed first
    #![proptest_config(ProptestConfig {
        cases: 96,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_scenario_text_gives_an_error_or_a_run(text in scenario_text()) {
        if let Err(m) = cases::scenario_text(&text) {
            prop_assert!(!m.trim().is_empty());
        }
    }

    #[test]
    fn any_bytes_as_a_scenario_never_panic(data in prop::collection::vec(any::<u8>(), 0..200)) {
        cases::scenario_bytes(&data);
    }

    #[test]
    fn any_measurement_text_gives_an_error_or_a_checked_series(
        text in measurement_text(),
        flags in any::<u8>(),
    ) {
        if let Err(m) = cases::measurement_text(&text, &cases::import_options(flags)) {
            prop_assert!(!m.trim().is_empty());
        }
    }

    #[test]
    fn any_bytes_as_a_measurement_never_panic(data in prop::collection::vec(any::<u8>(), 0..300)) {
        cases::measurement_csv_bytes(&data);
    }
}

/// The reference scenario runs through the harness (so the property tests
/// reach the solver, not only the parser).
#[test]
fn the_harness_runs_the_reference_scenario_capped() {
    // 14 s capped to 2 ms, sampled every 1 ms: t = 0, 1, 2 ms
    let samples = cases::scenario_text(slushsim::scenario::REFERENCE_TOML).unwrap();
    assert_eq!(samples, 3);
    let braking = "[drive]\nslip = { kind = \"ramp\", from = 0.0, to = -0.3 }\n[solver]\nmethod = \"dopri5\"\n";
    assert!(cases::scenario_text(braking).is_ok());
}

/// Every seed of the fuzz corpus goes through the harness without a panic.
#[test]
fn the_fuzz_seed_corpus_passes_the_harness() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus");
    let mut n = 0;
    for (dir, f) in [
        ("scenario", cases::scenario_bytes as fn(&[u8])),
        ("measurement_csv", cases::measurement_csv_bytes),
    ] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            f(&std::fs::read(e.unwrap().path()).unwrap());
            n += 1;
        }
    }
    assert!(n >= 10, "{n} seeds");
}
