//! The figures of a run: the paper's Figs. 4–9 and three beyond it, drawn
//! headless into PNG and SVG bytes (plotters with its pure-Rust `ab_glyph`
//! text and a DejaVu Sans font embedded in the binary, so no fontconfig or
//! freetype is needed at build or run time). Files are written by the caller.
//!
//! Long series are decimated for drawing by keeping the minimum and the
//! maximum of each bucket, so peaks survive.

mod bitmap;
pub mod calibration;
pub mod convergence;
pub mod data;
mod error;
mod melt;
mod planar;
pub mod rolling;
pub mod study;
pub mod tire;

use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

pub use data::{Columns, Decimator, Results};
pub use error::{FigureError, MissingColumn, PlotOptionError};

use crate::measure::fit::{MagicFormula, fit_magic_formula};

/// DejaVu Sans (see crates/slushsim/assets/fonts/DejaVu-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        for family in ["sans-serif", "serif", "monospace"] {
            // the bytes are a valid TrueType font, checked by a test
            let _ = plotters::style::register_font(family, FontStyle::Normal, FONT);
        }
    });
}

/// Which layers and instants to show.
#[derive(Debug, Clone, Default)]
pub struct PlotOptions {
    /// Layers of the velocity figure, 1-based (default: N−1 and N).
    pub velocity_layers: Option<Vec<usize>>,
    /// Layers of the heat-flow figure, 1-based (default: N−1 and N/2).
    pub heat_layers: Option<Vec<usize>>,
    /// Instants of the velocity profile \[s\] (default: 0.1·t_end, the peak, 0.75·t_end, t_end).
    pub instants: Option<Vec<f64>>,
}

impl PlotOptions {
    /// Checks the layers against `n` and the instants against the run
    /// `[0, t_end]` \[s\], before anything is computed.
    pub fn validate(&self, n: usize, t_end: f64) -> Result<(), PlotOptionError> {
        layers_or(&self.velocity_layers, vec![n], n, "velocity_layers")?;
        layers_or(&self.heat_layers, vec![n], n, "heat_layers")?;
        for &ti in self.instants.iter().flatten() {
            if !(ti.is_finite() && (0.0..=t_end).contains(&ti)) {
                return Err(PlotOptionError::InstantOutside { t: ti, t_end });
            }
        }
        Ok(())
    }
}

/// One drawn figure.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem, e.g. `fig4_force_coefficient`.
    pub name: String,
    /// Caption.
    pub title: String,
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
    /// The PNG file's bytes.
    pub png: Vec<u8>,
    /// The SVG text.
    pub svg: String,
}

const W: u32 = 1200;
const H: u32 = 750;
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// Keeps first, last, and each bucket's minimum and maximum in time order.
pub(crate) fn decimate(x: &[f64], y: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= max_points || max_points < 4 {
        return x.iter().zip(y).map(|(a, b)| (*a, *b)).collect();
    }
    let buckets = max_points / 2;
    let size = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut start = 0;
    while start < n {
        let end = (start + size).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            if y[k] < y[lo] {
                lo = k;
            }
            if y[k] > y[hi] {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
        start = end;
    }
    if out.last().map(|p| p.0) != Some(x[n - 1]) {
        out.push((x[n - 1], y[n - 1]));
    }
    out
}

/// A line of a chart.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    width: u32,
    markers: bool,
}

impl Line {
    /// A line through the finite points of `(x, y)` (a NaN, e.g. a gap of
    /// a measurement, is left out).
    fn new(label: impl Into<String>, x: &[f64], y: &[f64], k: usize) -> Self {
        let (x, y): (Vec<f64>, Vec<f64>) = x
            .iter()
            .zip(y)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (*a, *b))
            .unzip();
        Line {
            label: label.into(),
            points: decimate(&x, &y, 3000),
            color: COLORS[k % COLORS.len()],
            width: 2,
            markers: false,
        }
    }
}

fn range<'a>(lines: impl Iterator<Item = &'a Line>, axis: usize, pad: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for l in lines {
        for p in &l.points {
            let v = if axis == 0 { p.0 } else { p.1 };
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    let d = pad * (hi - lo);
    (lo - d, hi + d)
}

type DrawResult = Result<(), FigureError>;

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A drawing backend's error, as its text (plotters' error type is generic
/// over the backend).
fn err<E: std::fmt::Display>(e: E) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
}

