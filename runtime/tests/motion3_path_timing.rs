//! Path motions timed within every limit (lm.md §8, issue #15) on real
//! arms: a line the nominal trapezoid would push past a joint's
//! acceleration runs, with a warning, stays on the line to 1e-3 mm, keeps
//! every joint within its speed and acceleration limits on every sample
//! (the servo interpolates the samples' speeds linearly, so its ticks stay
//! within them too), and takes within 1 % of the time TOPP-RA gives for the
//! same joint path and limits (benches/peers/topp_lm_lines.py, its figures
//! in tests/data/topp_lm_lines.json). The PUMA is the project's model; the
//! UR3, Unitree Z1 and Franka Panda are example-robot-data's (URDFs
//! unchanged), used when the package is installed.
//!
//! `LM_TOPP_EXPORT=1` writes the joint paths the reference is computed
//! from (tests/data/topp_lm_lines_input.json).

// joints are indexed alike in several vectors (limits, speeds, rows)
#![allow(clippy::needless_range_loop)]

#[path = "support/run.rs"]
mod run;

#[path = "support/robot_common.rs"]
mod robot_common;
use lm::cell::{Cell, CellOptions};
use lm::math::{Real, Vec3};
use run::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn share() -> Option<PathBuf> {
    robot_common::example_robot_data_share()
}

/// An example-robot-data arm as the robot of a cell like the default one
/// (its URDF unchanged).
struct Arm {
    name: &'static str,
    /// under `share/example-robot-data`
    urdf: &'static str,
    flange: &'static str,
    home: &'static str,
    joint_acceleration: &'static str,
}

const UR3: Arm = Arm {
    name: "ur3",
    urdf: "robots/ur_description/urdf/ur3_robot.urdf",
    flange: "tool0",
    home: "[0, -1.5708, 1.5708, -1.5708, -1.5708, 0]",
    joint_acceleration: "[3, 3, 3, 3, 3, 3]",
};

/// Unitree Z1: six joints (the gripper's, off the chain to link06, is held).
const Z1: Arm = Arm {
    name: "z1",
    urdf: "robots/z1_description/urdf/z1.urdf",
    flange: "link06",
    home: "[0, 1.5, -1.0, -0.5, 0, 0]",
    joint_acceleration: "[3, 3, 3, 3, 3, 3]",
};

/// Franka Panda: seven joints, its hand as the flange (the fingers held),
/// from its "ready" pose.
const PANDA: Arm = Arm {
    name: "panda",
    urdf: "robots/panda_description/urdf/panda.urdf",
    flange: "panda_hand",
    home: "[0, -0.785, 0, -2.356, 0, 1.571, 0.785]",
    joint_acceleration: "[2, 2, 2, 2, 2, 2, 2]",
};

/// `arm`'s cell (written to `dir`), or None without example-robot-data.
fn erd_cell(dir: &Path, arm: &Arm) -> Option<PathBuf> {
    let share = share()?;
    let urdf = share.join(arm.urdf);
    if !urdf.is_file() {
        return None;
    }
    let cell = format!(
        "package_paths = [{:?}]\n\
         [executive]\ntrajectory_period = 0.020\nservo_period = 0.001\n\
         controller_ips = 2.0e6\nquantum = 100\nseed = 1\n\
         [[robot]]\nname = \"{}\"\nurdf = {:?}\nflange = \"{}\"\n\
         base = [0, 0, 0, 0, 0, 0]\ntool = [0, 0, 0, 0, 0, 0]\n\
         home = {}\n\
         joint_acceleration = {}\n\
         cartesian = {{ speed = 250, acceleration = 1000, rot_speed = 1.0, rot_acceleration = 4.0 }}\n\
         via = {{ radius = 10.0, rot_radius = 0.1 }}\nservo = \"ideal\"\n",
        share.parent().unwrap(),
        arm.name,
        urdf,
        arm.flange,
        arm.home,
        arm.joint_acceleration,
    );
    let path = dir.join(format!("{}.toml", arm.name));
    std::fs::write(&path, cell).unwrap();
    Some(path)
}

struct Case {
    name: &'static str,
    /// `DE …` of the line
    by: &'static str,
    /// what the warning names
    limit: &'static str,
}

