//! `slushsim tire-test`: the virtual tire test of a scenario (its
//! `[tire_test]` matrix) on all cores or one shard, the merge of the shards,
//! the MF 6.1 fit and its files. A thin front over [`slushsim::tiretest`].

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use slushsim::study::{Shard, shard_from_env};
use slushsim::tire::{Mf61, read_tir};
use slushsim::tiretest::{self, TireTestError, TireTestOptions, TireTestOutcome, TireTestResult};

#[derive(Args)]
pub struct TireTestArgs {
    /// Scenario file (TOML), its [tire_test] section the matrix [default: the
    /// built-in reference and the default matrix].
    scenario: Option<PathBuf>,
    /// Test directory (created if missing; the same command resumes an
    /// interrupted test): the rows of a study, tire.tir, tire_test.csv,
    /// tire_test.json, figures/, report.html.
    #[arg(long, default_value = "tire_test")]
    out: PathBuf,
    /// An MF 6.1 tire file to plot beside the fit (a measured one, say).
    #[arg(long, value_name = "FILE.tir")]
    compare: Option<PathBuf>,
    /// Run only shard K of N (0 ≤ K < N) into DIR/shards/K-of-N.csv. Default:
    /// from SLURM_ARRAY_TASK_ID/COUNT or JOB_COMPLETION_INDEX with
    /// --shard-count, else every condition.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    shard: Option<String>,
    /// Number of shards N for a Kubernetes Indexed Job (JOB_COMPLETION_INDEX gives K).
    #[arg(long, value_name = "N", conflicts_with = "merge")]
    shard_count: Option<usize>,
    /// Merge DIR/shards/*.csv (every condition exactly once), then fit and write.
    #[arg(long)]
    merge: bool,
    /// Worker threads [default: one per core].
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors and warnings (and no progress bar).
    #[arg(long, short)]
    quiet: bool,
    /// Do not draw DIR/figures.
    #[arg(long)]
    no_figures: bool,
}

/// The tire to compare with, read and checked before anything runs.
fn load_compare(path: &Path) -> Result<Mf61> {
    let name = path.display().to_string();
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read --compare {name}"))?;
    let t = read_tir(&text, &name).with_context(|| format!("--compare {name}"))?;
    if t.do_not_use {
        eprintln!("slushsim: warning: --compare {name} is marked DO NOT USE AS IS");
    }
    Ok(t.tire)
}

/// A study error as itself (so an interrupt exits with 130 and its message).
fn lift(e: TireTestError) -> anyhow::Error {
    match e {
        TireTestError::Study(s) => s.into(),
        e => e.into(),
    }
}

pub fn run(a: TireTestArgs) -> Result<()> {
    let (sc, name) = super::load_scenario(a.scenario.as_deref(), &[])?;
    let compare = a.compare.as_deref().map(load_compare).transpose()?;
    let label = a
        .compare
        .as_ref()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let shard = match (&a.shard, a.merge) {
        (Some(s), _) => Some(Shard::parse(s)?),
        (None, false) => shard_from_env(|k| std::env::var(k).ok(), a.shard_count)?,
        (None, true) => None,
    };
    let opts = TireTestOptions {
        out: &a.out,
        shard,
        threads: a.threads,
        figures: !a.no_figures,
        compare: compare.as_ref().map(|t| (label.as_str(), t)),
    };
    let outcome = if a.merge {
        tiretest::merge(&sc, &name, &opts).map_err(lift)?
    } else {
        let t = tiretest::plan::plan(&sc, &tiretest::spec_of(&sc), &name)?;
        if !a.quiet {
            let what = shard.map_or_else(String::new, |s| format!(" shard {}/{}", s.k, s.n));
            outln!(
                "slushsim tire-test{what}: {} ({} conditions: {}) into {}",
                name,
                t.conditions.len(),
                t.spec.describe(),
                a.out.display()
            );
        }
        let show = !a.quiet && std::io::stderr().is_terminal();
        let bar = super::study::Bar::new(t.conditions.len(), show);
        super::catch_interrupts();
        let r = tiretest::run(&sc, &name, &opts, &bar);
        bar.finish();
        r.map_err(lift)?
    };
    match outcome {
        TireTestOutcome::Shard(o) => {
            if !a.quiet {
                outln!(
                    "  ran {} in {:.2} s, {} failed in all; wrote {}; when every shard is done: slushsim tire-test {} --out {} --merge",
                    o.ran,
                    o.wall_s,
                    o.failures,
                    o.rows_file.display(),
                    a.scenario
                        .as_ref()
                        .map_or_else(String::new, |p| p.display().to_string()),
                    a.out.display()
                );
            }
        }
        TireTestOutcome::Complete {
            result, written, ..
        } => report(&a, &result, &written),
    }
    Ok(())
}

fn report(a: &TireTestArgs, r: &TireTestResult, written: &[String]) {
    super::print_warnings(&r.warnings);
    for c in &r.cautions {
        eprintln!("slushsim: caution: {c}");
    }
    if let Some(e) = &r.fit_error {
        eprintln!("slushsim: error: no tire.tir: {e}");
    }
    if !a.quiet {
        out!("{}", tiretest::output::summary_text(r));
        let figs = written.iter().filter(|n| n.ends_with(".png")).count();
        let files: Vec<&String> = written
            .iter()
            .filter(|n| !n.starts_with("figures/"))
            .collect();
        outln!(
            "  wrote {} and {} figures into {}",
            files
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            figs,
            a.out.display()
        );
    }
}
