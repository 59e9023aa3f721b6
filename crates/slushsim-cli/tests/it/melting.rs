//! Melting and liquid water (docs/model.md §16): the heat identity at
//! every sample, melt-out against a hand calculation from E_i(t), the
//! viscosity coupling, and the one-way model leaving the mechanics alone.

use slushsim::model::thermal::{LATENT_HEAT, Thermal};
use slushsim::model::{HeightProfile, HeightTable, Model, ModelParams, ThermalCoupling};
use slushsim::output::MeltSummary;
use slushsim::run::{Observer, Recorder, RunOptions, RunResult, Sample, run};
use slushsim::scenario::Scenario;
use slushsim::solver::SolverOptions;

fn solve(p: ModelParams, interval: f64) -> (Model, Recorder, RunResult) {
    let ro = RunOptions {
        duration: 14.0,
        output_interval: interval,
    };
    let m = Model::new(p, ro.duration).unwrap();
    let mut rec = Recorder::default();
    let res = run(&m, &ro, &SolverOptions::default(), &mut rec).unwrap();
    (m, rec, res)
}

fn scenario_of(p: &ModelParams) -> Scenario {
    Scenario {
        column: p.column.clone(),
        thermal: p.thermal.clone(),
        sub_block: p.sub_block.clone(),
        ..Scenario::default()
    }
}

/// Largest |L_f·melted + Σ m_i c_w T_i + heat carried out − Σ E_i| over the
/// samples, relative to the heat at that sample (plus 1 µJ).
fn identity_error(p: &ModelParams, rec: &Recorder) -> f64 {
    let n = rec.v.len();
    let (a, cw) = (p.sub_block.contact_area, p.thermal.water_heat_capacity);
    let mut worst = 0.0f64;
    for k in 0..rec.len() {
        let m = rec.density[k] * a * rec.height[k] / n as f64;
        let sensible: f64 = (0..n).map(|i| m * cw * rec.temperature[i][k]).sum();
        let heat: f64 = (0..n).map(|i| rec.heat[i][k]).sum();
        let lhs = p.thermal.latent_heat * rec.melted_mass[k] + sensible + rec.heat_out[k];
        worst = worst.max((lhs - heat).abs() / (heat + 1e-6));
    }
    worst
}

#[test]
fn heat_identity_holds_at_every_sample_of_the_reference() {
    let p = ModelParams::default();
    let (_, rec, _) = solve(p.clone(), 1e-3);
    let e = identity_error(&p, &rec);
    assert!(e < 1e-8, "relative error of the heat identity {e:.3e}");
    // mass leaves the column (κ = 0): warm water takes sensible heat along
    assert!(*rec.heat_out.last().unwrap() > 1.0);
}

#[test]
fn melt_out_matches_a_hand_calculation_from_the_heat_of_the_run() {
    let p = ModelParams::default();
    let (_, rec, res) = solve(p.clone(), 1e-3);
    let summary = MeltSummary::new(&scenario_of(&p), &res);
    let law = Thermal::new(&p.thermal);
    let n = rec.v.len();
    let (a, phi0, eps) = (p.sub_block.contact_area, law.phi0, law.eps);
    // the layer's ice melts when ∫ dE_i / (L_f m_i) reaches φ0 − φ* − ε ln(φ*/φ0)
    let phi_out = 1e-6 * phi0;
    let need = phi0 - phi_out - eps * (1e-6f64).ln();
    let mass = |k: usize| rec.density[k] * a * rec.height[k] / n as f64;
    for i in 0..n {
        let mut x = 0.0;
        let mut hand = None;
        for k in 1..rec.len() {
            let m_mid = 0.5 * (mass(k - 1) + mass(k));
            let dx = (rec.heat[i][k] - rec.heat[i][k - 1]) / (LATENT_HEAT * m_mid);
            if x + dx >= need {
                let s = (need - x) / dx;
                hand = Some(rec.t[k - 1] + s * (rec.t[k] - rec.t[k - 1]));
                break;
            }
            x += dx;
        }
        match (hand, summary.melt_out_time[i]) {
            (Some(h), Some(r)) => {
                assert!((h - r).abs() < 1e-4, "layer {}: hand {h} run {r}", i + 1)
            }
            (None, None) => {}
            (h, r) => panic!("layer {}: hand {h:?} run {r:?}", i + 1),
        }
    }
    // docs/model.md §16's rough estimate: the top layer near 3.5 s, layer 8 near 4.4 s, layer 5 near 7.4 s
    let t = &summary.melt_out_time;
    for (layer, lo, hi) in [(9, 3.3, 4.0), (8, 4.1, 4.9), (5, 7.0, 8.0)] {
        let tm = t[layer - 1].unwrap();
        assert!((lo..hi).contains(&tm), "layer {layer} melts out at {tm}");
    }
    assert_eq!(t[0], None);
}

/// Keeps the viscosity of the top layer's interface and its ice fraction.
#[derive(Default)]
struct Top {
    rec: Recorder,
    viscosity: f64,
    ice: f64,
}

