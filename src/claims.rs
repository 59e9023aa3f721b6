//! The paper's claims C1–C4 (MODEL.md section 13), checked on a recorded run.
//!
//! The paper's layers 8 and 4 (of 9) are read for general N as layers N−1 and
//! ⌊N/2⌋; the checks need N ≥ 3 and report "not applicable" otherwise.

use serde::{Deserialize, Serialize};

use crate::run::Recorder;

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

/// Checks C1–C4 on a run recorded by [`Recorder`].
pub fn check(rec: &Recorder) -> Vec<ClaimCheck> {
    let n = rec.v.len();
    if n < 3 || rec.len() < 2 {
        return ["C1", "C2", "C3", "C4"]
            .iter()
            .map(|id| ClaimCheck {
                applicable: false,
                ..claim(
                    id,
                    "the paper's claims speak of layers N, N-1 and N/2 of a recorded run",
                    false,
                    format!(
                        "not applicable: {n} layer(s), {} sample(s); the checks need N >= 3",
                        rec.len()
                    ),
                )
            })
            .collect();
    }
    let p = rec.peak_index();
    let t_peak = rec.t[p];
    let top = n - 1;
    let below = n - 2;
    let half = n / 2 - 1; // paper's layer 4 of 9, 0-based

    // C1
    let mut worst_gap = f64::INFINITY;
    let mut worst_t = f64::NAN;
    for k in 0..rec.len() {
        if rec.t[k] >= 0.5 {
            let gap = rec.v[top][k] - rec.v[below][k];
            if gap < worst_gap {
                worst_gap = gap;
                worst_t = rec.t[k];
            }
        }
    }
    let monotone_at_peak = (1..n).all(|i| rec.v[i][p] > rec.v[i - 1][p]);
    let c1 = claim(
        "C1",
        "from 0.5 s on the top layer moves faster than the layer below (v_N > v_N-1); at the peak force \
         coefficient the layer velocities increase monotonically from layer 1 to N",
        worst_gap > 0.0 && monotone_at_peak,
        format!(
            "min(v_N - v_N-1) over t >= 0.5 s = {worst_gap:.4e} m/s at t = {worst_t:.3} s; velocities at \
             peak (t = {t_peak:.3} s) monotone: {monotone_at_peak}"
        ),
    );

    // C2
    let mut worst_ratio: f64 = 0.0;
    for k in 0..p {
        worst_ratio = worst_ratio.max((rec.v_b[k] - rec.v[top][k]).abs() / rec.drum_speed[k]);
    }
    let c2 = claim(
        "C2",
        "before the peak force coefficient the sub-block follows the top layer: |v_b - v_N| < 0.01 V_dr",
        worst_ratio < 0.01,
        format!("max |v_b - v_N| / V_dr before the peak = {worst_ratio:.4e}"),
    );

    // C3
    let last = rec.len() - 1;
    let e: Vec<f64> = (0..n).map(|i| rec.heat[i][last]).collect();
    let e_monotone = (1..n).all(|i| e[i] > e[i - 1]);
    let q: Vec<f64> = (0..n).map(|i| rec.heat_flow[i][p]).collect();
    let q_top_largest = (0..top).all(|i| q[top] > q[i]);
    let ratio = q[below] / q[half];
    let c3 = claim(
        "C3",
        "cumulative heat E_i increases from layer 1 to N; at the peak Q_N is the largest heat flow and \
         Q_N-1 > 2 Q_N/2 (paper: Q_8 > 2 Q_4)",
        e_monotone && q_top_largest && ratio > 2.0,
        format!(
            "E_i monotone: {e_monotone} (E_1 = {:.4} J, E_N = {:.4} J); Q_N largest at peak: {q_top_largest} \
             (Q_N = {:.4} W); Q_{}/Q_{} = {ratio:.3}",
            e[0],
            e[top],
            q[top],
            below + 1,
            half + 1
        ),
    );

    // C4
    let mu_peak = rec.force_coefficient[p];
    let slide_after = (p..rec.len())
        .map(|k| (rec.v_b[k] - rec.v[top][k]).abs() / rec.drum_speed[k])
        .fold(0.0, f64::max);
    let mu_end = rec.force_coefficient[last];
    let in_range = (0.27..=0.33).contains(&mu_peak);
    let breaks_away = p < last && slide_after > 0.01 && mu_end < mu_peak;
    let c4 = claim(
        "C4",
        "the force coefficient F_T/F_n peaks between 0.27 and 0.33; past the peak the sub-block breaks away \
         and slides",
        in_range && breaks_away,
        format!(
            "peak F_T/F_n = {mu_peak:.4} at t = {t_peak:.3} s; after the peak max |v_b - v_N| / V_dr = \
             {slide_after:.4}, F_T/F_n at the end = {mu_end:.4}"
        ),
    );
    vec![c1, c2, c3, c4]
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
        let rec = Recorder {
            v: vec![vec![1.0, 1.0]; 2],
            t: vec![0.0, 1.0],
            ..Recorder::default()
        };
        let c = check(&rec);
        assert!(c.iter().all(|c| !c.applicable && c.verdict() == "n/a"));
    }
}
