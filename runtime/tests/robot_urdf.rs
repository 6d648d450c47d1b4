//! The URDF loader: a ROS-style description package (package:// paths,
//! binary and ASCII STL, OBJ, COLLADA visuals, a finger branch,
//! transmissions), and a folder of malformed files each naming the error
//! it must give.

#[path = "support/robot_common.rs"]
mod robot_common;

use std::path::PathBuf;

use lm::math::{Real, Vec3};
use lm::robot::{load_urdf, Shape, UrdfError, UrdfOptions};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn demo_options() -> UrdfOptions {
    UrdfOptions {
        package_paths: vec![fixtures().join("ros/ws")],
        ros_package_path: Some(
            std::env::join_paths([
                fixtures().join("ros/nothing-here"),
                fixtures().join("ros/extra"),
            ])
            .unwrap(),
        ),
        flange: Some("tool0".into()),
        ..UrdfOptions::default()
    }
}

fn demo() -> PathBuf {
    fixtures().join("ros/ws/demo_description/urdf/demo.urdf")
}

fn mesh_bounds(shape: &Shape) -> (Vec3, Vec3) {
    match shape {
        Shape::Mesh(m) => m.bounds(),
        other => panic!("expected a mesh, got {other:?}"),
    }
}

fn close(a: &Vec3, b: &Vec3) -> bool {
    (a - b).norm() < 1e-4
}

#[test]
fn ros_package_loads_as_published() {
    let loaded = load_urdf(&demo(), &demo_options()).unwrap();
    let chain = &loaded.chain;
    let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["joint1", "joint2", "slide"]);
    assert_eq!(chain.flange_link, "tool0");
    // Continuous: no limits; prismatic in mm.
    assert!(chain.joints[0].limits.min.is_infinite() && chain.joints[0].limits.max.is_infinite());
    assert_eq!(
        (chain.joints[2].limits.min, chain.joints[2].limits.max),
        (0.0, 100.0)
    );
    assert_eq!(chain.joints[2].limits.velocity, 200.0);
    assert_eq!(chain.joints[1].limits.effort, Some(40_000.0));
    assert_eq!(chain.joints[2].limits.effort, Some(100.0));
    // world and base_link are one body, fixed 100 mm up.
    let base_links: Vec<&str> = chain.bodies[0]
        .links
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    assert_eq!(base_links, ["world", "base_link"]);
    assert!(
        (chain.joints[0].origin.translation.vector - Vec3::new(0.0, 0.0, 200.0)).norm() < 1e-12
    );
    // Binary STL, metres → mm.
    let upper = &chain.bodies[1].links[0];
    let (lo, hi) = mesh_bounds(&upper.collision[0].shape);
    assert!(
        close(&lo, &Vec3::new(-50.0, -50.0, 0.0)) && close(&hi, &Vec3::new(50.0, 50.0, 400.0)),
        "{lo} {hi}"
    );
    // ASCII STL with a scale.
    let (lo, hi) = mesh_bounds(&chain.bodies[2].links[0].collision[0].shape);
    assert!(
        close(&lo, &Vec3::new(-40.0, -40.0, 0.0)) && close(&hi, &Vec3::new(40.0, 40.0, 600.0)),
        "{lo} {hi}"
    );
    // OBJ plus a sphere; the finger branch and tool0 ride on the hand body.
    let hand_body = &chain.bodies[3];
    let hand_links: Vec<&str> = hand_body.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(hand_links, ["hand", "finger", "tool0"]);
    let hand = &hand_body.links[0];
    assert_eq!(hand.collision.len(), 2);
    let (lo, hi) = mesh_bounds(&hand.collision[0].shape);
    assert!(
        close(&lo, &Vec3::new(-30.0, -60.0, -20.0)) && close(&hi, &Vec3::new(30.0, 60.0, 20.0)),
        "{lo} {hi}"
    );
    assert!(
        matches!(hand.collision[1].shape, Shape::Sphere { radius } if (radius - 10.0).abs() < 1e-12)
    );
    // A binary STL whose header starts with "solid", as CAD tools write them.
    let (lo, hi) = mesh_bounds(&hand_body.links[1].collision[1].shape);
    assert!(
        close(&lo, &Vec3::repeat(-20.0)) && close(&hi, &Vec3::repeat(20.0)),
        "{lo} {hi}"
    );
    // tool0's mesh came through ROS_PACKAGE_PATH.
    let (lo, hi) = mesh_bounds(&hand_body.links[2].collision[0].shape);
    assert!(
        close(&lo, &Vec3::new(-10.0, -10.0, 0.0)) && close(&hi, &Vec3::new(10.0, 10.0, 60.0)),
        "{lo} {hi}"
    );
    assert!((chain.flange_in_body.translation.vector - Vec3::new(0.0, 0.0, 50.0)).norm() < 1e-12);
    // Visuals: the primitive stays, the three COLLADA/missing meshes go, with one note.
    assert_eq!(chain.bodies[0].links[1].visual.len(), 1);
    assert!(upper.visual.is_empty());
    let visual_notes: Vec<&String> = loaded
        .notes
        .iter()
        .filter(|n| n.contains("visual"))
        .collect();
    assert_eq!(visual_notes.len(), 1, "{:?}", loaded.notes);
    assert!(
        visual_notes[0].contains("3 mesh(es)"),
        "{}",
        visual_notes[0]
    );
    // The finger joint is held, and said so.
    assert!(
        loaded.notes.iter().any(|n| n.contains("finger_joint")),
        "{:?}",
        loaded.notes
    );
}

