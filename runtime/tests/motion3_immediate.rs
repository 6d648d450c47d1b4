//! Every IMMEDIAT change of a running path motion (thesis ch. 1 §8, ch. 3
//! §12, issue #15): a line, a circle, a free move or a VIA chain commanded
//! IMMEDIAT onto a running line, circle, VIA chain or SUIVANT table, a line
//! onto a free move and onto a re-timed line; FIXER IMMEDIAT VITESSE on a
//! line, a circle and a VIA chain; ARRETER on a re-timed line. For each, on
//! the trace: the motion goes on at once from where it was (the report's
//! next motion starts when the running one ends), the joint speeds change
//! between two rows by no more than their acceleration limits allow (the
//! servo interpolates the rows' speeds linearly, so no servo tick jumps by
//! more than a·T_servo), no joint passes its speed limit, the moved frame's
//! speed and acceleration (second differences of the trace's poses) stay
//! within the cartesian limits, and the last pose is the new goal's to
//! 1e-6 mm and 1e-9 rad.

#[path = "support/run.rs"]
mod run;
use lm::math::{trsf, Iso3, Real, Vec3};
use lm::traj::{TrajRow, TrajTable};
use run::*;

/// The running motions, each `SANS ATTENTE` from ROBOT(1) at home (D).
const LINE: &str = "DEPLACER ROBOT(1) A D * TRANSLAT(VX, 100.) EN CARTESIEN SANS ATTENTE;";
const CIRCLE: &str = "DEPLACER ROBOT(1) SUIVANT CERCLE PAR [D * TRANSLAT(VX, 50.) * TRANSLAT(VY, -50.), D * TRANSLAT(VX, 100.)] SANS ATTENTE;";
const VIA: &str = "DEPLACER ROBOT(1) VIA D * TRANSLAT(VX, 60.) EN CARTESIEN A D * TRANSLAT(VX, 60.) * TRANSLAT(VY, -50.) EN CARTESIEN SANS ATTENTE;";
const TABLE: &str = "DEPLACER ROBOT(1) SUIVANT \"line.traj\" SANS ATTENTE;";
const FREE: &str = "DEPLACER ROBOT(1) A D * TRANSLAT(VX, 100.) SANS ATTENTE;";
/// A VIA chain of LIBRE segments only (free moves blended in joint space:
/// the cartesian limits do not apply to it).
const VIA_LIBRE: &str = "DEPLACER ROBOT(1) VIA D * TRANSLAT(VX, 60.) A D * TRANSLAT(VX, 60.) * TRANSLAT(VY, -50.) SANS ATTENTE;";
/// A mixed VIA chain: a LIBRE segment, then a CARTESIEN one (blended in
/// joint space, a path motion: the cartesian limits hold on it).
const VIA_MIXED: &str = "DEPLACER ROBOT(1) VIA D * TRANSLAT(VX, 60.) A D * TRANSLAT(VX, 60.) * TRANSLAT(VY, -50.) EN CARTESIEN SANS ATTENTE;";

/// The changes, with their goal relative to D.
struct Change {
    name: &'static str,
    statement: &'static str,
    goal: [Real; 3],
    /// the report's kind of the new motion
    kind: &'static str,
    /// it moves in joint space (the cartesian limits do not apply to it)
    joints: bool,
}

const CHANGES: [Change; 6] = [
    Change {
        name: "line",
        statement: "DEPLACER IMMEDIAT ROBOT(1) A D * TRANSLAT(VY, 80.) EN CARTESIEN;",
        goal: [0.0, 80.0, 0.0],
        kind: "cartesien",
        joints: false,
    },
    Change {
        name: "circle",
        statement: "DEPLACER IMMEDIAT ROBOT(1) SUIVANT CERCLE PAR [D * TRANSLAT(VY, 50.), D * TRANSLAT(VY, 80.)];",
        goal: [0.0, 80.0, 0.0],
        kind: "cercle",
        joints: false,
    },
    Change {
        name: "free move",
        statement: "DEPLACER IMMEDIAT ROBOT(1) A D * TRANSLAT(VY, 80.);",
        goal: [0.0, 80.0, 0.0],
        kind: "libre",
        joints: true,
    },
    Change {
        name: "VIA",
        statement: "DEPLACER IMMEDIAT ROBOT(1) VIA D * TRANSLAT(VY, 50.) EN CARTESIEN A D * TRANSLAT(VY, 50.) * TRANSLAT(VX, -40.) EN CARTESIEN;",
        goal: [-40.0, 50.0, 0.0],
        kind: "via",
        joints: false,
    },
    Change {
        name: "LIBRE VIA",
        statement: "DEPLACER IMMEDIAT ROBOT(1) VIA D * TRANSLAT(VY, 50.) A D * TRANSLAT(VY, 50.) * TRANSLAT(VX, -40.);",
        goal: [-40.0, 50.0, 0.0],
        kind: "via",
        joints: true,
    },
    Change {
        name: "mixed VIA",
        statement: "DEPLACER IMMEDIAT ROBOT(1) VIA D * TRANSLAT(VY, 50.) A D * TRANSLAT(VY, 50.) * TRANSLAT(VX, -40.) EN CARTESIEN;",
        goal: [-40.0, 50.0, 0.0],
        kind: "via",
        joints: false,
    },
];

