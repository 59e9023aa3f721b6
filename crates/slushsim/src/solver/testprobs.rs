//! Known-answer tests of the integrators: Butcher-tableau identities,
//! measured convergence order, tolerance proportionality, dense output,
//! stiff stability and the RK4 stability limit.

use super::*;

/// Harmonic oscillator y'' = −ω² y, exact y = cos ωt.
pub(super) struct Oscillator {
    pub(super) w: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = -self.w * self.w * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[0.0, 1.0, -self.w * self.w, 0.0]);
    }
}

/// Prothero–Robinson: y' = λ (y − cos t) − sin t, exact y = cos t for any λ.
/// Stiff for λ ≪ 0, non-autonomous (exercises ∂f/∂t).
pub(super) struct Prothero {
    pub(super) lambda: f64,
}

impl OdeSystem for Prothero {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = self.lambda * (y[0] - t.cos()) - t.sin();
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j[0] = self.lambda;
    }
}

/// y' = c: y = y0 + c·t, integrated exactly by every stepper.
pub(super) struct Constant(pub(super) f64);

impl OdeSystem for Constant {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, _y: &[f64], f: &mut [f64]) {
        f[0] = self.0;
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j[0] = 0.0;
    }
}

pub(super) fn integrate(
    st: &mut dyn Stepper,
    sys: &dyn OdeSystem,
    t_end: f64,
) -> Result<(), SolverError> {
    while st.t() < t_end {
        st.step(sys, t_end)?;
    }
    Ok(())
}

pub(super) fn opts(method: Method, rtol: f64) -> SolverOptions {
    SolverOptions {
        method,
        rtol: Some(rtol),
        atol: Some(rtol * 1e-3),
        max_step: 1.0,
        ..SolverOptions::default()
    }
}

#[test]
fn rk4_tableau_identities_and_order_conditions() {
    let (a, b, c) = rk4::TABLEAU;
    assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    for i in 0..4 {
        assert!((a[i].iter().sum::<f64>() - c[i]).abs() < 1e-15);
    }
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let c2: Vec<f64> = c.iter().map(|x| x * x).collect();
    let c3: Vec<f64> = c.iter().map(|x| x * x * x).collect();
    let ac: Vec<f64> = (0..4).map(|i| dot(&a[i], &c)).collect();
    assert!((dot(&b, &c) - 0.5).abs() < 1e-15);
    assert!((dot(&b, &c2) - 1.0 / 3.0).abs() < 1e-15);
    assert!((dot(&b, &ac) - 1.0 / 6.0).abs() < 1e-15);
    assert!((dot(&b, &c3) - 0.25).abs() < 1e-15);
}

#[test]
fn dopri5_tableau_identities_and_order_conditions() {
    use dopri5::{A, B, B_HAT, C};
    assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    assert!((B_HAT.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    for i in 0..7 {
        assert!((A[i].iter().sum::<f64>() - C[i]).abs() < 1e-14, "row {i}");
    }
    // FSAL: the last row of A is B
    for j in 0..6 {
        assert_eq!(A[6][j], B[j]);
    }
    // bushy-tree conditions Σ b c^k = 1/(k+1): order 5 for B, 4 for B_HAT
    for k in 0..5 {
        let s: f64 = (0..7).map(|i| B[i] * C[i].powi(k)).sum();
        assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "B, k = {k}");
    }
    for k in 0..4 {
        let s: f64 = (0..7).map(|i| B_HAT[i] * C[i].powi(k)).sum();
        assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "B_HAT, k = {k}");
    }
    // Σ b_i a_ij c_j = 1/6 (a third-order tree)
    let s: f64 = (0..7)
        .map(|i| B[i] * (0..6).map(|j| A[i][j] * C[j]).sum::<f64>())
        .sum();
    assert!((s - 1.0 / 6.0).abs() < 1e-14);
}

/// Stability function R(z) of RODAS from one step on y' = λy (h = 1, z = λ).
fn rodas_r(z: f64) -> f64 {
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
    let lin = Lin(z);
    let o = SolverOptions {
        rtol: Some(1e300),
        atol: Some(1e300),
        initial_step: 1.0,
        max_step: 1.0,
        ..SolverOptions::default()
    };
    let mut st = Rodas4::new(&lin, 0.0, &[1.0], &o);
    st.step(&lin, 1.0).unwrap();
    st.y()[0]
}

