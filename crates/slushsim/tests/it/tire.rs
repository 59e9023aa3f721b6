//! The MF 6.1 tire (docs/model.md §19): the library's evaluator against
//! the independent one of `mf61_reference`, the file's round trip, the fit's
//! round trip, and the refusals.

use std::collections::BTreeMap;

use slushsim::tire::{
    FitOptions, Mf61, TireFile, TirePoint, evaluate, fit_mf61, read_tir, write_tir,
};

use super::mf61_reference::RefTire;

/// A tire with every coefficient of the model away from neutral (ISO signs,
/// magnitudes of a passenger-car tire). RBX2, RBY2, RVY4 act through
/// cos(atan(·)), which is even, and RVY5 with RVY1 through a product of
/// odd functions: the fit gives them ≥ 0 (docs/decisions.md), so the truth
/// has them ≥ 0.
fn truth() -> Mf61 {
    let mut t = Mf61::neutral(4000.0, 0.31, 13.3);
    let c = &mut t.coefficients;
    for (name, v) in [
        ("PCX1", 1.6),
        ("PDX1", 1.1),
        ("PDX2", -0.1),
        ("PEX1", 0.3),
        ("PEX2", 0.2),
        ("PEX3", -0.15),
        ("PEX4", 0.1),
        ("PKX1", 22.0),
        ("PKX2", 5.0),
        ("PKX3", -0.3),
        ("PHX1", 0.002),
        ("PHX2", -0.001),
        ("PVX1", 0.01),
        ("PVX2", -0.005),
        ("PCY1", 1.35),
        ("PDY1", 1.0),
        ("PDY2", -0.12),
        ("PEY1", -0.8),
        ("PEY2", -0.3),
        ("PEY3", 0.1),
        ("PKY1", -18.0),
        ("PKY2", 1.6),
        ("PKY4", 1.9),
        ("PHY1", 0.003),
        ("PHY2", 0.002),
        ("PVY1", 0.02),
        ("PVY2", -0.01),
        ("QBZ1", 9.0),
        ("QBZ2", -1.5),
        ("QBZ3", 0.5),
        ("QCZ1", 1.3),
        ("QDZ1", 0.09),
        ("QDZ2", -0.01),
        ("QEZ1", -1.5),
        ("QEZ2", 0.3),
        ("QEZ3", 0.1),
        ("QEZ4", 0.2),
        ("QHZ1", 0.003),
        ("QHZ2", 0.001),
        ("RBX1", 12.0),
        ("RBX2", 9.0),
        ("RCX1", 1.05),
        ("REX1", -0.3),
        ("RHX1", 0.005),
        ("RBY1", 7.0),
        ("RBY2", 3.5),
        ("RBY3", 0.01),
        ("RCY1", 1.05),
        ("REY1", -0.2),
        ("RHY1", 0.01),
        ("RVY1", 0.05),
        ("RVY2", -0.02),
        ("RVY4", 50.0),
        ("RVY5", 1.9),
        ("RVY6", -10.0),
    ] {
        *c.get_mut(name).unwrap() = v;
    }
    t
}

/// `truth` with the terms the fit never touches switched on too: the
/// residual moment, the moment arm, the pressure terms (off nominal
/// pressure) and the second-order combined terms, for the evaluator test.
fn everything() -> Mf61 {
    let mut t = truth();
    t.inflpres = 2.4e5;
    t.nompres = 2.2e5;
    let c = &mut t.coefficients;
    for (name, v) in [
        ("QBZ9", 10.0),
        ("QBZ10", 0.2),
        ("QDZ6", 0.002),
        ("QDZ7", -0.001),
        ("SSZ1", 0.02),
        ("SSZ2", 0.01),
        ("PPX1", -0.3),
        ("PPX2", 0.2),
        ("PPX3", -0.1),
        ("PPX4", 0.05),
        ("PPY1", -0.4),
        ("PPY2", 0.6),
        ("PPY3", -0.08),
        ("PPY4", 0.1),
        ("PPZ1", -0.3),
        ("REX2", 0.1),
        ("REY2", 0.1),
        ("RHY2", 0.004),
    ] {
        *c.get_mut(name).unwrap() = v;
    }
    t
}

fn file_of(t: &Mf61) -> TireFile {
    TireFile {
        tire: t.clone(),
        ranges: slushsim::tire::Ranges {
            kappa: (-0.3, 0.3),
            alpha: (-0.21, 0.21),
            fz: (2000.0, 6000.0),
        },
        header: Default::default(),
    }
}

