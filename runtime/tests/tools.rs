//! The tool tasks and grasping on the default cell (80 mm gripper at
//! 100 mm/s, 20 ms trajectory period), against hand-computed timelines: a
//! finger action of d mm takes d / 100 s and ends at the first trajectory
//! sample at or after that (lm.md §8); SANS ATTENTE lets the program go on
//! with EN_ACT true; JUSQUA stops the fingers at the sample where its
//! condition holds; IMMEDIAT replaces the action under way, ARRETER OUTIL
//! stops it; fingers closing on the cube stop at its 40 mm and carry it,
//! OUVRIR leaves it where it is; ACTIONNER runs a cell actuator for its
//! time; the same program gives the same bytes.

#[path = "support/robot_common.rs"]
mod robot_common;
#[path = "support/run.rs"]
mod run;
use lm::math::{trsf, Iso3};
use robot_common::box_mesh;
use run::*;
use serde_json::Value;

const PERIOD: f64 = 0.02;

/// The `name=value` numbers a program printed, in order.
fn printed(r: &Run, name: &str) -> Vec<f64> {
    let key = format!("{name}=");
    r.stdout
        .lines()
        .flat_map(|l| l.split_whitespace())
        .filter_map(|w| w.strip_prefix(&key))
        .map(|v| match v {
            "VRAI" => 1.0,
            "FAUX" => 0.0,
            v => v.parse::<f64>().unwrap_or_else(|_| panic!("{v}")),
        })
        .collect()
}

fn one(r: &Run, name: &str) -> f64 {
    let v = printed(r, name);
    assert_eq!(v.len(), 1, "{name} in {}", r.stdout);
    v[0]
}

/// The report's tool actions: (line, start_s, planned_s, end_s, stopped_by).
fn tool_actions(r: &Run) -> Vec<(u64, f64, f64, f64, Option<u64>)> {
    let kinds: Vec<String> = r
        .motions()
        .iter()
        .map(|m| m["kind"].as_str().unwrap().to_string())
        .collect();
    motion_rows(r)
        .into_iter()
        .zip(kinds)
        .filter(|(_, k)| k == "outil")
        .map(|(m, _)| m)
        .collect()
}

fn ok(r: &Run) {
    assert!(r.ok, "{}\n{}", r.stdout, r.stderr);
    assert_eq!(r.report["status"], "ok");
    assert_eq!(r.report["collisions"], Value::Array(vec![]), "{}", r.report);
}

#[test]
fn fermer_takes_the_distance_over_the_speed_to_a_sample() {
    let r = run_src(
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\nFERMER PINCE;\n\
         ECRIRE \"dt=\", TEMPS - T0, \" e=\", ECART(1), \" p=\", PRESSION(1), \" act=\", EN_ACT(1);\n\
         T0 := TEMPS;\nECARTER PINCE A 30;\nECRIRE \"a30=\", TEMPS - T0, \" e30=\", ECART(1);\n\
         T0 := TEMPS;\nECARTER PINCE DE 15;\nECRIRE \"de15=\", TEMPS - T0, \" e45=\", ECART(1);\n\
         T0 := TEMPS;\nOUVRIR PINCE;\nECRIRE \"open=\", TEMPS - T0, \" e80=\", ECART(1);\nFIN;\n",
        &[],
    );
    ok(&r);
    // 80 mm at 100 mm/s: 0.80 s (the program's own instructions add µs)
    assert!((one(&r, "dt") - 0.8).abs() < 1e-4, "{}", r.stdout);
    assert_eq!(one(&r, "e"), 0.0);
    // closing on nothing: no grip force
    assert_eq!(one(&r, "p"), 0.0);
    assert_eq!(one(&r, "act"), 0.0);
    // from closed, 30 mm: 0.30 s; 15 mm: 0.15 s, ended at the sample at
    // 0.16 s
    assert!((one(&r, "a30") - 0.3).abs() < 1e-4);
    assert_eq!(one(&r, "e30"), 30.0);
    assert!((one(&r, "de15") - 0.16).abs() < 1e-4, "{}", r.stdout);
    assert_eq!(one(&r, "e45"), 45.0);
    assert!((one(&r, "open") - 0.35).abs() < 0.02 + 1e-4);
    assert!((one(&r, "open") - 0.36).abs() < 1e-4);
    assert_eq!(one(&r, "e80"), 80.0);
    let acts = tool_actions(&r);
    assert_eq!(acts.len(), 4);
    let planned = [0.8, 0.3, 0.15, 0.35];
    let took = [0.8, 0.3, 0.16, 0.36];
    for (k, a) in acts.iter().enumerate() {
        assert!((a.2 - planned[k]).abs() < 1e-9, "{a:?}");
        assert!((a.3 - a.1 - took[k]).abs() < 1e-9, "{a:?}");
        assert_eq!(a.4, None);
    }
    // the trace: one row per tool sample, 2 mm per period, in its own
    // opening column, the robot still
    let (t, seg, open) = (r.col("t"), r.col("segment"), r.col("opening"));
    let closing: Vec<&Vec<f64>> = r.rows.iter().filter(|row| row[seg] == 1.0).collect();
    assert_eq!(closing.len(), 40);
    for (k, row) in closing.iter().enumerate() {
        assert!((row[open] - (80.0 - 2.0 * (k + 1) as f64)).abs() < 1e-9);
        assert!((row[t] - acts[0].1 - PERIOD * (k + 1) as f64).abs() < 1e-9);
    }
    assert_eq!(r.motions()[0]["kind"], "outil");
    assert_eq!(r.report["robots"][0]["moves"], 0);
}

