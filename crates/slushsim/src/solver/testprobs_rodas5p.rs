//! Known-answer tests of Rodas5P (`solver/rodas5.rs`): the tableau's own
//! identities, the measured order 5 of the global error and 4 of the dense
//! output, L-stability on a −1e7 1/s mode, and the error control on a stiff
//! Van der Pol oscillator against a tight RODAS4 reference. The tests it
//! shares with the other steppers (tolerance proportionality, the stage
//! times, the statistics, landing on t_end) are in `testprobs.rs`.

use super::rodas5::{self, A, C, CC, D, GAMMA, H, STAGES};
use super::testprobs::{Oscillator, Prothero, integrate, opts};
use super::*;

/// A smooth, non-stiff, nonlinear and autonomous system with a known
/// solution (autonomous so that the forward difference of `∂f/∂t` is exact,
/// zero, and cannot hide the order): the time itself τ' = 1, the logistic
/// a' = a(1 − a), b' = b cos τ and c' = −2τc², so that
/// a = 1/(1 + (1/a₀ − 1) e^{−t}), b = b₀ e^{sin t}, c = 1/(t² + 1/c₀).
/// Its Jacobian couples b and c to τ, so the stages' nonlinear trees count.
struct Smooth;

const SMOOTH_Y0: [f64; 4] = [0.0, 0.2, 1.0, 1.0];

fn smooth_exact(t: f64) -> [f64; 4] {
    let [_, a0, b0, c0] = SMOOTH_Y0;
    [
        t,
        1.0 / (1.0 + (1.0 / a0 - 1.0) * (-t).exp()),
        b0 * t.sin().exp(),
        1.0 / (t * t + 1.0 / c0),
    ]
}

impl OdeSystem for Smooth {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = 1.0;
        f[1] = y[1] * (1.0 - y[1]);
        f[2] = y[2] * y[0].cos();
        f[3] = -2.0 * y[0] * y[3] * y[3];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j.fill(0.0);
        j[4 + 1] = 1.0 - 2.0 * y[1];
        j[8] = -y[2] * y[0].sin();
        j[8 + 2] = y[0].cos();
        j[12] = -2.0 * y[3] * y[3];
        j[12 + 3] = -4.0 * y[0] * y[3];
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// The global error at t = 1 of `n` fixed steps (`step_exact`) on [`Smooth`].
fn fixed_step_error(method: Method, n: u32) -> f64 {
    let o = opts(method, 1e-6);
    let mut st = make_stepper(&o, &Smooth, 0.0, &SMOOTH_Y0);
    for k in 1..=n {
        st.step_exact(&Smooth, f64::from(k) / f64::from(n)).unwrap();
    }
    assert_eq!(st.t(), 1.0);
    max_abs_diff(st.y(), &smooth_exact(1.0))
}

/// In the transformed form `A = α Γ⁻¹`, `C = diag(1/γ) − Γ⁻¹` of Hairer &
/// Wanner (IV.7), `d = Γ·1` are the row sums of Γ and `c = α·1` the stage
/// times, so `c = A d` and `(I/γ − C) d = 1`; a digit copied wrong breaks
/// one of them (to ≈ 1e-13 at most, measured 5.7e-14). The method is
/// stiffly accurate: the last three stages at t + h, each stage argument
/// the one before plus its stage.
#[test]
fn rodas5p_tableau_identities() {
    assert_eq!(STAGES, 8);
    assert_eq!(D[0], GAMMA);
    assert_eq!(C[0], 0.0);
    assert_eq!(A[0], [0.0; 7]);
    assert_eq!(CC[0], [0.0; 7]);
    for i in 0..STAGES {
        let c: f64 = (0..i).map(|j| A[i][j] * D[j]).sum();
        assert!((c - C[i]).abs() < 1e-14, "c_{i}: {c} vs {}", C[i]);
        let one = D[i] / GAMMA - (0..i).map(|j| CC[i][j] * D[j]).sum::<f64>();
        assert!((one - 1.0).abs() < 1e-13, "row {i} of Γ⁻¹d: {one}");
        for j in i..STAGES - 1 {
            assert_eq!(
                (A[i][j], CC[i][j]),
                (0.0, 0.0),
                "({i}, {j}) above the diagonal"
            );
        }
    }
    assert_eq!((C[5], C[6], C[7]), (1.0, 1.0, 1.0));
    assert_eq!((D[5], D[6], D[7]), (0.0, 0.0, 0.0));
    for j in 0..5 {
        assert_eq!((A[6][j], A[7][j]), (A[5][j], A[5][j]), "column {j}");
    }
    assert_eq!((A[6][5], A[7][5], A[7][6]), (1.0, 1.0, 1.0));
    // the dense output is y_n at θ = 0 and y_{n+1} at θ = 1 whatever H is;
    // its rows are not all zero (a 4th-order correction)
    assert!(H.iter().all(|r| r.iter().any(|&x| x != 0.0)));
    assert_eq!(rodas5::GAMMA, 0.21193756319429014);
}

/// The global error of fixed steps falls as h⁵: 8, 16, 32 and 64 steps
/// over [0, 1] on [`Smooth`] (measured errors 7.24e-7, 2.27e-8, 7.27e-10,
/// 2.31e-11: orders 5.00, 4.96, 4.97). RODAS4 on the same steps shows 4
/// (2.02e-6, 1.05e-7, 5.95e-9, 3.52e-10: orders 4.26, 4.15, 4.08), so the
/// test tells the orders apart.
#[test]
fn rodas5p_global_error_is_of_order_five() {
    let e: Vec<f64> = [8, 16, 32, 64]
        .iter()
        .map(|&n| fixed_step_error(Method::Rodas5p, n))
        .collect();
    eprintln!("rodas5p fixed-step errors {e:?}");
    for w in e.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((4.8..5.3).contains(&order), "order {order}: errors {e:?}");
    }
    let e4: Vec<f64> = [8, 16, 32, 64]
        .iter()
        .map(|&n| fixed_step_error(Method::Rodas4, n))
        .collect();
    eprintln!("rodas4 fixed-step errors {e4:?}");
    for w in e4.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.8..4.4).contains(&order),
            "rodas4 order {order}: errors {e4:?}"
        );
    }
}