/// A straight table along the frame's x axis, up to 100 mm/s, speeding up
/// and slowing down at 1000 mm/s² (rows of 10 ms).
fn line_table() -> TrajTable {
    let period = 0.01;
    let mut speeds: Vec<Real> = (1..=10).map(|k| 10.0 * k as Real).collect();
    speeds.extend(std::iter::repeat_n(100.0, 30));
    speeds.extend((0..10).rev().map(|k| 10.0 * k as Real));
    let mut prev = Iso3::identity();
    let mut rows = Vec::new();
    let mut v_prev: Real = 0.0;
    for v in speeds {
        let next = prev * trsf(0.5 * (v + v_prev) * period, 0.0, 0.0, 0.0, 0.0, 0.0);
        rows.push(TrajRow::between(
            &prev,
            &next,
            Vec3::new(v, 0.0, 0.0),
            Vec3::zeros(),
        ));
        prev = next;
        v_prev = v;
    }
    TrajTable {
        name: "line".into(),
        period,
        rows,
    }
}

/// `running`, then once it has run `after` seconds, `change`.
fn program(running: &str, change: &str, after: Real) -> String {
    format!(
        "PROGRAMME IMM;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n{running}\n\
         TANTQUE TEMPS_DEPL(1) < {after:?} FAIRE FINFAIRE;\n{change}\nFIN;\n"
    )
}

/// The limits the trace is held to.
struct Bounds {
    /// per joint (speed, acceleration)
    joints: Vec<(Real, Real)>,
    /// cartesian speed [mm/s] and acceleration [mm/s²]
    speed: Real,
    acceleration: Real,
}

fn bounds(cell: &lm::cell::Cell) -> Bounds {
    let r = &cell.robots[0];
    Bounds {
        joints: r
            .arm
            .chain
            .joints
            .iter()
            .zip(r.joint_acceleration.iter())
            .map(|(j, &a)| (j.limits.velocity, a))
            .collect(),
        speed: r.cartesian.speed,
        acceleration: r.cartesian.acceleration,
    }
}

/// The trace's checks of every case: joint speeds and their changes row to
/// row, the moved frame's speed and acceleration (ROBOT(1) is the moved
/// frame).
fn check_trace(name: &str, run: &Run, b: &Bounds) {
    check_trace_but(name, run, b, &[]);
}

/// [`check_trace`], the cartesian limits not on the motions `joints` (from
/// 1: motions in joint space; free moves never).
fn check_trace_but(name: &str, run: &Run, b: &Bounds, joints: &[usize]) {
    let n = b.joints.len();
    let t = run.col("t");
    for w in run.rows.windows(2) {
        let dt = w[1][t] - w[0][t];
        let (qa, qb) = (run.qd(&w[0], n), run.qd(&w[1], n));
        for j in 0..n {
            let (v, a) = b.joints[j];
            assert!(
                qb[j].abs() <= v * (1.0 + 1e-6),
                "{name}: joint {} speed {} at t = {}",
                j + 1,
                qb[j],
                w[1][t]
            );
            let jump = (qb[j] - qa[j]).abs();
            assert!(
                jump <= a * dt * (1.0 + 1e-6) + 1e-9,
                "{name}: joint {} speed jumps by {jump} in {dt} s at t = {} ({} rad/s² allowed)",
                j + 1,
                w[1][t],
                a
            );
        }
    }
    // the frame's velocity over each interval, at its middle, where the
    // cartesian limits hold (not on a free move: a joint motion)
    let kinds = run.motions();
    let seg = run.col("segment");
    let on_path = |row: &[Real]| {
        let k = row[seg] as usize;
        kinds[k - 1]["kind"] != "libre" && !joints.contains(&k)
    };
    let v: Vec<(Real, Real, Vec3, bool)> = run
        .rows
        .windows(2)
        .map(|w| {
            let dt = w[1][t] - w[0][t];
            let d = run.pose(&w[1]).translation.vector - run.pose(&w[0]).translation.vector;
            let path = on_path(&w[0]) && on_path(&w[1]);
            (0.5 * (w[0][t] + w[1][t]), dt, d / dt, path)
        })
        .collect();
    for (tm, _, vm, _) in v.iter().filter(|v| v.3) {
        assert!(
            vm.norm() <= b.speed * (1.0 + 1e-3),
            "{name}: {} mm/s at {tm}",
            vm.norm()
        );
    }
    for w in v.windows(2).filter(|w| w[0].3 && w[1].3) {
        let acc = (w[1].2 - w[0].2).norm() / (0.5 * (w[0].1 + w[1].1));
        assert!(
            acc <= b.acceleration * (1.0 + 1e-3),
            "{name}: {acc} mm/s² at {}",
            w[1].0
        );
    }
}

