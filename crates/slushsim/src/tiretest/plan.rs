//! The virtual test as a study (docs/model.md §19): the scenario prepared
//! for steady conditions, and one design point per condition of the
//! matrix, each run by [`crate::study::Runner::Steady`].
//!
//! A condition at load factor l, slip κ and slip angle α is the prepared
//! scenario with
//! - `drive.wheel_load.value = l·F_z0`, `drive.slip.value = κ`,
//!   `drive.slip_angle.value = α` \[deg\] (constant signals; F_z0, the
//!   scenario's wheel load at t = 0, is `FNOMIN`);
//! - `sub_block.print_area = l·A_print` and `contact.length = l·L_c` with
//!   the default patch law (`A_print ∝ F_z`), the scenario's own with
//!   `patch = "area"`.
//!
//! The prepared scenario holds the slush at its column at t = 0 (height
//! constant: a steady test, not the drum run's squeezing-out), drops the
//! `[measurement]`, `[calibration]` and `[tire_test]` sections, runs the
//! rolling contact at every revolution, and lasts long enough for
//! `max_passages` revolutions of the slowest condition.

use super::spec::{PatchGrowth, SpecError, TireTestSpec};
use super::{TireTestError, TireTestRun};
use crate::model::{ContactMode, HeightProfile, SignalSpec};
use crate::rolling::SteadyOptions;
use crate::scenario::Scenario;
use crate::study::design::Keep;
use crate::study::params::{Domain, Parameter};
use crate::study::plan::{AnalysisSpec, DesignKind, DesignSpec};
use crate::study::{Plan, Runner};

/// The key paths of a condition's values, in the order of a design point.
pub const KEYS: [&str; 5] = [
    "drive.wheel_load.value",
    "drive.slip.value",
    "drive.slip_angle.value",
    "sub_block.print_area",
    "contact.length",
];

/// The steadiness options of the spec.
pub(crate) fn steady_options(spec: &TireTestSpec) -> SteadyOptions {
    SteadyOptions {
        tolerance: spec.tolerance,
        max_passages: spec.max_passages,
        ..SteadyOptions::default()
    }
}

/// Lays out the virtual test of `scenario` (named `name`) over `spec`.
pub fn plan(
    scenario: &Scenario,
    spec: &TireTestSpec,
    name: &str,
) -> Result<TireTestRun, TireTestError> {
    spec.validate()?;
    if scenario.drive.sub_block_load.is_some() {
        return Err(SpecError {
            key: "loads",
            value: "(drive.sub_block_load)".into(),
            valid: "factors of the wheel load: give drive.wheel_load, not drive.sub_block_load",
        }
        .into());
    }
    let model = scenario.build(name)?;
    let inp = model.inputs(0.0);
    let (fnomin, radius, speed) = (inp.wheel_load, inp.radius, inp.drum_speed);
    let conditions = spec.conditions();
    let mut s = prepared(scenario, fnomin, inp.column.height);
    let (area, length) = (
        s.sub_block.print_area,
        s.contact.contact_length(s.sub_block.print_area),
    );
    s.contact.length = Some(length);
    // max_passages revolutions of the slowest belt, V_T = V_dr cos α (1 + κ)
    let slowest = conditions
        .iter()
        .map(|c| speed * c.alpha_deg.to_radians().cos() * (1.0 + c.kappa))
        .fold(f64::INFINITY, f64::min);
    let period = 2.0 * std::f64::consts::PI * radius / slowest;
    s.run.duration = (spec.max_passages as f64 + 1.0) * period;
    let points: Vec<Vec<toml::Value>> = conditions
        .iter()
        .map(|c| {
            let l = match spec.patch {
                PatchGrowth::Pressure => c.load_factor,
                PatchGrowth::Area => 1.0,
            };
            [
                c.load_factor * fnomin,
                c.kappa,
                c.alpha_deg,
                l * area,
                l * length,
            ]
            .map(toml::Value::Float)
            .to_vec()
        })
        .collect();
    let plan = Plan {
        slushsim_version: env!("CARGO_PKG_VERSION").to_string(),
        source: name.to_string(),
        layers: s.column.layers,
        base: s,
        parameters: parameters(&points),
        design: DesignSpec {
            kind: DesignKind::List,
            n: None,
            seed: 1,
            second_order: false,
            file: None,
        },
        saltelli: None,
        keep: Keep::None,
        analysis: AnalysisSpec::default(),
        points,
        runner: Runner::Steady(steady_options(spec)),
    };
    // every condition's scenario must build: a bad one is refused before
    // anything runs (the largest load and print, the extreme slips)
    for i in 0..plan.len() {
        plan.scenario(i)?.build(name)?;
    }
    Ok(TireTestRun {
        name: name.to_string(),
        spec: spec.clone(),
        conditions,
        fnomin,
        radius,
        speed,
        plan,
        scenario: scenario.clone(),
    })
}

/// The scenario of every condition before its values are set: the slush
/// held at its column of t = 0 (height `h` \[m\]), the rolling contact at
/// every revolution, constant signals of load `fnomin` \[N\], no slip, no
/// slip angle, and no `[measurement]`, `[calibration]` or `[tire_test]`.
fn prepared(scenario: &Scenario, fnomin: f64, h: f64) -> Scenario {
    let mut s = scenario.clone();
    s.measurement = None;
    s.calibration = None;
    s.tire_test = None;
    s.contact.mode = ContactMode::Rolling;
    s.contact.every = 1;
    s.column.height_initial = h;
    s.column.height_final = h;
    s.column.height_profile = HeightProfile::Linear;
    s.column.height_table = None;
    s.column.height_change_time = None;
    let d = &mut s.drive;
    d.wheel_load = Some(SignalSpec::constant(fnomin));
    d.sub_block_load = None;
    d.slip = Some(SignalSpec::constant(0.0));
    d.tire_speed = None;
    d.slip_angle = Some(SignalSpec::constant(0.0));
    s
}

/// The study's parameters: one per key of [`KEYS`], its values those of
/// the design points in their order of first appearance.
fn parameters(points: &[Vec<toml::Value>]) -> Vec<Parameter> {
    KEYS.iter()
        .enumerate()
        .map(|(j, k)| {
            let mut values: Vec<toml::Value> = Vec::new();
            for p in points {
                if !values.contains(&p[j]) {
                    values.push(p[j].clone());
                }
            }
            Parameter {
                key: (*k).to_string(),
                domain: Domain::Values { values },
                integer: false,
            }
        })
        .collect()
}