#[test]
fn sans_attente_goes_on_with_en_act_and_a_loop_or_pause_waits() {
    let r = run_src(
        "PROGRAMME P;\nREEL T0;\nENTIER N;\nDEBUT\n\
         T0 := TEMPS;\nFERMER PINCE SANS ATTENTE;\n\
         ECRIRE \"at_once=\", TEMPS - T0, \" act=\", EN_ACT(1);\n\
         N := 0;\nTANTQUE EN_ACT(1) FAIRE N := N + 1; FINFAIRE;\n\
         ECRIRE \"loop=\", TEMPS - T0, \" e=\", ECART(1), \" many=\", N > 1000;\n\
         T0 := TEMPS;\nOUVRIR PINCE SANS ATTENTE;\n\
         PAUSE NON EN_ACT(1) -> ECRIRE \"pause=\", TEMPS - T0, \" e80=\", ECART(1); FINPAUSE;\nFIN;\n",
        &[],
    );
    ok(&r);
    assert!(one(&r, "at_once") < 1e-4, "{}", r.stdout);
    assert_eq!(one(&r, "act"), 1.0);
    // the loop ends with the action, at its last sample (0.80 s), within
    // one loop turn
    let l = one(&r, "loop");
    assert!((0.8..0.8 + 1e-3).contains(&l), "{l}");
    assert_eq!(one(&r, "e"), 0.0);
    assert_eq!(one(&r, "many"), 1.0);
    let p = one(&r, "pause");
    assert!((0.8..0.8 + 1e-3).contains(&p), "{p}");
    assert_eq!(one(&r, "e80"), 80.0);
}

#[test]
fn jusqua_stops_a_closing_gripper_within_one_period_of_its_condition() {
    let r = run_src(
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\n\
         FERMER PINCE JUSQUA ECART(1) < 40;\n\
         ECRIRE \"dt=\", TEMPS - T0, \" e=\", ECART(1), \" act=\", EN_ACT(1);\n\
         T0 := TEMPS;\nOUVRIR PINCE JUSQUA ECART(1) >= 50 AVEC FREQUENCE = 10;\n\
         ECRIRE \"e10=\", ECART(1);\nFIN;\n",
        &[],
    );
    ok(&r);
    // 2 mm per period: 38 mm at the 21st sample (0.42 s), the first where
    // ECART < 40 holds
    let e = one(&r, "e");
    assert!((38.0..40.0).contains(&e), "{e}");
    assert_eq!(e, 38.0);
    assert!((one(&r, "dt") - 0.42).abs() < 1e-4, "{}", r.stdout);
    assert_eq!(one(&r, "act"), 0.0);
    // evaluated every 0.1 s: 10 mm per evaluation, 38 → 48 → 58
    assert_eq!(one(&r, "e10"), 58.0);
    let acts = tool_actions(&r);
    assert_eq!(acts[0].4, Some(5), "{acts:?}");
    assert!((acts[0].3 - acts[0].1 - 0.42).abs() < 1e-9);
    assert_eq!(acts[1].4, Some(8));
}

