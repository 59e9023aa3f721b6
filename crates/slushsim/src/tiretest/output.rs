//! The files of a virtual tire test: `tire.tir` (the MF 6.1 fit, its header
//! naming the scenario, the model and the matrix), `tire_test.csv` (every
//! condition with its means, the fitted file's values and steadiness),
//! `tire_test.json` (the result), the figures and `report.html`. All are
//! rendered in memory first ([`render`]), then written each atomically
//! ([`write()`]): an error while rendering writes nothing.

use std::fmt::Write as _;
use std::path::Path;

use super::{TireTestError, TireTestOptions, TireTestResult, TireTestRun};
use crate::figures::Figure;
use crate::report::markup::{self, esc, row};
use crate::tire::{Mf61, TireFile, write_tir};

/// The lines of the `.tir` header naming the source.
pub(crate) fn source_lines(t: &TireTestRun, r: &TireTestResult) -> Vec<String> {
    vec![
        format!(
            "source: slushsim virtual tire test (docs/model.md section 19) of the scenario {}",
            t.name
        ),
        "model: one tread sub-block on multi-layer slush, rolling contact (section 17) with slip angle (section 18);".into(),
        "  the block stands for the patch: F_x = mu_bar_x F_z, F_y = mu_bar_y F_z, M_z = M_z_bar F_z".into(),
        format!("matrix: {}", t.spec.describe()),
        format!(
            "  {} conditions, {} passages; steady when the passage means change by < {} (at most {} passages)",
            r.runs, r.passages, t.spec.tolerance, t.spec.max_passages
        ),
        format!("  {}", t.spec.patch.describe()),
        format!(
            "FNOMIN = the scenario's wheel load {} N, LONGVL = its drum speed {} m/s, UNLOADED_RADIUS = its dynamic radius {} m (at t = 0)",
            t.fnomin, t.speed, t.radius
        ),
    ]
}

/// The fitted tire's file, or `None` without a fit.
pub fn tire_file(t: &TireTestRun, r: &TireTestResult) -> Option<TireFile> {
    let f = r.fit.as_ref()?;
    let mut file = f.tire_file(source_lines(t, r));
    file.header.cautions.extend(r.cautions.iter().cloned());
    Some(file)
}

fn num(x: f64, fmt: &mut ryu::Buffer) -> String {
    if x.is_finite() {
        fmt.format(x).to_string()
    } else {
        String::new()
    }
}

/// The columns of `tire_test.csv`.
pub(crate) const CSV_COLUMNS: [&str; 22] = [
    "index",
    "sweep",
    "load_factor",
    "F_z",
    "kappa",
    "alpha_deg",
    "mu_bar_x",
    "mu_bar_y",
    "M_z_bar",
    "trail",
    "F_x",
    "F_y",
    "M_z",
    "F_x_mf",
    "F_y_mf",
    "M_z_mf",
    "passages",
    "change",
    "steady",
    "contact_length",
    "status",
    "error",
];

