//! The paper's claims C1–C4 (docs/model.md §13), checked on the solution
//! itself: [`ClaimTracker`] receives points of the solution (the run driver
//! sends the Gauss nodes and the end of every accepted step, and the peak of
//! the force coefficient located on the step's dense output), never the
//! output samples, so the verdicts and the peak do not depend on
//! `run.output_interval`. Its state is bounded (a few numbers per claim),
//! whatever the length of the run.
//!
//! The peak is the extreme of `F_T/F_n` by magnitude, with its sign:
//! positive in traction (`V_T > V_dr`), negative in braking. The claims are
//! stated for either direction with `s = sign(peak)`: the paper's traction
//! run has the top layer faster than the one below it (`v_N > v_{N−1}`); in
//! braking the sub-block holds the top layer back, so `v_N < v_{N−1}`, and
//! the velocity profile decreases from the drum to the sub-block. C1 is
//! checked from 0.5 s on wherever the force has the direction of the peak:
//! with the paper's ground-referenced layer damping F_T/F_n starts at
//! +0.12 at zero slip (docs/model.md §17), so a braking run starts in
//! traction. C2 and C4 speak of magnitudes and hold as stated. C3 (the heat
//! grows towards the sub-block) has no mirrored statement: in braking the
//! layer damping and the sub-block both hold the column back against the
//! drum, which then shears the bottom layers too, so C3 is "not applicable"
//! in braking (its numbers are still given). The paper's layers 8 and 4 (of 9) are
//! read for general N as layers N−1 and ⌊N/2⌋; the checks need N ≥ 3 and
//! report "not applicable" otherwise.
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};

use crate::model::{Model, Observation};

/// Outcome of one claim.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ClaimCheck {
    /// `C1` … `C4`.
    pub id: String,
    /// What the paper says, as a testable statement.
    pub statement: String,
    /// Whether the run shows it (false when not applicable).
    pub pass: bool,
    /// Whether the claim can be checked on this run (N >= 3 layers; absent
    /// in summaries written before this field existed, which were all applicable).
    #[serde(default = "yes")]
    pub applicable: bool,
    /// The numbers behind the verdict.
    pub detail: String,
}

impl ClaimCheck {
    /// `pass`, `FAIL` or `n/a`.
    pub fn verdict(&self) -> &'static str {
        match (self.applicable, self.pass) {
            (false, _) => "n/a",
            (true, true) => "pass",
            (true, false) => "FAIL",
        }
    }
}

fn yes() -> bool {
    true
}

fn claim(id: &str, statement: &str, pass: bool, detail: String) -> ClaimCheck {
    ClaimCheck {
        id: id.into(),
        statement: statement.into(),
        pass,
        applicable: true,
        detail,
    }
}

/// Direction of the force at the peak.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// `F_T/F_n > 0` at the peak (driving, `V_T > V_dr`).
    #[default]
    Traction,
    /// `F_T/F_n < 0` at the peak (`V_T < V_dr`).
    Braking,
}

impl Direction {
    /// +1 in traction, −1 in braking.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Traction => 1.0,
            Direction::Braking => -1.0,
        }
    }
    /// `traction` or `braking`, as in summaries and reports.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Traction => "traction",
            Direction::Braking => "braking",
        }
    }
}

/// The extreme of the force coefficient over the run, located on the solution.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
pub struct Peak {
    /// Time of the extreme \[s\].
    pub t: f64,
    /// F_T/F_n there, with its sign [-].
    pub force_coefficient: f64,
    /// Slip S_x there [-].
    pub slip: f64,
    /// Sign of the force there.
    pub direction: Direction,
}

/// What is kept of the solution at the current peak.
#[derive(Debug, Clone, Default)]
struct AtPeak {
    peak: Peak,
    /// Layer velocities increase (`.0`) / decrease (`.1`) from 1 to N.
    increasing: bool,
    decreasing: bool,
    /// Q_N, largest Q_i of the other layers, Q_{N−1}, Q_{N/2} \[W\].
    q_top: f64,
    q_others_max: f64,
    q_below: f64,
    q_half: f64,
    /// max |v_b − v_N| / V_dr before the peak [-].
    follow_before: f64,
}

