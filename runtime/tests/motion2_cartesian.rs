//! `DEPLACER … EN CARTESIEN` on the default cell: the tool point stays on
//! the line, turns about one axis the shortest way, stays under the
//! cartesian limits × C, takes the trapezoid time of the longer virtual
//! axis; joint limits and unreachable paths are errors naming the sample,
//! found before the robot moves.

#[path = "support/run.rs"]
mod run;

use lm::math::{trsf, Real, PI};
use run::*;

#[test]
fn a_cartesian_segment_keeps_to_the_line_and_takes_the_longer_axis_time() {
    let src = "PROGRAMME L;\nTRSF D;\nDEBUT\nD := ROBOT(1);\nFIXER VITESSE A 0.4;\n\
               DEPLACER ROBOT(1) A D * TRSF(-40., 60., -80., 0.3, 0, 0) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    let depart = home_pose();
    let goal = depart * trsf(-40.0, 60.0, -80.0, 0.3, 0.0, 0.0);
    let (a, b) = (depart.translation.vector, goal.translation.vector);
    let length = (b - a).norm();
    let u = (b - a) / length;
    let rows = run.segment(1);
    let t = run.col("t");
    let turn = (goal.rotation * depart.rotation.inverse()).scaled_axis();
    let limits = default_cell().robots[0].cartesian;
    let (c, vmax, amax) = (0.4, limits.speed, limits.acceleration);
    // average velocities over each interval are the velocities at their
    // middles (the laws are piecewise constant in acceleration)
    let mut prev = (run.motion(0, "start_s"), a);
    let mut mids: Vec<(Real, lm::math::Vec3)> = Vec::new();
    for r in &rows {
        let pose = run.pose(r);
        let p = pose.translation.vector;
        assert!(
            off_line(&p, &a, &u) <= 1e-6,
            "{} mm off",
            off_line(&p, &a, &u)
        );
        let done = (pose.rotation * depart.rotation.inverse()).scaled_axis();
        if done.norm() > 1e-6 {
            let cos = done.normalize().dot(&turn.normalize());
            assert!((cos - 1.0).abs() < 1e-6, "the rotation axis moves: {cos}");
        }
        mids.push((0.5 * (r[t] + prev.0), (p - prev.1) / (r[t] - prev.0)));
        prev = (r[t], p);
    }
    let top_speed = mids.iter().map(|m| m.1.norm()).fold(0.0, Real::max);
    let top_acc = mids
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).norm() / (w[1].0 - w[0].0))
        .fold(0.0, Real::max);
    assert!(top_speed <= vmax * c * (1.0 + 1e-6), "{top_speed}");
    assert!(top_acc <= amax * c * c * (1.0 + 1e-6), "{top_acc}");
    // the trapezoid time of the longer of the two virtual axes: 107.7 mm
    // along the line, 0.3 rad about the fixed axis
    let trapezoid = |d: Real, v: Real, a: Real| {
        if d >= v * v / a {
            d / v + v / a
        } else {
            2.0 * (d / a).sqrt()
        }
    };
    let along = trapezoid(length, vmax * c, amax * c * c);
    let about = trapezoid(0.3, limits.rot_speed * c, limits.rot_acceleration * c * c);
    let want = along.max(about);
    let planned = run.motion(0, "planned_s");
    assert!((planned - want).abs() < 1e-9, "{planned} vs {want}");
    let last = rows.last().unwrap();
    assert!((last[t] - run.motion(0, "start_s") - want).abs() < 1e-9);
    let end = run.pose(last);
    assert!((end.translation.vector - b).norm() < 1e-6);
    assert!(end.rotation.angle_to(&goal.rotation) < 1e-6);
    assert_eq!(run.motions()[0]["kind"], "cartesien");
}

#[test]
fn a_rotation_of_seven_quarters_turns_a_quarter_back() {
    let src = "PROGRAMME R;\nDEBUT\nFIXER VITESSE A 0.5;\n\
               DEPLACER ROBOT(1) DE ROT(VZ, 7*PI/4) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    let depart = home_pose();
    let goal = depart * trsf(0.0, 0.0, 0.0, 7.0 * PI / 4.0, 0.0, 0.0);
    let rows = run.segment(1);
    let widest = rows
        .iter()
        .map(|r| run.pose(r).rotation.angle_to(&depart.rotation))
        .fold(0.0, Real::max);
    assert!((widest - PI / 4.0).abs() < 1e-6, "{widest}");
    let end = run.pose(rows.last().unwrap());
    assert!(end.rotation.angle_to(&goal.rotation) < 1e-6);
    // joint 6 (about the tool's z) went −π/4
    let q6 = run.col("q6");
    assert!((rows.last().unwrap()[q6] + PI / 4.0).abs() < 1e-6);
}

