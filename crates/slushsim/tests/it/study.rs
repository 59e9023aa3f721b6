//! Studies on known answers (issue 29), through the study machinery with a
//! cheap stand-in for the model ([`slushsim::study::execute_with`]): the
//! Sobol' indices of the Ishigami and G functions, the marginals and strata
//! of a Latin-hypercube plan, and the restart and merge bookkeeping of a
//! study whose completed points are not a prefix.

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Mutex;

use slushsim::study::analysis::{MetricIndices, Sensitivity};
use slushsim::study::{
    ExecOptions, Plan, Quiet, Shard, StudyError, execute_with, finish_if_complete, load, merge,
    metric_names, plan_from_text, point_row,
};

use crate::tempdir;

fn plan(text: &str) -> Plan {
    plan_from_text(text, "test.toml", Path::new("")).unwrap()
}

/// The row of point `i`: `f` of its parameter values as the first metric
/// (`peak_force_coefficient`); the others 0 (their Sobol' indices are then
/// skipped as undefined, which keeps the analysis cheap), or with
/// `every_column` each `f` times its column number, so that rows differ
/// from metric to metric.
fn stand_in_row(
    plan: &Plan,
    i: usize,
    f: &dyn Fn(&[f64]) -> f64,
    every_column: bool,
) -> (String, bool) {
    let y = f(&plan.numeric(i));
    let v: Vec<f64> = (0..metric_names(plan.layers).len())
        .map(|c| match (c, every_column) {
            (0, _) => y,
            (_, true) => y * (c + 1) as f64,
            (_, false) => 0.0,
        })
        .collect();
    point_row(plan, i, Ok(&v))
}

/// Runs every point of `plan` with the stand-in `f` into `dir` and finishes
/// the study; the Sobol' indices of `peak_force_coefficient` (= f).
fn sobol_study(
    plan: &Plan,
    dir: &Path,
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    every_column: bool,
) -> MetricIndices {
    let point = |p: &Plan, i: usize, _: &Path| stand_in_row(p, i, f, every_column);
    let o = execute_with(plan, dir, &ExecOptions::default(), &Quiet, &point).unwrap();
    assert_eq!((o.ran, o.failures), (plan.len(), 0));
    finish_if_complete(plan, dir, &o)
        .unwrap()
        .expect("complete");
    let s: Sensitivity = load(dir).unwrap().sensitivity.expect("a sobol design");
    s.metrics
        .into_iter()
        .find(|m| m.metric == "peak_force_coefficient")
        .unwrap()
}

/// `[[parameter]]` tables of `k` uniform parameters on [low, high], on
/// real-valued scenario keys (the stand-in never builds the scenario).
fn uniform_parameters(k: usize, low: f64, high: f64) -> String {
    const KEYS: [&str; 8] = [
        "friction.mu_v0",
        "friction.mu_v1",
        "friction.gamma_v",
        "friction.mu_p0",
        "friction.mu_p1",
        "friction.gamma_p",
        "viscosity.mu0",
        "viscosity.a",
    ];
    KEYS[..k]
        .iter()
        .map(|key| {
            format!(
                "[[parameter]]\nkey = \"{key}\"\ndistribution = \"uniform\"\nlow = {low:?}\nhigh = {high:?}\n"
            )
        })
        .collect()
}

