//! Transcripts of the operator's modes (MODFON, lm.md §9: `lm run --mode
//! auto|cycle|line|step --keys FILE`) and of MANUEL with a jog script
//! (cell.md `[manual]`): one folder per case in `tests/modfon/`, each with
//! `main.lm`, `args` (the options after `lm run main.lm`, one line), and
//! what the case needs (`keys`, `cell.toml`, `jog.txt`); `expected.txt` is
//! the transcript: exit status, stdout and stderr as written (the program's
//! lines between the places where the run waited, and the keys read), the
//! report's status and motions, the trace's rows per line. `LM_BLESS=1`
//! rewrites the transcripts.

#[path = "support/golden.rs"]
mod golden;

use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn transcript(dir: &Path) -> Result<String, String> {
    let args = std::fs::read_to_string(dir.join("args")).unwrap_or_default();
    let args: Vec<&str> = args.split_whitespace().collect();
    let out = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (t, r) = (out.path().join("t.csv"), out.path().join("r.json"));
    // stdout and stderr in one file, in the order they were written
    let log = out.path().join("log");
    let f = std::fs::File::create(&log).map_err(|e| e.to_string())?;
    let g = f.try_clone().map_err(|e| e.to_string())?;
    let run = Command::new(env!("CARGO_BIN_EXE_lm"))
        .current_dir(dir)
        .arg("run")
        .arg("main.lm")
        .args(&args)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r)
        // not a terminal: without --keys a stepping mode is refused
        .stdin(Stdio::null())
        .stdout(f)
        .stderr(g)
        .status()
        .map_err(|e| e.to_string())?;
    let output = std::fs::read_to_string(&log).map_err(|e| e.to_string())?;
    let mut s = String::new();
    let _ = writeln!(s, "$ lm run main.lm {}", args.join(" "));
    let _ = writeln!(s, "--- exit status {}", run.code().unwrap_or(-1));
    let _ = writeln!(s, "--- stdout and stderr\n{output}");
    if let Ok(text) = std::fs::read_to_string(&r) {
        let report: Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
        let _ = writeln!(s, "--- report");
        let _ = writeln!(s, "status: {}", report["status"]);
        if let Some(st) = report.get("stopped") {
            let _ = writeln!(s, "stopped: {st}");
        }
        for e in report["errors"].as_array().into_iter().flatten() {
            let _ = writeln!(s, "error: {}:{}: {}", e["line"], e["column"], e["message"]);
        }
        for m in report["motions"].as_array().into_iter().flatten() {
            let _ = writeln!(
                s,
                "motion: robot {} line {} {} from {:.4} to {:.4} s",
                m["robot"],
                m["line"],
                m["kind"],
                m["start_s"].as_f64().unwrap_or(f64::NAN),
                m["end_s"].as_f64().unwrap_or(f64::NAN)
            );
        }
    }
    if let Ok(text) = std::fs::read_to_string(&t) {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        if let Some(c) = header.iter().position(|h| *h == "line") {
            let mut per_line: Vec<(String, usize)> = Vec::new();
            for row in lines {
                let l = row.split(',').nth(c).unwrap_or("").to_string();
                match per_line.last_mut() {
                    Some((k, n)) if *k == l => *n += 1,
                    _ => per_line.push((l, 1)),
                }
            }
            let _ = writeln!(s, "--- trace");
            for (l, n) in per_line {
                let _ = writeln!(s, "line {l}: {n} rows");
            }
        }
    }
    Ok(s)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/modfon");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("tests/modfon")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("main.lm").is_file())
        .collect();
    dirs.sort();
    assert!(dirs.len() >= 8, "tests/modfon lost its cases");
    let tests = dirs
        .into_iter()
        .map(|d| {
            let name = golden::name_of(&d);
            let test: golden::Test = Box::new(move || {
                let got = transcript(&d)?;
                golden::compare(&d.join("expected.txt"), &got, false)
            });
            (name, test)
        })
        .collect();
    golden::run(tests)
}
