//! A whole program (examples/free_moves) run in-process against recording
//! RACORD controllers: the axis level receives exactly the trace's samples,
//! their periods add up to the motions' durations, and the cartesian level
//! of the recorder keeps the free segments it is sent.

use lm::cell::{Cell, CellOptions};
use lm::check::CheckOptions;
use lm::executive::recorder::{Command, Recorder, Shared};
use lm::executive::Executive;
use lm::frontend::{compile_paths, Depth};
use lm::robot::racord::IdealAxes;
use lm::robot::CartesianLevel;
use lm::vm::{self, Program, RunConfig};
use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_axis_level_receives_every_trajectory_sample() {
    let main = root().join("examples/free_moves/main.lm");
    let c = compile_paths(&[main], Depth::Check, &CheckOptions::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .unwrap();
    let program = Program::load(&lm::link::link(&objects, &[]).unwrap()).unwrap();
    let cell = Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap();
    let r = &cell.robots[0];
    let recorder = Rc::new(RefCell::new(Recorder::new(
        IdealAxes::limits_of(&r.arm, &r.joint_acceleration),
        r.cartesian,
        r.home,
        r.arm.cp_in_station(&r.home),
    )));
    let mut exec = Executive::for_cell(&cell);
    exec.controllers[0] = Box::new(Shared(recorder.clone()));
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    vm::run_with(&program, &config, &mut input, &mut output, &mut exec).unwrap();
    let rec = recorder.borrow();
    let samples: Vec<_> = rec.axis_samples().collect();
    assert_eq!(samples.len(), exec.trace.len());
    assert!(samples.len() > 100);
    for (s, row) in samples.iter().zip(&exec.trace) {
        assert_eq!(s.position.as_slice(), row.q.as_slice());
        assert_eq!(s.velocity.as_slice(), row.qd.as_slice());
        assert!(s.period > 0.0 && s.period <= exec.config.trajectory_period + 1e-12);
    }
    let sent: f64 = samples.iter().map(|s| s.period).sum();
    let planned: f64 = exec.motions.iter().map(|m| m.planned_s).sum();
    assert!((sent - planned).abs() < 1e-9, "{sent} vs {planned}");
    assert_eq!(rec.position, exec.robots[0].q);
}

#[test]
fn the_cartesian_level_keeps_its_free_segments_and_samples() {
    let cell = Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap();
    let r = &cell.robots[0];
    let cp = r.arm.cp_in_station(&r.home);
    let mut rec = Recorder::new(
        IdealAxes::limits_of(&r.arm, &r.joint_acceleration),
        r.cartesian,
        r.home,
        cp,
    );
    let goal = cp * lm::math::trsf(0.0, 0.0, 50.0, 0.0, 0.0, 0.0);
    rec.move_free(&goal, 0.5).unwrap();
    assert_eq!(rec.cp(), goal);
    assert_eq!(
        rec.commands,
        vec![Command::FreeSegment {
            cp_goal: goal,
            speed_factor: 0.5
        }]
    );
}