/// The last row's pose is `goal`'s.
fn check_goal(name: &str, run: &Run, goal: &Iso3) {
    let last = run.pose(run.rows.last().unwrap());
    let off = (last.translation.vector - goal.translation.vector).norm();
    assert!(off < 1e-6, "{name}: ends {off} mm from its goal");
    let turn = last.rotation.angle_to(&goal.rotation);
    assert!(turn < 1e-9, "{name}: ends {turn} rad from its goal");
}

/// The running motion was replaced at once, by a motion of `kind`.
fn check_replaced(name: &str, run: &Run, kind: &str) {
    let m = motion_rows(run);
    assert_eq!(m.len(), 2, "{name}: {m:?}");
    assert_eq!(m[0].4, Some(7), "{name}: stopped by the change: {m:?}");
    assert!(
        (m[1].1 - m[0].3).abs() < 1e-12,
        "{name}: goes on at once {m:?}"
    );
    assert!(m[0].3 < m[0].1 + m[0].2 - 0.02, "{name}: cut short {m:?}");
    assert_eq!(run.motions()[1]["kind"], kind, "{name}");
}

/// The frame's speed at the change, from the trace's rows around it: it
/// does not stop there.
fn speed_at(run: &Run, at: Real) -> Real {
    let t = run.col("t");
    let i = run.rows.iter().position(|r| r[t] >= at - 1e-9).unwrap();
    let (a, b) = (&run.rows[i - 1], &run.rows[i + 1]);
    (run.pose(b).translation.vector - run.pose(a).translation.vector).norm() / (b[t] - a[t])
}

#[test]
fn every_change_onto_every_running_path_is_continuous_and_within_the_limits() {
    let cell = default_cell();
    let b = bounds(&cell);
    let home = home_pose();
    let table = line_table().write();
    // (running, its name, it moves in joint space)
    for (running, what, in_joints) in [
        (LINE, "line", false),
        (CIRCLE, "circle", false),
        (VIA, "cartesian VIA", false),
        (VIA_LIBRE, "LIBRE VIA", true),
        (VIA_MIXED, "mixed VIA", false),
        (TABLE, "table", false),
    ] {
        for change in &CHANGES {
            let name = format!("{} onto a running {what}", change.name);
            let src = program(running, change.statement, 0.25);
            let run = run_src(&src, &[("line.traj", &table)]);
            assert!(run.ok, "{name}: {}", run.stderr);
            check_replaced(&name, &run, change.kind);
            let mut joints = Vec::new();
            if in_joints {
                joints.push(1);
            }
            if change.joints {
                joints.push(2);
            }
            check_trace_but(&name, &run, &b, &joints);
            let [x, y, z] = change.goal;
            check_goal(&name, &run, &(home * trsf(x, y, z, 0.0, 0.0, 0.0)));
            let switch = motion_rows(&run)[1].1;
            assert!(speed_at(&run, switch) > 20.0, "{name}: stops at the change");
        }
    }
}

#[test]
fn a_line_onto_a_running_free_move_is_continuous_and_within_the_limits() {
    let b = bounds(&default_cell());
    let change = &CHANGES[0];
    let run = run_src(&program(FREE, change.statement, 0.25), &[]);
    let name = "line onto a free move";
    assert!(run.ok, "{name}: {}", run.stderr);
    check_replaced(name, &run, "cartesien");
    check_trace(name, &run, &b);
    check_goal(
        name,
        &run,
        &(home_pose() * trsf(0.0, 80.0, 0.0, 0.0, 0.0, 0.0)),
    );
    let switch = motion_rows(&run)[1].1;
    assert!(speed_at(&run, switch) > 20.0, "{name}: stops at the change");
}

/// The slow cell: the PUMA's joints accelerate less, so a line at C = 1 is
/// re-timed (tests/motion3_path_timing.rs).
fn slow_cell() -> std::path::PathBuf {
    root().join("runtime/tests/data/motion3/puma_slow.toml")
}

fn run_slow(src: &str) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    run_file(&main, &["--cell", slow_cell().to_str().unwrap()])
}

const SLOW_LINE: &str = "DEPLACER ROBOT(1) A D * TRANSLAT(VX, 150.) EN CARTESIEN SANS ATTENTE;";