impl Observer for Top {
    fn on_start(&mut self, m: &Model, samples: usize) {
        self.rec.on_start(m, samples)
    }
    fn on_sample(&mut self, m: &Model, s: &Sample) -> Result<(), slushsim::run::ObserverError> {
        let n = m.layers();
        self.viscosity = s.obs.shear[n - 1].viscosity;
        self.ice = s.y[m.iphi(n - 1)];
        self.rec.on_sample(m, s)
    }
}

#[test]
fn viscosity_coupling_closes_energy_and_melted_layers_are_water() {
    let mut p = ModelParams::default();
    p.thermal.coupling = ThermalCoupling::Viscosity;
    let ro = RunOptions {
        duration: 14.0,
        output_interval: 1e-2,
    };
    let m = Model::new(p.clone(), ro.duration).unwrap();
    assert!(m.has_thermal_states());
    let mut top = Top::default();
    let res = run(&m, &ro, &SolverOptions::default(), &mut top).unwrap();
    assert!(
        res.budget.relative_residual.abs() < 1e-7,
        "{}",
        res.budget.relative_residual
    );
    let e = identity_error(&p, &top.rec);
    assert!(e < 1e-6, "relative error of the heat identity {e:.3e}");
    let s = MeltSummary::new(&scenario_of(&p), &res);
    assert!(s.melt_out_time[8].is_some(), "{s:?}");
    // the top layer is water: the viscosity above its lower face is μ_w
    let mu_w = p.thermal.water_viscosity;
    assert!(top.ice < 1e-6 * p.thermal.ice_fraction, "{}", top.ice);
    assert!(
        (top.viscosity - mu_w).abs() < 1e-3 * mu_w,
        "{} vs {mu_w}",
        top.viscosity
    );
}

#[test]
fn one_way_melting_leaves_the_mechanics_bit_for_bit() {
    let (_, a, ra) = solve(ModelParams::default(), 1e-2);
    let mut p = ModelParams::default();
    p.thermal.ice_fraction = 0.5;
    p.thermal.latent_heat = 1e5;
    let (_, b, rb) = solve(p, 1e-2);
    assert_eq!(ra.stats, rb.stats);
    assert_eq!(a.v, b.v);
    assert_eq!(a.heat, b.heat);
    assert_ne!(a.ice, b.ice);
}

#[test]
fn a_column_that_gains_mass_takes_in_fresh_ice_and_keeps_the_identity() {
    let mut p = ModelParams::default();
    p.column.height_profile = HeightProfile::Table;
    p.column.height_table = Some(HeightTable {
        t: vec![0.0, 14.0],
        h: vec![0.030, 0.040],
    });
    let (m, rec, _) = solve(p.clone(), 1e-2);
    assert!(m.has_thermal_states());
    let e = identity_error(&p, &rec);
    assert!(e < 1e-6, "relative error of the heat identity {e:.3e}");
    // ice fractions stay physical where fresh slush mixes in
    assert!(rec.ice.iter().all(|l| l.iter().all(|&x| x > -1e-12)));
}

#[test]
fn paper_default_is_unchanged() {
    // the reference run as before melting and the consistent column existed
    // (pinned after the ramp-corner fix of issue 7, which changed the step
    // sequence from 465/27/3391 and the results within the tolerance, and
    // again after the stages at a step's end moved inside it, issue 28:
    // 471/35/3473 before; one right-hand side fewer, 3259 before, since f
    // comes with the Jacobian at a step's start and the last step needs none;
    // the heats moved by 4e-15 with the Gauss–Lobatto quadrature nodes,
    // 108.75377224164677 and 75.375986617748 J before)
    let (_, rec, res) = solve(ModelParams::default(), 1e-3);
    assert_eq!(
        (
            res.stats.steps,
            res.stats.rejected_steps,
            res.stats.rhs_evals
        ),
        (449, 23, 3258)
    );
    assert_eq!(res.budget.friction_heat, 108.7537722416429);
    assert_eq!(res.heat_per_layer[8], 75.37598661774817);
    let k = rec.peak_index();
    assert_eq!(rec.force_coefficient[k], 0.29779328906081304);
}

#[test]
fn summary_and_report_say_which_layers_melt_out_and_when() {
    use assert_cmd::Command;
    let dir = crate::tempdir();
    let out = dir.path().join("res");
    Command::cargo_bin("slushsim")
        .unwrap()
        .args(["run", "-q", "--out"])
        .arg(&out)
        .assert()
        .success();
    let json = crate::summary(&out);
    let times = json["melting"]["melt_out_time"].as_array().unwrap();
    assert_eq!(times.len(), 9);
    assert!(times[0].is_null() && times[8].as_f64().unwrap() > 3.0);
    assert!(json["melting"]["melted_mass"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in ["ice_1", "ice_9", "T_1", "T_9", "melted_mass"] {
        assert!(header.split(',').any(|h| h == c), "{c} missing");
    }
    Command::cargo_bin("slushsim")
        .unwrap()
        .arg("report")
        .arg(&out)
        .assert()
        .success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("6 of 9 layers melt out: layer 9 at 3.6"),
        "report"
    );
    assert!(html.contains("keeps ice"));
}
