//! The MF 6.1 fit (docs/model.md §19): the coefficients of the four groups
//! — pure longitudinal, pure lateral, aligning (the pneumatic trail) and
//! combined slip — fitted in that order to steady-state points
//! `(F_z, κ, α; F_x, F_y, M_z)`, each group with bounds on its coefficients
//! and on top of the groups before it ([`super::solve`]).
//!
//! Which points feed which group:
//!
//! | group | points | channel | coefficients |
//! |---|---|---|---|
//! | pure longitudinal | α = 0 | F_x | PCX1, PDX1, PDX2, PEX1–PEX4, PKX1–PKX3, PHX1, PHX2, PVX1, PVX2 |
//! | pure lateral | κ = 0 | F_y | PCY1, PDY1, PDY2, PEY1–PEY3, PKY1, PKY2, PKY4, PHY1, PHY2, PVY1, PVY2 |
//! | aligning | κ = 0 | M_z | QBZ1–QBZ3, QCZ1, QDZ1, QDZ2, QEZ1–QEZ4, QHZ1, QHZ2 |
//! | combined, F_x | κ ≠ 0, α ≠ 0 | F_x | RBX1, RBX2, RCX1, REX1, RHX1 |
//! | combined, F_y | κ ≠ 0, α ≠ 0 | F_y | RBY1–RBY3, RCY1, REY1, RHY1, RVY1, RVY2, RVY4–RVY6 |
//!
//! Before the fit, the terms the points cannot carry are left out: the load
//! terms with one load (the second-order ones, PEX3, PKX3, PKY4, QBZ3,
//! QEZ3, with two), the asymmetry terms (PEX4, PEY3, QEZ4) without slip
//! of both signs, a group without points. The residual M_zr (QBZ9, QBZ10,
//! QDZ6, QDZ7) and the moment arm of F_x (SSZ1, SSZ2) stay neutral: the
//! aligning moment is fitted from the pneumatic trail alone.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::coefficients::{DEFAULT_PRESSURE_PA, Mf61};
use super::error::TireFitError;
use super::file::{Channel, Header, Ranges, Residual, TireFile};
use super::point::TirePoint;
use super::solve::{GroupFit, GroupSpec, fit_group};
use crate::measure::fit::fit_magic_formula;

/// The operating data the fitted file is nominal at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitOptions {
    /// `FNOMIN` \[N\].
    pub fnomin: f64,
    /// `UNLOADED_RADIUS` \[m\].
    pub unloaded_radius: f64,
    /// `LONGVL` [m/s].
    pub longvl: f64,
    /// `NOMPRES` = `INFLPRES` \[Pa\] (default: 2.2e5, the paper's test).
    pub pressure: f64,
}

impl FitOptions {
    /// At load `fnomin` \[N\], radius \[m\] and speed [m/s], the default pressure.
    pub fn new(fnomin: f64, unloaded_radius: f64, longvl: f64) -> Self {
        FitOptions {
            fnomin,
            unloaded_radius,
            longvl,
            pressure: DEFAULT_PRESSURE_PA,
        }
    }
}

/// The fit: the tire, which coefficients were fitted, which left neutral
/// and why, the residuals and the warnings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mf61Fit {
    /// The fitted tire (unfitted coefficients neutral).
    pub tire: Mf61,
    /// Fitted coefficients with their standard errors.
    pub fitted: BTreeMap<String, f64>,
    /// Coefficients of the model left neutral, with why.
    pub not_determined: BTreeMap<String, String>,
    /// RMS of (file − data) per channel and load.
    pub residuals: Vec<Residual>,
    /// The points' range.
    pub ranges: Ranges,
    /// Why the fit should not be trusted (empty: no reason found).
    pub warnings: Vec<String>,
    /// Levenberg–Marquardt iterations, all groups and starts [-].
    pub iterations: usize,
}

impl Mf61Fit {
    /// The property file of this fit, its header naming `source`.
    pub fn tire_file(&self, source: Vec<String>) -> TireFile {
        TireFile {
            tire: self.tire.clone(),
            ranges: self.ranges,
            header: Header {
                source,
                fitted: self
                    .fitted
                    .iter()
                    .map(|(k, v)| (k.clone(), v.is_finite().then_some(*v)))
                    .collect(),
                not_determined: self.not_determined.clone(),
                residuals: self.residuals.clone(),
                warnings: self.warnings.clone(),
                cautions: Vec::new(),
            },
        }
    }
}