#[test]
fn rodas_stability_function_is_order_4_and_l_stable() {
    use rodas::{A, C, CC, D, GAMMA};
    assert_eq!(GAMMA, 0.25);
    assert_eq!(C[0], 0.0);
    assert_eq!(D[0], GAMMA);
    // stages 5 and 6 are evaluated at t + h: stiffly accurate
    assert_eq!((C[4], C[5]), (1.0, 1.0));
    assert_eq!(A[5][4], 1.0);
    assert_eq!(CC[0], [0.0; 5]);
    // R(z) − e^z = O(z^5): the ratio for halved z falls by ≈ 2^5
    let e1 = (rodas_r(-0.2) - (-0.2f64).exp()).abs();
    let e2 = (rodas_r(-0.1) - (-0.1f64).exp()).abs();
    let order = (e1 / e2).log2() - 1.0;
    assert!(order > 3.7, "local order {order}");
    // L-stability: R(−∞) = 0, and |R| < 1 along the negative axis
    assert!(rodas_r(-1e12).abs() < 1e-6);
    for z in [-1.0, -10.0, -1e3, -1e6] {
        assert!(rodas_r(z).abs() < 1.0, "z = {z}");
    }
}

fn rk4_error(dt: f64) -> f64 {
    let sys = Oscillator { w: 2.0 };
    let mut st = Rk4::new(&sys, 0.0, &[1.0, 0.0], dt);
    integrate(&mut st, &sys, 3.0).unwrap();
    (st.y()[0] - (6.0f64).cos()).abs()
}

#[test]
fn rk4_converges_with_order_four() {
    let e1 = rk4_error(0.02);
    let e2 = rk4_error(0.01);
    let order = (e1 / e2).log2();
    assert!((3.8..4.2).contains(&order), "measured order {order}");
}

fn adaptive_error(
    method: Method,
    rtol: f64,
    sys: &dyn OdeSystem,
    y0: f64,
    exact: f64,
    t_end: f64,
) -> f64 {
    let o = opts(method, rtol);
    let mut st = make_stepper(&o, sys, 0.0, &[y0, 0.0][..sys.dim()]);
    integrate(st.as_mut(), sys, t_end).unwrap();
    (st.y()[0] - exact).abs()
}

#[test]
fn adaptive_error_scales_with_tolerance() {
    let osc = Oscillator { w: 2.0 };
    for m in [Method::Dopri5, Method::Rodas4, Method::Rodas5p] {
        let e: Vec<f64> = [1e-4, 1e-6, 1e-8]
            .iter()
            .map(|&r| adaptive_error(m, r, &osc, 1.0, 20.0f64.cos(), 10.0))
            .collect();
        for w in e.windows(2) {
            // two decades of tolerance buy between one and three decades of error
            let gain = w[0] / w[1];
            assert!((10.0..1e3).contains(&gain), "{m:?}: errors {e:?}");
        }
        // and the error is of the order of the tolerance
        assert!(e[2] < 1e-6, "{m:?}: {e:?}");
    }
}

/// Every stepper evaluates its stages at the right times: on the
/// non-autonomous, non-stiff Prothero–Robinson problem (λ = −2, exact
/// y = cos t) a stage at a wrong time (e.g. t + c_s + h for t + c_s·h)
/// gives an error of order one, the right ones an error of order the
/// tolerance (RK4: C·dt⁴ at dt = 1e-3).
#[test]
fn every_stepper_is_accurate_on_a_non_autonomous_problem() {
    let sys = Prothero { lambda: -2.0 };
    for m in [Method::Dopri5, Method::Rodas4, Method::Rodas5p, Method::Rk4] {
        let mut o = opts(m, 1e-9);
        o.dt = 1e-3;
        let mut st = make_stepper(&o, &sys, 0.0, &[1.0]);
        integrate(st.as_mut(), &sys, 5.0).unwrap();
        let err = (st.y()[0] - 5.0f64.cos()).abs();
        assert!(err < 1e-8, "{m:?}: error {err:.3e} at t = 5");
    }
}

