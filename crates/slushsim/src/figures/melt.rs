//! The `melt` figure (docs/model.md §16): the ice fraction of every layer
//! over time, each layer's melt-out instant marked.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{COLORS, Ctx, DrawResult, Line, axes, draw_legend, draw_lines, err, range};

impl Ctx<'_> {
    pub(super) fn melt<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.col("t")?;
        let n = self.n;
        let mut lines = Vec::with_capacity(n);
        for i in (1..=n).rev() {
            let mut l = Line::new(
                format!("layer {i}"),
                t,
                self.col(&format!("ice_{i}"))?,
                n - i,
            );
            l.width = if n > 20 { 1 } else { 2 };
            lines.push(l);
        }
        let times: Vec<Option<f64>> = self
            .r
            .summary
            .melting
            .as_ref()
            .map(|m| m.melt_out_time.clone())
            .unwrap_or_default();
        let out = times.iter().filter(|x| x.is_some()).count();
        let title = format!("Ice mass fraction of every layer: {out} of {n} layers melt out (●)");
        let mut chart = axes(
            root,
            &title,
            "time t [s]",
            "ice mass fraction φ_i [-]",
            range(lines.iter(), 0, 0.0),
            range(lines.iter(), 1, 0.06),
        )?;
        if n > 12 {
            for l in &mut lines {
                l.label.clear();
            }
        }
        draw_lines(&mut chart, &lines)?;
        for (i, tm) in times.iter().enumerate() {
            if let Some(tm) = tm {
                let c = COLORS[(n - 1 - i) % COLORS.len()];
                chart
                    .draw_series(std::iter::once(Circle::new((*tm, 0.0), 7, c.filled())))
                    .map_err(err)?;
                if n <= 20 {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("{}", i + 1),
                            (*tm, 0.0),
                            ("sans-serif", 16),
                        )))
                        .map_err(err)?;
                }
            }
        }
        if n <= 12 {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}
