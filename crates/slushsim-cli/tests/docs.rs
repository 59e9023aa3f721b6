//! The documentation as a test (issue 27): every ```console example of
//! README.md and of every docs/guide/*.md chapter is run and its printed
//! output compared; the scenario chapter's key table is generated from the
//! text `slushsim scenario` prints; the output chapter names every column
//! and summary field the code writes, with the unit the code gives; the
//! version is the same everywhere. The block format is documented in
//! docs/guide/testing.md, "Examples that run".
//!
//! `SLUSHSIM_BLESS=1 cargo test --release --test docs` rewrites the
//! generated key table of docs/guide/scenarios.md instead of failing on it.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_slushsim");

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// README.md and every docs/guide/*.md, relative to the root, sorted.
fn documents() -> Vec<String> {
    let mut v = vec!["README.md".to_string()];
    let mut guide: Vec<String> = std::fs::read_dir(root().join("docs/guide"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/guide/{n}"))
        .collect();
    guide.sort();
    v.extend(guide);
    v
}

/// The documents whose shell blocks other than ```console may not hold a
/// `slushsim` command (every such command must be an example that runs).
const STRICT: &[&str] = &[
    "README.md",
    "docs/guide/getting-started.md",
    "docs/guide/scenarios.md",
    "docs/guide/outputs.md",
    "docs/guide/measurements.md",
    "docs/guide/studies.md",
    "docs/guide/rolling.md",
    "docs/guide/column.md",
    "docs/guide/melting.md",
    "docs/guide/performance.md",
    "docs/guide/testing.md",
];

/// One `$ ` command of a ```console block with what it must print.
#[derive(Debug)]
struct Example {
    /// 1-based line of the `$ ` in the document.
    line: usize,
    command: String,
    expected: Vec<String>,
    status: i32,
}

/// A fenced block: its info string, first line (1-based, of the fence) and lines.
struct Block {
    info: String,
    line: usize,
    lines: Vec<String>,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    // the open block and the length of its fence (a closing fence is at
    // least as long and has no info string, as in CommonMark)
    let mut cur: Option<(Block, usize)> = None;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim_start();
        let ticks = t.chars().take_while(|&c| c == '`').count();
        match cur.take() {
            None if ticks >= 3 => {
                cur = Some((
                    Block {
                        info: t[ticks..].trim().to_string(),
                        line: i + 1,
                        lines: Vec::new(),
                    },
                    ticks,
                ))
            }
            None => {}
            Some((b, n)) if ticks >= n && t[ticks..].trim().is_empty() => out.push(b),
            Some((mut b, n)) => {
                b.lines.push(l.to_string());
                cur = Some((b, n));
            }
        }
    }
    assert!(cur.is_none(), "a fenced block is not closed");
    out
}

/// The examples of a ```console block: `$ CMD` (a trailing `\` continues
/// on the next line), then the expected output, then optionally `? N`.
fn examples(b: &Block) -> Vec<Example> {
    let mut v: Vec<Example> = Vec::new();
    let mut continued = false;
    for (k, l) in b.lines.iter().enumerate() {
        let line = b.line + 1 + k;
        if continued {
            let e = v.last_mut().unwrap();
            e.command.push('\n');
            e.command.push_str(l);
            continued = l.ends_with('\\');
        } else if let Some(c) = l.strip_prefix("$ ") {
            v.push(Example {
                line,
                command: c.to_string(),
                expected: Vec::new(),
                status: 0,
            });
            continued = c.ends_with('\\');
        } else {
            let e = v.last_mut().unwrap_or_else(|| {
                panic!("line {line}: a console block must start with `$ `, found {l:?}")
            });
            match l.strip_prefix("? ").map(|s| s.trim().parse::<i32>()) {
                Some(Ok(code)) => e.status = code,
                _ => e.expected.push(l.trim_end().to_string()),
            }
        }
    }
    v
}

/// `pattern` with `[..]` matching any characters of one line.
fn line_matches(pattern: &str, line: &str) -> bool {
    let parts: Vec<&str> = pattern.split("[..]").collect();
    if parts.len() == 1 {
        return pattern == line;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !line.starts_with(first) || line.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &line[first.len()..];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    rest.ends_with(last)
}

/// `expected` against `actual`, a line `...` matching any number of lines.
fn lines_match(expected: &[String], actual: &[&str]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e == "..." => {
            (0..=actual.len()).any(|skip| lines_match(rest, &actual[skip..]))
        }
        Some((e, rest)) => {
            !actual.is_empty() && line_matches(e, actual[0]) && lines_match(rest, &actual[1..])
        }
    }
}

/// A work directory for one document: empty but for `examples/` (a link
/// to the repository's), so that paths read as they do in a checkout.
fn workdir() -> tempfile::TempDir {
    let d = tempfile::Builder::new()
        .prefix("slushsim-docs-")
        .tempdir()
        .unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(root().join("examples"), d.path().join("examples")).unwrap();
    d
}

/// Runs one example in `dir` with `slushsim` on the PATH; the failure, if any.
fn run_example(doc: &str, dir: &Path, e: &Example) -> Option<String> {
    let bin_dir = Path::new(BIN).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let script = e.command.replace("\\\n", " ");
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("exec 2>&1; {script}"))
        .current_dir(dir)
        .env("PATH", path)
        .env("LC_ALL", "C")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let mut actual: Vec<&str> = text.lines().map(str::trim_end).collect();
    while actual.last() == Some(&"") {
        actual.pop();
    }
    let mut expected = e.expected.clone();
    while expected.last().is_some_and(|l| l.is_empty()) {
        expected.pop();
    }
    let status = out.status.code().unwrap_or(-1);
    if status == e.status && lines_match(&expected, &actual) {
        return None;
    }
    Some(format!(
        "{doc}:{}: `$ {}`\n  exit status {status} (expected {})\n  --- expected\n{}\n  --- printed\n{}\n",
        e.line,
        e.command,
        e.status,
        expected.join("\n"),
        actual.join("\n")
    ))
}