/// The library and the independent evaluator agree to 1e-9 (relative to
/// the load, for forces, and to F_z R_0, for M_z) on a grid of loads,
/// slips and slip angles, read from the written file.
#[test]
fn the_written_file_gives_the_independent_evaluators_curves() {
    for t in [truth(), everything()] {
        let text = write_tir(&file_of(&t));
        let reference = RefTire::parse(&text);
        let back = read_tir(&text, "t.tir").unwrap();
        assert_eq!(back.tire, t, "the file reads back to the same tire");
        let mut worst: f64 = 0.0;
        for fz in [1500.0, 4000.0, 6500.0] {
            for i in -12..=12 {
                let kappa = 0.04 * i as f64;
                for j in -10..=10 {
                    let alpha = (1.5 * j as f64).to_radians();
                    let f = evaluate(&back.tire, kappa, alpha, fz).unwrap();
                    let (fx, fy, mz) = reference.eval(kappa, alpha, fz);
                    for (got, want, scale, what) in [
                        (f.fx, fx, fz, "F_x"),
                        (f.fy, fy, fz, "F_y"),
                        (f.mz, mz, fz * 0.31, "M_z"),
                    ] {
                        let e = (got - want).abs() / scale;
                        worst = worst.max(e);
                        assert!(
                            e < 1e-9,
                            "{what} at kappa {kappa}, alpha {alpha}, F_z {fz}: {got} vs {want}"
                        );
                    }
                }
            }
        }
        // a real comparison: the curves are not flat
        let (fx, fy, _) = reference.eval(0.1, 0.1, 4000.0);
        let (_, _, mz) = reference.eval(0.0, 0.05, 4000.0);
        assert!(fx > 1000.0 && fy < -1000.0 && mz > 10.0, "{fx} {fy} {mz}");
        assert!(worst < 1e-12, "worst relative difference {worst:e}");
    }
}

/// Pure slip is the combined formula at the other slip zero, with the signs
/// of ISO 8855: F_x > 0 in traction, F_y < 0 and M_z > 0 for α > 0.
#[test]
fn pure_slip_signs_follow_iso() {
    let t = truth();
    let f = evaluate(&t, 0.1, 0.0, 4000.0).unwrap();
    assert!(f.fx > 0.0 && (f.fx - f.fx0).abs() == 0.0, "{f:?}");
    let b = evaluate(&t, -0.1, 0.0, 4000.0).unwrap();
    assert!(b.fx < 0.0);
    let l = evaluate(&t, 0.0, 0.05, 4000.0).unwrap();
    assert!(
        l.fy < 0.0 && l.fy == l.fy0 && l.mz > 0.0 && l.kya < 0.0,
        "{l:?}"
    );
    // at the nominal load, K_xk = PKX1 F_z (eq. 4.E15)
    assert!((f.kxk - 22.0 * 4000.0).abs() < 1e-9);
}

/// The conditions of the default virtual test (issue 26): 5 loads 0.5–1.5 ×
/// F_z0; κ from −0.3 to 0.3 at α = 0, α from −12° to 12° at κ = 0, κ
/// sweeps at α = 2°, 4°, 8°.
fn matrix(fz0: f64) -> Vec<(f64, f64, f64)> {
    let mut v = Vec::new();
    for l in [0.5, 0.75, 1.0, 1.25, 1.5] {
        let fz = l * fz0;
        for i in -12..=12 {
            v.push((fz, 0.025 * i as f64, 0.0));
        }
        for j in -12..=12 {
            if j != 0 {
                v.push((fz, 0.0, (j as f64).to_radians()));
            }
        }
        for a in [2.0f64, 4.0, 8.0] {
            for i in -6..=6 {
                if i != 0 {
                    v.push((fz, 0.05 * i as f64, a.to_radians()));
                }
            }
        }
    }
    v
}

fn points_from(reference: &RefTire, m: &[(f64, f64, f64)]) -> Vec<TirePoint> {
    m.iter()
        .map(|&(fz, kappa, alpha)| {
            let (fx, fy, mz) = reference.eval(kappa, alpha, fz);
            TirePoint {
                fz,
                kappa,
                alpha,
                fx: Some(fx),
                fy: Some(fy),
                mz: Some(mz),
            }
        })
        .collect()
}

