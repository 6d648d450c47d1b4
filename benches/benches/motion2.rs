//! The cartesian motion pipeline (Motion II) on the default cell's PUMA 560:
//! 20 cycles of two cartesian lines, a TANGENT quarter circle and a VIA
//! chain of three cartesian segments (100 motions, 183 s of motion, 9,200
//! trajectory samples), a whole `lm run` in-process with no trace kept.
//! Every 20 ms sample goes through the path, the inverse changer n°2 (IK
//! nearest the previous joints, joint speeds from the twist), the
//! cartesian, joint and torque checks before the robot moves, then the
//! RACORD axis level, the RNEA check and the direct changer.
//!
//! The figures of merit are simulated seconds per wall second and the wall
//! time per trajectory sample.

use criterion::{criterion_group, criterion_main, Criterion};
use lm::cell::{Cell, CellOptions};
use lm::check::CheckOptions;
use lm::executive::Executive;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm::vm::{self, Program, RunConfig};
use std::path::Path;

const CYCLE: &str = "PROGRAMME BANC2;
ENTIER I;
TRSF D;
DEBUT
D := ROBOT(1);
FIXER VITESSE A 0.4;
POUR I := 1 JUSQUA 20 FAIRE
DEPLACER ROBOT(1) A D * TRSF(-40., 60., -80., 0.3, 0, 0) EN CARTESIEN;
DEPLACER ROBOT(1) A D EN CARTESIEN;
DEPLACER ROBOT(1) SUIVANT CERCLE TANGENT (PI/2)
  PAR [TRANSLAT(VECT(0, 60., -60.)) * D, TRANSLAT(VECT(0, 0, -120.)) * D];
DEPLACER ROBOT(1) A D EN CARTESIEN;
DEPLACER ROBOT(1) VIA D * TRANSLAT(VECT(0, 80., 0)) EN CARTESIEN,
  D * TRANSLAT(VECT(80., 80., 0)) EN CARTESIEN A D EN CARTESIEN;
FINFAIRE;
FIN;
";

fn program() -> Program {
    let c = compile_sources(
        &[("banc2.lm".into(), CYCLE.into())],
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .expect("codegen");
    let exe = lm::link::link(&objects, &[]).expect("link");
    Program::load(&exe).expect("load")
}

/// One run: (simulated time [s], trajectory samples played).
fn run_once(program: &Program, cell: &Cell) -> (f64, usize) {
    let mut exec = Executive::for_cell(cell);
    exec.record_trace = false;
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    let time = vm::run_with(program, &config, &mut input, &mut output, &mut exec)
        .expect("the cycle runs")
        .time_s;
    let samples = exec
        .motions
        .iter()
        .map(|m| ((m.end_s - m.start_s) / exec.config.trajectory_period).ceil() as usize)
        .sum();
    (time, samples)
}

fn bench(c: &mut Criterion) {
    let cell_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    let cell = Cell::load(&cell_path, &CellOptions::default()).expect("default cell");
    let program = program();
    let (simulated, samples) = run_once(&program, &cell);
    let start = std::time::Instant::now();
    let reps = 5;
    for _ in 0..reps {
        run_once(&program, &cell);
    }
    let wall = start.elapsed().as_secs_f64() / reps as f64;
    eprintln!(
        "motion2/cartesian_cycle: {simulated:.3} s simulated, {samples} samples, in {:.3} ms wall: {:.0}x real time, {:.2} µs per sample",
        wall * 1e3,
        simulated / wall,
        wall / samples as f64 * 1e6
    );
    c.bench_function("motion2/cartesian_cycle", |b| {
        b.iter(|| run_once(&program, &cell))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
