//! The figures of a study, in the look of the run figures (same frame,
//! font, palette): each main metric against each parameter (scatter, one
//! panel per parameter, dots coloured by the next parameter), the first and
//! total Sobol' indices with their bootstrap intervals, and for a grid over
//! two parameters a heat map of a chosen metric.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{COLORS, Chart, DrawResult, Figure, FigureError, H, W, encode_png, err, register_font};
use crate::study::StudyData;
use crate::study::analysis::MetricIndices;
use crate::study::plan::DesignKind;

/// Metrics drawn against the parameters, with their axis labels.
const SCATTER_METRICS: [(&str, &str); 5] = [
    ("peak_force_coefficient", "peak F_T/F_n [-]"),
    ("peak_time", "time of the peak [s]"),
    ("peak_slip", "slip at the peak [-]"),
    ("final_force_coefficient", "final F_T/F_n [-]"),
    ("friction_heat", "frictional heat [J]"),
];

fn label(metric: &str) -> String {
    SCATTER_METRICS
        .iter()
        .find(|m| m.0 == metric)
        .map_or_else(|| metric.to_string(), |m| m.1.to_string())
}

/// A colour of the viridis map at s ∈ [0, 1].
fn viridis(s: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = s * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let m = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// `v` with enough digits to tell values `span` apart.
fn short(v: f64, span: f64) -> String {
    let digits = if span > 0.0 && span.is_finite() {
        (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        4
    };
    format!("{v:.digits$}")
}

fn finite_range(v: &[f64]) -> (f64, f64) {
    let lo = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    let d = 0.05 * (hi - lo);
    (lo - d, hi + d)
}

type Fmt<'a> = Option<&'a dyn Fn(&f64) -> String>;

/// A chart frame like [`axes`] with a caption of `title_size` and optional
/// tick formatters (category names, grid levels).
#[allow(clippy::too_many_arguments)]
fn frame<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    title_size: u32,
    xl: &str,
    yl: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (fx, fy): (Fmt, Fmt),
) -> Result<Chart<'a, DB>, FigureError> {
    let small = title_size < 24;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", title_size))
        .margin(if small { 10 } else { 18 })
        .x_label_area_size(if small { 48 } else { 62 })
        .y_label_area_size(if small { 80 } else { 100 })
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(xl)
        .y_desc(yl)
        .label_style(("sans-serif", if small { 15 } else { 19 }))
        .axis_desc_style(("sans-serif", if small { 17 } else { 22 }))
        .light_line_style(RGBColor(235, 235, 235));
    if let Some(f) = fx {
        mesh.x_label_formatter(f).disable_x_mesh();
    }
    if let Some(f) = fy {
        mesh.y_label_formatter(f).disable_y_mesh();
    }
    mesh.draw().map_err(err)?;
    Ok(chart)
}

/// Labels at whole positions 0..n from `names`, nothing elsewhere.
fn category(names: &[String]) -> impl Fn(&f64) -> String + '_ {
    move |x: &f64| {
        let r = x.round();
        if (x - r).abs() < 1e-6 && r >= 0.0 && (r as usize) < names.len() {
            names[r as usize].clone()
        } else {
            String::new()
        }
    }
}

