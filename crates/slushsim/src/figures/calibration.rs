//! Figures of a calibration ([`crate::calibrate`](mod@crate::calibrate)): measured and fitted
//! force coefficient over time and over slip, the residuals, and the
//! correlation matrix as a heat map. PNG and SVG like the run's figures.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    COLORS, DrawResult, Figure, FigureError, H, Line, W, axes, draw_legend, draw_lines, encode_png,
    err, range, register_font,
};
use crate::calibrate::Calibration;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Time,
    Slip,
    Residuals,
    Correlation,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Time => "calibration_time",
            Kind::Slip => "calibration_slip",
            Kind::Residuals => "calibration_residuals",
            Kind::Correlation => "calibration_correlation",
        }
    }
    fn caption(self) -> &'static str {
        match self {
            Kind::Time => {
                "Measured μ_x (dots) and the fitted model over time, and both through the compared bandwidth (lines): what the fit compares."
            }
            Kind::Slip => "Measured μ_x and the fitted model against the measured slip.",
            Kind::Residuals => {
                "The compared residuals (the fitted model minus the measurement through the compared bandwidth) and their weights over time; structure in them is model error, not noise."
            }
            Kind::Correlation => {
                "Correlation matrix of the fitted parameters (linearised); ±1 means the test cannot separate the pair."
            }
        }
    }
}

/// Every `step`-th point as dots of `color`.
fn dots(label: &str, x: &[f64], y: &[f64], color: RGBColor) -> Line {
    let step = (x.len() / 3000).max(1);
    Line {
        label: label.into(),
        points: x
            .iter()
            .zip(y)
            .step_by(step)
            .map(|(a, b)| (*a, *b))
            .collect(),
        color,
        width: 0,
        markers: false,
    }
}

