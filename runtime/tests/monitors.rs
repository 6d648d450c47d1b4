//! Monitors beside a running program (lm.md §8–9, thesis ch. 1 §9, ch. 2
//! §3.4–3.5), against hand-computed timelines: statement-level `lbl: QUAND`
//! with ACTIVER / DESACTIVER and its guard's frozen values, QUAND inside
//! DEPLACER, JUSQUA with SANS ATTENTE, the watchdog of every monitor, two
//! robots, and the same bytes from the same run.

#[path = "support/run.rs"]
mod run;
use run::*;
use std::path::PathBuf;

/// The default cell's trajectory period [s].
const PERIOD: f64 = 0.02;
/// One LM-E word at the default controller_ips [s].
const WORD: f64 = 1.0 / 2.0e6;

fn cell(name: &str) -> PathBuf {
    root().join(name)
}

/// `src` run on the cell `cell_path` (relative to the repository's root).
fn run_on(src: &str, cell_path: &str) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let f = dir.path().join("main.lm");
    std::fs::write(&f, src).unwrap();
    let c = cell(cell_path);
    run_file(&f, &["--cell", c.to_str().unwrap()])
}

/// The printed lines, each split at blanks.
fn lines(r: &Run) -> Vec<Vec<String>> {
    r.stdout
        .lines()
        .map(|l| l.split_whitespace().map(String::from).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("a number: {s}"))
}

