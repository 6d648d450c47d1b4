//! Runs `lm run` on a program with a trace and a report, in a fresh
//! temporary folder removed once they are read back, and reads them back;
//! with the default cell's robot. Shared by the executive's and Motion II's
//! tests (`#[path = "support/run.rs"] mod run;`).
#![allow(dead_code)]

use lm::cell::{Cell, CellOptions};
use lm::math::{trsf, Iso3, Real};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root (`shared/` is its sibling).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One run: its status, output, report and trace rows.
pub struct Run {
    pub ok: bool,
    pub stdout: String,
    pub stderr: String,
    pub report: Value,
    /// The trace's column names.
    pub header: Vec<String>,
    /// The trace's rows (empty when the run wrote no trace).
    pub rows: Vec<Vec<f64>>,
}

impl Run {
    /// Column index of `name` in the trace.
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// The rows of motion `segment` (1-based).
    pub fn segment(&self, segment: usize) -> Vec<&Vec<f64>> {
        let c = self.col("segment");
        self.rows
            .iter()
            .filter(|r| r[c] as usize == segment)
            .collect()
    }

    /// ROBOT(i) of a row.
    pub fn pose(&self, row: &[f64]) -> Iso3 {
        let c = self.col("x");
        trsf(
            row[c],
            row[c + 1],
            row[c + 2],
            row[c + 3],
            row[c + 4],
            row[c + 5],
        )
    }

    /// The report's motions.
    pub fn motions(&self) -> Vec<Value> {
        self.report["motions"]
            .as_array()
            .cloned()
            .unwrap_or_default()
    }

    /// A motion's field as a number.
    pub fn motion(&self, k: usize, field: &str) -> f64 {
        self.motions()[k][field].as_f64().unwrap()
    }

    /// Joint speeds of a row.
    pub fn qd(&self, row: &[f64], joints: usize) -> Vec<f64> {
        let c = self.col("qd1");
        row[c..c + joints].to_vec()
    }
}

/// `lm run main --trace --report` plus `extra` arguments; the trace and the
/// report go to a temporary folder removed before returning.
pub fn run_file(main: &Path, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (t, r) = (dir.path().join("t.csv"), dir.path().join("r.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(main)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r)
        .args(extra)
        .output()
        .expect("run lm");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(&r).expect("report")).unwrap();
    let text = std::fs::read_to_string(&t).unwrap_or_default();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
        report,
        header,
        rows,
    }
}

/// `lm run main --trace --report` plus `extra`, which must succeed: its
/// stdout, trace and report as bytes (for tests of determinism).
pub fn run_bytes(main: &Path, extra: &[&str]) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (t, r) = (dir.path().join("t.csv"), dir.path().join("r.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(main)
        .args(extra)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r)
        .output()
        .expect("run lm");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        out.stdout,
        std::fs::read(&t).expect("trace"),
        std::fs::read(&r).expect("report"),
    )
}

/// A program `src` (plus `files` beside it) run in a fresh temporary
/// folder, removed afterwards.
/// `src` run as `main.lm` in a fresh temporary folder with `extra`
/// arguments (trace and report kept in the result).
pub fn run_main(src: &str, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    run_file(&main, extra)
}

pub fn run_src(src: &str, files: &[(&str, &str)]) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let f = dir.path().join("main.lm");
    std::fs::write(&f, src).unwrap();
    run_file(&f, &[])
}

pub fn default_cell() -> Cell {
    Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap()
}

/// Joint (velocity, acceleration) limits of the default cell's robot 1.
pub fn limits() -> Vec<(f64, f64)> {
    let cell = default_cell();
    let r = &cell.robots[0];
    r.arm
        .chain
        .joints
        .iter()
        .zip(r.joint_acceleration.iter())
        .map(|(j, &a)| (j.limits.velocity, a))
        .collect()
}

/// ROBOT(1) at the default cell's home joints.
pub fn home_pose() -> Iso3 {
    let cell = default_cell();
    let r = &cell.robots[0];
    r.arm.robot_in_station(&r.home)
}

/// Distance of point `p` from the line through `a` along `u` (unit) [mm].
pub fn off_line(p: &lm::math::Vec3, a: &lm::math::Vec3, u: &lm::math::Vec3) -> Real {
    let d = p - a;
    (d - u * d.dot(u)).norm()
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
