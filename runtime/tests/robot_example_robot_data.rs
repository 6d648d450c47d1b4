//! Real ROS models load unchanged: the Kinova j2s6s200, Baxter and Tiago
//! URDFs (and Panda without a flange is refused with the candidate links) of the PyPI package example-robot-data (COLLADA meshes). The
//! package is found through `EXAMPLE_ROBOT_DATA_SHARE` (its
//! `share/example-robot-data` folder) or the `python3` on PATH
//! (`pip install example-robot-data`); without it the test says so and
//! passes.

#[path = "support/robot_common.rs"]
mod robot_common;
use lm::cell::{Cell, CellOptions};
use lm::robot::Shape;
use std::path::PathBuf;

fn share() -> Option<PathBuf> {
    robot_common::example_robot_data_share()
}

struct Case {
    name: &'static str,
    urdf: &'static str,
    flange: &'static str,
    joints: usize,
    home: &'static str,
}

const CASES: &[Case] = &[
    Case {
        name: "kinova",
        urdf: "robots/kinova_description/robots/kinova.urdf",
        flange: "j2s6s200_end_effector",
        joints: 6,
        home: "[0, 3.14, 3.14, 0, 3.14, 0]",
    },
    Case {
        name: "baxter",
        urdf: "robots/baxter_description/urdf/baxter.urdf",
        flange: "right_hand_link",
        joints: 7,
        home: "[0, 0, 0, 0, 0, 0, 0]",
    },
    Case {
        name: "tiago",
        urdf: "robots/tiago_description/robots/tiago.urdf",
        flange: "arm_tool_link",
        joints: 8,
        home: "[0.1, 0.2, 0, 0, 0.5, 0, 0, 0]",
    },
];

#[test]
fn kinova_baxter_and_tiago_load_with_their_collada_meshes() {
    let Some(share) = share() else {
        eprintln!("skipped: example-robot-data is not installed (pip install example-robot-data)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("lm-erd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // package://example-robot-data/… resolves from the folder above it
    let packages = share.parent().unwrap();
    for c in CASES {
        let accelerations = vec!["5"; c.joints].join(", ");
        let cell = format!(
            "package_paths = [{packages:?}]\n[[robot]]\nname = \"{}\"\nurdf = {:?}\n\
             flange = \"{}\"\njoint_acceleration = [{accelerations}]\nhome = {}\n\
             cartesian = {{ speed = 200, acceleration = 1000, rot_speed = 1.0, rot_acceleration = 4.0 }}\n",
            c.name,
            share.join(c.urdf),
            c.flange,
            c.home
        );
        let path = dir.join(format!("{}.toml", c.name));
        std::fs::write(&path, cell).unwrap();
        let loaded = Cell::load(&path, &CellOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        let chain = &loaded.robots[0].arm.chain;
        assert_eq!(chain.joints.len(), c.joints, "{}", c.name);
        assert_eq!(chain.flange_link, c.flange, "{}", c.name);
        let meshes = chain
            .bodies
            .iter()
            .flat_map(|b| &b.links)
            .flat_map(|l| l.collision.iter().chain(&l.visual))
            .filter(|g| matches!(g.shape, Shape::Mesh(_)))
            .count();
        assert!(meshes > 0, "{}: no mesh was read", c.name);
    }
    // Panda without a flange: its longest chain ends on a finger.
    let path = dir.join("panda.toml");
    let cell = format!(
        "package_paths = [{packages:?}]\n[[robot]]\nname = \"panda\"\nurdf = {:?}\n\
         joint_acceleration = [5, 5, 5, 5, 5, 5, 5]\n\
         cartesian = {{ speed = 200, acceleration = 1000, rot_speed = 1.0, rot_acceleration = 4.0 }}\n",
        share.join("robots/panda_description/urdf/panda.urdf")
    );
    std::fs::write(&path, cell).unwrap();
    let e = Cell::load(&path, &CellOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("a gripper finger"), "{e}");
    assert!(e.contains("`panda_hand`"), "the candidates are listed: {e}");
}