/// |κ| or |α| at most this is zero slip.
const ZERO: f64 = 1e-12;

/// The distinct loads of `pts` (relative spacing 1e-6), ascending.
fn loads(pts: &[&TirePoint]) -> Vec<f64> {
    let mut v: Vec<f64> = pts.iter().map(|p| p.fz).collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-6 * b.abs());
    v
}

fn both_signs(x: impl Iterator<Item = f64>) -> bool {
    let (mut neg, mut pos) = (false, false);
    for v in x {
        neg |= v < -ZERO;
        pos |= v > ZERO;
    }
    neg && pos
}

/// The coefficient list of a group after the structural rules: `all` less
/// `load1` with one load, less `load2` with two, less `asym` without both
/// signs of the slip.
fn candidates(
    all: &[(&'static str, f64, f64)],
    n_loads: usize,
    load1: &[&str],
    load2: &[&str],
    asym: &[&str],
    signs: bool,
    why: &mut BTreeMap<String, String>,
) -> Vec<(&'static str, f64, f64)> {
    let mut out = Vec::new();
    for p in all {
        let reason = if n_loads < 2 && load1.contains(&p.0) {
            Some("one load: no load dependence")
        } else if n_loads < 3 && load2.contains(&p.0) {
            Some("fewer than three loads: no second-order load term")
        } else if !signs && asym.contains(&p.0) {
            Some("slip of one sign only: no asymmetry")
        } else {
            None
        };
        match reason {
            Some(r) => {
                why.insert(p.0.into(), r.into());
            }
            None => out.push(*p),
        }
    }
    out
}

/// The start values of `params` from a map (missing: the midpoint of
/// zero clipped into the bounds).
fn start_of(params: &[(&'static str, f64, f64)], values: &BTreeMap<&str, f64>) -> Vec<f64> {
    params
        .iter()
        .map(|(n, lo, hi)| values.get(n).copied().unwrap_or(0.0).clamp(*lo, *hi))
        .collect()
}

/// The plain Magic Formula (B, C, D, E, S_h, S_v) of `(x, y)`, with the
/// shifts, else without, else none.
fn plain(x: &[f64], y: &[f64]) -> Option<[f64; 6]> {
    fit_magic_formula(x, y, true)
        .or_else(|_| fit_magic_formula(x, y, false))
        .ok()
        .map(|f| f.coefficients.params())
}

/// The points of the load nearest `fz0` among `pts`.
fn nearest_load<'a>(pts: &[&'a TirePoint], fz0: f64) -> Vec<&'a TirePoint> {
    let Some(best) = pts
        .iter()
        .map(|p| p.fz)
        .min_by(|a, b| (a - fz0).abs().total_cmp(&(b - fz0).abs()))
    else {
        return Vec::new();
    };
    pts.iter()
        .copied()
        .filter(|p| (p.fz - best).abs() <= 1e-6 * best)
        .collect()
}

/// The least-squares polynomial of degree `deg` (≤ 2) through `(x, y)`:
/// three coefficients from the constant up, those above `deg` zero (and
/// those above the number of points less one).
fn polyfit(x: &[f64], y: &[f64], deg: usize) -> Vec<f64> {
    let m = (deg + 1).min(x.len()).max(1);
    let mut a = vec![0.0; m * m];
    let mut b = vec![0.0; m];
    for (&xi, &yi) in x.iter().zip(y) {
        let pw: Vec<f64> = (0..m).map(|k| xi.powi(k as i32)).collect();
        for i in 0..m {
            b[i] += pw[i] * yi;
            for j in 0..m {
                a[i * m + j] += pw[i] * pw[j];
            }
        }
    }
    let mut out = crate::lsq::inverse(&a, m)
        .map(|inv| {
            (0..m)
                .map(|i| (0..m).map(|j| inv[i * m + j] * b[j]).sum())
                .collect()
        })
        .unwrap_or_else(|| vec![y.iter().sum::<f64>() / y.len().max(1) as f64]);
    out.resize(3, 0.0);
    out
}

/// The plain fit `[B, C, D, E, S_h, S_v]` of each load of `pts` (with at
/// least 8 points) in `(x(p), y(p))`, with the load's dfz.
fn per_load(
    pts: &[&TirePoint],
    fz0: f64,
    x: impl Fn(&TirePoint) -> f64,
    y: impl Fn(&TirePoint) -> f64,
) -> Vec<(f64, f64, [f64; 6])> {
    let mut out = Vec::new();
    for fz in loads(pts) {
        let at: Vec<&TirePoint> = pts
            .iter()
            .copied()
            .filter(|p| (p.fz - fz).abs() <= 1e-6 * fz)
            .collect();
        if at.len() < 8 {
            continue;
        }
        let xs: Vec<f64> = at.iter().map(|p| x(p)).collect();
        let ys: Vec<f64> = at.iter().map(|p| y(p)).collect();
        if let Some(c) = plain(&xs, &ys) {
            out.push((fz, fz / fz0 - 1.0, c));
        }
    }
    out
}

/// `(a, b, c)` of `k(d) ≈ (a + b d)·exp(c d)` (eq. 4.E15's load curve) by a
/// scan of c over [−3, 3] with a and b by linear least squares; `c` = 0
/// when `with_c` is false.
fn exp_linear(d: &[f64], k: &[f64], with_c: bool) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    let n = if with_c { 1200 } else { 0 };
    for i in 0..=n {
        let c = if with_c {
            -3.0 + 6.0 * i as f64 / n as f64
        } else {
            0.0
        };
        let y: Vec<f64> = d.iter().zip(k).map(|(d, k)| k / (c * d).exp()).collect();
        let p = polyfit(d, &y, 1);
        let ss: f64 = d
            .iter()
            .zip(k)
            .map(|(d, k)| ((p[0] + p[1] * d) * (c * d).exp() - k).powi(2))
            .sum();
        if ss < best.0 {
            best = (ss, p[0], p[1], c);
        }
    }
    (best.1, best.2, best.3)
}