#[test]
fn immediat_replaces_the_action_and_arreter_outil_stops_it() {
    let r = run_src(
        "PROGRAMME P;\nREEL T0, E;\nDEBUT\n\
         T0 := TEMPS;\nFERMER PINCE SANS ATTENTE;\n\
         TANTQUE TEMPS - T0 < 0.3 FAIRE FINFAIRE;\n\
         ECRIRE \"e30=\", ECART(1);\n\
         OUVRIR IMMEDIAT PINCE;\n\
         ECRIRE \"back=\", TEMPS - T0, \" e80=\", ECART(1);\n\
         T0 := TEMPS;\nFERMER PINCE SANS ATTENTE;\n\
         TANTQUE TEMPS - T0 < 0.2 FAIRE FINFAIRE;\n\
         ARRETER OUTIL;\nE := ECART(1);\n\
         T0 := TEMPS;\nTANTQUE TEMPS - T0 < 0.2 FAIRE FINFAIRE;\n\
         ECRIRE \"stopped=\", E, \" still=\", ECART(1) = E, \" act=\", EN_ACT(1);\n\
         FERMER PINCE SANS ATTENTE;\nECARTER PINCE A 60;\nECRIRE \"waited=\", ECART(1);\nFIN;\n",
        &[],
    );
    ok(&r);
    // 0.3 s: 15 samples, 30 mm closed
    assert_eq!(one(&r, "e30"), 50.0);
    assert_eq!(one(&r, "e80"), 80.0);
    let acts = tool_actions(&r);
    // the closing was cut short by the OUVRIR IMMEDIAT of line 8
    assert_eq!(acts[0].4, Some(8), "{acts:?}");
    // 30 mm back: 0.30 s after the 0.30 s of closing
    assert!((one(&r, "back") - 0.6).abs() < 1e-3, "{}", r.stdout);
    assert!((acts[1].3 - acts[1].1 - 0.3).abs() < 1e-9, "{acts:?}");
    let e = one(&r, "stopped");
    assert!((60.0..=62.0).contains(&e), "{e}");
    assert_eq!(one(&r, "still"), 1.0);
    assert_eq!(one(&r, "act"), 0.0);
    assert_eq!(acts[2].4, Some(13));
    // without IMMEDIAT, a new action waits for the one under way: closed
    // fully, then opened to 60
    assert_eq!(one(&r, "waited"), 60.0);
    assert!((acts[3].3 - acts[3].1 - (e / 100.0)).abs() < PERIOD + 1e-9);
    assert!((acts[4].1 - acts[3].3).abs() < 1e-4, "{acts:?}");
}

#[test]
fn an_opening_outside_the_gripper_is_an_error_at_its_line() {
    let r = run_src(
        "PROGRAMME P;\nDEBUT\nECARTER PINCE A 30;\nECARTER PINCE DE 60;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    assert!(
        r.stderr
            .contains("main.lm:4:1: error: ECARTER: an opening of 90.000 mm is outside [0, 80] mm"),
        "{}",
        r.stderr
    );
    assert_eq!(r.report["status"], "error");
}

/// The pick of the default cell's cube (40 mm on the table at (500, 250)):
/// PINCE_1 15 mm back from the finger tips, the tool pointing down.
const PICK: &str = "PROGRAMME P;\nREPERE PINCE_1;\nTRSF PRISE;\nDEBUT\n\
    LIER PINCE_1 A ROBOT PAR TRSF(0, 0, -15., 0, 0, 0);\n\
    PRISE := TRSF(500., 250., 25., PI, 0, PI);\n\
    DEPLACER AXE 5 A -0.7854;\n\
    DEPLACER PINCE_1 A TRANSLAT(VECT(0, 0, 100.)) * PRISE;\n\
    DEPLACER PINCE_1 A PRISE EN CARTESIEN;\n\
    FERMER PINCE;\n\
    ECRIRE \"e=\", ECART(1), \" p=\", PRESSION(1);\n";