#[test]
fn every_change_onto_a_re_timed_line_is_continuous_and_within_the_limits() {
    let cell = lm::cell::Cell::load(&slow_cell(), &lm::cell::CellOptions::default()).unwrap();
    let b = bounds(&cell);
    let home = cell.robots[0].arm.robot_in_station(&cell.robots[0].home);
    for change in &CHANGES {
        let run = run_slow(&program(SLOW_LINE, change.statement, 0.3));
        let name = format!("{} onto a re-timed line", change.name);
        assert!(run.ok, "{name}: {}", run.stderr);
        assert!(run.stderr.contains("slowed by"), "{}", run.stderr);
        check_replaced(&name, &run, change.kind);
        let joints: &[usize] = if change.joints { &[2] } else { &[] };
        check_trace_but(&name, &run, &b, joints);
        let [x, y, z] = change.goal;
        check_goal(&name, &run, &(home * trsf(x, y, z, 0.0, 0.0, 0.0)));
        let switch = motion_rows(&run)[1].1;
        assert!(speed_at(&run, switch) > 20.0, "{name}: stops at the change");
    }
}

#[test]
fn arreter_brakes_a_re_timed_line_along_the_line_within_the_joint_limits() {
    let cell = lm::cell::Cell::load(&slow_cell(), &lm::cell::CellOptions::default()).unwrap();
    let b = bounds(&cell);
    let home = cell.robots[0].arm.robot_in_station(&cell.robots[0].home);
    let run = run_slow(&program(SLOW_LINE, "ARRETER ROBOT;", 0.3));
    let name = "ARRETER on a re-timed line";
    assert!(run.ok, "{name}: {}", run.stderr);
    let m = motion_rows(&run);
    assert_eq!(m.len(), 1, "{m:?}");
    assert_eq!(m[0].4, Some(7));
    assert!(m[0].3 < m[0].1 + m[0].2, "stopped short: {m:?}");
    check_trace(name, &run, &b);
    let (a, u) = (home.translation.vector, home.rotation * Vec3::x());
    for row in &run.rows {
        let p = run.pose(row).translation.vector;
        assert!(
            off_line(&p, &a, &u) < 1e-3,
            "{name}: {} mm off",
            off_line(&p, &a, &u)
        );
    }
    let last = run.rows.last().unwrap();
    assert!(run.qd(last, 6).iter().all(|v| *v == 0.0), "at rest");
    // it does stop before the line's end
    let end = run.pose(last).translation.vector;
    assert!((end - a).dot(&u) < 150.0 - 1.0, "{}", (end - a).dot(&u));
}

#[test]
fn fixer_immediat_vitesse_changes_the_speed_of_a_running_path_along_its_path() {
    let cell = default_cell();
    let b = bounds(&cell);
    let home = home_pose();
    for (running, what, goal) in [
        (LINE, "line", [100.0, 0.0, 0.0]),
        (CIRCLE, "circle", [100.0, 0.0, 0.0]),
        (VIA, "VIA", [60.0, -50.0, 0.0]),
    ] {
        let name = format!("FIXER IMMEDIAT VITESSE on a running {what}");
        let plain = run_src(&program(running, "FIXER VITESSE A 0.3;", 0.25), &[]);
        let run = run_src(
            &program(running, "FIXER IMMEDIAT VITESSE A 0.3;", 0.25),
            &[],
        );
        assert!(
            plain.ok && run.ok,
            "{name}: {} {}",
            plain.stderr,
            run.stderr
        );
        let (p, m) = (motion_rows(&plain), motion_rows(&run));
        assert_eq!(m.len(), 1, "{name}: {m:?}");
        assert!(m[0].3 > p[0].3 + 0.1, "{name}: slower {m:?} {p:?}");
        check_trace(&name, &run, &b);
        let [x, y, z] = goal;
        check_goal(&name, &run, &(home * trsf(x, y, z, 0.0, 0.0, 0.0)));
        // the path is kept: on the line, on the circle, near the poses of
        // the chain at its own speed (between two of its rows)
        let (o, x, y) = (
            home.translation.vector,
            home.rotation * Vec3::x(),
            home.rotation * Vec3::y(),
        );
        let fast: Vec<Vec3> = plain
            .rows
            .iter()
            .map(|row| plain.pose(row).translation.vector)
            .collect();
        for row in &run.rows {
            let q = run.pose(row).translation.vector;
            let off = match what {
                "line" => off_line(&q, &o, &x),
                "circle" => {
                    let c = o + x * 50.0;
                    let d = q - c;
                    let z = x.cross(&y);
                    (d.norm() - 50.0).abs() + d.dot(&z).abs()
                }
                _ => fast
                    .windows(2)
                    .map(|w| off_segment(&q, &w[0], &w[1]))
                    .fold(Real::INFINITY, Real::min),
            };
            let tolerance = if what == "VIA" { 0.1 } else { 1e-3 };
            assert!(off < tolerance, "{name}: {off} mm off the path");
        }
        // once slowed, at most 0.3 of the path's own speed cap
        let t = run.col("t");
        let later: Vec<_> = run.rows.iter().filter(|r| r[t] > m[0].1 + 0.6).collect();
        for w in later.windows(2) {
            let d = run.pose(w[1]).translation.vector - run.pose(w[0]).translation.vector;
            let v = d.norm() / (w[1][t] - w[0][t]);
            assert!(v <= 0.3 * b.speed * (1.0 + 1e-3), "{name}: {v} mm/s");
        }
    }
}

