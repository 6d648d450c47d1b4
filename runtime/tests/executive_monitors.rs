//! Stop conditions (`JUSQUA c`, thesis ch. 1 §6, ch. 2 §3.4): the VM's
//! monitor evaluates c at the trajectory rate (or `AVEC FREQUENCE`) while the
//! motion runs; when c is true the robot brakes at full deceleration from
//! that sample (the free stop) and the statement ends; a condition that never
//! holds lets the motion end normally; a monitor slower than its frequency is
//! a warning with its line.

#[path = "support/run.rs"]
mod run;
use run::*;

fn motions(r: &Run) -> Vec<(u64, f64, f64, f64, Option<u64>)> {
    motion_rows(r)
}

/// (t, q1, qd1) of every trace row.
fn axis1(r: &Run) -> Vec<(f64, f64, f64)> {
    let (t, q, qd) = (r.col("t"), r.col("q1"), r.col("qd1"));
    r.rows.iter().map(|row| (row[t], row[q], row[qd])).collect()
}

#[test]
fn jusqua_brakes_from_the_first_sample_where_the_condition_holds() {
    let r = run_src(
        "PROGRAMME JUSQU;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.5 JUSQUA AXE(1, 1) > 0.3;\n\
         ECRIRE AXE(1, 1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].4, Some(3), "{m:?}");
    let a = limits()[0].1;
    let s = axis1(&r);
    let k = s
        .iter()
        .position(|x| x.1 > 0.3)
        .expect("the condition holds");
    let (tk, qk, vk) = s[k];
    // braking at full deceleration from sample k
    let q_end = qk + vk * vk / (2.0 * a);
    let t_end = tk + vk / a;
    let last = s.last().unwrap();
    assert!((last.1 - q_end).abs() < 1e-9, "{} vs {q_end}", last.1);
    assert!((m[0].3 - t_end).abs() < 1e-9, "{} vs {t_end}", m[0].3);
    assert!(last.2.abs() < 1e-12);
    for w in s[k..].windows(2) {
        assert!(w[1].2 < w[0].2, "slowing down after the condition: {w:?}");
    }
    let printed: f64 = r.stdout.trim().parse().unwrap();
    assert!((printed - q_end).abs() < 1e-4, "{printed}");
}

#[test]
fn a_condition_that_never_holds_lets_the_motion_end() {
    let r = run_src(
        "PROGRAMME JAMAIS;\nDEBUT\n\
         DEPLACER AXE 1 DE 0.5 JUSQUA TEMPS_DEPL(1) > 100.;\n\
         ECRIRE AXE(1, 1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m[0].4, None);
    assert!((m[0].3 - m[0].1 - m[0].2).abs() < 1e-9, "{m:?}");
    assert_eq!(r.stdout.trim(), "0.5");
}

#[test]
fn avec_frequence_sets_the_evaluation_period() {
    let r = run_src(
        "PROGRAMME FREQ;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.5 JUSQUA AXE(1, 1) > 0.3 AVEC FREQUENCE = 10;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    let a = limits()[0].1;
    let s = axis1(&r);
    // the stop began at the first 0.1 s evaluation after the crossing
    let crossing = s.iter().position(|x| x.1 > 0.3).unwrap();
    let k = (crossing..s.len())
        .find(|&k| {
            let n = (s[k].0 - m[0].1) / 0.1;
            (n - n.round()).abs() < 1e-6
        })
        .unwrap();
    let (tk, _, vk) = s[k];
    assert!((m[0].3 - (tk + vk / a)).abs() < 1e-9, "{m:?} {:?}", s[k]);
    assert!(s[crossing].0 < tk || crossing == k);
}

#[test]
fn a_slow_condition_is_a_warning_of_the_watchdog() {
    let r = run_src(
        "PROGRAMME LENT;\n\
         FONCTION LOIN : BOOLEEN;\nENTIER I, N;\nDEBUT\nN := 0;\n\
         POUR I := 1 JUSQUA 20000 FAIRE N := N + 1; FINFAIRE;\n\
         RETOUR AXE(1, 1) > 0.3;\nFIN;\n\
         DEBUT\n\
         DEPLACER AXE 1 DE 1.5 JUSQUA LOIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stderr.contains(":10:1: warning: the stop condition"),
        "{}",
        r.stderr
    );
    let w = r.report["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "one warning per statement: {w:?}");
    assert_eq!(w[0]["line"], 10);
    assert_eq!(motions(&r)[0].4, Some(10));
}

#[test]
fn frequence_without_jusqua_or_quand_is_an_error() {
    let r = run_src(
        "PROGRAMME F;\nDEBUT\nDEPLACER AXE 1 DE 0.2 AVEC FREQUENCE = 10;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    assert!(
        r.stderr.contains(":3:1: error:") && r.stderr.contains("FREQUENCE"),
        "{}",
        r.stderr
    );
}

#[test]
fn path_motions_take_jusqua_sans_attente_and_arreter_too() {
    let r = run_src(
        "PROGRAMME CART;\nDEBUT\nFIXER VITESSE A 0.4;\n\
         DEPLACER ROBOT(1) DE TRANSLAT(VZ, 80.) EN CARTESIEN JUSQUA TEMPS_DEPL(1) > 0.3;\n\
         ECRIRE EN_DEPL(1);\n\
         DEPLACER ROBOT(1) DE TRANSLAT(VX, 50.) EN CARTESIEN SANS ATTENTE;\n\
         ECRIRE EN_DEPL(1);\n\
         TANTQUE TEMPS_DEPL(1) < 0.2 FAIRE FINFAIRE;\n\
         ARRETER ROBOT;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "FAUX\nVRAI\n");
    let m = motions(&r);
    assert_eq!(r.report["motions"][0]["kind"], "cartesien");
    assert_eq!((m[0].4, m[1].4), (Some(4), Some(9)), "{m:?}");
    for k in 0..2 {
        assert!(
            m[k].3 < m[k].1 + m[k].2 - 0.1,
            "motion {k} cut short: {m:?}"
        );
    }
    // at rest at the end, and no joint speed jumps past its acceleration
    let lim = limits();
    let qd = r.col("qd1");
    let t = r.col("t");
    for w in r.rows.windows(2) {
        let dt = w[1][t] - w[0][t];
        for (j, l) in lim.iter().enumerate() {
            let dv = (w[1][qd + j] - w[0][qd + j]).abs();
            assert!(
                dv <= l.1 * dt * (1.0 + 1e-6) + 1e-9,
                "joint {} at {}",
                j + 1,
                w[1][t]
            );
        }
    }
    let last = r.rows.last().unwrap();
    assert!((0..lim.len()).all(|j| last[qd + j].abs() < 1e-9));
}

#[test]
fn a_stopped_cartesian_motion_brakes_on_its_line() {
    let r = run_src(
        "PROGRAMME LIGNE;\nDEBUT\n\
         DEPLACER ROBOT(1) DE TRANSLAT(VECT(1., 1., 0.), 100.) EN CARTESIEN JUSQUA TEMPS_DEPL(1) > 0.2;\n\
         FIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motions(&r);
    assert_eq!(m[0].4, Some(3), "{m:?}");
    assert!(m[0].3 < m[0].1 + m[0].2 - 0.05, "cut short: {m:?}");
    let (x, y, z) = (r.col("x"), r.col("y"), r.col("z"));
    let p = |row: &Vec<f64>| [row[x], row[y], row[z]];
    // the line of the motion: from its first sample towards its last (the
    // relative TRANSLAT is in ROBOT(1)'s own frame)
    let a = p(&r.rows[0]);
    let b = p(r.rows.last().unwrap());
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
    let u = [
        (b[0] - a[0]) / len,
        (b[1] - a[1]) / len,
        (b[2] - a[2]) / len,
    ];
    let mut travelled: f64 = 0.0;
    for row in &r.rows {
        let q = p(row);
        let d = [q[0] - a[0], q[1] - a[1], q[2] - a[2]];
        let along = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
        let off = ((d[0] - along * u[0]).powi(2)
            + (d[1] - along * u[1]).powi(2)
            + (d[2] - along * u[2]).powi(2))
        .sqrt();
        assert!(
            off < 1e-6,
            "{off} mm off the line at t = {}",
            row[r.col("t")]
        );
        assert!(along >= travelled - 1e-9, "it never goes back");
        travelled = along;
    }
    assert!(travelled < 99.0, "stopped before the goal: {travelled}");
    let qd = r.col("qd1");
    let last = r.rows.last().unwrap();
    assert!((0..6).all(|j| last[qd + j].abs() < 1e-9), "at rest");
}
