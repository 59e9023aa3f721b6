//! `report.html`: one self-contained page (figures embedded as base64 PNG,
//! no external resource) with the scenario, the summary, solver statistics,
//! the energy budget and the check of the paper's claims C1–C4.

use base64::Engine as _;

use crate::figures::{Figure, Results};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn row(k: &str, v: String) -> String {
    format!("<tr><th>{}</th><td>{}</td></tr>\n", esc(k), esc(&v))
}

/// The report as HTML text.
pub fn html(r: &Results, figures: &[Figure]) -> String {
    let s = &r.summary;
    let b = &s.energy_budget;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>slushsim run report</title>\n<style>\n");
    h.push_str(
        "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n\
         table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.3em 0.7em;text-align:left;vertical-align:top}\n\
         th{background:#f2f2f2}td.num{text-align:right;font-family:monospace}.pass{color:#176b1d;font-weight:bold}.fail{color:#b00;font-weight:bold}.na{color:#777}\n\
         figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555}pre{background:#f7f7f7;padding:1em;overflow:auto;font-size:90%}\n",
    );
    h.push_str("</style></head><body>\n");
    h.push_str("<h1>slushsim run report</h1>\n");
    h.push_str(&format!(
        "<p>slushsim {} — sub-block – slush layers – drum model (MODEL.md). Peak force coefficient <b>{:.4}</b> ({}) at t = {:.3} s (slip {:.4}).</p>\n",
        esc(&s.slushsim_version),
        s.peak_force_coefficient,
        s.peak_direction.name(),
        s.peak_time,
        s.peak_slip
    ));
    for w in &s.warnings {
        h.push_str(&format!("<p class=\"fail\">Warning: {}</p>\n", esc(w)));
    }
    if let Some(m) = &s.measurement {
        h.push_str(&format!(
            "<p>Driven by the measurement <code>{}</code>{}: RMS(F_T/F_n − μ_x) = {:.4}, largest |difference| = {:.4}, measured peak μ_x = {:.4}.</p>\n",
            esc(&m.file),
            if m.synthetic { " (<b>synthetic</b>, not a measurement)" } else { "" },
            m.rms_difference,
            m.max_abs_difference,
            m.measured_peak
        ));
    }

    h.push_str("<h2>The paper's claims (MODEL.md section 13)</h2>\n<table><tr><th>claim</th><th>statement</th><th>result</th><th>measured</th></tr>\n");
    for c in &s.claims {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td>{}</td></tr>\n",
            esc(&c.id),
            esc(&c.statement),
            c.verdict().replace('/', "").to_lowercase(),
            c.verdict(),
            esc(&c.detail)
        ));
    }
    h.push_str("</table>\n");

    h.push_str("<h2>Summary</h2>\n<table>\n");
    h.push_str(&row(
        "peak F_T/F_n [-] (extreme by magnitude)",
        format!(
            "{:.6} ({})",
            s.peak_force_coefficient,
            s.peak_direction.name()
        ),
    ));
    h.push_str(&row("time of the peak [s]", format!("{:.4}", s.peak_time)));
    h.push_str(&row("slip at the peak [-]", format!("{:.5}", s.peak_slip)));
    h.push_str(&row("samples", s.samples.to_string()));
    let heat: Vec<String> = s
        .heat_per_layer
        .iter()
        .enumerate()
        .map(|(i, e)| format!("E_{} = {:.4} J", i + 1, e))
        .collect();
    h.push_str(&row("cumulative heat per layer", heat.join(", ")));
    h.push_str("</table>\n");

    h.push_str("<h2>Solver</h2>\n<table>\n");
    let st = &s.solver;
    h.push_str(&row("method", st.name.clone()));
    if let Some(dt) = st.dt {
        h.push_str(&row("fixed step dt [s]", format!("{dt:e}")));
    } else {
        h.push_str(&row(
            "rtol / atol",
            format!("{:e} / {:e}", st.rtol, st.atol),
        ));
    }
    h.push_str(&row("accepted steps", st.stats.steps.to_string()));
    h.push_str(&row("rejected steps", st.stats.rejected_steps.to_string()));
    h.push_str(&row(
        "right-hand-side evaluations",
        st.stats.rhs_evals.to_string(),
    ));
    h.push_str(&row(
        "Jacobian evaluations",
        st.stats.jacobian_evals.to_string(),
    ));
    h.push_str(&row(
        "LU decompositions",
        st.stats.lu_decompositions.to_string(),
    ));
    h.push_str(&row(
        "solve wall time [s]",
        format!("{:.4}", s.solve_wall_s),
    ));
    h.push_str("</table>\n");

    h.push_str("<h2>Energy budget (MODEL.md section 9)</h2>\n<table><tr><th>term</th><th>energy [J]</th></tr>\n");
    let terms = [
        ("work of the drum ∫P_drum dt", b.drum_work),
        ("work of the tire carcass ∫P_carcass dt", b.carcass_work),
        ("work of the centrifugal term ∫P_cf dt", b.centrifugal_work),
        ("frictional heat Σ E_i", b.friction_heat),
        ("  of which tire contact ∫P_T dt", b.contact_heat),
        ("sub-block damping ∫P_ce dt", b.sub_block_damping),
        ("layer damping ∫W_damp dt", b.layer_damping),
        ("mass change ∫W_mass dt", b.mass_change),
        ("change of K + U", b.mechanical_energy_change),
        ("gross energy exchanged", b.gross_input),
        ("residual", b.residual),
    ];
    for (k, v) in terms {
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"num\">{:.6e}</td></tr>\n",
            esc(k),
            v
        ));
    }
    h.push_str(&format!(
        "<tr><th>relative residual</th><td class=\"num\">{:.3e}</td></tr>\n</table>\n",
        b.relative_residual
    ));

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

    h.push_str("<h2>Scenario as run</h2>\n<pre>");
    h.push_str(&esc(&toml::to_string(&s.scenario).unwrap_or_default()));
    h.push_str("</pre>\n</body></html>\n");
    h
}
