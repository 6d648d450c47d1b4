//! Every `examples/*/main.lm` runs with `lm run` (on the example's
//! `cell.toml` when it has one) and prints exactly its `expected.txt` (when
//! the example has one); where it has an `expected_final.txt`, each robot's
//! last trace row (its final pose, `robot x y z psi theta phi` to 3
//! decimals) is that file.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn examples_print_their_expected_output() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut ran = 0;
    for entry in std::fs::read_dir(&root).expect("examples/ exists") {
        let dir = entry.expect("dir entry").path();
        let (main, expected) = (dir.join("main.lm"), dir.join("expected.txt"));
        if !main.exists() || !expected.exists() {
            continue;
        }
        let tmp = tempfile::tempdir().expect("a temporary folder");
        let trace = tmp.path().join("t.csv");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_lm"));
        cmd.arg("run").arg(&main).arg("--trace").arg(&trace);
        if dir.join("cell.toml").exists() {
            cmd.arg("--cell").arg(dir.join("cell.toml"));
        }
        let out = cmd.output().expect("run lm");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{}: {stderr}", main.display());
        let want = std::fs::read_to_string(&expected).expect("expected.txt");
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            want,
            "{}",
            main.display()
        );
        let finals = dir.join("expected_final.txt");
        if finals.exists() {
            let want = std::fs::read_to_string(&finals).expect("expected_final.txt");
            let text = std::fs::read_to_string(&trace).expect("the trace");
            assert_eq!(final_poses(&text), want, "{}", main.display());
        }
        ran += 1;
    }
    assert!(ran >= 1, "no example with an expected.txt ran");
}

/// Each robot's last trace row: `robot x y z psi theta phi`, 3 decimals.
fn final_poses(trace: &str) -> String {
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).expect("a trace column");
    let (r, x) = (col("robot"), col("x"));
    let mut last: Vec<(String, Vec<String>)> = Vec::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let pose = f[x..x + 6]
            .iter()
            .map(|v| format!("{:.3}", v.parse::<f64>().unwrap()))
            .collect();
        match last.iter_mut().find(|(k, _)| k == f[r]) {
            Some(e) => e.1 = pose,
            None => last.push((f[r].to_string(), pose)),
        }
    }
    last.sort();
    last.iter()
        .map(|(k, p)| format!("{k} {}\n", p.join(" ")))
        .collect()
}