fn cube(r: &Run) -> (Iso3, Value) {
    let o = r.report["objects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "cube")
        .cloned()
        .unwrap();
    let p: Vec<f64> = o["pose"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    (
        trsf(p[0], p[1], p[2], p[3], p[4], p[5]),
        o["held_by"].clone(),
    )
}

#[test]
fn fingers_stop_on_the_cube_and_carry_it_until_ouvrir() {
    let held = run_src(
        &format!(
            "{PICK}DEPLACER PINCE_1 DE TRSF(0, 0, -80., 0, 0, 0) EN CARTESIEN;\n\
             DEPLACER PINCE_1 A TRSF(450., 150., 125., PI/4, 0, PI);\nFIN;\n"
        ),
        &[],
    );
    ok(&held);
    assert!((one(&held, "e") - 40.0).abs() < 0.01, "{}", held.stdout);
    assert_eq!(one(&held, "p"), 10.0);
    // closed from 80 to 40 mm: stopped at contact after 0.40 s
    let acts = tool_actions(&held);
    assert!((acts[0].3 - acts[0].1 - 0.4).abs() < 1e-9, "{acts:?}");
    // the cube followed the flange: its pose relative to ROBOT(1) at the end
    // is the one it had when the fingers closed
    let (c, by) = cube(&held);
    assert_eq!(by, 1);
    let open = held.col("opening");
    let seg = held.col("segment");
    let grasp_row = held
        .rows
        .iter()
        .rfind(|r| r[seg] == 4.0)
        .expect("the closing's rows");
    let last = held.rows.last().unwrap();
    assert!((last[open] - 40.0).abs() < 0.01);
    let at_grasp = held.pose(grasp_row).inverse() * trsf(500.0, 250.0, 0.0, 0.0, 0.0, 0.0);
    let now = held.pose(last).inverse() * c;
    assert!(
        (at_grasp.translation.vector - now.translation.vector).norm() < 1e-6,
        "{at_grasp} {now}"
    );
    assert!(at_grasp.rotation.angle_to(&now.rotation) < 1e-9);
    // it moved: up and aside
    assert!(c.translation.z > 50.0, "{c}");
    assert!((c.translation.x - 450.0).abs() < 1e-6 && (c.translation.y - 150.0).abs() < 1e-6);

    let left = run_src(
        &format!(
            "{PICK}DEPLACER PINCE_1 DE TRSF(0, 0, -30., 0, 0, 0) EN CARTESIEN;\n\
             OUVRIR PINCE;\n\
             ECRIRE \"p0=\", PRESSION(1);\n\
             DEPLACER PINCE_1 DE TRSF(0, 0, -80., 0, 0, 0) EN CARTESIEN;\nFIN;\n"
        ),
        &[],
    );
    ok(&left);
    assert_eq!(one(&left, "p0"), 0.0);
    // OUVRIR left it 30 mm up, where it was: the gripper went on without it
    let (c, by) = cube(&left);
    assert_eq!(by, Value::Null);
    assert!(
        (c.translation.vector - lm::math::Vec3::new(500.0, 250.0, 30.0)).norm() < 1e-6,
        "{c}"
    );
}

#[test]
fn lier_of_a_frame_named_like_an_object_carries_it_until_delier() {
    let r = run_src(
        "PROGRAMME P;\nREPERE CUBE;\nDEBUT\n\
         CUBE := TRSF(500., 250., 0, 0, 0, 0);\nLIER CUBE A ROBOT;\n\
         DEPLACER ROBOT DE TRANSLAT(VX, -30.);\n\
         DELIER CUBE;\nDEPLACER ROBOT DE TRANSLAT(VX, -30.);\nFIN;\n",
        &[],
    );
    ok(&r);
    // the cube went the 30 mm of the first motion with the robot, then stayed
    let (c, by) = cube(&r);
    assert_eq!(by, Value::Null);
    assert!(
        (c.translation.vector - lm::math::Vec3::new(500.0, 250.0, 0.0)).norm() > 1.0,
        "{c}"
    );
    let first = r.segment(1);
    let (a, b) = (r.pose(first[0]), r.pose(first[first.len() - 1]));
    let moved = b.translation.vector - a.translation.vector;
    assert!((moved.norm() - 30.0).abs() < 1.0, "{moved}");
    let d = c.translation.vector - lm::math::Vec3::new(500.0, 250.0, 0.0);
    assert!((d.norm() - 30.0).abs() < 1e-6, "{d}");
}

#[test]
fn actionner_runs_a_cell_actuator_for_its_time() {
    let root = root();
    let default = std::fs::read_to_string(root.join("models/cells/default.toml")).unwrap();
    let models = root.join("models").display().to_string();
    let cell = default.replace("\"../", &format!("\"{models}/"))
        + "\n[[robot.actuator]]\nname = \"visseuse\"\nparameters = [\"couple\", \"duree\"]\ntime = \"duree\"\n\
           [[robot.actuator]]\nname = \"souffle\"\nnumber = 3\ntime = 0.25\n";
    // [[robot.actuator]] after [[object]] would belong to the last object:
    // the actuators go right after the robot's sections
    let cell = {
        let (robot, objects) = cell.split_once("[[object]]").unwrap();
        let (objects, actuators) = objects.split_once("\n[[robot.actuator]]").unwrap();
        format!("{robot}\n[[robot.actuator]]{actuators}\n[[object]]{objects}")
    };
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), cell).unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\nACTIONNER OUTIL 1 AVEC [2.5, 0.5];\nECRIRE \"t1=\", TEMPS - T0;\n\
         T0 := TEMPS;\nACTIONNER OUTIL 3 SANS ATTENTE;\nECRIRE \"act=\", EN_ACT(1);\n\
         TANTQUE EN_ACT(1) FAIRE FINFAIRE;\nECRIRE \"t3=\", TEMPS - T0;\n\
         ACTIONNER OUTIL 2;\nFIN;\n",
    )
    .unwrap();
    let cellp = dir.path().join("cell.toml").display().to_string();
    let r = run_file(&main, &["--cell", &cellp]);
    assert!(!r.ok);
    assert!(
        (one(&r, "t1") - 0.5).abs() < 1e-4,
        "{}{}",
        r.stdout,
        r.stderr
    );
    assert_eq!(one(&r, "act"), 1.0);
    // 0.25 s ends at the sample at 0.26 s
    assert!((one(&r, "t3") - 0.26).abs() < 1e-3, "{}", r.stdout);
    assert!(
        r.stderr.contains(
            "main.lm:12:1: error: ACTIONNER: robot 1 has no tool 2 (its tools: 1 (visseuse), 3 (souffle))"
        ),
        "{}",
        r.stderr
    );
    let acts = tool_actions(&r);
    assert!((acts[0].2 - 0.5).abs() < 1e-12);
    assert!((acts[1].3 - acts[1].1 - 0.26).abs() < 1e-9);
}