/// A step that ends within rounding of `t_end` is the last one, stretched
/// to land on `t_end` exactly: ten steps of 0.1 sum to 0.9999999999999999,
/// and without the 1e-12·h allowance an eleventh step of 1.1e-16 would be
/// refused as too small. (y' = 0: the error is zero, so every step is the
/// maximum step.)
#[test]
fn the_adaptive_steppers_land_on_t_end_despite_rounding() {
    assert!((0..9).fold(0.0, |t: f64, _| t + 0.1) + 0.1 < 1.0);
    for m in [Method::Dopri5, Method::Rodas4, Method::Rodas5p] {
        let mut o = opts(m, 1e-8);
        o.initial_step = 0.1;
        o.max_step = 0.1;
        let mut st = make_stepper(&o, &Constant(0.0), 0.0, &[2.0]);
        integrate(st.as_mut(), &Constant(0.0), 1.0).unwrap();
        assert_eq!(st.t(), 1.0, "{m:?}");
        assert_eq!(st.stats().steps, 10, "{m:?}: {:?}", st.stats());
        assert_eq!(st.y()[0], 2.0, "{m:?}");
    }
}

#[test]
fn rodas_is_accurate_and_cheap_on_a_very_stiff_problem() {
    let sys = Prothero { lambda: -1e8 };
    let o = opts(Method::Rodas4, 1e-8);
    let mut st = Rodas4::new(&sys, 0.0, &[1.0], &o);
    integrate(&mut st, &sys, 5.0).unwrap();
    assert!((st.y()[0] - 5.0f64.cos()).abs() < 1e-7, "{}", st.y()[0]);
    // an explicit method would need 5 / (3.3e-8) ≈ 1.5e8 steps
    assert!(st.stats().steps < 2000, "{:?}", st.stats());
}

/// y' = A y with a stiff, full coupling of y_0 and y_2 across the band:
/// A = [[−1000, 0, 999], [0, −1, 0], [999, 0, −1000]], eigenvalues −1
/// (twice) and −1999; from y(0) = (1, 1, 0) the exact solution is
/// y_0 = (e^{−t} + e^{−1999 t})/2, y_1 = e^{−t}, y_2 = (e^{−t} − e^{−1999 t})/2.
/// It declares no band, so the implicit solver must factorise it dense.
pub(super) struct Coupled;

impl OdeSystem for Coupled {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -1000.0 * y[0] + 999.0 * y[2];
        f[1] = -y[1];
        f[2] = 999.0 * y[0] - 1000.0 * y[2];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[-1000.0, 0.0, 999.0, 0.0, -1.0, 0.0, 999.0, 0.0, -1000.0]);
    }
}

/// A system with no band (the trait's default) is factorised dense: on
/// [`Coupled`] Rodas4 meets the tolerance in few steps, which it could not
/// with the corner entries dropped from its Newton matrix.
#[test]
fn rodas_factorises_a_system_without_a_band_dense() {
    assert_eq!(Coupled.bandwidth(), None);
    let o = opts(Method::Rodas4, 1e-8);
    let mut st = Rodas4::new(&Coupled, 0.0, &[1.0, 1.0, 0.0], &o);
    integrate(&mut st, &Coupled, 2.0).unwrap();
    let (slow, fast) = ((-2.0f64).exp(), (-3998.0f64).exp());
    let exact = [(slow + fast) / 2.0, slow, (slow - fast) / 2.0];
    for (i, (y, e)) in st.y().iter().zip(exact).enumerate() {
        assert!((y - e).abs() < 1e-7, "y_{i} = {y}, exact {e}");
    }
    assert!(st.stats().steps < 300, "{:?}", st.stats());
}

