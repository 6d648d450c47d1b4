//! `lm validate` (cli.md): a suite of programs that must pass and programs
//! that must fail, each for its reason at its line (the first line of each
//! program says which: `CO expect: KIND LINE;`); shards that merge into
//! the whole batch, testcase for testcase; a panic in one run that stops no
//! other; the reports; each run's own folder for the files it writes.

#[path = "support/browser.rs"]
mod browser;
#[path = "support/run.rs"]
mod run;
use lm::validate::report::{BatchInfo, BatchReport};
use lm::validate::{run_keys, Failure, FailureKind, RunOutcome, RunResult};
use run::root;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lm(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lm"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("lm runs")
}

/// The suite's programs (relative to the repository's root), sorted.
fn suite() -> Vec<String> {
    let mut v = Vec::new();
    for sub in ["pass", "fail"] {
        let dir = root().join("runtime/tests/validate").join(sub);
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "lm") {
                v.push(format!(
                    "runtime/tests/validate/{sub}/{}",
                    p.file_name().unwrap().to_string_lossy()
                ));
            }
        }
    }
    v.sort();
    v
}

/// `CO expect: KIND LINE;` or `CO expect: pass;` of a program.
fn expectation(file: &str) -> Option<(String, u64)> {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let first = text.lines().next().unwrap();
    let e = first
        .strip_prefix("CO expect: ")
        .and_then(|r| r.strip_suffix(';'))
        .unwrap_or_else(|| panic!("{file}: no `CO expect: …;` first line"));
    let mut w = e.split_whitespace();
    let kind = w.next().unwrap().to_string();
    (kind != "pass").then(|| (kind, w.next().unwrap().parse().unwrap()))
}

fn json_of(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The suite on the default cell with two seeds: its JSON report's text
/// (`extra` arguments added).
fn validate_suite(dir: &Path, name: &str, extra: &[&str]) -> (Output, PathBuf) {
    let json = dir.join(name);
    let files = suite();
    let mut args: Vec<&str> = vec!["validate", "--seeds", "2", "--max-time", "2"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--json", json.to_str().unwrap()]);
    args.extend(extra);
    (lm(&args, &root()), json)
}

#[test]
fn every_program_passes_or_fails_for_its_reason_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let (out, json) = validate_suite(dir.path(), "all.json", &[]);
    assert_eq!(out.status.code(), Some(1), "a failing run makes exit 1");
    let report = json_of(&json);
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), suite().len() * 2);
    for r in runs {
        let file = r["file"].as_str().unwrap();
        match expectation(file) {
            None => assert!(r["failure"].is_null(), "{file} should pass: {r}"),
            Some((kind, line)) => {
                let f = &r["failure"];
                assert_eq!(f["kind"], kind.as_str(), "{file}: {r}");
                assert_eq!(f["at"]["line"], line, "{file}: {r}");
                assert_eq!(f["at"]["file"], file, "{file}: {r}");
            }
        }
    }
    // the lines on stdout: one per (program, cell), then the summary
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), suite().len() + 1, "{stdout}");
    let collision = lines
        .iter()
        .find(|l| l.starts_with("runtime/tests/validate/fail/collision.lm"))
        .unwrap();
    assert!(collision.contains("FAILED 0/2"), "{collision}");
    assert!(
        collision.contains("first failure (seed 1): collision: runtime/tests/validate/fail/collision.lm:6:1: collision of puma/finger1 with table"),
        "{collision}"
    );
    let moves = lines
        .iter()
        .find(|l| l.starts_with("runtime/tests/validate/pass/moves.lm"))
        .unwrap();
    assert!(
        moves.contains("ok 2/2") && moves.contains("cycle 1.542/1.542/1.542 s"),
        "{moves}"
    );
    let summary = lines.last().unwrap();
    assert!(
        summary.starts_with(
            "14 runs: 4 passed, 10 failed (compile 2, runtime 2, collision 2, deadlock 2, time 2)"
        ),
        "{summary}"
    );
    // the groups of the report agree
    let groups = report["groups"].as_array().unwrap();
    assert_eq!(groups.len(), suite().len());
    assert_eq!(report["summary"]["by_kind"]["collision"], 2);
    assert_eq!(report["summary"]["by_kind"]["panic"], 0);
}

