//! The calibration section of `report.html`: fitted values with intervals,
//! warnings, correlations, conditioning, every start, and the figures.
//! [`page`] wraps it into a self-contained page (figures embedded).

use base64::Engine as _;

use super::Calibration;
use crate::figures::Figure;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        "n/a".into()
    }
}

fn parameters_table(c: &Calibration, h: &mut String) {
    h.push_str("<table><tr><th>parameter</th><th>fitted</th><th>std. error</th><th>95 % interval (linearised)</th><th>95 % interval (profile)</th><th>95 % interval (bootstrap)</th><th>bounds</th><th>note</th></tr>\n");
    for p in &c.parameters {
        let prof = p.profile_ci95.as_ref().map_or("–".to_string(), |pi| {
            format!(
                "[{}{}, {}{}]",
                if pi.lower_open { "≤ " } else { "" },
                num(pi.lower),
                num(pi.upper),
                if pi.upper_open { " (open)" } else { "" }
            )
        });
        let boot = p.bootstrap_ci95.as_ref().map_or("–".to_string(), |b| {
            format!(
                "[{}, {}] ({} replicates)",
                num(b.ci95[0]),
                num(b.ci95[1]),
                b.replicates
            )
        });
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">[{}, {}]</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>[{}, {}] {:?}</td><td>{}</td></tr>\n",
            esc(&p.key),
            num(p.value),
            num(p.standard_error),
            num(p.ci95[0]),
            num(p.ci95[1]),
            esc(&prof),
            esc(&boot),
            p.lower,
            p.upper,
            p.scale,
            p.at_bound.as_ref().map(|b| format!("at the {b} bound")).unwrap_or_default()
        ));
    }
    h.push_str("</table>\n");
}

fn starts_table(c: &Calibration, h: &mut String) {
    h.push_str("<h3>Starts</h3>\n<table><tr><th>start</th><th>from</th><th>to</th><th>RMS</th><th>iterations</th><th>model runs</th><th>stop</th><th>minimum</th></tr>\n");
    let v = |x: &[f64]| {
        x.iter()
            .map(|x| format!("{x:.5}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (i, s) in c.starts.iter().enumerate() {
        h.push_str(&format!(
            "<tr><td>{i}{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n",
            if i == c.best_start { " (best)" } else { "" },
            v(&s.start),
            s.end.as_deref().map(v).unwrap_or_else(|| esc(s.error.as_deref().unwrap_or("failed"))),
            num(s.rms),
            s.iterations,
            s.evaluations,
            s.stop.map(|s| format!("{s:?}")).unwrap_or_default(),
            s.minimum.map(|m| m.to_string()).unwrap_or_default()
        ));
    }
    h.push_str("</table>\n");
}

/// The calibration section (an `<h2>` and what follows).
pub fn section(c: &Calibration, figures: &[Figure]) -> String {
    let mut h = String::new();
    h.push_str("<h2>Calibration</h2>\n");
    h.push_str(&format!(
        "<p>Fitted to <code>{}</code>{}: {} against the {} μ_x = F_x/F_z at {} {} of t = {:.3} … {:.3} s ({:?} weights{}). Residual RMS <b>{:.5}</b>; condition number of the column-normalised Jacobian {:.3e}; {} model runs ({} failed) in {:.2} s.</p>\n",
        esc(&c.measurement),
        if c.synthetic { " (<b>synthetic</b>, not a measurement)" } else { "" },
        match c.compared {
            super::Compared::ForceCoefficient => "the model's F_T/F_n",
            super::Compared::MuBar => "the rolling contact's mean force coefficient μ̄ of each passage",
        },
        match c.target {
            super::Target::Force => "measured (F_x over the drive's conditioned F_z)",
            super::Target::Raw => "raw",
            super::Target::Filtered => "low-pass filtered",
        },
        c.samples,
        match c.compared {
            super::Compared::ForceCoefficient => "samples",
            super::Compared::MuBar => "passages (μ_x averaged over each contact time)",
        },
        c.window[0],
        c.window[1],
        c.weighting,
        c.cutoff_hz.map(|f| format!(", drive channels low-passed at {f} Hz")).unwrap_or_default(),
        c.residual_rms,
        c.condition_number,
        c.evaluations,
        c.failed_evaluations,
        c.wall_s
    ));
    parameters_table(c, &mut h);
    if c.warnings.is_empty() {
        h.push_str("<p>No warnings.</p>\n");
    } else {
        h.push_str("<h3>Warnings</h3>\n<ul>\n");
        for w in &c.warnings {
            h.push_str(&format!("<li class=\"fail\">{}</li>\n", esc(&w.message)));
        }
        h.push_str("</ul>\n");
    }
    h.push_str(&format!(
        "<p>Singular values of the column-normalised Jacobian: {}.</p>\n",
        c.singular_values
            .iter()
            .map(|s| format!("{s:.4e}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    starts_table(c, &mut h);
    let b64 = base64::engine::general_purpose::STANDARD;
    for f in figures {
        h.push_str(&format!(
            "<figure id=\"{}\"><img alt=\"{}\" width=\"{}\" height=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>\n",
            esc(&f.name),
            esc(&f.title),
            f.width,
            f.height,
            b64.encode(&f.png),
            esc(&f.title)
        ));
    }
    h
}

/// A self-contained page holding the calibration section.
pub fn page(c: &Calibration, figures: &[Figure]) -> String {
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>slushsim calibration report</title>\n<style>\n",
    );
    h.push_str(
        "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n\
         table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.3em 0.7em;text-align:left;vertical-align:top}\n\
         th{background:#f2f2f2}td.num{text-align:right;font-family:monospace}.fail{color:#b00}\n\
         figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555}\n",
    );
    h.push_str("</style></head><body>\n<h1>slushsim calibration report</h1>\n");
    h.push_str(&section(c, figures));
    h.push_str("</body></html>\n");
    h
}