#[test]
fn the_deplacer_example_carries_the_cube_from_the_table_to_the_pallet_and_back() {
    let dir = root().join("examples/deplacer");
    let cell = dir.join("cell.toml").display().to_string();
    let r = run_file(&dir.join("main.lm"), &["--cell", &cell]);
    ok(&r);
    let want = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    assert_eq!(r.stdout, want);
    let acts = tool_actions(&r);
    assert_eq!(acts.len(), 2, "{acts:?}");
    // FERMER: 80 → 40 mm, 2 mm per period, stopped on the cube at 0.40 s
    let (seg, open, t) = (r.col("segment"), r.col("opening"), r.col("t"));
    let kinds: Vec<String> = r
        .motions()
        .iter()
        .map(|m| m["kind"].as_str().unwrap().to_string())
        .collect();
    let fermer = kinds.iter().position(|k| k == "outil").unwrap() + 1;
    let rows: Vec<&Vec<f64>> = r.rows.iter().filter(|x| x[seg] == fermer as f64).collect();
    assert_eq!(rows.len(), 20);
    assert!((rows[19][open] - 40.0).abs() < 0.01);
    assert!((rows[19][t] - acts[0].1 - 0.4).abs() < 1e-9);
    // held through both transfers (the two VIA motions), open at the end
    for (k, kind) in kinds.iter().enumerate() {
        if kind == "via" {
            for row in r.rows.iter().filter(|x| x[seg] == (k + 1) as f64) {
                assert!((row[open] - 40.0).abs() < 0.01);
            }
        }
    }
    assert_eq!(r.rows.last().unwrap()[open], 80.0);
    // the cube is where the fingers left it, 1 mm above its first place
    let (c, by) = cube(&r);
    assert_eq!(by, Value::Null);
    assert!((c.translation.vector - lm::math::Vec3::new(500.0, 250.0, 1.0)).norm() < 1e-6);
}

#[test]
fn a_program_with_tool_actions_gives_the_same_bytes_every_time() {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        format!(
            "{PICK}DEPLACER PINCE_1 DE TRSF(0, 0, -30., 0, 0, 0) EN CARTESIEN SANS ATTENTE;\n\
             ECARTER PINCE A 70 SANS ATTENTE;\nTANTQUE EN_DEPL(1) FAIRE FINFAIRE;\n\
             FERMER PINCE JUSQUA ECART(1) < 50;\nFIN;\n"
        ),
    )
    .unwrap();
    let once = || run_bytes(&main, &[]);
    let (a, b) = (once(), once());
    assert!(a.1 == b.1, "the traces differ");
    assert!(a.2 == b.2, "the reports differ");
    assert!(String::from_utf8_lossy(&a.2).contains("\"outil\""));
}

/// A slide along x (URDF, metres) carrying a two-finger gripper of 10 mm
/// fingers open at 80 mm, and a 0.2 mm plate `aside` mm off the fingers' y
/// between them.
fn gripper_world(aside: f64) -> (lm::collision::World, usize, usize) {
    use lm::math::Vec3;
    let urdf = r#"<robot name="slide">
  <link name="rail"/>
  <joint name="slide" type="prismatic">
    <parent link="rail"/><child link="hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="hand"/>
</robot>"#;
    let chain = lm::robot::parse_urdf(
        urdf,
        std::path::Path::new("slide.urdf"),
        &lm::robot::UrdfOptions::default(),
    )
    .unwrap()
    .chain;
    let mut w = lm::collision::World::new();
    let plate = w
        .add_object(
            "plate",
            &box_mesh(
                Vec3::new(-0.1, aside - 5.0, 20.0),
                Vec3::new(0.1, aside + 5.0, 30.0),
            ),
            Iso3::identity(),
        )
        .unwrap();
    let fingers = lm::collision::FingerGeometry {
        mesh: std::sync::Arc::new(box_mesh(
            Vec3::new(0.0, -10.0, 0.0),
            Vec3::new(10.0, 10.0, 50.0),
        )),
        gripper_in_flange: Iso3::identity(),
        opening: 80.0,
    };
    let r = w
        .add_robot("slide", &chain, Iso3::identity(), Some(&fingers), &[0.0])
        .unwrap();
    (w, r, plate)
}