#[test]
fn dense_output_is_accurate_inside_steps() {
    let sys = Oscillator { w: 1.0 };
    for m in [Method::Dopri5, Method::Rodas4, Method::Rodas5p, Method::Rk4] {
        let mut o = opts(m, 1e-9);
        o.dt = 1e-3;
        let mut st = make_stepper(&o, &sys, 0.0, &[1.0, 0.0]);
        let mut worst: f64 = 0.0;
        let mut out = [0.0; 2];
        while st.t() < 6.0 {
            st.step(&sys, 6.0).unwrap();
            for s in [0.25, 0.5, 0.75] {
                let t = st.t_prev() + s * (st.t() - st.t_prev());
                st.dense(t, &mut out);
                worst = worst.max((out[0] - t.cos()).abs());
            }
        }
        assert!(worst < 1e-7, "{m:?}: dense error {worst}");
    }
}

/// The dense output's local order, measured over one step of h = 0.1 and
/// 0.05 from the same state (the oscillator, at mid-step): an interpolant
/// of order q has an error O(h^(q+1)) there. Dopri5's continuous extension
/// is of order 4 (Hairer, Nørsett & Wanner I, II.6), measured 6.0 at the
/// midpoint (5 in general; with its correction term's sign flipped it
/// measured 4.0); Rodas4's is of order 3 (measured 3.92), RK4's cubic
/// Hermite of order 3 (measured 4.00). The tolerance-driven test above
/// cannot see this: at rtol 1e-9 the steps are too short.
#[test]
fn dense_output_has_its_local_order_within_one_step() {
    let sys = Oscillator { w: 1.0 };
    for (m, order) in [
        (Method::Dopri5, 5.0),
        (Method::Rodas4, 4.0),
        (Method::Rodas5p, 5.0),
        (Method::Rk4, 4.0),
    ] {
        let err = |h: f64| {
            let o = SolverOptions {
                method: m,
                rtol: Some(1.0),
                atol: Some(1.0),
                dt: h,
                initial_step: h,
                max_step: h,
                ..SolverOptions::default()
            };
            let mut st = make_stepper(&o, &sys, 0.0, &[1.0, 0.0]);
            st.step(&sys, 10.0).unwrap();
            assert_eq!((st.t_prev(), st.t()), (0.0, h), "{m:?}: one step of {h}");
            let mut out = [0.0; 2];
            st.dense(0.5 * h, &mut out);
            (out[0] - (0.5 * h).cos()).abs()
        };
        let measured = (err(0.1) / err(0.05)).log2();
        assert!(
            measured > order - 0.2,
            "{m:?}: dense output of local order {measured}, not {order}"
        );
    }
}

/// Counts the calls a stepper makes of the system it integrates.
pub(super) struct Counting<'a> {
    pub(super) inner: &'a dyn OdeSystem,
    pub(super) rhs: std::cell::Cell<u64>,
    pub(super) jacobian: std::cell::Cell<u64>,
}

impl OdeSystem for Counting<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.rhs.set(self.rhs.get() + 1);
        self.inner.rhs(t, y, f);
    }
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) {
        self.jacobian.set(self.jacobian.get() + 1);
        self.inner.jacobian(t, y, j);
    }
    // the stability check's radius is not counted as a Jacobian evaluation
    fn spectral_radius(&self, t: f64, y: &[f64]) -> f64 {
        self.inner.spectral_radius(t, y)
    }
}

