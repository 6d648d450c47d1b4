//! The joint-space check (`--cell --from`): a table the PUMA of
//! tests/data/joints/puma.toml plays within its limits passes, with joints
//! that put the tool on every sample; with one limit narrowed (position,
//! speed, acceleration) the check names the first sample and joint that
//! break it, which the tests find again from the passing run's joints. The
//! command line is tested on the same cases (exit status, `FILE:LINE:COL`).

use lm::cell::{Cell, CellOptions, CellRobot};
use lm::diagnostic::FileId;
use lm::math::{trsf_params, Iso3};
use lm::traj::TrajTable;
use lm_planner::joints::{
    check_table, row_lines, JointCheck, JointCheckConfig, JointCheckError, JointQuantity, Placement,
};
use lm_planner::{plan, PlanConfig};
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/joints")
        .join(rel)
}

fn puma() -> CellRobot {
    let cell = Cell::load(&data("puma.toml"), &CellOptions::default()).unwrap();
    cell.robots.into_iter().next().unwrap()
}

fn table() -> TrajTable {
    let text = std::fs::read_to_string(data("line.lmt")).unwrap();
    let p = plan(&text, FileId(0), &PlanConfig::default()).unwrap();
    // Through the text, as the executive would read it.
    TrajTable::parse(&p.table_text()).unwrap()
}

/// The tool where the robot's home joints put it, and 20 mm lower.
fn start(robot: &CellRobot) -> Placement {
    let home = robot.arm.robot_in_station(&robot.home);
    Placement {
        start_in_station: Iso3::translation(0.0, 0.0, -20.0) * home,
        frame_in_robot: Iso3::identity(),
    }
}

fn passing_run() -> (CellRobot, TrajTable, JointCheck) {
    let robot = puma();
    let t = table();
    let j = check_table(&t, &robot, &start(&robot), &JointCheckConfig::default())
        .unwrap_or_else(|e| panic!("{e}"));
    (robot, t, j)
}

/// Finite-difference speeds [interval k ends at sample k] and accelerations
/// [at sample k] of a joint path, at rest before and after.
fn rates(q: &[lm::robot::JointVec], dt: f64, i: usize) -> (Vec<f64>, Vec<f64>) {
    let mut v = vec![0.0];
    for k in 1..q.len() {
        v.push((q[k][i] - q[k - 1][i]) / dt);
    }
    v.push(0.0);
    let a = (0..q.len()).map(|k| (v[k + 1] - v[k]) / dt).collect();
    v.pop();
    (v, a)
}

#[test]
fn a_table_within_the_limits_passes_with_joints_on_the_path() {
    let (robot, t, j) = passing_run();
    assert_eq!(j.samples, t.rows.len() + 1);
    assert_eq!(j.joints.len(), j.samples);
    let place = start(&robot);
    for (k, (q, pose)) in j.joints.iter().zip(t.poses()).enumerate() {
        let want = place.start_in_station * pose;
        let got = robot.arm.robot_in_station(q);
        let dp = (got.translation.vector - want.translation.vector).norm();
        let dr = got.rotation.angle_to(&want.rotation);
        assert!(dp < 1e-6 && dr < 1e-9, "sample {k}: {dp} mm, {dr} rad");
        for (i, jt) in robot.arm.chain.joints.iter().enumerate() {
            assert!(jt.limits.min <= q[i] && q[i] <= jt.limits.max, "{k} {i}");
        }
        // The configuration is kept: no joint jumps.
        if k > 0 {
            let prev = &j.joints[k - 1];
            assert!((0..6).all(|i| (q[i] - prev[i]).abs() < 0.1), "{k}");
        }
    }
    // The ratios are the finite differences' largest, and they are real
    // motion (not zero), below 1.
    let (mut vmax, mut amax) = (0.0f64, 0.0f64);
    for (i, jt) in robot.arm.chain.joints.iter().enumerate() {
        let (v, a) = rates(&j.joints, t.period, i);
        vmax = v
            .iter()
            .fold(vmax, |m, x| m.max(x.abs() / jt.limits.velocity));
        amax = a
            .iter()
            .fold(amax, |m, x| m.max(x.abs() / robot.joint_acceleration[i]));
    }
    assert!(
        (vmax - j.max_joint_speed_ratio).abs() < 1e-12,
        "{vmax} {j:?}"
    );
    assert!((amax - j.max_joint_acc_ratio).abs() < 1e-12, "{amax} {j:?}");
    assert!(
        vmax > 0.01 && vmax <= 1.0 && amax > 0.01 && amax <= 1.0,
        "{j:?}"
    );
}

