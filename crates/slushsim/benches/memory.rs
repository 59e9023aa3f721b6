//! Peak memory of a run of 1e6 output samples (issue 7, item 7):
//! `cargo bench --bench memory`.
//!
//! The reference scenario (14 s) sampled every 1.4e-5 s gives 1 000 001
//! rows of 68 columns (about 1.3 GB of CSV, written to a temporary
//! directory and removed). First the way `slushsim run` does it, streamed
//! (CSV to disk as produced, the figures' bounded decimated copy, the
//! claims' bounded state); then, for comparison, the same run held in a
//! `Recorder` in memory. The figure printed is the process's peak resident
//! set (getrusage `ru_maxrss`) after each.

use std::time::Instant;

use slushsim::model::{Model, ModelParams};
use slushsim::output::stream::{CsvStream, FigureData};
use slushsim::run::{Observers, Recorder, RunOptions, run};
use slushsim::solver::SolverOptions;

fn max_rss_mb() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    u.ru_maxrss as f64 / 1024.0 // kB on Linux
}

fn main() {
    let opts = RunOptions {
        duration: 14.0,
        output_interval: 1.4e-5,
    };
    let model = Model::new(ModelParams::default(), opts.duration).unwrap();
    let so = SolverOptions::default();
    let base = max_rss_mb();
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    let mut csv = CsvStream::create(&dir.path().join("timeseries.csv"), 9, Vec::new()).unwrap();
    let mut figs = FigureData::new(9, Vec::new());
    let res = run(
        &model,
        &opts,
        &so,
        &mut Observers(vec![&mut csv, &mut figs]),
    )
    .unwrap();
    let bytes = csv.finish().unwrap();
    let kept = figs.columns().len();
    let streamed = max_rss_mb();
    println!(
        "streamed: {} samples, {:.2} GB of CSV, {} rows kept for the figures, {:.1} s; peak RSS {:.1} MB \
         (before the run {:.1} MB)",
        res.samples,
        bytes as f64 / 1e9,
        kept,
        start.elapsed().as_secs_f64(),
        streamed,
        base
    );
    drop(dir);
    let start = Instant::now();
    let mut rec = Recorder::default();
    let res = run(&model, &opts, &so, &mut rec).unwrap();
    println!(
        "in memory (Recorder): {} samples, {:.1} s; peak RSS {:.1} MB",
        res.samples,
        start.elapsed().as_secs_f64(),
        max_rss_mb()
    );
}
