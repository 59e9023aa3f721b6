//! The claim checks C1–C4 (docs/model.md §13, crates/slushsim/src/claims.rs, `Recorder::claims`) on recorders built by
//! hand to sit just either side of each threshold, so that a changed
//! threshold, comparison, layer index or sample range changes a verdict.
//!
//! The base recorder has N = 9 layers, 8 samples at t = 0, 0.25, 0.5, 1, 2,
//! 3, 4, 5 s, the peak force coefficient 0.30 at t = 3 s (index 5), and passes
//! all four claims with margin; each test moves one number across one
//! threshold.

use slushsim::run::Recorder;

const N: usize = 9;
const PEAK: usize = 5;
const T: [f64; 8] = [0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0];

fn base_n(n: usize) -> Recorder {
    let len = T.len();
    let vdr = 10.0;
    // layer i (0-based) at V_dr + 0.1 (i + 1): increasing, top gap 0.1 m/s
    let v: Vec<Vec<f64>> = (0..n)
        .map(|i| vec![vdr + 0.1 * (i as f64 + 1.0); len])
        .collect();
    let top = v[n - 1].clone();
    // before the peak the sub-block follows the top layer (0.005 V_dr), from the
    // peak on it slides (0.1 V_dr)
    let v_b = (0..len)
        .map(|k| top[k] + if k < PEAK { 0.05 } else { 1.0 })
        .collect();
    // cumulative heat increasing with the layer at every sample
    let heat = (0..n)
        .map(|i| (0..len).map(|k| (i as f64 + 1.0) * k as f64).collect())
        .collect();
    // heat flows: at every sample Q_N = 5 W, Q_{N-1} = 3 W, the rest 1 W
    let heat_flow = (0..n)
        .map(|i| {
            let q = if i == n - 1 {
                5.0
            } else if i == n - 2 {
                3.0
            } else {
                1.0
            };
            vec![q; len]
        })
        .collect();
    Recorder {
        t: T.to_vec(),
        v,
        v_b,
        drum_speed: vec![vdr; len],
        force_coefficient: vec![0.10, 0.15, 0.20, 0.25, 0.28, 0.30, 0.25, 0.22],
        heat,
        heat_flow,
        ..Recorder::default()
    }
}

fn base() -> Recorder {
    base_n(N)
}

/// Verdicts of C1..C4.
fn verdicts(rec: &Recorder) -> [bool; 4] {
    let c = rec.claims();
    assert_eq!(c.len(), 4);
    for (k, id) in ["C1", "C2", "C3", "C4"].iter().enumerate() {
        assert_eq!(c[k].id, *id);
        assert!(c[k].applicable);
    }
    [c[0].pass, c[1].pass, c[2].pass, c[3].pass]
}

fn pass(rec: &Recorder, claim: usize) -> bool {
    verdicts(rec)[claim - 1]
}

#[test]
fn the_base_recorder_passes_every_claim() {
    assert_eq!(base().peak_index(), PEAK);
    assert_eq!(verdicts(&base()), [true; 4]);
    assert_eq!(verdicts(&base_n(10)), [true; 4]);
}

// ---- C1: v_N > v_{N-1} from 0.5 s on; monotone profile at the peak ----

#[test]
fn c1_top_gap_at_half_a_second_counts_and_must_be_strictly_positive() {
    let top = N - 1;
    for (gap, expect) in [(1e-9, true), (0.0, false), (-1e-9, false)] {
        let mut r = base();
        r.v[top][2] = r.v[top - 1][2] + gap; // t = 0.5 s exactly
        assert_eq!(pass(&r, 1), expect, "gap {gap} at t = 0.5 s");
    }
    // the last sample counts too
    let mut r = base();
    r.v[top][7] = r.v[top - 1][7] - 1e-9;
    assert!(!pass(&r, 1));
}

#[test]
fn c1_ignores_the_top_gap_before_half_a_second() {
    let mut r = base();
    r.v[N - 1][1] = r.v[N - 2][1] - 0.05; // t = 0.25 s
    r.v[N - 1][0] = r.v[N - 2][0] - 0.05; // t = 0
    assert!(pass(&r, 1));
}

