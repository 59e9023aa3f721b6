//! Figures of the planar model (docs/model.md §18): the lateral force
//! coefficient over the slip angle, μ_x against μ_y (the friction ellipse,
//! with the circle the isotropic friction law allows), and, for a rolling
//! run, the pneumatic trail over the slip angle.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Columns, DrawResult, Line, axes, draw_legend, draw_lines, line_chart_at, range};
use crate::model::laws::Friction;
use crate::scenario::Scenario;

/// The friction law's coefficient at zero slip speed, μ_f(0, p̄) [-], the
/// radius of the largest friction circle (the sub-block's mean load).
pub(super) fn static_coefficient(sc: &Scenario, mean_load: f64) -> f64 {
    Friction::new(&sc.friction).coefficient(0.0, mean_load / sc.sub_block.contact_area)
}

/// The friction law's coefficient at the fastest sliding reached, μ_f(u, p̄).
fn sliding_coefficient(sc: &Scenario, mean_load: f64, speed: f64) -> f64 {
    Friction::new(&sc.friction).coefficient(speed, mean_load / sc.sub_block.contact_area)
}

/// Whether the slip angle varies (then it is the x axis of the α figures).
pub(super) fn spreads(x: &[f64]) -> bool {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    hi - lo > 1e-9
}

/// A circle of radius `r` as a line.
pub(super) fn circle(label: String, r: f64, k: usize) -> Line {
    let (x, y): (Vec<f64>, Vec<f64>) = (0..=360)
        .map(|d| {
            let a = (d as f64).to_radians();
            (r * a.cos(), r * a.sin())
        })
        .unzip();
    let mut l = Line::new(label, &x, &y, k);
    l.width = 1;
    l
}

/// μ_x against μ_y with the friction circles, equal scales on both axes.
pub(super) fn ellipse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    points: Line,
    circles: Vec<Line>,
) -> DrawResult {
    let all: Vec<&Line> = std::iter::once(&points).chain(circles.iter()).collect();
    let (x0, x1) = range(all.iter().copied(), 0, 0.05);
    let (y0, y1) = range(all.iter().copied(), 1, 0.05);
    let half = (x1 - x0).max(y1 - y0) / 2.0;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // the plot area is 16:10; widen x so a circle reads as one
    let (hx, hy) = (half * 1.45, half);
    let mut chart = axes(
        root,
        title,
        "lateral force coefficient μ_y = F_y/F_n [-]",
        "longitudinal force coefficient μ_x = F_x/F_n [-]",
        (cx - hx, cx + hx),
        (cy - hy, cy + hy),
    )?;
    draw_lines(&mut chart, &circles)?;
    draw_lines(&mut chart, std::slice::from_ref(&points))?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Whether a continuous run's time series is planar (it then has the
/// figures of μ_y over α and of the friction ellipse).
pub(super) fn is_planar(c: &Columns) -> bool {
    c.has("mu_y") && c.has("alpha")
}

impl super::Ctx<'_> {
    /// μ_y (and μ_x) against the slip angle, or against time where α is constant.
    pub(super) fn lateral_coefficient<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let (alpha, muy, mux) = (self.col("alpha")?, self.col("mu_y")?, self.col("mu_T")?);
        let (x, xl) = if spreads(alpha) {
            (alpha, "slip angle α [deg]")
        } else {
            (self.col("t")?, "time t [s]")
        };
        let lines = vec![
            Line::new("μ_y = F_y/F_n (lateral)", x, muy, 1),
            Line::new("μ_x = F_x/F_n (longitudinal)", x, mux, 0),
        ];
        let title = match &self.r.summary.lateral {
            Some(l) => format!(
                "Lateral force coefficient: peak μ_y {:.3} at α = {:.2}°{}",
                l.peak_mu_y,
                l.peak_slip_angle,
                l.cornering_stiffness
                    .map(|k| format!(", dμ_y/dα at α → 0: {k:.2} 1/rad"))
                    .unwrap_or_default()
            ),
            None => "Lateral and longitudinal force coefficients".into(),
        };
        line_chart_at(
            root,
            &title,
            xl,
            "force coefficient [-]",
            &lines,
            SeriesLabelPosition::LowerLeft,
        )
    }

    /// μ_x against μ_y over the run with the friction circles.
    pub(super) fn friction_ellipse<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult {
        let (muy, mux) = (self.col("mu_y")?, self.col("mu_T")?);
        let fnn = self.col("F_n")?;
        let mean = fnn.iter().sum::<f64>() / fnn.len() as f64;
        let sc = &self.r.summary.scenario;
        let (vb, vn, dvy) = (
            self.col("v_b")?,
            self.col(&format!("v_{}", self.n))?,
            self.col("dv_y")?,
        );
        let fastest = (0..vb.len())
            .map(|k| (vb[k] - vn[k]).hypot(dvy[k]))
            .fold(0.0, f64::max);
        let mut points = Line::new("(μ_y, μ_x) over the run", muy, mux, 0);
        points.width = 2;
        let r0 = static_coefficient(sc, mean);
        let r1 = sliding_coefficient(sc, mean, fastest);
        let mut circles = vec![circle(format!("μ_f at stick: {r0:.3}"), r0, 5)];
        if (r0 - r1).abs() > 1e-3 {
            circles.push(circle(
                format!("μ_f at the fastest sliding reached ({fastest:.2} m/s): {r1:.3}"),
                r1,
                3,
            ));
        }
        ellipse(
            root,
            "Friction ellipse: μ_x against μ_y (isotropic friction: inside the circle of μ_f)",
            points,
            circles,
        )
    }
}