/// Round trip: a file of known coefficients → points of the independent
/// evaluator → fit → every coefficient of the model back within 1e-6
/// relative, none left neutral but the ones the fit never fits.
#[test]
fn a_fit_to_the_points_of_known_coefficients_gives_them_back() {
    let t = truth();
    let reference = RefTire::parse(&write_tir(&file_of(&t)));
    let pts = points_from(&reference, &matrix(4000.0));
    let t0 = std::time::Instant::now();
    let f = fit_mf61(&pts, &FitOptions::new(4000.0, 0.31, 13.3)).unwrap();
    eprintln!(
        "MF 6.1 fit of {} points: {:.3} s, {} iterations",
        pts.len(),
        t0.elapsed().as_secs_f64(),
        f.iterations
    );
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    let mut bad = BTreeMap::new();
    for i in slushsim::tire::Coefficients::INFO.iter().filter(|i| i.used) {
        let want = t.coefficients.get(i.name).unwrap();
        let got = f.tire.coefficients.get(i.name).unwrap();
        if (got - want).abs() > 1e-6 * want.abs().max(1e-3) {
            bad.insert(i.name, (got, want));
        }
    }
    assert!(bad.is_empty(), "{bad:?}\nneutral: {:?}", f.not_determined);
    let never = ["QBZ9", "QBZ10", "QDZ6", "QDZ7", "SSZ1", "SSZ2"];
    for n in never {
        assert!(f.not_determined.contains_key(n), "{n}");
    }
    assert_eq!(
        f.fitted.len(),
        14 + 13 + 12 + 5 + 11,
        "{:?}",
        f.not_determined
    );
    for r in &f.residuals {
        assert!(r.rms_normalised < 1e-9, "{r:?}");
    }
}

/// Points at one load and α = 0 only (a drum test): the pure longitudinal
/// curve is fitted, the load terms and everything lateral stay neutral and
/// are listed with why.
#[test]
fn one_load_without_slip_angle_leaves_the_load_and_lateral_terms_neutral() {
    let t = truth();
    let reference = RefTire::parse(&write_tir(&file_of(&t)));
    let m: Vec<(f64, f64, f64)> = (0..=30).map(|i| (4000.0, 0.01 * i as f64, 0.0)).collect();
    let mut pts = points_from(&reference, &m);
    for p in &mut pts {
        (p.fy, p.mz) = (None, None);
    }
    let f = fit_mf61(&pts, &FitOptions::new(4000.0, 0.31, 13.3)).unwrap();
    for n in ["PDX2", "PEX2", "PEX3", "PKX2", "PKX3", "PHX2", "PVX2"] {
        assert_eq!(f.not_determined[n], "one load: no load dependence", "{n}");
        assert_eq!(f.tire.coefficients.get(n), Some(0.0));
    }
    assert_eq!(
        f.not_determined["PEX4"],
        "slip of one sign only: no asymmetry"
    );
    assert!(f.not_determined["PKY1"].contains("no pure lateral points"));
    assert!(f.not_determined["RBX1"].contains("no combined-slip points"));
    // the curve at the nominal load is the truth's: κ ≥ 0 with E = PEX1(1 − PEX4)
    for p in &pts {
        let got = evaluate(&f.tire, p.kappa, 0.0, 4000.0).unwrap().fx;
        assert!((got - p.fx.unwrap()).abs() < 1e-6 * 4000.0, "{got} {p:?}");
    }
    let text = write_tir(&f.tire_file(vec!["test".into()]));
    assert!(text.contains("PDX2                     = 0   "), "{text}");
    assert!(
        text.contains("not determined (one load: no load dependence): PDX2"),
        "{text}"
    );
}

#[test]
fn bad_points_are_refused_with_what_is_valid() {
    let o = FitOptions::new(4000.0, 0.31, 13.3);
    let e = fit_mf61(&[], &o).unwrap_err();
    assert_eq!(e.to_string(), "the MF 6.1 fit needs points: got none");
    let p = |fz: f64, alpha: f64| TirePoint {
        fz,
        kappa: 0.1,
        alpha,
        fx: Some(100.0),
        fy: None,
        mz: None,
    };
    let e = fit_mf61(&[p(4000.0, 0.0), p(0.0, 0.0)], &o).unwrap_err();
    assert_eq!(
        e.to_string(),
        "point 1: F_z = 0: must be a finite wheel load > 0 N"
    );
    let e = fit_mf61(&[p(4000.0, 61f64.to_radians())], &o).unwrap_err();
    assert!(
        e.to_string().starts_with(
            "point 0: alpha = 1.064650843716541: must be a finite slip angle within ±60°"
        ),
        "{e}"
    );
    let e = fit_mf61(&[p(4000.0, 0.0)], &FitOptions::new(-1.0, 0.31, 13.3)).unwrap_err();
    assert_eq!(e.to_string(), "FNOMIN = -1: must be a finite load > 0 N");
    let e = fit_mf61(&[p(4000.0, 0.0); 3], &o).unwrap_err();
    assert!(e.to_string().contains("at least 6 points"), "{e}");
    assert!(evaluate(&truth(), 0.1, 0.0, f64::NAN).is_err());
}

