//! `DEPLACER … SUIVANT "table.traj"`: a hand-written table is followed from
//! the frame's pose to 1e-6 mm at its own period; every error of the table
//! format names its line; a joint passing its limit names the sample, and
//! nothing moves.

#[path = "support/run.rs"]
mod run;

use lm::math::{Iso3, Real, Vec3};
use lm::traj::{TrajRow, TrajTable};
use run::*;

/// An arc of radius 300 mm in the frame's x-y plane at up to 100 mm/s,
/// speeding up and slowing down at 1000 mm/s² (10 mm/s per 10 ms row).
fn arc_table() -> TrajTable {
    let period = 0.01;
    let mut speeds: Vec<Real> = (1..=10).map(|k| 10.0 * k as Real).collect();
    speeds.extend(std::iter::repeat_n(100.0, 20));
    speeds.extend((0..10).rev().map(|k| 10.0 * k as Real));
    let mut prev = Iso3::identity();
    let mut rows = Vec::new();
    let mut v_prev: Real = 0.0;
    for v in speeds {
        // the distance of the row at the mean speed of its period
        let d = 0.5 * (v + v_prev) * period;
        let turn = d / 300.0;
        let step = Iso3::from_parts(
            Vec3::new(300.0 * turn.sin(), 300.0 * (1.0 - turn.cos()), 0.0).into(),
            lm::math::Rot3::from_axis_angle(&Vec3::z_axis(), turn),
        );
        let next = prev * step;
        rows.push(TrajRow::between(
            &prev,
            &next,
            Vec3::new(v, 0.0, 0.0),
            Vec3::new(0.0, 0.0, v / 300.0),
        ));
        prev = next;
        v_prev = v;
    }
    TrajTable {
        name: "arc".into(),
        period,
        rows,
    }
}

