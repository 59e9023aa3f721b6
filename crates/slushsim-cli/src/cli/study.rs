//! `slushsim study`: run a study file (all cores, or one shard), print the
//! template, merge shards; and the report of a study directory. A thin
//! front over [`slushsim::study`].

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};

use slushsim::output::write_atomic;
use slushsim::study::{self, Finished, Progress, Shard, StudyInfo, TEMPLATE, shard_from_env};

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    command: Option<StudyCommand>,
    /// Study file (TOML); `slushsim study template` prints a commented example.
    #[arg(required = true)]
    plan: Option<PathBuf>,
    /// Study directory (created if missing; the same command resumes an interrupted study).
    #[arg(long, default_value = "study")]
    out: PathBuf,
    /// Run only shard K of N (0 ≤ K < N): the design points with index mod N = K,
    /// into DIR/shards/K-of-N.csv. Default: from SLURM_ARRAY_TASK_ID/COUNT or
    /// JOB_COMPLETION_INDEX with --shard-count, else every point.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Number of shards N for a Kubernetes Indexed Job (JOB_COMPLETION_INDEX gives K).
    #[arg(long, value_name = "N")]
    shard_count: Option<usize>,
    /// Worker threads [default: one per core].
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors (and no progress bar).
    #[arg(long, short)]
    quiet: bool,
    /// Do not draw DIR/figures at the end.
    #[arg(long)]
    no_figures: bool,
}

#[derive(Subcommand)]
enum StudyCommand {
    /// Print a commented example study file.
    Template {
        /// Write it to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Merge DIR/shards/*.csv into DIR/runs.csv (every design point exactly once), then analyse.
    Merge {
        /// Study directory.
        dir: PathBuf,
        /// Do not draw DIR/figures.
        #[arg(long)]
        no_figures: bool,
        #[arg(long, short)]
        quiet: bool,
    },
}

/// Progress bar: done/total, failures, ETA (on a terminal only).
pub(crate) struct Bar {
    bar: Option<indicatif::ProgressBar>,
    failed: AtomicUsize,
}

impl Bar {
    /// A bar of `len` runs, drawn on stderr when `show`.
    pub(crate) fn new(len: usize, show: bool) -> Bar {
        Bar {
            bar: show.then(|| {
                let b = indicatif::ProgressBar::with_draw_target(
                    Some(len as u64),
                    indicatif::ProgressDrawTarget::stderr(),
                );
                b.set_style(
                    indicatif::ProgressStyle::with_template(
                        "  {bar:40} {pos}/{len} runs, {msg}, elapsed {elapsed}, remaining ~{eta}",
                    )
                    .expect("valid template"),
                );
                b
            }),
            failed: AtomicUsize::new(0),
        }
    }

    /// Clears the bar.
    pub(crate) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Progress for Bar {
    fn start(&self, total: usize, done: usize, failed: usize) {
        self.failed.store(failed, Ordering::Relaxed);
        if let Some(b) = &self.bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
            b.reset_eta();
            b.set_message(format!("{failed} failed"));
        }
    }
    fn cancelled(&self) -> bool {
        super::interrupted()
    }
    fn run_done(&self, ok: bool) {
        let f = if ok {
            self.failed.load(Ordering::Relaxed)
        } else {
            self.failed.fetch_add(1, Ordering::Relaxed) + 1
        };
        if let Some(b) = &self.bar {
            b.inc(1);
            if !ok {
                b.set_message(format!("{f} failed"));
            }
        }
    }
}

pub fn run(a: StudyArgs) -> Result<()> {
    match a.command {
        Some(StudyCommand::Template { out: None }) => {
            out!("{TEMPLATE}");
            Ok(())
        }
        Some(StudyCommand::Template { out: Some(p) }) => write_atomic(&p, TEMPLATE.as_bytes())
            .with_context(|| format!("cannot write {}", p.display())),
        Some(StudyCommand::Merge {
            dir,
            no_figures,
            quiet,
        }) => {
            let m = study::merge(&dir)?;
            if !quiet {
                outln!(
                    "slushsim study merge: {} shards, {} design points",
                    m.shards,
                    m.info.points
                );
            }
            print_info(&dir, &m.info, quiet);
            if !no_figures {
                draw(&dir, quiet)?;
            }
            Ok(())
        }
        None => run_plan(a),
    }
}

fn run_plan(a: StudyArgs) -> Result<()> {
    let path = a.plan.clone().context("a study file is required")?;
    let plan = study::plan_from_file(&path)?;
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s)?),
        None => shard_from_env(|k| std::env::var(k).ok(), a.shard_count)?,
    };
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = Bar::new(plan.len(), show);
    super::catch_interrupts();
    let mut w = study::open(&plan, &a.out, shard)?;
    if !a.quiet {
        // on a terminal or not: a log shows what started
        print_start(&path, &a.out, shard, plan.len(), &w.outcome());
    }
    let r = study::run_local(&mut w, a.threads, &bar).and_then(|()| study::complete(&w));
    bar.finish();
    let r = r?;
    if !a.quiet {
        print_ran(r.outcome());
    }
    match r {
        Finished::Shard(o) => {
            if !a.quiet {
                outln!(
                    "  wrote {}; when every shard is done: slushsim study merge {}",
                    o.rows_file.display(),
                    a.out.display()
                );
            }
        }
        Finished::Complete { info, .. } => {
            print_info(&a.out, &info, a.quiet);
            if !a.no_figures {
                draw(&a.out, a.quiet)?;
            }
        }
    }
    Ok(())
}