/// The dense output's error inside one step from the exact state falls
/// as h⁵ (an interpolant of order 4): at θ = 0.3 and 0.5 of steps of
/// 0.025, 0.0125, 0.00625 s on [`Smooth`] from t = 0.3 (measured local
/// orders 3.96, 3.98 and 3.89, 3.94; steps from 0.2 s down show it
/// approach 4 from 3.4–3.6; at θ = 0.8 the components' leading terms
/// cancel and the ratio is erratic, so it is not used). At θ = 0 and 1 it
/// is the step's ends themselves.
#[test]
fn rodas5p_dense_output_is_of_order_four() {
    let t0 = 0.3;
    let err = |h: f64, theta: f64| {
        let o = opts(Method::Rodas5p, 1e-6);
        let mut st = Rodas5P::new(&Smooth, t0, &smooth_exact(t0), &o);
        st.step_exact(&Smooth, t0 + h).unwrap();
        let mut out = [0.0; 4];
        let t = t0 + theta * h;
        st.dense(t, &mut out);
        if theta == 0.0 {
            assert_eq!(out, smooth_exact(t0));
        }
        if theta == 1.0 {
            assert_eq!(out, st.y());
        }
        max_abs_diff(&out, &smooth_exact(t))
    };
    err(0.1, 0.0);
    err(0.1, 1.0);
    for theta in [0.3, 0.5] {
        let e = [err(0.025, theta), err(0.0125, theta), err(0.00625, theta)];
        eprintln!("θ = {theta}: dense errors {e:?}");
        for w in e.windows(2) {
            let order = (w[0] / w[1]).log2() - 1.0;
            assert!(
                (3.8..4.3).contains(&order),
                "θ = {theta}: dense order {order}, errors {e:?}"
            );
        }
    }
}

/// y' = diag(−1, −1e7)·y: the contact mode's eigenvalue. One step of
/// 0.01 s (h·λ = −1e5) damps the stiff component to R(−1e5) (measured
/// −1.25e-4: R(z) ≈ −12.52/z from z = −1e3 on, so R(−∞) = 0, L-stable) and
/// keeps the slow one to its local error; |R(z)| < 1 down the negative
/// axis; R(z) − e^z = O(z⁶).
#[test]
fn rodas5p_damps_a_stiff_mode_in_one_step() {
    struct Modes;
    impl OdeSystem for Modes {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
            f[0] = -y[0];
            f[1] = -1e7 * y[1];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
            j.copy_from_slice(&[-1.0, 0.0, 0.0, -1e7]);
        }
    }
    let o = opts(Method::Rodas5p, 1e-6);
    let mut st = Rodas5P::new(&Modes, 0.0, &[1.0, 1.0], &o);
    st.step_exact(&Modes, 0.01).unwrap();
    let y = st.y();
    eprintln!("stiff component after one step {:e}", y[1]);
    assert!(y[1].abs() < 2e-4, "stiff component {:e}", y[1]);
    assert!((y[0] - (-0.01f64).exp()).abs() < 1e-14, "slow {}", y[0]);
    // the stability function R(z), one unit step on y' = z y
    let r = |z: f64| {
        struct Lin(f64);
        impl OdeSystem for Lin {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
                f[0] = self.0 * y[0];
            }
            fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
                j[0] = self.0;
            }
        }
        let mut st = Rodas5P::new(&Lin(z), 0.0, &[1.0], &o);
        st.step_exact(&Lin(z), 1.0).unwrap();
        st.y()[0]
    };
    assert!(r(-1e12).abs() < 1e-9, "R(-1e12) = {:e}", r(-1e12));
    // R(z)·z tends to a constant: the damping grows with the stiffness
    for z in [-1e5, -1e8, -1e12] {
        assert!((r(z) * z - 12.52).abs() < 0.01, "R({z:e})·z = {}", r(z) * z);
    }
    for z in [-0.5, -1.0, -3.0, -10.0, -100.0, -1e3, -1e5, -1e8] {
        assert!(r(z).abs() < 1.0, "R({z}) = {}", r(z));
    }
    let (e1, e2) = (r(-0.2) - (-0.2f64).exp(), r(-0.1) - (-0.1f64).exp());
    let order = (e1 / e2).abs().log2() - 1.0;
    assert!(order > 4.7, "local order of R: {order}");
}

