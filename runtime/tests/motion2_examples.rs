//! The thesis' DEPLACER examples 1, 2, 3, 4, 9 and 10 (examples/deplacer) and
//! the glue-bead replay (examples/colle_semelle): motion kinds, times and
//! end poses read from the trace and the report.

#[path = "support/run.rs"]
mod run;

use lm::math::{trsf, Vec3, PI};
use lm::traj::TrajTable;
use run::*;

#[test]
fn the_deplacer_examples_run_with_their_kinds_times_and_end_poses() {
    let run = run_file(&root().join("examples/deplacer/main.lm"), &[]);
    assert!(run.ok, "{}", run.stderr);
    let kinds: Vec<String> = run
        .motions()
        .iter()
        .map(|m| m["kind"].as_str().unwrap().to_string())
        .collect();
    // 1, 2, 9 (two), 10, then 3 (the wrist turned, above the cube, down onto
    // it, FERMER, the transfer to the pallet) and 4 (back to the table,
    // OUVRIR, up): the tool actions of 3 and 4 are tests/tools.rs's
    assert_eq!(
        kinds,
        [
            "libre",
            "libre",
            "axes",
            "axes",
            "cercle",
            "axes",
            "libre",
            "cartesien",
            "outil",
            "via",
            "via",
            "outil",
            "cartesien"
        ]
    );
    let depart = home_pose();
    let p = depart.translation.vector;

    // 1 and 2: the same joint distances at C = 0.2 then 0.8: four times
    // shorter (speeds × C, accelerations × C²)
    let (t1, t2) = (run.motion(0, "planned_s"), run.motion(1, "planned_s"));
    assert!((t1 / t2 - 4.0).abs() < 1e-9, "{t1} / {t2}");
    let end1 = run.pose(run.segment(1).last().unwrap());
    let want1 = depart * trsf(0.0, 0.0, -80.0, 0.0, 0.0, 0.0);
    assert!((end1.translation.vector - want1.translation.vector).norm() < 1e-6);
    let end2 = run.pose(run.segment(2).last().unwrap());
    assert!((end2.translation.vector - p).norm() < 1e-6);

    // 9: joint 2 by 25° at C = 0.2, a triangle under a₂ × 0.04
    let d = 25.0 * PI / 180.0;
    let t9 = run.motion(2, "planned_s");
    let a2 = default_cell().robots[0].joint_acceleration[1];
    assert!((t9 - 2.0 * (d / (a2 * 0.04)).sqrt()).abs() < 1e-9, "{t9}");
    let q2 = run.col("q2");
    let last9 = run.segment(3).last().unwrap()[q2];
    let home2 = default_cell().robots[0].home[1];
    assert!((last9 - (home2 + d)).abs() < 1e-9);

    // 4: the cube held at the end of 3 goes up 50 mm in 2 s (free), then
    // without stopping in a straight line from the pallet (600, -190, 21)
    // to the table (500, 250, 1); ROBOT(1) keeps its orientation
    let via_rows = run.segment(11);
    let t0 = run.motion(10, "start_s");
    let start4 = run.pose(run.segment(10).last().unwrap());
    let s4 = start4.translation.vector;
    let up = s4 + Vec3::new(0.0, 0.0, 50.0);
    let goal = s4 + Vec3::new(-100.0, 440.0, -20.0);
    let end4 = run.pose(via_rows.last().unwrap());
    assert!((end4.translation.vector - goal).norm() < 1e-6);
    assert!(end4.rotation.angle_to(&start4.rotation) < 1e-6);
    let t = run.col("t");
    let closest = via_rows
        .iter()
        .map(|r| (run.pose(r).translation.vector - up).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 0.01 && closest < 10.0, "closest {closest} mm");
    let u = (goal - up).normalize();
    let mut on_line = 0;
    for w in via_rows.windows(2) {
        let (a, b) = (run.pose(w[0]), run.pose(w[1]));
        let speed = (b.translation.vector - a.translation.vector).norm() / (w[1][t] - w[0][t]);
        if w[1][t] < t0 + 2.7 {
            assert!(speed > 5.0, "stops at t = {}: {speed} mm/s", w[1][t]);
        }
        // past the end of the free segment (2 s) only the line is left
        if w[1][t] > t0 + 2.0 + 1e-9 {
            let off = off_line(&b.translation.vector, &up, &u);
            assert!(off < 1e-6, "t {}: {off} mm off the line", w[1][t]);
            on_line += 1;
        }
    }
    assert!(on_line > 10);

    // 10: a quarter of the circle of centre torch − 80 z, in the plane x
    let rows = run.segment(5);
    let torch = |r: &Vec<f64>| run.pose(r) * trsf(0.0, 0.0, 50.0, 0.0, 0.0, 0.0);
    let start = torch(&run.segment(4).last().unwrap().to_vec());
    let center = start.translation.vector - Vec3::new(0.0, 0.0, 80.0);
    for r in &rows {
        let o = torch(r).translation.vector - center;
        let off = (o.norm() - 80.0).abs() + o.x.abs();
        assert!(off < 1e-6, "{off} mm off the circle");
    }
    let end = torch(rows.last().unwrap());
    let reached = end.translation.vector - center;
    assert!((reached - Vec3::new(0.0, 80.0, 0.0)).norm() < 1e-6);
    // TANGENT: the torch turned by the arc about the circle's axis
    let turn = end.rotation * start.rotation.inverse();
    assert!((turn.angle() - PI / 2.0).abs() < 1e-6);
    let axis = turn.axis().unwrap().into_inner();
    assert!((axis.x.abs() - 1.0).abs() < 1e-6, "{axis:?}");
    assert_eq!(
        run.stdout,
        "1: VRAI\n2: VRAI\n9: VRAI\n10: VRAI\n3: tenu VRAI\n3: VRAI\n4: VRAI\n4: ouvert 80., au repos VRAI\n"
    );
}