/// Runs `case` in `cell`, checks it and gives its joint path for TOPP-RA.
fn check_line(cell_path: &Path, case: &Case) -> Value {
    let cell = Cell::load(cell_path, &CellOptions::default()).unwrap();
    let robot = &cell.robots[0];
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        format!(
            "PROGRAMME L;\nDEBUT\nDEPLACER ROBOT(1) DE {} EN CARTESIEN;\nFIN;\n",
            case.by
        ),
    )
    .unwrap();
    let run = run_file(&main, &["--cell", cell_path.to_str().unwrap()]);
    let name = case.name;
    assert!(run.ok, "{name}: {}", run.stderr);
    let w = run.report["warnings"][0]["message"].as_str().unwrap_or("");
    assert!(
        w.starts_with("slowed by ") && w.ends_with(case.limit),
        "{name}: {w}"
    );
    assert_eq!(run.report["warnings"][0]["line"], 3);
    assert!(
        run.stderr.contains("main.lm:3:1: warning: slowed by "),
        "{}",
        run.stderr
    );
    let start = robot.arm.robot_in_station(&robot.home);
    let rows = run.segment(1);
    let last = run.pose(rows.last().unwrap());
    let (a, b) = (start.translation.vector, last.translation.vector);
    let u = (b - a).normalize();
    let dof = robot.arm.chain.dof();
    let t = run.col("t");
    let mut prev = (run.motion(0, "start_s"), vec![0.0; dof]);
    let mut path_s = vec![0.0];
    let mut path_q: Vec<Vec<Real>> = vec![robot.home.iter().copied().collect()];
    let q1 = run.col("q1");
    for r in &rows {
        let p: Vec3 = run.pose(r).translation.vector;
        let off = off_line(&p, &a, &u);
        assert!(off <= 1e-6, "{name}: {off} mm off the line at t = {}", r[t]);
        let qd = run.qd(r, dof);
        for j in 0..dof {
            let (v, acc) = (
                robot.arm.chain.joints[j].limits.velocity,
                robot.joint_acceleration[j],
            );
            assert!(
                qd[j].abs() <= v * (1.0 + 1e-6),
                "{name}: joint {} speed {}",
                j + 1,
                qd[j]
            );
            let dq = (qd[j] - prev.1[j]) / (r[t] - prev.0);
            assert!(
                dq.abs() <= acc * (1.0 + 1e-6),
                "{name}: joint {} acceleration {dq} at t = {}",
                j + 1,
                r[t]
            );
        }
        prev = (r[t], qd);
        path_s.push((p - a).dot(&u));
        path_q.push(r[q1..q1 + dof].to_vec());
    }
    let planned = run.motion(0, "planned_s");
    let end = rows.last().unwrap()[t] - run.motion(0, "start_s");
    assert!(
        (planned - end).abs() < 1e-9,
        "{name}: planned {planned}, ran {end}"
    );
    // slower than the trapezoid: the warning's time is the difference
    let added: Real = w["slowed by ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let c = robot.cartesian;
    let length = (b - a).norm();
    let trapezoid = if length >= c.speed * c.speed / c.acceleration {
        length / c.speed + c.speed / c.acceleration
    } else {
        2.0 * (length / c.acceleration).sqrt()
    };
    assert!(
        (planned - trapezoid - added).abs() < 1e-3,
        "{name}: {planned} {trapezoid} {added}"
    );
    json!({
        "name": name,
        "s": path_s,
        "q": path_q,
        "vmax": robot.arm.chain.joints.iter().map(|j| j.limits.velocity).collect::<Vec<_>>(),
        "amax": robot.joint_acceleration.iter().copied().collect::<Vec<_>>(),
        "speed": c.speed,
        "acceleration": c.acceleration,
        "planned_s": planned,
    })
}

/// The case's TOPP-RA time, from the kept reference data.
fn reference(name: &str) -> Option<Real> {
    let text =
        std::fs::read_to_string(root().join("runtime/tests/data/topp_lm_lines.json")).ok()?;
    let v: Value = serde_json::from_str(&text).unwrap();
    v["cases"][name]["duration_s"].as_f64()
}

fn compare(paths: &[Value]) {
    if std::env::var_os("LM_TOPP_EXPORT").is_some() {
        let file = root().join("runtime/tests/data/topp_lm_lines_input.json");
        let mut all: Value = std::fs::read_to_string(&file)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(json!({ "cases": {} }));
        for p in paths {
            all["cases"][p["name"].as_str().unwrap()] = p.clone();
        }
        std::fs::write(&file, serde_json::to_string(&all).unwrap()).unwrap();
    }
    for p in paths {
        let name = p["name"].as_str().unwrap();
        let planned = p["planned_s"].as_f64().unwrap();
        let topp = reference(name).unwrap_or_else(|| panic!("{name}: no TOPP-RA reference"));
        let gap = (planned - topp) / topp;
        assert!(
            gap.abs() <= 0.01,
            "{name}: {planned} s vs TOPP-RA {topp} s ({:+.2} %)",
            100.0 * gap
        );
    }
}