fn ishigami(x: &[f64]) -> f64 {
    let (a, b) = (7.0, 0.1);
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// Exact Ishigami indices (a = 7, b = 0.1): V1 = (1 + bπ⁴/5)²/2,
/// V2 = a²/8, V13 = 8b²π⁸/225, V3 = V12 = V23 = 0.
fn ishigami_exact() -> ([f64; 3], [f64; 3], f64) {
    let (a, b) = (7.0f64, 0.1f64);
    let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * PI.powi(8) / 225.0;
    let v = v1 + v2 + v13;
    (
        [v1 / v, v2 / v, 0.0],
        [(v1 + v13) / v, v2 / v, v13 / v],
        v13 / v,
    )
}

/// Tolerance of an index estimate at n = 2^12 base samples: 0.05, twice
/// the largest standard error of these estimators on independent draws
/// (Ishigami's S13, whose 95 % bootstrap half-width is 0.049 here, ST1
/// 0.041, every other ≤ 0.035). The scrambled Sobol' design does better:
/// the largest error of the 30 estimates below is 0.015.
const TOL: f64 = 0.05;

fn check(what: &str, e: &slushsim::study::sensitivity::Estimate, exact: f64) {
    eprintln!(
        "{what} = {:.4} [{:.4}, {:.4}], exact {exact:.4}: error {:+.4}, half-width {:.4}",
        e.value,
        e.low,
        e.high,
        e.value - exact,
        (e.high - e.low) / 2.0
    );
    assert!(
        e.holds(exact),
        "{what} = {:.4} [{:.4}, {:.4}] does not hold the exact {exact:.4}",
        e.value,
        e.low,
        e.high
    );
    assert!(
        (e.value - exact).abs() < TOL,
        "{what} = {:.4}, exact {exact:.4}: off by more than {TOL}",
        e.value
    );
}

/// Ishigami (a = 7, b = 0.1), x_j ~ U(−π, π), through a sobol study of
/// n = 4096 with second order: S1 = 0.3139, 0.4424, 0; ST = 0.5576,
/// 0.4424, 0.2437; S13 = 0.2437, S12 = S23 = 0; V = 13.845.
#[test]
fn ishigami_indices_through_a_study() {
    let dir = tempdir();
    let text = format!(
        "[design]\nkind = \"sobol\"\nn = 4096\nseed = 3\nsecond_order = true\n[analysis]\nbootstrap = 500\n{}",
        uniform_parameters(3, -PI, PI)
    );
    let p = plan(&text);
    assert_eq!(p.len(), 4096 * 8);
    let m = sobol_study(&p, dir.path(), &ishigami, false);
    let (first, total, s13) = ishigami_exact();
    let ind = &m.indices;
    assert_eq!(ind.samples_used, 4096);
    let v = 7.0f64.powi(2) / 8.0 + 0.1 * PI.powi(4) / 5.0 + 0.01 * PI.powi(8) / 18.0 + 0.5;
    assert!(
        (ind.variance / v - 1.0).abs() < 0.02,
        "variance {} vs {v}",
        ind.variance
    );
    for j in 0..3 {
        check(&format!("S1_{}", j + 1), &ind.first[j], first[j]);
        check(&format!("ST_{}", j + 1), &ind.total[j], total[j]);
    }
    let second = ind.second.as_ref().unwrap();
    for (j, l, e) in second {
        let exact = if (*j, *l) == (0, 2) { s13 } else { 0.0 };
        check(&format!("S2_{}{}", j + 1, l + 1), e, exact);
    }
    // the csv table carries the same numbers
    let csv = std::fs::read_to_string(dir.path().join("sensitivity.csv")).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with("peak_force_coefficient,friction.mu_v1,"))
        .unwrap();
    let s1: f64 = row.split(',').nth(2).unwrap().parse().unwrap();
    assert_eq!(s1, ind.first[1].value);
}

/// Sobol' G function g = Π (|4x_j − 2| + a_j)/(1 + a_j), x_j ~ U(0, 1):
/// V_j = 1/(3(1 + a_j)²), V = Π(1 + V_j) − 1, S_j = V_j/V,
/// S_Tj = V_j Π_{l≠j}(1 + V_l)/V.
#[test]
fn sobol_g_function_indices_through_a_study() {
    let a = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0];
    let g = |x: &[f64]| -> f64 {
        x.iter()
            .zip(a)
            .map(|(x, a)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a))
            .product()
    };
    let vj: Vec<f64> = a
        .iter()
        .map(|a| 1.0 / (3.0 * (1.0 + a) * (1.0 + a)))
        .collect();
    let v = vj.iter().map(|v| 1.0 + v).product::<f64>() - 1.0;
    let dir = tempdir();
    let text = format!(
        "[design]\nkind = \"sobol\"\nn = 4096\nseed = 5\n[analysis]\nbootstrap = 500\n{}",
        uniform_parameters(6, 0.0, 1.0)
    );
    let m = sobol_study(&plan(&text), dir.path(), &g, false);
    let ind = &m.indices;
    assert!(
        (ind.variance / v - 1.0).abs() < 0.03,
        "{} vs {v}",
        ind.variance
    );
    for j in 0..6 {
        let others: f64 = (0..6).filter(|&l| l != j).map(|l| 1.0 + vj[l]).product();
        check(&format!("S1_{}", j + 1), &ind.first[j], vj[j] / v);
        check(&format!("ST_{}", j + 1), &ind.total[j], vj[j] * others / v);
    }
    // the ranking the function is built for: x1 most, x5 and x6 least
    assert!(ind.total[0].value > ind.total[1].value && ind.total[1].value > ind.total[2].value);
    assert!(ind.total[4].value < 0.001 && ind.total[5].value < 0.001);
}

