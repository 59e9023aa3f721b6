//! The virtual tire test (docs/model.md §19) on the reference scenario: the
//! written `tire.tir` read by the independent MF 6.1 evaluator of
//! `mf61_reference` gives the fitted curves and the model's points within
//! the reported residual; the file's peak μ_x in traction and braking at
//! the nominal load is the model's own; the load dependence has the friction
//! law's sign; the shards of a test give the single run's files.

use std::path::Path;
use std::sync::OnceLock;

use slushsim::scenario::Scenario;
use slushsim::study::{Quiet, Shard};
use slushsim::tire::{Channel, read_tir};
use slushsim::tiretest::{
    PatchGrowth, Sweep, TireTestOptions, TireTestOutcome, TireTestResult, TireTestSpec, merge, run,
};

use super::mf61_reference::RefTire;

/// A reduced matrix of the reference scenario: 3 loads × (11 κ, 10 α, 2 × 6
/// combined).
fn spec() -> TireTestSpec {
    TireTestSpec {
        loads: vec![0.5, 1.0, 1.5],
        kappa: vec![
            -0.3, -0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2, 0.3,
        ],
        alpha: vec![-12.0, -8.0, -4.0, -2.0, -1.0, 1.0, 2.0, 4.0, 8.0, 12.0],
        combined_alpha: vec![2.0, 8.0],
        combined_kappa: Some(vec![-0.2, -0.1, -0.05, 0.05, 0.1, 0.2]),
        ..TireTestSpec::default()
    }
}

fn scenario(spec: TireTestSpec) -> Scenario {
    Scenario {
        tire_test: Some(spec),
        ..Scenario::default()
    }
}

fn complete(sc: &Scenario, dir: &Path) -> TireTestResult {
    let opts = TireTestOptions {
        figures: false,
        ..TireTestOptions::new(dir)
    };
    match run(sc, "reference", &opts, &Quiet).unwrap() {
        TireTestOutcome::Complete { result, .. } => *result,
        TireTestOutcome::Shard(_) => panic!("no shard was asked for"),
    }
}

/// The reduced test, run once: (result, tire.tir's text, tire_test.csv's text).
fn reduced() -> &'static (TireTestResult, String, String) {
    static R: OnceLock<(TireTestResult, String, String)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = super::tempdir();
        let r = complete(&scenario(spec()), dir.path());
        let tir = std::fs::read_to_string(dir.path().join("tire.tir")).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("tire_test.csv")).unwrap();
        (r, tir, csv)
    })
}

#[test]
fn the_matrix_runs_steady_and_every_group_is_fitted() {
    let (r, tir, csv) = reduced();
    assert_eq!(r.runs, 3 * (11 + 10 + 12));
    assert_eq!(csv.lines().count(), r.runs + 1);
    // every passage starts from the entry state on the same column: steady
    // at the second
    assert!(
        r.conditions
            .iter()
            .all(|c| c.ok() && c.steady && c.passages == 2),
        "{:?}",
        r.conditions.iter().find(|c| !c.steady)
    );
    assert_eq!(r.passages, 2 * r.runs);
    let f = r.fit.as_ref().unwrap();
    for n in ["PCX1", "PDX1", "PKX1", "PKY1", "QDZ1", "RCY1"] {
        assert!(
            f.fitted.contains_key(n),
            "{n}: {:?}",
            f.not_determined.get(n)
        );
    }
    // the header names the scenario, the model and the matrix
    for want in [
        "virtual tire test (docs/model.md section 19) of the scenario reference",
        "rolling contact (section 17) with slip angle (section 18)",
        "matrix: loads 0.5, 1, 1.5 x FNOMIN",
        "patch = pressure",
        "99 conditions, 198 passages",
    ] {
        assert!(tir.contains(want), "{want}");
    }
    let t = read_tir(tir, "tire.tir").unwrap();
    assert_eq!((t.tire.fnomin, t.tire.unloaded_radius), (4000.0, 0.3));
    assert!((t.tire.longvl - 48.0 / 3.6).abs() < 1e-12);
    assert_eq!(t.tire, f.tire);
    // ISO 8855: F_y < 0 for α > 0
    assert!(f.tire.coefficients.PKY1 < 0.0);
}