#[test]
fn puma_lines_past_a_joint_acceleration_are_slowed_within_every_limit() {
    let cell = root().join("runtime/tests/data/motion3/puma_slow.toml");
    let cases = [
        Case {
            name: "puma_x150",
            by: "TRANSLAT(VX, 150.)",
            limit: "joint 2 'joint2' acceleration",
        },
        Case {
            name: "puma_z100",
            by: "TRANSLAT(VZ, -100.)",
            limit: "joint 2 'joint2' acceleration",
        },
    ];
    let paths: Vec<Value> = cases.iter().map(|c| check_line(&cell, c)).collect();
    compare(&paths);
}

/// `cases` on `arm` (skipped with a message without example-robot-data).
fn erd_lines(arm: &Arm, cases: &[Case]) {
    let dir = tempfile::tempdir().unwrap();
    let Some(cell) = erd_cell(dir.path(), arm) else {
        eprintln!(
            "skipped: example-robot-data is not installed (pip install example-robot-data): \
             the {} lines are not run",
            arm.name
        );
        return;
    };
    let paths: Vec<Value> = cases.iter().map(|c| check_line(&cell, c)).collect();
    compare(&paths);
}

#[test]
fn ur3_lines_past_a_joint_acceleration_are_slowed_within_every_limit() {
    erd_lines(
        &UR3,
        &[
            Case {
                name: "ur3_z50",
                by: "TRANSLAT(VZ, -50.)",
                limit: "joint 3 'elbow_joint' acceleration",
            },
            Case {
                name: "ur3_y100",
                by: "TRANSLAT(VY, 100.)",
                limit: "joint 2 'shoulder_lift_joint' acceleration",
            },
        ],
    );
}

#[test]
fn z1_lines_past_a_joint_acceleration_are_slowed_within_every_limit() {
    erd_lines(
        &Z1,
        &[
            Case {
                name: "z1_z50",
                by: "TRANSLAT(VZ, -50.)",
                limit: "joint 3 'joint3' acceleration",
            },
            Case {
                name: "z1_y100",
                by: "TRANSLAT(VY, 100.)",
                limit: "joint 1 'joint1' acceleration",
            },
        ],
    );
}

#[test]
fn panda_lines_past_a_joint_acceleration_are_slowed_within_every_limit() {
    erd_lines(
        &PANDA,
        &[
            Case {
                name: "panda_z50",
                by: "TRANSLAT(VZ, -50.)",
                limit: "joint 4 'panda_joint4' acceleration",
            },
            Case {
                name: "panda_x100",
                by: "TRANSLAT(VX, 100.)",
                limit: "joint 2 'panda_joint2' acceleration",
            },
        ],
    );
}

#[test]
fn a_line_within_every_limit_keeps_its_trapezoid_and_warns_nothing() {
    let src = "PROGRAMME L;\nDEBUT\nDEPLACER ROBOT(1) DE TRANSLAT(VX, 150.) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(run.report["warnings"].as_array().unwrap().len(), 0);
    let c = default_cell().robots[0].cartesian;
    // 150 mm < v²/a: the triangle
    assert!(150.0 < c.speed * c.speed / c.acceleration);
    let want = 2.0 * (150.0 / c.acceleration).sqrt();
    assert!((run.motion(0, "planned_s") - want).abs() < 1e-9);
}

/// Every joint within its speed and acceleration limits on every sample of
/// robot 1's rows.
fn within_joint_limits(run: &Run, cell: &Cell, what: &str) {
    let robot = &cell.robots[0];
    let dof = robot.arm.chain.dof();
    let t = run.col("t");
    let mut prev = (run.motion(0, "start_s"), vec![0.0; dof]);
    for r in run.segment(1) {
        let qd = run.qd(r, dof);
        for j in 0..dof {
            let (v, a) = (
                robot.arm.chain.joints[j].limits.velocity,
                robot.joint_acceleration[j],
            );
            let acc = (qd[j] - prev.1[j]) / (r[t] - prev.0);
            assert!(
                qd[j].abs() <= v * (1.0 + 1e-6),
                "{what}: joint {} speed {}",
                j + 1,
                qd[j]
            );
            assert!(
                acc.abs() <= a * (1.0 + 1e-6),
                "{what}: joint {} acceleration {acc}",
                j + 1
            );
        }
        prev = (r[t], qd);
    }
}

