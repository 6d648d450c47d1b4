//! Runs `lm run` on a program with the default cell and reads back its
//! trace and report (shared by the executive's tests).
#![allow(dead_code)]

use lm::cell::{Cell, CellOptions};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub struct Run {
    pub ok: bool,
    pub stdout: String,
    pub stderr: String,
    pub report: Value,
    pub trace: Vec<Vec<f64>>,
    pub header: Vec<String>,
}

pub fn run_file(main: &Path, tag: &str) -> Run {
    let dir = std::env::temp_dir().join(format!("lm-exec-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (t, r) = (dir.join("t.csv"), dir.join("r.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(main)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r)
        .output()
        .expect("run lm");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(&r).expect("report")).unwrap();
    let text = std::fs::read_to_string(&t).expect("trace");
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let trace = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
        report,
        trace,
        header,
    }
}

pub fn run_src(src: &str, tag: &str) -> Run {
    let dir = std::env::temp_dir().join(format!("lm-exec-src-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("main.lm");
    std::fs::write(&f, src).unwrap();
    run_file(&f, tag)
}

/// Joint (velocity, acceleration) limits of the default cell's robot 1.
pub fn limits() -> Vec<(f64, f64)> {
    let cell = Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap();
    let r = &cell.robots[0];
    r.arm
        .chain
        .joints
        .iter()
        .zip(r.joint_acceleration.iter())
        .map(|(j, &a)| (j.limits.velocity, a))
        .collect()
}

impl Run {
    /// The trace column named `name`.
    pub fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }
}

/// (line, start_s, planned_s, end_s, stopped_by) of each motion of the
/// report.
pub fn motion_rows(r: &Run) -> Vec<(u64, f64, f64, f64, Option<u64>)> {
    r.report["motions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["line"].as_u64().unwrap(),
                m["start_s"].as_f64().unwrap(),
                m["planned_s"].as_f64().unwrap(),
                m["end_s"].as_f64().unwrap(),
                m["stopped_by"].as_u64(),
            )
        })
        .collect()
}