#[test]
fn fingers_closing_in_one_step_stop_on_a_thin_plate_and_carry_it() {
    // 80 mm to 0 in one call: the fingers cannot pass the 0.2 mm plate
    let (mut w, r, plate) = gripper_world(0.0);
    let m = w.move_fingers(r, 0.0, &|_, _| false);
    let (finger, other) = m.hit.expect("the plate stops the fingers");
    assert_eq!(other, plate);
    assert!(w.robots[r].solids.contains(&finger));
    assert!(
        (m.opening - 0.2).abs() < 2.0 * lm::collision::CONTACT_TOLERANCE + 1e-9,
        "{}",
        m.opening
    );
    assert_eq!(w.opening(r), Some(m.opening));
    // held: it goes with the slide, and is no pair of the fingers any more
    w.hold(r, plate);
    assert_eq!(w.holder(plate), Some(r));
    assert!(w
        .pairs_of(r)
        .iter()
        .all(|&(a, b)| !(a == finger && b == plate)));
    w.place(r, &[200.0]);
    assert!((w.pose(plate).translation.x - 200.0).abs() < 1e-9);
    // released where it is
    w.release(plate);
    w.place(r, &[0.0]);
    assert!((w.pose(plate).translation.x - 200.0).abs() < 1e-9);
    assert!(w.is_fixed(plate));
    // the same plate 30 mm aside, out of the fingers' 20 mm: closed fully
    let (mut w, r, _) = gripper_world(30.0);
    let m = w.move_fingers(r, 0.0, &|_, _| false);
    assert!(m.hit.is_none());
    assert_eq!(m.opening, 0.0);
}

#[test]
fn jusqua_with_sans_attente_stops_the_fingers_while_the_program_goes_on() {
    // the monitor of a tool action beside the background task: the program
    // prints at once, the fingers stop at the first sample with ECART < 40
    // (38 mm at 0.42 s, as the blocking form)
    let r = run_src(
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\n\
         FERMER PINCE JUSQUA ECART(1) < 40 SANS ATTENTE;\n\
         ECRIRE \"dt=\", TEMPS - T0, \" act=\", EN_ACT(1);\n\
         TANTQUE EN_ACT(1) FAIRE FINFAIRE;\n\
         ECRIRE \"e=\", ECART(1);\nFIN;\n",
        &[],
    );
    ok(&r);
    assert!(one(&r, "dt") < 1e-3, "{}", r.stdout);
    assert_eq!(one(&r, "act"), 1.0);
    assert_eq!(one(&r, "e"), 38.0);
    let acts = tool_actions(&r);
    assert_eq!(acts[0].4, Some(5), "{acts:?}");
    assert!((acts[0].3 - acts[0].1 - 0.42).abs() < 1e-9, "{acts:?}");
}

#[test]
fn a_quand_fires_during_a_blocking_tool_action() {
    // the VM waits for the fingers itself, its monitors getting their turns:
    // the QUAND on TEMPS fires at the first evaluation after 0.3 s, while
    // FERMER (0.8 s) still runs, and sees the fingers moving
    let r = run_src(
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\n\
         A: QUAND TEMPS > T0 + 0.3 => ECRIRE \"q=\", TEMPS - T0, \" e=\", ECART(1);\n\
         FERMER PINCE;\n\
         ECRIRE \"end=\", TEMPS - T0;\nFIN;\n",
        &[],
    );
    ok(&r);
    let (q, e, end) = (one(&r, "q"), one(&r, "e"), one(&r, "end"));
    assert!((0.3..0.3 + PERIOD + 1e-3).contains(&q), "{}", r.stdout);
    assert!(
        (78.0 - 100.0 * q..=82.0 - 100.0 * q).contains(&e),
        "{}",
        r.stdout
    );
    assert!((end - 0.8).abs() < PERIOD + 1e-3, "{}", r.stdout);
    assert!(r.stdout.find("q=").unwrap() < r.stdout.find("end=").unwrap());
}