/// The chart frame every line figure shares: caption, margins, labelled mesh.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<Chart<'a, DB>, FigureError> {
    let size = if title.chars().count() > 60 { 26 } else { 28 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", size))
        .margin(18)
        .x_label_area_size(62)
        .y_label_area_size(100)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .label_style(("sans-serif", 19))
        .axis_desc_style(("sans-serif", 22))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Draws a line chart with legend (upper left) into `area`.
fn line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    lines: &[Line],
) -> DrawResult {
    line_chart_at(area, title, xl, yl, lines, SeriesLabelPosition::UpperLeft)
}

/// Draws a line chart with the legend at `legend`.
fn line_chart_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    lines: &[Line],
    legend: SeriesLabelPosition,
) -> DrawResult {
    let mut chart = axes(
        area,
        title,
        xl,
        yl,
        range(lines.iter(), 0, 0.0),
        range(lines.iter(), 1, 0.06),
    )?;
    draw_lines(&mut chart, lines)?;
    if lines.len() > 1 {
        draw_legend(&mut chart, legend)?;
    }
    Ok(())
}

/// Draws `lines` (with markers where asked) and registers their legend entries.
fn draw_lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, lines: &[Line]) -> DrawResult {
    for l in lines {
        let c = l.color;
        chart
            .draw_series(LineSeries::new(
                l.points.iter().copied(),
                c.stroke_width(l.width),
            ))
            .map_err(err)?
            .label(l.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(4)));
        if l.markers {
            chart
                .draw_series(l.points.iter().map(|&p| Circle::new(p, 5, c.filled())))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The legend box at `pos`.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pos: SeriesLabelPosition,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 20))
        .draw()
        .map_err(err)
}

/// Which figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    ForceCoefficient,
    MuSlip,
    SubBlockLoad,
    LayerVelocities,
    SubBlockVelocity,
    HeatFlow,
    VelocityProfile,
    HeatPerLayer,
    EnergyBudget,
    Melt,
    /// μ_y over α (planar).
    LateralCoefficient,
    /// μ_x against μ_y (planar).
    FrictionEllipse,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::ForceCoefficient => "fig4_force_coefficient",
            Kind::MuSlip => "fig4b_mu_slip",
            Kind::SubBlockLoad => "fig5_sub_block_load",
            Kind::LayerVelocities => "fig6_layer_velocities",
            Kind::SubBlockVelocity => "fig7_sub_block_velocity",
            Kind::HeatFlow => "fig8_9_heat_flow",
            Kind::VelocityProfile => "velocity_profile",
            Kind::HeatPerLayer => "heat_per_layer",
            Kind::EnergyBudget => "energy_budget",
            Kind::Melt => "melt",
            Kind::LateralCoefficient => "planar_mu_y",
            Kind::FrictionEllipse => "planar_friction_ellipse",
        }
    }
}

/// Layer indices, 1-based, checked against N.
fn layers_or(
    opt: &Option<Vec<usize>>,
    default: Vec<usize>,
    n: usize,
    option: &'static str,
) -> Result<Vec<usize>, PlotOptionError> {
    let mut l = opt.clone().unwrap_or(default);
    let mut seen = Vec::new();
    l.retain(|i| {
        let new = !seen.contains(i);
        seen.push(*i);
        new
    });
    for &i in &l {
        if i == 0 || i > n {
            return Err(PlotOptionError::NoSuchLayer {
                option,
                layer: i,
                layers: n,
            });
        }
    }
    Ok(l)
}

struct Ctx<'a> {
    c: &'a Columns,
    r: &'a Results,
    o: &'a PlotOptions,
    n: usize,
}