#[test]
fn a_hand_written_table_is_followed_from_the_frames_pose() {
    let table = arc_table();
    let src = "PROGRAMME S;\nREPERE B;\nDEBUT\nLIER B A ROBOT PAR TRSF(0, 0, 20., 0, 0, 0);\n\
               DEPLACER B SUIVANT \"arc.traj\";\nFIN;\n";
    let run = run_src(src, &[("arc.traj", &table.write())]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(run.motions()[0]["kind"], "suivant");
    let offset = lm::math::trsf(0.0, 0.0, 20.0, 0.0, 0.0, 0.0);
    let start = home_pose() * offset;
    let rows = run.segment(1);
    assert_eq!(rows.len(), table.rows.len());
    let t = run.col("t");
    let t0 = run.motion(0, "start_s");
    for (k, (row, planned)) in rows.iter().zip(&table.poses()[1..]).enumerate() {
        assert!((row[t] - t0 - (k + 1) as Real * 0.01).abs() < 1e-9);
        let got = run.pose(row) * offset;
        let want = start * planned;
        let d = (got.translation.vector - want.translation.vector).norm();
        assert!(d < 1e-6, "sample {}: {d} mm", k + 1);
        assert!(got.rotation.angle_to(&want.rotation) < 1e-6);
    }
    assert!((run.motion(0, "planned_s") - table.duration()).abs() < 1e-12);
}

#[test]
fn every_error_of_a_table_names_its_line() {
    let good = arc_table().write();
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    lines[8] = "1 2 3".into();
    let short_row = lines.join("\n") + "\n";
    let cases: Vec<(String, usize, &str)> = vec![
        (good.replacen("LMTRAJ 1", "LMTRAJ 7", 1), 1, "version"),
        (good.replacen("LMTRAJ 1\n", "", 1), 1, "LMTRAJ"),
        (
            good.replacen("POINTS 40\nDUREE 0.4", "POINTS 41\nDUREE 0.41", 1),
            46,
            "POINTS says 41",
        ),
        (good.replacen("DUREE 0.4", "DUREE 0.5", 1), 5, "DUREE"),
        (short_row, 9, "fields"),
        (
            good.replacen("NOM arc\n", "NOM arc\nVITESSE 2\n", 1),
            3,
            "unknown header",
        ),
    ];
    let src = "PROGRAMME E;\nDEBUT\n\nDEPLACER ROBOT(1) SUIVANT \"bad.traj\";\nFIN;\n";
    for (i, (text, line, what)) in cases.iter().enumerate() {
        let run = run_src(src, &[("bad.traj", text)]);
        assert!(!run.ok);
        let e = &run.report["errors"][0];
        assert_eq!(e["line"], 4, "the statement's line");
        let m = e["message"].as_str().unwrap();
        assert!(m.contains(&format!("bad.traj:{line}: ")), "case {i}: {m}");
        assert!(m.contains(what), "case {i}: {m}");
        assert!(run.rows.is_empty());
    }
    // a missing table, and a period that is not a whole number of servo
    // periods
    let run = run_src(src, &[]);
    let m = run.report["errors"][0]["message"].as_str().unwrap();
    assert!(m.contains("bad.traj"), "{m}");
    let odd = good
        .replace("PERIODE 0.01", "PERIODE 0.0105")
        .replace("DUREE 0.4", "DUREE 0.42");
    let run = run_src(src, &[("bad.traj", &odd)]);
    let m = run.report["errors"][0]["message"].as_str().unwrap();
    assert!(m.contains("whole number of servo periods"), "{m}");
}

#[test]
fn a_table_past_a_joint_limit_is_refused_at_its_sample() {
    // ROBOT(1) turns about its own z (joint 6's axis) at up to 1.8 rad/s,
    // speeding up at 3 rad/s² (within the cell's rotation limits): joint 6
    // passes its limit of 4.6426 rad
    let period = 0.01;
    let mut rows = Vec::new();
    let (mut w_prev, mut angle): (Real, Real) = (0.0, 0.0);
    let mut first_past = None;
    for k in 1..=400 {
        let w = (0.03 * k as Real).min(1.8);
        let turn = 0.5 * (w + w_prev) * period;
        angle += turn;
        if angle > 4.642575810304916 && first_past.is_none() {
            first_past = Some(k);
        }
        rows.push(TrajRow {
            translation: Vec3::zeros(),
            rotation: Vec3::new(0.0, 0.0, turn),
            linear_velocity: Vec3::zeros(),
            angular_velocity: Vec3::new(0.0, 0.0, w),
        });
        w_prev = w;
    }
    rows.last_mut().unwrap().angular_velocity = Vec3::zeros();
    let table = TrajTable {
        name: "spin".into(),
        period,
        rows,
    };
    let src = "PROGRAMME J;\nDEBUT\nDEPLACER ROBOT(1) SUIVANT \"spin.traj\";\nFIN;\n";
    let run = run_src(src, &[("spin.traj", &table.write())]);
    assert!(!run.ok);
    let e = &run.report["errors"][0];
    assert_eq!(e["line"], 3);
    let m = e["message"].as_str().unwrap();
    let k = first_past.unwrap();
    assert!(
        m.starts_with(&format!("sample {k} "))
            && m.contains("joint 6 '")
            && m.contains("of robot 1:")
            && m.contains(" rad outside ["),
        "sample {k} expected: {m}"
    );
    assert!(run.rows.is_empty(), "the robot moved");
}

#[test]
fn a_fichier_variable_names_the_table_and_its_speed_is_checked() {
    let table = arc_table();
    let src = "PROGRAMME F;\nFICHIER ENTREE CHEMIN = \"arc.traj\";\nDEBUT\n\
               DEPLACER ROBOT(1) SUIVANT CHEMIN;\nFIN;\n";
    let run = run_src(src, &[("arc.traj", &table.write())]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(run.segment(1).len(), table.rows.len());
    // a straight line speeding up at 1000 mm/s² up to 600 mm/s: sample 51
    // (510 mm/s) is the first above the cell's 500 mm/s
    let rows = (1..=60)
        .map(|k| {
            let v = 10.0 * k as Real;
            TrajRow {
                translation: Vec3::new(0.5 * (2.0 * v - 10.0) * 0.01, 0.0, 0.0),
                rotation: Vec3::zeros(),
                linear_velocity: Vec3::new(v, 0.0, 0.0),
                angular_velocity: Vec3::zeros(),
            }
        })
        .collect();
    let fast = TrajTable {
        name: "fast".into(),
        period: 0.01,
        rows,
    };
    let run = run_src(src, &[("arc.traj", &fast.write())]);
    assert!(!run.ok);
    let e = &run.report["errors"][0];
    assert_eq!(e["line"], 4);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.contains("cartesian speed of robot 1") || m.contains("cartesian acceleration of robot 1"),
        "{m}"
    );
    assert!(m.starts_with("sample "), "{m}");
}