#[test]
fn joint_limits_and_unreachable_paths_name_the_sample_before_moving() {
    // joint 6 goes to ±3 then would pass its limit of 4.64 rad
    let src = "PROGRAMME J;\nDEBUT\nFIXER VITESSE A 0.5;\n\
               DEPLACER ROBOT(1) DE ROT(VZ, 3.) EN CARTESIEN;\n\
               DEPLACER ROBOT(1) DE ROT(VZ, 2.5) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(!run.ok);
    let e = &run.report["errors"][0];
    assert_eq!(e["line"], 5);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.starts_with("sample ")
            && m.contains("joint 6 '")
            && m.contains("of robot 1:")
            && m.contains(" rad outside ["),
        "{m}"
    );
    // the error sample: the first where |q6| passes 4.6426 on the planned
    // rotation, before any row of the second motion is traced
    assert!(run.segment(2).is_empty());
    assert_eq!(run.segment(1).len(), run.rows.len());
    // at C = 0.5 the rotation axis ramps at ω̇·C² to ω·C, then cruises:
    // the first sample past the limit is the first after |q6| = 4.6426
    let k: usize = m["sample ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let limit: Real = 4.642575810304916;
    let cart = default_cell().robots[0].cartesian;
    let (w, al) = (cart.rot_speed * 0.5, cart.rot_acceleration * 0.25);
    let (t_ramp, d_ramp) = (w / al, w * w / (2.0 * al));
    assert!(2.5 > 2.0 * d_ramp && limit - 3.0 > d_ramp);
    let t_limit = t_ramp + (limit - 3.0 - d_ramp) / w;
    assert_eq!(k, (t_limit / 0.02).ceil() as usize, "{m}");

    // 600 mm further out along the tool axis is out of the arm's reach
    let src = "PROGRAMME U;\nDEBUT\nFIXER VITESSE A 0.5;\n\
               DEPLACER ROBOT(1) DE TRANSLAT(VZ, 600.) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(!run.ok);
    let e = &run.report["errors"][0];
    assert_eq!(e["line"], 4);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.starts_with("sample ") && m.contains("leaves its workspace"),
        "{m}"
    );
    assert!(run.rows.is_empty());

    // an imposed duration shorter than the trapezoid time
    let src = "PROGRAMME D;\nDEBUT\n\
               DEPLACER ROBOT(1) DE TRANSLAT(VZ, -50.) EN CARTESIEN AVEC DUREE = 0.1;\nFIN;\n";
    let run = run_src(src, &[]);
    let m = run.report["errors"][0]["message"].as_str().unwrap();
    // 50 mm at full acceleration is a triangle: 2√(d/a)
    let a = default_cell().robots[0].cartesian.acceleration;
    let shortest = format!("{:.6}", 2.0 * (50.0 / a).sqrt());
    assert!(m.contains("too short") && m.contains(&shortest), "{m}");
}

#[test]
fn a_path_across_the_wrist_singularity_is_refused_at_its_sample() {
    // turning ROBOT(1) about its y axis bends the wrist: one way joint 5
    // goes straight (q5 = 0, joints 4 and 6 aligned) and the arm would have
    // to change configuration; the other way joint 5 reaches its limit
    let src = |angle: &str| {
        format!(
            "PROGRAMME W;\nDEBUT\nFIXER VITESSE A 0.3;\n\
             DEPLACER ROBOT(1) DE ROT(VY, {angle}) EN CARTESIEN;\nFIN;\n"
        )
    };
    let run = run_src(&src("1.2"), &[]);
    assert!(!run.ok);
    let e = &run.report["errors"][0];
    assert_eq!(e["line"], 4);
    let m = e["message"].as_str().unwrap();
    assert!(
        m.starts_with("sample ") && m.contains("at a singularity"),
        "{m}"
    );
    assert!(run.rows.is_empty(), "the robot moved");
    let run = run_src(&src("-1.2"), &[]);
    let m = run.report["errors"][0]["message"].as_str().unwrap();
    assert!(
        m.starts_with("sample ")
            && m.contains("joint 5 '")
            && m.contains("of robot 1:")
            && m.contains(" rad outside ["),
        "{m}"
    );
}