/// Φ of the standard normal, from `erf`.
fn phi(z: f64) -> f64 {
    0.5 * (1.0 + libm::erf(z / std::f64::consts::SQRT_2))
}

/// A Latin-hypercube plan of four parameters with four distributions: each
/// value taken back through its distribution's CDF (written here) gives a
/// u whose stratum ⌊u·n⌋ holds exactly one point of each dimension, and the
/// dimensions are independent (Spearman's ρ within 4/√(n − 1)).
#[test]
fn an_lhs_plan_fills_every_stratum_of_every_distribution_once() {
    let n = 500;
    let text = format!(
        "[design]\nkind = \"lhs\"\nn = {n}\nseed = 4\n\
         [[parameter]]\nkey = \"friction.mu_v0\"\ndistribution = \"uniform\"\nlow = 0.2\nhigh = 0.4\n\
         [[parameter]]\nkey = \"viscosity.mu0\"\ndistribution = \"log_uniform\"\nlow = 10.0\nhigh = 1000.0\n\
         [[parameter]]\nkey = \"friction.gamma_v\"\ndistribution = \"normal\"\nmean = 0.5\nsd = 0.1\nlow = 0.4\nhigh = 0.8\n\
         [[parameter]]\nkey = \"viscosity.b\"\ndistribution = \"normal\"\nmean = 0.5\nsd = 0.05\n"
    );
    let p = plan(&text);
    assert_eq!(p.len(), n);
    let (t0, t1) = (phi((0.4 - 0.5) / 0.1), phi((0.8 - 0.5) / 0.1));
    let cdfs: [&dyn Fn(f64) -> f64; 4] = [
        &|x| (x - 0.2) / 0.2,
        &|x| (x / 10.0).ln() / 100f64.ln(),
        &|x| (phi((x - 0.5) / 0.1) - t0) / (t1 - t0),
        &|x| phi((x - 0.5) / 0.05),
    ];
    let mut u = vec![vec![0.0; n]; 4];
    for (j, cdf) in cdfs.iter().enumerate() {
        let mut count = vec![0usize; n];
        for i in 0..n {
            u[j][i] = cdf(p.numeric(i)[j]);
            let m = (u[j][i] * n as f64).floor();
            assert!(
                m >= 0.0 && m < n as f64,
                "{}: u = {}",
                p.parameters[j].key,
                u[j][i]
            );
            count[m as usize] += 1;
        }
        let bad: Vec<usize> = (0..n).filter(|&m| count[m] != 1).collect();
        assert!(
            bad.is_empty(),
            "{}: strata without exactly one point: {bad:?}",
            p.parameters[j].key
        );
    }
    let ranks = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        for (rank, &i) in idx.iter().enumerate() {
            r[i] = rank as f64;
        }
        r
    };
    let bound = 4.0 / (n as f64 - 1.0).sqrt();
    for j in 0..4 {
        for l in j + 1..4 {
            let (a, b) = (ranks(&u[j]), ranks(&u[l]));
            let d2: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
            let nf = n as f64;
            let rho = 1.0 - 6.0 * d2 / (nf * (nf * nf - 1.0));
            assert!(
                rho.abs() < bound,
                "ρ({j}, {l}) = {rho:.3}, bound {bound:.3}"
            );
        }
    }
}

/// A small sobol study (n = 16, k = 2: 64 points) and its complete rows,
/// run with a stand-in into a directory of its own.
fn reference_study() -> (Plan, tempfile::TempDir, String) {
    let p = plan(&format!(
        "[design]\nkind = \"sobol\"\nn = 16\n[analysis]\nbootstrap = 20\n{}",
        uniform_parameters(2, 0.0, 1.0)
    ));
    let dir = tempdir();
    let f = |x: &[f64]| x[0] + 2.0 * x[1] * x[1];
    sobol_study(&p, dir.path(), &f, true);
    let rows = std::fs::read_to_string(dir.path().join("runs.csv")).unwrap();
    (p, dir, rows)
}