/// `(PKY1, PKY2, PKY4)` of `K(F_z) ≈ PKY1 F_z0 sin(PKY4 atan(F_z/(PKY2 F_z0)))`
/// (eq. 4.E25) by a scan of PKY2 and PKY4 with PKY1 by least squares.
fn kya_curve(fz: &[f64], k: &[f64], fz0: f64, with2: bool, with4: bool) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 1.0, 2.0);
    let n2 = if with2 { 120 } else { 0 };
    let n4 = if with4 { 60 } else { 0 };
    for i in 0..=n2 {
        let p2 = if with2 {
            0.1 * 100f64.powf(i as f64 / n2 as f64)
        } else {
            1.0
        };
        for j in 0..=n4 {
            let p4 = if with4 {
                0.6 + 3.0 * j as f64 / n4 as f64
            } else {
                2.0
            };
            let s: Vec<f64> = fz
                .iter()
                .map(|f| fz0 * (p4 * (f / (p2 * fz0)).atan()).sin())
                .collect();
            let ss2: f64 = s.iter().map(|v| v * v).sum();
            if ss2 == 0.0 {
                continue;
            }
            let p1 = s.iter().zip(k).map(|(a, b)| a * b).sum::<f64>() / ss2;
            let ss: f64 = s.iter().zip(k).map(|(a, b)| (p1 * a - b).powi(2)).sum();
            if ss < best.0 {
                best = (ss, p1, p2, p4);
            }
        }
    }
    (best.1, best.2, best.3)
}