/// Distance of `p` from the segment `a`–`b` [mm].
fn off_segment(p: &Vec3, a: &Vec3, b: &Vec3) -> Real {
    let d = b - a;
    let len2 = d.norm_squared();
    let u = if len2 > 0.0 {
        ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * u)).norm()
}

/// Hand-checked: a line onto a running line where no joint limit binds.
/// From the state at the change (p₀, v₀, from the trace's joints by the
/// direct changer), the brake takes T_b = max(|v₀|, 500 mm/s) / (½·1500
/// mm/s²) (never shorter than the new line's speeding up) and ends
/// v₀·T_b/2 further on; the new line goes from there to the goal as a
/// trapezoid at 500 mm/s and ½·1500 mm/s². The transition lasts the longer
/// of the two, which is the report's planned duration.
#[test]
fn a_line_onto_a_line_takes_the_longer_of_its_brake_and_its_new_line() {
    let cell = default_cell();
    let robot = &cell.robots[0];
    let run = run_src(&program(LINE, CHANGES[0].statement, 0.25), &[]);
    assert!(run.ok, "{}", run.stderr);
    assert!(!run.stderr.contains("slowed"), "{}", run.stderr);
    let m = motion_rows(&run);
    let t = run.col("t");
    let row = run
        .rows
        .iter()
        .find(|r| (r[t] - m[0].3).abs() < 1e-9)
        .expect("the row of the change");
    let (qc, qdc) = (run.col("q1"), run.col("qd1"));
    let (q, qd) = (&row[qc..qc + 6], &row[qdc..qdc + 6]);
    let (cp, v_cp, w) = robot.arm.cp_state(q, qd);
    let pose = robot.arm.robot_in_station(q);
    let v0 = v_cp + w.cross(&(pose.translation.vector - cp.translation.vector));
    assert!(v0.norm() > 100.0, "moving at the change: {v0}");
    let (a, v) = (0.5 * robot.cartesian.acceleration, robot.cartesian.speed);
    // the brake lasts at least the new line's ramp to its cruise speed
    // (transition.rs `ramp_time`): V / a at C = 1
    let brake = v0.norm().max(v) / a;
    let from = pose.translation.vector + v0 * (0.5 * brake);
    let goal = (home_pose() * trsf(0.0, 80.0, 0.0, 0.0, 0.0, 0.0))
        .translation
        .vector;
    let l = (goal - from).norm();
    let line = if l >= v * v / a {
        l / v + v / a
    } else {
        2.0 * (l / a).sqrt()
    };
    let expected = brake.max(line);
    assert!(
        (m[1].2 - expected).abs() < 1e-9,
        "planned {} s, brake {brake} s, line {line} s",
        m[1].2
    );
    assert!((m[1].3 - m[1].1 - expected).abs() < 1e-9, "{m:?}");
}

