//! Figures of a convergence study (docs/model.md §15): every metric
//! against N with its Richardson estimate, the error against N on log axes,
//! and the heat-density profile of every N on one plot.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    COLORS, DrawResult, Figure, FigureError, H, Line, W, encode_png, err, line_chart_at,
    register_font,
};
use crate::convergence::{ConvergenceResult, MetricStudy};

#[derive(Clone, Copy)]
enum Kind {
    Metric(usize),
    Profile,
}

fn draw<DB: DrawingBackend>(
    r: &ConvergenceResult,
    kind: Kind,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    match kind {
        Kind::Metric(k) => {
            let (left, right) = root.split_horizontally(W as i32 / 2);
            let m = &r.metrics[k];
            values(r, m, &left)?;
            errors(r, m, &right)
        }
        Kind::Profile => profile(r, root),
    }
}

fn layer_range(r: &ConvergenceResult) -> (f64, f64) {
    let lo = r.levels.first().map_or(1.0, |l| l.layers as f64);
    let hi = r.levels.last().map_or(2.0, |l| l.layers as f64);
    (lo / 1.3, hi * 1.3)
}

/// Values against N (log N), with the Richardson estimate.
fn values<DB: DrawingBackend>(
    r: &ConvergenceResult,
    m: &MetricStudy,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult {
    let ns: Vec<f64> = r.levels.iter().map(|l| l.layers as f64).collect();
    let mut ys = m.values.clone();
    ys.extend(m.richardson);
    let lo = ys.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = if hi > lo {
        0.08 * (hi - lo)
    } else {
        0.05 * hi.abs().max(1e-12)
    };
    let (x0, x1) = layer_range(r);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} [{}]", m.metric.name(), m.unit),
            ("sans-serif", 24),
        )
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(100)
        .build_cartesian_2d((x0..x1).log_scale(), (lo - pad)..(hi + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("layers N")
        .x_labels(6)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(m.unit.as_str())
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let c = COLORS[0];
    let pts: Vec<(f64, f64)> = ns.iter().cloned().zip(m.values.iter().cloned()).collect();
    chart
        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
        .map_err(err)?
        .label("value at N")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(4)));
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))
        .map_err(err)?;
    if let Some(est) = m.richardson {
        let g = COLORS[1];
        chart
            .draw_series(LineSeries::new(
                vec![(x0, est), (x1, est)],
                g.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("Richardson N → ∞: {est:.5}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], g.stroke_width(4)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 17))
        .draw()
        .map_err(err)
}

/// |value − Richardson estimate| against N, both axes logarithmic.
fn errors<DB: DrawingBackend>(
    r: &ConvergenceResult,
    m: &MetricStudy,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult {
    let title = format!(
        "error against N → ∞ (order {})",
        m.order.map_or("undefined".into(), |p| format!("{p:.2}"))
    );
    let pts: Vec<(f64, f64)> = match m.richardson {
        Some(est) => r
            .levels
            .iter()
            .zip(&m.values)
            .map(|(l, v)| (l.layers as f64, (v - est).abs()))
            .filter(|p| p.1 > 0.0 && p.1.is_finite())
            .collect(),
        None => Vec::new(),
    };
    let (x0, x1) = layer_range(r);
    let (lo, hi) = if pts.is_empty() {
        (1e-3, 1.0)
    } else {
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.1).fold(0.0, f64::max);
        (lo / 3.0, hi * 3.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(100)
        .build_cartesian_2d((x0..x1).log_scale(), (lo..hi).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("layers N")
        .x_labels(6)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(format!("|value − estimate| [{}]", m.unit))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    if pts.is_empty() {
        let style = ("sans-serif", 20).into_font().color(&RGBColor(176, 0, 0));
        for (k, line) in ["no N → ∞ estimate:", "the values do not converge"]
            .iter()
            .enumerate()
        {
            area.draw(&Text::new(
                *line,
                (150, H as i32 / 2 + 28 * k as i32),
                style.clone(),
            ))
            .map_err(err)?;
        }
        return Ok(());
    }
    let c = COLORS[2];
    chart
        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
        .map_err(err)?;
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))
        .map_err(err)?;
    // a first-order reference slope through the coarsest point
    let (n0, e0) = pts[0];
    let g = RGBColor(150, 150, 150);
    chart
        .draw_series(LineSeries::new(
            vec![(n0, e0), (x1 / 1.3, e0 * n0 / (x1 / 1.3))],
            g.stroke_width(1),
        ))
        .map_err(err)?;
    Ok(())
}

/// Viscous heat density against height, one line per N.
fn profile<DB: DrawingBackend>(r: &ConvergenceResult, root: &DrawingArea<DB, Shift>) -> DrawResult {
    let lines: Vec<Line> = r
        .levels
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let z: Vec<f64> = l.profile.height.iter().map(|h| h * 1e3).collect();
            let mut line = Line::new(format!("N = {}", l.layers), &l.profile.density, &z, k);
            line.markers = l.layers <= 40;
            line
        })
        .collect();
    line_chart_at(
        root,
        "Viscous heat per unit height over the run, every N (contact heat left out)",
        "heat density ∫P_j dt / δ_j [J/m]",
        "height above the drum at the end [mm]",
        &lines,
        SeriesLabelPosition::UpperRight,
    )
}

/// Every figure of a study: `convergence_<metric>` and `convergence_heat_profile`.
pub fn render(r: &ConvergenceResult) -> Result<Vec<Figure>, FigureError> {
    register_font();
    let mut kinds: Vec<(Kind, String, String)> = r
        .metrics
        .iter()
        .enumerate()
        .map(|(k, m)| {
            (
                Kind::Metric(k),
                format!("convergence_{}", m.metric.name()),
                format!(
                    "{} against the layer count N, and its error against the Richardson estimate.",
                    m.metric.name()
                ),
            )
        })
        .collect();
    kinds.push((
        Kind::Profile,
        "convergence_heat_profile".into(),
        "Viscous heat density E/δ against height for every N.".into(),
    ));
    let mut figs = Vec::new();
    for (kind, name, title) in kinds {
        let mut rgb = vec![0u8; (W * H * 3) as usize];
        {
            let root = super::bitmap::Png::with_buffer(&mut rgb, (W, H)).into_drawing_area();
            draw(r, kind, &root)?;
            root.present().map_err(err)?;
        }
        let png = encode_png(&rgb, W, H)?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
            draw(r, kind, &root)?;
            root.present().map_err(err)?;
        }
        figs.push(Figure {
            name,
            title,
            width: W,
            height: H,
            png,
            svg,
        });
    }
    Ok(figs)
}