/// Stiff and non-autonomous: Prothero–Robinson with λ = −1e8 (exact
/// y = cos t) at rtol 1e-8 in few steps, as RODAS4's test.
#[test]
fn rodas5p_is_accurate_and_cheap_on_a_very_stiff_problem() {
    let sys = Prothero { lambda: -1e8 };
    let mut st = Rodas5P::new(&sys, 0.0, &[1.0], &opts(Method::Rodas5p, 1e-8));
    integrate(&mut st, &sys, 5.0).unwrap();
    assert!((st.y()[0] - 5.0f64.cos()).abs() < 1e-7, "{}", st.y()[0]);
    assert!(st.stats().steps < 2000, "{:?}", st.stats());
}

/// Van der Pol, stiff (Hairer & Wanner II, IV.10): y₁' = y₂,
/// y₂' = ((1 − y₁²) y₂ − y₁)/ε, ε = 1e-6, from (2, −0.66) over 2 s (one
/// relaxation jump near 0.8 s).
struct VanDerPol;

const VDP_EPS: f64 = 1e-6;

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / VDP_EPS;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j[0] = 0.0;
        j[1] = 1.0;
        j[2] = (-2.0 * y[0] * y[1] - 1.0) / VDP_EPS;
        j[3] = (1.0 - y[0] * y[0]) / VDP_EPS;
    }
}

/// The error control meets the tolerance on the stiff Van der Pol
/// oscillator: against RODAS4 at rtol 1e-12, the relative error in y₁ at
/// t = 2 s stays within 100·rtol for rtol 1e-5 … 1e-9 and falls with it
/// (measured 2.2e-6, 3.7e-7, 5.5e-8, 5.9e-9, 5.5e-10), in fewer steps than
/// RODAS4 takes at the same tolerance (measured 352 vs 543 steps at 1e-5,
/// 1966 vs 4943 at 1e-8, 3637 vs 12126 at 1e-9).
#[test]
fn rodas5p_error_control_meets_the_tolerance_on_van_der_pol() {
    let run = |m: Method, rtol: f64| {
        let o = SolverOptions {
            method: m,
            rtol: Some(rtol),
            atol: Some(rtol),
            initial_step: 1e-8,
            ..SolverOptions::default()
        };
        let mut st = make_stepper(&o, &VanDerPol, 0.0, &[2.0, -0.66]);
        integrate(st.as_mut(), &VanDerPol, 2.0).unwrap();
        (st.y()[0], st.stats())
    };
    let (reference, _) = run(Method::Rodas4, 1e-12);
    let mut last = f64::INFINITY;
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
        let (y, s) = run(Method::Rodas5p, rtol);
        let (_, s4) = run(Method::Rodas4, rtol);
        let err = ((y - reference) / reference).abs();
        eprintln!(
            "rtol {rtol:e}: rodas5p error {err:.2e}, {} steps ({} rejected); rodas4 {} steps",
            s.steps, s.rejected_steps, s4.steps
        );
        assert!(err < 100.0 * rtol, "rtol {rtol:e}: error {err:e}");
        assert!(
            err < last,
            "rtol {rtol:e}: error {err:e} not below {last:e}"
        );
        last = err;
        if rtol <= 1e-7 {
            assert!(s.steps < s4.steps, "rtol {rtol:e}: {s:?} vs rodas4 {s4:?}");
        }
    }
}

/// Fewer steps than RODAS4 on a smooth problem at a tight tolerance: the
/// point of the higher order (the oscillator over 10 s at rtol 1e-8;
/// measured 181 steps against 590).
#[test]
fn rodas5p_takes_fewer_steps_than_rodas4_at_a_tight_tolerance() {
    let osc = Oscillator { w: 2.0 };
    let steps = |m: Method| {
        let mut st = make_stepper(&opts(m, 1e-8), &osc, 0.0, &[1.0, 0.0]);
        integrate(st.as_mut(), &osc, 10.0).unwrap();
        assert!((st.y()[0] - 20.0f64.cos()).abs() < 1e-6, "{m:?}");
        st.stats().steps
    };
    let (s5, s4) = (steps(Method::Rodas5p), steps(Method::Rodas4));
    eprintln!("oscillator at rtol 1e-8: rodas5p {s5} steps, rodas4 {s4}");
    assert!(s5 * 3 < s4 * 2, "rodas5p {s5} steps, rodas4 {s4}");
}
