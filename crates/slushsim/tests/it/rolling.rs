//! The rolling passage's bookkeeping against its own time series (issue
//! 29): the sliding time, which the passage accumulates step by step on
//! its dense output with the threshold crossings located by bisection,
//! equals the time with |Δv| > 0.01 m/s measured on a fine sampling of the
//! recorded passage.

use slushsim::model::{ContactMode, ContactParams, Model, ModelParams};
use slushsim::rolling::{SLIDING_THRESHOLD, record_passage, rolling};
use slushsim::solver::SolverOptions;

/// Time with |Δv| > threshold on the samples (the indicator integrated by
/// trapezoids) and the number of threshold crossings between samples.
fn sampled_sliding(t: &[f64], dv: &[f64]) -> (f64, usize) {
    let on: Vec<bool> = dv.iter().map(|v| v.abs() > SLIDING_THRESHOLD).collect();
    let mut time = 0.0;
    let mut crossings = 0;
    for i in 1..t.len() {
        time += 0.5 * (on[i] as u8 + on[i - 1] as u8) as f64 * (t[i] - t[i - 1]);
        crossings += (on[i] != on[i - 1]) as usize;
    }
    (time, crossings)
}

/// Every passage of a slip ramp 0 → ±0.6 over 1 s (traction and braking:
/// Δv of either sign), those that stick and slide included: the passage's
/// sliding fraction times t_c is the sampled sliding time within one
/// sample interval per crossing (40 001 samples, about 0.2 µs apart).
#[test]
fn the_sliding_time_is_the_time_above_the_threshold() {
    for to in [0.6, -0.6] {
        let mut p = ModelParams::default();
        p.drive.slip = Some(slushsim::model::SignalSpec::Ramp {
            from: 0.0,
            to,
            t_start: 0.0,
            t_end: None,
        });
        sliding_time_of_every_passage(Model::new(p, 1.0).unwrap(), to);
    }
}

fn sliding_time_of_every_passage(model: Model, to: f64) {
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        ..ContactParams::default()
    };
    let solver = SolverOptions::default();
    let r = rolling(&model, &contact, &solver, 1.0).unwrap();
    let mut partial = 0;
    for p in &r.passages {
        let s = record_passage(&model, &contact, &solver, p, 40_001).unwrap();
        let (time, crossings) = sampled_sliding(&s.t, &s.slip_velocity);
        let dt = p.duration / 40_000.0;
        let got = p.sliding_fraction * p.duration;
        assert!(
            (got - time).abs() <= (crossings as f64 + 1.0) * dt,
            "ramp to {to}, passage {}: sliding time {got:.9e} s, sampled {time:.9e} s ({crossings} crossings, sample interval {dt:.2e} s)",
            p.index
        );
        if p.sliding_fraction > 0.01 && p.sliding_fraction < 0.99 {
            partial += 1;
        }
    }
    assert!(
        partial >= 2,
        "ramp to {to}: passages that stick and slide: {partial}"
    );
}
