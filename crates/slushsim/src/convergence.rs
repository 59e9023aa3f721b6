//! Convergence study in the layer count N (docs/model.md §15): the same
//! scenario at several N (in parallel), and for every scalar result the
//! observed order, the Richardson estimate of the N → ∞ value and the error
//! of the scenario's own N.
//!
//! For three levels `N, rN, r²N` (docs/model.md §15: r = 2 in the default list) with results `a, b, c`:
//!
//! ```text
//! p   = ln(|a − b| / |b − c|) / ln r          observed order
//! r_∞ = c + (c − b) / (r^p − 1)               Richardson estimate
//! ```
//!
//! A result *converges* here when every triple of the sequence shrinks its
//! difference by at least `r^0.5` (p > 0.5). The paper's column does not
//! pass this for the peak time and the heat: its damping is per layer and its
//! inertial number uses the layer mass, so the model itself changes with N.
//!
//! The peak time is refined between samples by the parabola through the
//! largest sample and its neighbours, so a coarse output interval does not
//! quantise it.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::model::{Formulation, Model, Observation};
use crate::run::{Observer, ObserverError, RunError, RunResult, Sample, run};
use crate::scenario::{Scenario, ScenarioError};

/// Why a study could not be made.
#[derive(Debug, Error)]
pub enum ConvergenceError {
    /// The layer list is unusable: fewer than three counts, a zero, or not strictly increasing.
    #[error("layer list {given:?}: {problem}")]
    Layers {
        /// The list as given.
        given: Vec<usize>,
        /// What is wrong with it.
        problem: String,
    },
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario has a `[measurement]` section, which cannot drive a convergence study.
    #[error(
        "the scenario's [measurement] section cannot drive a convergence study; remove it (the drive signals of [drive] are used)"
    )]
    Measurement,
    /// The scenario has `contact.mode = "rolling"`; a convergence study runs the continuous contact.
    #[error(
        "contact.mode = \"rolling\": a convergence study runs the continuous contact (the paper's); remove the key (default \"continuous\"), or compare rolling runs, one for each column.layers = N"
    )]
    Rolling,
    /// The run of one level failed.
    #[error("the run with N = {layers} layers failed: {source}")]
    Run {
        /// The level's layer count N.
        layers: usize,
        /// What failed.
        #[source]
        source: RunError,
    },
}

/// A scalar result of a run that the study follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Largest F_T/F_n [-].
    PeakForceCoefficient,
    /// Its time \[s\].
    PeakTime,
    /// F_T/F_n at the end of the run [-].
    FinalForceCoefficient,
    /// Σ E_i, all frictional heat \[J\].
    FrictionHeat,
    /// ∫ P_T dt, the tire contact's heat \[J\].
    ContactHeat,
    /// Viscous heat per unit height at the top interface, `∫P_{N−1} dt / Δh` [J/m].
    TopHeatDensity,
    /// Energy-budget residual relative to the energy exchanged [-].
    EnergyResidual,
}

/// Every metric, in report order.
pub const METRICS: [Metric; 7] = [
    Metric::PeakForceCoefficient,
    Metric::PeakTime,
    Metric::FinalForceCoefficient,
    Metric::FrictionHeat,
    Metric::ContactHeat,
    Metric::TopHeatDensity,
    Metric::EnergyResidual,
];

impl Metric {
    /// Name as in convergence.csv.
    pub fn name(self) -> &'static str {
        match self {
            Metric::PeakForceCoefficient => "peak_force_coefficient",
            Metric::PeakTime => "peak_time",
            Metric::FinalForceCoefficient => "final_force_coefficient",
            Metric::FrictionHeat => "friction_heat",
            Metric::ContactHeat => "contact_heat",
            Metric::TopHeatDensity => "top_heat_density",
            Metric::EnergyResidual => "energy_relative_residual",
        }
    }
    /// Unit.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::PeakTime => "s",
            Metric::FrictionHeat | Metric::ContactHeat => "J",
            Metric::TopHeatDensity => "J/m",
            _ => "-",
        }
    }
}

/// Viscous heat per unit height across the column at the end of a run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HeatProfile {
    /// Height of each interface's dissipation cell centre \[m\]: Δh/4 for the
    /// drum interface (its cell is the half layer Δh/2), jΔh above.
    pub height: Vec<f64>,
    /// `∫ P_j dt / δ_j` [J/m], δ_0 = Δh/2, δ_j = Δh (the contact heat, a
    /// surface source, is left out).
    pub density: Vec<f64>,
}