fn active(params: &[(&'static str, f64, f64)], name: &str) -> bool {
    params.iter().any(|p| p.0 == name)
}

const LONG: [(&str, f64, f64); 14] = [
    ("PCX1", 0.5, 4.0),
    ("PDX1", 1e-3, 5.0),
    ("PDX2", -5.0, 5.0),
    ("PEX1", -20.0, 1.0),
    ("PEX2", -20.0, 20.0),
    ("PEX3", -20.0, 20.0),
    ("PEX4", -1.0, 1.0),
    ("PKX1", 1e-3, 1000.0),
    ("PKX2", -1000.0, 1000.0),
    ("PKX3", -10.0, 10.0),
    ("PHX1", -0.5, 0.5),
    ("PHX2", -0.5, 0.5),
    ("PVX1", -1.0, 1.0),
    ("PVX2", -1.0, 1.0),
];
const LONG_CORE: &[&str] = &["PCX1", "PDX1", "PKX1"];

const LAT: [(&str, f64, f64); 13] = [
    ("PCY1", 0.5, 4.0),
    ("PDY1", 1e-3, 5.0),
    ("PDY2", -5.0, 5.0),
    ("PEY1", -20.0, 1.0),
    ("PEY2", -20.0, 20.0),
    ("PEY3", -1.0, 1.0),
    ("PKY1", -1000.0, -1e-3),
    ("PKY2", 0.05, 20.0),
    ("PKY4", 0.5, 4.0),
    ("PHY1", -0.5, 0.5),
    ("PHY2", -0.5, 0.5),
    ("PVY1", -1.0, 1.0),
    ("PVY2", -1.0, 1.0),
];
const LAT_CORE: &[&str] = &["PCY1", "PDY1", "PKY1"];

const ALIGN: [(&str, f64, f64); 11] = [
    ("QBZ1", 0.0, 100.0),
    ("QBZ2", -100.0, 100.0),
    ("QBZ3", -100.0, 100.0),
    ("QCZ1", 0.1, 4.0),
    ("QDZ1", 0.0, 2.0),
    ("QDZ2", -2.0, 2.0),
    ("QEZ1", -50.0, 1.0),
    ("QEZ2", -50.0, 50.0),
    ("QEZ3", -50.0, 50.0),
    ("QEZ4", -1.0, 1.0),
    ("QHZ1", -0.5, 0.5),
];
// QHZ2 is appended when there are several loads (ALIGN holds 11 of 12).
const QHZ2: (&str, f64, f64) = ("QHZ2", -0.5, 0.5);
const ALIGN_CORE: &[&str] = &["QBZ1", "QCZ1", "QDZ1"];

const COMB_X: [(&str, f64, f64); 5] = [
    ("RBX1", 0.0, 200.0),
    ("RBX2", 0.0, 200.0),
    ("RCX1", 0.1, 4.0),
    ("REX1", -50.0, 1.0),
    ("RHX1", -0.5, 0.5),
];
const COMB_X_CORE: &[&str] = &["RBX1", "RCX1"];

const COMB_Y: [(&str, f64, f64); 11] = [
    ("RBY1", 0.0, 200.0),
    ("RBY2", 0.0, 200.0),
    ("RBY3", -1.0, 1.0),
    ("RCY1", 0.1, 4.0),
    ("REY1", -50.0, 1.0),
    ("RHY1", -0.5, 0.5),
    ("RVY1", -5.0, 5.0),
    ("RVY2", -5.0, 5.0),
    ("RVY4", 0.0, 500.0),
    ("RVY5", 0.0, 5.0),
    ("RVY6", -200.0, 200.0),
];
const COMB_Y_CORE: &[&str] = &["RBY1", "RCY1"];

/// Fits the MF 6.1 coefficients to `points` (see the module doc). Refuses
/// an empty list, a point with a load ≤ 0, a slip angle beyond ±60° or a
/// non-finite value, and a list without the pure longitudinal points
/// (α = 0, F_x) that every file needs.
pub fn fit_mf61(points: &[TirePoint], o: &FitOptions) -> Result<Mf61Fit, TireFitError> {
    check(points, o)?;
    let mut tire = Mf61 {
        nompres: o.pressure,
        inflpres: o.pressure,
        ..Mf61::neutral(o.fnomin, o.unloaded_radius, o.longvl)
    };
    let mut acc = Outcome::default();
    fit_longitudinal(&mut tire, points, o, &mut acc)?;
    let lat_ok = fit_lateral(&mut tire, points, o, &mut acc);
    fit_aligning(&mut tire, points, o, lat_ok, &mut acc);
    fit_combined_x(&mut tire, points, &mut acc);
    fit_combined_y(&mut tire, points, lat_ok, &mut acc);
    Ok(acc.finish(tire, points))
}

/// The refusals of [`fit_mf61`] that need no fit.
fn check(points: &[TirePoint], o: &FitOptions) -> Result<(), TireFitError> {
    if points.is_empty() {
        return Err(TireFitError::NoPoints);
    }
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !ok(o.fnomin) {
        return Err(TireFitError::Fnomin(o.fnomin));
    }
    if !ok(o.unloaded_radius) {
        return Err(TireFitError::Radius(o.unloaded_radius));
    }
    if !ok(o.longvl) {
        return Err(TireFitError::Speed(o.longvl));
    }
    for (index, p) in points.iter().enumerate() {
        super::check_condition(p.kappa, p.alpha, p.fz)
            .map_err(|source| TireFitError::Point { index, source })?;
        for (what, v) in [("F_x", p.fx), ("F_y", p.fy), ("M_z", p.mz)] {
            if let Some(v) = v
                && !v.is_finite()
            {
                return Err(TireFitError::Point {
                    index,
                    source: super::ConditionError::Bad {
                        what,
                        value: v,
                        valid: "a finite force or moment",
                    },
                });
            }
        }
    }
    Ok(())
}

/// What the groups' fits give, gathered group by group.
#[derive(Default)]
struct Outcome {
    fitted: BTreeMap<String, f64>,
    why: BTreeMap<String, String>,
    warnings: Vec<String>,
    iterations: usize,
}

impl Outcome {
    fn absorb(&mut self, g: GroupFit) {
        self.fitted.extend(g.fitted);
        self.why.extend(g.not_determined);
        self.warnings.extend(g.warnings);
        self.iterations += g.iterations;
    }

    /// Every coefficient of a group without points, left neutral for `reason`.
    fn group_why(&mut self, names: &[(&str, f64, f64)], reason: &str) {
        for p in names {
            self.why.insert(p.0.into(), reason.into());
        }
    }

    /// The fit of `tire` to `points`: residuals, ranges, and the
    /// coefficients never fitted.
    fn finish(mut self, tire: Mf61, points: &[TirePoint]) -> Mf61Fit {
        for k in self.fitted.keys() {
            self.why.remove(k);
        }
        // the model's residual moment and moment arm are not fitted
        for n in ["QBZ9", "QBZ10", "QDZ6", "QDZ7", "SSZ1", "SSZ2"] {
            self.why
                .entry(n.into())
                .or_insert_with(|| "M_z is fitted from the pneumatic trail alone".into());
        }
        let residuals = residuals(&tire, points);
        let range = |f: &dyn Fn(&TirePoint) -> f64| {
            points
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                })
        };
        let ranges = Ranges {
            kappa: range(&|p| p.kappa),
            alpha: range(&|p| p.alpha),
            fz: range(&|p| p.fz),
        };
        Mf61Fit {
            tire,
            fitted: self.fitted,
            not_determined: self.why,
            residuals,
            ranges,
            warnings: self.warnings,
            iterations: self.iterations,
        }
    }
}