/// The statistics a run reports (summary.json, the CLI's solver line) are
/// the calls the stepper made: counted by a wrapper around the system, and
/// per step as each method spends them (RK4 4 stages; Dopri5 6 new stages
/// per attempt, the 7th is the next step's first; Rodas4 one Jacobian with f
/// at the step's start, one ∂f/∂t difference and one LU per step and 5
/// stages per attempt, none at the run's end; Rodas5P the same with 7
/// stages per attempt). A rejection is provoked by a first step far too long.
#[test]
fn the_reported_statistics_are_the_calls_made() {
    let inner = Prothero { lambda: -50.0 };
    for m in [Method::Rk4, Method::Dopri5, Method::Rodas4, Method::Rodas5p] {
        let sys = Counting {
            inner: &inner,
            rhs: 0.into(),
            jacobian: 0.into(),
        };
        let mut o = opts(m, 1e-6);
        o.dt = 1e-3;
        o.initial_step = 0.5;
        let mut st = make_stepper(&o, &sys, 0.0, &[1.0]);
        integrate(st.as_mut(), &sys, 2.0).unwrap();
        let s = st.stats();
        assert_eq!(s.rhs_evals, sys.rhs.get(), "{m:?}: {s:?}");
        assert_eq!(s.jacobian_evals, sys.jacobian.get(), "{m:?}: {s:?}");
        let attempts = s.steps + s.rejected_steps;
        let (rhs, jac, lu) = match m {
            Method::Rk4 => (1 + 4 * s.steps, 0, 0),
            Method::Dopri5 => (1 + 6 * attempts, 0, 0),
            Method::Rodas4 => (2 * s.steps + 5 * attempts, s.steps, attempts),
            Method::Rodas5p => (2 * s.steps + 7 * attempts, s.steps, attempts),
        };
        assert_eq!(
            (s.rhs_evals, s.jacobian_evals, s.lu_decompositions),
            (rhs, jac, lu),
            "{m:?}: {s:?}"
        );
        if m == Method::Rk4 {
            // fixed steps of 1e-3 s over 2 s
            assert_eq!(s.steps, 2000);
        } else {
            assert!(s.rejected_steps > 0, "{m:?}: no rejection to count: {s:?}");
        }
    }
}

/// RK4's fixed step lands on t_end: a last sliver below 1e-9·dt is merged
/// into the step before it, one of 1e-9·dt or more is a step of its own.
/// With dt = 0.25 s and t_end = 1 s + 1e-9·dt the fourth step ends exactly
/// 1e-9·dt short (t_end − 1e-9·dt rounds to 1 exactly).
#[test]
fn rk4_merges_a_last_sliver_only_below_1e_9_of_its_step() {
    let sys = Constant(2.0);
    let dt = 0.25;
    for (t_end, steps) in [
        (1.0 + 0.4e-9 * dt, 4),
        (1.0 + 1e-9 * dt, 5),
        (1.0 + 4e-9 * dt, 5),
        (1.0, 4),
    ] {
        let mut st = Rk4::new(&sys, 0.0, &[0.0], dt);
        integrate(&mut st, &sys, t_end).unwrap();
        assert_eq!(st.t(), t_end, "t_end {t_end}");
        assert_eq!(st.stats().steps, steps, "t_end {t_end}");
        assert!((st.y()[0] - 2.0 * t_end).abs() < 1e-14, "t_end {t_end}");
    }
}

/// The working memory the CLI's `--max-memory-gb` guard compares, by hand:
/// Rodas4 holds a dense n × n Jacobian and its LU (2·8·n² bytes), the
/// explicit methods one Jacobian for their stability check (8·n²); a layer
/// count whose n² overflows saturates instead of wrapping to a small need.
#[test]
fn working_memory_by_hand() {
    // 100 layers: 102 states
    assert_eq!(working_memory_bytes(Method::Rodas4, 102), 166_464);
    assert_eq!(working_memory_bytes(Method::Rodas5p, 102), 166_464);
    assert_eq!(working_memory_bytes(Method::Dopri5, 102), 83_232);
    assert_eq!(working_memory_bytes(Method::Rk4, 102), 83_232);
    assert_eq!(working_memory_bytes(Method::Rodas4, 0), 0);
    let huge = 1usize << 40;
    for m in [Method::Rodas4, Method::Rodas5p, Method::Dopri5, Method::Rk4] {
        assert_eq!(working_memory_bytes(m, huge), u64::MAX, "{m:?}");
    }
    for m in [Method::Rodas4, Method::Rodas5p] {
        assert_eq!(working_memory_parts(m), "a dense Jacobian and its LU");
    }
    for m in [Method::Dopri5, Method::Rk4] {
        assert_eq!(
            working_memory_parts(m),
            "the one dense Jacobian of its stability check"
        );
    }
}