/// `tire_test.csv`: one row per condition (units: F \[N\], M_z [N m],
/// M_z_bar, trail and contact_length \[m\], alpha \[deg\]); the `_mf` columns
/// are the fitted file's values there (empty without a fit).
pub fn csv(r: &TireTestResult) -> String {
    let mut fmt = ryu::Buffer::new();
    let mut s = crate::study::table::csv_line(&CSV_COLUMNS.map(String::from));
    for (i, c) in r.conditions.iter().enumerate() {
        let cd = &c.condition;
        let mf = r.fit.as_ref().map(|f| {
            f.tire
                .forces_unchecked(cd.kappa, cd.alpha_deg.to_radians(), c.fz)
        });
        let mut row = vec![
            i.to_string(),
            cd.sweep.name().to_string(),
            num(cd.load_factor, &mut fmt),
            num(c.fz, &mut fmt),
            num(cd.kappa, &mut fmt),
            num(cd.alpha_deg, &mut fmt),
            num(c.mu_bar_x, &mut fmt),
            num(c.mu_bar_y, &mut fmt),
            num(c.aligning_moment, &mut fmt),
            num(c.trail, &mut fmt),
            num(c.mu_bar_x * c.fz, &mut fmt),
            num(c.mu_bar_y * c.fz, &mut fmt),
            num(c.aligning_moment * c.fz, &mut fmt),
        ];
        for v in [mf.map(|m| m.fx), mf.map(|m| m.fy), mf.map(|m| m.mz)] {
            row.push(v.map_or(String::new(), |v| num(v, &mut fmt)));
        }
        row.extend([
            c.passages.to_string(),
            num(c.change, &mut fmt),
            if c.steady { "1" } else { "0" }.to_string(),
            num(c.contact_length, &mut fmt),
            if c.ok() { "ok" } else { "failed" }.to_string(),
            c.error.clone().unwrap_or_default(),
        ]);
        s.push_str(&crate::study::table::csv_line(&row));
    }
    s
}

/// The report section of the test (a whole page: `report.html`).
pub fn report(
    t: &TireTestRun,
    r: &TireTestResult,
    tir: Option<&str>,
    figures: &[Figure],
) -> String {
    let mut h = markup::head("slushsim virtual tire test");
    h.push_str(&format!(
        "<p>slushsim {} — virtual tire test (docs/model.md §19) of <b>{}</b>: {} conditions, {} passages, on the rolling contact with slip angle; each block mean scaled to the tire by F = μ̄·F_z.</p>\n",
        esc(&r.slushsim_version),
        esc(&t.name),
        r.runs,
        r.passages
    ));
    for w in &r.warnings {
        h.push_str(&format!("<p class=\"fail\">Warning: {}</p>\n", esc(w)));
    }
    for c in &r.cautions {
        h.push_str(&format!("<p>Caution: {}</p>\n", esc(c)));
    }
    h.push_str("<h2>The test</h2>\n<table>\n");
    h.push_str(&row("matrix", t.spec.describe()));
    h.push_str(&row("patch law", t.spec.patch.describe().to_string()));
    h.push_str(&row("FNOMIN [N]", format!("{}", t.fnomin)));
    h.push_str(&row("LONGVL [m/s]", format!("{}", t.speed)));
    h.push_str(&row("UNLOADED_RADIUS [m]", format!("{}", t.radius)));
    h.push_str(&row(
        "steadiness",
        format!(
            "change of μ̄_x, μ̄_y, M̄_z/L_c < {} within {} passages",
            t.spec.tolerance, t.spec.max_passages
        ),
    ));
    h.push_str(&row(
        "wall time of the conditions (sum) [s]",
        format!("{:.2}", r.run_wall_total_s),
    ));
    h.push_str("</table>\n");
    h.push_str("<h2>MF 6.1 fit</h2>\n");
    match &r.fit {
        Some(f) => {
            h.push_str("<table>\n");
            h.push_str(&row(
                "fitted",
                f.fitted.keys().cloned().collect::<Vec<_>>().join(" "),
            ));
            h.push_str(&row(
                "left neutral (not determined)",
                f.not_determined
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(" "),
            ));
            h.push_str("</table>\n");
            h.push_str(&markup::table_head(&[
                "channel",
                "F_z [N]",
                "points",
                "RMS residual",
                "RMS / F_z (M_z: / F_z R_0)",
            ]));
            for q in &f.residuals {
                h.push_str(&format!(
                    "<tr><td>{}</td><td class=\"num\">{:.1}</td><td class=\"num\">{}</td><td class=\"num\">{:.4e} {}</td><td class=\"num\">{:.3e}</td></tr>\n",
                    q.channel.name(),
                    q.fz,
                    q.points,
                    q.rms,
                    q.channel.unit(),
                    q.rms_normalised
                ));
            }
            h.push_str("</table>\n");
        }
        None => h.push_str(&format!(
            "<p class=\"fail\">No fit: {}</p>\n",
            esc(r.fit_error.as_deref().unwrap_or("not computed"))
        )),
    }
    h.push_str(&markup::figures(figures));
    if let Some(tir) = tir {
        h.push_str(&format!("<h2>tire.tir</h2>\n<pre>{}</pre>\n", esc(tir)));
    }
    h.push_str(&markup::scenario_and_end("Scenario", &t.scenario));
    h
}

