//! The executive's tasks on the default cell: SANS ATTENTE lets the program
//! run while its robot's motion task moves the robot; a new DEPLACER waits
//! for the running one; `ARRETER` brings the robot to rest by the free stop
//! along its current direction; `DEPLACER IMMEDIAT` and `FIXER IMMEDIAT
//! VITESSE` change a running motion with continuous velocities; the program's
//! end waits for its motions; and a run is the same every time.

#[path = "support/run.rs"]
mod run;
use run::*;

const PERIOD: f64 = 0.02;

fn motions(r: &Run) -> Vec<(u64, f64, f64, f64, Option<u64>)> {
    motion_rows(r)
}

/// The trace rows' (t, qd1..qdn) for robot 1.
fn speeds(r: &Run) -> Vec<(f64, Vec<f64>)> {
    let (t, qd1) = (r.col("t"), r.col("qd1"));
    let n = limits().len();
    r.rows
        .iter()
        .map(|row| (row[t], row[qd1..qd1 + n].to_vec()))
        .collect()
}

/// No joint's speed changes by more than its acceleration limit allows
/// between two trace rows.
fn assert_accelerations_within_limits(r: &Run) {
    let lim = limits();
    let s = speeds(r);
    for w in s.windows(2) {
        let dt = w[1].0 - w[0].0;
        for (j, l) in lim.iter().enumerate() {
            let dv = (w[1].1[j] - w[0].1[j]).abs();
            assert!(
                dv <= l.1 * dt * (1.0 + 1e-9) + 1e-12,
                "joint {} speed jumps by {dv} over {dt} s at t = {}",
                j + 1,
                w[1].0
            );
        }
    }
}