#[test]
fn c1_profile_must_increase_strictly_at_the_peak_sample_only() {
    // a tie anywhere at the peak fails: first pair, middle pair
    for i in [1, 4] {
        let mut r = base();
        r.v[i][PEAK] = r.v[i - 1][PEAK];
        assert!(!pass(&r, 1), "tie between layers {i} and {}", i + 1);
        let mut r = base();
        r.v[i][PEAK] = r.v[i - 1][PEAK] + 1e-9;
        assert!(pass(&r, 1), "layer {} just above layer {i}", i + 1);
    }
    // a reversed profile away from the peak does not count
    let mut r = base();
    for k in [4, 6] {
        r.v[1][k] = r.v[0][k] - 0.05;
        r.v[4][k] = r.v[3][k] - 0.05;
    }
    assert!(pass(&r, 1));
}

// ---- C2: |v_b - v_N| < 0.01 V_dr before the peak ----

#[test]
fn c2_threshold_is_one_percent_of_the_drum_speed() {
    let top = N - 1;
    for (k, dv, vdr, expect) in [
        (3, 0.0999, 10.0, true),
        (3, 0.1001, 10.0, false),
        (3, -0.1001, 10.0, false),
        (0, 0.1001, 10.0, false),
        (4, 0.1001, 10.0, false), // the last sample before the peak
        // the ratio uses the drum speed of the same sample
        (3, 0.19, 20.0, true),
        (3, 0.21, 20.0, false),
    ] {
        let mut r = base();
        r.drum_speed[k] = vdr;
        r.v_b[k] = r.v[top][k] + dv;
        assert_eq!(pass(&r, 2), expect, "sample {k}: dv {dv}, V_dr {vdr}");
    }
}

#[test]
fn c2_at_exactly_one_percent_fails() {
    // |v_b − v_N| / V_dr = 0.125 / 12.5, which rounds to the same double as 0.01
    let mut r = base();
    r.drum_speed[3] = 12.5;
    r.v[N - 1][3] = 10.0;
    r.v_b[3] = 10.125;
    assert_eq!((r.v_b[3] - r.v[N - 1][3]) / r.drum_speed[3], 0.01);
    assert!(!pass(&r, 2));
}

#[test]
fn c2_does_not_look_after_the_peak() {
    // the base slides by 0.1 V_dr from the peak sample on and passes
    let mut r = base();
    r.v_b[7] = r.v[N - 1][7] + 5.0;
    assert!(pass(&r, 2));
}

// ---- C3: E_i increasing (at the end), Q_N largest and Q_{N-1} > 2 Q_{N/2} at the peak ----

#[test]
fn c3_cumulative_heat_must_increase_strictly_at_the_end() {
    let last = T.len() - 1;
    for i in [1, 4, N - 1] {
        let mut r = base();
        r.heat[i][last] = r.heat[i - 1][last];
        assert!(!pass(&r, 3), "E_{} = E_{}", i + 1, i);
    }
    // earlier samples do not count
    let mut r = base();
    r.heat[4][3] = 0.0;
    assert!(pass(&r, 3));
}

#[test]
fn c3_top_heat_flow_must_be_the_largest_at_the_peak() {
    for i in [0, 3, N - 2] {
        let mut r = base();
        r.heat_flow[i][PEAK] = r.heat_flow[N - 1][PEAK];
        assert!(!pass(&r, 3), "Q_{} = Q_N", i + 1);
    }
    let mut r = base();
    r.heat_flow[0][PEAK + 1] = 50.0; // away from the peak
    assert!(pass(&r, 3));
}

/// Heat flows at the peak with Q_{N-1} = ratio·Q_{N/2} and the layers
/// next to N/2 set to `neighbour`, so that reading the wrong layer flips the verdict.
fn with_ratio(n: usize, ratio: f64, neighbour: f64) -> Recorder {
    let mut r = base_n(n);
    let half = n / 2 - 1; // 0-based index of layer ⌊N/2⌋
    for i in 0..n - 2 {
        r.heat_flow[i][PEAK] = 0.5;
    }
    r.heat_flow[half][PEAK] = 1.0;
    r.heat_flow[half - 1][PEAK] = neighbour;
    r.heat_flow[half + 1][PEAK] = neighbour;
    r.heat_flow[n - 2][PEAK] = ratio;
    r.heat_flow[n - 1][PEAK] = 100.0;
    r
}