#[test]
fn fixer_immediat_vitesse_speeds_a_running_line_up_within_the_limits() {
    let b = bounds(&default_cell());
    let slow = format!("FIXER VITESSE A 0.3;\n{LINE}");
    let plain = run_src(&program(&slow, "FIXER VITESSE A 1;", 0.25), &[]);
    let run = run_src(&program(&slow, "FIXER IMMEDIAT VITESSE A 1;", 0.25), &[]);
    let name = "FIXER IMMEDIAT VITESSE A 1 on a line at 0.3";
    assert!(plain.ok && run.ok, "{} {}", plain.stderr, run.stderr);
    let (p, m) = (motion_rows(&plain), motion_rows(&run));
    assert!(m[0].3 < p[0].3 - 0.1, "{name}: faster {m:?} {p:?}");
    check_trace(name, &run, &b);
    check_goal(
        name,
        &run,
        &(home_pose() * trsf(100.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
    );
    let (o, x) = (
        home_pose().translation.vector,
        home_pose().rotation * Vec3::x(),
    );
    for row in &run.rows {
        let off = off_line(&run.pose(row).translation.vector, &o, &x);
        assert!(off < 1e-3, "{name}: {off} mm off the line");
    }
}

#[test]
fn arreter_brakes_a_running_via_chain_along_its_path() {
    let b = bounds(&default_cell());
    // in the blend at the via point, where the path turns: a stop straight
    // on (the free stop's tangent) would leave it
    let at = 0.35;
    let plain = run_src(&program(VIA, "", at), &[]);
    let run = run_src(&program(VIA, "ARRETER ROBOT;", at), &[]);
    let name = "ARRETER on a VIA chain";
    assert!(plain.ok && run.ok, "{} {}", plain.stderr, run.stderr);
    let m = motion_rows(&run);
    assert_eq!(m[0].4, Some(7), "{m:?}");
    assert!(
        m[0].3 < motion_rows(&plain)[0].3 - 0.05,
        "stops short {m:?}"
    );
    check_trace(name, &run, &b);
    let last = run.rows.last().unwrap();
    assert!(run.qd(last, 6).iter().all(|v| *v == 0.0), "at rest");
    // along the chain's own path: near its poses (between two rows)
    let fast: Vec<Vec3> = plain
        .rows
        .iter()
        .map(|row| plain.pose(row).translation.vector)
        .collect();
    for row in &run.rows {
        let q = run.pose(row).translation.vector;
        let off = fast
            .windows(2)
            .map(|w| off_segment(&q, &w[0], &w[1]))
            .fold(Real::INFINITY, Real::min);
        assert!(off < 0.1, "{name}: {off} mm off the path");
    }
}

/// A steady stream of small retargets (a seam followed by vision: one
/// `DEPLACER IMMEDIAT … EN CARTESIEN` a trajectory period, each goal 0.05 mm
/// off the last) onto a line cruising at 50 mm/s (C = 0.1) keeps the frame
/// at its speed: velocity continuous and within every limit, and the speed
/// over the stream within 0.5 % of 50 mm/s. Why 0.5 %: during a brake the
/// velocity is a weighted mean of the one at the change and the new line's
/// (transition.rs `ramp_time`), both 50 mm/s and less than 3e-4 rad apart
/// here (0.05 mm over the 190 mm or more left to the goal, beyond the
/// 167 mm the transition needs to brake), whose norm is
/// within 1e-8 of 50 mm/s; what is left is the new line's own profile as
/// its goal comes nearer, a few 0.01 %. The bound is well above both and
/// far below what a retarget that re-times from rest does (before the
/// fix: 0.08 mm/s, the brake taking 750 mm/s² off while the new line put
/// 7.5 mm/s² on).
#[test]
fn a_stream_of_retargets_keeps_the_speed_of_the_running_line() {
    let src = "PROGRAMME FLUX;\nTRSF D;\nENTIER I;\nDEBUT\nD := ROBOT(1);\n\
        FIXER VITESSE A 0.1;\n\
        DEPLACER ROBOT(1) A D * TRANSLAT(VY, -150.) EN CARTESIEN;\n\
        DEPLACER ROBOT(1) A D * TRANSLAT(VY, 300.) EN CARTESIEN SANS ATTENTE;\n\
        TANTQUE TEMPS < 11. FAIRE FINFAIRE;\nI := 0;\n\
        TANTQUE I < 100 FAIRE\n\
        DEPLACER IMMEDIAT ROBOT(1) A D * TRANSLAT(VY, 300.) * TRANSLAT(VZ, 0.05 * I) EN CARTESIEN SANS ATTENTE;\n\
        I := I + 1;\nFINFAIRE;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    let cell = default_cell();
    check_trace("stream", &run, &bounds(&cell));
    let goal = home_pose()
        * trsf(0.0, 300.0, 0.0, 0.0, 0.0, 0.0)
        * trsf(0.0, 0.0, 0.05 * 99.0, 0.0, 0.0, 0.0);
    check_goal("stream", &run, &goal);
    let m = motion_rows(&run);
    assert_eq!(m.len(), 102, "the approach, the line and 100 retargets");
    let (first, last) = (m[2].1, m[101].1);
    assert!(last - first > 1.9, "the stream lasts: {first} .. {last}");
    let t = run.col("t");
    let rows: Vec<&Vec<Real>> = run
        .rows
        .iter()
        .filter(|r| r[t] >= first - 0.1 && r[t] <= last + 0.02)
        .collect();
    assert!(rows.len() > 100, "{} rows", rows.len());
    for w in rows.windows(2) {
        let dt = w[1][t] - w[0][t];
        let v = (run.pose(w[1]).translation.vector - run.pose(w[0]).translation.vector).norm() / dt;
        assert!(
            (v - 50.0).abs() <= 0.25,
            "{v} mm/s at t = {} (50 mm/s kept within 0.5 %)",
            w[1][t]
        );
    }
}

#[test]
fn fixer_immediat_vitesse_slows_a_re_timed_line_along_the_line() {
    let cell = lm::cell::Cell::load(&slow_cell(), &lm::cell::CellOptions::default()).unwrap();
    let b = bounds(&cell);
    let home = cell.robots[0].arm.robot_in_station(&cell.robots[0].home);
    let name = "FIXER IMMEDIAT VITESSE on a re-timed line";
    let plain = run_slow(&program(SLOW_LINE, "FIXER VITESSE A 0.3;", 0.3));
    let run = run_slow(&program(SLOW_LINE, "FIXER IMMEDIAT VITESSE A 0.3;", 0.3));
    assert!(plain.ok && run.ok, "{} {}", plain.stderr, run.stderr);
    assert!(run.stderr.contains("slowed by"), "{}", run.stderr);
    let (p, m) = (motion_rows(&plain), motion_rows(&run));
    assert_eq!(m.len(), 1, "{name}: {m:?}");
    assert!(m[0].3 > p[0].3 + 0.1, "{name}: slower {m:?} {p:?}");
    check_trace(name, &run, &b);
    check_goal(name, &run, &(home * trsf(150.0, 0.0, 0.0, 0.0, 0.0, 0.0)));
    let (o, x) = (home.translation.vector, home.rotation * Vec3::x());
    for row in &run.rows {
        let off = off_line(&run.pose(row).translation.vector, &o, &x);
        assert!(off < 1e-3, "{name}: {off} mm off the line");
    }
    let t = run.col("t");
    let later: Vec<_> = run.rows.iter().filter(|r| r[t] > m[0].1 + 0.9).collect();
    assert!(later.len() > 10, "{name}: {} rows once slowed", later.len());
    for w in later.windows(2) {
        let d = run.pose(w[1]).translation.vector - run.pose(w[0]).translation.vector;
        let v = d.norm() / (w[1][t] - w[0][t]);
        assert!(v <= 0.3 * b.speed * (1.0 + 1e-3), "{name}: {v} mm/s");
    }
}

/// FIXER IMMEDIAT VITESSE during a VIA chain blended in joint space (LIBRE
/// segments only, and a LIBRE then a CARTESIEN segment): the chain's joint
/// path is kept (the trace near the poses of the chain at its own speed),
/// re-timed from where it is at 0.3 of its own speed, continuous and within
/// every limit (the cartesian ones too on the mixed chain), its last pose
/// the chain's own.
#[test]
fn fixer_immediat_vitesse_slows_a_joint_space_via_chain_along_its_path() {
    let cell = default_cell();
    let b = bounds(&cell);
    let home = home_pose();
    for (running, what, in_joints) in [
        (VIA_LIBRE, "LIBRE VIA", true),
        (VIA_MIXED, "mixed VIA", false),
    ] {
        let name = format!("FIXER IMMEDIAT VITESSE on a running {what}");
        let plain = run_src(&program(running, "FIXER VITESSE A 0.3;", 0.1), &[]);
        let run = run_src(&program(running, "FIXER IMMEDIAT VITESSE A 0.3;", 0.1), &[]);
        assert!(
            plain.ok && run.ok,
            "{name}: {} {}",
            plain.stderr,
            run.stderr
        );
        let (p, m) = (motion_rows(&plain), motion_rows(&run));
        assert_eq!(m.len(), 1, "{name}: {m:?}");
        assert!(m[0].3 > p[0].3 + 0.1, "{name}: slower {m:?} {p:?}");
        let joints: &[usize] = if in_joints { &[1] } else { &[] };
        check_trace_but(&name, &run, &b, joints);
        check_goal(&name, &run, &(home * trsf(60.0, -50.0, 0.0, 0.0, 0.0, 0.0)));
        // the chain's own joint path: its rows' joints and speeds, cubic
        // Hermite between them (as the re-timing reads it), 40 points an
        // interval through the direct changer
        let n = b.joints.len();
        let (qc, t) = (plain.col("q1"), plain.col("t"));
        let arm = &cell.robots[0].arm;
        let mut fine = Vec::new();
        for w in plain.rows.windows(2) {
            let h = w[1][t] - w[0][t];
            let (qd0, qd1) = (plain.qd(&w[0], n), plain.qd(&w[1], n));
            for k in 0..40 {
                let u = k as Real / 40.0;
                let (u2, u3) = (u * u, u * u * u);
                let q: Vec<Real> = (0..n)
                    .map(|j| {
                        (2.0 * u3 - 3.0 * u2 + 1.0) * w[0][qc + j]
                            + (u3 - 2.0 * u2 + u) * h * qd0[j]
                            + (-2.0 * u3 + 3.0 * u2) * w[1][qc + j]
                            + (u3 - u2) * h * qd1[j]
                    })
                    .collect();
                fine.push(arm.robot_in_station(&q).translation.vector);
            }
        }
        fine.push(plain.pose(plain.rows.last().unwrap()).translation.vector);
        let mut worst: Real = 0.0;
        for row in &run.rows {
            let q = run.pose(row).translation.vector;
            let off = fine
                .windows(2)
                .map(|w| off_segment(&q, &w[0], &w[1]))
                .fold(Real::INFINITY, Real::min);
            worst = worst.max(off);
        }
        assert!(worst < 0.01, "{name}: {worst} mm off the path");
        // once slowed, every joint at most 0.3 of its peak speed at the
        // chain's own timing
        let peak: Vec<Real> = (0..n)
            .map(|j| {
                plain
                    .rows
                    .iter()
                    .map(|r| plain.qd(r, n)[j].abs())
                    .fold(0.0, Real::max)
            })
            .collect();
        let t = run.col("t");
        let later: Vec<_> = run.rows.iter().filter(|r| r[t] > m[0].1 + 0.6).collect();
        assert!(
            later.len() > 10,
            "{name}: {} rows once slowed {m:?} {p:?}",
            later.len()
        );
        for r in later {
            let qd = run.qd(r, n);
            for j in 0..n {
                assert!(
                    qd[j].abs() <= 0.3 * peak[j] * (1.0 + 1e-2) + 1e-9,
                    "{name}: joint {} at {} rad/s, its peak {}",
                    j + 1,
                    qd[j],
                    peak[j]
                );
            }
        }
    }
}

/// `DEPLACER IMMEDIAT … SUIVANT table` onto a moving robot (a table is
/// relative, lmtraj.md §2): the frame's twist at the change braked within
/// ½ of the cartesian accelerations, the table played at its own PERIODE
/// from the change with its sample 0 on the brake's end, the two
/// superposed. For each running motion: replaced at once, continuous and
/// within every limit on the trace, and the last pose exactly the table's
/// end played from the end of the brake (the brake of the trace's state at
/// the change, at ½ of the limits or made gentler by halvings).
#[test]
fn a_table_onto_every_running_motion_is_continuous_and_ends_where_the_table_does() {
    let cell = default_cell();
    let robot = &cell.robots[0];
    let b = bounds(&cell);
    let table = line_table();
    let text = table.write();
    let change = "DEPLACER IMMEDIAT ROBOT(1) SUIVANT \"line.traj\";";
    for (running, what, in_joints) in [
        (LINE, "line", false),
        (CIRCLE, "circle", false),
        (VIA, "cartesian VIA", false),
        (VIA_LIBRE, "LIBRE VIA", true),
        (VIA_MIXED, "mixed VIA", false),
        (TABLE, "table", false),
        (FREE, "free move", true),
    ] {
        let name = format!("a table onto a running {what}");
        let run = run_src(&program(running, change, 0.25), &[("line.traj", &text)]);
        assert!(run.ok, "{name}: {}", run.stderr);
        check_replaced(&name, &run, "suivant");
        let joints: &[usize] = if in_joints { &[1] } else { &[] };
        check_trace_but(&name, &run, &b, joints);
        let m = motion_rows(&run);
        assert!(speed_at(&run, m[1].1) > 20.0, "{name}: stops at the change");
        // the state at the change, from the trace
        let t = run.col("t");
        let row = run
            .rows
            .iter()
            .find(|r| (r[t] - m[0].3).abs() < 1e-9)
            .expect("the row of the change");
        let (qc, qdc) = (run.col("q1"), run.col("qd1"));
        let (q, qd) = (&row[qc..qc + 6], &row[qdc..qdc + 6]);
        let (cp, v_cp, w) = robot.arm.cp_state(q, qd);
        let pose = robot.arm.robot_in_station(q);
        let v = v_cp + w.cross(&(pose.translation.vector - cp.translation.vector));
        let brake = lm::path::Brake::within(
            pose,
            v,
            w,
            0.5 * robot.cartesian.acceleration,
            0.5 * robot.cartesian.rot_acceleration,
        );
        let last = run.pose(run.rows.last().unwrap());
        let ends: Vec<Iso3> = (0..=6)
            .map(|k| {
                let brake =
                    brake.lasting(lm::path::CartesianPath::duration(&brake) * (1 << k) as Real);
                let replay = lm::path::TableReplay::new(&table, &brake.end(), 0.001).unwrap();
                replay.points.last().unwrap().pose
            })
            .collect();
        let off = ends
            .iter()
            .map(|e| {
                (last.translation.vector - e.translation.vector).norm()
                    + last.rotation.angle_to(&e.rotation) * 1e3
            })
            .fold(Real::INFINITY, Real::min);
        assert!(off < 1e-6, "{name}: ends {off} mm from the table's end");
        // the table's own length beyond where the brake ends: not the
        // running motion's goal
        let len = (ends[0].translation.vector - brake.end().translation.vector).norm();
        assert!(len > 30.0, "{name}: the table runs {len} mm");
    }
}