impl Ctx<'_> {
    fn col(&self, name: &str) -> Result<&[f64], FigureError> {
        Ok(self.c.get(name)?)
    }

    /// Fig. 4b: μ_x against slip with the Magic Formula fit, and the model's
    /// F_T/F_n. Both are drawn as dots against the measured slip: the slip
    /// of a measurement is noisy, so a line through the samples in time
    /// order zigzags back and forth across the figure (and, in the bitmap,
    /// left long spurious segments). Every dot lies inside the plot area.
    fn mu_slip<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let s = self.col("S_x")?;
        let mu = self.col("mu_x_measured")?;
        // a gap of the measurement is NaN: not data
        let (fs, fmu): (Vec<f64>, Vec<f64>) = s
            .iter()
            .zip(mu)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (*a, *b))
            .unzip();
        let fit = fit_magic_formula(&fs, &fmu, false).ok();
        let step = (s.len() / 2500).max(1);
        let dots = |label: &str, y: &[f64], color: RGBColor| Line {
            label: label.into(),
            points: s
                .iter()
                .zip(y)
                .step_by(step)
                .map(|(a, b)| (*a, *b))
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect(),
            color,
            width: 0,
            markers: false,
        };
        let scatter = [
            dots("μ_x measured", mu, RGBColor(150, 150, 150)),
            dots("F_T/F_n, model", self.col("mu_T")?, COLORS[0]),
        ];
        let mut lines = Vec::new();
        let title = match &fit {
            Some(f) => {
                let m: MagicFormula = f.coefficients;
                let (lo, hi) = range(scatter[..1].iter(), 0, 0.0);
                let xs: Vec<f64> = (0..=400)
                    .map(|k| lo + (hi - lo) * k as f64 / 400.0)
                    .collect();
                let ys: Vec<f64> = xs.iter().map(|&x| m.eval(x)).collect();
                let mut l = Line::new(format!("Magic Formula fit (RMS {:.4})", f.rms), &xs, &ys, 1);
                l.width = 3;
                lines.push(l);
                format!(
                    "μ_x against slip: B = {:.2}, C = {:.3}, D = {:.3}, E = {:.3}",
                    m.b, m.c, m.d, m.e
                )
            }
            None => "μ_x against slip (Magic Formula fit failed)".to_string(),
        };
        draw_with_scatter(
            root,
            &title,
            "longitudinal slip S_x [-]",
            "force coefficient [-]",
            &scatter,
            &lines,
        )
    }

    /// Draws the figure `kind` into `root`: one method per figure.
    fn draw<DB: DrawingBackend>(&self, kind: Kind, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(err)?;
        match kind {
            Kind::ForceCoefficient => self.force_coefficient(root),
            Kind::MuSlip => self.mu_slip(root),
            Kind::SubBlockLoad => line_chart(
                root,
                "Sub-block load (paper Fig. 5)",
                "time t [s]",
                "sub-block load F_n [N]",
                &[Line::new("F_n", self.col("t")?, self.col("F_n")?, 0)],
            ),
            Kind::LayerVelocities => self.layer_velocities(root),
            Kind::SubBlockVelocity => self.sub_block_velocity(root),
            Kind::HeatFlow => self.heat_flow(root),
            Kind::VelocityProfile => self.velocity_profile(root),
            Kind::HeatPerLayer => self.heat_bars(root),
            Kind::Melt => self.melt(root),
            Kind::EnergyBudget => self.energy_budget(root),
            Kind::LateralCoefficient => self.lateral_coefficient(root),
            Kind::FrictionEllipse => self.friction_ellipse(root),
        }
    }

    /// Fig. 4: F_T/F_n of the model over time, with the measured μ_x of a driven run.
    fn force_coefficient<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.col("t")?;
        let mut lines = vec![Line::new(
            "F_T/F_n, model (sub-block)",
            t,
            self.col("mu_T")?,
            0,
        )];
        if self.c.has("mu_x_measured") {
            let mut l = Line::new(
                "μ_x = F_x/F_z, measured (tire)",
                t,
                self.col("mu_x_measured")?,
                1,
            );
            l.width = 1;
            lines.push(l);
        }
        line_chart(
            root,
            "Force coefficient (paper Fig. 4)",
            "time t [s]",
            "force coefficient [-]",
            &lines,
        )
    }

    /// Fig. 6: the chosen layers' velocities with the drum and tire speeds.
    fn layer_velocities<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (t, n) = (self.col("t")?, self.n);
        let ls = layers_or(
            &self.o.velocity_layers,
            vec![n.saturating_sub(1).max(1), n],
            n,
            "velocity layers",
        )?;
        let mut lines = self.layer_lines(&ls, "v")?;
        let mut d = Line::new("drum V_dr", t, self.col("V_dr")?, 5);
        d.width = 1;
        let mut tt = Line::new("tire V_T", t, self.col("V_T")?, 3);
        tt.width = 1;
        lines.push(d);
        lines.push(tt);
        line_chart(
            root,
            "Slush layer velocities (paper Fig. 6)",
            "time t [s]",
            "velocity [m/s]",
            &lines,
        )
    }

    /// Fig. 7: sub-block and top-layer velocity above, their difference below.
    fn sub_block_velocity<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (t, n) = (self.col("t")?, self.n);
        let (upper, lower) = root.split_vertically(H as i32 * 3 / 5);
        let vb = self.col("v_b")?;
        let vn = self.col(&format!("v_{n}"))?;
        line_chart(
            &upper,
            "Sub-block and top-layer velocity (paper Fig. 7)",
            "time t [s]",
            "velocity [m/s]",
            &[
                Line::new("sub-block v_b", t, vb, 1),
                Line::new(format!("top layer v_{n}"), t, vn, 0),
            ],
        )?;
        let diff: Vec<f64> = vb.iter().zip(vn).map(|(a, b)| a - b).collect();
        line_chart(
            &lower,
            "Slip velocity of the contact",
            "time t [s]",
            &format!("v_b − v_{n} [m/s]"),
            &[Line::new(format!("v_b − v_{n}"), t, &diff, 2)],
        )
    }

    /// Figs. 8–9: the heat flow of the chosen layers.
    fn heat_flow<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let n = self.n;
        let ls = layers_or(
            &self.o.heat_layers,
            vec![n.saturating_sub(1).max(1), (n / 2).max(1)],
            n,
            "heat layers",
        )?;
        let lines = self.layer_lines(&ls, "Q")?;
        line_chart(
            root,
            "Heat flow of slush layers (paper Figs. 8–9)",
            "time t [s]",
            "heat flow Q [W]",
            &lines,
        )
    }

    /// The cumulative energy budget: inputs, heat, damping and stored energy.
    fn energy_budget<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (t, n) = (self.col("t")?, self.n);
        let heat: Vec<f64> = (0..t.len())
            .map(|k| {
                (1..=n)
                    .map(|i| self.c.get(&format!("E_{i}")).map(|e| e[k]).unwrap_or(0.0))
                    .sum()
            })
            .collect();
        let me = self.col("mechanical_energy")?;
        let stored: Vec<f64> = me.iter().map(|e| e - me[0]).collect();
        let damp: Vec<f64> = self
            .col("W_layer_damping")?
            .iter()
            .zip(self.col("W_sub_block_damping")?)
            .map(|(a, b)| a + b)
            .collect();
        let lines = vec![
            Line::new(
                "input: carcass (spring + damper)",
                t,
                self.col("W_carcass")?,
                0,
            ),
            Line::new("input: drum", t, self.col("W_drum")?, 3),
            Line::new("frictional heat Σ E_i", t, &heat, 1),
            Line::new("damping (layers + sub-block)", t, &damp, 4),
            Line::new("stored: Δ(K + U)", t, &stored, 2),
        ];
        line_chart(
            root,
            "Energy budget (cumulative)",
            "time t [s]",
            "energy [J]",
            &lines,
        )
    }

    /// One line per layer of the column `SYM_i` against time.
    fn layer_lines(&self, layers: &[usize], sym: &str) -> Result<Vec<Line>, FigureError> {
        let t = self.col("t")?;
        layers
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let y = self.col(&format!("{sym}_{i}"))?;
                Ok(Line::new(format!("layer {i}, {sym}_{i}"), t, y, k))
            })
            .collect()
    }

    fn velocity_profile<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.col("t")?;
        let n = self.n;
        let t_end = *t.last().ok_or_else(|| FigureError::TooFewRows {
            file: self.c.file().to_string(),
            rows: 0,
        })?;
        let t_peak = self.r.summary.peak_time;
        let instants = self
            .o
            .instants
            .clone()
            .unwrap_or_else(|| vec![0.1 * t_end, t_peak, 0.75 * t_end, t_end]);
        let h = self.col("h")?;
        let mut lines = Vec::new();
        for (k, &ti) in instants.iter().enumerate() {
            if !(ti.is_finite() && ti >= t[0] && ti <= t_end) {
                return Err(FigureError::InstantOutside { t: ti, t_end });
            }
            let j = t.partition_point(|&x| x < ti).min(t.len() - 1);
            let hh = h[j] * 1e3;
            let mut xs = vec![self.col("V_dr")?[j]];
            let mut ys = vec![0.0];
            for i in 1..=n {
                xs.push(self.col(&format!("v_{i}"))?[j]);
                ys.push((i as f64 - 0.5) * hh / n as f64);
            }
            xs.push(self.col("v_b")?[j]);
            ys.push(hh);
            let mut l = Line::new(
                format!(
                    "t = {:.2} s{}",
                    t[j],
                    if (t[j] - t_peak).abs() < 1e-9 {
                        " (peak)"
                    } else {
                        ""
                    }
                ),
                &xs,
                &ys,
                k,
            );
            l.markers = true;
            lines.push(l);
        }
        line_chart_at(
            root,
            "Velocity profile across the slush (drum at 0, sub-block on top)",
            "velocity [m/s]",
            "height above the drum [mm]",
            &lines,
            SeriesLabelPosition::LowerRight,
        )
    }

    fn heat_bars<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let e = &self.r.summary.heat_per_layer;
        let n = e.len();
        let pos: Vec<f64> = e.iter().cloned().filter(|v| *v > 0.0).collect();
        let lo = pos.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = pos.iter().cloned().fold(0.0, f64::max);
        let (lo, hi) = if pos.is_empty() {
            (1e-3, 1.0)
        } else {
            (lo / 3.0, hi * 3.0)
        };
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Cumulative heat per layer over the run (log scale)",
                ("sans-serif", 28),
            )
            .margin(18)
            .x_label_area_size(62)
            .y_label_area_size(100)
            .build_cartesian_2d(0.5f64..n as f64 + 0.5, (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("layer (1 = on the drum, N = under the sub-block)")
            .y_desc("cumulative heat E_i [J]")
            .x_labels(n.min(30))
            .x_label_formatter(&|x| format!("{}", x.round() as i64))
            .label_style(("sans-serif", 19))
            .axis_desc_style(("sans-serif", 22))
            .disable_x_mesh()
            .draw()
            .map_err(err)?;
        chart
            .draw_series(
                e.iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(i, &v)| {
                        let x = i as f64 + 1.0;
                        Rectangle::new([(x - 0.35, lo), (x + 0.35, v)], COLORS[1].mix(0.8).filled())
                    }),
            )
            .map_err(err)?;
        chart
            .draw_series(
                e.iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(i, &v)| {
                        Text::new(
                            format!("{v:.3}"),
                            (i as f64 + 0.72, v * 1.25),
                            ("sans-serif", 17),
                        )
                    }),
            )
            .map_err(err)?;
        Ok(())
    }
}