/// Every output of the test, rendered: (file name relative to the
/// directory, bytes), figures as `figures/NAME.png` and `.svg`.
pub fn render(
    t: &TireTestRun,
    r: &TireTestResult,
    figures: bool,
    compare: Option<(&str, &Mf61)>,
) -> Result<Vec<(String, Vec<u8>)>, TireTestError> {
    let tir = tire_file(t, r).map(|f| write_tir(&f));
    let figs = if figures {
        crate::figures::tire::render(r, compare).map_err(TireTestError::Figures)?
    } else {
        Vec::new()
    };
    let json = serde_json::to_string_pretty(r).map_err(|e| TireTestError::Io {
        path: "tire_test.json".into(),
        message: e.to_string(),
    })?;
    let mut files = Vec::new();
    if let Some(tir) = &tir {
        files.push(("tire.tir".to_string(), tir.clone().into_bytes()));
    }
    files.push(("tire_test.csv".into(), csv(r).into_bytes()));
    files.push(("tire_test.json".into(), json.into_bytes()));
    files.push((
        "report.html".into(),
        report(t, r, tir.as_deref(), &figs).into_bytes(),
    ));
    for f in figs {
        files.push((format!("figures/{}.png", f.name), f.png));
        files.push((format!("figures/{}.svg", f.name), f.svg.into_bytes()));
    }
    Ok(files)
}

/// Renders the outputs, then writes them into `dir`, each atomically (a
/// `tire.tir` of an earlier fit is removed when this one has no fit).
/// Returns the names written.
pub fn write(
    dir: &Path,
    t: &TireTestRun,
    r: &TireTestResult,
    opts: &TireTestOptions<'_>,
) -> Result<Vec<String>, TireTestError> {
    let files = render(t, r, opts.figures, opts.compare)?;
    let io = |p: &Path, e: std::io::Error| TireTestError::Io {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    let fdir = dir.join("figures");
    if files.iter().any(|(n, _)| n.starts_with("figures/")) {
        std::fs::create_dir_all(&fdir).map_err(|e| io(&fdir, e))?;
    }
    let mut names = Vec::new();
    for (name, bytes) in &files {
        let p = dir.join(name);
        crate::output::write_atomic(&p, bytes).map_err(|e| io(&p, e))?;
        names.push(name.clone());
    }
    let stale = dir.join("tire.tir");
    if r.fit.is_none() && stale.exists() {
        std::fs::remove_file(&stale).map_err(|e| io(&stale, e))?;
    }
    Ok(names)
}

/// What the command line prints of a finished test.
pub fn summary_text(r: &TireTestResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  {} conditions, {} passages ({:.2} s of runs)",
        r.runs, r.passages, r.run_wall_total_s
    );
    if let Some(f) = &r.fit {
        let _ = writeln!(
            s,
            "  MF 6.1: {} coefficients fitted, {} left neutral",
            f.fitted.len(),
            f.not_determined.len()
        );
        for q in f
            .residuals
            .iter()
            .filter(|q| (q.fz - r.fnomin).abs() <= 1e-6 * r.fnomin)
        {
            let _ = writeln!(
                s,
                "  residual {} at FNOMIN: {:.4e} {} ({:.3e} of F_z{})",
                q.channel.name(),
                q.rms,
                q.channel.unit(),
                q.rms_normalised,
                if q.channel == crate::tire::Channel::Mz {
                    " R_0"
                } else {
                    ""
                }
            );
        }
    }
    s
}