#[test]
fn fixed_links_merge_their_inertia_into_the_body() {
    let chain = load_urdf(&demo(), &demo_options()).unwrap().chain;
    let hand = &chain.bodies[3].inertial;
    // hand 0.5 kg at its origin + tool0 0.25 kg at 60 mm.
    assert!((hand.mass - 0.75).abs() < 1e-12);
    assert!(
        (hand.com - Vec3::new(0.0, 0.0, 20.0)).norm() < 1e-9,
        "{}",
        hand.com
    );
    // Izz unchanged by the shift along z: 500 + 100 kg·mm².
    assert!((hand.inertia[(2, 2)] - 600.0).abs() < 1e-9);
    // Ixx gains both parallel-axis terms: 0.5·20² + 0.25·40².
    let expected: Real = 500.0 + 100.0 + 0.5 * 400.0 + 0.25 * 1600.0;
    assert!(
        (hand.inertia[(0, 0)] - expected).abs() < 1e-9,
        "{}",
        hand.inertia
    );
    // A rotated inertial keeps its trace.
    let upper = &chain.bodies[1].inertial;
    assert!((upper.inertia.trace() - (0.03 + 0.025 + 0.004) * 1e6).abs() < 1e-6);
}

#[test]
fn default_flange_is_the_end_of_the_longest_chain() {
    let options = UrdfOptions {
        flange: None,
        ..demo_options()
    };
    let loaded = load_urdf(&demo(), &options).unwrap();
    let chain = loaded.chain;
    assert_eq!(chain.flange_link, "finger");
    assert_eq!(chain.dof(), 4);
    // the choice is named, as a note the binaries print
    assert!(
        loaded
            .notes
            .iter()
            .any(|n| n
                .contains("no flange given: the chain ends at link `finger` (4 moving joints)")),
        "{:?}",
        loaded.notes
    );
}

#[test]
fn package_path_order_and_missing_packages() {
    // Without ROS_PACKAGE_PATH the tool package is not found.
    let options = UrdfOptions {
        ros_package_path: None,
        ..demo_options()
    };
    match load_urdf(&demo(), &options) {
        Err(UrdfError::PackageNotFound {
            package,
            link,
            searched,
            ..
        }) => {
            assert_eq!(package, "demo_tools");
            assert_eq!(link, "tool0");
            assert!(!searched.is_empty());
        }
        other => panic!("{other:?}"),
    }
    // ROS_PACKAGE_PATH alone (both packages through it) works too.
    let options = UrdfOptions {
        package_paths: vec![],
        ros_package_path: Some(
            std::env::join_paths([fixtures().join("ros/ws"), fixtures().join("ros/extra")])
                .unwrap(),
        ),
        ..demo_options()
    };
    assert!(load_urdf(&demo(), &options).is_ok());
}

// The files of fixtures/urdf_errors are golden tests: tests/cell_errors.rs.

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = load_urdf(&fixtures().join("none.urdf"), &UrdfOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::Io { .. }));
    assert!(e.to_string().contains("none.urdf"));
}