/// The first (sample, joint) where `value(k, i) > 1` (sample order, then
/// joint order), from the passing run's joints.
fn first_over(n: usize, dof: usize, value: impl Fn(usize, usize) -> f64) -> Option<(usize, usize)> {
    (0..n).find_map(|k| (0..dof).find(|&i| value(k, i) > 1.0).map(|i| (k, i)))
}

fn expect(e: JointCheckError, quantity: JointQuantity, want: (usize, usize)) {
    match e {
        JointCheckError::OutOfLimit {
            sample,
            joint,
            quantity: q,
            ..
        } => {
            assert_eq!((q, sample, joint), (quantity, want.0, want.1 + 1), "{e}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_narrowed_speed_limit_fails_at_the_first_sample_over_it() {
    let (robot, t, j) = passing_run();
    let i = j.speed_joint - 1;
    let (v, _) = rates(&j.joints, t.period, i);
    let vpeak = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut narrow = robot.clone();
    narrow.arm.chain.joints[i].limits.velocity = 0.6 * vpeak;
    let lim: Vec<f64> = narrow
        .arm
        .chain
        .joints
        .iter()
        .map(|j| j.limits.velocity)
        .collect();
    let want = first_over(j.samples, 6, |k, i| {
        rates(&j.joints, t.period, i).0[k].abs() / lim[i]
    })
    .unwrap();
    assert!(want.0 > 1, "{want:?}");
    let e = check_table(&t, &narrow, &start(&robot), &JointCheckConfig::default()).unwrap_err();
    expect(e, JointQuantity::Speed, want);
}

#[test]
fn a_narrowed_acceleration_limit_fails_at_the_first_sample_over_it() {
    let (robot, t, j) = passing_run();
    let i = j.acc_joint - 1;
    let (_, a) = rates(&j.joints, t.period, i);
    let apeak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut narrow = robot.clone();
    narrow.joint_acceleration[i] = 0.5 * apeak;
    let want = first_over(j.samples, 6, |k, i| {
        rates(&j.joints, t.period, i).1[k].abs() / narrow.joint_acceleration[i]
    })
    .unwrap();
    let e = check_table(&t, &narrow, &start(&robot), &JointCheckConfig::default()).unwrap_err();
    expect(e, JointQuantity::Acceleration, want);
}

#[test]
fn a_narrowed_joint_range_fails_at_the_first_sample_outside_it() {
    let (robot, t, j) = passing_run();
    // The joint that moves most, its range cut at the middle of its travel.
    let travel = |i: usize| {
        let (lo, hi) = j
            .joints
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), q| (l.min(q[i]), h.max(q[i])));
        (lo, hi)
    };
    let i = (0..6)
        .max_by(|&a, &b| {
            let (ta, tb) = (travel(a), travel(b));
            (ta.1 - ta.0).total_cmp(&(tb.1 - tb.0))
        })
        .unwrap();
    let (q0, (lo, hi)) = (j.joints[0][i], travel(i));
    let mut narrow = robot.clone();
    let lim = &mut narrow.arm.chain.joints[i].limits;
    let mid = 0.5 * (lo + hi);
    // Keep the start inside: cut on the side the joint moves to.
    if q0 < mid {
        lim.max = mid;
    } else {
        lim.min = mid;
    }
    let (min, max) = (lim.min, lim.max);
    let want = first_over(j.samples, 6, |k, m| {
        let q = j.joints[k][m];
        if m == i && (q < min || q > max) {
            2.0
        } else {
            0.0
        }
    })
    .unwrap();
    let e = check_table(&t, &narrow, &start(&robot), &JointCheckConfig::default()).unwrap_err();
    match &e {
        JointCheckError::OutOfLimit { value, .. } => assert!(*value < min || *value > max),
        _ => panic!("{e}"),
    }
    expect(e, JointQuantity::Position, want);
}

#[test]
fn an_unreachable_start_is_sample_zero() {
    let robot = puma();
    let place = Placement {
        start_in_station: lm::math::trsf(5000.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        frame_in_robot: Iso3::identity(),
    };
    let e = check_table(&table(), &robot, &place, &JointCheckConfig::default()).unwrap_err();
    assert!(
        matches!(e, JointCheckError::Unreachable { sample: 0, .. }),
        "{e}"
    );
}

#[test]
fn an_attached_frame_is_carried_by_the_robot() {
    // The table moves a nozzle 30 mm out along the tool's z: the robot's
    // tool follows the nozzle's poses times the attachment's inverse.
    let robot = puma();
    let t = table();
    let attach = lm::math::trsf(0.0, 0.0, 30.0, 0.0, 0.0, 0.0);
    let home = robot.arm.robot_in_station(&robot.home);
    let place = Placement {
        start_in_station: home * attach,
        frame_in_robot: attach,
    };
    let j = check_table(&t, &robot, &place, &JointCheckConfig::default()).unwrap();
    for (q, pose) in j.joints.iter().zip(t.poses()) {
        let nozzle = robot.arm.robot_in_station(q) * attach;
        let want = place.start_in_station * pose;
        assert!((nozzle.translation.vector - want.translation.vector).norm() < 1e-6);
    }
    // Sample 0 is the home pose itself: the joints are home's.
    assert!((0..6).all(|i| (j.joints[0][i] - robot.home[i]).abs() < 1e-9));
}

fn lmtraj(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lmtraj"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn from_arg(robot: &CellRobot) -> String {
    let p = trsf_params(&start(robot).start_in_station);
    format!(
        "TRSF({:?}, {:?}, {:?}, {:?}, {:?}, {:?})",
        p[0], p[1], p[2], p[3], p[4], p[5]
    )
}

#[test]
fn the_command_line_checks_plans_and_tables() {
    let robot = puma();
    let from = from_arg(&robot);
    let dir = std::env::temp_dir().join(format!("lmtraj-joints-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("line.traj");
    let (spec, cell) = (data("line.lmt"), data("puma.toml"));
    let (spec, cell, outs) = (
        spec.to_str().unwrap(),
        cell.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let report = dir.join("r.json");
    let (code, so, se) = lmtraj(&[
        spec,
        "-o",
        outs,
        "--cell",
        cell,
        "--from",
        &from,
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{so}{se}");
    assert!(so.contains("joints of `puma`"), "{so}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let (_, _, j) = passing_run();
    assert_eq!(r["joints"]["robot"], "puma");
    assert_eq!(r["joints"]["samples"].as_u64().unwrap() as usize, j.samples);
    let ratio = r["joints"]["max_joint_speed_ratio"].as_f64().unwrap();
    assert!((ratio - j.max_joint_speed_ratio).abs() < 1e-12, "{r}");
    // An unreachable start: sample 0 has no row, the error names the file.
    let (code, _, se) = lmtraj(&[
        "--check",
        outs,
        "--cell",
        cell,
        "--from",
        "TRSF(5*M, 0, 0, 0, 0, 0)",
    ]);
    assert_eq!(code, 1, "{se}");
    assert!(se.starts_with(&format!("{outs}: error: sample 0 ")), "{se}");
    let (code, so, se) = lmtraj(&["--check", outs, "--cell", cell, "--from", &from]);
    assert_eq!(code, 0, "{so}{se}");
    assert!(so.contains("within the limits"), "{so}");

    // A cell whose joint 1 is slow: the plan is refused at its segment, no
    // table written; the table is refused at the row of the first sample.
    let slow = data("puma_slow_joint1.toml");
    let slow = slow.to_str().unwrap();
    let out2 = dir.join("refused.traj");
    let (code, _, se) = lmtraj(&[
        spec,
        "-o",
        out2.to_str().unwrap(),
        "--cell",
        slow,
        "--from",
        &from,
    ]);
    assert_eq!(code, 1, "{se}");
    assert!(!out2.exists());
    // Joint 1 turns most along y: the first excess is on the corner
    // blend, reported at segment 2's SEGMENT word (line 10).
    let first = se.lines().next().unwrap();
    assert!(
        first.starts_with(&format!("{spec}:10:1: error: sample ")),
        "{se}"
    );
    assert!(se.contains("segment 2"), "{se}");
    assert!(first.contains("joint 1 `joint1` speed"), "{se}");
    let sample: usize = first
        .split("sample ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    let (code, _, se) = lmtraj(&["--check", outs, "--cell", slow, "--from", &from]);
    assert_eq!(code, 1, "{se}");
    let text = std::fs::read_to_string(&out).unwrap();
    let line = row_lines(&text, TrajTable::parse(&text).unwrap().rows.len())[sample - 1];
    assert!(
        se.starts_with(&format!("{outs}:{line}:1: error: sample {sample} ")),
        "{se}"
    );
    // …and that line is row `sample` of the table.
    let row: Vec<&str> = text.lines().nth(line - 1).unwrap().split(' ').collect();
    let parsed = TrajTable::parse(&text).unwrap();
    assert_eq!(
        row[0].parse::<f64>().unwrap(),
        parsed.rows[sample - 1].translation.x
    );

    // Usage errors exit 2: --from without --cell, a --from that is no TRSF.
    let (code, _, _) = lmtraj(&[spec, "-o", outs, "--from", &from]);
    assert_eq!(code, 2);
    let (code, _, se) = lmtraj(&[spec, "-o", outs, "--cell", cell, "--from", "TRSF(1, 2)"]);
    assert_eq!(code, 2, "{se}");
    assert!(se.contains("6 values"), "{se}");
    // A robot the cell does not have.
    let (code, _, se) = lmtraj(&[
        spec, "-o", outs, "--cell", cell, "--from", &from, "--robot", "scara",
    ]);
    assert_eq!(code, 1, "{se}");
    assert!(
        se.starts_with(&format!("{cell}: error: no robot named `scara`")),
        "{se}"
    );
    // A cell that does not load: its place and `error:`, every missing
    // key at once, then (the keys given) the value of the wrong type.
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[[robot]]\nname = \"p\"\nurdf = 3\n").unwrap();
    let bs = broken.to_str().unwrap();
    let (code, _, se) = lmtraj(&[spec, "-o", outs, "--cell", bs, "--from", &from]);
    assert_eq!(code, 1, "{se}");
    assert!(
        se.starts_with(&format!("{bs}:1:1: error: 2 keys are missing")),
        "{se}"
    );
    std::fs::write(
        &broken,
        "[[robot]]\nname = \"p\"\nurdf = 3\njoint_acceleration = [1]\n\
         cartesian = { speed = 1, acceleration = 1, rot_speed = 1, rot_acceleration = 1 }\n",
    )
    .unwrap();
    let (code, _, se) = lmtraj(&[spec, "-o", outs, "--cell", bs, "--from", &from]);
    assert_eq!(code, 1, "{se}");
    assert!(
        se.starts_with(&format!(
            "{bs}:3:8: error: robot 1 (p).urdf: expected a path (a string), found the integer 3"
        )),
        "{se}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
