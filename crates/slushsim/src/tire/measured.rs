//! The MF 6.1 file of a plain Magic Formula fit of μ_x(S_x) at one load
//! (`measure fit`, `measure analyze`, the rolling run's `mu_bar.tir`;
//! docs/model.md §19): the pure longitudinal coefficients at the nominal
//! load, every other coefficient neutral and listed as such.
//!
//! The plain formula `μ = D sin(C atan(B x − E(B x − atan B x))) + S_v`,
//! `x = S + S_h`, is eq. 4.E9 divided by F_z at `dfz = 0`, so
//! `PCX1 = C`, `PDX1 = D`, `PEX1 = E`, `PKX1 = K_xκ/F_z = B·C·D`,
//! `PHX1 = S_h`, `PVX1 = S_v` (B_x of eq. 4.E16 is then B up to
//! ε/(C D F_z) ≈ 1e-9 relative).

use std::collections::BTreeMap;

use super::coefficients::{Coefficients, Mf61, Section};
use super::file::{Channel, Header, Ranges, Residual, TireFile};
use crate::measure::fit::{FitResult, FitWarning};

/// The reference scenario's dynamic radius \[m\] and drum speed [m/s]
/// (docs/model.md §11: 0.30 m, 48 km/h): a plain file's radius and speed
/// when its data do not give them.
pub const REFERENCE_RADIUS_SPEED: (f64, f64) = (0.30, 48.0 / 3.6);

/// Where a plain fit's file is nominal.
#[derive(Debug, Clone, PartialEq)]
pub struct PlainNominal {
    /// `FNOMIN`: the mean wheel load of the data \[N\].
    pub fnomin: f64,
    /// `UNLOADED_RADIUS`: the mean dynamic radius of the data \[m\] (the
    /// data have no other radius; it sets only the aligning moment's
    /// length, which is neutral here).
    pub unloaded_radius: f64,
    /// `LONGVL`: the mean drum speed of the data [m/s].
    pub longvl: f64,
    /// The slip range of the data [-].
    pub kappa_range: (f64, f64),
    /// Lines naming the source.
    pub source: Vec<String>,
}

impl PlainNominal {
    /// At load `fnomin` \[N\] over the slip range of `slip`, with the
    /// reference radius and speed ([`REFERENCE_RADIUS_SPEED`]), the source
    /// `source` and a line saying that radius and speed were not given.
    pub fn at_load(fnomin: f64, slip: &[f64], source: &str) -> Self {
        let (r, v) = REFERENCE_RADIUS_SPEED;
        PlainNominal {
            fnomin,
            unloaded_radius: r,
            longvl: v,
            kappa_range: slip_range(slip),
            source: vec![
                source.to_string(),
                format!(
                    "UNLOADED_RADIUS and LONGVL not given: the reference scenario's {r} m and {v:.4} m/s"
                ),
            ],
        }
    }
}

/// The (smallest, largest) finite slip of `slip`, (0, 0) without one.
pub(crate) fn slip_range(slip: &[f64]) -> (f64, f64) {
    let (lo, hi) = slip
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 0.0) }
}

/// The file of `fit` at `nominal`: fitted PCX1, PDX1, PEX1, PKX1 (and
/// PHX1, PVX1 with shifts); the fit's quality warnings (a poor fit,
/// structured residuals, a missed peak, E > 1) mark it `DO NOT USE AS IS`,
/// its other warnings are cautions.
pub(crate) fn plain_tire_file(fit: &FitResult, nominal: &PlainNominal) -> TireFile {
    let m = &fit.coefficients;
    let se = &fit.standard_errors;
    let mut tire = Mf61::neutral(nominal.fnomin, nominal.unloaded_radius, nominal.longvl);
    let c = &mut tire.coefficients;
    let k = m.b * m.c * m.d;
    let ke = k.abs() * ((se.b / m.b).powi(2) + (se.c / m.c).powi(2) + (se.d / m.d).powi(2)).sqrt();
    (c.PCX1, c.PDX1, c.PEX1, c.PKX1) = (m.c, m.d, m.e, k);
    let mut fitted = BTreeMap::from([
        ("PCX1".to_string(), Some(se.c)),
        ("PDX1".to_string(), Some(se.d)),
        ("PEX1".to_string(), Some(se.e)),
        ("PKX1".to_string(), Some(ke)),
    ]);
    if fit.shifts {
        (c.PHX1, c.PVX1) = (m.sh, m.sv);
        fitted.insert("PHX1".into(), Some(se.sh));
        fitted.insert("PVX1".into(), Some(se.sv));
    }
    let mut not_determined = BTreeMap::new();
    for i in Coefficients::INFO.iter().filter(|i| i.used) {
        if fitted.contains_key(i.name) {
            continue;
        }
        let why = match (i.section, i.name) {
            (Section::Longitudinal, "PHX1" | "PVX1") => "fitted without shifts",
            (Section::Longitudinal, "PEX4") => "one E for traction and braking",
            (Section::Longitudinal, n) if n.starts_with('P') && !n.starts_with("PP") => {
                "one load: no load dependence"
            }
            (_, n) if n.starts_with("PP") => "no pressure dependence",
            (Section::Longitudinal, _) => "no combined slip: alpha = 0",
            (Section::Lateral, _) => "no lateral force: alpha = 0",
            (Section::Aligning, _) => "no aligning moment: alpha = 0",
            _ => continue,
        };
        not_determined.insert(i.name.to_string(), why.to_string());
    }
    // the quality warnings make the file unusable; the others (a
    // coefficient not pinned down, a peak outside the data) are cautions
    let (poor, other): (Vec<_>, Vec<_>) = fit.warnings.iter().partition(|w| {
        !matches!(
            w,
            FitWarning::Undetermined { .. } | FitWarning::PeakOutsideData { .. }
        )
    });
    TireFile {
        tire,
        ranges: Ranges {
            kappa: nominal.kappa_range,
            alpha: (0.0, 0.0),
            fz: (nominal.fnomin, nominal.fnomin),
        },
        header: Header {
            source: nominal.source.clone(),
            fitted,
            not_determined,
            residuals: vec![Residual {
                channel: Channel::Fx,
                fz: nominal.fnomin,
                points: fit.points,
                rms: fit.rms * nominal.fnomin,
                rms_normalised: fit.rms,
            }],
            warnings: poor.iter().map(|w| w.to_string()).collect(),
            cautions: other.iter().map(|w| w.to_string()).collect(),
        },
    }
}