#[test]
fn c3_ratio_is_layer_n_minus_1_over_layer_half_n_above_two() {
    for n in [9, 10] {
        // just above 2 passes even if layers N/2 ± 1 are much larger
        assert!(pass(&with_ratio(n, 2.0001, 10.0), 3), "N = {n}");
        // just below 2 fails even if layers N/2 ± 1 are much smaller
        assert!(!pass(&with_ratio(n, 1.9999, 0.1), 3), "N = {n}");
        assert!(!pass(&with_ratio(n, 2.0, 0.1), 3), "N = {n}: equal");
    }
}

// ---- C4: peak F_T/F_n in [0.27, 0.33], breaks away after it ----

fn with_peak(mu: f64) -> Recorder {
    let mut r = base();
    r.force_coefficient[4] = 0.26;
    r.force_coefficient[PEAK] = mu;
    r
}

#[test]
fn c4_band_is_0_27_to_0_33_inclusive() {
    for (mu, expect) in [
        (0.27, true),
        (0.33, true),
        (0.2699, false),
        (0.3301, false),
        (0.30, true),
    ] {
        let r = with_peak(mu);
        assert_eq!(r.peak_index(), PEAK);
        assert_eq!(pass(&r, 4), expect, "peak {mu}");
    }
}

#[test]
fn c4_needs_sliding_after_the_peak_above_one_percent() {
    let top = N - 1;
    // no sliding after the peak: fail
    let mut r = base();
    for k in PEAK..T.len() {
        r.v_b[k] = r.v[top][k] + 0.05;
    }
    assert!(!pass(&r, 4));
    // one sample just over 0.01 V_dr after the peak: pass; just under: fail
    for (dv, expect) in [(0.1001, true), (-0.1001, true), (0.0999, false)] {
        let mut s = r.clone();
        s.v_b[6] = s.v[top][6] + dv;
        assert_eq!(pass(&s, 4), expect, "dv {dv}");
    }
    // exactly 0.01 V_dr is not sliding (0.125 / 12.5 = 0.01 in doubles)
    let mut s = r.clone();
    s.drum_speed[6] = 12.5;
    s.v[top][6] = 10.0;
    s.v_b[6] = 10.125;
    assert!(!pass(&s, 4));
    // sliding before the peak does not count as breaking away
    let mut s = r.clone();
    s.v_b[2] = s.v[top][2] + 1.0;
    assert!(!pass(&s, 4));
}

#[test]
fn c4_force_coefficient_must_fall_after_the_peak() {
    let last = T.len() - 1;
    let mut r = base();
    r.force_coefficient[last] = 0.30; // equal to the peak (the peak stays the first maximum)
    assert_eq!(r.peak_index(), PEAK);
    assert!(!pass(&r, 4));
    r.force_coefficient[last] = 0.2999;
    assert!(pass(&r, 4));
    // a peak at the last sample is no breakaway
    let mut r = base();
    r.force_coefficient[last] = 0.31;
    for k in 0..T.len() {
        r.v_b[k] = r.v[N - 1][k] + 1.0;
    }
    assert_eq!(r.peak_index(), last);
    assert!(!pass(&r, 4));
}

#[test]
fn one_sample_is_not_applicable_two_samples_and_three_layers_are() {
    let mut r = base();
    r.t.truncate(1);
    let c = r.claims();
    assert_eq!(c.len(), 4);
    assert!(c.iter().all(|c| !c.applicable && !c.pass));
    // two samples (every series cut to the first two): the checks apply
    let mut r = base();
    r.t.truncate(2);
    r.v_b.truncate(2);
    r.drum_speed.truncate(2);
    r.force_coefficient.truncate(2);
    for s in r.v.iter_mut().chain(&mut r.heat).chain(&mut r.heat_flow) {
        s.truncate(2);
    }
    let c = r.claims();
    assert!(c.iter().all(|c| c.applicable));
    // N = 3 is the smallest applicable column
    let r = base_n(3);
    let c = r.claims();
    assert!(c.iter().all(|c| c.applicable));
}