#[test]
fn sans_attente_lets_the_program_run_while_the_robot_moves() {
    let r = run_src(
        "PROGRAMME SA;\nENTIER N;\nBOOLEEN B;\nDEBUT\nN := 0;\n\
         DEPLACER AXE 1 DE 0.5 SANS ATTENTE;\n\
         B := EN_DEPL(1);\n\
         TANTQUE EN_DEPL(1) FAIRE N := N + 1; FINFAIRE;\n\
         ECRIRE B, \" \", N > 1000, \" \", TEMPS;\n\
         DEPLACER AXE 2 DE 0.3;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m.len(), 2);
    let words: Vec<&str> = r.stdout.split_whitespace().collect();
    assert_eq!(&words[..2], &["VRAI", "VRAI"], "{}", r.stdout);
    // the loop ends once the motion has: within one trajectory period
    let t_loop: f64 = words[2].parse().unwrap();
    assert!(
        t_loop >= m[0].3 && t_loop < m[0].3 + PERIOD,
        "{t_loop} vs {m:?}"
    );
    // the first motion took its planned time; the second started after it
    assert!((m[0].3 - m[0].1 - m[0].2).abs() < 1e-9);
    assert!(m[1].1 >= m[0].3);
}

#[test]
fn a_new_motion_waits_for_the_running_one() {
    let r = run_src(
        "PROGRAMME ENCHAINE;\nDEBUT\n\
         DEPLACER AXE 1 DE 0.4 SANS ATTENTE;\n\
         DEPLACER AXE 1 DE -0.4 SANS ATTENTE;\n\
         FIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m.len(), 2);
    // the second starts at the first's exact end, and the run ends with it
    assert!((m[1].1 - m[0].3).abs() < 1e-12, "{m:?}");
    let duration = r.report["duration_s"].as_f64().unwrap();
    assert!(duration >= m[1].3 - 1e-12, "{duration} {m:?}");
    let q1 = r.col("q1");
    let last = r.rows.last().unwrap();
    assert!(last[q1].abs() < 1e-9, "q1 ends at {}", last[q1]);
}

#[test]
fn the_program_end_waits_for_its_motions() {
    let r = run_src(
        "PROGRAMME FIN_ATTEND;\nDEBUT\nDEPLACER AXE 1 DE 0.5 SANS ATTENTE;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert!((m[0].3 - m[0].1 - m[0].2).abs() < 1e-9, "{m:?}");
    assert!(r.report["duration_s"].as_f64().unwrap() >= m[0].3 - 1e-12);
}

#[test]
fn arreter_stops_the_robot_along_its_direction_at_full_deceleration() {
    let r = run_src(
        "PROGRAMME ARRET;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.5, AXE 2 DE 0.6 SANS ATTENTE;\n\
         TANTQUE TEMPS_DEPL(1) < 0.3 FAIRE FINFAIRE;\n\
         ARRETER ROBOT;\n\
         ECRIRE EN_DEPL(1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout.trim(), "FAUX");
    let m = motions(&r);
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].4, Some(5), "stopped by line 5: {m:?}");
    assert!(m[0].3 < m[0].1 + m[0].2 - 0.1, "it ended early: {m:?}");
    let lim = limits();
    let s = speeds(&r);
    let last = s.last().unwrap();
    assert!(last.1.iter().all(|v| v.abs() < 1e-12), "at rest: {last:?}");
    // the braking law starts from the last sample before ARRETER: the
    // robot was still accelerating, so that is the fastest sample
    let at = (0..s.len())
        .max_by(|&a, &b| s[a].1[0].abs().total_cmp(&s[b].1[0].abs()))
        .unwrap();
    let asked = 0.3 + m[0].1;
    assert!(
        s[at].0 > asked - PERIOD - 1e-9 && s[at].0 <= asked + 1e-9,
        "{}",
        s[at].0
    );
    let v0 = &s[at].1;
    let t_stop = (0..lim.len())
        .map(|j| v0[j].abs() / lim[j].1)
        .fold(0.0, f64::max);
    assert!(t_stop > 0.05, "moving fast enough to test: {v0:?}");
    assert!(
        (m[0].3 - s[at].0 - t_stop).abs() < 1e-9,
        "stop time {} vs max |v|/a {t_stop}",
        m[0].3 - s[at].0
    );
    // every axis slows down evenly: the speeds keep their ratio
    for (_, v) in &s[at..] {
        let k = v[0] / v0[0];
        assert!((v[1] - k * v0[1]).abs() < 1e-9, "{v:?} vs {v0:?}");
    }
    assert_accelerations_within_limits(&r);
}

#[test]
fn deplacer_immediat_replaces_the_motion_with_continuous_speeds() {
    let r = run_src(
        "PROGRAMME IMMED;\nDEBUT\n\
         DEPLACER AXE 1 A 1.2 SANS ATTENTE;\n\
         TANTQUE TEMPS_DEPL(1) < 0.5 FAIRE FINFAIRE;\n\
         DEPLACER IMMEDIAT AXE 1 A -0.3;\n\
         ECRIRE AXE(1, 1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m.len(), 2, "{m:?}");
    assert_eq!(m[0].4, Some(5));
    assert!((m[1].1 - m[0].3).abs() < 1e-12, "continues at once: {m:?}");
    let q: f64 = r.stdout.trim().parse().unwrap();
    assert!((q + 0.3).abs() < 1e-9, "ends at the new goal: {q}");
    // the robot never stopped at the switch
    let s = speeds(&r);
    let switch = s.iter().position(|(t, _)| *t >= m[1].1).unwrap();
    assert!(s[switch].1[0].abs() > 0.1, "{:?}", s[switch]);
    assert_accelerations_within_limits(&r);
}

#[test]
fn fixer_immediat_vitesse_slows_the_running_motion() {
    let src = |change: &str| {
        format!(
            "PROGRAMME LENT;\nDEBUT\n\
             DEPLACER AXE 1 DE 2.5 SANS ATTENTE;\n\
             TANTQUE TEMPS_DEPL(1) < 0.25 FAIRE FINFAIRE;\n\
             {change}\nFIN;\n"
        )
    };
    let fast = run_src(&src("FIXER VITESSE A 0.25;"), &[]);
    let slow = run_src(&src("FIXER IMMEDIAT VITESSE A 0.25;"), &[]);
    assert!(fast.ok && slow.ok, "{} {}", fast.stderr, slow.stderr);
    let (f, s) = (motions(&fast), motions(&slow));
    // FIXER VITESSE is for the next motions; IMMEDIAT changes this one
    assert!((f[0].3 - f[0].1 - f[0].2).abs() < 1e-9);
    assert!(s[0].3 > f[0].3 + 0.5, "{s:?} vs {f:?}");
    // once it has slowed down at a·C², it cruises at most at v·C
    let lim = limits();
    let (v, a) = (lim[0].0, lim[0].1);
    let trace = speeds(&slow);
    let v0 = trace
        .iter()
        .find(|(t, _)| *t >= s[0].1 + 0.25)
        .map(|(_, v)| v[0].abs())
        .unwrap();
    let slowed = s[0].1 + 0.25 + PERIOD + (v0 - 0.25 * v).max(0.0) / (a * 0.25 * 0.25);
    assert!(slowed < s[0].3, "{slowed} {s:?}");
    for (_, q) in trace.iter().filter(|(t, _)| *t > slowed) {
        assert!(q[0].abs() <= 0.25 * v * (1.0 + 1e-9), "{q:?}");
    }
    assert_accelerations_within_limits(&slow);
}

#[test]
fn arreter_on_a_robot_at_rest_does_nothing() {
    let r = run_src(
        "PROGRAMME REPOS;\nDEBUT\nARRETER ROBOT;\nDEPLACER AXE 1 DE 0.1;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(motions(&r)[0].4, None);
}

#[test]
fn the_same_program_gives_the_same_trace() {
    let src = "PROGRAMME DETERMINE;\nENTIER N;\nDEBUT\nN := 0;\n\
               DEPLACER AXE 1 DE 0.7 SANS ATTENTE;\n\
               TANTQUE TEMPS_DEPL(1) < 0.4 FAIRE N := N + 1; FINFAIRE;\n\
               DEPLACER IMMEDIAT AXE 1 DE -0.2, AXE 3 DE 0.2;\n\
               ECRIRE N;\nFIN;\n";
    let a = run_src(src, &[]);
    let b = run_src(src, &[]);
    assert!(a.ok, "{}", a.stderr);
    assert_eq!(a.rows, b.rows);
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn deplacer_immediat_onto_a_cartesian_line_blends_without_stopping() {
    let r = run_src(
        "PROGRAMME IMC;\nTRSF D;\nDEBUT\nD := ROBOT(1);\n\
         DEPLACER ROBOT(1) A D * TRANSLAT(VX, 100.) EN CARTESIEN SANS ATTENTE;\n\
         TANTQUE TEMPS_DEPL(1) < 0.25 FAIRE FINFAIRE;\n\
         DEPLACER IMMEDIAT ROBOT(1) A D * TRANSLAT(VY, 100.) EN CARTESIEN;\n\
         ECRIRE DISTANCE(ROBOT(1), D * TRANSLAT(VY, 100.)) < 0.001;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "VRAI\n");
    let m = motions(&r);
    assert_eq!(m.len(), 2, "{m:?}");
    assert_eq!(m[0].4, Some(7));
    assert_eq!(r.report["motions"][1]["kind"], "cartesien");
    assert!((m[1].1 - m[0].3).abs() < 1e-12);
    // the TCP's velocity over each period, from the trace's poses
    let (t, x, y, z) = (r.col("t"), r.col("x"), r.col("y"), r.col("z"));
    let v: Vec<(f64, [f64; 3])> = r
        .rows
        .windows(2)
        .map(|w| {
            let dt = w[1][t] - w[0][t];
            (
                0.5 * (w[0][t] + w[1][t]),
                [
                    (w[1][x] - w[0][x]) / dt,
                    (w[1][y] - w[0][y]) / dt,
                    (w[1][z] - w[0][z]) / dt,
                ],
            )
        })
        .collect();
    let speed = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    // it does not stop at the switch
    let switch = m[1].1;
    for (tm, vm) in v.iter().filter(|(tm, _)| (tm - switch).abs() < 0.1) {
        assert!(speed(vm) > 20.0, "{} mm/s at {tm}", speed(vm));
    }
    // and no velocity change is sharper than the cartesian acceleration
    let cell = lm::cell::Cell::load(
        &root().join("models/cells/default.toml"),
        &lm::cell::CellOptions::default(),
    )
    .unwrap();
    let a = cell.robots[0].cartesian.acceleration;
    for w in v.windows(2) {
        let dv = [
            w[1].1[0] - w[0].1[0],
            w[1].1[1] - w[0].1[1],
            w[1].1[2] - w[0].1[2],
        ];
        let acc = speed(&dv) / (w[1].0 - w[0].0);
        assert!(acc <= a * (1.0 + 1e-6), "{acc} mm/s² at {}", w[1].0);
    }
    assert_accelerations_within_limits(&r);
}
