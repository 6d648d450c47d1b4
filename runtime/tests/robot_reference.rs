//! The models against reference data from established tools, kept as files
//! in tests/data (written by benches/peers/make_data.py): the toolbox's
//! Puma560().fkine, pinocchio's RNEA on our PUMA URDF, and the UR5 and Panda
//! of example-robot-data through our URDF loader.

#[path = "support/robot_common.rs"]
mod robot_common;

use std::path::PathBuf;

use lm::math::{Real, Vec3};
use lm::robot::{load_urdf, DynamicsWorkspace, GeometryLoading, UrdfOptions};
use robot_common::*;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Rows of a CSV file with a header, as numbers, checked against `header`.
fn csv(name: &str, header: &str) -> Vec<Vec<Real>> {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header), "{name}: header");
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<Real>().unwrap())
                .collect()
        })
        .collect()
}

#[test]
fn puma_fk_matches_the_robotics_toolbox() {
    let chain = load("puma560/puma560.urdf");
    let rows = csv(
        "puma560_fk.csv",
        "q1,q2,q3,q4,q5,q6,x,y,z,r00,r01,r02,r10,r11,r12,r20,r21,r22",
    );
    assert_eq!(rows.len(), 50);
    for r in rows {
        let t = chain.flange_in_base(&r[0..6]);
        let p = t.translation.vector;
        let dp = (p - Vec3::new(r[6], r[7], r[8])).norm();
        assert!(dp < 1e-6, "q={:?}: position off by {dp} mm", &r[0..6]);
        let m = t.rotation.to_rotation_matrix();
        for i in 0..3 {
            for j in 0..3 {
                let d = (m[(i, j)] - r[9 + 3 * i + j]).abs();
                assert!(d < 1e-9, "q={:?}: r{i}{j} off by {d}", &r[0..6]);
            }
        }
    }
}

fn check_rnea(file: &str, tolerance: Real) {
    let chain = load("puma560/puma560.urdf");
    let header = "q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,tau1,tau2,tau3,tau4,tau5,tau6";
    let rows = csv(file, header);
    assert_eq!(rows.len(), 30);
    let mut ws = DynamicsWorkspace::default();
    let g = Vec3::new(0.0, 0.0, -9810.0);
    for r in rows {
        let tau = chain.inverse_dynamics(&r[0..6], &r[6..12], &r[12..18], &g, &mut ws);
        for i in 0..6 {
            // N·mm here, N·m there.
            let d = (tau[i] / 1000.0 - r[18 + i]).abs();
            assert!(
                d < tolerance,
                "{file} row q={:?}: tau{} = {} vs {} N m",
                &r[0..6],
                i + 1,
                tau[i] / 1000.0,
                r[18 + i]
            );
        }
    }
}

#[test]
fn puma_rnea_matches_pinocchio() {
    check_rnea("puma560_rnea.csv", 1e-9);
}

#[test]
fn puma_rnea_matches_the_toolbox_rigid_body_rne() {
    check_rnea("puma560_rne_toolbox.csv", 1e-9);
}

fn json() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(data("ur5_panda_fk.json")).unwrap()).unwrap()
}

/// The published URDFs load as they are (their meshes are not shipped
/// here, so geometry is skipped) and give the toolbox's poses for every
/// end link the data lists.
#[test]
fn ur5_and_panda_from_example_robot_data_match_the_toolbox() {
    let doc = json();
    for name in ["ur5", "panda"] {
        let robot = &doc["robots"][name];
        let file = data(
            robot["urdf_copy"]
                .as_str()
                .unwrap()
                .trim_start_matches("runtime/tests/data/"),
        );
        let arm = robot["arm_joints"].as_u64().unwrap() as usize;
        let mut ends = vec![robot["end_link"].as_str().unwrap().to_string()];
        for e in robot["other_end_links"].as_array().unwrap() {
            ends.push(e.as_str().unwrap().to_string());
        }
        for end in ends {
            let options = UrdfOptions {
                flange: Some(end.clone()),
                geometry: GeometryLoading::None,
                ..UrdfOptions::default()
            };
            let chain = load_urdf(&file, &options)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .chain;
            assert_eq!(chain.dof(), arm, "{name} to {end}");
            let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
            let expected: Vec<&str> = robot["joint_names"].as_array().unwrap()[..arm]
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            assert_eq!(names, expected);
            let samples = robot["samples"].as_array().unwrap();
            assert!(samples.len() >= 10);
            for s in samples {
                let q: Vec<Real> = s["q"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let p = &s["poses"][end.as_str()];
                let pos: Vec<Real> = p["position_mm"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let rot: Vec<Real> = p["rotation"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .flat_map(|row| row.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()))
                    .collect();
                let t = chain.flange_in_base(&q[..arm]);
                let dp = (t.translation.vector - Vec3::new(pos[0], pos[1], pos[2])).norm();
                assert!(dp < 1e-6, "{name} {end} q={q:?}: {dp} mm");
                let m = t.rotation.to_rotation_matrix();
                for i in 0..3 {
                    for j in 0..3 {
                        assert!(
                            (m[(i, j)] - rot[3 * i + j]).abs() < 1e-9,
                            "{name} {end}: r{i}{j}"
                        );
                    }
                }
            }
        }
    }
}

/// The published arms have no closed form here (UR5: offset wrist; Panda:
/// seven axes): the damped least-squares solver takes them, from warm
/// starts 0.1 rad off, back onto the toolbox poses.
#[test]
fn ur5_and_panda_inverse_kinematics_by_damped_least_squares() {
    let doc = json();
    for (name, end) in [("ur5", "tool0"), ("panda", "panda_link8")] {
        let robot = &doc["robots"][name];
        let file = data(
            robot["urdf_copy"]
                .as_str()
                .unwrap()
                .trim_start_matches("runtime/tests/data/"),
        );
        let arm = robot["arm_joints"].as_u64().unwrap() as usize;
        let options = UrdfOptions {
            flange: Some(end.to_string()),
            geometry: GeometryLoading::None,
            ..UrdfOptions::default()
        };
        let chain = load_urdf(&file, &options).unwrap().chain;
        let ik = lm::robot::IkSolver::for_chain(&chain);
        assert_eq!(ik.configurations(), 0, "{name} has no closed form");
        for s in robot["samples"].as_array().unwrap() {
            let q: Vec<Real> = s["q"].as_array().unwrap()[..arm]
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let target = chain.flange_in_base(&q);
            let start: Vec<Real> = q
                .iter()
                .zip(&chain.joints)
                .map(|(v, j)| (v + 0.1).clamp(j.limits.min, j.limits.max))
                .collect();
            let config = lm::robot::IkConfig::default();
            let got = ik
                .solve(&chain, &target, &start, &config)
                .unwrap_or_else(|e| panic!("{name} q={q:?}: {e}"));
            let t = chain.flange_in_base(&got);
            assert!((t.translation.vector - target.translation.vector).norm() <= 1e-9);
            assert!(t.rotation.angle_to(&target.rotation) <= 1e-9);
        }
    }
}