/// One level of the study.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Level {
    /// Layer count N.
    pub layers: usize,
    /// Values in [`METRICS`] order.
    pub values: Vec<f64>,
    /// The viscous heat per unit height across the column at the end of the run.
    pub profile: HeatProfile,
    /// Accepted solver steps.
    pub steps: u64,
    /// Wall time of the run \[s\].
    pub solve_wall_s: f64,
}

/// One metric across the levels.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct MetricStudy {
    /// The metric.
    pub metric: Metric,
    /// Its unit, e.g. `s`, `J` or `-`.
    pub unit: String,
    /// Value at each level of the sequence.
    pub values: Vec<f64>,
    /// Observed order of each consecutive triple (None: not a constant ratio,
    /// or a zero difference).
    pub orders: Vec<Option<f64>>,
    /// Order of the finest triple.
    pub order: Option<f64>,
    /// Richardson estimate of the N → ∞ value from the finest triple (only
    /// where the metric converges).
    pub richardson: Option<f64>,
    /// Value at the scenario's own N.
    pub own_value: f64,
    /// |own value − Richardson estimate|.
    pub own_error: Option<f64>,
    /// Whether every triple shrinks its difference (p > 0.5).
    pub converging: bool,
}

/// What [`study`] returns.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ConvergenceResult {
    /// The column formulation of the runs (`column.formulation`, [`Formulation`]).
    pub formulation: Formulation,
    /// The scenario's own layer count.
    pub own_layers: usize,
    /// The sequence, in increasing N.
    pub levels: Vec<Level>,
    /// The scenario's own N when it is not in the sequence.
    pub own_level: Option<Level>,
    /// Every metric across the levels, in [`METRICS`] order.
    pub metrics: Vec<MetricStudy>,
    /// Peak time and frictional heat both converge.
    pub converges: bool,
    /// One plain sentence saying whether and how the results converge.
    pub verdict: String,
}

/// Checks a layer list: at least three, each ≥ 1, strictly increasing.
pub(crate) fn check_layers(layers: &[usize]) -> Result<(), ConvergenceError> {
    let bad = |problem: &str| ConvergenceError::Layers {
        given: layers.to_vec(),
        problem: problem.to_string(),
    };
    if layers.len() < 3 {
        return Err(bad(
            "needs at least three layer counts (an order takes three levels), e.g. 9,18,36",
        ));
    }
    if layers.contains(&0) {
        return Err(bad("layer counts must be whole numbers >= 1"));
    }
    if layers.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad(
            "layer counts must be strictly increasing, e.g. 9,18,36,72,144",
        ));
    }
    Ok(())
}

