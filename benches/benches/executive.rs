//! The executive on a long cycle of free moves (40 cycles of six free and
//! joint moves, 295 s of motion) on the default cell's PUMA 560, two ways:
//!
//! - `servo_1ms`: the cell's periods (trajectory 20 ms) with the
//!   second-order servo simulated every 1 ms (profile set point, six axes
//!   integrated, tracking error), limit checks and RNEA every 20 ms;
//! - `samples_1ms`: the trajectory period set to 1 ms, so every millisecond
//!   has a profile sample, limit checks, RNEA torques, the RACORD axis level
//!   and ROBOT(i) by the direct changer (ideal servo).
//!
//! The figure of merit is simulated seconds per wall second.

use criterion::{criterion_group, criterion_main, Criterion};
use lm::cell::{Cell, CellOptions, Servo};
use lm::check::CheckOptions;
use lm::executive::Executive;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm::vm::{self, Program, RunConfig};
use std::path::Path;

const CYCLE: &str = "PROGRAMME BANC;
ENTIER I;
TRSF DEPART;
DEBUT
DEPART := ROBOT(1);
POUR I := 1 JUSQUA 40 FAIRE
DEPLACER AXE 1 A 0.6, AXE 2 DE -0.3, AXE 4 A 1.;
DEPLACER ROBOT(1) DE TRANSLAT(VZ, 80.);
DEPLACER AXE 3 DE 0.4, AXE 5 A 0.3, AXE 6 A 2.;
FIXER VITESSE A 0.5;
DEPLACER ROBOT(1) A DEPART;
FIXER VITESSE A 1.;
DEPLACER AXE 1 A -0.6, AXE 6 A 0.;
DEPLACER ROBOT(1) A DEPART AVEC DUREE = 1.5;
FINFAIRE;
FIN;
";

fn program() -> Program {
    let c = compile_sources(
        &[("banc.lm".into(), CYCLE.into())],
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

#[derive(Clone, Copy)]
enum Way {
    Servo1ms,
    Samples1ms,
}

fn executive(cell: &Cell, way: Way) -> Executive {
    let mut cell = cell.clone();
    if let Way::Servo1ms = way {
        cell.robots[0].servo = Servo::SecondOrder {
            bandwidth: 30.0,
            damping: 0.9,
        };
    }
    let mut e = Executive::for_cell(&cell);
    if let Way::Samples1ms = way {
        e.config.trajectory_period = cell.executive.servo_period;
    }
    e.record_trace = false;
    e
}

fn run_once(program: &Program, cell: &Cell, way: Way) -> f64 {
    let mut exec = executive(cell, way);
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    vm::run_with(program, &config, &mut input, &mut output, &mut exec)
        .expect("the cycle runs")
        .time_s
}

fn bench(c: &mut Criterion) {
    let cell_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    let cell = Cell::load(&cell_path, &CellOptions::default()).expect("default cell");
    let program = program();
    for (name, way) in [
        ("servo_1ms", Way::Servo1ms),
        ("samples_1ms", Way::Samples1ms),
    ] {
        let simulated = run_once(&program, &cell, way);
        let start = std::time::Instant::now();
        let reps = 5;
        for _ in 0..reps {
            run_once(&program, &cell, way);
        }
        let wall = start.elapsed().as_secs_f64() / reps as f64;
        eprintln!(
            "executive/{name}: {simulated:.3} s simulated in {:.3} ms wall: {:.0}x real time",
            wall * 1e3,
            simulated / wall
        );
        c.bench_function(&format!("executive/{name}"), |b| {
            b.iter(|| run_once(&program, &cell, way))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