/// A chart with scatter series (small dots) and lines, every point clipped
/// to the plot area.
fn draw_with_scatter<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xl: &str,
    yl: &str,
    scatter: &[Line],
    lines: &[Line],
) -> DrawResult {
    let all = || scatter.iter().chain(lines.iter());
    let (x0, x1) = range(all(), 0, 0.0);
    let (y0, y1) = range(all(), 1, 0.06);
    let mut chart = axes(area, title, xl, yl, (x0, x1), (y0, y1))?;
    let inside = move |p: &&(f64, f64)| (x0..=x1).contains(&p.0) && (y0..=y1).contains(&p.1);
    for sc in scatter {
        let c = sc.color;
        chart
            .draw_series(
                sc.points
                    .iter()
                    .filter(inside)
                    .map(|&p| Circle::new(p, 2, c.filled())),
            )
            .map_err(err)?
            .label(sc.label.as_str())
            .legend(move |(x, y)| Circle::new((x + 14, y), 4, c.filled()));
    }
    draw_lines(&mut chart, lines)?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(FigureError::Png)?;
        wr.write_image_data(rgb).map_err(FigureError::Png)?;
    }
    Ok(out)
}

/// The figures that apply to these results, in order.
fn kinds(c: &Columns) -> Vec<Kind> {
    let mut kinds = vec![Kind::ForceCoefficient];
    if c.has("mu_x_measured") {
        kinds.push(Kind::MuSlip);
    }
    kinds.extend([
        Kind::SubBlockLoad,
        Kind::LayerVelocities,
        Kind::SubBlockVelocity,
        Kind::HeatFlow,
        Kind::VelocityProfile,
        Kind::HeatPerLayer,
        Kind::EnergyBudget,
    ]);
    if c.has("ice_1") {
        kinds.push(Kind::Melt);
    }
    if planar::is_planar(c) {
        kinds.extend([Kind::LateralCoefficient, Kind::FrictionEllipse]);
    }
    kinds
}

