//! `report.html`: one self-contained page (figures embedded as base64 PNG,
//! no external resource) with the scenario, the summary, solver statistics,
//! the energy budget and the check of the paper's claims C1–C4.

pub(crate) mod markup;

use crate::figures::{Figure, Results};
use crate::output::Summary;
use markup::{esc, row};

/// The melting section (docs/model.md §16): which layers melt out, when.
fn melting(m: &crate::output::MeltSummary) -> String {
    let mut h = String::from("<h2>Melting (docs/model.md §16)</h2>\n");
    h.push_str(&format!("<p>{}</p>\n", esc(&m.describe())));
    h.push_str(&markup::table_head(&[
        "layer",
        "melt-out time [s]",
        "final temperature [°C]",
    ]));
    for (i, t) in m.melt_out_time.iter().enumerate() {
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{:.3}</td></tr>\n",
            i + 1,
            t.map_or("keeps ice".to_string(), |t| format!("{t:.3}")),
            m.final_temperature.get(i).copied().unwrap_or(0.0)
        ));
    }
    h.push_str("</table>\n");
    h
}

/// The report as HTML text.
pub fn html(r: &Results, figures: &[Figure]) -> String {
    let s = &r.summary;
    let mut h = markup::head("slushsim run report");
    h.push_str(&format!(
        "<p>slushsim {} — sub-block – slush layers – drum model (the equations as coded: docs/model.md in the slushsim repository). Peak force coefficient <b>{:.4}</b> ({}) at t = {:.3} s (slip {:.4}).</p>
",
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
    h.push_str(&claims(s));
    h.push_str(&summary_table(s));
    if let Some(l) = &s.lateral {
        h.push_str(&lateral(l));
    }
    if let Some(m) = &s.melting {
        h.push_str(&melting(m));
    }
    h.push_str(&solver_table(s));
    h.push_str(&energy_table(&s.energy_budget));
    h.push_str("<h2>Figures</h2>\n");
    h.push_str(&markup::figures(figures));
    h.push_str(&markup::scenario_and_end("Scenario as run", &s.scenario));
    h
}

/// The planar model's lateral numbers (docs/model.md §18).
fn lateral(l: &crate::output::LateralRunSummary) -> String {
    let mut h =
        String::from("<h2>Slip angle and combined slip (docs/model.md §18)</h2>\n<table>\n");
    h.push_str(&row(
        "peak μ_y = F_y/F_n [-] (extreme by magnitude; ISO 8855: < 0 for α > 0)",
        format!("{:.6}", l.peak_mu_y),
    ));
    h.push_str(&row(
        "at t [s], α [deg], κ [-]",
        format!(
            "{:.4}, {:.4}, {:.5}",
            l.peak_time, l.peak_slip_angle, l.peak_slip
        ),
    ));
    h.push_str(&row(
        "cornering stiffness per unit load dμ_y/dα at α → 0 [1/rad]",
        match l.cornering_stiffness {
            Some(k) => format!(
                "{k:.5} (least-squares slope over the {} samples with |α| ≤ 1°, |κ| ≤ {:.3})",
                l.stiffness_samples, l.stiffness_max_slip
            ),
            None => "n/a (no samples with |α| ≤ 1° that spread in α)".to_string(),
        },
    ));
    h.push_str("</table>\n");
    h
}

/// The paper's claims C1–C4 with their verdicts.
fn claims(s: &Summary) -> String {
    let mut h = String::new();
    h.push_str("<h2>The paper's claims (docs/model.md section 13)</h2>\n");
    h.push_str(&markup::table_head(&[
        "claim",
        "statement",
        "result",
        "measured",
    ]));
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
    h
}

/// Peak, samples and the heat per layer.
fn summary_table(s: &Summary) -> String {
    let mut h = String::new();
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
    h
}

/// The solver and its work.
fn solver_table(s: &Summary) -> String {
    let mut h = String::new();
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
    h
}

/// The energy budget, term by term, and its relative residual.
fn energy_table(b: &crate::run::Budget) -> String {
    let mut h = String::new();
    h.push_str("<h2>Energy budget (docs/model.md section 9)</h2>\n");
    h.push_str(&markup::table_head(&["term", "energy [J]"]));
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
    h
}

/// The report of a rolling run (docs/model.md §17) as HTML text: the
/// model's μ̄(S_x) (peak, slip stiffness, the zero-slip offset), its Magic
/// Formula fit as a `.tir` block, the comparison with a measurement that
/// drove the run, solver work, the passages' energy residual and the figures.
pub fn rolling_html(
    s: &crate::rolling::output::RollingSummary,
    tir: Option<&str>,
    figures: &[Figure],
) -> String {
    let mut h = markup::head("slushsim rolling-contact report");
    h.push_str(&format!(
        "<p>slushsim {} — rolling contact (docs/model.md §17): {} passages of {} revolutions, contact length {:.4} m. Peak mean force coefficient <b>μ̄ = {:.4}</b> at S_x = {:.4} (passage {}).</p>\n",
        esc(&s.slushsim_version),
        s.passages,
        s.revolutions,
        s.contact_length,
        s.mu_bar_peak,
        s.mu_bar_peak_slip,
        s.mu_bar_peak_index
    ));
    for w in &s.warnings {
        h.push_str(&format!("<p class=\"fail\">Warning: {}</p>\n", esc(w)));
    }
    let opt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.5}"));
    h.push_str("<h2>μ̄(S_x)</h2>\n<table>\n");
    h.push_str(&row("peak μ̄ [-]", format!("{:.6}", s.mu_bar_peak)));
    h.push_str(&row(
        "slip at the peak [-]",
        format!("{:.5}", s.mu_bar_peak_slip),
    ));
    h.push_str(&row(
        "slip stiffness dμ̄/dS_x near S_x = 0 [-]",
        opt(s.slip_stiffness),
    ));
    h.push_str(&row("μ̄ at S_x = 0 [-]", opt(s.mu_bar_at_zero_slip)));
    h.push_str("</table>\n");
    if let Some(z) = s.mu_bar_at_zero_slip
        && z.abs() > 0.01
    {
        h.push_str(&format!(
            "<p><b>Zero-slip offset μ̄(0) = {z:.3}.</b> A free-rolling tire transmits almost no force; this offset comes from the ground-referenced layer damping (<code>layer_damping.reference = \"ground\"</code>), which brakes the slush against the ground even at zero slip (docs/model.md §17). It is a property of that damping, not a result; with <code>reference = \"drum\"</code> it vanishes.</p>\n"
        ));
    }
    if let Some(l) = &s.lateral {
        h.push_str(&rolling_lateral(l));
    }
    if let Some(m) = &s.measurement {
        h.push_str(&rolling_measurement(m));
    }
    h.push_str("<h2>Magic Formula fit of the model's μ̄(S_x)</h2>\n");
    match (&s.magic_formula, tir) {
        (Some(f), Some(t)) => {
            let c = &f.coefficients;
            h.push_str(&format!(
                "<p>B = {:.4}, C = {:.4}, D = {:.4}, E = {:.4}, S_h = {:.5}, S_v = {:.5}; RMS {:.5} over {} passages.</p>\n<pre>{}</pre>\n",
                c.b, c.c, c.d, c.e, c.sh, c.sv, f.rms, f.points, esc(t)
            ));
        }
        _ => h.push_str(&format!(
            "<p>No fit: {}</p>\n",
            esc(s.magic_formula_error.as_deref().unwrap_or("not computed"))
        )),
    }
    h.push_str("<h2>Solver and energy budget</h2>\n<table>\n");
    let st = &s.solver;
    h.push_str(&row("method", st.name.clone()));
    h.push_str(&row(
        "rtol / atol",
        format!("{:e} / {:e}", st.rtol, st.atol),
    ));
    h.push_str(&row(
        "accepted / rejected steps (all passages)",
        format!("{} / {}", st.stats.steps, st.stats.rejected_steps),
    ));
    h.push_str(&row(
        "right-hand-side / Jacobian evaluations",
        format!("{} / {}", st.stats.rhs_evals, st.stats.jacobian_evals),
    ));
    h.push_str(&row(
        "solve wall time [s]",
        format!("{:.4}", s.solve_wall_s),
    ));
    h.push_str(&row(
        "largest |relative energy residual| of a passage",
        format!("{:.3e}", s.max_relative_residual),
    ));
    h.push_str("</table>\n<h2>Figures</h2>\n");
    h.push_str(&markup::figures(figures));
    h.push_str(&markup::scenario_and_end("Scenario as run", &s.scenario));
    h
}

/// A planar rolling run's lateral numbers (docs/model.md §18).
fn rolling_lateral(l: &crate::rolling::LateralSummary) -> String {
    let mut h =
        String::from("<h2>Slip angle and combined slip (docs/model.md §18)</h2>\n<table>\n");
    h.push_str(&row(
        "peak μ̄_y [-] (extreme by magnitude; ISO 8855: < 0 for α > 0)",
        format!("{:.6}", l.peak_mu_bar_y),
    ));
    h.push_str(&row(
        "slip angle at the peak [deg] (passage)",
        format!("{:.4} ({})", l.peak_slip_angle, l.peak_index),
    ));
    h.push_str(&row(
        "cornering stiffness per unit load dμ̄_y/dα at α → 0 [1/rad]",
        match l.cornering_stiffness {
            Some(k) => format!(
                "{k:.5} (least-squares slope over {} passages with |α| ≤ 1° or the three of smallest |α|; |α| ≤ {:.2}°, |κ| ≤ {:.3})",
                l.stiffness_points, l.stiffness_max_angle, l.stiffness_max_slip
            ),
            None => "n/a (the passages' slip angles do not spread)".to_string(),
        },
    ));
    h.push_str("</table>\n<p>Per passage, passages.csv holds α, μ̄_y, the aligning moment M̄_z = ∫M_z dτ/∫F_n dτ [m] about the patch centre and the pneumatic trail t_p = −M̄_z/μ̄_y; μ̄_x is its column <code>mu_bar</code>.</p>\n");
    h
}

/// A driven rolling run: μ̄(S_x) against the measured μ_x(S_x).
fn rolling_measurement(m: &crate::rolling::output::RollingMeasurement) -> String {
    let mut h = String::new();
    h.push_str(&format!(
        "<h2>Against the measurement</h2>\n<p>Driven by <code>{}</code>{}.</p>\n<table>\n",
        esc(&m.file),
        if m.synthetic {
            " (<b>synthetic</b>, not a measurement)"
        } else {
            ""
        }
    ));
    h.push_str(&row(
        "RMS(μ̄ − μ_x) over the passages [-]",
        format!("{:.5}", m.rms_difference),
    ));
    h.push_str(&row(
        "measured peak (Magic Formula fit) [-]",
        format!(
            "{:.5} at S_x = {:.4}",
            m.measured_peak, m.measured_peak_slip
        ),
    ));
    h.push_str(&row(
        "model peak − measured peak [-]",
        format!("{:+.5}", m.peak_difference),
    ));
    h.push_str(&row(
        "slip of the peaks, model − measured [-]",
        format!("{:+.5}", m.peak_slip_difference),
    ));
    h.push_str("</table>\n");
    h
}