/// The independent evaluator reads the written file: the library's curves
/// to 1e-9, the model's points within the residual the file reports.
#[test]
fn the_independent_evaluator_reads_the_file_and_reproduces_fit_and_points() {
    let (r, tir, _) = reduced();
    let f = r.fit.as_ref().unwrap();
    let reference = RefTire::parse(tir);
    for c in &r.conditions {
        let a = c.condition.alpha_deg.to_radians();
        for (kappa, alpha) in [(c.condition.kappa, a), (0.7 * c.condition.kappa, 0.5 * a)] {
            let lib = f.tire.forces_unchecked(kappa, alpha, c.fz);
            let (fx, fy, mz) = reference.eval(kappa, alpha, c.fz);
            for (x, y) in [(lib.fx, fx), (lib.fy, fy), (lib.mz, mz)] {
                assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{x} {y} at {c:?}");
            }
        }
    }
    for q in &f.residuals {
        let pts: Vec<_> = r
            .conditions
            .iter()
            .filter(|c| (c.fz - q.fz).abs() < 1e-6 * q.fz)
            .collect();
        let ss: f64 = pts
            .iter()
            .map(|c| {
                let (fx, fy, mz) =
                    reference.eval(c.condition.kappa, c.condition.alpha_deg.to_radians(), c.fz);
                let (m, d) = match q.channel {
                    Channel::Fx => (fx, c.mu_bar_x * c.fz),
                    Channel::Fy => (fy, c.mu_bar_y * c.fz),
                    Channel::Mz => (mz, c.aligning_moment * c.fz),
                };
                (m - d).powi(2)
            })
            .sum();
        let rms = (ss / pts.len() as f64).sqrt();
        assert_eq!(pts.len(), q.points);
        assert!(
            (rms - q.rms).abs() <= 1e-9 * q.rms.max(1e-12),
            "{:?} at {}: {rms} vs the reported {}",
            q.channel,
            q.fz,
            q.rms
        );
        // the file's header says it
        let line = format!("{} at F_z = {:.1} N: {:.4e}", q.channel.name(), q.fz, q.rms);
        assert!(tir.contains(&line), "{line}");
    }
}

/// The file's peak μ_x in traction and braking at FNOMIN is the model's own
/// peak of μ̄(κ), within the fit's residual there.
#[test]
fn the_files_traction_and_braking_peaks_are_the_models() {
    let (r, _, _) = reduced();
    let f = r.fit.as_ref().unwrap();
    let nominal: Vec<_> = r
        .conditions
        .iter()
        .filter(|c| c.condition.load_factor == 1.0 && c.condition.sweep == Sweep::Longitudinal)
        .collect();
    let rms = f
        .residuals
        .iter()
        .find(|q| q.channel == Channel::Fx && q.fz == 4000.0)
        .unwrap()
        .rms_normalised;
    let file = |k: f64| f.tire.forces_unchecked(k, 0.0, 4000.0).fx / 4000.0;
    let fine: Vec<f64> = (0..=600).map(|i| -0.3 + 0.001 * f64::from(i)).collect();
    let traction = nominal.iter().map(|c| c.mu_bar_x).fold(f64::MIN, f64::max);
    let braking = nominal.iter().map(|c| c.mu_bar_x).fold(f64::MAX, f64::min);
    let file_traction = fine.iter().map(|&k| file(k)).fold(f64::MIN, f64::max);
    let file_braking = fine.iter().map(|&k| file(k)).fold(f64::MAX, f64::min);
    assert!(braking < 0.0 && traction > 0.0, "{braking} {traction}");
    for (model, file, what) in [
        (traction, file_traction, "traction"),
        (braking, file_braking, "braking"),
    ] {
        assert!(
            (model - file).abs() <= 2.0 * rms,
            "{what}: the model's peak {model}, the file's {file}, the residual {rms}"
        );
    }
}

