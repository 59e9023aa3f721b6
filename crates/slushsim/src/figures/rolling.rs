//! Figures of a rolling run (docs/model.md §17): the model's μ̄ against
//! slip (with the measured μ_x and its Magic Formula fit when a measurement
//! drove the run, and the zero-slip offset of ground-referenced layer
//! damping marked), and F_T/F_n, Δv and the layer velocities within the
//! recorded passages.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    Columns, DrawResult, Figure, FigureError, H, Line, W, axes, draw_legend, draw_lines,
    encode_png, err, line_chart, line_chart_at, range, register_font,
};
use crate::measure::fit::MagicFormula;
use crate::rolling::output::RollingSummary;

/// What the rolling figures are drawn from: `summary.json`, `passages.csv`
/// and each recorded `passage_K.csv` with its index K.
#[derive(Debug, Clone)]
pub struct RollingData {
    /// `summary.json`.
    pub summary: RollingSummary,
    /// `passages.csv`.
    pub passages: Columns,
    /// Every recorded `passage_K.csv`, with its revolution index K.
    pub series: Vec<(usize, Columns)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    MuSlip,
    Coefficient,
    SlipVelocity,
    /// Layer velocities of the i-th recorded passage.
    Layers(usize),
    /// μ̄_y (and μ̄_x) over α (planar).
    LateralMean,
    /// μ̄_x against μ̄_y (planar).
    FrictionEllipse,
    /// Pneumatic trail over α (planar).
    Trail,
}

/// Points of a Magic Formula curve over `[lo, hi]`.
fn curve(m: &MagicFormula, lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let xs: Vec<f64> = (0..=300)
        .map(|k| lo + (hi - lo) * k as f64 / 300.0)
        .collect();
    let ys = xs.iter().map(|&x| m.eval(x)).collect();
    (xs, ys)
}

impl RollingData {
    fn draw<DB: DrawingBackend>(&self, kind: Kind, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(err)?;
        match kind {
            Kind::MuSlip => self.mu_slip(root),
            Kind::Coefficient => {
                self.per_passage(root, "mu_T", "F_T/F_n within the passages", "F_T/F_n [-]")
            }
            Kind::SlipVelocity => self.per_passage(
                root,
                "dv",
                "Slip velocity Δv = v_b − v_N within the passages",
                "Δv [m/s]",
            ),
            Kind::Layers(i) => self.layers(root, i),
            Kind::LateralMean => planar::mu_y(self, root),
            Kind::FrictionEllipse => planar::ellipse(self, root),
            Kind::Trail => planar::trail(self, root),
        }
    }

