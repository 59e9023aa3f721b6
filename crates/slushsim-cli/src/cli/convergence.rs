//! `slushsim convergence [SCENARIO] --layers 9,18,36,72,144 --out DIR`: the
//! convergence study of [`slushsim::convergence`] (docs/model.md §15).

use std::path::PathBuf;

use anyhow::{Context, Result};

use slushsim::convergence::{ConvergenceResult, study};

/// Arguments of `slushsim convergence`.
#[derive(clap::Args)]
pub struct ConvergenceArgs {
    /// Scenario file (default: the built-in reference).
    scenario: Option<PathBuf>,
    /// Layer counts N, strictly increasing; the observed order needs three
    /// levels in a constant ratio (docs/model.md §15: doubling).
    #[arg(long, value_delimiter = ',', default_value = "9,18,36,72,144")]
    layers: Vec<usize>,
    /// Output directory: convergence.json, convergence.csv, figures/.
    #[arg(long, default_value = "convergence")]
    out: PathBuf,
    /// Set a scenario key, SECTION.KEY=VALUE (repeatable), e.g. column.formulation=consistent.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Do not draw DIR/figures.
    #[arg(long)]
    no_figures: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs the study and writes its files.
pub fn run(a: ConvergenceArgs) -> Result<()> {
    let (sc, name) = super::load_scenario(a.scenario.as_deref(), &a.set)?;
    if a.out.exists() && !a.out.is_dir() {
        anyhow::bail!("--out {} exists and is not a directory", a.out.display());
    }
    let r = study(&sc, &name, &a.layers)
        .with_context(|| format!("convergence study of {name} failed; nothing was written"))?;
    let figures = slushsim::output::convergence::write_convergence(&a.out, &r, !a.no_figures)?;
    if !a.quiet {
        print_table(&name, &r);
        outln!(
            "  wrote {0}/convergence.json, {0}/convergence.csv{1}",
            a.out.display(),
            if figures > 0 {
                format!(" and {figures} figures in {}/figures", a.out.display())
            } else {
                String::new()
            }
        );
    }
    Ok(())
}

fn print_table(name: &str, r: &ConvergenceResult) {
    let f = match r.formulation {
        slushsim::model::Formulation::Paper => "paper",
        slushsim::model::Formulation::Consistent => "consistent",
    };
    outln!("slushsim convergence: {name}, column.formulation = \"{f}\"");
    let mut head = format!("  {:<26}", "metric [unit]");
    for l in &r.levels {
        head.push_str(&format!(" {:>12}", format!("N={}", l.layers)));
    }
    head.push_str(&format!(
        " {:>7} {:>12} {:>16}",
        "order",
        "N->inf",
        format!("error N={}", r.own_layers)
    ));
    outln!("{head}");
    let num = |x: f64| {
        if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
            format!("{x:.4e}")
        } else {
            format!("{x:.6}")
        }
    };
    let opt = |v: Option<f64>| v.map_or("-".to_string(), num);
    for m in &r.metrics {
        let mut row = format!("  {:<26}", format!("{} [{}]", m.metric.name(), m.unit));
        for v in &m.values {
            row.push_str(&format!(" {:>12}", num(*v)));
        }
        row.push_str(&format!(
            " {:>7} {:>12} {:>16}",
            m.order.map_or("-".to_string(), |p| format!("{p:.2}")),
            opt(m.richardson),
            opt(m.own_error)
        ));
        outln!("{row}");
    }
    let walls: Vec<String> = r
        .levels
        .iter()
        .map(|l| format!("N={}: {} steps, {:.3} s", l.layers, l.steps, l.solve_wall_s))
        .collect();
    outln!("  runs: {}", walls.join("; "));
    outln!("  {}", r.verdict);
}