/// With the print kept (`patch = "area"`, F_n ∝ F_z) μ falls with the load
/// (μ_p0 = 1 > μ_p1 = 0.8, γ_p > 0 in the reference friction law), and the
/// file's load terms PDX2 and PDY2 have that sign.
#[test]
fn with_the_print_kept_mu_falls_with_the_load_as_the_pressure_factor_says() {
    let f = Scenario::default().friction;
    assert!(f.mu_p0 > f.mu_p1 && f.gamma_p > 0.0, "{f:?}");
    let dir = super::tempdir();
    let s = TireTestSpec {
        patch: PatchGrowth::Area,
        ..spec()
    };
    let r = complete(&scenario(s), dir.path());
    for (sweep, x, at) in [
        (Sweep::Longitudinal, 0.1, "kappa = 0.1"),
        (Sweep::Lateral, 4.0, "alpha = 4"),
    ] {
        let mu: Vec<f64> = r
            .conditions
            .iter()
            .filter(|c| c.condition.sweep == sweep)
            .filter(|c| {
                if sweep == Sweep::Longitudinal {
                    c.condition.kappa == x
                } else {
                    c.condition.alpha_deg == x
                }
            })
            .map(|c| c.mu_bar_x.hypot(c.mu_bar_y))
            .collect();
        assert_eq!(mu.len(), 3);
        assert!(mu[0] > mu[1] && mu[1] > mu[2], "{at}: {mu:?}");
    }
    let fit = r.fit.as_ref().unwrap();
    let c = &fit.tire.coefficients;
    assert!(
        fit.fitted.contains_key("PDX2") && c.PDX2 < 0.0,
        "PDX2 = {} ({:?})",
        c.PDX2,
        fit.not_determined.get("PDX2")
    );
    assert!(
        std::fs::read_to_string(dir.path().join("tire.tir"))
            .unwrap()
            .contains("patch = area")
    );
}

/// Two shards and a merge give the single run's tire_test.csv and tire.tir,
/// byte for byte; a shard alone writes no tire file.
#[test]
fn shards_and_their_merge_give_the_single_runs_files() {
    let s = TireTestSpec {
        loads: vec![1.0],
        kappa: vec![-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2],
        alpha: vec![-4.0, -2.0, 2.0, 4.0, 8.0, -8.0],
        combined_alpha: vec![4.0],
        combined_kappa: Some(vec![-0.1, -0.05, 0.05, 0.1, 0.2, -0.2]),
        ..TireTestSpec::default()
    };
    let sc = scenario(s);
    let one = super::tempdir();
    complete(&sc, one.path());
    let sharded = super::tempdir();
    for k in 0..2 {
        let opts = TireTestOptions {
            shard: Some(Shard::new(k, 2).unwrap()),
            figures: false,
            ..TireTestOptions::new(sharded.path())
        };
        match run(&sc, "reference", &opts, &Quiet).unwrap() {
            TireTestOutcome::Shard(o) => assert_eq!(o.ran, if k == 0 { 10 } else { 9 }),
            TireTestOutcome::Complete { .. } => panic!("a shard does not complete"),
        }
        assert!(!sharded.path().join("tire.tir").exists());
    }
    let opts = TireTestOptions {
        figures: false,
        ..TireTestOptions::new(sharded.path())
    };
    merge(&sc, "reference", &opts).unwrap();
    for f in ["tire_test.csv", "tire.tir"] {
        assert_eq!(
            std::fs::read(one.path().join(f)).unwrap(),
            std::fs::read(sharded.path().join(f)).unwrap(),
            "{f}"
        );
    }
    // another matrix in the same directory is refused, naming it
    let other = scenario(TireTestSpec {
        loads: vec![0.5],
        ..TireTestSpec::default()
    });
    let e = run(&other, "reference", &opts, &Quiet)
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds another virtual test"), "{e}");
}