#[test]
fn a_quand_on_temps_fires_during_a_blocking_motion_at_the_first_evaluation_after_its_instant() {
    // met at t0 (a few words in): evaluated at t0 + k·20 ms; T0 + 0.1 falls
    // a few words before t0 + 0.1, so it fires at k = 5, and only once
    let r = run_src(
        "PROGRAMME Q;\nREEL T0;\nDEBUT\nT0 := TEMPS;\n\
         A: QUAND TEMPS > T0 + 0.1 => ECRIRE \"feu \", TEMPS;\n\
         DEPLACER AXE 1 DE 1.0;\n\
         ECRIRE \"fin \", TEMPS;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(l.len(), 2, "{}", r.stdout);
    assert_eq!(l[0][0], "feu");
    let fired = num(&l[0][1]);
    assert!(
        fired > 0.1 && fired < 0.1 + 100.0 * WORD,
        "fired at {fired}"
    );
    // the motion went on around it: it ends when its plan says
    let m = motion_rows(&r);
    assert_eq!(m.len(), 1);
    assert!((m[0].3 - m[0].1 - m[0].2).abs() < 1e-9, "{m:?}");
    assert_eq!(l[1][0], "fin");
    assert!((num(&l[1][1]) - m[0].3).abs() < 100.0 * WORD);
    assert!(m[0].3 > 0.5, "the motion outlasts the guard's instant");
}

#[test]
fn a_quand_fires_while_the_next_motion_waits_for_the_running_one() {
    // the second DEPLACER waits ~0.8 s for the first: the QUAND keeps its
    // turns meanwhile
    let r = run_src(
        "PROGRAMME W;\nREEL T0;\nDEBUT\nT0 := TEMPS;\n\
         DEPLACER AXE 1 DE 1.0 SANS ATTENTE;\n\
         A: QUAND TEMPS > T0 + 0.1 => ECRIRE TEMPS;\n\
         DEPLACER AXE 1 DE -1.0;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let fired = num(r.stdout.trim());
    assert!(fired > 0.1 && fired < 0.1 + PERIOD, "fired at {fired}");
    let m = motion_rows(&r);
    assert_eq!(m.len(), 2);
    assert!(m[1].1 >= m[0].3 && m[0].3 > 0.5, "{m:?}");
}

#[test]
fn a_desactiver_d_quand_never_fires_and_activer_gives_it_back() {
    let r = run_src(
        "PROGRAMME D;\nREEL T0;\nDEBUT\nT0 := TEMPS;\n\
         A: QUAND TEMPS > T0 + 0.1 => ECRIRE \"A \", TEMPS;\n\
         B: QUAND TEMPS > T0 + 0.1 => ECRIRE \"B \", TEMPS;\n\
         DESACTIVER A;\nDESACTIVER B;\n\
         DEPLACER AXE 1 DE 0.5;\n\
         ECRIRE \"fin \", TEMPS;\n\
         ACTIVER B;\n\
         DEPLACER AXE 1 DE -0.5;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(l.len(), 2, "{}", r.stdout);
    assert_eq!(l[0][0], "fin");
    let end1 = num(&l[0][1]);
    assert!(end1 > 0.1);
    // B, active again, is evaluated at the next instant of its 20 ms grid
    assert_eq!(l[1][0], "B");
    let b = num(&l[1][1]);
    assert!(
        b >= end1 && b < end1 + PERIOD + 100.0 * WORD,
        "{b} after {end1}"
    );
}

#[test]
fn a_guard_reads_the_values_its_variables_had_when_it_was_met() {
    // N frozen at 5 in A (never true), at 10 in B (true at once); the
    // statement reads N live
    let r = run_src(
        "PROGRAMME G;\nENTIER N;\nDEBUT\nN := 5;\n\
         A: QUAND N > 7 => ECRIRE \"A\";\n\
         N := 10;\n\
         DEPLACER AXE 1 DE 0.3;\n\
         B: QUAND N > 7 => ECRIRE \"B \", N;\n\
         N := 3;\n\
         DEPLACER AXE 1 DE -0.3;\n\
         ECRIRE \"fin\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "B 10\nfin\n");
}

#[test]
fn a_statement_quand_ends_with_its_unit() {
    let r = run_src(
        "PROGRAMME U;\n\
         PROCEDURE P;\nDEBUT\nA: QUAND TEMPS > 0.05 => ECRIRE \"P\";\nFIN;\n\
         DEBUT\nP;\nDEPLACER AXE 1 DE 0.5;\nECRIRE \"fin\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "fin\n");
}

#[test]
fn quand_inside_deplacer_fires_once_while_the_motion_runs() {
    let r = run_src(
        "PROGRAMME M;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.0 QUAND AXE(1, 1) > 0.5 => ECRIRE TEMPS, \" \", AXE(1, 1);\n\
         DEPLACER AXE 1 DE -1.0 QUAND AXE(1, 1) > 5 => ECRIRE \"jamais\";\n\
         ECRIRE \"fin\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(l.len(), 2, "{}", r.stdout);
    assert_eq!(l[1], ["fin"]);
    // evaluated at every trajectory sample: it fires at the first sample
    // past 0.5, after that sample, where the axis is
    let (t, q) = (r.col("t"), r.col("q1"));
    let k = r.rows.iter().position(|row| row[q] > 0.5).unwrap();
    let (tk, qk) = (r.rows[k][t], r.rows[k][q]);
    let (at, q_at) = (num(&l[0][0]), num(&l[0][1]));
    assert!(at >= tk && at < tk + 100.0 * WORD, "{at} vs sample {tk}");
    assert!((q_at - qk).abs() < 1e-4, "{q_at} vs {qk}");
    // the motions ran to their ends
    for m in motion_rows(&r) {
        assert_eq!(m.4, None);
        assert!((m.3 - m.1 - m.2).abs() < 1e-9, "{m:?}");
    }
}

#[test]
fn quand_inside_deplacer_can_stop_its_robot() {
    let r = run_src(
        "PROGRAMME S;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.5 QUAND AXE(1, 1) > 0.3 => ARRETER ROBOT;\n\
         ECRIRE AXE(1, 1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let m = motion_rows(&r);
    assert_eq!(m[0].4, Some(3), "{m:?}");
    let q: f64 = num(r.stdout.trim());
    assert!(q > 0.3 && q < 1.0, "{q}");
}

#[test]
fn jusqua_sans_attente_lets_the_program_print_at_once_and_stops_the_robot_at_its_condition() {
    let r = run_src(
        "PROGRAMME J;\nDEBUT\n\
         DEPLACER AXE 1 DE 1.5 JUSQUA AXE(1, 1) > 0.3 SANS ATTENTE;\n\
         ECRIRE TEMPS, \" \", EN_DEPL(1);\n\
         TANTQUE EN_DEPL(1) FAIRE FINFAIRE;\n\
         ECRIRE TEMPS, \" \", AXE(1, 1);\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(l.len(), 2, "{}", r.stdout);
    // at once: a few words after the start, the robot moving
    assert!(num(&l[0][0]) < 100.0 * WORD, "{}", r.stdout);
    assert_eq!(l[0][1], "VRAI");
    let m = motion_rows(&r);
    assert_eq!(m[0].4, Some(3), "{m:?}");
    // the stop began at the first sample where the condition held: the
    // full deceleration from there
    let a = limits()[0].1;
    let (t, q, qd) = (r.col("t"), r.col("q1"), r.col("qd1"));
    let k = r.rows.iter().position(|row| row[q] > 0.3).unwrap();
    let (tk, qk, vk) = (r.rows[k][t], r.rows[k][q], r.rows[k][qd]);
    let q_end = qk + vk * vk / (2.0 * a);
    let last = r.rows.last().unwrap();
    assert!((last[q] - q_end).abs() < 1e-9, "{} vs {q_end}", last[q]);
    assert!((m[0].3 - (tk + vk / a)).abs() < 1e-9, "{m:?}");
    // the program saw it end
    assert!((num(&l[1][1]) - q_end).abs() < 1e-4);
    assert!(num(&l[1][0]) >= m[0].3);
}

/// Conditions through a function of 40 turns of a loop: ~300 words, 0.15 s
/// at 2000 words/s (the watchdog's cell), 150 µs at the default 2·10⁶.
/// The monitors are on lines 11 (QUAND in DEPLACER), 12 (JUSQUA … SANS
/// ATTENTE) and 14 (a statement QUAND, which ends with the program at the
/// default rate and fires after 1 s at the low one).
fn watchdog_program() -> String {
    "PROGRAMME W;\nREEL T0;\n\
     FONCTION LENT(BOOLEEN B) : BOOLEEN;\nENTIER I, N;\nDEBUT\nN := 0;\n\
     POUR I := 1 JUSQUA 40 FAIRE N := N + 1; FINFAIRE;\nRETOUR B;\nFIN;\n\
     DEBUT\n\
     DEPLACER AXE 1 DE 0.5 QUAND LENT(AXE(1, 1) > 5) => ECRIRE \"jamais\";\n\
     DEPLACER AXE 1 DE -0.5 JUSQUA LENT(AXE(1, 1) > 5) SANS ATTENTE;\n\
     T0 := TEMPS;\n\
     A: QUAND LENT(TEMPS > T0 + 1) => ECRIRE \"A\";\n\
     TANTQUE EN_DEPL(1) FAIRE FINFAIRE;\nFIN;\n"
        .to_string()
}

#[test]
fn the_watchdog_warns_once_per_monitor_at_a_low_controller_ips() {
    let r = run_on(
        &watchdog_program(),
        "runtime/tests/fixtures/cells/slow_controller.toml",
    );
    assert!(r.ok, "{}", r.stderr);
    let w = r.report["warnings"].as_array().unwrap();
    let at: Vec<u64> = w.iter().map(|w| w["line"].as_u64().unwrap()).collect();
    assert_eq!(at, [11, 12, 14], "{w:?}");
    assert!(r
        .stderr
        .contains(":11:1: warning: the QUAND condition is evaluated every"));
    assert!(r
        .stderr
        .contains(":12:1: warning: the stop condition is evaluated every"));
    assert!(r.stderr.contains(":14:1: warning: the QUAND condition"));
    // the statement QUAND, starving the background task, fired
    assert_eq!(r.stdout, "A\n");
}

#[test]
fn the_watchdog_is_silent_at_the_default_controller_ips() {
    let r = run_src(&watchdog_program(), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "");
    assert_eq!(r.report["warnings"].as_array().unwrap().len(), 0);
    assert!(!r.stderr.contains("warning"), "{}", r.stderr);
}

#[test]
fn two_robots_each_with_its_monitors() {
    // robot 2 stops at its own condition (JUSQUA … SANS ATTENTE) while the
    // program waits for robot 1, whose QUAND watches robot 2's axis
    let r = run_on(
        "PROGRAMME DEUX;\nREEL D0;\nDEBUT\n\
         D0 := DISTANCE(ROBOT(1), ROBOT(2));\n\
         DEPLACER AXE 1 DE 1.0 DU ROBOT 2 JUSQUA AXE(1, 2) > 0.3 SANS ATTENTE;\n\
         DEPLACER AXE 1 DE 1.0 QUAND NON EN_DEPL(2) => ECRIRE \"arret \", TEMPS;\n\
         ECRIRE D0, \" \", DISTANCE(ROBOT(1), ROBOT(2)), \" \", AXE(1, 2);\nFIN;\n",
        "models/cells/two_robots.toml",
    );
    assert!(r.ok, "{}", r.stderr);
    let m = r.motions();
    assert_eq!(m.len(), 2);
    assert_eq!(
        (m[0]["robot"].as_u64(), m[0]["stopped_by"].as_u64()),
        (Some(2), Some(5))
    );
    assert_eq!(
        (m[1]["robot"].as_u64(), m[1]["stopped_by"].as_u64()),
        (Some(1), None)
    );
    let l = lines(&r);
    assert_eq!(l.len(), 2, "{}", r.stdout);
    // robot 1's QUAND saw robot 2 at rest at the first sample after its end
    let end2 = m[0]["end_s"].as_f64().unwrap();
    let stopped = num(&l[0][1]);
    assert!(
        stopped >= end2 && stopped < end2 + PERIOD + 100.0 * WORD,
        "{stopped} vs {end2}"
    );
    // both robots turned about their waists, facing each other 1500 mm
    // apart: DISTANCE between their frames is read from both state frames
    let (d0, d1, q2) = (num(&l[1][0]), num(&l[1][1]), num(&l[1][2]));
    let p = |robot: f64| {
        let row = r
            .rows
            .iter()
            .rev()
            .find(|row| row[r.col("robot")] == robot)
            .unwrap();
        r.pose(row).translation.vector
    };
    let d_trace = (p(1.0) - p(2.0)).norm();
    assert!((d1 - d_trace).abs() < 1e-3, "{d1} vs {d_trace}");
    assert!((d0 - d1).abs() > 1.0, "the robots moved: {d0} {d1}");
    assert!(q2 > 0.3 && q2 < 1.0, "{q2}");
}

#[test]
fn the_same_run_with_monitors_gives_the_same_bytes() {
    let src = "PROGRAMME B;\nREEL T0;\nENTIER N;\nDEBUT\nT0 := TEMPS;\nN := 0;\n\
               A: QUAND TEMPS > T0 + 0.15 => N := N + 1;\n\
               DEPLACER AXE 1 DE 1.0 DU ROBOT 2 JUSQUA AXE(1, 2) > 0.4 SANS ATTENTE;\n\
               DEPLACER AXE 1 DE 0.8 QUAND AXE(1, 1) > 0.2 => ECRIRE TEMPS;\n\
               TANTQUE EN_DEPL(2) FAIRE N := N + 0; FINFAIRE;\n\
               ECRIRE N, \" \", TEMPS;\nFIN;\n";
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("main.lm");
    std::fs::write(&f, src).unwrap();
    let c = cell("models/cells/two_robots.toml");
    let once = || run_bytes(&f, &["--cell", c.to_str().unwrap()]);
    let (a, b) = (once(), once());
    assert_eq!(String::from_utf8_lossy(&a.0).lines().count(), 2);
    assert!(a.1.len() > 1000);
    assert!(a == b, "two runs differ");
}

/// The printed `word time` lines as (word, time).
fn stamps(r: &Run) -> Vec<(String, f64)> {
    lines(r)
        .into_iter()
        .map(|l| (l[0].clone(), num(&l[1])))
        .collect()
}

#[test]
fn a_blocking_motion_in_a_quand_statement_leaves_the_processor_to_the_other_tasks() {
    // A fires at 0.06 s and moves robot 1 for ~0.5 s: meanwhile the QUAND
    // B fires on time and the background task runs its loop
    let r = run_src(
        "PROGRAMME W;\nREEL T0;\nDEBUT\nT0 := TEMPS;\n\
         A: QUAND TEMPS > T0 + 0.05 => DEBUT DEPLACER AXE 1 DE 0.5; ECRIRE \"a \", TEMPS; FIN;\n\
         B: QUAND TEMPS > T0 + 0.1 => ECRIRE \"b \", TEMPS;\n\
         TANTQUE TEMPS < T0 + 0.3 FAIRE FINFAIRE;\nECRIRE \"bg \", TEMPS;\n\
         PAUSE NON EN_DEPL(1) ET TEMPS > T0 + 0.4 -> ECRIRE \"fin \", TEMPS; FINPAUSE;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let s = stamps(&r);
    let words: Vec<&str> = s.iter().map(|(w, _)| w.as_str()).collect();
    assert_eq!(words, ["b", "bg", "a", "fin"], "{}", r.stdout);
    assert!(s[0].1 > 0.1 && s[0].1 < 0.12 + 1e-3, "{}", r.stdout);
    assert!(s[1].1 > 0.3 && s[1].1 < 0.3 + 1e-3, "{}", r.stdout);
    // A's statement went on when its motion ended
    let m = motion_rows(&r);
    assert_eq!(m.len(), 1);
    assert!((s[2].1 - m[0].3).abs() < 1e-3, "{} {m:?}", r.stdout);
    assert!(m[0].1 > 0.06 - 1e-3 && m[0].1 < 0.06 + 1e-3, "{m:?}");
}

#[test]
fn a_pause_in_a_quand_statement_waits_a_period_a_round() {
    // the PAUSE of A's statement looks at its guard every 20 ms and lets
    // the background task run in between
    let r = run_src(
        "PROGRAMME W;\nREEL T0;\nDEBUT\nT0 := TEMPS;\n\
         A: QUAND TEMPS > T0 + 0.05 => PAUSE TEMPS > T0 + 0.2 -> ECRIRE \"p \", TEMPS; FINPAUSE;\n\
         TANTQUE TEMPS < T0 + 0.1 FAIRE FINFAIRE;\nECRIRE \"bg \", TEMPS;\n\
         TANTQUE TEMPS < T0 + 0.3 FAIRE FINFAIRE;\nECRIRE \"fin \", TEMPS;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let s = stamps(&r);
    let words: Vec<&str> = s.iter().map(|(w, _)| w.as_str()).collect();
    assert_eq!(words, ["bg", "p", "fin"], "{}", r.stdout);
    assert!(s[0].1 < 0.1 + 1e-3, "{}", r.stdout);
    assert!(
        s[1].1 > 0.2 && s[1].1 <= 0.2 + PERIOD + 1e-3,
        "{}",
        r.stdout
    );
}

#[test]
fn a_jusqua_inside_a_quand_statement_stops_its_motion() {
    let r = run_src(
        "PROGRAMME N;\nDEBUT\n\
         A: QUAND TEMPS > 0.01 => DEBUT DEPLACER AXE 1 DE 0.4 JUSQUA AXE(1, 1) > 0.1; ECRIRE \"a \", AXE(1, 1); FIN;\n\
         PAUSE TEMPS > 1 -> ECRIRE \"fin \", TEMPS; FINPAUSE;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let s = stamps(&r);
    assert_eq!(s.len(), 2, "{}", r.stdout);
    assert_eq!(s[0].0, "a");
    // stopped past 0.1 rad, well short of 0.4
    assert!(s[0].1 > 0.1 && s[0].1 < 0.3, "{}", r.stdout);
    let m = motion_rows(&r);
    assert_eq!(m[0].4, Some(3), "{m:?}");
}

#[test]
fn a_monitor_in_a_procedure_called_from_a_quand_statement_is_refused_at_its_line() {
    let r = run_src(
        "PROGRAMME N;\n\
         PROCEDURE P;\nDEBUT\nDEPLACER AXE 1 DE 0.2 JUSQUA AXE(1, 1) > 0.1;\nFIN;\n\
         DEBUT\n\
         A: QUAND TEMPS > 0.01 => P;\n\
         DEPLACER AXE 1 DE 0.5;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    assert!(
        r.stderr.contains("main.lm:4:")
            && r.stderr.contains(
                "a JUSQUA or QUAND in a condition, or in a procedure called from a QUAND's statement is not implemented yet"
            ),
        "{}",
        r.stderr
    );
}

#[test]
fn retour_and_jumps_across_a_quand_statement_are_compile_errors() {
    let r = run_src(
        "PROGRAMME N;\n\
         PROCEDURE P;\nDEBUT\nA: QUAND TEMPS > 0.01 => RETOUR;\nFIN;\n\
         DEBUT\n\
         B: QUAND TEMPS > 0.01 => DEBUT ALLERA FIN1; L: ECRIRE \"x\"; ALLERA L; FIN;\n\
         ALLERA L;\n\
         FIN1: P;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    let e = &r.stderr;
    assert!(
        e.contains("main.lm:4:26: error: RETOUR inside the statement of a QUAND"),
        "{e}"
    );
    assert!(
        e.contains("main.lm:7:39: error: ALLERA FIN1 leaves the statement of a QUAND"),
        "{e}"
    );
    assert!(
        e.contains("main.lm:8:8: error: ALLERA L enters the statement of a QUAND"),
        "{e}"
    );
    assert!(e.contains("help: "), "{e}");
    // ALLERA L inside B's own statement is fine: three errors in all
    assert_eq!(e.matches(": error:").count(), 3, "{e}");
}