fn scatter_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    scatter: &[Line],
    lines: &[Line],
) -> DrawResult {
    let all = || scatter.iter().chain(lines.iter());
    let mut chart = axes(
        area,
        title,
        xl,
        yl,
        range(all(), 0, 0.0),
        range(all(), 1, 0.06),
    )?;
    for s in scatter {
        let c = s.color;
        chart
            .draw_series(s.points.iter().map(|&p| Circle::new(p, 2, c.filled())))
            .map_err(err)?
            .label(s.label.as_str())
            .legend(move |(x, y)| Circle::new((x + 14, y), 4, c.filled()));
    }
    draw_lines(&mut chart, lines)?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Diverging colour of a correlation: blue (−1), white (0), red (+1).
fn corr_color(r: f64) -> RGBColor {
    if !r.is_finite() {
        return RGBColor(200, 200, 200);
    }
    let a = r.abs().min(1.0);
    let (tr, tg, tb) = if r >= 0.0 {
        (178.0, 24.0, 43.0)
    } else {
        (33.0, 102.0, 172.0)
    };
    let mix = |t: f64| (255.0 + a * (t - 255.0)).round() as u8;
    RGBColor(mix(tr), mix(tg), mix(tb))
}

fn heat_map<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Calibration) -> DrawResult {
    let p = c.parameters.len();
    let names: Vec<String> = c
        .parameters
        .iter()
        .map(|q| q.key.rsplit('.').next().unwrap_or(&q.key).to_string())
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "Parameter correlations (condition number {:.3e})",
                c.condition_number
            ),
            ("sans-serif", 28),
        )
        .margin(18)
        .x_label_area_size(62)
        .y_label_area_size(140)
        .build_cartesian_2d(0.0..p as f64, 0.0..p as f64)
        .map_err(err)?;
    let lbl = |v: &f64| {
        let i = v.floor() as usize;
        if (v - i as f64 - 0.5).abs() < 1e-6 && i < names.len() {
            names[i].clone()
        } else {
            String::new()
        }
    };
    let lbl_y = |v: &f64| {
        let i = v.floor() as usize;
        if (v - i as f64 - 0.5).abs() < 1e-6 && i < names.len() {
            names[p - 1 - i].clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * p + 1)
        .y_labels(2 * p + 1)
        .x_label_formatter(&lbl)
        .y_label_formatter(&lbl_y)
        .label_style(("sans-serif", 20))
        .draw()
        .map_err(err)?;
    for i in 0..p {
        for j in 0..p {
            let r = c.correlation[i][j];
            let (x, y) = (j as f64, (p - 1 - i) as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x, y), (x + 1.0, y + 1.0)],
                    corr_color(r).filled(),
                )))
                .map_err(err)?;
            let text = if r.is_finite() {
                format!("{r:+.3}")
            } else {
                "n/a".into()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x + 0.38, y + 0.55),
                    ("sans-serif", 22),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    kind: Kind,
    c: &Calibration,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    let s = &c.series;
    let grey = RGBColor(160, 160, 160);
    // what the model's quantity is called: F_T/F_n of the continuous
    // contact, μ̄ of the rolling contact's passages
    let model_q = match c.compared {
        crate::calibrate::Compared::ForceCoefficient => "F_T/F_n",
        crate::calibrate::Compared::MuBar => "μ̄",
    };
    let band = c
        .bandwidth_hz
        .map_or(String::new(), |f| format!(" below {f} Hz"));
    match kind {
        Kind::Time => {
            let mut fit = Line::new(
                format!("{model_q}, fitted model{band}"),
                &s.compared_t,
                &s.compared_fitted,
                0,
            );
            fit.width = 3;
            let mut meas = Line::new(
                format!("μ_x measured{band}"),
                &s.compared_t,
                &s.compared_measured,
                1,
            );
            meas.width = 1;
            scatter_chart(
                root,
                &format!(
                    "Calibration: force coefficient over time (residual {:.2} × noise)",
                    c.residual_to_noise
                ),
                "time t [s]",
                "force coefficient [-]",
                &[dots("μ_x measured", &s.t, &s.measured, grey)],
                &[meas, fit],
            )
        }
        Kind::Slip => scatter_chart(
            root,
            "Calibration: force coefficient over slip",
            "measured longitudinal slip S_x [-]",
            "force coefficient [-]",
            &[
                dots("μ_x measured", &s.slip, &s.measured, grey),
                dots(
                    &format!("{model_q}, fitted model"),
                    &s.slip,
                    &s.fitted,
                    COLORS[0],
                ),
            ],
            &[],
        ),
        Kind::Residuals => {
            let r: Vec<f64> = s
                .compared_fitted
                .iter()
                .zip(&s.compared_measured)
                .map(|(a, b)| a - b)
                .collect();
            let t = &s.compared_t;
            let zero = Line::new("0", &[t[0], t[t.len() - 1]], &[0.0, 0.0], 5);
            // the weights, scaled onto the residuals' axis: 1 at 3 noise levels
            let scale = 3.0 * c.noise_sd.max(1e-12);
            let w: Vec<f64> = s.compared_weights.iter().map(|w| w * scale).collect();
            let mut wl = Line::new(
                format!(
                    "weight (1 at {scale:.1e}): less where the drive's uncertainty moves the model"
                ),
                t,
                &w,
                2,
            );
            wl.width = 1;
            scatter_chart(
                root,
                &format!(
                    "Compared residuals{band} ({:.2} × the noise)",
                    c.residual_to_noise
                ),
                "time t [s]",
                &format!("{model_q} − μ_x [-]"),
                &[dots("residual", t, &r, COLORS[1])],
                &[zero, wl],
            )
        }
        Kind::Correlation => heat_map(root, c),
    }
}

/// Draws the calibration figures (the heat map only with two or more parameters).
pub fn render(c: &Calibration) -> Result<Vec<Figure>, FigureError> {
    register_font();
    if c.series.t.len() < 2 {
        return Err(FigureError::TooFewSamples);
    }
    let mut kinds = vec![Kind::Time, Kind::Slip, Kind::Residuals];
    if c.parameters.len() > 1 {
        kinds.push(Kind::Correlation);
    }
    let mut figs = Vec::new();
    for kind in kinds {
        let mut rgb = vec![0u8; (W * H * 3) as usize];
        {
            let root = super::bitmap::Png::with_buffer(&mut rgb, (W, H)).into_drawing_area();
            draw(kind, c, &root)?;
            root.present().map_err(err)?;
        }
        let png = encode_png(&rgb, W, H)?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
            draw(kind, c, &root)?;
            root.present().map_err(err)?;
        }
        figs.push(Figure {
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