/// Runs `scenario` at every N of `layers` (and at its own N if that is not
/// among them), in parallel, and evaluates the convergence of every metric.
pub fn study(
    scenario: &Scenario,
    source_name: &str,
    layers: &[usize],
) -> Result<ConvergenceResult, ConvergenceError> {
    check_layers(layers)?;
    if scenario.measurement.is_some() {
        return Err(ConvergenceError::Measurement);
    }
    if scenario.contact.mode == crate::model::ContactMode::Rolling {
        return Err(ConvergenceError::Rolling);
    }
    let own = scenario.column.layers;
    let mut all: Vec<usize> = layers.to_vec();
    if !all.contains(&own) {
        all.push(own);
    }
    let models = all
        .iter()
        .map(|&n| {
            let mut s = scenario.clone();
            s.column.layers = n;
            s.build(source_name).map(|m| (s, m))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut done: Vec<Level> = models
        .par_iter()
        .map(|(s, m)| run_level(s, m))
        .collect::<Result<_, _>>()?;
    let own_level = (done.len() > layers.len()).then(|| done.pop().expect("own level"));
    let own_values = own_level
        .as_ref()
        .or_else(|| done.iter().find(|l| l.layers == own))
        .expect("own N was run")
        .values
        .clone();
    let metrics: Vec<MetricStudy> = METRICS
        .iter()
        .enumerate()
        .map(|(k, &m)| {
            let values: Vec<f64> = done.iter().map(|l| l.values[k]).collect();
            analyse(m, layers, values, own_values[k])
        })
        .collect();
    let key = |m: Metric| metrics.iter().find(|s| s.metric == m).expect("metric");
    let (pt, heat) = (key(Metric::PeakTime), key(Metric::FrictionHeat));
    let converges = pt.converging && heat.converging;
    let formulation = scenario.column.formulation;
    Ok(ConvergenceResult {
        verdict: verdict(formulation, converges, pt, heat),
        formulation,
        own_layers: own,
        levels: done,
        own_level,
        metrics,
        converges,
    })
}

fn fmt_order(p: Option<f64>) -> String {
    p.map_or("undefined".to_string(), |p| format!("{p:.2}"))
}

fn verdict(f: Formulation, converges: bool, pt: &MetricStudy, heat: &MetricStudy) -> String {
    let orders = format!(
        "observed order of the peak time {}, of the frictional heat {}",
        fmt_order(pt.order),
        fmt_order(heat.order)
    );
    match (f, converges) {
        (Formulation::Paper, false) => format!(
            "The results do not converge as N grows ({orders}): with column.formulation = \"paper\" \
             the damping is per layer and the inertial number uses the layer mass, so the model \
             itself changes with N (docs/model.md §15). Use column.formulation = \"consistent\"."
        ),
        (_, false) => format!(
            "The results do not converge over these layer counts ({orders}); try finer levels."
        ),
        (_, true) => format!("The results converge as N grows ({orders})."),
    }
}

/// Orders, Richardson estimate and own error of one metric.
fn analyse(metric: Metric, layers: &[usize], values: Vec<f64>, own_value: f64) -> MetricStudy {
    let mut orders = Vec::new();
    let mut converging = true;
    let mut last = None;
    for k in 0..layers.len() - 2 {
        let (n0, n1, n2) = (layers[k] as f64, layers[k + 1] as f64, layers[k + 2] as f64);
        let r = n1 / n0;
        let (d1, d2) = (values[k] - values[k + 1], values[k + 1] - values[k + 2]);
        let scale = values[k..k + 3].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let flat = d1.abs() <= 1e-12 * scale && d2.abs() <= 1e-12 * scale;
        if ((n2 / n1) - r).abs() > 1e-9 * r {
            orders.push(None);
            continue;
        }
        let p = (d1 != 0.0 && d2 != 0.0).then(|| (d1.abs() / d2.abs()).ln() / r.ln());
        let p = if d2 == 0.0 && d1 != 0.0 {
            Some(f64::INFINITY)
        } else {
            p
        };
        if !flat && !p.is_some_and(|p| p > 0.5) {
            converging = false;
        }
        orders.push(p.filter(|p| p.is_finite()));
        last = Some((r, p, values[k + 1], values[k + 2], flat));
    }
    let (order, richardson) = match last {
        Some((_, _, _, c, true)) => (None, Some(c)),
        Some((r, Some(p), b, c, false)) if p.is_finite() && p > 0.0 => {
            (Some(p), Some(c + (c - b) / (r.powf(p) - 1.0)))
        }
        Some((_, p, ..)) => (p.filter(|p| p.is_finite()), None),
        None => (None, None),
    };
    // an estimate of the limit only where the sequence converges
    let richardson = richardson.filter(|_| converging);
    MetricStudy {
        metric,
        unit: metric.unit().to_string(),
        orders,
        order,
        richardson,
        own_value,
        own_error: richardson.map(|r| (own_value - r).abs()),
        converging,
        values,
    }
}

/// Collects what the metrics need from the samples of one run, without
/// keeping the time series.
#[derive(Default)]
struct Peaks {
    /// (t, F_T/F_n) of the last two samples.
    prev: [(f64, f64); 2],
    count: usize,
    /// Sample of largest |F_T/F_n| (the first of equal ones) with its
    /// neighbours before and after: the peak by magnitude with its sign,
    /// as the run's own (a braking run's peak is < 0).
    best: [(f64, f64); 3],
    need_next: bool,
    last_mu: f64,
    last_thickness: f64,
}

impl Observer for Peaks {
    fn on_sample(&mut self, _m: &Model, s: &Sample) -> Result<(), ObserverError> {
        let obs: &Observation = s.obs;
        self.push(s.t, obs.contact.force / obs.inputs.load);
        self.last_thickness = obs.inputs.column.layer_thickness;
        Ok(())
    }
}

impl Peaks {
    fn push(&mut self, t: f64, mu: f64) {
        let cur = (t, mu);
        if self.need_next {
            self.best[2] = cur;
            self.need_next = false;
        }
        if self.count == 0 || mu.abs() > self.best[1].1.abs() {
            let before = if self.count == 0 { cur } else { self.prev[1] };
            self.best = [before, cur, cur];
            self.need_next = true;
        }
        self.prev = [self.prev[1], cur];
        self.count += 1;
        self.last_mu = mu;
    }

    /// Peak time and value refined by the parabola through the sample of
    /// largest magnitude and its neighbours (the sample itself at an end of
    /// the run); a negative peak is refined as the minimum it is.
    fn refined(&self) -> (f64, f64) {
        let sign = if self.best[1].1 < 0.0 { -1.0 } else { 1.0 };
        let (t, y) = Self::vertex(self.best.map(|(t, y)| (t, sign * y)));
        (t, sign * y)
    }

    /// The maximum of the parabola through three samples of equal spacing,
    /// or the middle one where they are unequal or do not bend down.
    fn vertex([(t0, y0), (t1, y1), (t2, y2)]: [(f64, f64); 3]) -> (f64, f64) {
        let (ha, hb) = (t1 - t0, t2 - t1);
        let curv = (y2 - y1) / hb.max(f64::MIN_POSITIVE) - (y1 - y0) / ha.max(f64::MIN_POSITIVE);
        if ha <= 0.0 || hb <= 0.0 || (ha - hb).abs() > 1e-9 * ha || curv >= 0.0 {
            return (t1, y1);
        }
        // vertex of the parabola on equal spacing h
        let h = ha;
        let s = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
        let s = s.clamp(-1.0, 1.0);
        let y = y1 - 0.25 * (y0 - y2) * s;
        (t1 + s * h, y)
    }
}

fn run_level(s: &Scenario, model: &Model) -> Result<Level, ConvergenceError> {
    let mut peaks = Peaks::default();
    let res: RunResult =
        run(model, &s.run, &s.solver, &mut peaks).map_err(|source| ConvergenceError::Run {
            layers: model.layers(),
            source,
        })?;
    let (t_peak, mu_peak) = peaks.refined();
    let n = model.layers();
    let dh = peaks.last_thickness;
    let b = &res.budget;
    // viscous heat of each interface: E_i, less the contact heat at the top
    let mut w = res.heat_per_layer.clone();
    w[n - 1] -= b.contact_heat;
    let profile = HeatProfile {
        height: (0..n)
            .map(|j| if j == 0 { 0.25 * dh } else { j as f64 * dh })
            .collect(),
        density: (0..n)
            .map(|j| w[j] / if j == 0 { 0.5 * dh } else { dh })
            .collect(),
    };
    let top = if n == 1 {
        profile.density[0]
    } else {
        w[n - 1] / dh
    };
    Ok(Level {
        layers: n,
        values: vec![
            mu_peak,
            t_peak,
            peaks.last_mu,
            b.friction_heat,
            b.contact_heat,
            top,
            b.relative_residual,
        ],
        profile,
        steps: res.stats.steps,
        solve_wall_s: res.solve_wall_s,
    })
}

/// The study as CSV: one row per metric, the value at every level, then the
/// order, the Richardson estimate and the own N's error.
pub fn to_csv(r: &ConvergenceResult) -> String {
    let mut s = String::from("metric,unit");
    for l in &r.levels {
        s.push_str(&format!(",N={}", l.layers));
    }
    s.push_str(",observed_order,richardson_estimate,own_layers,own_value,own_error,converging\n");
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    for m in &r.metrics {
        s.push_str(&format!("{},{}", m.metric.name(), m.unit));
        for v in &m.values {
            s.push_str(&format!(",{v}"));
        }
        s.push_str(&format!(
            ",{},{},{},{},{},{}\n",
            opt(m.order),
            opt(m.richardson),
            r.own_layers,
            m.own_value,
            opt(m.own_error),
            m.converging
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_sequence_gives_order_one_and_its_limit() {
        // r(N) = 5 + 3/N: exactly first order, limit 5
        let layers = [9, 18, 36, 72];
        let v: Vec<f64> = layers.iter().map(|&n| 5.0 + 3.0 / n as f64).collect();
        let m = analyse(Metric::FrictionHeat, &layers, v, 5.0 + 3.0 / 9.0);
        assert!((m.order.unwrap() - 1.0).abs() < 1e-9, "{m:?}");
        assert!((m.richardson.unwrap() - 5.0).abs() < 1e-9);
        assert!((m.own_error.unwrap() - 3.0 / 9.0).abs() < 1e-9);
        assert!(m.converging);
    }

    /// A layer list that is not a doubling: the ratio r of each triple is
    /// its own (here 3 and 1.5), so r(N) = 5 + 3/N² gives p = 2 and the
    /// limit 5 exactly; a triple whose two ratios differ has no order
    /// (None), and the finest triple with one gives the order and the
    /// Richardson estimate.
    #[test]
    fn a_layer_list_that_is_not_a_doubling_has_its_own_ratio() {
        let second = |n: usize| 5.0 + 3.0 / (n * n) as f64;
        for layers in [vec![4, 12, 36], vec![8, 12, 18, 27]] {
            let v: Vec<f64> = layers.iter().map(|&n| second(n)).collect();
            let m = analyse(Metric::PeakTime, &layers, v, second(9));
            let two = |p: &Option<f64>| p.is_some_and(|p| (p - 2.0).abs() < 1e-9);
            assert!(
                m.orders.iter().all(two),
                "{layers:?}: observed orders {:?}, exact 2",
                m.orders
            );
            assert!(two(&m.order), "{layers:?}: {m:?}");
            assert!(
                (m.richardson.unwrap() - 5.0).abs() < 1e-9,
                "{layers:?}: {m:?}"
            );
            assert!((m.own_error.unwrap() - 3.0 / 81.0).abs() < 1e-9);
            assert!(m.converging);
        }
        // 9, 18, 36, 54: the last triple (ratios 2 and 1.5) has no order
        let layers = [9, 18, 36, 54];
        let first = |n: usize| 5.0 + 3.0 / n as f64;
        let v: Vec<f64> = layers.iter().map(|&n| first(n)).collect();
        let m = analyse(Metric::FrictionHeat, &layers, v, first(9));
        assert_eq!(m.orders.len(), 2);
        assert!((m.orders[0].unwrap() - 1.0).abs() < 1e-9, "{m:?}");
        assert_eq!(m.orders[1], None);
        assert!((m.order.unwrap() - 1.0).abs() < 1e-9, "{m:?}");
        assert!((m.richardson.unwrap() - 5.0).abs() < 1e-9, "{m:?}");
        // a first-order sequence over a tripling is order 1, not ln 9/ln 2
        let layers = [3, 9, 27];
        let v: Vec<f64> = layers.iter().map(|&n| first(n)).collect();
        let m = analyse(Metric::FrictionHeat, &layers, v, first(3));
        assert!((m.order.unwrap() - 1.0).abs() < 1e-9, "{m:?}");
        assert!((m.richardson.unwrap() - 5.0).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn diverging_sequence_is_not_converging() {
        let layers = [9, 18, 36];
        let m = analyse(Metric::PeakTime, &layers, vec![6.79, 3.05, 0.0], 6.79);
        assert!(!m.converging);
        assert!(m.order.unwrap() < 0.5);
    }

    #[test]
    fn bad_layer_lists_are_named() {
        for bad in [vec![9, 18], vec![9, 9, 18], vec![36, 18, 9], vec![0, 1, 2]] {
            let e = check_layers(&bad).unwrap_err().to_string();
            assert!(e.contains("layer"), "{e}");
        }
        assert!(check_layers(&[9, 18, 36]).is_ok());
    }

    /// A convergence study runs the continuous contact: a rolling scenario
    /// is refused by name before any run.
    #[test]
    fn a_rolling_scenario_is_refused_before_any_run() {
        let mut sc = Scenario::default();
        sc.contact.mode = crate::model::ContactMode::Rolling;
        let e = study(&sc, "s.toml", &[9, 18, 36]).unwrap_err();
        assert!(matches!(e, ConvergenceError::Rolling), "{e}");
        assert!(
            e.to_string().starts_with(
                "contact.mode = \"rolling\": a convergence study runs the continuous contact"
            ),
            "{e}"
        );
    }

    /// The peak is the sample of largest magnitude with its sign, refined as
    /// a minimum when negative: a braking run's μ = −0.3 + (t − 0.237)²
    /// peaks at −0.3, not at its value nearest zero; its mirror at +0.3.
    /// Of two samples of equal magnitude the first counts.
    #[test]
    fn parabola_refines_the_peak_of_largest_magnitude_with_its_sign() {
        for sign in [1.0, -1.0] {
            let mut p = Peaks::default();
            for k in 0..6 {
                let t = k as f64 * 0.1;
                p.push(t, sign * (0.3 - (t - 0.237f64).powi(2)));
            }
            let (t, y) = p.refined();
            assert!((t - 0.237).abs() < 1e-12, "sign {sign}: {t}");
            assert!((y - sign * 0.3).abs() < 1e-12, "sign {sign}: {y}");
        }
        let mut p = Peaks::default();
        for (t, mu) in [(0.0, 0.1), (0.1, -0.2), (0.2, 0.2), (0.3, 0.0)] {
            p.push(t, mu);
        }
        assert_eq!(p.best[1], (0.1, -0.2));
    }
}