#[test]
fn two_robots_each_with_its_tool_task_and_a_wait_for_a_running_action() {
    // robot 2 closes beside the program; robot 1's OUVRIR waits for its own
    // FERMER under way (the VM waits, so the QUAND fires meanwhile at 0.3 s),
    // then opens: 0.8 s + 0.8 s
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("main.lm");
    std::fs::write(
        &f,
        "PROGRAMME P;\nREEL T0;\nDEBUT\n\
         T0 := TEMPS;\n\
         FERMER PINCE DU ROBOT 2 SANS ATTENTE;\n\
         FERMER PINCE DU ROBOT 1 SANS ATTENTE;\n\
         A: QUAND TEMPS > T0 + 0.3 => ECRIRE \"q=\", TEMPS - T0, \" e2=\", ECART(2);\n\
         OUVRIR PINCE DU ROBOT 1;\n\
         ECRIRE \"end=\", TEMPS - T0, \" e1=\", ECART(1), \" e2=\", ECART(2);\nFIN;\n",
    )
    .unwrap();
    let cell = root().join("models/cells/two_robots.toml");
    let r = run_file(&f, &["--cell", cell.to_str().unwrap()]);
    ok(&r);
    let q = printed(&r, "q");
    assert_eq!(q.len(), 1, "{}", r.stdout);
    assert!((0.3..0.3 + PERIOD + 1e-3).contains(&q[0]), "{}", r.stdout);
    let end = one(&r, "end");
    assert!((end - 1.6).abs() < 2.0 * PERIOD + 1e-3, "{}", r.stdout);
    assert_eq!(one(&r, "e1"), 80.0);
    assert_eq!(printed(&r, "e2"), vec![printed(&r, "e2")[0], 0.0]);
    let acts = tool_actions(&r);
    assert_eq!(acts.len(), 3, "{acts:?}");
    let robots: Vec<u64> = r
        .motions()
        .iter()
        .filter(|m| m["kind"] == "outil")
        .map(|m| m["robot"].as_u64().unwrap())
        .collect();
    assert_eq!(robots, vec![2, 1, 1]);
}

/// The default cell with its cube made a fixture (`fixture = true`, as the
/// table is), written to a temporary folder; returns the folder and the
/// cell's path.
fn cell_with_fixed_cube() -> (tempfile::TempDir, String) {
    let root = root();
    let default = std::fs::read_to_string(root.join("models/cells/default.toml")).unwrap();
    let models = root.join("models").display().to_string();
    let cell = default.replace("\"../", &format!("\"{models}/")).replacen(
        "mesh = \"MODELS/objects/cube.obj\""
            .replace("MODELS", &models)
            .as_str(),
        &format!("mesh = \"{models}/objects/cube.obj\"\nfixture = true"),
        1,
    );
    assert!(cell.matches("fixture = true").count() == 2, "{cell}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cell.toml");
    std::fs::write(&p, cell).unwrap();
    (dir, p.display().to_string())
}

#[test]
fn fingers_closing_on_a_fixture_do_not_take_it() {
    // the default cell's table is a fixture
    assert!(default_cell()
        .objects
        .iter()
        .any(|o| o.name == "table" && o.fixture));
    let (dir, cell) = cell_with_fixed_cube();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, format!("{PICK}FIN;\n")).unwrap();
    // an unexpected contact: an error at FERMER's line naming the finger
    // and the fixture
    let r = run_file(&main, &["--cell", &cell]);
    assert!(!r.ok, "{}", r.stdout);
    assert!(r.stderr.contains("main.lm:10:"), "{}", r.stderr);
    assert!(r.stderr.contains("cube"), "{}", r.stderr);
    let (_, by) = cube(&r);
    assert_eq!(by, Value::Null);
    // with --collisions warn: reported, the fingers stop on it, nothing
    // is held, PRESSION stays 0
    let w = run_file(&main, &["--cell", &cell, "--collisions", "warn"]);
    assert!(w.ok, "{}", w.stderr);
    assert!((one(&w, "e") - 40.0).abs() < 0.01, "{}", w.stdout);
    assert_eq!(one(&w, "p"), 0.0);
    let (_, by) = cube(&w);
    assert_eq!(by, Value::Null);
    assert_eq!(w.report["collisions"].as_array().map(Vec::len), Some(1));
}