#[test]
fn every_console_example_of_the_readme_and_the_guide_runs() {
    let docs = documents();
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = docs
            .iter()
            .map(|doc| {
                s.spawn(move || {
                    let text = read(doc);
                    let bs = blocks(&text);
                    let mut failures = Vec::new();
                    if STRICT.contains(&doc.as_str()) {
                        for b in &bs {
                            if matches!(b.info.as_str(), "sh" | "bash" | "shell" | "") {
                                for (k, l) in b.lines.iter().enumerate() {
                                    let t = l.trim_start().trim_start_matches("$ ");
                                    if t.starts_with("slushsim ") {
                                        failures.push(format!(
                                            "{doc}:{}: a slushsim command outside a ```console block is not run by the tests: {t}",
                                            b.line + 1 + k
                                        ));
                                    }
                                }
                            }
                        }
                    }
                    let ex: Vec<Example> = bs
                        .iter()
                        .filter(|b| b.info == "console")
                        .flat_map(examples)
                        .collect();
                    if ex.is_empty() {
                        return failures;
                    }
                    let dir = workdir();
                    let t0 = Instant::now();
                    for e in &ex {
                        failures.extend(run_example(doc, dir.path(), e));
                    }
                    eprintln!(
                        "{doc}: {} examples in {:.2} s",
                        ex.len(),
                        t0.elapsed().as_secs_f64()
                    );
                    failures
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} documentation example(s) failed:\n\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_example_matcher_fails_where_it_should() {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert!(lines_match(&s(&["a", "...", "d"]), &["a", "b", "c", "d"]));
    assert!(lines_match(&s(&["a", "...", "d"]), &["a", "d"]));
    assert!(!lines_match(&s(&["a", "...", "d"]), &["a", "b"]));
    assert!(!lines_match(&s(&["a"]), &["a", "b"]));
    assert!(line_matches(
        "took [..] s, [..] steps",
        "took 0.12 s, 471 steps"
    ));
    assert!(!line_matches("took [..] s", "took 0.12 ms!"));
    assert!(!line_matches("a[..]a", "a"));
    let nested = blocks("````markdown\n```console\n$ a\n```\n````\n");
    assert_eq!(
        (nested.len(), nested[0].info.as_str(), nested[0].lines.len()),
        (1, "markdown", 3)
    );
    let b = &blocks("```console\n$ slushsim x \\\n  --y\nout\n? 2\n```\n")[0];
    let e = examples(b);
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].command, "slushsim x \\\n  --y");
    assert_eq!((e[0].expected.clone(), e[0].status), (s(&["out"]), 2));
}

#[test]
fn every_guide_chapter_is_in_the_books_summary() {
    let summary = read("docs/SUMMARY.md");
    for doc in documents().iter().filter(|d| d.starts_with("docs/guide/")) {
        let link = format!("]({})", &doc["docs/".len()..]);
        assert!(
            summary.contains(&link),
            "docs/SUMMARY.md does not list {doc}"
        );
    }
}

#[test]
fn the_readme_is_a_front_door() {
    let n = read("README.md").lines().count();
    assert!(
        n <= 300,
        "README.md has {n} lines; the guide (docs/) takes the rest"
    );
}

/// Runs the binary; its standard output.
fn slushsim(args: &[&str], dir: &Path) -> String {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "slushsim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The Markdown key table of the scenario file `slushsim scenario` prints:
/// one table per section, every key with its value in the reference (or,
/// for a key shown commented out, that it is unset by default) and the
/// file's own comment.
fn key_tables(reference: &str) -> String {
    let mut out = String::new();
    let mut last_row: Option<usize> = None;
    let mut in_section = false;
    for raw in reference.lines() {
        let line = raw.trim();
        let commented = line.starts_with('#');
        let body = line.trim_start_matches('#').trim();
        let (code, comment) = match body.find(" #") {
            Some(i) => (body[..i].trim(), body[i + 2..].trim()),
            None => (body, ""),
        };
        if code.starts_with('[') && code.ends_with(']') && !code.contains('=') {
            let name = code.trim_matches(|c| c == '[' || c == ']');
            let _ = write!(out, "\n### `[{name}]`\n\n");
            if commented {
                out.push_str(
                    "The whole section is optional (shown commented out in the file).\n\n",
                );
            }
            if !comment.is_empty() {
                let _ = writeln!(out, "{}\n", comment);
            }
            out.push_str(
                "| key | reference value | meaning (the file's comment) |\n|---|---|---|\n",
            );
            in_section = true;
            last_row = None;
            continue;
        }
        if !in_section {
            continue;
        }
        let is_key = code.split_once('=').is_some_and(|(k, _)| {
            let k = k.trim();
            !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        });
        if is_key {
            let (k, v) = code.split_once('=').unwrap();
            let value = if commented {
                format!("unset (e.g. `{}`)", cell(v.trim()))
            } else {
                format!("`{}`", cell(v.trim()))
            };
            let _ = writeln!(out, "| `{}` | {value} | {} |", k.trim(), cell(comment));
            last_row = Some(out.len());
        } else if commented && !body.is_empty() && last_row == Some(out.len()) {
            // a comment line continuing the key above it
            out.truncate(out.len() - " |\n".len());
            let _ = writeln!(out, " {} |", cell(body));
            last_row = Some(out.len());
        }
    }
    out
}

const KEYS_BEGIN: &str = "<!-- keys:begin (generated by crates/slushsim-cli/tests/docs.rs from `slushsim scenario`; SLUSHSIM_BLESS=1 rewrites it) -->";
const KEYS_END: &str = "<!-- keys:end -->";

#[test]
fn the_scenario_chapter_lists_every_key_as_slushsim_scenario_prints_it() {
    let dir = tempfile::tempdir().unwrap();
    let generated = key_tables(&slushsim(&["scenario"], dir.path()));
    let path = root().join("docs/guide/scenarios.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (a, rest) = text
        .split_once(KEYS_BEGIN)
        .expect("the key table's begin marker");
    let (table, b) = rest
        .split_once(KEYS_END)
        .expect("the key table's end marker");
    if table.trim() == generated.trim() {
        return;
    }
    if std::env::var_os("SLUSHSIM_BLESS").is_some() {
        std::fs::write(
            &path,
            format!("{a}{KEYS_BEGIN}\n{}\n\n{KEYS_END}{b}", generated.trim()),
        )
        .unwrap();
        return;
    }
    panic!(
        "docs/guide/scenarios.md's key table differs from `slushsim scenario`; \
         rewrite it with SLUSHSIM_BLESS=1 cargo test --release --test docs. Generated:\n{generated}"
    );
}

#[test]
fn the_key_table_holds_every_key_of_the_reference_file() {
    // the generator itself: every `key =` line of the file is a row
    let reference = slushsim::scenario::REFERENCE_TOML;
    let table = key_tables(reference);
    let mut n = 0;
    for l in reference.lines() {
        let body = l.trim().trim_start_matches('#').trim();
        if let Some((k, _)) = body.split_once(" = ") {
            let k = k.trim();
            if k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && !k.is_empty() {
                n += 1;
                assert!(table.contains(&format!("| `{k}` |")), "{k} missing");
            }
        }
    }
    assert!(n > 60, "only {n} keys found");
    assert!(table.contains("### `[measurement]`") && table.contains("### `[thermal]`"));
}

/// The `| `name` | ... | unit |` rows of a chapter: name → the row's cells.
fn table_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// The column names a documented row stands for: `` `v_1` … `v_N` `` and
/// `` `P_0` … `P_{N−1}` `` stand for their indexed family, several names
/// may share a row.
fn documented_names(first_cell: &str) -> BTreeSet<String> {
    first_cell
        .split(['`'])
        .enumerate()
        .filter(|(i, s)| i % 2 == 1 && !s.is_empty())
        .map(|(_, s)| {
            let s = s.to_string();
            // an indexed family: strip the index
            match s.rfind('_') {
                Some(i)
                    if s[i + 1..].chars().all(|c| c.is_ascii_digit())
                        || s[i + 1..] == *"N"
                        || s[i + 1..].starts_with('{') =>
                {
                    format!("{}_#", &s[..i])
                }
                _ => s,
            }
        })
        .collect()
}

fn family(name: &str) -> String {
    match name.rfind('_') {
        Some(i)
            if !name[i + 1..].is_empty() && name[i + 1..].chars().all(|c| c.is_ascii_digit()) =>
        {
            format!("{}_#", &name[..i])
        }
        _ => name.to_string(),
    }
}

#[test]
fn the_outputs_chapter_names_every_timeseries_column_with_its_unit() {
    let text = read("docs/guide/outputs.md");
    let section = text
        .split_once("<!-- timeseries:begin -->")
        .and_then(|(_, r)| r.split_once("<!-- timeseries:end -->"))
        .expect("the timeseries table's markers")
        .0;
    let rows = table_rows(section);
    let mut missing = Vec::new();
    for c in slushsim::output::columns::timeseries_columns(3) {
        let f = family(&c.name);
        let row = rows.iter().find(|r| {
            documented_names(&r[0]).contains(&f) || documented_names(&r[0]).contains(&c.name)
        });
        match row {
            None => missing.push(format!("{} (no row)", c.name)),
            Some(r) => {
                let unit = r.last().unwrap().replace('–', "-");
                if unit != c.unit {
                    missing.push(format!(
                        "{}: unit {unit:?} documented, the code writes {:?}",
                        c.name, c.unit
                    ));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/guide/outputs.md, timeseries.csv: {missing:?}"
    );
    // and the run writes what the library lists
    let dir = tempfile::tempdir().unwrap();
    slushsim(
        &[
            "run",
            "--duration",
            "0.02",
            "--set",
            "column.layers=3",
            "--no-figures",
            "-q",
            "--out",
            "r",
        ],
        dir.path(),
    );
    let csv = std::fs::read_to_string(dir.path().join("r/timeseries.csv")).unwrap();
    let header: Vec<String> = csv
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let listed: Vec<String> = slushsim::output::columns::timeseries_columns(3)
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(header, listed);
}

/// Every key of a JSON object (recursively into objects, and the first
/// element of arrays of objects), except below `scenario`.
fn json_keys(v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                out.insert(k.clone());
                if k != "scenario" {
                    json_keys(x, out);
                }
            }
        }
        serde_json::Value::Array(a) => {
            if let Some(x) = a.first() {
                json_keys(x, out);
            }
        }
        _ => {}
    }
}

fn undocumented(keys: &BTreeSet<String>, text: &str) -> Vec<String> {
    keys.iter()
        .filter(|k| !text.contains(&format!("`{k}`")))
        .cloned()
        .collect()
}

#[test]
fn the_outputs_chapter_names_every_summary_field_and_rolling_column() {
    let text = read("docs/guide/outputs.md");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    slushsim(
        &[
            "run",
            "--duration",
            "0.05",
            "--no-figures",
            "-q",
            "--out",
            "c",
        ],
        d,
    );
    slushsim(&["measure", "synth", "--out", "synth.csv"], d);
    slushsim(
        &[
            "run",
            "--drive",
            "synth.csv",
            "--duration",
            "1",
            "--no-figures",
            "-q",
            "--out",
            "m",
        ],
        d,
    );
    slushsim(
        &[
            "run",
            "--contact",
            "rolling",
            "--duration",
            "1",
            "--no-figures",
            "-q",
            "--out",
            "r",
        ],
        d,
    );
    let mut keys = BTreeSet::new();
    slushsim(
        &[
            "run",
            "--contact",
            "rolling",
            "--drive",
            "synth.csv",
            "--duration",
            "2",
            "--no-figures",
            "-q",
            "--out",
            "rm",
        ],
        d,
    );
    for run in ["c", "m", "r", "rm"] {
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(run).join("summary.json")).unwrap(),
        )
        .unwrap();
        json_keys(&s, &mut keys);
    }
    for f in ["passages.csv"] {
        let csv = std::fs::read_to_string(d.join("r").join(f)).unwrap();
        for name in csv.lines().next().unwrap().split(',') {
            keys.insert(family(name).replace("_#", "_1"));
        }
    }
    let passage = std::fs::read_dir(d.join("r"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("passage_")
        })
        .unwrap();
    let csv = std::fs::read_to_string(passage).unwrap();
    for name in csv.lines().next().unwrap().split(',') {
        keys.insert(family(name).replace("_#", "_1"));
    }
    let missing = undocumented(&keys, &text);
    assert!(
        missing.is_empty(),
        "docs/guide/outputs.md does not name these fields or columns (as `name`): {missing:?}"
    );
}

#[test]
fn the_version_is_the_same_in_the_cli_the_summary_and_the_changelog() {
    let v = env!("CARGO_PKG_VERSION");
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        slushsim(&["--version"], dir.path()),
        format!("slushsim {v}\n")
    );
    slushsim(
        &[
            "run",
            "--duration",
            "0.01",
            "--no-figures",
            "-q",
            "--out",
            "r",
        ],
        dir.path(),
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["slushsim_version"], v);
    let changelog = read("CHANGELOG.md");
    assert!(
        changelog.contains(&format!("## [{v}]")),
        "CHANGELOG.md has no section for {v}"
    );
}

#[test]
fn no_help_text_shows_a_rustdoc_escape() {
    let dir = tempfile::tempdir().unwrap();
    let top = slushsim(&["--help"], dir.path());
    let mut commands: Vec<Vec<&str>> = vec![vec![]];
    for c in [
        "run",
        "scenario",
        "plot",
        "report",
        "study",
        "calibrate",
        "convergence",
    ] {
        commands.push(vec![c]);
    }
    for c in ["template", "merge"] {
        commands.push(vec!["study", c]);
    }
    for c in ["synth", "analyze", "fit"] {
        commands.push(vec!["measure", c]);
    }
    assert!(top.contains("calibrate"));
    for c in commands {
        let mut args = c.clone();
        args.push("--help");
        let h = slushsim(&args, dir.path());
        for bad in ["\\[", "\\]"] {
            assert!(
                !h.contains(bad),
                "slushsim {c:?} --help shows {bad:?}:\n{h}"
            );
        }
        // an intra-doc link, [`name`], shows its brackets in a help text
        for (i, _) in h.match_indices("[`") {
            let rest = &h[i + 2..];
            let end = rest.find('`').unwrap_or(rest.len());
            let name = &rest[..end];
            assert!(
                !(rest[end..].starts_with("`]")
                    && name
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':')),
                "slushsim {c:?} --help shows the rustdoc link [`{name}`]:\n{h}"
            );
        }
    }
}