#[test]
fn rk4_refuses_a_step_beyond_its_stability_limit() {
    let sys = Prothero { lambda: -1e6 };
    // limit 2.785e-6 s
    let mut st = Rk4::new(&sys, 0.0, &[1.0], 1e-5);
    match st.step(&sys, 1.0) {
        Err(SolverError::Diverged { t, dt, limit, .. }) => {
            assert_eq!(t, 0.0);
            assert_eq!(dt, 1e-5);
            assert!((limit - 2.785e-6).abs() < 1e-8, "{limit}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    let mut st = Rk4::new(&sys, 0.0, &[1.0], 2e-6);
    integrate(&mut st, &sys, 1e-3).unwrap();
    assert!((st.y()[0] - 1e-3f64.cos()).abs() < 1e-9);
}

/// At exactly the limit, h·ρ = 2.785…, the step does not exceed it and is
/// taken (|R(−2.785293563)| = 1 − 6.1e-10 for R(z) = 1 + z + z²/2 + z³/6 +
/// z⁴/24); one ulp of ρ above, it is refused. dt = 0.5 s and ρ = 2·2.785…
/// make h·ρ exact in binary.
#[test]
fn rk4_takes_a_step_at_its_stability_limit_and_refuses_one_beyond() {
    struct Edge(f64);
    impl OdeSystem for Edge {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
            f[0] = -self.0 * y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
            j[0] = -self.0;
        }
        fn spectral_radius(&self, _t: f64, _y: &[f64]) -> f64 {
            self.0
        }
    }
    let at = Edge(2.0 * rk4::STABILITY_INTERVAL);
    let mut st = Rk4::new(&at, 0.0, &[1.0], 0.5);
    integrate(&mut st, &at, 4.0).unwrap();
    let r: f64 = 1.0 - 6.110357e-10;
    assert!((st.y()[0] - r.powi(8)).abs() < 1e-12, "{}", st.y()[0]);
    let beyond = Edge((2.0 * rk4::STABILITY_INTERVAL).next_up());
    let mut st = Rk4::new(&beyond, 0.0, &[1.0], 0.5);
    match st.step(&beyond, 4.0) {
        Err(SolverError::Diverged { cause, .. }) => assert_eq!(cause, rk4::OVER_LIMIT),
        other => panic!("expected a refused step, got {other:?}"),
    }
}

/// y' = y²: from y(0) = y0 > 0 it blows up at t = 1/y0.
pub(super) struct Blow;

impl OdeSystem for Blow {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[0] * y[0];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) {
        j[0] = 2.0 * y[0];
    }
}

#[test]
fn rk4_detects_a_runaway_solution() {
    // y' = y² blows up at t = 1; no NaN is ever returned as a state
    let mut st = Rk4::new(&Blow, 0.0, &[1.0], 1e-4);
    let e = integrate(&mut st, &Blow, 2.0).unwrap_err();
    assert!(matches!(e, SolverError::Diverged { .. }), "{e}");
    assert!(st.y()[0].is_finite());
    assert!(st.t() < 1.0);
    // the time named is the start of the bad step, where the state reported
    // is, not the last stability check (up to CHECK_EVERY steps back)
    let SolverError::Diverged { t, cause, .. } = e else {
        unreachable!()
    };
    assert_eq!(cause, rk4::RUNAWAY);
    assert_eq!(t, st.t());
    assert!(
        !st.stats().steps.is_multiple_of(rk4::CHECK_EVERY),
        "{:?}",
        st.stats()
    );
}

/// A step that crosses the stability limit later in the run: y' = −k(t)·y
/// with k = 1e6·t s⁻², dt = 1e-5 s, limit 2.785/k. The checks every 256
/// steps (2.56e-3 s) find it at the first check with k·dt > 2.785, and the
/// time named is that check's, the stepper's current time.
#[test]
fn rk4_names_the_check_that_finds_the_step_beyond_its_limit() {
    struct Stiffening;
    impl OdeSystem for Stiffening {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
            f[0] = -1e6 * t * y[0];
        }
        fn jacobian(&self, t: f64, _y: &[f64], j: &mut [f64]) {
            j[0] = -1e6 * t;
        }
    }
    let mut st = Rk4::new(&Stiffening, 0.0, &[1.0], 1e-5);
    let e = integrate(&mut st, &Stiffening, 1.0).unwrap_err();
    let SolverError::Diverged { t, cause, .. } = e else {
        panic!("expected divergence, got {e:?}")
    };
    assert_eq!(cause, rk4::OVER_LIMIT);
    assert_eq!(t, st.t());
    assert_eq!(st.stats().steps, 109 * rk4::CHECK_EVERY);
    // 109·256 steps of 1e-5 s: t = 0.27904 s, k·dt = 2.7904 > 2.785 while
    // the check before, at 0.27648 s, had 2.7648
    assert!((t - 0.27904).abs() < 1e-12, "{t}");
}

