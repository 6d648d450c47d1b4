//! `lm run` on the default cell: free and joint moves take the analytic
//! trapezoidal time, C = 0.5 doubles it, AVEC DUREE is kept exactly (or
//! refused with the shortest time), every trace sample respects the joint
//! speed and acceleration limits, and limit violations are errors at their
//! line with the trace kept.

use lm::cell::{Cell, CellOptions};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

#[path = "support/run.rs"]
mod run;
use run::*;

/// The rest-to-rest time of one axis (thesis ch. 3 §7).
fn axis_time(d: f64, v: f64, a: f64) -> f64 {
    let d = d.abs();
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

fn motions(r: &Run) -> Vec<(f64, f64, f64)> {
    r.report["motions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["start_s"].as_f64().unwrap(),
                m["planned_s"].as_f64().unwrap(),
                m["end_s"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn free_moves_example_takes_the_analytic_times() {
    let r = run_file(&root().join("examples/free_moves/main.lm"), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(
        r.stdout,
        std::fs::read_to_string(root().join("examples/free_moves/expected.txt")).unwrap()
    );
    let lim = limits();
    let m = motions(&r);
    assert_eq!(m.len(), 5);
    // DEPLACER AXE 1 A 0.5 from home (q1 = 0)
    let t1 = axis_time(0.5, lim[0].0, lim[0].1);
    assert!((m[0].1 - t1).abs() < 1e-9, "{} vs {t1}", m[0].1);
    // AXE 2 DE -0.2, AXE 3 DE 0.3: the slower axis sets the time
    let t2 = axis_time(0.2, lim[1].0, lim[1].1).max(axis_time(0.3, lim[2].0, lim[2].1));
    assert!((m[1].1 - t2).abs() < 1e-9, "{} vs {t2}", m[1].1);
    // back by 0.5 at C = 0.5: speeds × C, accelerations × C², twice the time
    assert!(
        (m[2].1 - 2.0 * t1).abs() < 1e-9,
        "{} vs {}",
        m[2].1,
        2.0 * t1
    );
    // AVEC DUREE = 3 is kept
    assert!((m[4].1 - 3.0).abs() < 1e-12);
    for (start, planned, end) in &m {
        assert!((end - start - planned).abs() < 1e-9);
    }
    // the trace: the end of segment 1 is the goal exactly, and the run lasts
    // at least the sum of the motions
    let seg = r.header.iter().position(|h| h == "segment").unwrap();
    let q1 = r.header.iter().position(|h| h == "q1").unwrap();
    let last1 = r.rows.iter().rfind(|row| row[seg] == 1.0).unwrap();
    assert!((last1[q1] - 0.5).abs() < 1e-12);
    assert!((last1[0] - m[0].2).abs() < 1e-12);
    let total: f64 = m.iter().map(|x| x.1).sum();
    assert!(r.report["duration_s"].as_f64().unwrap() >= total);
}

#[test]
fn every_trace_sample_respects_speed_and_acceleration() {
    let r = run_file(&root().join("examples/free_moves/main.lm"), &[]);
    assert!(r.ok, "{}", r.stderr);
    let lim = limits();
    let n = lim.len();
    let qd0 = r.header.iter().position(|h| h == "qd1").unwrap();
    let seg = r.header.iter().position(|h| h == "segment").unwrap();
    for w in r.rows.windows(2) {
        for j in 0..n {
            let (v, a) = lim[j];
            assert!(w[1][qd0 + j].abs() <= v * (1.0 + 1e-9));
            if w[0][seg] == w[1][seg] {
                let dt = w[1][0] - w[0][0];
                let acc = (w[1][qd0 + j] - w[0][qd0 + j]) / dt;
                assert!(acc.abs() <= a * (1.0 + 1e-6), "joint {} acc {acc}", j + 1);
            }
        }
    }
    let ratio = r.report["robots"][0]["max_joint_speed_ratio"]
        .as_f64()
        .unwrap();
    assert!(ratio > 0.0 && ratio <= 1.0 + 1e-9);
}

#[test]
fn too_short_a_duration_is_an_error_with_the_shortest_time() {
    let r = run_src(
        "PROGRAMME COURT;\nDEBUT\nDEPLACER AXE 1 A 0.5;\nDEPLACER AXE 1 A 0. AVEC DUREE = 0.1;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    let lim = limits();
    let shortest = axis_time(0.5, lim[0].0, lim[0].1);
    assert!(r.stderr.contains(":4:"), "{}", r.stderr);
    assert!(r.stderr.contains(&format!("{shortest:.6}")), "{}", r.stderr);
    assert_eq!(r.report["status"], "error");
    assert_eq!(r.report["errors"][0]["line"], 4);
    // the trace keeps the first move
    assert!(!r.rows.is_empty());
}

#[test]
fn a_joint_beyond_its_stop_is_an_error_naming_it() {
    let r = run_src("PROGRAMME LOIN;\nDEBUT\nDEPLACER AXE 2 A 4.;\nFIN;\n", &[]);
    assert!(!r.ok);
    assert!(r.stderr.contains("joint 2 '"), "{}", r.stderr);
    assert!(r.stderr.contains(":3:"), "{}", r.stderr);
    assert_eq!(r.report["status"], "error");
}

/// The default cell with a second-order servo, its paths made absolute.
fn second_order_cell(tag: &str) -> PathBuf {
    let models = root().join("models");
    let text = std::fs::read_to_string(models.join("cells/default.toml"))
        .unwrap()
        .replace("\"../", &format!("\"{}/", models.display()))
        .replace(
            "servo = \"ideal\"",
            "servo = { kind = \"second-order\", bandwidth = 30.0, damping = 0.9 }",
        );
    let dir = std::env::temp_dir().join(format!("lm-exec-cell-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("cell.toml");
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn the_second_order_servo_tracks_a_free_move_and_lags_behind_it() {
    let cell = second_order_cell("so");
    let r = run_file(
        &root().join("examples/free_moves/main.lm"),
        &["--cell", cell.to_str().unwrap()],
    );
    assert!(r.ok, "{}", r.stderr);
    let report = &r.report;
    let e = report["robots"][0]["max_tracking_error"].as_f64().unwrap();
    // with anticipation the axes follow within a milliradian, not exactly
    assert!(e > 0.0 && e < 1e-3, "tracking error {e}");
}

/// For every motion of a run: the planned time is the rest-to-rest time of
/// the slowest joint between the segment's start and end joints (from the
/// trace), under the limits scaled by `c[k]` (speeds × C, accelerations × C²).
fn assert_analytic(r: &Run, c: &[f64]) {
    let lim = limits();
    let cell = Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap();
    let n = lim.len();
    let seg = r.header.iter().position(|h| h == "segment").unwrap();
    let q1 = r.header.iter().position(|h| h == "q1").unwrap();
    let mut q: Vec<f64> = cell.robots[0].home.iter().copied().collect();
    for (k, m) in motions(r).iter().enumerate() {
        let end = r
            .rows
            .iter()
            .rfind(|row| row[seg] == (k + 1) as f64)
            .unwrap();
        let goal = &end[q1..q1 + n];
        let t = (0..n)
            .map(|j| axis_time(goal[j] - q[j], lim[j].0 * c[k], lim[j].1 * c[k] * c[k]))
            .fold(0.0, f64::max);
        assert!((m.1 - t).abs() < 1e-9, "motion {}: {} vs {t}", k + 1, m.1);
        q = goal.to_vec();
    }
}

#[test]
fn free_moves_of_robot_frames_take_the_time_of_their_slowest_joint() {
    let r = run_src(
        "PROGRAMME LIBRES;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
         DEPLACER ROBOT(1) DE TRANSLAT(VX, 60.) * ROT(VZ, 0.3);\n\
         DEPLACER ROBOT(1) A D AVEC VITESSE = 0.5;\n\
         DEPLACER ROBOT(1) DE TRANSLAT(VX, 60.) * ROT(VZ, 0.3) AVEC VITESSE = 0.5;\n\
         ECRIRE TEMPS_DEPL(1) >= 0.;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_analytic(&r, &[1.0, 0.5, 0.5]);
    let m = motions(&r);
    // the same move at C = 0.5 takes twice as long
    assert!(
        (m[2].1 - 2.0 * m[0].1).abs() < 1e-9,
        "{} vs {}",
        m[2].1,
        m[0].1
    );
}

#[test]
fn a_torque_beyond_the_urdf_effort_is_an_error_at_its_line() {
    let (stdout, stderr, report, trace) = run_weak(
        "torque",
        "PROGRAMME LOURD;\nDEBUT\nECRIRE \"avant\";\nDEPLACER AXE 6 A 0.5;\nFIN;\n",
    );
    assert_eq!(stdout, "avant\n");
    assert!(
        stderr.contains(":4:")
            && stderr.contains("joint 2 '")
            && stderr.contains("of robot 1: torque "),
        "{stderr}"
    );
    // the torque in its unit, and the obvious fix
    assert!(stderr.contains(" N·mm above its limit "), "{stderr}");
    assert!(
        stderr.contains("help: lower the speed coefficient"),
        "{stderr}"
    );
    assert_eq!(report["status"], "error");
    assert_eq!(report["errors"][0]["line"], 4);
    assert!(trace.starts_with("t,robot,line,segment,q1"));
}

/// A motion that fails while the program has gone on (SANS ATTENTE) is
/// reported at the DEPLACER that started it, not where the program was.
#[test]
fn a_failing_motion_under_sans_attente_names_its_own_line() {
    let (stdout, stderr, report, _) = run_weak(
        "torque-async",
        "PROGRAMME LOURD;\nDEBUT\nECRIRE \"avant\";\nDEPLACER AXE 6 A 0.5 SANS ATTENTE;\n\
         ECRIRE \"apres\";\nTANTQUE VRAI FAIRE FINFAIRE;\nFIN;\n",
    );
    assert_eq!(stdout, "avant\napres\n");
    assert!(
        stderr.contains(":4:1:")
            && stderr.contains("joint 2 '")
            && stderr.contains("of robot 1: torque "),
        "{stderr}"
    );
    assert_eq!(report["errors"][0]["line"], 4);
}

/// Runs `src` on the default cell with joint 2's effort lowered to 30 N·m
/// (it holds the arm against gravity with ~45): (stdout, stderr, report,
/// trace text).
fn run_weak(tag: &str, src: &str) -> (String, String, Value, String) {
    let src_text = src;
    let models = root().join("models");
    let dir = std::env::temp_dir().join(format!("lm-exec-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // joint 2 holds the arm against gravity with ~45 N·m: allow it 30
    let urdf = std::fs::read_to_string(models.join("puma560/puma560.urdf"))
        .unwrap()
        .replace("effort=\"186.4\"", "effort=\"30\"");
    std::fs::write(dir.join("weak.urdf"), urdf).unwrap();
    let cell = std::fs::read_to_string(models.join("cells/default.toml"))
        .unwrap()
        .replace(
            "\"../puma560/puma560.urdf\"",
            &format!("\"{}\"", dir.join("weak.urdf").display()),
        )
        .replace("\"../", &format!("\"{}/", models.display()));
    std::fs::write(dir.join("cell.toml"), cell).unwrap();
    let src = dir.join("main.lm");
    std::fs::write(&src, src_text).unwrap();
    let (t, r) = (dir.join("t.csv"), dir.join("r.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .args([
            "run".as_ref(),
            src.as_os_str(),
            "--cell".as_ref(),
            dir.join("cell.toml").as_os_str(),
        ])
        .args([
            "--trace".as_ref(),
            t.as_os_str(),
            "--report".as_ref(),
            r.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    (
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
        report,
        std::fs::read_to_string(&t).unwrap(),
    )
}

/// A program that does not compile never runs, but `--report` still says
/// why, at the source position, for a pipeline that reads only the report.
#[test]
fn a_program_that_does_not_compile_still_writes_its_report() {
    let dir = std::env::temp_dir().join(format!("lm-exec-nocompile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("main.lm");
    std::fs::write(&src, "PROGRAMME P;\nREEL X;\nDEBUT\nX := Y + 1.;\nFIN;\n").unwrap();
    let report = dir.join("r.json");
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(&src)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["status"], "error");
    assert_eq!(r["errors"][0]["line"], 4);
    assert_eq!(r["errors"][0]["column"], 6);
    assert!(r["motions"].as_array().unwrap().is_empty());
}