#[test]
fn short_via_chains_of_any_mix_are_slowed_within_every_limit() {
    let cell_path = root().join("runtime/tests/data/motion3/puma_slow.toml");
    let cell = Cell::load(&cell_path, &CellOptions::default()).unwrap();
    for (what, via, goal) in [
        ("libre then cartesien", "EN LIBRE", "EN CARTESIEN"),
        ("cartesien then libre", "EN CARTESIEN", "EN LIBRE"),
        ("cartesien twice", "EN CARTESIEN", "EN CARTESIEN"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let main = dir.path().join("main.lm");
        std::fs::write(
            &main,
            format!(
                "PROGRAMME V;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
                 DEPLACER ROBOT(1) VIA D * TRSF(20, 0, -20, 0, 0, 0) {via} A D * TRSF(40, 0, 0, 0, 0, 0) {goal};\nFIN;\n"
            ),
        )
        .unwrap();
        let run = run_file(&main, &["--cell", cell_path.to_str().unwrap()]);
        assert!(run.ok, "{what}: {}", run.stderr);
        let w = run.report["warnings"][0]["message"].as_str().unwrap_or("");
        assert!(w.starts_with("slowed by "), "{what}: {w}");
        within_joint_limits(&run, &cell, what);
        let end = run.pose(run.segment(1).last().unwrap());
        let robot = &cell.robots[0];
        let goal =
            robot.arm.robot_in_station(&robot.home) * lm::math::trsf(40.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(
            (end.translation.vector - goal.translation.vector).norm() < 1e-6,
            "{what}"
        );
        if what == "cartesien twice" {
            // the blended cartesian chain keeps the cartesian acceleration:
            // velocity changes between the rows' mean velocities
            let t = run.col("t");
            let rows = run.segment(1);
            let mut mids: Vec<(Real, Vec3)> = Vec::new();
            let mut prev = (
                run.motion(0, "start_s"),
                robot.arm.robot_in_station(&robot.home).translation.vector,
            );
            for r in &rows {
                let p = run.pose(r).translation.vector;
                mids.push((0.5 * (r[t] + prev.0), (p - prev.1) / (r[t] - prev.0)));
                prev = (r[t], p);
            }
            let top = mids
                .windows(2)
                .map(|w| (w[1].1 - w[0].1).norm() / (w[1].0 - w[0].0))
                .fold(0.0, Real::max);
            assert!(top <= robot.cartesian.acceleration * (1.0 + 1e-3), "{top}");
        }
    }
}

#[test]
fn a_circle_past_a_joint_acceleration_is_slowed_within_every_limit() {
    let cell_path = root().join("runtime/tests/data/motion3/puma_slow.toml");
    let cell = Cell::load(&cell_path, &CellOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME C;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
         DEPLACER ROBOT(1) SUIVANT CERCLE PAR [D * TRSF(40, 40, 0, 0, 0, 0), D * TRSF(80, 0, 0, 0, 0, 0)];\nFIN;\n",
    )
    .unwrap();
    let run = run_file(&main, &["--cell", cell_path.to_str().unwrap()]);
    assert!(run.ok, "{}", run.stderr);
    let w = run.report["warnings"][0]["message"].as_str().unwrap_or("");
    assert!(
        w.starts_with("slowed by ") && w.ends_with("acceleration"),
        "{w}"
    );
    within_joint_limits(&run, &cell, "circle");
    // on the circle through the three points: centre (40, 0, 0) from D,
    // radius 40 mm, in D's xy plane
    let robot = &cell.robots[0];
    let d = robot.arm.robot_in_station(&robot.home);
    for r in run.segment(1) {
        let local = d.inverse() * run.pose(r);
        let p = local.translation.vector;
        let off = ((p - Vec3::new(40.0, 0.0, 0.0)).norm() - 40.0).abs() + p.z.abs();
        assert!(off < 1e-6, "{off} mm off the circle");
    }
}

#[test]
fn a_line_past_a_joint_torque_is_slowed_within_it() {
    // the PUMA with 1 N·m for joint 1 (the URDF gives 97.6): the line's
    // trapezoid asks 1.46 N·m of it; at rest joint 1 bears no gravity
    let dir = tempfile::tempdir().unwrap();
    let urdf = std::fs::read_to_string(root().join("models/puma560/puma560.urdf")).unwrap();
    let weak = urdf.replacen("effort=\"97.6\"", "effort=\"1.0\"", 1);
    assert_ne!(weak, urdf);
    std::fs::write(dir.path().join("puma.urdf"), weak).unwrap();
    let default = std::fs::read_to_string(root().join("models/cells/default.toml")).unwrap();
    let robot: String = default
        .lines()
        .skip_while(|l| !l.starts_with("[executive]"))
        .take_while(|l| !l.starts_with("[robot.gripper]"))
        .map(|l| match l.starts_with("urdf = ") {
            true => "urdf = \"puma.urdf\"\n".to_string(),
            false => format!("{l}\n"),
        })
        .collect();
    let cell_path = dir.path().join("cell.toml");
    std::fs::write(&cell_path, robot).unwrap();
    let cell = Cell::load(&cell_path, &CellOptions::default()).unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME L;\nDEBUT\nDEPLACER ROBOT(1) DE TRANSLAT(VZ, -100.) EN CARTESIEN;\nFIN;\n",
    )
    .unwrap();
    let run = run_file(&main, &["--cell", cell_path.to_str().unwrap()]);
    assert!(run.ok, "{}", run.stderr);
    let w = run.report["warnings"][0]["message"].as_str().unwrap_or("");
    assert!(
        w.starts_with("slowed by ") && w.ends_with("joint 1 'joint1' torque"),
        "{w}"
    );
    let peak = run.report["robots"][0]["peak_joint_torques"][0]
        .as_f64()
        .unwrap();
    assert!(peak <= 1000.0 * (1.0 + 1e-6), "{peak} N·mm");
    assert!(peak > 900.0, "{peak} N·mm: the torque should bind");
    within_joint_limits(&run, &cell, "torque");
}

/// The case: a 40 mm VIA with a LIBRE and a CARTESIEN point on the
/// default cell's PUMA. Its joint-space blend summed a braking and a
/// starting segment past the cartesian acceleration (2,618 mm/s² for
/// 1,500); it is slowed until the moved frame keeps every cartesian limit
/// as well as every joint's, with the warning.
#[test]
fn mixed_via_blends_keep_the_cartesian_limits() {
    let cell = default_cell();
    let robot = &cell.robots[0];
    let dof = robot.arm.chain.dof();
    let lim = robot.cartesian;
    for (what, via, goal) in [
        ("libre then cartesien", "EN LIBRE", "EN CARTESIEN"),
        ("cartesien then libre", "EN CARTESIEN", "EN LIBRE"),
    ] {
        let run = run_src(&format!(
            "PROGRAMME V;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
             DEPLACER ROBOT(1) VIA D * TRSF(20, 0, -20, 0, 0, 0) {via} A D * TRSF(40, 0, 0, 0, 0, 0) {goal};\nFIN;\n"
        ), &[]);
        assert!(run.ok, "{what}: {}", run.stderr);
        let w = run.report["warnings"][0]["message"].as_str().unwrap_or("");
        assert!(w.starts_with("slowed by "), "{what}: {w}");
        within_joint_limits(&run, &cell, what);
        // the moved frame (ROBOT(1)) from each row's (q, q̇) by the direct
        // changer; its accelerations as the change between rows
        let (t, q1) = (run.col("t"), run.col("q1"));
        let mut prev = (run.motion(0, "start_s"), Vec3::zeros(), Vec3::zeros());
        let (mut top_v, mut top_a, mut top_w, mut top_al) = (0.0, 0.0, 0.0, 0.0);
        for r in run.segment(1) {
            let (cp, v_cp, w) = robot.arm.cp_state(&r[q1..q1 + dof], &run.qd(r, dof));
            let tool = (cp * robot.arm.tool_in_flange).translation.vector;
            let v = v_cp + w.cross(&(tool - cp.translation.vector));
            let dt = r[t] - prev.0;
            top_v = Real::max(top_v, v.norm());
            top_w = Real::max(top_w, w.norm());
            top_a = Real::max(top_a, (v - prev.1).norm() / dt);
            top_al = Real::max(top_al, (w - prev.2).norm() / dt);
            prev = (r[t], v, w);
        }
        let ok = |value: Real, limit: Real| value <= limit * (1.0 + 1e-6);
        assert!(ok(top_v, lim.speed), "{what}: speed {top_v}");
        assert!(ok(top_a, lim.acceleration), "{what}: acceleration {top_a}");
        assert!(ok(top_w, lim.rot_speed), "{what}: rotation speed {top_w}");
        assert!(
            ok(top_al, lim.rot_acceleration),
            "{what}: rotation acceleration {top_al}"
        );
        let end = run.pose(run.segment(1).last().unwrap());
        let goal = home_pose() * lm::math::trsf(40.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(
            (end.translation.vector - goal.translation.vector).norm() < 1e-6,
            "{what}"
        );
    }
}