/// Whether `e` is an interrupted study (exit code 130, its message says
/// what was kept).
pub fn is_interrupted(e: &anyhow::Error) -> bool {
    matches!(
        e.downcast_ref::<study::StudyError>(),
        Some(study::StudyError::Interrupted { .. })
    )
}

/// What starts: the plan, its points, the rows resumed, a stale lock replaced.
fn print_start(
    path: &Path,
    out: &Path,
    shard: Option<Shard>,
    total: usize,
    o: &study::ExecOutcome,
) {
    let what = shard.map_or_else(String::new, |s| format!(" shard {}/{}", s.k, s.n));
    outln!(
        "slushsim study{what}: {} ({} design points{}) into {}",
        path.display(),
        o.points,
        if shard.is_some() {
            format!(" of {}", total)
        } else {
            String::new()
        },
        out.display()
    );
    if let Some(h) = &o.recovered_lock {
        outln!(
            "  removed the stale lock of {}, which no longer runs",
            h.describe()
        );
    }
    if o.already_done > 0 || o.dropped_bytes > 0 {
        outln!(
            "  resumed: {} already done{}",
            o.already_done,
            if o.dropped_bytes > 0 {
                format!(
                    ", dropped an incomplete last line ({} bytes)",
                    o.dropped_bytes
                )
            } else {
                String::new()
            }
        );
    }
}

/// What the invocation ran.
fn print_ran(o: &study::ExecOutcome) {
    outln!(
        "  ran {} in {:.2} s ({:.1} runs/s), {} failed in all",
        o.ran,
        o.wall_s,
        o.ran as f64 / o.wall_s.max(1e-9),
        o.failures
    );
}

/// The finished study's counts and failures (not with `quiet`), then its
/// warnings on standard error in any case (`-q` prints "nothing but errors
/// and warnings").
fn print_info(dir: &Path, i: &StudyInfo, quiet: bool) {
    if !quiet {
        print_counts(dir, i);
    }
    super::print_warnings(&i.warnings);
}

fn print_counts(dir: &Path, i: &StudyInfo) {
    outln!(
        "  {} ok, {} failed; wrote {}/runs.csv and study.json{}",
        i.ok,
        i.failed,
        dir.display(),
        if i.sensitivity {
            ", sensitivity.csv and sensitivity.json"
        } else {
            ""
        }
    );
    for f in i.failures.iter().take(5) {
        outln!("  run {} {}: {}", f.index, f.status, f.error);
    }
    if i.failures.len() > 5 {
        outln!("  … {} more failures in runs.csv", i.failures.len() - 5);
    }
}

fn draw(dir: &Path, quiet: bool) -> Result<()> {
    let (_, k) = study::draw_figures(dir)?;
    if !quiet {
        outln!(
            "  drew {k} figures into {} (PNG and SVG)",
            dir.join("figures").display()
        );
    }
    Ok(())
}

/// `slushsim report DIR` on a study directory.
pub fn report(dir: &Path) -> Result<()> {
    let path = study::write_report(dir)?;
    outln!("slushsim report: wrote {} (study)", path.display());
    Ok(())
}