/// Bounded state of the claims, fed with points of the solution in time order.
#[derive(Debug, Clone, Default)]
pub struct ClaimTracker {
    n: usize,
    points: u64,
    at: Option<AtPeak>,
    /// max |v_b − v_N|/V_dr so far, and since the current peak.
    follow_so_far: f64,
    slide_after: f64,
    /// min of v_N − v_{N−1} over t ≥ 0.5 s where F_T > 0, and max where
    /// F_T < 0, with their times.
    gap_min: (f64, f64),
    gap_max: (f64, f64),
    /// Last point: time and force coefficient.
    last: (f64, f64),
    /// The layer velocities of the point being taken (they are not
    /// contiguous in the state with thermal states or in the planar model).
    v: Vec<f64>,
}

/// One point of a run as the claims need it.
#[derive(Debug, Clone, Copy)]
pub struct PointValues<'a> {
    /// Time \[s\].
    pub t: f64,
    /// Layer velocities v_1..v_N \[m/s\].
    pub v: &'a [f64],
    /// Sub-block velocity \[m/s\].
    pub v_b: f64,
    /// Drum speed V_dr \[m/s\].
    pub drum_speed: f64,
    /// F_T/F_n [-].
    pub force_coefficient: f64,
    /// Slip S_x [-].
    pub slip: f64,
    /// Heat flow Q_1..Q_N \[W\].
    pub heat_flow: &'a [f64],
}

/// Force coefficient F_T/F_n of an observation [-].
pub fn force_coefficient(obs: &Observation) -> f64 {
    obs.contact.force / obs.inputs.load
}

impl ClaimTracker {
    /// A tracker for a model of `layers` layers.
    pub fn new(layers: usize) -> Self {
        ClaimTracker {
            n: layers,
            gap_min: (f64::INFINITY, f64::NAN),
            gap_max: (f64::NEG_INFINITY, f64::NAN),
            ..ClaimTracker::default()
        }
    }

    /// |F_T/F_n| of the current peak (0 before the first point).
    pub(crate) fn peak_magnitude(&self) -> f64 {
        self.at
            .as_ref()
            .map_or(0.0, |a| a.peak.force_coefficient.abs())
    }

    /// The current peak (time 0, value 0 before the first point).
    #[cfg(test)]
    pub fn peak(&self) -> Peak {
        self.at.as_ref().map(|a| a.peak).unwrap_or_default()
    }

    /// Takes one point `(t, y)` of the solution with its observation.
    pub fn point(&mut self, model: &Model, t: f64, y: &[f64], obs: &Observation) {
        let mut v = std::mem::take(&mut self.v);
        let layers: &[f64] = if model.has_thermal_states() || model.is_planar() {
            v.clear();
            v.extend((0..self.n).map(|i| y[model.iv(i)]));
            &v
        } else {
            // [v_1..v_N, v_b, d]: the velocities are the state's first N
            &y[..self.n]
        };
        self.push(&PointValues {
            t,
            v: layers,
            v_b: y[model.ivb()],
            drum_speed: obs.inputs.drum_speed,
            force_coefficient: force_coefficient(obs),
            slip: obs.inputs.slip,
            heat_flow: &obs.heat,
        });
        self.v = v;
    }