/// A third-party file in the TNO layout: `!` and `$` comments, quoted
/// strings, lower-case and padded keys, a `[SHAPE]` table, keys the
/// evaluator does not use.
const THIRD_PARTY: &str = include_str!("../data/third_party_mf61.tir");

#[test]
fn a_third_party_mf61_file_is_read() {
    let t = read_tir(THIRD_PARTY, "tp.tir").unwrap();
    assert_eq!(t.tire.fnomin, 4000.0);
    assert_eq!(t.tire.unloaded_radius, 0.3135);
    assert_eq!(t.tire.coefficients.PCX1, 1.579);
    assert_eq!(t.tire.coefficients.PKY1, -15.324);
    assert_eq!(t.tire.coefficients.PDX3, 0.0);
    assert_eq!(t.tire.coefficients.QSY1, 0.01);
    assert!(!t.do_not_use);
    let r = t.ranges.unwrap();
    assert_eq!(r.kappa, (-1.5, 1.5));
    // its curves are a tire's: peak F_x near PDX1·F_z
    let f = evaluate(&t.tire, 0.12, 0.0, 4000.0).unwrap();
    assert!(f.fx > 0.9 * 4000.0 && f.fx < 1.1 * 4000.0, "{f:?}");
    let reference = RefTire::parse(THIRD_PARTY);
    let (fx, fy, mz) = reference.eval(0.05, 0.08, 3000.0);
    let f = evaluate(&t.tire, 0.05, 0.08, 3000.0).unwrap();
    assert!((f.fx - fx).abs() < 1e-9 * 3000.0 && (f.fy - fy).abs() < 1e-9 * 3000.0);
    assert!((f.mz - mz).abs() < 1e-9 * 3000.0);
}

/// Files that are not MF 6.1, or not complete, are refused naming the line
/// or the key.
#[test]
fn files_that_are_not_mf61_are_refused_naming_the_line() {
    let cases: [(&str, &str, &str); 8] = [
        (
            "FITTYP                   = 61",
            "FITTYP = 62",
            "line 21: not an MF 6.1 tire property file: FITTYP = 62 (MF 6.2)",
        ),
        (
            "FITTYP                   = 61",
            "FITTYP = 6",
            "FITTYP = 6 (MF 5.2)",
        ),
        ("FITTYP                   = 61", "", "no FITTYP in [MODEL]"),
        (
            "PCX1                     = 1.579",
            "",
            "missing PCX1 in [LONGITUDINAL_COEFFICIENTS]",
        ),
        (
            "LENGTH                   = 'meter'",
            "LENGTH = 'mm'",
            "LENGTH = 'mm': only SI units are read (meter)",
        ),
        (
            "LMUX                     = 1",
            "LMUX = 0.9",
            "LMUX = 0.9: scaling factors other than 1 are not supported",
        ),
        (
            "PDX1                     = 1.0",
            "PDX1 = one",
            "PDX1 = one: not a number or a quoted string",
        ),
        (
            "FNOMIN                   = 4000",
            "FNOMIN = -4000",
            "FNOMIN = -4000: must be > 0",
        ),
    ];
    for (from, to, want) in cases {
        assert!(THIRD_PARTY.contains(from), "{from}");
        let text = THIRD_PARTY.replacen(from, to, 1);
        let e = read_tir(&text, "tp.tir").unwrap_err().to_string();
        assert!(e.contains(want), "{from} -> {to}: {e}");
        assert!(e.starts_with("tp.tir"), "{e}");
    }
    let e = read_tir("PCX1 = 1\n", "x.tir").unwrap_err().to_string();
    assert_eq!(e, "x.tir, line 1: PCX1 before the first [SECTION]");
    let twice = THIRD_PARTY.replacen(
        "PCX1                     = 1.579",
        "PCX1 = 1.579\npcx1 = 1.6",
        1,
    );
    let e = read_tir(&twice, "tp.tir").unwrap_err().to_string();
    assert!(
        e.contains("PCX1 given twice in [LONGITUDINAL_COEFFICIENTS]"),
        "{e}"
    );
}