/// Runs `plan` into `dir` (`shard` of it), recording which points ran.
fn resume(plan: &Plan, dir: &Path, shard: Option<Shard>) -> (Vec<usize>, usize) {
    let ran = Mutex::new(Vec::new());
    let f = |x: &[f64]| x[0] + 2.0 * x[1] * x[1];
    let point = |p: &Plan, i: usize, _: &Path| {
        ran.lock().unwrap().push(i);
        stand_in_row(p, i, &f, true)
    };
    let opts = ExecOptions {
        shard,
        threads: Some(2),
    };
    let o = execute_with(plan, dir, &opts, &Quiet, &point).unwrap();
    let mut ran = ran.into_inner().unwrap();
    ran.sort();
    assert_eq!(o.ran, ran.len());
    (ran, o.already_done)
}

/// The header and the rows of `indices` (in that order) of complete rows text.
fn rows_of(rows: &str, indices: &[usize]) -> String {
    let mut lines = rows.lines();
    let mut s = format!("{}\n", lines.next().unwrap());
    let all: Vec<&str> = lines.collect();
    for &i in indices {
        s.push_str(all[i]);
        s.push('\n');
    }
    s
}

/// A study whose completed points are not a prefix (rows finished out of
/// order by parallel workers, the last one cut off mid-line by a kill)
/// restarts with exactly the missing points, and its finished runs.csv is
/// the one of an uninterrupted run.
#[test]
fn a_restart_runs_exactly_the_missing_points() {
    let (p, full, rows) = reference_study();
    let dir = tempdir();
    std::fs::copy(full.path().join("plan.json"), dir.path().join("plan.json")).unwrap();
    let done = [5, 0, 17, 3, 40, 41, 63, 12];
    let mut text = rows_of(&rows, &done);
    text.push_str("9,0.5,0.2"); // an incomplete last line: point 9 is not done
    std::fs::write(dir.path().join("runs.csv"), text).unwrap();
    let (ran, already) = resume(&p, dir.path(), None);
    let done: BTreeSet<usize> = done.into_iter().collect();
    let missing: Vec<usize> = (0..p.len()).filter(|i| !done.contains(i)).collect();
    assert_eq!(ran, missing);
    assert_eq!(already, done.len());
    let o = execute_with(
        &p,
        dir.path(),
        &ExecOptions::default(),
        &Quiet,
        &|_: &Plan, i: usize, _: &Path| panic!("point {i} ran again"),
    )
    .unwrap();
    assert_eq!((o.ran, o.already_done), (0, p.len()));
    finish_if_complete(&p, dir.path(), &o).unwrap().unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("runs.csv")).unwrap(),
        rows
    );
}

/// Three shards, each stopped with a scattered set of its points done (one
/// with none): each restarts with exactly its own missing points, and the
/// merge gives the rows and the indices of a single-process run.
#[test]
fn sharded_restarts_run_exactly_their_missing_points_and_merge_to_the_whole() {
    let (p, full, rows) = reference_study();
    let dir = tempdir();
    std::fs::copy(full.path().join("plan.json"), dir.path().join("plan.json")).unwrap();
    std::fs::create_dir_all(dir.path().join("shards")).unwrap();
    let done: [&[usize]; 3] = [&[9, 0, 30, 60], &[], &[5, 62, 2, 35]];
    for (k, d) in done.iter().enumerate() {
        let name = dir.path().join(format!("shards/{k}-of-3.csv"));
        std::fs::write(name, rows_of(&rows, d)).unwrap();
    }
    for (k, d) in done.iter().enumerate() {
        let (ran, already) = resume(&p, dir.path(), Some(Shard::new(k, 3).unwrap()));
        let want: Vec<usize> = (0..p.len())
            .filter(|i| i % 3 == k && !d.contains(i))
            .collect();
        assert_eq!(ran, want, "shard {k}");
        assert_eq!(already, d.len(), "shard {k}");
    }
    let m = merge(dir.path()).unwrap();
    assert_eq!(m.shards, 3);
    assert_eq!((m.info.ok, m.info.failed, m.info.points), (64, 0, 64));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("runs.csv")).unwrap(),
        rows
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("sensitivity.csv")).unwrap(),
        std::fs::read_to_string(full.path().join("sensitivity.csv")).unwrap()
    );
}