/// The indices of the points for which `f` holds.
fn indices(points: &[TirePoint], f: impl Fn(&TirePoint) -> bool) -> Vec<usize> {
    (0..points.len()).filter(|&i| f(&points[i])).collect()
}

/// The points of the indices `ix`.
fn select<'a>(points: &'a [TirePoint], ix: &[usize]) -> Vec<&'a TirePoint> {
    ix.iter().map(|&i| &points[i]).collect()
}

/// The largest |y|, at least 0.05 (a start's peak).
fn peak_of(y: &[f64]) -> f64 {
    y.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(0.05)
}

/// The pure longitudinal group (α = 0, F_x), which every file needs.
fn fit_longitudinal(
    tire: &mut Mf61,
    points: &[TirePoint],
    o: &FitOptions,
    acc: &mut Outcome,
) -> Result<(), TireFitError> {
    let long_ix = indices(points, |p| p.alpha.abs() <= ZERO && p.fx.is_some());
    let need = 6;
    if long_ix.len() < need {
        return Err(TireFitError::TooFewLongitudinal {
            need,
            got: long_ix.len(),
        });
    }
    let pts = select(points, &long_ix);
    let params = candidates(
        &LONG,
        loads(&pts).len(),
        &["PDX2", "PEX2", "PEX3", "PKX2", "PKX3", "PHX2", "PVX2"],
        &["PEX3", "PKX3"],
        &["PEX4"],
        both_signs(pts.iter().map(|p| p.kappa)),
        &mut acc.why,
    );
    let starts = longitudinal_starts(&pts, &params, o.fnomin);
    let g = fit_group(
        tire,
        GroupSpec {
            name: "pure longitudinal",
            channel: Channel::Fx,
            params,
            core: LONG_CORE,
            starts,
            members: long_ix,
            points,
        },
    );
    acc.absorb(g);
    Ok(())
}

