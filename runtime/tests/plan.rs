//! The joint-space planner on a gantry (three prismatic joints carrying a
//! 20 mm ball): nothing in the way gives the direct move, a wall between
//! two tables is passed over, a goal inside the wall is an error naming
//! the solids, identical seeds give identical paths, and every point of
//! the planned segments (sampled finer than the resolution's bound) keeps
//! the margin.

#[path = "support/robot_common.rs"]
mod robot_common;

use std::path::Path;

use lm::collision::{plan, PlanConfig, PlanError, World};
use lm::math::{Iso3, Real, Vec3};
use lm::robot::{parse_urdf, Chain, UrdfOptions};

fn gantry() -> Chain {
    let joint = |name: &str, parent: &str, child: &str, axis: &str, lo: Real, hi: Real| {
        format!(
            r#"<joint name="{name}" type="prismatic">
    <parent link="{parent}"/><child link="{child}"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{axis}"/>
    <limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/>
  </joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="gantry">
  <link name="frame"/>
  {}
  <link name="carriage"/>
  {}
  <link name="beam"/>
  {}
  <link name="ball"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
</robot>"#,
        joint("x", "frame", "carriage", "1 0 0", -0.5, 0.5),
        joint("y", "carriage", "beam", "0 1 0", -0.5, 0.5),
        joint("z", "beam", "ball", "0 0 1", 0.0, 0.8),
    );
    parse_urdf(&urdf, Path::new("gantry.urdf"), &UrdfOptions::default())
        .unwrap()
        .chain
}

/// Two tables (z below 50 mm) at x = ±300 and, with `wall`, a wall 40 mm
/// thick at x = 0 up to z = 400 mm spanning the whole y stroke.
fn scene(wall: bool) -> (World, usize) {
    let mut w = World::new();
    let b = |lo: Vec3, hi: Vec3| robot_common::box_mesh(lo, hi);
    for x in [-300.0, 300.0] {
        w.add_object(
            &format!("table{}", if x < 0.0 { 1 } else { 2 }),
            &b(
                Vec3::new(x - 150.0, -150.0, 0.0),
                Vec3::new(x + 150.0, 150.0, 50.0),
            ),
            Iso3::identity(),
        )
        .unwrap();
    }
    if wall {
        w.add_object(
            "wall",
            &b(Vec3::new(-20.0, -600.0, 0.0), Vec3::new(20.0, 600.0, 400.0)),
            Iso3::identity(),
        )
        .unwrap();
    }
    let start = [-300.0, 0.0, 100.0];
    let r = w
        .add_robot("gantry", &gantry(), Iso3::identity(), None, &start)
        .unwrap();
    (w, r)
}

const START: [Real; 3] = [-300.0, 0.0, 100.0];
const GOAL: [Real; 3] = [300.0, 0.0, 100.0];

fn config(seed: u64) -> PlanConfig {
    PlanConfig {
        margin: 10.0,
        seed,
        ..PlanConfig::default()
    }
}

/// The smallest clearance along the polyline, sampled every 0.5 mm.
fn polyline_clearance(world: &World, robot: usize, path: &[Vec<Real>]) -> Real {
    let mut w = world.clone();
    let mut least = Real::INFINITY;
    for seg in path.windows(2) {
        let len = (0..3)
            .map(|j| (seg[1][j] - seg[0][j]).powi(2))
            .sum::<Real>()
            .sqrt();
        let k = (len / 0.5).ceil().max(1.0) as usize;
        for i in 0..=k {
            let s = i as Real / k as Real;
            let q: Vec<Real> = (0..3)
                .map(|j| seg[0][j] + s * (seg[1][j] - seg[0][j]))
                .collect();
            w.place(robot, &q);
            if let Some(c) = w.clearance(robot, 1e9) {
                least = least.min(c.distance);
            }
        }
    }
    least
}

#[test]
fn nothing_in_the_way_is_the_direct_move() {
    let (w, r) = scene(false);
    let p = plan(&w, r, &START, &GOAL, &config(1)).unwrap();
    assert_eq!(p.waypoints, vec![START.to_vec(), GOAL.to_vec()]);
    assert_eq!(p.nodes, 0);
}

#[test]
fn a_wall_between_two_tables_is_passed_over_with_the_margin() {
    let (w, r) = scene(true);
    let p = plan(&w, r, &START, &GOAL, &config(7)).unwrap();
    assert!(p.waypoints.len() >= 3, "{:?}", p.waypoints);
    assert_eq!(p.waypoints.first().unwrap(), &START.to_vec());
    assert_eq!(p.waypoints.last().unwrap(), &GOAL.to_vec());
    // over the wall: the ball (radius 20) keeps 10 mm above z = 400
    let top = p.waypoints.iter().map(|q| q[2]).fold(0.0, Real::max);
    assert!(top >= 430.0 - 1e-6, "highest corner {top}");
    let c = polyline_clearance(&w, r, &p.waypoints);
    assert!(c >= 10.0 - 0.01, "clearance {c}");
    // the fewest corners: no corner can be skipped
    assert!(p.waypoints.len() <= 6, "{} corners", p.waypoints.len());
}

#[test]
fn identical_seeds_give_identical_paths() {
    let (w, r) = scene(true);
    let a = plan(&w, r, &START, &GOAL, &config(42)).unwrap();
    let b = plan(&w, r, &START, &GOAL, &config(42)).unwrap();
    let bits = |p: &lm::collision::Plan| -> Vec<u64> {
        p.waypoints.iter().flatten().map(|x| x.to_bits()).collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.nodes, b.nodes);
}

#[test]
fn a_goal_inside_the_wall_names_the_bodies() {
    let (w, r) = scene(true);
    let e = plan(&w, r, &START, &[0.0, 0.0, 200.0], &config(3)).unwrap_err();
    match &e {
        PlanError::Blocked { which, a, b, .. } => {
            assert_eq!(*which, "goal");
            assert_eq!(a, "gantry/ball");
            assert_eq!(b, "wall");
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("wall"), "{e}");
}

#[test]
fn a_goal_walled_in_is_no_path_within_the_budget() {
    // the wall up to the top of the z stroke: nothing passes
    let mut w = World::new();
    w.add_object(
        "wall",
        &robot_common::box_mesh(
            Vec3::new(-20.0, -700.0, -100.0),
            Vec3::new(20.0, 700.0, 900.0),
        ),
        Iso3::identity(),
    )
    .unwrap();
    let r = w
        .add_robot("gantry", &gantry(), Iso3::identity(), None, &START)
        .unwrap();
    let cfg = PlanConfig {
        max_nodes: 2000,
        ..config(5)
    };
    let e = plan(&w, r, &START, &GOAL, &cfg).unwrap_err();
    assert!(matches!(e, PlanError::NoPath { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("no path found") && text.contains("wall"),
        "{text}"
    );
}