enum Kind<'a> {
    Scatter(&'a str),
    Sobol(&'a MetricIndices),
    Heatmap(&'a str),
}

struct Ctx<'a> {
    d: &'a StudyData,
}

impl Ctx<'_> {
    fn keys(&self) -> Vec<&str> {
        self.d.info.parameters.iter().map(|s| s.as_str()).collect()
    }

    fn draw<DB: DrawingBackend>(&self, kind: &Kind, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(err)?;
        match kind {
            Kind::Scatter(m) => self.scatter(m, root),
            Kind::Sobol(mi) => self.sobol(mi, root),
            Kind::Heatmap(m) => self.heatmap(m, root),
        }
    }

    fn scatter<DB: DrawingBackend>(
        &self,
        metric: &str,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let keys = self.keys();
        let k = keys.len();
        let y = self
            .d
            .column(metric)
            .ok_or_else(|| FigureError::NoSuchMetric(metric.to_string()))?;
        let cols = if k == 1 { 1 } else { 2 };
        let rows = k.div_ceil(cols);
        let panels = root.split_evenly((rows, cols));
        for (j, area) in panels.iter().enumerate().take(k) {
            let x = self.d.parameter(j);
            let c = (k > 1).then(|| self.d.parameter((j + 1) % k));
            let title = match &c {
                Some(_) => format!("coloured by {} (dark low, yellow high)", keys[(j + 1) % k]),
                None => label(metric),
            };
            let mut chart = frame(
                area,
                &title,
                if k == 1 { 28 } else { 18 },
                keys[j],
                &label(metric),
                finite_range(&x),
                finite_range(&y),
                (None, None),
            )?;
            let (c0, c1) = c.as_deref().map_or((0.0, 1.0), finite_range);
            let pts: Vec<(f64, f64, RGBColor)> = x
                .iter()
                .zip(&y)
                .enumerate()
                .filter(|(_, (a, b))| a.is_finite() && b.is_finite())
                .map(|(i, (a, b))| {
                    let col = c
                        .as_ref()
                        .map_or(COLORS[0], |c| viridis((c[i] - c0) / (c1 - c0)));
                    (*a, *b, col)
                })
                .collect();
            chart
                .draw_series(
                    pts.iter()
                        .map(|&(a, b, col)| Circle::new((a, b), 3, col.filled())),
                )
                .map_err(err)?;
        }
        Ok(())
    }

    fn sobol<DB: DrawingBackend>(
        &self,
        mi: &MetricIndices,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let keys = self.keys();
        let k = keys.len();
        let ind = &mi.indices;
        let all: Vec<f64> = ind
            .first
            .iter()
            .chain(&ind.total)
            .flat_map(|e| [e.value, e.low, e.high])
            .filter(|v| v.is_finite())
            .collect();
        let lo = all.iter().copied().fold(0.0, f64::min) - 0.05;
        let hi = all.iter().copied().fold(1.0, f64::max) + 0.05;
        let title = format!(
            "Sobol' indices of {} ({} base samples, {:.0} % bootstrap intervals)",
            mi.metric,
            ind.samples_used,
            100.0 * self.d.sensitivity.as_ref().map_or(0.95, |s| s.confidence)
        );
        let names: Vec<String> = keys.iter().map(|s| s.to_string()).collect();
        let cat = category(&names);
        let mut chart = frame(
            root,
            &title,
            26,
            "parameter",
            "index [-]",
            (-0.5, k as f64 - 0.5),
            (lo, hi),
            (Some(&cat), None),
        )?;
        let series = [
            ("first order S_j", &ind.first, -0.18, COLORS[0]),
            ("total order S_Tj", &ind.total, 0.18, COLORS[1]),
        ];
        for (name, est, off, c) in series {
            chart
                .draw_series(
                    est.iter()
                        .enumerate()
                        .filter(|(_, e)| e.value.is_finite())
                        .map(|(j, e)| {
                            let x = j as f64 + off;
                            Rectangle::new(
                                [(x - 0.16, 0.0), (x + 0.16, e.value)],
                                c.mix(0.8).filled(),
                            )
                        }),
                )
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 7), (x + 24, y + 7)], c.mix(0.8).filled())
                });
            chart
                .draw_series(
                    est.iter()
                        .enumerate()
                        .filter(|(_, e)| e.low.is_finite())
                        .map(|(j, e)| {
                            let x = j as f64 + off;
                            PathElement::new(vec![(x, e.low), (x, e.high)], BLACK.stroke_width(2))
                        }),
                )
                .map_err(err)?;
            for bound in [0, 1] {
                chart
                    .draw_series(
                        est.iter()
                            .enumerate()
                            .filter(|(_, e)| e.low.is_finite())
                            .map(|(j, e)| {
                                let x = j as f64 + off;
                                let v = if bound == 0 { e.low } else { e.high };
                                PathElement::new(
                                    vec![(x - 0.06, v), (x + 0.06, v)],
                                    BLACK.stroke_width(2),
                                )
                            }),
                    )
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, 0.0), (k as f64 - 0.5, 0.0)],
                RGBColor(90, 90, 90).stroke_width(1),
            )))
            .map_err(err)?;
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    }

    fn heatmap<DB: DrawingBackend>(
        &self,
        metric: &str,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let keys = self.keys();
        let z = self
            .d
            .column(metric)
            .ok_or_else(|| FigureError::NoSuchMetric(metric.to_string()))?;
        let (x, y) = (self.d.parameter(0), self.d.parameter(1));
        let levels = |v: &[f64]| {
            let mut l: Vec<f64> = v.iter().copied().filter(|a| a.is_finite()).collect();
            l.sort_by(f64::total_cmp);
            l.dedup();
            l
        };
        let (lx, ly) = (levels(&x), levels(&y));
        let (z0, z1) = finite_range(&z);
        let (main, bar) = root.split_horizontally(W - 170);
        let fmt = |l: &[f64]| l.iter().map(|v| format!("{v}")).collect::<Vec<_>>();
        let (nx, ny) = (fmt(&lx), fmt(&ly));
        let (cx, cy) = (category(&nx), category(&ny));
        let mut chart = frame(
            &main,
            &format!("{} over {} and {}", label(metric), keys[0], keys[1]),
            26,
            keys[0],
            keys[1],
            (-0.5, lx.len() as f64 - 0.5),
            (-0.5, ly.len() as f64 - 0.5),
            (Some(&cx), Some(&cy)),
        )?;
        let pos = |l: &[f64], v: f64| l.iter().position(|a| *a == v).unwrap_or(0) as f64;
        let cells: Vec<(f64, f64, f64)> = (0..z.len())
            .map(|i| (pos(&lx, x[i]), pos(&ly, y[i]), z[i]))
            .collect();
        chart
            .draw_series(cells.iter().map(|&(a, b, v)| {
                let col = if v.is_finite() {
                    viridis((v - z0) / (z1 - z0))
                } else {
                    RGBColor(200, 200, 200)
                };
                Rectangle::new([(a - 0.5, b - 0.5), (a + 0.5, b + 0.5)], col.filled())
            }))
            .map_err(err)?;
        if cells.len() <= 144 {
            chart
                .draw_series(cells.iter().filter(|c| c.2.is_finite()).map(|&(a, b, v)| {
                    let s = (v - z0) / (z1 - z0);
                    let col = if s > 0.6 { BLACK } else { WHITE };
                    Text::new(
                        short(v, z1 - z0),
                        (a - 0.25, b),
                        ("sans-serif", 16).into_font().color(&col),
                    )
                }))
                .map_err(err)?;
        }
        self.colour_bar(&bar, z0, z1)
    }

    fn colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        z0: f64,
        z1: f64,
    ) -> DrawResult {
        let (top, bottom) = (80i32, H as i32 - 110);
        for p in top..bottom {
            let s = (bottom - p) as f64 / (bottom - top) as f64;
            area.draw(&Rectangle::new([(20, p), (50, p + 1)], viridis(s).filled()))
                .map_err(err)?;
        }
        for (p, v) in [
            (top, z1),
            ((top + bottom) / 2, 0.5 * (z0 + z1)),
            (bottom, z0),
        ] {
            area.draw(&Text::new(
                short(v, z1 - z0),
                (58, p - 8),
                ("sans-serif", 17),
            ))
            .map_err(err)?;
        }
        Ok(())
    }
}