/// The starts of the pure longitudinal group: from the plain fits of each
/// load (C at the nominal load, the load curves of D, E, K/F_z and the
/// shifts through their values), then two generic ones.
fn longitudinal_starts(
    pts: &[&TirePoint],
    params: &[(&'static str, f64, f64)],
    fnomin: f64,
) -> Vec<Vec<f64>> {
    let fx = |p: &TirePoint| p.fx.expect("selected") / p.fz;
    let mut starts = Vec::new();
    let pl = per_load(pts, fnomin, |p| p.kappa, fx);
    if !pl.is_empty() {
        let d: Vec<f64> = pl.iter().map(|q| q.1).collect();
        let col = |k: usize| -> Vec<f64> { pl.iter().map(|q| q.2[k]).collect() };
        let deg =
            |a: &str, b: &str| usize::from(active(params, a)) + usize::from(active(params, b));
        let nominal = pl
            .iter()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .expect("not empty");
        let dd = polyfit(&d, &col(2), deg("PDX2", ""));
        let ee = polyfit(
            &d,
            &col(3).iter().map(|e| e.min(0.99)).collect::<Vec<_>>(),
            deg("PEX2", "PEX3"),
        );
        let sh = polyfit(&d, &col(4), deg("PHX2", ""));
        let sv = polyfit(&d, &col(5), deg("PVX2", ""));
        let k: Vec<f64> = pl.iter().map(|q| q.2[0] * q.2[1] * q.2[2]).collect();
        let (k1, k2, k3) = if active(params, "PKX2") {
            exp_linear(&d, &k, active(params, "PKX3"))
        } else {
            (k.iter().sum::<f64>() / k.len() as f64, 0.0, 0.0)
        };
        let m = BTreeMap::from([
            ("PCX1", nominal.2[1]),
            ("PDX1", dd[0]),
            ("PDX2", dd[1]),
            ("PEX1", ee[0]),
            ("PEX2", ee[1]),
            ("PEX3", ee[2]),
            ("PKX1", k1),
            ("PKX2", k2),
            ("PKX3", k3),
            ("PHX1", sh[0]),
            ("PHX2", sh[1]),
            ("PVX1", sv[0]),
            ("PVX2", sv[1]),
        ]);
        starts.push(start_of(params, &m));
    }
    let y: Vec<f64> = nearest_load(pts, fnomin).iter().map(|p| fx(p)).collect();
    let peak = peak_of(&y);
    for (c, e) in [(1.6, 0.0), (1.3, -1.0)] {
        let m = BTreeMap::from([
            ("PCX1", c),
            ("PDX1", peak),
            ("PEX1", e),
            ("PKX1", 20.0 * peak),
        ]);
        starts.push(start_of(params, &m));
    }
    starts
}

/// The pure lateral group (κ = 0, F_y), if there are at least 6 points
/// with α ≠ 0; returns whether there were (the aligning and the combined
/// F_y groups build on it).
fn fit_lateral(tire: &mut Mf61, points: &[TirePoint], o: &FitOptions, acc: &mut Outcome) -> bool {
    let lat_ix = indices(points, |p| p.kappa.abs() <= ZERO && p.fy.is_some());
    let lat_pts = select(points, &lat_ix);
    let lat_ok = lat_pts.iter().filter(|p| p.alpha.abs() > ZERO).count() >= 6;
    if !lat_ok {
        acc.group_why(&LAT, "no pure lateral points (kappa = 0, alpha != 0, F_y)");
        return false;
    }
    let params = candidates(
        &LAT,
        loads(&lat_pts).len(),
        &["PDY2", "PEY2", "PKY2", "PKY4", "PHY2", "PVY2"],
        &["PKY4"],
        &["PEY3"],
        both_signs(lat_pts.iter().map(|p| p.alpha)),
        &mut acc.why,
    );
    let starts = lateral_starts(&lat_pts, &params, o.fnomin);
    let g = fit_group(
        tire,
        GroupSpec {
            name: "pure lateral",
            channel: Channel::Fy,
            params,
            core: LAT_CORE,
            starts,
            members: lat_ix,
            points,
        },
    );
    acc.absorb(g);
    true
}

/// The starts of the pure lateral group: the plain fit of −F_y/F_z over
/// α* = tan α at each load (it gives B' = −B_y > 0 and S_v' = −S_Vy/F_z),
/// then a generic one.
fn lateral_starts(
    pts: &[&TirePoint],
    params: &[(&'static str, f64, f64)],
    fnomin: f64,
) -> Vec<Vec<f64>> {
    let fy = |p: &TirePoint| -p.fy.expect("selected") / p.fz;
    let mut starts = Vec::new();
    let pl = per_load(pts, fnomin, |p| p.alpha.tan(), fy);
    if !pl.is_empty() {
        let d: Vec<f64> = pl.iter().map(|q| q.1).collect();
        let col = |k: usize| -> Vec<f64> { pl.iter().map(|q| q.2[k]).collect() };
        let deg = |a: &str| usize::from(active(params, a));
        let nominal = pl
            .iter()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .expect("not empty");
        let dd = polyfit(&d, &col(2), deg("PDY2"));
        let ee = polyfit(
            &d,
            &col(3).iter().map(|e| e.min(0.99)).collect::<Vec<_>>(),
            deg("PEY2"),
        );
        let sh = polyfit(&d, &col(4), deg("PHY2"));
        let sv = polyfit(&d, &col(5), deg("PVY2"));
        let fz: Vec<f64> = pl.iter().map(|q| q.0).collect();
        let k: Vec<f64> = pl.iter().map(|q| -q.2[0] * q.2[1] * q.2[2] * q.0).collect();
        let (k1, k2, k4) = kya_curve(
            &fz,
            &k,
            fnomin,
            active(params, "PKY2"),
            active(params, "PKY4"),
        );
        let m = BTreeMap::from([
            ("PCY1", nominal.2[1]),
            ("PDY1", dd[0]),
            ("PDY2", dd[1]),
            ("PEY1", ee[0]),
            ("PEY2", ee[1]),
            ("PKY1", k1),
            ("PKY2", k2),
            ("PKY4", k4),
            ("PHY1", sh[0]),
            ("PHY2", sh[1]),
            ("PVY1", -sv[0]),
            ("PVY2", -sv[1]),
        ]);
        starts.push(start_of(params, &m));
    }
    let y: Vec<f64> = nearest_load(pts, fnomin).iter().map(|p| fy(p)).collect();
    let peak = peak_of(&y);
    let m = BTreeMap::from([
        ("PCY1", 1.3),
        ("PDY1", peak),
        ("PKY1", -15.0 * peak),
        ("PKY2", 1.0),
        ("PKY4", 2.0),
    ]);
    starts.push(start_of(params, &m));
    starts
}

/// The aligning group (κ = 0, M_z: the pneumatic trail), on top of the
/// pure lateral group.
fn fit_aligning(
    tire: &mut Mf61,
    points: &[TirePoint],
    o: &FitOptions,
    lat_ok: bool,
    acc: &mut Outcome,
) {
    let mut all = ALIGN.to_vec();
    all.push(QHZ2);
    let mz_ix = indices(points, |p| p.kappa.abs() <= ZERO && p.mz.is_some());
    let mz_pts = select(points, &mz_ix);
    if !(lat_ok && mz_pts.iter().filter(|p| p.alpha.abs() > ZERO).count() >= 6) {
        acc.group_why(
            &all,
            "no pure-slip aligning points (kappa = 0, alpha != 0, M_z, with F_y)",
        );
        return;
    }
    let params = candidates(
        &all,
        loads(&mz_pts).len(),
        &["QBZ2", "QBZ3", "QDZ2", "QEZ2", "QEZ3", "QHZ2"],
        &["QBZ3", "QEZ3"],
        &["QEZ4"],
        both_signs(mz_pts.iter().map(|p| p.alpha)),
        &mut acc.why,
    );
    // the trail at the smallest slip angle of the nominal load: t ≈ −M_z/F_y
    let t0 = nearest_load(&mz_pts, o.fnomin)
        .iter()
        .filter(|p| p.alpha.abs() > ZERO)
        .min_by(|a, b| a.alpha.abs().total_cmp(&b.alpha.abs()))
        .map(|p| {
            let fy = tire.forces_unchecked(p.kappa, p.alpha, p.fz).fy;
            -p.mz.expect("selected") / fy
        })
        .filter(|t| t.is_finite() && *t > 0.0)
        .unwrap_or(0.03);
    let mut starts = Vec::new();
    for (b, c, e) in [(10.0, 1.4, 0.0), (5.0, 1.2, -1.0), (20.0, 1.6, -2.0)] {
        let m = BTreeMap::from([
            ("QBZ1", b),
            ("QCZ1", c),
            ("QDZ1", t0 / o.unloaded_radius),
            ("QEZ1", e),
        ]);
        starts.push(start_of(&params, &m));
    }
    let g = fit_group(
        tire,
        GroupSpec {
            name: "aligning",
            channel: Channel::Mz,
            params,
            core: ALIGN_CORE,
            starts,
            members: mz_ix,
            points,
        },
    );
    acc.absorb(g);
}

/// Whether `p` is a point of combined slip (κ ≠ 0 and α ≠ 0).
fn combined(p: &TirePoint) -> bool {
    p.kappa.abs() > ZERO && p.alpha.abs() > ZERO
}

/// The combined-slip weight of F_x (κ ≠ 0, α ≠ 0, F_x), on top of the
/// pure longitudinal group.
fn fit_combined_x(tire: &mut Mf61, points: &[TirePoint], acc: &mut Outcome) {
    let cx_ix = indices(points, |p| combined(p) && p.fx.is_some());
    if cx_ix.len() < 6 {
        acc.group_why(
            &COMB_X,
            "no combined-slip points (kappa != 0 and alpha != 0, F_x)",
        );
        return;
    }
    let mut starts = Vec::new();
    for b in [5.0, 12.0, 30.0] {
        let m = BTreeMap::from([("RBX1", b), ("RBX2", 5.0), ("RCX1", 1.0)]);
        starts.push(start_of(&COMB_X, &m));
    }
    let g = fit_group(
        tire,
        GroupSpec {
            name: "combined slip, F_x",
            channel: Channel::Fx,
            params: COMB_X.to_vec(),
            core: COMB_X_CORE,
            starts,
            members: cx_ix,
            points,
        },
    );
    acc.absorb(g);
}

/// The combined-slip weight and κ-induced side force of F_y (κ ≠ 0,
/// α ≠ 0, F_y), on top of the pure lateral group.
fn fit_combined_y(tire: &mut Mf61, points: &[TirePoint], lat_ok: bool, acc: &mut Outcome) {
    let cy_ix = indices(points, |p| combined(p) && p.fy.is_some());
    if !(lat_ok && cy_ix.len() >= 6) {
        acc.group_why(
            &COMB_Y,
            "no combined-slip points (kappa != 0 and alpha != 0, F_y)",
        );
        return;
    }
    let pts = select(points, &cy_ix);
    let params = candidates(
        &COMB_Y,
        loads(&pts).len(),
        &["RVY2"],
        &[],
        &[],
        true,
        &mut acc.why,
    );
    let mut starts = Vec::new();
    for (b, v6) in [(5.0, 5.0), (12.0, -5.0), (12.0, 5.0)] {
        let m = BTreeMap::from([
            ("RBY1", b),
            ("RBY2", 2.0),
            ("RCY1", 1.0),
            ("RVY1", 0.02),
            ("RVY4", 10.0),
            ("RVY5", 1.0),
            ("RVY6", v6),
        ]);
        starts.push(start_of(&params, &m));
    }
    let g = fit_group(
        tire,
        GroupSpec {
            name: "combined slip, F_y",
            channel: Channel::Fy,
            params,
            core: COMB_Y_CORE,
            starts,
            members: cy_ix,
            points,
        },
    );
    acc.absorb(g);
}

/// RMS of (file − data) per channel and load, loads ascending.
pub fn residuals(tire: &Mf61, points: &[TirePoint]) -> Vec<Residual> {
    let all: Vec<&TirePoint> = points.iter().collect();
    let mut out = Vec::new();
    for ch in [Channel::Fx, Channel::Fy, Channel::Mz] {
        let with: Vec<&TirePoint> = all
            .iter()
            .copied()
            .filter(|p| match ch {
                Channel::Fx => p.fx.is_some(),
                Channel::Fy => p.fy.is_some(),
                Channel::Mz => p.mz.is_some(),
            })
            .collect();
        for fz in loads(&with) {
            let (mut ss, mut n) = (0.0, 0);
            for p in with.iter().filter(|p| (p.fz - fz).abs() <= 1e-6 * fz) {
                let f = tire.forces_unchecked(p.kappa, p.alpha, p.fz);
                let (m, d) = match ch {
                    Channel::Fx => (f.fx, p.fx),
                    Channel::Fy => (f.fy, p.fy),
                    Channel::Mz => (f.mz, p.mz),
                };
                ss += (m - d.expect("filtered")).powi(2);
                n += 1;
            }
            let rms = (ss / n as f64).sqrt();
            let scale = if ch == Channel::Mz {
                fz * tire.unloaded_radius
            } else {
                fz
            };
            out.push(Residual {
                channel: ch,
                fz,
                points: n,
                rms,
                rms_normalised: rms / scale,
            });
        }
    }
    out
}
