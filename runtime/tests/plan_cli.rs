//! Data-driven `lm plan` tests: each folder of `tests/plan_cli/` has a
//! `cmd` file (two lines: the program and the cell, relative to the
//! folder), `expected.lm` (the rewritten program) and `expected.stderr`
//! (the notes). `lm plan` runs in the folder; then the program and its
//! rewrite are both run with `lm run`: the rewrite must end as the
//! program does (same status, same output: the final poses ECRIRE
//! prints), with no collision, and every motion at a line that was EN
//! EVITANT and is now VIA keeps the clearance the planned motion kept
//! (within 0.01 mm: it is the same chain). `LM_BLESS=1` rewrites the
//! expected files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "support/golden.rs"]
mod golden;

/// `lm run PROGRAM --cell CELL --report R` in `dir`: status, stdout, report.
fn run(dir: &Path, program: &Path, cell: &str) -> (bool, String, Value) {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let report = tmp.path().join("r.json");
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .current_dir(dir)
        .arg("run")
        .arg(program)
        .args(["--cell", cell])
        .arg("--report")
        .arg(&report)
        .output()
        .expect("run lm");
    let text = std::fs::read_to_string(&report).unwrap_or_default();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        serde_json::from_str(&text).unwrap_or(Value::Null),
    )
}

/// The clearance of the motions at `line`.
fn clearances(report: &Value, line: usize) -> Vec<f64> {
    report["motions"]
        .as_array()
        .map(|m| {
            m.iter()
                .filter(|m| m["line"] == line)
                .filter_map(|m| m["clearance_mm"].as_f64())
                .collect()
        })
        .unwrap_or_default()
}

fn check(dir: &Path) -> Result<(), String> {
    let cmd = std::fs::read_to_string(dir.join("cmd")).map_err(|e| format!("cmd: {e}"))?;
    let mut lines = cmd.lines();
    let (program, cell) = (lines.next().unwrap_or(""), lines.next().unwrap_or(""));
    let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
    let out = tmp.path().join("out.lm");
    let o = Command::new(env!("CARGO_BIN_EXE_lm"))
        .current_dir(dir)
        .args(["plan", program, "--cell", cell, "-o"])
        .arg(&out)
        .output()
        .map_err(|e| e.to_string())?;
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let got = std::fs::read_to_string(&out).unwrap_or_default();
    let mut failures = Vec::new();
    if !o.status.success() {
        failures.push(format!("lm plan failed:\n{stderr}"));
    }
    for (file, text) in [("expected.lm", &got), ("expected.stderr", &stderr)] {
        if let Err(e) = golden::compare(&dir.join(file), text, false) {
            failures.push(e);
        }
    }
    // the rewrite runs as the program does
    let (ok_a, stdout_a, rep_a) = run(dir, Path::new(program), cell);
    let (ok_b, stdout_b, rep_b) = run(dir, &out, cell);
    if ok_a != ok_b || stdout_a != stdout_b {
        failures.push(format!(
            "the rewrite does not end as the program: {ok_a} {stdout_a:?} / {ok_b} {stdout_b:?}"
        ));
    }
    for (name, rep) in [("program", &rep_a), ("rewrite", &rep_b)] {
        if rep["collisions"].as_array().is_some_and(|c| !c.is_empty()) {
            failures.push(format!("the {name} collides: {}", rep["collisions"]));
        }
    }
    let source = std::fs::read_to_string(dir.join(program)).map_err(|e| e.to_string())?;
    for (k, (before, after)) in source.lines().zip(got.lines()).enumerate() {
        let line = k + 1;
        let was = before.to_uppercase();
        if !(was.contains("EVITANT") || was.contains("AVOIDING")) || after == before {
            continue;
        }
        let (a, b) = (clearances(&rep_a, line), clearances(&rep_b, line));
        if a.len() != b.len() || a.iter().zip(&b).any(|(x, y)| y < &(x - 0.01)) {
            failures.push(format!(
                "line {line}: clearances {a:?} planned, {b:?} written as VIA"
            ));
        }
    }
    // what is left as EN EVITANT is what the notes name
    let left = got
        .lines()
        .filter(|l| {
            let u = l.to_uppercase();
            (u.contains("EN EVITANT") && u.contains("DEPLACER"))
                || (u.contains("AVOIDING") && u.contains("MOVE"))
        })
        .count();
    let noted = stderr.matches("EN EVITANT left as it is").count()
        + stderr.matches("EN EVITANT cannot be planned").count();
    if left != noted {
        failures.push(format!("{left} EN EVITANT left, {noted} noted"));
    }
    if source.lines().count() != got.lines().count() {
        failures.push("the rewrite changed the line count".into());
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/plan_cli");
    let dirs = golden::case_dirs(&root, "cmd", 5);
    let tests = dirs
        .into_iter()
        .map(|d| {
            let name = golden::name_of(&d);
            (name, Box::new(move || check(&d)) as golden::Test)
        })
        .collect();
    golden::run(tests)
}
