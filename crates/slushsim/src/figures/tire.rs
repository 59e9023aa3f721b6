//! Figures of the virtual tire test (docs/model.md §19): the model's points
//! with the fitted MF 6.1 curves over them — F_x(κ) at α = 0 per load,
//! F_y(α) and M_z(α) at κ = 0 per load, F_x against F_y at combined slip
//! (the friction ellipse) at the nominal load — and, with a tire file to
//! compare, its curves as thin lines beside them.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    COLORS, DrawResult, H, Line, W, axes, draw_legend, draw_lines, encode_png, err, range,
};
use crate::tire::Mf61;
use crate::tiretest::{ConditionResult, Sweep, TireTestResult};

/// Which figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Fx,
    Fy,
    Mz,
    Ellipse,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Fx => "tire_fx_kappa",
            Kind::Fy => "tire_fy_alpha",
            Kind::Mz => "tire_mz_alpha",
            Kind::Ellipse => "tire_friction_ellipse",
        }
    }
    fn caption(self) -> &'static str {
        match self {
            Kind::Fx => {
                "Longitudinal force F_x(κ) at α = 0 per load: the model's points, the MF 6.1 curves"
            }
            Kind::Fy => {
                "Lateral force F_y(α) at κ = 0 per load: the model's points, the MF 6.1 curves"
            }
            Kind::Mz => {
                "Aligning moment M_z(α) at κ = 0 per load: the model's points, the MF 6.1 curves"
            }
            Kind::Ellipse => "F_x against F_y at combined slip (κ sweeps at fixed α), nominal load",
        }
    }
}

/// A set of points drawn as dots.
struct Dots {
    points: Vec<(f64, f64)>,
    color: RGBColor,
}

/// `n` values from `lo` to `hi`.
fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// The distinct load factors of the conditions, ascending.
fn loads(r: &TireTestResult) -> Vec<f64> {
    let mut v: Vec<f64> = r
        .conditions
        .iter()
        .map(|c| c.condition.load_factor)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn of(r: &TireTestResult, sweep: Sweep, l: f64) -> Vec<&ConditionResult> {
    r.conditions
        .iter()
        .filter(|c| c.ok() && c.condition.sweep == sweep && c.condition.load_factor == l)
        .collect()
}

fn thin(mut l: Line) -> Line {
    l.width = 1;
    l
}

struct Panel {
    xl: &'static str,
    yl: &'static str,
    lines: Vec<Line>,
    dots: Vec<Dots>,
    /// Equal scales (the ellipse).
    equal: bool,
}

/// A tire whose curves are drawn: its label, and whether thin (compared).
type Drawn<'a> = (String, &'a Mf61, bool);

/// A curve of a tire, thin for the compared one.
fn curve(label: String, x: &[f64], y: Vec<f64>, k: usize, thin: bool) -> Line {
    let l = Line::new(label, x, &y, k);
    if thin { self::thin(l) } else { l }
}

/// The lines and dots of figure `kind`.
fn panel(kind: Kind, r: &TireTestResult, compare: Option<(&str, &Mf61)>) -> Panel {
    let fit = r.fit.as_ref().map(|f| &f.tire);
    let tires: Vec<Drawn<'_>> = fit
        .map(|t| ("MF 6.1 fit".to_string(), t, false))
        .into_iter()
        .chain(compare.map(|(n, t)| (n.to_string(), t, true)))
        .collect();
    match kind {
        Kind::Fx | Kind::Fy | Kind::Mz => sweep_panel(kind, r, &tires),
        Kind::Ellipse => ellipse_panel(r, &tires),
    }
}