#[test]
fn a_second_request_to_a_running_motion_waits_for_the_motion_task_to_take_the_first() {
    // DEPLACER IMMEDIAT leaves its replacement for the motion task's next
    // activation; FIXER IMMEDIAT VITESSE right after it waits for that
    // activation (the robot is busy) instead of replacing the request, so
    // the robot goes to the IMMEDIAT goal, not to the first one. FIXER
    // VITESSE alone does not wait (lm.md §8: it sets C for the next
    // motions).
    let r = run_src(
        "PROGRAMME P;\nREEL T0, A0;\nDEBUT\n\
         A0 := AXE(1);\n\
         DEPLACER AXE 1 DE 0.5 SANS ATTENTE;\n\
         T0 := TEMPS;\nFIXER VITESSE A 0.5;\n\
         ECRIRE \"f=\", TEMPS - T0, \" d=\", EN_DEPL(1);\n\
         DEPLACER IMMEDIAT AXE 1 DE 0.1 SANS ATTENTE;\n\
         T0 := TEMPS;\nFIXER IMMEDIAT VITESSE A 0.8;\n\
         ECRIRE \"w=\", TEMPS - T0;\n\
         PAUSE NON EN_DEPL(1) -> ECRIRE \"a=\", AXE(1) - A0; FINPAUSE;\nFIN;\n",
        &[],
    );
    ok(&r);
    assert!(one(&r, "f") < 1e-3, "{}", r.stdout);
    assert_eq!(one(&r, "d"), 1.0);
    let w = one(&r, "w");
    assert!(w > 0.0 && w <= PERIOD + 1e-6, "{}", r.stdout);
    let a = one(&r, "a");
    assert!(a > 0.1 - 1e-6 && a < 0.12, "{}", r.stdout);
    // the IMMEDIAT motion replaced the first: two records, the first
    // stopped by the IMMEDIAT line
    let m = r.motions();
    assert_eq!(m.len(), 2, "{}", r.report);
    assert_eq!(m[0]["stopped_by"], 9);
}

#[test]
fn an_actuator_sets_a_channel_when_its_action_has_run_its_time() {
    let root = root();
    let default = std::fs::read_to_string(root.join("models/cells/default.toml")).unwrap();
    let models = root.join("models").display().to_string();
    let default = default.replace("\"../", &format!("\"{models}/"));
    // the actuators right after the robot's sections, the channels at the end
    let (robot, objects) = default.split_once("[[object]]").unwrap();
    let cell = format!(
        "{robot}\n[[robot.actuator]]\nname = \"visseuse\"\nparameters = [\"couple\", \"duree\"]\n\
         time = \"duree\"\nsets = {{ channel = \"COUPLE\", value = \"couple\" }}\n\
         [[robot.actuator]]\nname = \"souffle\"\ntime = 0.1\nsets = {{ channel = \"SOUFFLE_FAIT\", value = true }}\n\
         \n[[object]]{objects}\n\
         [[channel]]\nnumber = 30\nname = \"COUPLE\"\nkind = \"real\"\nscript = [[0.0, 0.0]]\n\
         [[channel]]\nnumber = 31\nname = \"SOUFFLE_FAIT\"\nkind = \"boolean\"\nscript = [[0.0, false]]\n"
    );
    let dir = tempfile::tempdir().unwrap();
    let cellp = dir.path().join("cell.toml");
    std::fs::write(&cellp, &cell).unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME P;\nDEBUT\n\
         ECRIRE \"c0=\", SIGN_REE(COUPLE), \" s0=\", SIGN_BOO(SOUFFLE_FAIT);\n\
         ACTIONNER OUTIL 2 SANS ATTENTE;\nECRIRE \"s1=\", SIGN_BOO(SOUFFLE_FAIT);\n\
         ARRETER OUTIL;\nECRIRE \"s2=\", SIGN_BOO(SOUFFLE_FAIT);\n\
         ACTIONNER OUTIL 1 AVEC [2.5, 0.5];\nECRIRE \"c1=\", SIGN_REE(COUPLE);\n\
         ACTIONNER OUTIL 2;\nECRIRE \"s3=\", SIGN_BOO(SOUFFLE_FAIT);\nFIN;\n",
    )
    .unwrap();
    let r = run_file(&main, &["--cell", &cellp.display().to_string()]);
    ok(&r);
    assert_eq!(one(&r, "c0"), 0.0);
    assert_eq!(one(&r, "s0"), 0.0);
    // not yet, and not at all for an action stopped before its time
    assert_eq!(one(&r, "s1"), 0.0);
    assert_eq!(one(&r, "s2"), 0.0);
    // the parameter's value, and the cell's value, once the action ended
    assert_eq!(one(&r, "c1"), 2.5);
    assert_eq!(one(&r, "s3"), 1.0);

    // a channel the cell does not have is an error at the key
    let bad = cell.replace("channel = \"COUPLE\"", "channel = \"COUPLES\"");
    std::fs::write(&cellp, bad).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("check")
        .arg(&main)
        .arg("--cell")
        .arg(&cellp)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("sets.channel") && e.contains("COUPLES") && e.contains("COUPLE, SOUFFLE_FAIT"),
        "{e}"
    );
}