/// Draws with `draw` into a PNG and an SVG of W × H.
fn render(
    name: &str,
    title: &str,
    draw: impl Fn(&DrawingArea<bitmap::Png, Shift>) -> DrawResult,
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
) -> Result<Figure, FigureError> {
    let mut rgb = vec![0u8; (W * H * 3) as usize];
    {
        let root = bitmap::Png::with_buffer(&mut rgb, (W, H)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(err)?;
    }
    let png = encode_png(&rgb, W, H)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        draw_svg(&root)?;
        root.present().map_err(err)?;
    }
    Ok(Figure {
        name: name.to_string(),
        title: title.to_string(),
        width: W,
        height: H,
        png,
        svg,
    })
}

/// Draws every figure that applies to these results.
pub fn render_all(r: &Results, o: &PlotOptions) -> Result<Vec<Figure>, FigureError> {
    register_font();
    let n = r.columns.layers();
    let file = || r.columns.file().to_string();
    if n == 0 {
        return Err(FigureError::NoLayers { file: file() });
    }
    if r.columns.len() < 2 {
        return Err(FigureError::TooFewRows {
            file: file(),
            rows: r.columns.len(),
        });
    }
    let ctx = Ctx {
        c: &r.columns,
        r,
        o,
        n,
    };
    kinds(&r.columns)
        .into_iter()
        .map(|kind| {
            render(
                kind.name(),
                caption(kind),
                |root| ctx.draw(kind, root),
                |root| ctx.draw(kind, root),
            )
        })
        .collect()
}

