//! VIA motions: the chain never stops at its via points, passes them
//! within the neighbourhood radius without reaching them, and no joint
//! velocity changes between two samples by more than its acceleration limit
//! over the period; a corner that would break the cartesian acceleration
//! limit is slowed down instead.

#[path = "support/run.rs"]
mod run;

use lm::math::{Real, Vec3};
use run::*;

/// Joint acceleration limits of the cell's robot.
fn joint_acc(cell: &lm::cell::Cell) -> Vec<Real> {
    cell.robots[0].joint_acceleration.to_vec()
}

/// Checks a VIA run: never below `slowest` mm/s between its first and last
/// 0.3 s, within (0.01, radius) mm of each via, joint speeds continuous.
fn check_via(run: &Run, vias: &[Vec3], acc: &[Real], radius: Real) {
    let rows = run.segment(1);
    let t = run.col("t");
    let (t0, t1) = (run.motion(0, "start_s"), run.motion(0, "end_s"));
    let n = acc.len();
    let mut prev: Option<&Vec<f64>> = None;
    for r in &rows {
        if let Some(p) = prev {
            let dt = r[t] - p[t];
            let (qd0, qd1) = (run.qd(p, n), run.qd(r, n));
            for j in 0..n {
                let dv = (qd1[j] - qd0[j]).abs();
                assert!(
                    dv <= acc[j] * dt * (1.0 + 1e-6) + 1e-12,
                    "joint {} at t {}: Δv {dv} over {dt} s",
                    j + 1,
                    r[t]
                );
            }
            let speed =
                (run.pose(r).translation.vector - run.pose(p).translation.vector).norm() / dt;
            if r[t] > t0 + 0.3 && r[t] < t1 - 0.3 {
                assert!(speed > 10.0, "slow at t {}: {speed} mm/s", r[t]);
            }
        }
        prev = Some(r);
    }
    for v in vias {
        let closest = rows
            .iter()
            .map(|r| (run.pose(r).translation.vector - v).norm())
            .fold(Real::INFINITY, Real::min);
        assert!(
            closest > 0.01 && closest < radius,
            "{closest} mm from {v:?}"
        );
    }
}

#[test]
fn a_cartesian_via_chain_blends_without_stopping() {
    let src = "PROGRAMME V;\nTRSF D;\nDEBUT\nD := ROBOT(1);\nFIXER VITESSE A 0.4;\n\
               DEPLACER ROBOT(1) VIA D * TRANSLAT(VECT(0, 80., 0)) EN CARTESIEN,\n\
               D * TRANSLAT(VECT(80., 80., 0)) EN CARTESIEN\n\
               A D * TRANSLAT(VECT(80., 0, -60.)) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(run.motions()[0]["kind"], "via");
    let d = home_pose();
    let vias = [
        d * lm::math::trsf(0.0, 80.0, 0.0, 0.0, 0.0, 0.0),
        d * lm::math::trsf(80.0, 80.0, 0.0, 0.0, 0.0, 0.0),
    ]
    .map(|p| p.translation.vector);
    check_via(&run, &vias, &joint_acc(&default_cell()), 10.0);
    let goal = d * lm::math::trsf(80.0, 0.0, -60.0, 0.0, 0.0, 0.0);
    let end = run.pose(run.segment(1).last().unwrap());
    assert!((end.translation.vector - goal.translation.vector).norm() < 1e-6);
    // shorter than the three segments one after the other
    let acc = default_cell().robots[0].cartesian.acceleration;
    let line = |a: Real| 2.0 * (a / (acc * 0.16)).sqrt();
    let stops = line(80.0) + line(80.0) + line(100.0);
    assert!(run.motion(0, "planned_s") < stops - 0.2);
}

#[test]
fn a_sharp_corner_is_slowed_down_to_keep_the_cartesian_acceleration() {
    // at C = 1 the two segments' accelerations add up at a 150° turn; the
    // cell's doubled joint accelerations let the arm follow
    let cell_file = root().join("examples/colle_semelle/cell.toml");
    let src = "PROGRAMME C;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
               DEPLACER ROBOT(1) VIA D * TRANSLAT(VECT(0, 100., 0)) EN CARTESIEN\n\
               A D * TRANSLAT(VECT(50., 13.4, 0)) EN CARTESIEN;\nFIN;\n";
    let dir = std::env::temp_dir().join(format!("lm-motion2-corner-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("main.lm"), src).unwrap();
    let run = run_file(
        &dir.join("main.lm"),
        &["--cell", cell_file.to_str().unwrap()],
    );
    assert!(run.ok, "{}", run.stderr);
    let rows = run.segment(1);
    let t = run.col("t");
    // velocities at the middles of the intervals, accelerations between them
    let mut mids: Vec<(Real, Vec3)> = Vec::new();
    let mut prev = (run.motion(0, "start_s"), home_pose().translation.vector);
    for r in &rows {
        let p = run.pose(r).translation.vector;
        mids.push((0.5 * (r[t] + prev.0), (p - prev.1) / (r[t] - prev.0)));
        prev = (r[t], p);
    }
    let top = mids
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).norm() / (w[1].0 - w[0].0))
        .fold(0.0, Real::max);
    let cell = lm::cell::Cell::load(&cell_file, &lm::cell::CellOptions::default()).unwrap();
    let limit = cell.robots[0].cartesian.acceleration;
    assert!(top <= limit * (1.0 + 1e-3), "{top} mm/s² above {limit}");
    // (planned at full speed, the blend goes well past the limit: the
    // executive slowed both segments down until it kept it)
    let d = home_pose();
    let via = (d * lm::math::trsf(0.0, 100.0, 0.0, 0.0, 0.0, 0.0))
        .translation
        .vector;
    check_via(&run, &[via], &joint_acc(&cell), 10.0);
}

#[test]
fn a_free_then_cartesian_chain_blends_in_joint_space_without_stopping() {
    let src = "PROGRAMME M;\nTRSF D;\nDEBUT\nD := ROBOT(1);\nFIXER VITESSE A 0.4;\n\
               DEPLACER ROBOT(1) VIA D * TRANSLAT(VECT(0, 0, -80.)) EN LIBRE\n\
               A D * TRANSLAT(VECT(0, 100., -80.)) EN CARTESIEN;\nFIN;\n";
    let run = run_src(src, &[]);
    assert!(run.ok, "{}", run.stderr);
    let d = home_pose();
    let via = (d * lm::math::trsf(0.0, 0.0, -80.0, 0.0, 0.0, 0.0))
        .translation
        .vector;
    check_via(&run, &[via], &joint_acc(&default_cell()), 10.0);
    let goal = d * lm::math::trsf(0.0, 100.0, -80.0, 0.0, 0.0, 0.0);
    let end = run.pose(run.segment(1).last().unwrap());
    assert!((end.translation.vector - goal.translation.vector).norm() < 1e-6);
    assert!(end.rotation.angle_to(&goal.rotation) < 1e-6);
}