// ---- C1 in braking (F_T/F_n < 0 at the peak): the mirrored statement ----

/// The base recorder mirrored into braking: layer i at V_dr − 0.1 (i + 1)
/// (decreasing, top gap v_N−1 − v_N = 0.1 m/s), the force coefficient and
/// the sub-block's lead negated. It passes C1, C2 and C4; C3 is not
/// applicable in braking.
fn braking() -> Recorder {
    let mut r = base();
    let len = T.len();
    for i in 0..N {
        r.v[i] = vec![10.0 - 0.1 * (i as f64 + 1.0); len];
    }
    r.v_b = (0..len)
        .map(|k| r.v[N - 1][k] - if k < PEAK { 0.05 } else { 1.0 })
        .collect();
    for f in &mut r.force_coefficient {
        *f = -*f;
    }
    r
}

fn braking_verdicts(rec: &Recorder) -> [bool; 4] {
    let c = rec.claims();
    assert!(c[0].statement.contains("(braking)"), "{}", c[0].statement);
    assert!(!c[2].applicable, "C3 in braking");
    [c[0].pass, c[1].pass, c[2].pass, c[3].pass]
}

#[test]
fn c1_in_braking_needs_the_top_layer_strictly_behind_the_one_below() {
    assert_eq!(braking_verdicts(&braking()), [true, true, false, true]);
    let top = N - 1;
    for (gap, expect) in [(1e-9, true), (0.0, false), (-1e-9, false)] {
        // gap = v_N−1 − v_N at t = 0.5 s exactly, the other samples keep 0.1
        let mut r = braking();
        r.v[top][2] = r.v[top - 1][2] - gap;
        assert_eq!(braking_verdicts(&r)[0], expect, "gap {gap} at t = 0.5 s");
    }
}

#[test]
fn c1_in_braking_counts_only_the_points_where_the_force_brakes() {
    let top = N - 1;
    // at t = 1 s the force drives (or is zero) and the top layer leads: not
    // a braking point, so it does not count
    for mu in [0.05, 0.0] {
        let mut r = braking();
        r.force_coefficient[3] = mu;
        r.v[top][3] = r.v[top - 1][3] + 0.05;
        assert!(braking_verdicts(&r)[0], "mu {mu} at t = 1 s");
        // the same gap where the force brakes fails
        r.force_coefficient[3] = -0.05;
        assert!(!braking_verdicts(&r)[0]);
    }
}

#[test]
fn c1_in_braking_needs_a_strictly_decreasing_profile_at_the_peak() {
    for i in [1, 4] {
        let mut r = braking();
        r.v[i][PEAK] = r.v[i - 1][PEAK];
        assert!(
            !braking_verdicts(&r)[0],
            "tie between layers {i} and {}",
            i + 1
        );
        r.v[i][PEAK] = r.v[i - 1][PEAK] - 1e-9;
        assert!(
            braking_verdicts(&r)[0],
            "layer {} just below layer {i}",
            i + 1
        );
    }
}

#[test]
fn c1_in_traction_a_point_of_zero_force_does_not_count() {
    let mut r = base();
    r.force_coefficient[3] = 0.0; // t = 1 s
    r.v[N - 1][3] = r.v[N - 2][3] - 0.05;
    assert!(pass(&r, 1));
    r.force_coefficient[3] = 1e-9;
    assert!(!pass(&r, 1));
}

#[test]
fn c1_names_the_first_time_of_the_smallest_top_gap() {
    // every sample from 0.5 s on has the same top gap, 0.1 m/s: the detail
    // gives the first of them, in traction and in braking
    for (r, gap) in [(base(), "v_N - v_N-1"), (braking(), "v_N-1 - v_N")] {
        let d = &r.claims()[0].detail;
        assert!(d.contains(gap), "{d}");
        assert!(d.contains("m/s at t = 0.500 s"), "{d}");
    }
    // a smaller gap later is named with its time
    let mut r = base();
    r.v[N - 1][6] = r.v[N - 2][6] + 0.01;
    assert!(r.claims()[0].detail.contains("at t = 4.000 s"));
}