/// F_x(κ) at α = 0, or F_y(α) or M_z(α) at κ = 0: per load, the points and
/// each tire's curve over their range.
fn sweep_panel(kind: Kind, r: &TireTestResult, tires: &[Drawn<'_>]) -> Panel {
    let mut lines = Vec::new();
    let mut dots = Vec::new();
    let sweep = if kind == Kind::Fx {
        Sweep::Longitudinal
    } else {
        Sweep::Lateral
    };
    for (k, l) in loads(r).into_iter().enumerate() {
        let mut pts = of(r, sweep, l);
        if sweep == Sweep::Lateral {
            // α = 0 belongs to the κ sweep; it is a point of both curves
            pts.extend(r.conditions.iter().filter(|c| {
                c.ok()
                    && c.condition.load_factor == l
                    && c.condition.kappa == 0.0
                    && c.condition.alpha_deg == 0.0
            }));
        }
        if pts.is_empty() {
            continue;
        }
        let fz = pts[0].fz;
        let xs: Vec<f64> = pts
            .iter()
            .map(|c| {
                if kind == Kind::Fx {
                    c.condition.kappa
                } else {
                    c.condition.alpha_deg
                }
            })
            .collect();
        let ys: Vec<f64> = pts
            .iter()
            .map(|c| match kind {
                Kind::Fx => c.mu_bar_x * c.fz,
                Kind::Fy => c.mu_bar_y * c.fz,
                _ => c.aligning_moment * c.fz,
            })
            .collect();
        dots.push(Dots {
            points: xs.iter().copied().zip(ys).collect(),
            color: COLORS[k % COLORS.len()],
        });
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let x = grid(lo, hi, 241);
        for (name, t, thin) in tires {
            let y: Vec<f64> = x.iter().map(|&v| sweep_value(kind, t, v, fz)).collect();
            lines.push(curve(format!("{name}, F_z = {fz:.0} N"), &x, y, k, *thin));
        }
    }
    let (xl, yl) = match kind {
        Kind::Fx => ("longitudinal slip κ [-]", "longitudinal force F_x [N]"),
        Kind::Fy => ("slip angle α [deg]", "lateral force F_y [N] (ISO 8855)"),
        _ => ("slip angle α [deg]", "aligning moment M_z [N m] (ISO 8855)"),
    };
    Panel {
        xl,
        yl,
        lines,
        dots,
        equal: false,
    }
}

/// The value of figure `kind`'s channel of `t` at the abscissa `v` (κ for
/// F_x, α \[deg\] otherwise) and load `fz` \[N\].
fn sweep_value(kind: Kind, t: &Mf61, v: f64, fz: f64) -> f64 {
    let f = if kind == Kind::Fx {
        t.forces_unchecked(v, 0.0, fz)
    } else {
        t.forces_unchecked(0.0, v.to_radians(), fz)
    };
    match kind {
        Kind::Fx => f.fx,
        Kind::Fy => f.fy,
        _ => f.mz,
    }
}

/// F_x against F_y at combined slip, nominal load: per slip angle, the
/// points and each tire's curve over their κ range.
fn ellipse_panel(r: &TireTestResult, tires: &[Drawn<'_>]) -> Panel {
    let mut lines = Vec::new();
    let mut dots = Vec::new();
    let ls = loads(r);
    let nominal = ls
        .iter()
        .copied()
        .min_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()))
        .unwrap_or(1.0);
    let mut alphas: Vec<f64> = of(r, Sweep::Combined, nominal)
        .iter()
        .map(|c| c.condition.alpha_deg)
        .collect();
    alphas.sort_by(f64::total_cmp);
    alphas.dedup();
    for (k, a) in alphas.iter().enumerate() {
        let pts: Vec<&ConditionResult> = r
            .conditions
            .iter()
            .filter(|c| c.ok() && c.condition.load_factor == nominal && c.condition.alpha_deg == *a)
            .collect();
        let fz = pts[0].fz;
        dots.push(Dots {
            points: pts
                .iter()
                .map(|c| (c.mu_bar_y * c.fz, c.mu_bar_x * c.fz))
                .collect(),
            color: COLORS[k % COLORS.len()],
        });
        let lo = pts
            .iter()
            .map(|c| c.condition.kappa)
            .fold(f64::INFINITY, f64::min);
        let hi = pts
            .iter()
            .map(|c| c.condition.kappa)
            .fold(f64::NEG_INFINITY, f64::max);
        let kap = grid(lo, hi, 241);
        for (name, t, thin) in tires {
            let f: Vec<_> = kap
                .iter()
                .map(|&kk| t.forces_unchecked(kk, a.to_radians(), fz))
                .collect();
            let x: Vec<f64> = f.iter().map(|f| f.fy).collect();
            let y: Vec<f64> = f.iter().map(|f| f.fx).collect();
            lines.push(curve(format!("{name}, α = {a}°"), &x, y, k, *thin));
        }
    }
    Panel {
        xl: "lateral force F_y [N]",
        yl: "longitudinal force F_x [N]",
        lines,
        dots,
        equal: true,
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, kind: Kind, p: &Panel) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    let dot_line = |d: &Dots| {
        let (x, y): (Vec<f64>, Vec<f64>) = d.points.iter().copied().unzip();
        Line::new("", &x, &y, 0)
    };
    let all: Vec<Line> = p
        .lines
        .iter()
        .map(|l| {
            Line::new(
                "",
                &l.points.iter().map(|q| q.0).collect::<Vec<_>>(),
                &l.points.iter().map(|q| q.1).collect::<Vec<_>>(),
                0,
            )
        })
        .chain(p.dots.iter().map(dot_line))
        .collect();
    let (mut x, mut y) = (range(all.iter(), 0, 0.03), range(all.iter(), 1, 0.06));
    if p.equal {
        let half = (x.1 - x.0).max(y.1 - y.0) / 2.0;
        let (cx, cy) = ((x.0 + x.1) / 2.0, (y.0 + y.1) / 2.0);
        // the plot area is 16:10; widen x so a circle reads as one
        x = (cx - 1.45 * half, cx + 1.45 * half);
        y = (cy - half, cy + half);
    }
    let mut chart = axes(root, kind.caption(), p.xl, p.yl, x, y)?;
    draw_lines(&mut chart, &p.lines)?;
    for d in &p.dots {
        let c = d.color;
        chart
            .draw_series(d.points.iter().map(|&q| Circle::new(q, 5, c.filled())))
            .map_err(err)?;
    }
    if !p.lines.is_empty() {
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }
    Ok(())
}

/// Draws the figures that apply (a figure without points is left out).
pub fn render(
    r: &TireTestResult,
    compare: Option<(&str, &Mf61)>,
) -> Result<Vec<super::Figure>, super::FigureError> {
    super::register_font();
    let mut figs = Vec::new();
    for kind in [Kind::Fx, Kind::Fy, Kind::Mz, Kind::Ellipse] {
        let p = panel(kind, r, compare);
        if p.dots.is_empty() {
            continue;
        }
        let mut rgb = vec![0u8; (W * H * 3) as usize];
        {
            let root = super::bitmap::Png::with_buffer(&mut rgb, (W, H)).into_drawing_area();
            draw(&root, kind, &p)?;
            root.present().map_err(err)?;
        }
        let png = encode_png(&rgb, W, H)?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
            draw(&root, kind, &p)?;
            root.present().map_err(err)?;
        }
        figs.push(super::Figure {
            name: kind.name().to_string(),
            title: kind.caption().to_string(),
            width: W,
            height: H,
            png,
            svg,
        });
    }
    Ok(figs)
}