    /// Takes one point given by its values.
    pub fn push(&mut self, p: &PointValues) {
        let n = self.n;
        let (t, mu) = (p.t, p.force_coefficient);
        let vn = p.v[n - 1];
        let follow = (p.v_b - vn).abs() / p.drum_speed;
        self.points += 1;
        self.last = (t, mu);
        if mu.abs() > self.peak_magnitude() || self.at.is_none() {
            self.at = Some(self.at_peak(p));
            self.slide_after = follow;
        }
        self.follow_so_far = self.follow_so_far.max(follow);
        self.slide_after = self.slide_after.max(follow);
        if n >= 2 && t >= 0.5 {
            let gap = vn - p.v[n - 2];
            if mu > 0.0 && gap < self.gap_min.0 {
                self.gap_min = (gap, t);
            }
            if mu < 0.0 && gap > self.gap_max.0 {
                self.gap_max = (gap, t);
            }
        }
    }

    fn at_peak(&self, p: &PointValues) -> AtPeak {
        let n = self.n;
        let (v, q) = (p.v, p.heat_flow);
        let top = n - 1;
        let mu = p.force_coefficient;
        AtPeak {
            peak: Peak {
                t: p.t,
                force_coefficient: mu,
                slip: p.slip,
                direction: if mu < 0.0 {
                    Direction::Braking
                } else {
                    Direction::Traction
                },
            },
            increasing: (1..n).all(|i| v[i] > v[i - 1]),
            decreasing: (1..n).all(|i| v[i] < v[i - 1]),
            q_top: q[top],
            q_others_max: q[..top].iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            q_below: q[n.saturating_sub(2)],
            q_half: q[(n / 2).saturating_sub(1)],
            follow_before: self.follow_so_far,
        }
    }

    /// The peak and the verdicts, with the run's cumulative heat per layer
    /// E_1..E_N \[J\] (integrated along the steps by the run driver).
    pub fn finish(&self, heat_per_layer: &[f64]) -> (Peak, Vec<ClaimCheck>) {
        let n = self.n;
        let Some(at) = &self.at else {
            return (Peak::default(), not_applicable(n, 0));
        };
        if n < 3 || self.points < 2 {
            return (at.peak, not_applicable(n, self.points));
        }
        let checks = vec![
            self.c1(at),
            c2(at),
            self.c3(at, heat_per_layer),
            self.c4(at),
        ];
        (at.peak, checks)
    }

    /// C1: from 0.5 s on the top layer is dragged along (its gap to layer
    /// N−1 has the sign of the force), and the profile is monotone at the peak.
    fn c1(&self, at: &AtPeak) -> ClaimCheck {
        let p = at.peak;
        let braking = p.direction == Direction::Braking;
        let (gap, gap_t) = if braking {
            (-self.gap_max.0, self.gap_max.1)
        } else {
            self.gap_min
        };
        let monotone = if braking {
            at.decreasing
        } else {
            at.increasing
        };
        let gap_text = if gap.is_finite() {
            format!("{gap:.4e} m/s at t = {gap_t:.3} s")
        } else {
            "none (no point of the run there)".to_string()
        };
        let (rel, order) = if braking {
            ("v_N < v_N-1", "decrease")
        } else {
            ("v_N > v_N-1", "increase")
        };
        claim(
            "C1",
            &format!(
                "from 0.5 s on, while the force has the direction of the peak ({}), the top layer is \
                 dragged along by the sub-block ({rel}); at the peak force coefficient the layer \
                 velocities {order} monotonically from layer 1 to N",
                p.direction.name()
            ),
            gap > 0.0 && monotone,
            format!(
                "min({}) over t >= 0.5 s with F_T/F_n {} 0 = {gap_text}; \
                 velocities at the peak (t = {:.3} s) {order} monotonically: {monotone}",
                if braking {
                    "v_N-1 - v_N"
                } else {
                    "v_N - v_N-1"
                },
                if braking { "<" } else { ">" },
                p.t
            ),
        )
    }