/// One figure of `columns` against time for each labelled series (results
/// directories): the everyday comparison of runs.
pub fn overlay(series: &[(String, Columns)], columns: &[String]) -> Result<Figure, FigureError> {
    register_font();
    if columns.is_empty() {
        return Err(FigureError::NoColumns);
    }
    let mut lines = Vec::new();
    for (label, c) in series {
        let in_series = |source| FigureError::Series {
            label: label.clone(),
            source,
        };
        let t = c.get("t").map_err(in_series)?;
        for name in columns {
            let y = c.get(name).map_err(in_series)?;
            let l = if series.len() > 1 {
                format!("{label}: {name}")
            } else {
                name.clone()
            };
            lines.push(Line::new(l, t, y, lines.len()));
        }
    }
    let title = format!("{} against time", columns.join(", "));
    let name = format!("columns_{}", columns.join("_"));
    let ylabel = columns.join(", ");
    render(
        &name,
        &title,
        |root| {
            root.fill(&WHITE).map_err(err)?;
            line_chart(root, &title, "time t [s]", &ylabel, &lines)
        },
        |root| {
            root.fill(&WHITE).map_err(err)?;
            line_chart(root, &title, "time t [s]", &ylabel, &lines)
        },
    )
}

fn caption(kind: Kind) -> &'static str {
    match kind {
        Kind::ForceCoefficient => {
            "Force coefficient F_T/F_n over time (paper Fig. 4), with the measured μ_x when a measurement drives the run."
        }
        Kind::MuSlip => {
            "Measured μ_x against slip with the fitted Magic Formula, and the model's F_T/F_n (dots: both against the measured slip)."
        }
        Kind::SubBlockLoad => "Sub-block load F_n = F_z·A/A_print over time (paper Fig. 5).",
        Kind::LayerVelocities => {
            "Velocities of the top layers with drum and tire speed (paper Fig. 6)."
        }
        Kind::SubBlockVelocity => {
            "Sub-block velocity with the top layer's (paper Fig. 7) and their difference."
        }
        Kind::HeatFlow => "Heat flow of chosen layers (paper Figs. 8 and 9: layers 8 and 4 of 9).",
        Kind::VelocityProfile => "Velocity across the slush column at a few instants.",
        Kind::HeatPerLayer => "Cumulative frictional heat of each layer over the run.",
        Kind::EnergyBudget => {
            "Energy budget over time: work put in, frictional heat, damping, stored energy."
        }
        Kind::Melt => {
            "Ice mass fraction of every layer over time (docs/model.md §16), melt-out instants marked."
        }
        Kind::LateralCoefficient => {
            "Lateral force coefficient μ_y = F_y/F_n (ISO 8855: negative for α > 0) and μ_x against the slip angle (docs/model.md §18)."
        }
        Kind::FrictionEllipse => {
            "Friction ellipse: μ_x against μ_y over the run, inside the circle of radius μ_f that the isotropic friction allows."
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_peaks_and_ends() {
        let x: Vec<f64> = (0..100_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 100_000];
        y[54_321] = 7.0;
        y[77_777] = -3.0;
        let d = decimate(&x, &y, 1000);
        assert!(d.len() <= 1002);
        assert!(d.contains(&(54_321.0, 7.0)) && d.contains(&(77_777.0, -3.0)));
        assert_eq!(d.first().unwrap().0, 0.0);
        assert_eq!(d.last().unwrap().0, 99_999.0);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn the_embedded_font_is_valid() {
        assert!(plotters::style::register_font("test-font", FontStyle::Normal, FONT).is_ok());
    }
}
