//! Malformed `.lmt` and `.traj` files are refused with their line: each
//! file of tests/data/lmt_errors and tests/data/traj_errors sits next to a
//! `.expected` holding the rendered diagnostics (`LINE:COL: error: …`), one
//! test per file (libtest-mimic, so a failure names its file).
//! `LM_BLESS=1 cargo test -p lm-planner --test diagnostics` rewrites them.

use libtest_mimic::{Arguments, Failed, Trial};
use lm::diagnostic::SourceMap;
use lm::traj::TrajTable;
use lm_planner::{plan, PlanConfig};
use std::path::{Path, PathBuf};

fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    assert!(!v.is_empty());
    v
}

fn compare(path: &Path, got: &str) -> Result<(), String> {
    let exp = path.with_extension("expected");
    if std::env::var("LM_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&exp, got).map_err(|e| format!("{}: {e}", exp.display()))?;
        return Ok(());
    }
    let want = std::fs::read_to_string(&exp).unwrap_or_default();
    if want == got {
        Ok(())
    } else {
        Err(format!(
            "{}:\n--- want\n{want}--- got\n{got}",
            path.display()
        ))
    }
}

/// A malformed specification is refused with its line.
fn specification(p: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut map = SourceMap::new();
    let file = map.add("spec", text.clone());
    let diags = match plan(&text, file, &PlanConfig::default()) {
        Ok(_) => return Err(format!("{}: accepted", p.display())),
        Err(d) => d,
    };
    let mut got = String::new();
    for d in &diags {
        let (_, line, col) = map.locate(d.span);
        got.push_str(&format!("{line}:{col}: {}: {}\n", d.severity, d.message));
    }
    compare(p, &got)
}

/// A malformed table is refused with its line.
fn table(p: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(p).unwrap();
    match TrajTable::parse(&text) {
        Ok(_) => Err(format!("{}: accepted", p.display())),
        Err(e) => {
            let msg = e.to_string();
            let msg = msg
                .strip_prefix(&format!("line {}: ", e.line()))
                .unwrap_or(&msg);
            compare(p, &format!("{}: error: {msg}\n", e.line()))
        }
    }
}

fn main() {
    let mut trials = Vec::new();
    for (dir, ext, test) in [
        (
            "lmt_errors",
            "lmt",
            specification as fn(&Path) -> Result<(), String>,
        ),
        ("traj_errors", "traj", table),
    ] {
        for p in files(dir, ext) {
            let name = format!("{dir}/{}", p.file_name().unwrap().to_string_lossy());
            trials.push(Trial::test(name, move || test(&p).map_err(Failed::from)));
        }
    }
    // The valid table beside them reads.
    trials.push(Trial::test("valid.traj", || {
        let ok = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/valid.traj"),
        )
        .unwrap();
        let rows = TrajTable::parse(&ok)
            .map_err(|e| Failed::from(e.to_string()))?
            .rows
            .len();
        if rows == 2 {
            Ok(())
        } else {
            Err(format!("valid.traj: {rows} rows, not 2").into())
        }
    }));
    libtest_mimic::run(&Arguments::from_args(), trials).exit()
}
