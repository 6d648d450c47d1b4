//! The EN EVITANT planner (`lm::collision::plan`) on the wall scene of
//! runtime/tests/fixtures/avoid/wall.toml: the default cell's PUMA 560 with
//! its gripper over the table, a wall 150 mm high across it, from 60 mm
//! above the table on one side to the same height on the other, margin
//! 20 mm (RRT-Connect, shortcuts, fewest via points; seed 1). The figure
//! is the time of one whole plan (wall, or the thread's CPU time with
//! `LM_BENCH_CLOCK=thread-cpu`). Then the ball scenes of
//! `lm_benches::ball_scenes` that benches/peers/ompl_peer.py gives OMPL
//! (`plan/ball_wall`, `plan/ball_window`, seed 1).

use criterion::measurement::Measurement;
use criterion::Criterion;
use lm::cell::{Cell, CellOptions};
use lm::collision::{plan, PlanConfig};
use lm::executive::contacts::Contacts;
use lm::math::trsf;
use lm::robot::IkConfig;
use std::f64::consts::PI;
use std::path::Path;

fn bench<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../runtime/tests/fixtures/avoid/wall.toml");
    let cell = Cell::load(&path, &CellOptions::default()).expect("the wall cell");
    let world = Contacts::for_cell(&cell).world;
    let arm = &cell.robots[0].arm;
    let home = cell.robots[0].home;
    let ik = IkConfig::default();
    let start = arm
        .solve_robot(&trsf(523.3, -150.0, 60.0, PI, 0.870793, PI), &home, &ik)
        .expect("start in reach");
    let goal = arm
        .solve_robot(&trsf(523.3, 150.0, 60.0, PI, 0.870793, PI), &start, &ik)
        .expect("goal in reach");
    let cfg = PlanConfig {
        margin: 20.0,
        seed: 1,
        ..PlanConfig::default()
    };
    let p = plan(&world, 0, start.as_slice(), goal.as_slice(), &cfg).expect("a path");
    eprintln!(
        "plan/wall: {} nodes, {} corners",
        p.nodes,
        p.waypoints.len()
    );
    assert!(p.waypoints.len() > 2, "the wall is in the way");
    c.bench_function("plan/wall", |b| {
        b.iter(|| plan(&world, 0, start.as_slice(), goal.as_slice(), &cfg).unwrap())
    });
    for s in &lm_benches::ball_scenes::BALL_SCENES {
        let (world, robot) = lm_benches::ball_scenes::ball_world(s);
        let cfg = PlanConfig {
            margin: s.margin,
            seed: 1,
            ..PlanConfig::default()
        };
        c.bench_function(&format!("plan/ball_{}", s.name), |b| {
            b.iter(|| plan(&world, robot, &s.start, &s.goal, &cfg).unwrap())
        });
    }
}

fn main() {
    if std::env::var("LM_BENCH_CLOCK").as_deref() == Ok("thread-cpu") {
        let mut c = Criterion::default()
            .with_measurement(lm_benches::ThreadCpuTime)
            .configure_from_args();
        bench(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        bench(&mut c);
        c.final_summary();
    }
}
