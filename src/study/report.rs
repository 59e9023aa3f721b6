//! `report.html` of a study directory: one self-contained page (figures as
//! base64 PNG) with the design, the parameters, the counts and timings, the
//! Sobol' indices, the figures, the failures and the base scenario.

use base64::Engine as _;

use super::StudyData;
use super::params::Domain;
use crate::figures::Figure;
use crate::report::esc;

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
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>slushsim study report</title>\n<style>\n");
    h.push_str(
        "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n\
         table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.3em 0.7em;text-align:left;vertical-align:top}\n\
         th{background:#f2f2f2}td.num{text-align:right;font-family:monospace}\n\
         figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555}pre{background:#f7f7f7;padding:1em;overflow:auto;font-size:90%}\n",
    );
    h.push_str("</style></head><body>\n<h1>slushsim study report</h1>\n");
    h.push_str(&format!(
        "<p>slushsim {}, study <code>{}</code>: {} design, {} runs, <b>{} ok, {} failed</b>{}. Wall time {:.2} s; the runs took {:.2} s in all, {:.4} s each on average.</p>\n",
        esc(&i.slushsim_version),
        esc(&i.source),
        esc(&i.design),
        i.points,
        i.ok,
        i.failed,
        i.shards.map(|n| format!(", merged from {n} shards")).unwrap_or_default(),
        i.wall_s,
        i.run_wall_total_s,
        i.run_wall_mean_s
    ));
    h.push_str("<h2>Parameters</h2>\n<table><tr><th>key</th><th>domain</th></tr>\n");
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
            "<h2>Sobol' indices</h2>\n<p>{} base samples, {} bootstrap resamples, {:.0} % percentile intervals. First order: Saltelli (2010); total: Jansen (1999).</p>\n<table><tr><th>metric</th><th>parameter</th><th>S1</th><th>interval</th><th>ST</th><th>interval</th></tr>\n",
            s.base_samples,
            s.bootstrap,
            100.0 * s.confidence
        ));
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
    h.push_str(&format!("<h2>Failures ({})</h2>\n", i.failed));
    if i.failures.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str("<table><tr><th>index</th><th>status</th><th>error</th></tr>\n");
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
    h.push_str("<h2>Base scenario</h2>\n<pre>");
    h.push_str(&esc(&toml::to_string(&p.base).unwrap_or_default()));
    h.push_str("</pre>\n</body></html>\n");
    h
}