#[test]
fn a_watchdog_overrun_fails_the_run_with_the_monitor_line() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("w.json");
    let out = lm(
        &[
            "validate",
            "runtime/tests/validate/slow/watchdog.lm",
            "--cell",
            "runtime/tests/fixtures/cells/slow_controller.toml",
            "--json",
            json.to_str().unwrap(),
        ],
        &root(),
    );
    assert_eq!(out.status.code(), Some(1));
    let r = &json_of(&json)["runs"][0];
    let (kind, line) = expectation("runtime/tests/validate/slow/watchdog.lm").unwrap();
    assert_eq!(r["failure"]["kind"], kind.as_str(), "{r}");
    assert_eq!(r["failure"]["at"]["line"], line, "{r}");
}

#[test]
fn shards_merged_equal_the_whole_batch() {
    let dir = tempfile::tempdir().unwrap();
    let (_, whole) = validate_suite(dir.path(), "whole.json", &[]);
    let mut parts = Vec::new();
    let mut sizes = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let (out, part) =
            validate_suite(dir.path(), &format!("part{k}.json"), &["--shard", &shard]);
        assert!(out.status.code().is_some());
        sizes.push(json_of(&part)["runs"].as_array().unwrap().len());
        parts.push(part);
    }
    assert_eq!(sizes.iter().sum::<usize>(), suite().len() * 2, "{sizes:?}");
    assert!(
        sizes.iter().all(|&n| n > 0),
        "each shard has runs: {sizes:?}"
    );
    let merged = dir.path().join("merged.json");
    let (junit_whole, junit_merged) = (dir.path().join("whole.xml"), dir.path().join("merged.xml"));
    let mut args = vec!["validate", "merge"];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    args.extend([
        "--json",
        merged.to_str().unwrap(),
        "--junit",
        junit_merged.to_str().unwrap(),
    ]);
    let out = lm(&args, &root());
    assert_eq!(out.status.code(), Some(1), "the merged batch has failures");
    assert_eq!(
        std::fs::read_to_string(&merged).unwrap(),
        std::fs::read_to_string(&whole).unwrap(),
        "the merged JSON is the whole batch's, byte for byte"
    );
    // and the JUnit of the whole batch is the merged one's
    let (_, _) = validate_suite(
        dir.path(),
        "whole2.json",
        &["--junit", junit_whole.to_str().unwrap()],
    );
    assert_eq!(
        std::fs::read_to_string(&junit_merged).unwrap(),
        std::fs::read_to_string(&junit_whole).unwrap()
    );
    // a missing shard, or one given twice, is an error
    let missing = lm(
        &[
            "validate",
            "merge",
            parts[0].to_str().unwrap(),
            parts[2].to_str().unwrap(),
        ],
        &root(),
    );
    assert_eq!(missing.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("error: shard 2/3 is missing"),
        "{}",
        String::from_utf8_lossy(&missing.stderr)
    );
    let twice = lm(
        &[
            "validate",
            "merge",
            parts[0].to_str().unwrap(),
            parts[0].to_str().unwrap(),
        ],
        &root(),
    );
    assert!(String::from_utf8_lossy(&twice.stderr).contains("shard 1/3 is given twice"));
    let whole_part = lm(&["validate", "merge", whole.to_str().unwrap()], &root());
    assert!(String::from_utf8_lossy(&whole_part.stderr).contains("not a shard"));
}

#[test]
fn the_same_batch_gives_the_same_bytes_on_one_job_or_two() {
    let dir = tempfile::tempdir().unwrap();
    let (_, one) = validate_suite(dir.path(), "one.json", &["--jobs", "1"]);
    let (_, two) = validate_suite(dir.path(), "two.json", &["--jobs", "2"]);
    assert_eq!(
        std::fs::read_to_string(one).unwrap(),
        std::fs::read_to_string(two).unwrap()
    );
}

#[test]
fn junit_has_one_testcase_per_run_and_failures_start_with_kind_and_place() {
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("r.xml");
    validate_suite(dir.path(), "r.json", &["--junit", xml.to_str().unwrap()]);
    let x = std::fs::read_to_string(&xml).unwrap();
    assert!(x.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"lm validate\" tests=\"14\" failures=\"10\">"), "{x}");
    assert_eq!(x.matches("<testcase ").count(), 14);
    assert_eq!(x.matches("<failure ").count(), 10);
    assert!(x.contains(
        "<testcase classname=\"runtime/tests/validate/fail/runtime.lm\" name=\"models/cells/default.toml seed 2\""
    ), "{x}");
    assert!(x.contains(
        "<failure type=\"time\" message=\"time: runtime/tests/validate/fail/time.lm:7:20: the run exceeded --max-time 2 s of executive time\">"
    ), "{x}");
}