/// The runaway bound is strict: a state of 1e6 times the initial scale
/// (here 1, for y0 = 1, at the first step's start t = 0) is a runaway, one
/// of 1e6 − 1 is not. y' = c over one step of 1 s gives y = 1 + c (for
/// c = 1e6 − 1 exactly 1e6 after the weights' rounding, 1/6 + 1/3 + 1/3 +
/// 1/6 of c).
#[test]
fn rk4_runaway_bound_is_1e6_times_the_initial_scale() {
    for (c, runaway) in [(1e6 - 2.0, false), (1e6 - 1.0, true)] {
        let mut st = Rk4::new(&Constant(c), 0.0, &[1.0], 1.0);
        match st.step(&Constant(c), 1.0) {
            Ok(()) => {
                assert!(!runaway, "y = {}", st.y()[0]);
                assert!((st.y()[0] - (1e6 - 1.0)).abs() < 1e-6, "{}", st.y()[0]);
            }
            Err(SolverError::Diverged { cause, .. }) => {
                assert!(runaway, "c = {c}");
                assert_eq!(cause, rk4::RUNAWAY);
                assert_eq!(st.y()[0], 1.0, "the state before the bad step");
            }
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn rk4_takes_a_linear_drift_for_a_drift_not_a_runaway() {
    // y' = 1e8 from y = 1e3 (initial scale 1e3): y = 1e3 + 1e8 t, like a
    // displacement state that drifts with a speed. The runaway bound
    // 1e6·scale·(1 + t) grows with t for that reason: the drift reaches
    // 1e9 + 1e3 at t = 10 s, below 1.1e10, and RK4 integrates the line
    // exactly (a bound of 1e6 + scale, or without the growth in t, would
    // take it for an instability).
    let mut st = Rk4::new(&Constant(1e8), 0.0, &[1e3], 0.01);
    integrate(&mut st, &Constant(1e8), 10.0).unwrap();
    assert!((st.y()[0] - (1e9 + 1e3)).abs() < 1e-3, "{}", st.y()[0]);
}

/// A stiff chain y1' = −y1, y_{i+1}' = L (y_i − y_{i+1}) + y_{i+2}, L = 1e4:
/// smooth, so RODAS takes steps with γ h L > 1, and the partial pivoting of
/// `I − γ h J` then swaps rows (|−γ h L| > 1 + γ h on the diagonal), which
/// moves the super-diagonal entries into the LU's fill.
pub(super) struct Chain {
    pub(super) banded: bool,
}

impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        5
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -y[0];
        for i in 1..5 {
            f[i] = 1e4 * (y[i - 1] - y[i]) + if i < 4 { y[i + 1] } else { 0.0 };
        }
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
        j.fill(0.0);
        j[0] = -1.0;
        for i in 1..5 {
            j[i * 5 + i - 1] = 1e4;
            j[i * 5 + i] = -1e4;
            if i < 4 {
                j[i * 5 + i + 1] = 1.0;
            }
        }
    }
    fn bandwidth(&self) -> Option<(usize, usize)> {
        self.banded.then_some((1, 1))
    }
}

#[test]
fn banded_rodas_equals_dense_rodas_on_a_system_that_pivots() {
    let o = opts(Method::Rodas4, 1e-8);
    let run = |banded: bool| {
        let sys = Chain { banded };
        let mut st = Rodas4::new(&sys, 0.0, &[1.0, 0.0, 0.0, 0.0, 0.0], &o);
        integrate(&mut st, &sys, 2.0).unwrap();
        (st.y().to_vec(), st.stats(), st.t())
    };
    let ((band, sb, t), (dense, sd, _)) = (run(true), run(false));
    // the same steps, and the same states to rounding: the band's fill
    // entries are reset every step, as the dense matrix is
    assert_eq!(sb.steps, sd.steps);
    assert!(sb.steps > 10, "{sb:?}");
    for (a, b) in band.iter().zip(&dense) {
        assert!((a - b).abs() < 1e-13, "{a} vs {b}");
    }
    // and y1 is e^{-t} (at the last step's end, t >= 2 s), which the fast
    // lags follow to within their 1e-4 coupling
    let exact = (-t).exp();
    assert!(
        (band[0] - exact).abs() < 1e-8 * exact,
        "{} vs {exact}",
        band[0]
    );
    assert!(
        (band[4] - exact).abs() < 1e-2 * exact,
        "{} vs {exact}",
        band[4]
    );
}

/// Every step size and tolerance must be a finite number > 0, and each
/// bad value is named by its key with that rule (for the tolerances before
/// the range check: a negative rtol is not "outside 1e-14..1e-2" but not a
/// tolerance at all).
#[test]
fn every_step_and_tolerance_key_must_be_finite_and_positive() {
    type Set = fn(&mut SolverOptions, f64);
    let keys: [(&str, Set); 5] = [
        ("solver.rtol", |o, v| o.rtol = Some(v)),
        ("solver.atol", |o, v| o.atol = Some(v)),
        ("solver.dt", |o, v| o.dt = v),
        ("solver.initial_step", |o, v| o.initial_step = v),
        ("solver.max_step", |o, v| o.max_step = v),
    ];
    for (key, set) in keys {
        for bad in [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut o = SolverOptions::default();
            set(&mut o, bad);
            let e = o.validate().unwrap_err();
            assert_eq!(e.key, key, "{key} = {bad}");
            assert!(
                e.allowed.contains("must be a finite number > 0"),
                "{key} = {bad}: {e}"
            );
        }
        let mut o = SolverOptions::default();
        set(&mut o, 1e-4);
        assert!(o.validate().is_ok(), "{key} = 1e-4");
    }
    assert!(SolverOptions::default().validate().is_ok());
}

/// Each stepper calls itself by the name the user writes for its method
/// (`solver.method`), the name messages and statistics carry.
#[test]
fn every_stepper_is_named_as_its_method() {
    let sys = Constant(1.0);
    for (m, name) in [
        (Method::Rk4, "rk4"),
        (Method::Dopri5, "dopri5"),
        (Method::Rodas4, "rodas4"),
        (Method::Rodas5p, "rodas5p"),
    ] {
        assert_eq!(m.name(), name);
        let st = make_stepper(&opts(m, 1e-6), &sys, 0.0, &[0.0]);
        assert_eq!(st.name(), name);
    }
}

/// A solution that blows up, y' = y², y(0) = 1/100: y = 1/(100 − t) runs to
/// infinity at t = 100 s. Both adaptive steppers shrink the step towards it
/// and stop with `StepTooSmall` once h ≤ 1e-14·|t| (a floor relative to t:
/// at t ≈ 100 a fixed 1e-14 would sit near t's own rounding, 1.4e-14), at
/// the first step below it, so h > 1e-14·t/10 (a step shrinks by a factor
/// of at most 6). Measured: t = 100.000000004 s (the numerical solution
/// lags the true one) and h = 9.92e-13 s for both.
#[test]
fn adaptive_steppers_stop_on_a_step_too_small_relative_to_t() {
    for m in [Method::Rodas4, Method::Rodas5p, Method::Dopri5] {
        let o = SolverOptions {
            method: m,
            ..SolverOptions::default()
        };
        let mut st = make_stepper(&o, &Blow, 0.0, &[0.01]);
        let e = integrate(st.as_mut(), &Blow, 200.0).unwrap_err();
        let SolverError::StepTooSmall { t, h } = e else {
            panic!("{m:?}: expected StepTooSmall, got {e:?}")
        };
        assert!((t - 100.0).abs() < 1e-3, "{m:?}: t = {t}");
        assert!(h <= 1e-14 * t && h > 1e-15 * t, "{m:?}: h = {h:e}");
    }
}