    fn mu_slip<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let s = self.passages.get("S_x")?;
        let mu = self.passages.get("mu_bar")?;
        let mut model = Line::new("μ̄ model (one point per passage)", s, mu, 0);
        model.markers = true;
        let (lo, hi) = range(std::iter::once(&model), 0, 0.0);
        let mut lines = vec![model];
        let sm = &self.summary;
        if let Some(f) = &sm.magic_formula {
            let (x, y) = curve(&f.coefficients, lo, hi);
            let mut l = Line::new(
                format!("Magic Formula fit of μ̄ (RMS {:.4})", f.rms),
                &x,
                &y,
                2,
            );
            l.width = 2;
            lines.push(l);
        }
        if let Some(z) = sm.mu_bar_at_zero_slip
            && z.abs() > 0.01
        {
            let mut l = Line::new(
                format!("μ̄ at S_x = 0: {z:.3} (offset of ground-referenced layer damping)"),
                &[lo, hi],
                &[z, z],
                5,
            );
            l.width = 1;
            lines.push(l);
            // the axis then starts at 0, so the offset reads as one
            let mut zero = Line::new(
                "zero force (a free-rolling tire)",
                &[lo, hi],
                &[0.0, 0.0],
                5,
            );
            zero.color = RGBColor(190, 190, 190);
            zero.width = 1;
            lines.push(zero);
        }
        let title = format!(
            "Model μ̄(S_x): peak {:.3} at S_x = {:.3}",
            sm.mu_bar_peak, sm.mu_bar_peak_slip
        );
        match (&sm.measurement, self.passages.has("mu_x_measured")) {
            (Some(m), true) => {
                if let Some(fit) = &m.measured_fit {
                    let (x, y) = curve(fit, lo, hi);
                    let mut l = Line::new("Magic Formula fit of the measured μ_x", &x, &y, 1);
                    l.width = 3;
                    lines.push(l);
                }
                let mut scatter = Line::new(
                    format!(
                        "μ_x measured{} at the passages",
                        if m.synthetic { " (synthetic)" } else { "" }
                    ),
                    s,
                    self.passages.get("mu_x_measured")?,
                    5,
                );
                scatter.color = RGBColor(150, 150, 150);
                scatter_chart(
                    root,
                    &format!("{title}; RMS(μ̄ − μ_x) = {:.3}", m.rms_difference),
                    "longitudinal slip S_x [-]",
                    "force coefficient [-]",
                    &scatter,
                    &lines,
                )
            }
            _ => line_chart_at(
                root,
                &title,
                "longitudinal slip S_x [-]",
                "force coefficient [-]",
                &lines,
                SeriesLabelPosition::LowerRight,
            ),
        }
    }

    fn per_passage<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        col: &str,
        title: &str,
        yl: &str,
    ) -> DrawResult {
        let mut lines = Vec::new();
        for (k, (index, c)) in self.series.iter().enumerate() {
            let tau: Vec<f64> = c.get("tau")?.iter().map(|t| t * 1e3).collect();
            let s = self
                .passage_slip(*index)
                .map(|s| format!(" (S_x = {s:.3})"))
                .unwrap_or_default();
            lines.push(Line::new(
                format!("passage {index}{s}"),
                &tau,
                c.get(col)?,
                k,
            ));
        }
        line_chart(root, title, "time in the patch τ [ms]", yl, &lines)
    }

    fn layers<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, i: usize) -> DrawResult {
        let (index, c) = &self.series[i];
        let tau: Vec<f64> = c.get("tau")?.iter().map(|t| t * 1e3).collect();
        let n = c.layers();
        let mut lines = Vec::new();
        for l in 1..=n {
            let mut line = Line::new(format!("v_{l}"), &tau, c.get(&format!("v_{l}"))?, 0);
            // graded from blue (drum) to red (top), so neighbouring layers read as neighbours
            let f = if n > 1 {
                (l - 1) as f64 / (n - 1) as f64
            } else {
                1.0
            };
            let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
            line.color = RGBColor(mix(31, 214), mix(119, 39), mix(180, 40));
            line.width = if l == n { 3 } else { 2 };
            lines.push(line);
        }
        let mut b = Line::new("sub-block v_b", &tau, c.get("v_b")?, 5);
        b.color = BLACK;
        b.width = 3;
        lines.push(b);
        let s = self
            .passage_slip(*index)
            .map(|s| format!(", S_x = {s:.3}"))
            .unwrap_or_default();
        line_chart_at(
            root,
            &format!("Layer velocities in passage {index}{s} (1 = drum, {n} = top)"),
            "time in the patch τ [ms]",
            "velocity [m/s]",
            &lines,
            SeriesLabelPosition::MiddleLeft,
        )
    }

    fn passage_slip(&self, index: usize) -> Option<f64> {
        let idx = self.passages.get("index").ok()?;
        let k = idx.iter().position(|&x| x == index as f64)?;
        self.passages.get("S_x").ok().map(|s| s[k])
    }
}

/// Lines over a scatter of dots, legend at the lower right (the curves rise
/// to the upper left).
fn scatter_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    scatter: &Line,
    lines: &[Line],
) -> DrawResult {
    let all = || std::iter::once(scatter).chain(lines.iter());
    let mut chart = axes(
        area,
        title,
        xl,
        yl,
        range(all(), 0, 0.0),
        range(all(), 1, 0.06),
    )?;
    let c = scatter.color;
    chart
        .draw_series(
            scatter
                .points
                .iter()
                .map(|&p| Circle::new(p, 3, c.filled())),
        )
        .map_err(err)?
        .label(scatter.label.as_str())
        .legend(move |(x, y)| Circle::new((x + 14, y), 4, c.filled()));
    draw_lines(&mut chart, lines)?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)
}

fn name(kind: Kind, data: &RollingData) -> (String, String) {
    match kind {
        Kind::MuSlip => (
            "rolling_mu_slip".into(),
            "Mean force coefficient μ̄ of each passage against slip, with its Magic Formula fit (and the measured μ_x when a measurement drove the run).".into(),
        ),
        Kind::Coefficient => (
            "rolling_passage_force_coefficient".into(),
            "F_T/F_n within the recorded passages.".into(),
        ),
        Kind::SlipVelocity => (
            "rolling_passage_slip_velocity".into(),
            "Slip velocity Δv between sub-block and top layer within the recorded passages.".into(),
        ),
        Kind::Layers(i) => {
            let k = data.series[i].0;
            (
                format!("rolling_passage_{k}_velocities"),
                format!("Layer and sub-block velocities within passage {k}."),
            )
        }
        Kind::LateralMean => (
            "rolling_mu_y_alpha".into(),
            "Mean lateral force coefficient μ̄_y of each passage (ISO 8855: negative for α > 0) and μ̄_x, against the slip angle (docs/model.md §18).".into(),
        ),
        Kind::FrictionEllipse => (
            "rolling_friction_ellipse".into(),
            "Friction ellipse: μ̄_x against μ̄_y of each passage, inside the circle of radius μ_f that the isotropic friction allows.".into(),
        ),
        Kind::Trail => (
            "rolling_trail_alpha".into(),
            "Pneumatic trail t_p = −M̄_z/μ̄_y of each passage against the slip angle, with the brush model's L_c/6.".into(),
        ),
    }
}