#[test]
fn the_html_report_is_one_file_with_every_run_and_each_failure() {
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("r.html");
    validate_suite(dir.path(), "r.json", &["--html", html.to_str().unwrap()]);
    let h = std::fs::read_to_string(&html).unwrap();
    assert!(h.starts_with("<!DOCTYPE html>"));
    assert!(h.contains("14 runs: 4 passed, 10 failed"));
    // self-contained: nothing fetched
    assert!(!h.contains("src=\"http") && !h.contains("href=\"http"));
    assert_eq!(h.matches("<section class=\"run\"").count(), 10);
    // the failing runs that moved are drawn (inline SVG), with the events
    // before the failure; those that did not compile or never moved are not
    assert_eq!(h.matches("<div class=\"plot\"><svg").count(), 4, "{h}");
    assert!(h.contains("robot 1: cartesien motion starts"));
    // and every failing run that ran has its 3D replay beside the report,
    // linked (a run that never moved shows the cell still)
    assert_eq!(h.matches("<a href=\"r-replays/run-").count(), 8, "{h}");
    let replays: Vec<_> = std::fs::read_dir(dir.path().join("r-replays"))
        .unwrap()
        .collect();
    assert_eq!(replays.len(), 8);
    for r in replays {
        let page = std::fs::read_to_string(r.unwrap().path()).unwrap();
        assert!(page.starts_with("<!DOCTYPE html>"), "{}", &page[..100]);
    }
    assert!(h.contains("collision of puma/finger1 with table"));
    assert!(h.contains(
        "lm run runtime/tests/validate/fail/collision.lm --cell models/cells/default.toml --seed 2"
    ));
}

