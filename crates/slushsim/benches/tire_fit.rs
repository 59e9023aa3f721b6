//! Speed of the MF 6.1 fit (issue 26: ≤ 2 s for ~5 loads × 60 conditions):
//! the default virtual-test matrix (5 loads 0.5–1.5 × F_z0; κ from −0.3 to
//! 0.3 at α = 0, α from −12° to 12° at κ = 0, κ sweeps at α = 2°, 4°, 8°)
//! of a known tire, every channel, fitted from scratch.
//!
//! `cargo bench --bench tire_fit` prints the wall time of each of 3 fits,
//! the points and the Levenberg–Marquardt iterations. The virtual test
//! itself, and the fit of its points, are `benches/tire_test.rs`.

use std::time::Instant;

use slushsim::tire::{FitOptions, Mf61, TirePoint, evaluate, fit_mf61};

/// The tire of the fit's round-trip test (tests/it/tire.rs): every
/// coefficient of the model away from neutral.
fn tire() -> Mf61 {
    let mut t = Mf61::neutral(4000.0, 0.31, 13.3);
    let c = &mut t.coefficients;
    (c.PCX1, c.PDX1, c.PDX2, c.PEX1, c.PEX2, c.PEX3, c.PEX4) =
        (1.6, 1.1, -0.1, 0.3, 0.2, -0.15, 0.1);
    (c.PKX1, c.PKX2, c.PKX3, c.PHX1, c.PHX2, c.PVX1, c.PVX2) =
        (22.0, 5.0, -0.3, 0.002, -0.001, 0.01, -0.005);
    (c.PCY1, c.PDY1, c.PDY2, c.PEY1, c.PEY2, c.PEY3) = (1.35, 1.0, -0.12, -0.8, -0.3, 0.1);
    (c.PKY1, c.PKY2, c.PKY4, c.PHY1, c.PHY2, c.PVY1, c.PVY2) =
        (-18.0, 1.6, 1.9, 0.003, 0.002, 0.02, -0.01);
    (c.QBZ1, c.QBZ2, c.QBZ3, c.QCZ1, c.QDZ1, c.QDZ2) = (9.0, -1.5, 0.5, 1.3, 0.09, -0.01);
    (c.QEZ1, c.QEZ2, c.QEZ3, c.QEZ4, c.QHZ1, c.QHZ2) = (-1.5, 0.3, 0.1, 0.2, 0.003, 0.001);
    (c.RBX1, c.RBX2, c.RCX1, c.REX1, c.RHX1) = (12.0, 9.0, 1.05, -0.3, 0.005);
    (c.RBY1, c.RBY2, c.RBY3, c.RCY1, c.REY1, c.RHY1) = (7.0, 3.5, 0.01, 1.05, -0.2, 0.01);
    (c.RVY1, c.RVY2, c.RVY4, c.RVY5, c.RVY6) = (0.05, -0.02, 50.0, 1.9, -10.0);
    t
}

fn main() {
    let t = tire();
    let mut pts = Vec::new();
    for l in [0.5, 0.75, 1.0, 1.25, 1.5] {
        let fz = 4000.0 * l;
        let mut add = |kappa: f64, alpha: f64| {
            let f = evaluate(&t, kappa, alpha, fz).unwrap();
            pts.push(TirePoint {
                fz,
                kappa,
                alpha,
                fx: Some(f.fx),
                fy: Some(f.fy),
                mz: Some(f.mz),
            });
        };
        for i in -12..=12 {
            add(0.025 * i as f64, 0.0);
        }
        for j in (-12..=12).filter(|j| *j != 0) {
            add(0.0, (j as f64).to_radians());
        }
        for a in [2.0f64, 4.0, 8.0] {
            for i in (-6..=6).filter(|i| *i != 0) {
                add(0.05 * i as f64, a.to_radians());
            }
        }
    }
    for run in 1..=3 {
        let t0 = Instant::now();
        let f = fit_mf61(&pts, &FitOptions::new(4000.0, 0.31, 13.3)).unwrap();
        let s = t0.elapsed().as_secs_f64();
        println!(
            "tire_fit run {run}: {} points, {} coefficients fitted, {} iterations, {s:.3} s (target <= 2 s)",
            pts.len(),
            f.fitted.len(),
            f.iterations
        );
    }
}