    /// C3: cumulative heat increasing with the layer, Q_N the largest at the
    /// peak and Q_N−1 > 2 Q_N/2 (not applicable in braking).
    fn c3(&self, at: &AtPeak, heat_per_layer: &[f64]) -> ClaimCheck {
        let n = self.n;
        let e = heat_per_layer;
        let e_monotone = (1..n).all(|i| e[i] > e[i - 1]);
        let q_top_largest = at.q_top > at.q_others_max;
        let ratio = at.q_below / at.q_half;
        let numbers = format!(
            "E_i monotone: {e_monotone} (E_1 = {:.4} J, E_N = {:.4} J); Q_N largest at peak: \
             {q_top_largest} (Q_N = {:.4} W); Q_{}/Q_{} = {ratio:.3}",
            e[0],
            e[n - 1],
            at.q_top,
            n - 1,
            n / 2
        );
        let mut c3 = claim(
            "C3",
            "cumulative heat E_i increases from layer 1 to N; at the peak Q_N is the largest heat flow and \
             Q_N-1 > 2 Q_N/2 (paper: Q_8 > 2 Q_4)",
            e_monotone && q_top_largest && ratio > 2.0,
            numbers.clone(),
        );
        if at.peak.direction == Direction::Braking {
            // no mirrored statement exists: see the module docs
            c3.applicable = false;
            c3.pass = false;
            c3.detail = format!(
                "not applicable in braking: the paper's finding is for its acceleration run, where the \
                 sub-block shears the top of the column; in braking the ground-referenced layer damping and \
                 the sub-block both hold the column back against the drum, which shears the bottom too. \
                 {numbers}"
            );
        }
        c3
    }

    /// C4: |F_T/F_n| peaks in [0.27, 0.33], and after the peak the
    /// sub-block breaks away (slides) and the coefficient falls.
    fn c4(&self, at: &AtPeak) -> ClaimCheck {
        let p = at.peak;
        let (t_peak, mu_peak) = (p.t, p.force_coefficient);
        let (t_end, mu_end) = self.last;
        let in_range = (0.27..=0.33).contains(&mu_peak.abs());
        let breaks_away = t_peak < t_end && self.slide_after > 0.01 && mu_end.abs() < mu_peak.abs();
        claim(
            "C4",
            "the force coefficient |F_T/F_n| peaks between 0.27 and 0.33 (in traction or braking); past \
             the peak the sub-block breaks away and slides",
            in_range && breaks_away,
            format!(
                "peak F_T/F_n = {mu_peak:.4} ({}) at t = {t_peak:.3} s; after the peak max |v_b - v_N| / \
                 V_dr = {:.4}, F_T/F_n at the end = {mu_end:.4}",
                p.direction.name(),
                self.slide_after
            ),
        )
    }
}

/// C2: before the peak the sub-block follows the top layer within 1 % of V_dr.
fn c2(at: &AtPeak) -> ClaimCheck {
    claim(
        "C2",
        "before the peak force coefficient the sub-block follows the top layer: |v_b - v_N| < 0.01 V_dr",
        at.follow_before < 0.01,
        format!(
            "max |v_b - v_N| / V_dr before the peak = {:.4e}",
            at.follow_before
        ),
    )
}

fn not_applicable(n: usize, points: u64) -> Vec<ClaimCheck> {
    ["C1", "C2", "C3", "C4"]
        .iter()
        .map(|id| ClaimCheck {
            applicable: false,
            ..claim(
                id,
                "the paper's claims speak of layers N, N-1 and N/2 of a run",
                false,
                format!(
                    "not applicable: {n} layer(s), {points} point(s) of the solution; the checks need N >= 3"
                ),
            )
        })
        .collect()
}

#[cfg(test)]
mod layout_tests {
    use super::*;
    use crate::model::{ModelParams, SignalSpec, ThermalCoupling};