/// Pairs `(kept, left out)` of the scatter metrics where the later is an
/// exact affine function of the earlier over the study's runs (the
/// least-squares line leaves no run further off than 1e-9 of the later's
/// range, both varying): `peak_slip` of `peak_time` when the slip is a ramp
/// in time (issue 27). Their Sobol' indices are the same, so the figures of
/// the second would repeat the first's. (A correlation near 1 would not do:
/// two tight clusters of runs correlate any two metrics.)
fn affine_twins(d: &StudyData) -> Vec<(&'static str, &'static str)> {
    let mut out = Vec::new();
    for (j, (b, _)) in SCATTER_METRICS.iter().enumerate() {
        for (a, _) in &SCATTER_METRICS[..j] {
            if out.iter().any(|(_, t)| t == a) {
                continue;
            }
            if let (Some(x), Some(y)) = (d.column(a), d.column(b))
                && affine_misfit(&x, &y).is_some_and(|r| r <= 1e-9)
            {
                out.push((*a, *b));
                break;
            }
        }
    }
    out
}

/// The largest distance of a finite pair of `(x, y)` from the
/// least-squares line of `y` on `x`, over the range of `y`; `None` with
/// fewer than 3 pairs or a side that does not vary.
fn affine_misfit(x: &[f64], y: &[f64]) -> Option<f64> {
    let p: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = p
        .iter()
        .fold((0.0, 0.0), |s, q| (s.0 + q.0 / n, s.1 + q.1 / n));
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (a, b) in &p {
        sxx += (a - mx) * (a - mx);
        sxy += (a - mx) * (b - my);
    }
    let (lo, hi) = p.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |r, q| {
        (r.0.min(q.1), r.1.max(q.1))
    });
    if sxx <= 0.0 || hi <= lo {
        return None;
    }
    let slope = sxy / sxx;
    let worst = p
        .iter()
        .map(|(a, b)| (b - my - slope * (a - mx)).abs())
        .fold(0.0, f64::max);
    Some(worst / (hi - lo))
}