/// A design point in two shard files (the same row copied, or the point
/// run again under another shard count's file) is an error of the merge
/// that names the point and both files, never a row counted twice.
#[test]
fn a_point_in_two_shard_files_is_an_error_of_the_merge() {
    let (p, full, rows) = reference_study();
    for changed in [false, true] {
        let dir = tempdir();
        std::fs::copy(full.path().join("plan.json"), dir.path().join("plan.json")).unwrap();
        std::fs::create_dir_all(dir.path().join("shards")).unwrap();
        for k in 0..2 {
            let mine: Vec<usize> = (0..p.len()).filter(|i| i % 2 == k).collect();
            let mut text = rows_of(&rows, &mine);
            if k == 1 {
                // point 6 of shard 0, also in shard 1's file
                let mut line = rows.lines().nth(1 + 6).unwrap().to_string();
                if changed {
                    line = line.replacen(",ok,", ",solver,", 1);
                }
                text.push_str(&line);
                text.push('\n');
            }
            std::fs::write(dir.path().join(format!("shards/{k}-of-2.csv")), text).unwrap();
        }
        let e = match merge(dir.path()) {
            Ok(m) => panic!(
                "the merge accepted point 6 twice: {} rows for {} points",
                m.info.ok + m.info.failed,
                m.info.points
            ),
            Err(e) => e,
        };
        let msg = e.to_string();
        match e {
            StudyError::Duplicate { index, files, .. } => {
                assert_eq!(index, 6, "{msg}");
                assert!(
                    files.contains("0-of-2.csv") && files.contains("1-of-2.csv"),
                    "{msg}"
                );
            }
            other => panic!("not a duplicate error: {other}"),
        }
        assert!(
            msg.contains("design point 6 is in more than one file"),
            "{msg}"
        );
        assert!(!dir.path().join("runs.csv").exists() && !dir.path().join("study.json").exists());
    }
}

/// The guide's way to a faster study (performance.md, "Studies"): an inline
/// `[solver]` section sets the tolerance of every run, and at rtol 1e-7 the
/// peak F_T/F_n and the heats of the bench's corners (the lowest and
/// highest column and drum speed) stay within 1e-6 of the converged values
/// (rtol 1e-11), the peak's time within 1 ms, while the runs take fewer
/// steps than at the default.
#[test]
fn a_study_at_rtol_1e_7_keeps_its_peak_and_heats_within_1e_6_of_the_converged_ones() {
    let study = |rtol: &str| {
        plan(&format!(
            "[run]\noutput_interval = 0.1\n[design]\nkind = \"grid\"\n\
             [[parameter]]\nkey = \"column.height_initial\"\nvalues = [0.02, 0.06]\n\
             [[parameter]]\nkey = \"drive.drum_speed\"\nvalues = [8.0, 20.0]\n\
             [solver]\nrtol = {rtol}\n"
        ))
    };
    let names = metric_names(9);
    let col = |n: &str| names.iter().position(|x| x.0 == n).unwrap();
    let metrics_of = |p: &Plan, i: usize| {
        let sc = p.scenario(i).unwrap();
        let model = sc.build("test").unwrap();
        slushsim::study::metrics(&sc, &model, 9, false, std::time::Instant::now())
            .unwrap()
            .values
    };
    let (fast, converged, default) = (study("1e-7"), study("1e-11"), study("1e-8"));
    assert_eq!(fast.len(), 4);
    for i in 0..fast.len() {
        assert_eq!(fast.scenario(i).unwrap().solver.rtol(), 1e-7);
        let (a, b, d) = (
            metrics_of(&fast, i),
            metrics_of(&converged, i),
            metrics_of(&default, i),
        );
        for m in [
            "peak_force_coefficient",
            "friction_heat",
            "contact_heat",
            "heat_layer_1",
            "heat_layer_9",
        ] {
            let rel = (a[col(m)] - b[col(m)]).abs() / b[col(m)].abs();
            assert!(
                rel < 1e-6,
                "point {i}: {m} {} against {}",
                a[col(m)],
                b[col(m)]
            );
        }
        // the peak sits on a flat maximum: its time and slip are looser
        assert!((a[col("peak_time")] - b[col("peak_time")]).abs() < 1e-3);
        assert!((a[col("peak_slip")] - b[col("peak_slip")]).abs() < 1e-4);
        assert!(
            a[col("steps")] < d[col("steps")],
            "point {i}: {} steps at 1e-7, {} at 1e-8",
            a[col("steps")],
            d[col("steps")]
        );
    }
}