/// Draws every rolling figure (PNG and SVG).
pub fn render_rolling(data: &RollingData) -> Result<Vec<Figure>, FigureError> {
    register_font();
    if data.passages.is_empty() {
        return Err(FigureError::NoPassages);
    }
    let mut kinds = vec![Kind::MuSlip];
    if data.passages.has("mu_bar_y") {
        kinds.extend([Kind::LateralMean, Kind::FrictionEllipse, Kind::Trail]);
    }
    if !data.series.is_empty() {
        kinds.extend([Kind::Coefficient, Kind::SlipVelocity]);
        kinds.extend((0..data.series.len()).map(Kind::Layers));
    }
    let mut figs = Vec::new();
    for kind in kinds {
        let mut rgb = vec![0u8; (W * H * 3) as usize];
        {
            let root = super::bitmap::Png::with_buffer(&mut rgb, (W, H)).into_drawing_area();
            data.draw(kind, &root)?;
            root.present().map_err(err)?;
        }
        let png = encode_png(&rgb, W, H)?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
            data.draw(kind, &root)?;
            root.present().map_err(err)?;
        }
        let (name, title) = name(kind, data);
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

/// Rolling figures of a planar run (from passages.csv); here rather than
/// in planar.rs, which the rolling figures would otherwise import in a
/// circle (issue 27).
mod planar {
    use plotters::coord::Shift;
    use plotters::prelude::*;

    use super::RollingData;
    use crate::figures::planar::{self as figs, circle, spreads, static_coefficient};
    use crate::figures::{
        DrawResult, FigureError, Line, axes, draw_legend, draw_lines, line_chart_at, range,
    };

    /// The x axis of the per-passage figures: α where it varies, else S_x.
    fn axis(data: &RollingData) -> Result<(&[f64], &'static str), FigureError> {
        let a = data.passages.get("alpha")?;
        Ok(if spreads(a) {
            (a, "slip angle α [deg]")
        } else {
            (data.passages.get("S_x")?, "longitudinal slip κ [-]")
        })
    }

    pub(super) fn mu_y<DB: DrawingBackend>(
        data: &RollingData,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let (x, xl) = axis(data)?;
        let mut y = Line::new("μ̄_y (lateral)", x, data.passages.get("mu_bar_y")?, 1);
        y.markers = true;
        let mut xx = Line::new("μ̄_x (longitudinal)", x, data.passages.get("mu_bar")?, 0);
        xx.markers = true;
        let title = match &data.summary.lateral {
            Some(l) => format!(
                "Passage means: peak μ̄_y {:.3} at α = {:.2}°{}",
                l.peak_mu_bar_y,
                l.peak_slip_angle,
                l.cornering_stiffness
                    .map(|k| format!(", dμ̄_y/dα at α → 0: {k:.2} 1/rad"))
                    .unwrap_or_default()
            ),
            None => "Passage means μ̄_x, μ̄_y".into(),
        };
        line_chart_at(
            root,
            &title,
            xl,
            "mean force coefficient [-]",
            &[y, xx],
            SeriesLabelPosition::LowerLeft,
        )
    }

    pub(super) fn ellipse<DB: DrawingBackend>(
        data: &RollingData,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let p = &data.passages;
        let mut points = Line::new(
            "(μ̄_y, μ̄_x) of each passage",
            p.get("mu_bar_y")?,
            p.get("mu_bar")?,
            0,
        );
        points.markers = true;
        let fnn = p.get("F_n_mean")?;
        let mean = fnn.iter().sum::<f64>() / fnn.len() as f64;
        let r0 = static_coefficient(&data.summary.scenario, mean);
        figs::ellipse(
            root,
            "Friction ellipse of the passage means (isotropic friction: inside the circle of μ_f)",
            points,
            vec![circle(format!("μ_f at stick (mean load): {r0:.3}"), r0, 5)],
        )
    }

    pub(super) fn trail<DB: DrawingBackend>(
        data: &RollingData,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let (x, xl) = axis(data)?;
        let t: Vec<f64> = data
            .passages
            .get("trail")?
            .iter()
            .map(|v| v * 1e3)
            .collect();
        let mut l = Line::new("pneumatic trail t_p = −M̄_z/μ̄_y", x, &t, 2);
        l.markers = true;
        let mut zero = Line::new("zero", &[x[0], x[x.len() - 1]], &[0.0, 0.0], 5);
        zero.color = RGBColor(190, 190, 190);
        zero.width = 1;
        let lc = data.summary.contact_length;
        let mut brush = Line::new(
            format!("brush model L_c/6 = {:.1} mm", lc / 6.0 * 1e3),
            &[x[0], x[x.len() - 1]],
            &[lc / 6.0 * 1e3, lc / 6.0 * 1e3],
            5,
        );
        brush.width = 1;
        let mut chart = axes(
            root,
            "Pneumatic trail of each passage (negative: the force acts ahead of the patch centre)",
            xl,
            "pneumatic trail t_p [mm]",
            range([&l, &zero, &brush].into_iter(), 0, 0.0),
            range([&l, &zero, &brush].into_iter(), 1, 0.06),
        )?;
        draw_lines(&mut chart, &[zero, brush, l])?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}