#[test]
fn each_run_writes_its_files_in_its_own_folder() {
    // a copy of the program in a fresh folder: after the batch it holds the
    // program alone (the runs read back what they wrote, each its own)
    let dir = tempfile::tempdir().unwrap();
    let prog = dir.path().join("writes_a_file.lm");
    std::fs::copy(
        root().join("runtime/tests/validate/pass/writes_a_file.lm"),
        &prog,
    )
    .unwrap();
    let cell = root().join("models/cells/default.toml");
    let out = lm(
        &[
            "validate",
            prog.to_str().unwrap(),
            "--cell",
            cell.to_str().unwrap(),
            "--seeds",
            "8",
            "--jobs",
            "2",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

#[test]
fn a_folder_is_one_program_of_its_lm_files() {
    let out = lm(
        &[
            "validate",
            "examples/deplacer",
            "--cell",
            "examples/deplacer/cell.toml",
            "--seeds",
            "2",
        ],
        &root(),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.starts_with("examples/deplacer  examples/deplacer/cell.toml  ok 2/2"),
        "{stdout}"
    );
}

#[test]
fn a_panic_in_one_run_stops_no_other_and_is_reported_with_its_seed() {
    let keys: Vec<u64> = (1..=6).collect();
    let results = run_keys(&keys, 2, &|_| {}, |&seed| {
        let skeleton = RunResult {
            file: "p.lm".into(),
            cell: "c.toml".into(),
            seed,
            outcome: RunOutcome::default(),
        };
        (skeleton, move || {
            if seed == 3 {
                panic!("a bug of the executive");
            }
            RunOutcome {
                duration_s: seed as f64,
                ..RunOutcome::default()
            }
        })
    })
    .unwrap();
    assert_eq!(results.len(), 6);
    for r in &results {
        if r.seed == 3 {
            let f = r.outcome.failure.as_ref().unwrap();
            assert_eq!(f.kind, FailureKind::Panic);
            assert!(
                f.message.contains("a bug of the executive"),
                "{}",
                f.message
            );
            assert!(f.message.contains("--seed 3"), "{}", f.message);
        } else {
            assert!(r.outcome.passed());
            assert_eq!(r.outcome.duration_s, r.seed as f64);
        }
    }
    // and the report lists every run
    let report = BatchReport::new(
        BatchInfo {
            files: vec!["p.lm".into()],
            cells: vec!["c.toml".into()],
            seeds: 6,
            shard: None,
        },
        results,
    );
    assert_eq!(report.summary.runs, 6);
    assert_eq!(report.summary.by_kind[&FailureKind::Panic], 1);
    let g = &report.groups[0];
    assert_eq!((g.passed, g.failed), (5, 1));
    assert_eq!(g.first_failure.as_ref().unwrap().seed, 3);
    let _: Option<Failure> = None;
}

#[test]
fn bad_command_lines_are_usage_errors() {
    for (args, code, says) in [
        (
            &["validate", "x.lm", "--shard", "0/3"][..],
            2,
            "K must be between 1 and N",
        ),
        (&["validate", "x.lm", "--shard", "2"][..], 2, "is not K/N"),
        (
            &["validate", "x.lm", "--seeds", "0"][..],
            2,
            "--seeds must be at least 1",
        ),
        (
            &["validate", "x.lm", "--jobs", "0"][..],
            2,
            "--jobs must be at least 1",
        ),
        (&["validate"][..], 2, "no program to validate"),
        (
            &["validate", "no_such_file.lm"][..],
            1,
            "no_such_file.lm: error: cannot read",
        ),
        (
            &["validate", "merge", "no_such.json"][..],
            1,
            "no_such.json: error: cannot read",
        ),
    ] {
        let out = lm(args, &root());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
}

#[test]
fn a_run_of_the_batch_is_the_run_of_lm_run_with_its_seed() {
    // the press goes down by the distance of the part, whose place is drawn
    // from the seed: so does the run's duration
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("seeded.json");
    let (prog, cell) = (
        "runtime/tests/validate/seeded/press.lm",
        "runtime/tests/fixtures/sensors/vision.toml",
    );
    let out = lm(
        &[
            "validate",
            prog,
            "--cell",
            cell,
            "--seeds",
            "4",
            "--json",
            json.to_str().unwrap(),
        ],
        &root(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let runs = json_of(&json)["runs"].as_array().unwrap().clone();
    let mut durations = Vec::new();
    for r in &runs {
        let seed = r["seed"].as_u64().unwrap().to_string();
        let report = dir.path().join(format!("run{seed}.json"));
        let one = lm(
            &[
                "run",
                prog,
                "--cell",
                cell,
                "--seed",
                &seed,
                "--report",
                report.to_str().unwrap(),
            ],
            &root(),
        );
        assert!(
            one.status.success(),
            "{}",
            String::from_utf8_lossy(&one.stderr)
        );
        let d = json_of(&report)["duration_s"].as_f64().unwrap();
        assert_eq!(r["duration_s"].as_f64().unwrap(), d, "seed {seed}");
        durations.push(d);
    }
    durations.dedup();
    assert!(
        durations.len() > 1,
        "the seeds drew the same noise: {durations:?}"
    );
}

#[test]
fn in_headless_chromium_the_report_shows_the_failing_runs_and_sorts_or_skips_without_chromium() {
    if !browser::available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("r.html");
    validate_suite(dir.path(), "r.json", &["--html", html.to_str().unwrap()]);
    let url = format!("file://{}", html.display());
    let dom = browser::dump_dom(&url, &dir.path().join("p1"), 5_000);
    assert!(
        dom.contains("data-ready=\"1\""),
        "the script ran: {}",
        &dom[..dom.len().min(1500)]
    );
    assert!(dom.contains("14 runs: 4 passed, 10 failed"));
    assert_eq!(
        dom.matches("<tr class=\"fail\">").count(),
        10 + 5,
        "10 failing runs, 5 failing pairs"
    );
    // sorted by duration (column 5 of the runs), the shortest first: a
    // compile failure (0 s) heads the table, a time budget (2 s) ends it
    let dom = browser::dump_dom(&format!("{url}#sort=runs:5"), &dir.path().join("p2"), 5_000);
    let runs = &dom[dom.find("id=\"runs\"").unwrap()..];
    let first = runs.find("<td>compile</td>").unwrap();
    let last_time = runs.rfind("<td>time</td>").unwrap();
    assert!(
        first < runs.find("<td>collision</td>").unwrap(),
        "compile first"
    );
    assert!(
        last_time > runs.rfind("<td>collision</td>").unwrap(),
        "time last"
    );
}

#[test]
fn a_program_is_compiled_for_each_cell_with_its_channel_names() {
    // VERROU_1 is a channel of the channels cell only: in the default cell
    // the program does not compile, in its own it runs (each cell's runs
    // take that cell's build, whatever the cells' order)
    let out = lm(
        &[
            "validate",
            "runtime/tests/data/channels/main.lm",
            "--cell",
            "models/cells/default.toml",
            "--cell",
            "runtime/tests/data/channels/cell.toml",
        ],
        &root(),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(
        lines[0].contains("default.toml  FAILED 0/1")
            && lines[0].contains(
                "compile: runtime/tests/data/channels/main.lm:7:23: `VERROU_1` is not declared"
            ),
        "{stdout}"
    );
    assert!(lines[1].contains("channels/cell.toml  ok 1/1"), "{stdout}");
}
