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

/// The VM's side of MODFON through the library: a host that steps lines
/// gets every new line of the background task once, each turn of a CYCLE
/// before it starts and each physical statement, in order, at their lines;
/// a host that does not step lines gets only the physical statements and
/// the turns after the first.
fn vm_hands_the_host_its_units_of_work() -> Result<(), String> {
    use lm::vm::host::{WorkAt, WorkKind};
    use lm::vm::{ErrorKind, Host, PhysicalRequest, Program, RunConfig, SensorValue};
    struct Seen(bool, Vec<(WorkKind, u32)>);
    impl Host for Seen {
        fn physical(&mut self, _: &PhysicalRequest) -> Result<f64, ErrorKind> {
            Ok(0.0)
        }
        fn sensor(
            &mut self,
            _: lm::lme::opcode::Sensor,
            _: [i64; 2],
            _: f64,
        ) -> Option<Result<SensorValue, ErrorKind>> {
            None
        }
        fn robot_pose(&self, _: u32) -> Option<lm::math::Iso3> {
            None
        }
        fn steps_lines(&self) -> bool {
            self.0
        }
        fn before_work(&mut self, at: &WorkAt) -> Result<(), ErrorKind> {
            self.1.push((at.kind, at.line));
            Ok(())
        }
    }
    let src = "PROGRAMME P;\nENTIER I;\nDEBUT\nI := 0;\nCYCLE\n  I := I + 1; I := I * 2;\n  DEPLACER AXE 1 DE 0.1;\nFINCYCLE;\nECRIRE I;\nFIN;\n";
    let c = lm::frontend::compile_sources(
        &[("t.lm".to_string(), src.to_string())],
        lm::frontend::Depth::Check,
        &lm::check::CheckOptions::default(),
        &mut lm::frontend::FsLoader,
    );
    let objs = c
        .checked()
        .and_then(|k| lm::codegen::compile_all(k, &c.sources, &c.root_files()))
        .map_err(|e| format!("{e:?}"))?;
    let x = lm::link::link(&objs, &[]).map_err(|e| format!("{e:?}"))?;
    let p = Program::load(&x).map_err(|e| e.to_string())?;
    let config = RunConfig {
        cycles: Some(2),
        ..RunConfig::default()
    };
    let mut got = Vec::new();
    for lines in [true, false] {
        let mut host = Seen(lines, Vec::new());
        let mut out = Vec::new();
        lm::vm::run_with(&p, &config, &mut std::io::empty(), &mut out, &mut host)
            .map_err(|e| e.to_string())?;
        got.push(host.1);
    }
    use WorkKind::{Action as A, Line as L};
    // a turn is handed once, before it starts: the first as the CYCLE is
    // entered (a stepping host only), the second at the jump back; the end
    // of the last turn is none
    let c = |turn| WorkKind::Cycle { turn };
    let want_lines = vec![
        (L, 4),
        (c(1), 5),
        (L, 6),
        (L, 7),
        (A, 7),
        (L, 5),
        (c(2), 5),
        (L, 6),
        (L, 7),
        (A, 7),
        (L, 5),
        (L, 9),
        (L, 10),
    ];
    let want_plain = vec![(A, 7), (c(2), 5), (A, 7)];
    if got != [want_lines.clone(), want_plain.clone()] {
        return Err(format!(
            "units of work:\n got {got:?}\nwant {:?}",
            [want_lines, want_plain]
        ));
    }
    Ok(())
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/modfon");
    let dirs = golden::case_dirs(&root, "main.lm", 8);
    let mut tests: Vec<(String, golden::Test)> = vec![(
        "vm_hands_the_host_its_units_of_work".to_string(),
        Box::new(vm_hands_the_host_its_units_of_work),
    )];
    tests.extend(dirs.into_iter().map(|d| {
        let name = golden::name_of(&d);
        let test: golden::Test = Box::new(move || {
            let got = transcript(&d)?;
            golden::compare(&d.join("expected.txt"), &got, false)
        });
        (name, test)
    }));
    golden::run(tests)
}
