//! Malformed `.lmt` and `.traj` files are refused with their line: each
//! file of tests/data/lmt_errors and tests/data/traj_errors sits next to a
//! `.expected` holding the rendered diagnostics (`LINE:COL: error: …`).
//! `LM_BLESS=1 cargo test -p lm-planner --test diagnostics` rewrites them.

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

fn compare(path: &Path, got: &str) -> Option<String> {
    let exp = path.with_extension("expected");
    if std::env::var("LM_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&exp, got).unwrap();
        return None;
    }
    let want = std::fs::read_to_string(&exp).unwrap_or_default();
    (want != got).then(|| format!("{}:\n--- want\n{want}--- got\n{got}", path.display()))
}

#[test]
fn malformed_specifications_are_refused_with_their_line() {
    let mut bad = Vec::new();
    for p in files("lmt_errors", "lmt") {
        let text = std::fs::read_to_string(&p).unwrap();
        let mut map = SourceMap::new();
        let file = map.add("spec", text.clone());
        let diags = match plan(&text, file, &PlanConfig::default()) {
            Ok(_) => {
                bad.push(format!("{}: accepted", p.display()));
                continue;
            }
            Err(d) => d,
        };
        let mut got = String::new();
        for d in &diags {
            let (_, line, col) = map.locate(d.span);
            got.push_str(&format!("{line}:{col}: {}: {}\n", d.severity, d.message));
        }
        bad.extend(compare(&p, &got));
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn malformed_tables_are_refused_with_their_line() {
    let mut bad = Vec::new();
    for p in files("traj_errors", "traj") {
        let text = std::fs::read_to_string(&p).unwrap();
        match TrajTable::parse(&text) {
            Ok(_) => bad.push(format!("{}: accepted", p.display())),
            Err(e) => {
                let msg = e.to_string();
                let msg = msg
                    .strip_prefix(&format!("line {}: ", e.line()))
                    .unwrap_or(&msg);
                bad.extend(compare(&p, &format!("{}: error: {msg}\n", e.line())))
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    let ok = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/valid.traj"),
    )
    .unwrap();
    assert_eq!(TrajTable::parse(&ok).unwrap().rows.len(), 2);
}
