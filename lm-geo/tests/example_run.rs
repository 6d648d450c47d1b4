//! examples/prise_boite end to end: lmgeo translates main.lmg, the LM runs
//! in the example's cell as `lm run main.lm --cell cell.toml --trace` does
//! (the same library calls), and the trace shows ROBOT(1), the gripper's
//! frame, at the approach, the grasp and the approach again, each to
//! 1e-3 mm and 1e-6 rad of the closed-form poses.

use lm::cell::{Cell, CellOptions};
use lm::check::CheckOptions;
use lm::executive::{Executive, TraceRow};
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm::math::{rot, translat, trsf, Iso3, Vec3, PI};
use lm::vm::{self, FilePolicy, Program, RunConfig};
use lm_geo::{translate_path, Options};
use std::path::PathBuf;

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/prise_boite")
}

/// The box in the table's frame, from the models by hand: its bottom
/// (`dessous`, z = 130 − 6√2 in the box frame, normal +z) on the table top
/// turns the box's z axis down (a half turn about x, so x stays along the
/// table's x); r3 (x = −20 − 6√2) 150 mm behind the table's front edge
/// (x = −300) puts the box origin at x = −300 + 150 + 20 + 6√2; r4 (y = 15,
/// normal −y, so +y of the table) 415 mm inside the left edge (y = 400)
/// puts it at y = 0.
fn box_in_table() -> Iso3 {
    let a = 6.0 * 2f64.sqrt();
    translat(&Vec3::new(-130.0 + a, 0.0, 130.0 - a)) * rot(&Vec3::x(), PI).expect("axis")
}

/// The thesis' grasp (ch. 5 §5.2): `TRANSLAT(VECT(-1,0,-1),12.)*ROT(VZ,PI)`.
fn grasp_in_box() -> Iso3 {
    let v = Vec3::new(-1.0, 0.0, -1.0).normalize() * 12.0;
    translat(&v) * rot(&Vec3::z(), PI).expect("axis")
}

/// The approach: `haut` 150 mm from r1 instead of 50, i.e. 100 mm further
/// out along r1's normal (−z of the box).
fn approach_in_box() -> Iso3 {
    translat(&Vec3::new(0.0, 0.0, -100.0)) * grasp_in_box()
}

/// The 1-based line of the generated LM that holds `needle` (the n-th
/// occurrence, from 0).
fn line_of(lm: &str, needle: &str, n: usize) -> u32 {
    lm.lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .nth(n)
        .map(|(i, _)| i as u32 + 1)
        .unwrap_or_else(|| panic!("no {needle} (#{n}) in\n{lm}"))
}

/// The last trace row of the motion on `line`.
fn end_of_motion(trace: &[TraceRow], line: u32) -> &TraceRow {
    trace
        .iter()
        .rev()
        .find(|r| r.line == line && r.robot == 1)
        .unwrap_or_else(|| panic!("no trace row for line {line}"))
}

fn assert_pose(row: &TraceRow, want: &Iso3, what: &str) {
    let p = row.pose;
    let got = trsf(p[0], p[1], p[2], p[3], p[4], p[5]);
    let dt = (got.translation.vector - want.translation.vector).norm();
    let dr = got.rotation.angle_to(&want.rotation);
    assert!(
        dt < 1e-3 && dr < 1e-6,
        "{what}: ROBOT(1) at {p:?}, want {want:?} (off by {dt:e} mm, {dr:e} rad)"
    );
}

#[test]
fn the_robot_brings_the_gripper_to_the_solved_grasp_and_approach() {
    let dir = example();
    let t = translate_path(&dir.join("main.lmg"), &Options::default());
    let errors: Vec<&str> = t
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.as_str())
        .collect();
    let lm = t.lm.clone().unwrap_or_else(|| panic!("{errors:#?}"));

    let c = compile_sources(
        &[("main.lm".to_string(), lm.clone())],
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    let msgs: Vec<&str> = c.diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert!(msgs.is_empty(), "{msgs:#?}");
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .expect("compiles");
    let exe = lm::link::link(&objects, &[]).expect("links");
    let program = Program::load(&exe).expect("loads");
    let cell = Cell::load(&dir.join("cell.toml"), &CellOptions::default()).expect("the cell");
    let mut exec = Executive::for_cell(&cell);
    exec.record_trace = true;
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        files: FilePolicy {
            program_dir: dir.clone(),
            ..FilePolicy::default()
        },
        ..RunConfig::default()
    };
    let mut out = Vec::new();
    let run = vm::run_with(&program, &config, &mut &b""[..], &mut out, &mut exec);
    let printed = String::from_utf8_lossy(&out).into_owned();
    assert!(run.is_ok(), "{run:?}\n{printed}");

    // The table's pose comes from the cell, the rest from the models.
    let table = trsf(600.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let boite = table * box_in_table();
    let grasp = boite * grasp_in_box();
    let approach = boite * approach_in_box();
    // In round numbers: the gripper 130 mm above the table top, its z axis
    // down, then 100 mm higher.
    let round =
        |x: f64, z: f64| translat(&Vec3::new(x, 0.0, z)) * rot(&Vec3::y(), PI).expect("axis");
    assert!((grasp.translation.vector - round(470.0, 130.0).translation.vector).norm() < 1e-9);
    assert!(grasp.rotation.angle_to(&round(470.0, 130.0).rotation) < 1e-12);

    // The three moves of the program, found by their generated text: the
    // approach (SITUATION(3)), the grasp (SITUATION(2)), the approach again.
    let to_approach = "DEPLACER OBJET(1) A OBJET(3) * SITUATION(3)";
    let to_grasp = "DEPLACER OBJET(1) A OBJET(3) * SITUATION(2)";
    for (line, want, what) in [
        (line_of(&lm, to_approach, 0), &approach, "approach"),
        (line_of(&lm, to_grasp, 0), &grasp, "grasp"),
        (line_of(&lm, to_approach, 1), &approach, "approach again"),
    ] {
        assert_pose(end_of_motion(&exec.trace, line), want, what);
    }
    // Each is a motion of its own that ends there (not a pass through).
    let segments: std::collections::BTreeSet<u32> = exec.trace.iter().map(|r| r.segment).collect();
    assert_eq!(segments.len(), 4, "the wrist turn and three moves");
    assert_eq!(
        printed,
        std::fs::read_to_string(dir.join("expected.txt")).expect("expected.txt")
    );
}
