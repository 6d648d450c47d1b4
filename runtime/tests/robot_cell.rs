//! The robot part of cell files: the default cell and its home pose, a
//! cell using every section, and a folder of wrong cells each naming the
//! error it must give.

#[path = "support/robot_common.rs"]
mod robot_common;

use std::path::PathBuf;

use lm::cell::{Cell, CellOptions, ChannelValue, Jog, Servo, Tracking};
use lm::math::{translat, Real, Vec3};
use lm::robot::{IkConfig, JointKind};
use robot_common::*;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn options() -> CellOptions {
    CellOptions {
        ros_package_path: Some(fixtures().join("ros/extra").into_os_string()),
    }
}

// The home pose as the cell file writes it (0.7854 ≈ π/4 on purpose).
#[allow(clippy::approx_constant)]
#[test]
fn default_cell_loads() {
    let cell = Cell::load(&model("cells/default.toml"), &options()).unwrap();
    assert_eq!(cell.robots.len(), 1);
    let puma = &cell.robots[0];
    assert_eq!(puma.name, "puma");
    assert_eq!(puma.arm.chain.dof(), 6);
    assert_eq!(puma.arm.chain.flange_link, "link6");
    assert_eq!(puma.arm.ik.configurations(), 8);
    assert_eq!(&puma.home[..], &[0.0, 0.7854, -3.1416, 0.0, 0.7854, 0.0]);
    assert!(
        (puma.arm.tool_in_flange.translation.vector - Vec3::new(0.0, 0.0, 100.0)).norm() < 1e-12
    );
    let gripper = puma.gripper.as_ref().unwrap();
    assert_eq!(gripper.max_opening, 80.0);
    let (lo, hi) = gripper.finger.bounds();
    assert_eq!(
        (lo, hi),
        (Vec3::new(0.0, -10.0, 0.0), Vec3::new(10.0, 10.0, 50.0))
    );
    assert_eq!(puma.force.unwrap().stiffness, 50.0);
    assert_eq!(puma.servo, Servo::Ideal);
    let names: Vec<&str> = cell.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["table", "cube", "pallet"]);
    assert_eq!(cell.executive.seed, 1);
}

/// From home, ROBOT(1) moves 100 mm in a straight line in each of the 26
/// grid directions and 100 random ones, by 2 mm steps through the IK, and
/// never meets a joint limit (0.1 rad margin) or a singularity (measure
/// above 0.03; the home pose itself has about 0.08).
#[test]
fn default_home_moves_100_mm_every_way() {
    let cell = Cell::load(&model("cells/default.toml"), &options()).unwrap();
    let puma = &cell.robots[0];
    let arm = &puma.arm;
    let home_pose = arm.robot_in_station(&puma.home);
    let mut directions = Vec::new();
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                if (dx, dy, dz) != (0, 0, 0) {
                    directions.push(Vec3::new(dx as Real, dy as Real, dz as Real).normalize());
                }
            }
        }
    }
    let mut rng = Rng(100);
    while directions.len() < 126 {
        let v = Vec3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            directions.push(v.normalize());
        }
    }
    let config = IkConfig::default();
    let home_config = arm.ik.configuration_of(&arm.chain, &puma.home);
    for d in directions {
        let mut q = puma.home;
        for step in 1..=50 {
            let target = translat(&(d * (2.0 * step as Real))) * home_pose;
            q = arm
                .solve_robot(&target, &q, &config)
                .unwrap_or_else(|e| panic!("direction {d:?}, {} mm: {e}", 2 * step));
            let (dp, da) = pose_diff(&arm.robot_in_station(&q), &target);
            assert!(dp < 1e-9 && da < 1e-9);
            let measure = arm.chain.singularity_measure(&q);
            assert!(
                measure > 0.03,
                "direction {d:?}, {} mm: measure {measure}",
                2 * step
            );
            for (v, j) in q.iter().zip(&arm.chain.joints) {
                assert!(
                    *v > j.limits.min + 0.1 && *v < j.limits.max - 0.1,
                    "{}: {v}",
                    j.name
                );
            }
        }
        assert_eq!(arm.ik.configuration_of(&arm.chain, &q), home_config);
    }
}

#[test]
fn every_section_is_read() {
    let cell = Cell::load(&fixtures().join("cells/full.toml"), &options()).unwrap();
    assert_eq!(cell.executive.seed, 42);
    assert_eq!(cell.executive.quantum, 50);
    let puma = &cell.robots[0];
    // Narrowed limits are the chain's limits now.
    let j1 = &puma.arm.chain.joints[0].limits;
    assert_eq!((j1.min, j1.max, j1.velocity), (-1.0, 1.0, 1.0));
    assert_eq!(
        puma.servo,
        Servo::SecondOrder {
            bandwidth: 30.0,
            damping: 0.9
        }
    );
    assert_eq!(puma.via.radius, 5.0);
    assert_eq!(puma.cartesian.speed, 400.0);
    // Base turned 90° about z at (100, 200, 0): the flange at q has its x
    // along STATION's y.
    let q = puma.home;
    let cp = puma.arm.cp_in_station(&q);
    let in_base = puma.arm.chain.flange_in_base(&q);
    let expected = Vec3::new(
        100.0 - in_base.translation.y,
        200.0 + in_base.translation.x,
        in_base.translation.z,
    );
    assert!((cp.translation.vector - expected).norm() < 1e-9);
    // IK through base and tool respects the narrowed limits.
    let target = puma.arm.robot_in_station(&q) * translat(&Vec3::new(0.0, 0.0, 1.0));
    let q2 = puma
        .arm
        .solve_robot(&target, &q, &IkConfig::default())
        .unwrap();
    assert!((pose_diff(&puma.arm.robot_in_station(&q2), &target).0) < 1e-9);
    // The ROS robot came through package_paths and ROS_PACKAGE_PATH; its
    // continuous joint is limited by the cell now.
    let demo = &cell.robots[1];
    assert_eq!(demo.arm.chain.joints[0].kind, JointKind::Revolute);
    assert_eq!(demo.arm.chain.joints[2].limits.max, 80.0);
    assert_eq!(demo.arm.ik.configurations(), 0);
    assert!(cell.notes.iter().any(|n| n.contains("visual")));
    assert_eq!(cell.objects[0].id, 3);
    assert_eq!(cell.cameras[0].tracks, Tracking::Object("cube".into()));
    assert!(matches!(&cell.cameras[1].tracks, Tracking::Path(p) if p.ends_with("seam.traj")));
    assert_eq!(
        cell.channels[0].script[1],
        (2.5, ChannelValue::Boolean(true))
    );
    assert!(
        matches!(cell.channels[1].script[0].1, ChannelValue::Transform(t) if (t.translation.vector - Vec3::new(1.0, 2.0, 3.0)).norm() < 1e-12)
    );
    assert!(matches!(&cell.manual.jog, Jog::Script(p) if p.ends_with("jog.txt")));
}

// The files of fixtures/cells/errors are golden tests: tests/cell_errors.rs.
