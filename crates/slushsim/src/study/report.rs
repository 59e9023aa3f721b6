//! `report.html` of a study directory: one self-contained page (figures as
//! base64 PNG) with the design, the parameters, the counts and timings, the
//! Sobol' indices, the figures, the failures and the base scenario.

use super::StudyData;
use super::params::Domain;
use crate::figures::Figure;
use crate::report::markup::{self, esc};

fn domain_text(d: &Domain) -> String {
    match d {
        Domain::Values { values } => {
            let v: Vec<String> = values.iter().map(|v| v.to_string()).collect();
            format!("values {}", v.join(", "))
        }
        Domain::Range {
            from,
            to,
            steps,
            log,
        } => format!(
            "{from} to {to}{}{}",
            steps.map(|s| format!(", {s} steps")).unwrap_or_default(),
            if *log { ", log" } else { "" }
        ),
        Domain::Uniform { low, high } => format!("uniform [{low}, {high}]"),
        Domain::LogUniform { low, high } => format!("log-uniform [{low}, {high}]"),
        Domain::Normal {
            mean,
            sd,
            low,
            high,
        } => format!(
            "normal(mean {mean}, sd {sd}){}",
            match (low, high) {
                (None, None) => String::new(),
                (l, h) => format!(
                    " truncated to [{}, {}]",
                    l.map_or("-inf".into(), |v| v.to_string()),
                    h.map_or("inf".into(), |v| v.to_string())
                ),
            }
        ),
    }
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "–".into()
    }
}

/// The report as HTML text.
pub fn html(d: &StudyData, figures: &[Figure]) -> String {
    let i = &d.info;
    let p = &i.plan;
    let mut h = markup::head("slushsim study report");
    h.push_str(&format!(
        "<p>slushsim {}, study <code>{}</code>: {} design, {} runs, <b>{} ok, {} failed</b>{}. Wall time {:.2} s; the runs took {:.2} s in all, {}.</p>\n",
        esc(&i.slushsim_version),
        esc(&i.source),
        esc(&i.design),
        i.points,
        i.ok,
        i.failed,
        i.shards.map(|n| format!(", merged from {n} shards")).unwrap_or_default(),
        i.wall_s,
        i.run_wall_total_s,
        if i.run_wall_mean_s.is_finite() {
            format!("{:.4} s each on average", i.run_wall_mean_s)
        } else {
            "none of them finished".to_string()
        }
    ));
    h.push_str("<h2>Parameters</h2>\n");
    h.push_str(&markup::table_head(&["key", "domain"]));
    for q in &p.parameters {
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
            esc(&q.key),
            esc(&domain_text(&q.domain))
        ));
    }
    h.push_str("</table>\n");
    if let Some(s) = &d.sensitivity {
        h.push_str(&format!(
            "<h2>Sobol' indices</h2>\n<p>{} base samples, {} bootstrap resamples, {:.0} % percentile intervals. First order: Saltelli (2010); total: Jansen (1999).</p>\n",
            s.base_samples,
            s.bootstrap,
            100.0 * s.confidence
        ));
        for w in &s.warnings {
            h.push_str(&format!("<p class=\"fail\">Warning: {}</p>\n", esc(w)));
        }
        h.push_str(&markup::table_head(&[
            "metric",
            "parameter",
            "S1",
            "interval",
            "ST",
            "interval",
        ]));
        for m in &s.metrics {
            for (j, key) in s.parameters.iter().enumerate() {
                let (f, t) = (m.indices.first[j], m.indices.total[j]);
                h.push_str(&format!(
                    "<tr><td>{}</td><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">[{}, {}]</td><td class=\"num\">{}</td><td class=\"num\">[{}, {}]</td></tr>\n",
                    esc(&m.metric),
                    esc(key),
                    num(f.value),
                    num(f.low),
                    num(f.high),
                    num(t.value),
                    num(t.low),
                    num(t.high)
                ));
            }
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Figures</h2>\n");
    h.push_str(&markup::figures(figures));
    h.push_str(&format!("<h2>Failures ({})</h2>\n", i.failed));
    if i.failures.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str(&markup::table_head(&["index", "status", "error"]));
        for f in i.failures.iter().take(500) {
            h.push_str(&format!(
                "<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n",
                f.index,
                esc(&f.status),
                esc(&f.error)
            ));
        }
        h.push_str("</table>\n");
        if i.failures.len() > 500 {
            h.push_str("<p>… the rest are in runs.csv and study.json.</p>\n");
        }
    }
    h.push_str(&markup::scenario_and_end("Base scenario", &p.base));
    h
}