/// Draws every study figure that applies to `d` (PNG and SVG in memory): the
/// scatter of each main metric against the parameters, the Sobol' indices
/// (with a Sobol' design), the heat map of a two-parameter grid; the error
/// says what could not be drawn.
pub fn render(d: &StudyData) -> Result<Vec<Figure>, FigureError> {
    register_font();
    let ctx = Ctx { d };
    let k = d.info.parameters.len();
    let mut kinds: Vec<(String, String, Kind)> = Vec::new();
    let twins = affine_twins(d);
    let drawn = |m: &str| !twins.iter().any(|(_, t)| *t == m);
    for (m, _) in SCATTER_METRICS {
        if !drawn(m) {
            continue;
        }
        if d.column(m).is_some_and(|v| v.iter().any(|x| x.is_finite())) {
            let mut caption = format!(
                "{} against each parameter; each dot one run, coloured by the next parameter.",
                label(m)
            );
            for (_, t) in twins.iter().filter(|(o, _)| *o == m) {
                caption.push_str(&format!(
                    " {t} is an affine function of {m} over these runs (correlation 1 to 1e-12: the slip \
                     is a ramp in time), so it has the same Sobol' indices and its figures are left out."
                ));
            }
            kinds.push((format!("scatter_{m}"), caption, Kind::Scatter(m)));
        }
    }
    if let Some(s) = &d.sensitivity {
        for mi in s
            .metrics
            .iter()
            .filter(|mi| SCATTER_METRICS.iter().any(|m| m.0 == mi.metric) && drawn(&mi.metric))
        {
            if mi.indices.first.iter().any(|e| e.value.is_finite()) {
                kinds.push((
                    format!("sobol_{}", mi.metric),
                    format!(
                        "First-order (Saltelli 2010) and total (Jansen) Sobol' indices of {} with percentile bootstrap intervals.",
                        mi.metric
                    ),
                    Kind::Sobol(mi),
                ));
            }
        }
    }
    let heat = d.info.plan.analysis.heatmap.as_str();
    if d.info.plan.design.kind == DesignKind::Grid && k == 2 && d.column(heat).is_some() {
        kinds.push((
            format!("heatmap_{heat}"),
            format!(
                "{} over the grid of {} and {}.",
                label(heat),
                d.info.parameters[0],
                d.info.parameters[1]
            ),
            Kind::Heatmap(heat),
        ));
    }
    let mut figs = Vec::new();
    for (name, title, kind) in &kinds {
        let h = if matches!(kind, Kind::Scatter(_)) && k > 4 {
            (H / 2) * k.div_ceil(2) as u32
        } else {
            H
        };
        let mut rgb = vec![0u8; (W * h * 3) as usize];
        {
            let root = super::bitmap::Png::with_buffer(&mut rgb, (W, h)).into_drawing_area();
            ctx.draw(kind, &root)?;
            root.present().map_err(err)?;
        }
        let png = encode_png(&rgb, W, h)?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (W, h)).into_drawing_area();
            ctx.draw(kind, &root)?;
            root.present().map_err(err)?;
        }
        figs.push(Figure {
            name: name.clone(),
            title: title.clone(),
            width: W,
            height: h,
            png,
            svg,
        });
    }
    Ok(figs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exact line is a twin; two tight clusters of runs, over which any
    /// two metrics correlate, are not; a constant side or two pairs is none.
    #[test]
    fn only_an_exact_affine_map_makes_a_metric_a_twin() {
        let t = [0.48, 0.66, 0.49, 0.67];
        let slip: Vec<f64> = t.iter().map(|x| 0.3 * x / 1.0).collect();
        assert!(affine_misfit(&t, &slip).unwrap() < 1e-12);
        let a = [
            0.2082384979270081,
            0.22072940446891773,
            0.20823849793135124,
            0.22072940459085433,
        ];
        let b = [
            7.761614256471528,
            8.408452992222426,
            7.761613556638846,
            8.408452902043722,
        ];
        assert!(affine_misfit(&a, &b).unwrap() > 1e-9);
        assert_eq!(affine_misfit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
        assert_eq!(affine_misfit(&[1.0, 2.0], &[1.0, 2.0]), None);
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }
}