    /// The claims read the layer velocities where the state keeps them:
    /// with thermal states (`[T_i, φ_i, v_i]` per layer) and in the planar
    /// model (`[v_ix, v_iy]`) they are not contiguous. Layers at
    /// 13 + 0.1·i m/s give v_N − v_{N−1} = 0.1 m/s in C1 in every layout.
    #[test]
    fn the_claims_read_the_layer_velocities_in_every_state_layout() {
        let mut thermal = ModelParams::default();
        thermal.thermal.coupling = ThermalCoupling::Viscosity;
        let mut planar = ModelParams::default();
        planar.drive.slip_angle = Some(SignalSpec::constant(3.0));
        for p in [ModelParams::default(), thermal, planar] {
            let m = Model::new(p, 14.0).unwrap();
            let mut tr = ClaimTracker::new(m.layers());
            let mut obs = m.new_observation();
            for t in [0.6, 0.8, 1.0] {
                let mut y = m.initial_state();
                for i in 0..m.layers() {
                    y[m.iv(i)] = 13.0 + 0.1 * i as f64;
                }
                // the block faster than the top layer: F_T > 0
                y[m.ivb()] = 14.0;
                m.observe(t, &y, &mut obs);
                tr.point(&m, t, &y, &obs);
            }
            let (_, claims) = tr.finish(&vec![1.0; m.layers()]);
            let c1 = &claims[0].detail;
            assert!(c1.contains("= 1.0000e-1 m/s"), "{c1}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_written_before_applicable_existed_still_read() {
        let c: ClaimCheck =
            serde_json::from_str(r#"{"id":"C1","statement":"s","pass":true,"detail":"d"}"#)
                .unwrap();
        assert!(c.applicable && c.pass);
        assert_eq!(c.verdict(), "pass");
    }

    #[test]
    fn fewer_than_three_layers_are_not_applicable() {
        let tr = ClaimTracker::new(2);
        let (_, c) = tr.finish(&[1.0, 2.0]);
        let ids: Vec<&str> = c.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["C1", "C2", "C3", "C4"]);
        assert!(c.iter().all(|c| !c.applicable && c.verdict() == "n/a"));
        assert!(
            c[0].detail.contains("2 layer(s), 0 point(s)"),
            "{}",
            c[0].detail
        );
    }

    fn point<'a>(t: f64, mu: f64, v: &'a [f64], q: &'a [f64]) -> PointValues<'a> {
        PointValues {
            t,
            v,
            v_b: 10.0,
            drum_speed: 10.0,
            force_coefficient: mu,
            slip: t / 100.0,
            heat_flow: q,
        }
    }

    #[test]
    fn the_peak_is_the_first_point_of_largest_magnitude_with_its_sign() {
        let (v, q) = ([9.0, 9.5, 10.0], [0.0, 1.0, 2.0]);
        let mut tr = ClaimTracker::new(3);
        assert_eq!(tr.peak(), Peak::default());
        assert_eq!(tr.peak_magnitude(), 0.0);
        for (t, mu) in [
            (1.0, 0.1),
            (2.0, -0.25),
            (3.0, 0.2),
            (4.0, 0.25),
            (5.0, -0.05),
        ] {
            tr.push(&point(t, mu, &v, &q));
        }
        // |−0.25| at t = 2 s is reached again at t = 4 s with the other sign:
        // the first one stays the peak
        let p = tr.peak();
        assert_eq!((p.t, p.force_coefficient, p.slip), (2.0, -0.25, 0.02));
        assert_eq!(p.direction, Direction::Braking);
        assert_eq!(p.direction.sign(), -1.0);
        assert_eq!(tr.peak_magnitude(), 0.25);
        assert_eq!(tr.finish(&[0.0; 3]).0, p);
        tr.push(&point(6.0, 0.3, &v, &q));
        assert_eq!(tr.peak().direction, Direction::Traction);
        assert_eq!(tr.peak().direction.sign(), 1.0);
        assert_eq!(tr.peak().t, 6.0);
        // no force at all: the peak is the first point, labelled traction
        let mut tr = ClaimTracker::new(3);
        tr.push(&point(1.0, 0.0, &v, &q));
        tr.push(&point(2.0, -0.0, &v, &q));
        assert_eq!(tr.peak().t, 1.0);
        assert_eq!(tr.peak().direction, Direction::Traction);
    }
}