#[test]
fn the_glue_bead_follows_the_planned_table_to_a_micrometre() {
    let dir = root().join("examples/colle_semelle");
    let cell = dir.join("cell.toml");
    let run = run_file(&dir.join("colle.lm"), &["--cell", cell.to_str().unwrap()]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(run.stdout, "RETOUR = VRAI\n");
    let k = run
        .motions()
        .iter()
        .position(|m| m["kind"] == "suivant")
        .expect("a suivant motion");
    let table =
        TrajTable::parse(&std::fs::read_to_string(dir.join("expected_semelle.traj")).unwrap())
            .unwrap();
    assert!((run.motion(k, "planned_s") - table.duration()).abs() < 1e-9);
    let rows = run.segment(k + 1);
    assert_eq!(rows.len(), table.rows.len());
    // the nozzle: 120 mm beyond ROBOT(1), turned over; sample 0 at DEPART
    let nozzle = trsf(0.0, 0.0, 120.0, 0.0, PI, 0.0);
    let depart = trsf(500.0, -60.0, 80.0, 0.0, 0.0, 0.0);
    let t = run.col("t");
    let t0 = run.motion(k, "start_s");
    let mut worst: f64 = 0.0;
    for (i, (row, planned)) in rows.iter().zip(&table.poses()[1..]).enumerate() {
        assert!((row[t] - t0 - (i + 1) as f64 * table.period).abs() < 1e-9);
        let got = run.pose(row) * nozzle;
        let want = depart * planned;
        worst = worst.max((got.translation.vector - want.translation.vector).norm());
        assert!(got.rotation.angle_to(&want.rotation) < 1e-6);
    }
    assert!(worst < 1e-3, "{worst} mm from the planned path");
}

#[test]
fn plot_draws_the_run_as_one_svg() {
    let dir = std::env::temp_dir().join(format!("lm-motion2-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("run.svg");
    let run = run_file(
        &root().join("examples/deplacer/main.lm"),
        &["--plot", svg.to_str().unwrap()],
    );
    assert!(run.ok, "{}", run.stderr);
    let text = std::fs::read_to_string(&svg).expect("the plot");
    assert!(text.starts_with("<svg"));
    for title in [
        "joint positions",
        "joint speeds",
        "TCP speed",
        "path from above",
        "path from the front",
        "path from the side",
    ] {
        assert!(text.contains(title), "{title}");
    }
    // the joint limits dashed, each motion's start marked with its line
    assert!(text.matches("<line class=\"limit\"").count() >= 2);
    assert!(text.contains("<text class=\"motion-start\""));
    assert!(text.contains(">l."));
}
