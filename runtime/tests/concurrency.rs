//! CODEBUT … COFIN blocks as background tasks, ENVOYER / RECEVOIR and their
//! SIGNAL rendez-vous, deadlocks and --max-time (lm.md §8–9, thesis ch. 1
//! §9 b), against hand-computed timelines: the word counts of `lm dis` at
//! the default cell's 2·10⁶ words per second and quantum of 100 words.

#[path = "support/run.rs"]
mod run;
use run::*;

/// One LM-E word at the default controller_ips [s].
const WORD: f64 = 1.0 / 2.0e6;

fn lines(r: &Run) -> Vec<String> {
    r.stdout.lines().map(String::from).collect()
}

fn first_line(r: &Run) -> &str {
    r.stderr.lines().next().unwrap_or("")
}

#[test]
fn envoyer_values_arrive_first_in_first_out_with_their_types() {
    // P queues 3, 1, 2, 2.5 and 7 for Q before Q runs (P's whole block is
    // under one quantum); Q takes them oldest first; the ENTIER 7 received
    // by a REEL is 7.
    let r = run_src(
        "PROGRAMME F;\nENTIER X, K;\nREEL R;\nDEBUT\n\
         CODEBUT\n\
           P: DEBUT ENVOYER 3 A Q; ENVOYER 1 A Q; ENVOYER 2 A Q; ENVOYER 2.5 A Q; ENVOYER 7 A Q; ECRIRE \"P done\"; FIN;\n\
           Q: DEBUT\n\
                POUR K := 1 JUSQUA 3 FAIRE RECEVOIR X DE P; ECRIRE X; FINFAIRE;\n\
                RECEVOIR R DE P; ECRIRE R;\n\
                RECEVOIR R DE P; ECRIRE R;\n\
              FIN;\n\
         COFIN;\nECRIRE \"end\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["P done", "3", "1", "2", "2.5", "7.", "end"]);
}

#[test]
fn recevoir_waits_while_its_queue_is_empty_and_the_sender_runs_meanwhile() {
    // Q starts by waiting; P's each ENVOYER is taken at Q's next turn
    let r = run_src(
        "PROGRAMME W;\nENTIER I, J, X;\nDEBUT\n\
         CODEBUT\n\
           Q: POUR J := 1 JUSQUA 3 FAIRE RECEVOIR X DE P; ECRIRE \"Q \", X; FINFAIRE;\n\
           P: POUR I := 1 JUSQUA 3 FAIRE ECRIRE \"P \", I; ENVOYER 10*I A Q; FINFAIRE;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    // P's three rounds fit in one quantum: Q then takes the three values
    assert_eq!(lines(&r), ["P 1", "P 2", "P 3", "Q 10", "Q 20", "Q 30"]);
}

#[test]
fn a_signal_is_a_rendez_vous_the_sender_goes_on_only_once_it_is_taken() {
    // Q computes for several quanta before it takes the SIGNAL: P, parked
    // at its ENVOYER SIGNAL, gets no turn meanwhile (no "P goes on" before
    // "Q took"), and goes on after Q's turn ends.
    let r = run_src(
        "PROGRAMME S;\nENTIER K, S;\nDEBUT\nS := 0;\n\
         CODEBUT\n\
           P: DEBUT ECRIRE \"P sends \", TEMPS; ENVOYER SIGNAL A Q; ECRIRE \"P goes on \", TEMPS; FIN;\n\
           Q: DEBUT\n\
                POUR K := 1 JUSQUA 100 FAIRE S := S + K; FINFAIRE;\n\
                ECRIRE \"Q takes \", TEMPS;\n\
                RECEVOIR SIGNAL DE P;\n\
                ECRIRE \"Q took \", TEMPS;\n\
              FIN;\n\
         COFIN;\nECRIRE \"end \", S;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    let words: Vec<Vec<&str>> = l.iter().map(|x| x.split(' ').collect()).collect();
    let heads: Vec<String> = words.iter().map(|w| w[..w.len() - 1].join(" ")).collect();
    assert_eq!(
        heads,
        ["P sends", "Q takes", "Q took", "P goes on", "end"],
        "{l:?}"
    );
    let t = |k: usize| words[k].last().unwrap().parse::<f64>().unwrap();
    // Q's loop is 100 rounds of 10+ words: more than one quantum
    assert!(t(1) - t(0) > 1000.0 * WORD, "{l:?}");
    assert!(t(3) > t(2), "{l:?}");
    assert_eq!(words[4][1], "5050");
}

#[test]
fn a_signal_rendez_vous_against_its_hand_computed_timeline() {
    // `lm dis`: BR over the blocks and CODEBUT are words 1–2; each block is
    // WR.S, TEMPS, PUSHK, MUL.R, WR.R, WREND (6 words, TEMPS read at its
    // own, the 2nd), then the ENVOYER / RECEVOIR (1), the same 6 again and
    // STOPTEST (1). A TEMPS*2·10⁶ prints the word count.
    let block_p = "P: DEBUT ECRIRE \"P \", TEMPS*2000000.; ENVOYER SIGNAL A Q; ECRIRE \"P \", TEMPS*2000000.; FIN;\n";
    let block_q = "Q: DEBUT ECRIRE \"Q \", TEMPS*2000000.; RECEVOIR SIGNAL DE P; ECRIRE \"Q \", TEMPS*2000000.; FIN;\n";
    let src = |first: &str, second: &str| {
        format!(
            "PROGRAMME S;\nDEBUT\nCODEBUT\n{first}{second}COFIN;\nECRIRE \"end \", TEMPS*2000000.;\nFIN;\n"
        )
    };
    // the sender first: P reads TEMPS at 4, sends at 9 and parks; Q reads
    // at 11, takes the SIGNAL at 16, reads at 18, ends at 23; only then
    // P's next statement: TEMPS at 25, its end at 30; the program at 32
    let r = run_src(&src(block_p, block_q), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["P 4.", "Q 11.", "Q 18.", "P 25.", "end 32."]);
    // the receiver first: Q reads at 4 and its RECEVOIR at 9 finds nothing
    // (parked, the word given back: it runs again); P reads at 10, sends
    // at 15 and parks although Q waits; Q's RECEVOIR again at 16 takes it,
    // Q reads at 18 and ends at 23; P goes on: 25; the program: 32
    let r = run_src(&src(block_q, block_p), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["Q 4.", "P 10.", "Q 18.", "P 25.", "end 32."]);
}

#[test]
fn two_blocks_share_the_processor_by_quanta_of_100_words() {
    // The listing (`lm dis`): the main task's BR over the blocks and the
    // CODEBUT are 2 words; each block's POUR set-up is 6 words, its body
    // up to TEMPS 5 words (WR.S, LDG.I, WR.I, WR.S, TEMPS), the rest of the
    // body 4 words and the loop's step-test-jump (FORNEXT) 10 words: 19 words
    // a round. P's turn starts at word 2 with its quantum ending at 102:
    // TEMPS of round k is read at word 2 + 6 + 5 + 19(k-1) - 1 = 18 + 19(k-1)
    // (the word before TEMPS's own), so P prints 18, 37, 56, 75, 94; the
    // FORNEXT after round 5 ends at 2 + 6 + 5·19 + 10 = 113 > 102: P gives
    // the processor up there, the 10 words of that jump given back (it runs
    // again at P's next turn), at word 98. Q's turn: 98 + 16 = 114, then
    // 133 … 190, and gives up at 194; P again: 194 + 10 (FORNEXT) + 5 = 209.
    let r = run_src(
        "PROGRAMME I;\nENTIER I, J;\nDEBUT\n\
         CODEBUT\n\
           P: POUR I := 1 JUSQUA 7 FAIRE\n\
                ECRIRE \"P \", I, \" \", TEMPS*2000000.;\n\
              FINFAIRE;\n\
           Q: POUR J := 1 JUSQUA 7 FAIRE\n\
                ECRIRE \"Q \", J, \" \", TEMPS*2000000.;\n\
              FINFAIRE;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(
        l[..12],
        [
            "P 1 18.", "P 2 37.", "P 3 56.", "P 4 75.", "P 5 94.", //
            "Q 1 114.", "Q 2 133.", "Q 3 152.", "Q 4 171.", "Q 5 190.", //
            "P 6 209.", "P 7 228.",
        ]
    );
    // P's last round ended its block (the loop's exit, STOPTEST) within its
    // turn: Q's sixth round follows at once, Q's clock going on from P's end
    assert_eq!(l.len(), 14, "{l:?}");
    assert!(
        l[12].starts_with("Q 6 ") && l[13].starts_with("Q 7 "),
        "{l:?}"
    );
}

#[test]
fn a_nested_codebut_runs_its_blocks_after_its_block_and_its_names_reach_outwards() {
    // A's inner blocks A1 and A2 come after A in the round-robin; A2 sends
    // to B, a block of the outer CODEBUT (the sender is then A, the outer
    // block it is in)
    let r = run_src(
        "PROGRAMME N;\nENTIER X;\nDEBUT\n\
         CODEBUT\n\
           A: CODEBUT\n\
                A1: ECRIRE \"A1\";\n\
                A2: DEBUT ECRIRE \"A2\"; ENVOYER 42 A B; FIN;\n\
              COFIN;\n\
           B: DEBUT RECEVOIR X DE A; ECRIRE \"B \", X; FIN;\n\
         COFIN;\nECRIRE \"end\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["A1", "A2", "B 42", "end"]);
}

#[test]
fn a_deadlock_ends_the_run_at_once_naming_both_waiting_lines() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("dead.lm");
    std::fs::write(
        &f,
        "PROGRAMME D;\nENTIER X, Y;\nDEBUT\n\
         CODEBUT\n\
           P: DEBUT\n\
                RECEVOIR X DE Q;\n\
                ENVOYER 1 A Q;\n\
              FIN;\n\
           Q: DEBUT\n\
                ECRIRE \"Q waits\";\n\
                RECEVOIR Y DE P;\n\
                ENVOYER 2 A P;\n\
              FIN;\n\
         COFIN;\nFIN;\n",
    )
    .unwrap();
    let r = run_file(&f, &[]);
    assert!(!r.ok);
    assert_eq!(r.stdout, "Q waits\n");
    let first = first_line(&r);
    assert!(
        first.contains("dead.lm:6:1: error: deadlock: every task waits for another"),
        "{first}"
    );
    assert!(
        first.contains("dead.lm:6:1: RECEVOIR waits for a message from Q")
            && first.contains("dead.lm:11:1: RECEVOIR waits for a message from P"),
        "{first}"
    );
    // at once: a few words of executive time, not --max-time's hour
    let t = r.report["duration_s"].as_f64().unwrap();
    assert!(t < 1000.0 * WORD, "{t}");
    assert_eq!(r.report["status"], "error");
    // the report: one error per waiting line, each with its block
    let errors: Vec<(u64, u64, &str, &str)> = r.report["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["line"].as_u64().unwrap(),
                e["column"].as_u64().unwrap(),
                e["task"].as_str().unwrap(),
                e["message"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        errors,
        [
            (6, 1, "P", "deadlock: RECEVOIR waits for a message from Q"),
            (11, 1, "Q", "deadlock: RECEVOIR waits for a message from P"),
        ]
    );
}

#[test]
fn a_deadlock_is_typed_data_until_it_is_rendered() {
    // the library's error: each waiting block, its position and what it
    // waits for (a message from a sender, its SIGNAL taken by a receiver)
    use lm::vm::{ErrorKind, TaskWait, WaitFor};
    let src = "PROGRAMME D;\nENTIER X;\nDEBUT\n\
               CODEBUT\n\
               A: RECEVOIR X DE B;\n\
               B: ENVOYER SIGNAL A C;\n\
               C: RECEVOIR SIGNAL DE A;\n\
               COFIN;\nFIN;\n";
    let c = lm::frontend::compile_sources(
        &[("d.lm".to_string(), src.to_string())],
        lm::frontend::Depth::Check,
        &lm::check::CheckOptions::default(),
        &mut lm::frontend::FsLoader,
    );
    let objs = lm::codegen::compile_all(c.checked().unwrap(), &c.sources, &c.root_files()).unwrap();
    let x = lm::link::link(&objs, &[]).unwrap();
    let p = lm::vm::Program::load(&x).unwrap();
    let mut out = Vec::new();
    let config = lm::vm::RunConfig::default();
    let e = lm::vm::run(&p, &config, &mut std::io::empty(), &mut out).unwrap_err();
    let ErrorKind::Deadlock { waits } = &e.kind else {
        panic!("{e}");
    };
    let w = |task: &str, line, col, what| TaskWait {
        task: task.to_string(),
        file: "d.lm".to_string(),
        line,
        col,
        what,
    };
    let s = |x: &str| x.to_string();
    assert_eq!(
        *waits,
        [
            w("A", 5, 1, WaitFor::Message { from: s("B") }),
            w("B", 6, 1, WaitFor::SignalTaken { to: s("C") }),
            w("C", 7, 1, WaitFor::Message { from: s("A") }),
        ]
    );
    // rendered where errors are: the first line names each waiting line
    assert_eq!(
        e.to_string(),
        "d.lm:5:1: error: deadlock: every task waits for another: \
         d.lm:5:1: RECEVOIR waits for a message from B; \
         d.lm:6:1: ENVOYER SIGNAL waits for C to take it; \
         d.lm:7:1: RECEVOIR waits for a message from A"
    );
}

#[test]
fn a_deadlock_waits_for_the_robots_first() {
    // P's motion runs on (SANS ATTENTE) while both blocks wait: the
    // deadlock is found once the robot is at rest, not before
    let r = run_src(
        "PROGRAMME M;\nENTIER X, Y;\nDEBUT\n\
         CODEBUT\n\
           P: DEBUT DEPLACER AXE 1 DE 0.5 SANS ATTENTE; RECEVOIR X DE Q; FIN;\n\
           Q: RECEVOIR SIGNAL DE P;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    let first = first_line(&r);
    assert!(first.contains("deadlock"), "{first}");
    assert!(
        first.contains("main.lm:5:46: RECEVOIR waits for a message from Q")
            && first.contains("main.lm:6:1: RECEVOIR waits for a message from P"),
        "{first}"
    );
    let end = r.motions()[0]["end_s"].as_f64().unwrap();
    let t = r.report["duration_s"].as_f64().unwrap();
    assert!(
        t >= end && t < end + 0.05,
        "deadlock at {t}, motion ends at {end}"
    );
}

#[test]
fn an_endless_loop_in_a_block_is_ended_by_max_time_at_its_line() {
    let r = {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("main.lm");
        std::fs::write(
            &f,
            "PROGRAMME L;\nENTIER X, Y;\nDEBUT\nX := 0; Y := 0;\n\
             CODEBUT\n\
               P: TANTQUE VRAI FAIRE X := X + 1; FINFAIRE;\n\
               Q: TANTQUE Y < 10 FAIRE Y := Y + 1; FINFAIRE;\n\
             COFIN;\nFIN;\n",
        )
        .unwrap();
        run_file(&f, &["--max-time", "0.01"])
    };
    assert!(!r.ok);
    let first = first_line(&r);
    assert!(
        first.contains("main.lm:6:23: error: the run exceeded")
            && first.contains("error: the run exceeded --max-time 0.01 s"),
        "{first}"
    );
}

#[test]
fn message_errors_the_compiler_cannot_see_are_runtime_errors_at_their_statement() {
    let cases = [
        // a SIGNAL received by a variable (the queue's types are mixed:
        // a queue of one type is judged by `lm check`, check/messages.lm)
        (
            "P: DEBUT ENVOYER SIGNAL A Q; ENVOYER 1 A Q; FIN;\nQ: RECEVOIR X DE P;\n",
            "main.lm:6:1: error: RECEVOIR ENTIER DE P: P sent SIGNAL",
        ),
        // a VECTEUR received by an ENTIER
        (
            "P: DEBUT ENVOYER VX A Q; ENVOYER 1 A Q; FIN;\nQ: RECEVOIR X DE P;\n",
            "main.lm:6:1: error: RECEVOIR ENTIER DE P: P sent a VECTEUR",
        ),
        // from a block that has ended without sending
        (
            "P: X := 1;\nQ: DEBUT Y := 0; TANTQUE Y < 100 FAIRE Y := Y + 1; FINFAIRE; RECEVOIR X DE P; FIN;\n",
            "main.lm:6:62: error: RECEVOIR from block P, which has ended and sent nothing more",
        ),
        // to a block that has ended
        (
            "P: DEBUT Y := 0; TANTQUE Y < 100 FAIRE Y := Y + 1; FINFAIRE; ENVOYER 1 A Q; FIN;\nQ: X := 1;\n",
            "main.lm:5:62: error: ENVOYER to block Q, which has ended",
        ),
    ];
    // ENVOYER in the program's task, to a block of a CODEBUT not running
    let r = run_src(
        "PROGRAMME E;\nENTIER X;\nDEBUT\nENVOYER 1 A P;\nCODEBUT\nP: X := 1;\nCOFIN;\nFIN;\n",
        &[],
    );
    assert!(
        first_line(&r).contains(
            "main.lm:4:1: error: ENVOYER names P, which is no running CODEBUT block around this statement"
        ),
        "{}",
        r.stderr
    );
    // RETOUR at a block's own level
    let r = run_src(
        "PROGRAMME E;\nENTIER X;\nPROCEDURE Q;\nDEBUT\nCODEBUT\nA: RETOUR;\nB: X := 1;\nCOFIN;\nFIN;\nDEBUT\nQ;\nFIN;\n",
        &[],
    );
    assert!(
        first_line(&r)
            .contains("main.lm:6:1: error: RETOUR from a CODEBUT block is not implemented yet"),
        "{}",
        r.stderr
    );
    for (blocks, want) in cases {
        let src = format!("PROGRAMME E;\nENTIER X, Y;\nDEBUT\nCODEBUT\n{blocks}COFIN;\nFIN;\n");
        let r = run_src(&src, &[]);
        assert!(!r.ok, "{src}");
        assert!(first_line(&r).contains(want), "{src}\n{}", r.stderr);
    }
}

#[test]
fn the_same_codebut_run_gives_the_same_bytes() {
    let main = root().join("examples/deux_robots_codebut/main.lm");
    let cell = root().join("examples/deux_robots_codebut/cell.toml");
    let once = || run_bytes(&main, &["--cell", cell.to_str().unwrap()]);
    let (a, b) = (once(), once());
    assert!(a == b, "two runs differ");
    assert!(!a.1.is_empty());
}

#[test]
fn two_blocks_move_two_robots_at_once() {
    // examples/deux_robots_codebut: robot 1 goes back to its rest pose
    // while robot 2 goes to BUT; both end at rest where they started
    let main = root().join("examples/deux_robots_codebut/main.lm");
    let cell = root().join("examples/deux_robots_codebut/cell.toml");
    let r = run_file(&main, &["--cell", cell.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let (rc, tc) = (r.col("robot"), r.col("t"));
    let moving = |row: &Vec<f64>| r.qd(row, 6).iter().any(|v| v.abs() > 1e-9);
    let times = |robot: f64| -> Vec<i64> {
        r.rows
            .iter()
            .filter(|row| row[rc] == robot && moving(row))
            .map(|row| (row[tc] * 1e4).round() as i64)
            .collect()
    };
    let (one, two) = (times(1.0), times(2.0));
    let both = one.iter().filter(|t| two.contains(t)).count();
    assert!(
        both > 10,
        "the robots' motions do not overlap ({both} samples)"
    );
    // each robot's last row is its rest pose
    for (robot, x, y) in [(1.0, 696.300826, -150.05), (2.0, 503.699174, 150.05)] {
        let last = r.rows.iter().rev().find(|row| row[rc] == robot).unwrap();
        let p = r.pose(last);
        assert!(
            (p.translation.x - x).abs() < 1e-3 && (p.translation.y - y).abs() < 1e-3,
            "robot {robot} ends at {p:?}"
        );
    }
    // 20 rounds of three motions each
    assert_eq!(r.report["robots"][0]["moves"], 60);
    assert_eq!(r.report["robots"][1]["moves"], 60);
}

#[test]
fn a_pause_that_nothing_can_change_is_part_of_a_deadlock() {
    // P's guard reads X, which only Q could write, and Q waits for P
    let r = run_src(
        "PROGRAMME Z;\nENTIER X, Y;\nDEBUT\nX := 0;\n\
         CODEBUT\n\
         P: PAUSE X = 1 -> ECRIRE \"P sees X\"; FINPAUSE;\n\
         Q: DEBUT RECEVOIR Y DE P; X := 1; FIN;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(!r.ok);
    let first = first_line(&r);
    assert!(
        first.contains("main.lm:6:1: PAUSE waits for a guard that nothing can change")
            && first.contains("main.lm:7:10: RECEVOIR waits for a message from P"),
        "{first}"
    );
    assert!(r.report["duration_s"].as_f64().unwrap() < 1000.0 * WORD);
}

#[test]
fn a_pause_in_a_block_gives_its_rounds_to_the_other_blocks_until_a_guard_holds() {
    // Q computes for several quanta, then sets X: P's PAUSE sees it
    let r = run_src(
        "PROGRAMME Z;\nENTIER X, K, S;\nDEBUT\nX := 0; S := 0;\n\
         CODEBUT\n\
         P: PAUSE X = 1 -> ECRIRE \"P sees X, S = \", S; FINPAUSE;\n\
         Q: DEBUT POUR K := 1 JUSQUA 100 FAIRE S := S + K; FINFAIRE; X := 1; FIN;\n\
         COFIN;\nECRIRE \"end\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["P sees X, S = 5050", "end"]);
}

#[test]
fn a_pause_on_the_clock_is_no_deadlock() {
    // TEMPS changes by itself: P waits for it while Q waits for P
    let r = run_src(
        "PROGRAMME C;\nENTIER Y;\nDEBUT\n\
         CODEBUT\n\
         P: PAUSE TEMPS > 0.001 -> ENVOYER 5 A Q; FINPAUSE;\n\
         Q: DEBUT RECEVOIR Y DE P; ECRIRE Y, \" \", TEMPS > 0.001; FIN;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["5 VRAI"]);
}

#[test]
fn blocks_calling_procedures_keep_their_locals_while_their_frames_interleave() {
    // P's call of W is entered first (its locals below Q's); Q's ends first
    // (fewer rounds), then P's: each frame is freed without the other's
    // locals lost. Several quanta each, so the frames live side by side.
    let r = run_src(
        "PROGRAMME F;\n\
         PROCEDURE W(ENTIER N);\nENTIER K, S;\nREEL R;\nDEBUT\n\
         S := 0; R := 0.;\n\
         POUR K := 1 JUSQUA N FAIRE S := S + K; R := R + 1.; FINFAIRE;\n\
         ECRIRE N, \" \", S, \" \", R;\nFIN;\n\
         DEBUT\n\
         CODEBUT\n\
         P: DEBUT W(60); W(5); FIN;\n\
         Q: W(20);\n\
         COFIN;\nECRIRE \"end\";\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["20 210 20.", "60 1830 60.", "5 15 5.", "end"]);
}

#[test]
fn a_quand_of_a_block_speaks_for_its_block_while_the_block_waits_for_its_robot() {
    // P's QUAND (evaluated at once, then every 20 ms) fires at 20 ms while
    // P waits for its motion: its ENVOYER is P's, and wakes Q
    let r = run_src(
        "PROGRAMME M;\nENTIER X;\nDEBUT\n\
         CODEBUT\n\
         P: DEBUT A: QUAND TEMPS > 0.001 => ENVOYER 7 A Q; DEPLACER AXE 1 DE 0.2; FIN;\n\
         Q: DEBUT RECEVOIR X DE P; ECRIRE \"Q got \", X, \" at \", TEMPS; FIN;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    assert_eq!(l.len(), 1);
    assert!(l[0].starts_with("Q got 7 at "), "{l:?}");
    let t: f64 = l[0].rsplit(' ').next().unwrap().parse().unwrap();
    assert!(t > 0.02 && t < 0.02 + 100.0 * WORD, "{t}");
}

#[test]
fn blocks_share_a_robot_its_next_motion_waiting_as_usual_and_its_tool_acting_meanwhile() {
    // A starts robot 1's motion (SANS ATTENTE) and closes the gripper
    // during it; B's motion of the same robot waits (parked) for A's to end
    let r = run_src(
        "PROGRAMME B;\nDEBUT\nCODEBUT\n\
         A: DEBUT DEPLACER AXE 1 DE 0.5 SANS ATTENTE; FERMER PINCE; ECRIRE \"A closed\"; FIN;\n\
         B: DEBUT DEPLACER AXE 1 DE -0.5; ECRIRE \"B moved\"; FIN;\n\
         COFIN;\nFIN;\n",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(lines(&r), ["A closed", "B moved"]);
    let m = r.motions();
    let f = |k: usize, key: &str| m[k][key].as_f64().unwrap();
    assert_eq!(m.len(), 3);
    assert_eq!(m[0]["kind"], "axes");
    assert_eq!(m[1]["kind"], "outil");
    // the tool acts while the robot moves
    assert!(f(1, "start_s") < f(0, "end_s"));
    // B's motion starts where A's ends (within one word)
    assert_eq!(m[2]["line"], 5);
    assert!(f(2, "start_s") >= f(0, "end_s") && f(2, "start_s") - f(0, "end_s") < 10.0 * WORD);
}

#[test]
fn a_wait_inside_a_procedure_a_quand_calls_gives_the_processor_back() {
    // The QUAND fires at 20 ms inside LONG (its period); BOUGE's frame is
    // above LONG's. BOUGE waits for its motion (about 0.45 s): the
    // background task goes on meanwhile — LONG ends at 0.1 s (freeing
    // nothing under BOUGE's frame), CALCUL's frame is laid above BOUGE's —
    // and BOUGE goes on at the motion's end with its locals intact.
    let r = run_src(
        "PROGRAMME Q;\n\
         ENTIER K;\n\
         PROCEDURE BOUGE;\n\
         ENTIER N;\n\
         REEL R;\n\
         DEBUT\n\
         N := 7; R := 2.5;\n\
         ECRIRE \"bouge \", TEMPS;\n\
         DEPLACER AXE 1 DE 0.3;\n\
         ECRIRE \"bouge fin \", N, \" \", R, \" \", TEMPS;\n\
         FIN;\n\
         PROCEDURE LONG;\n\
         ENTIER I;\n\
         DEBUT\n\
         I := 0;\n\
         TANTQUE TEMPS < 0.1 FAIRE I := I + 1; FINFAIRE;\n\
         ECRIRE \"long \", TEMPS < 0.2;\n\
         FIN;\n\
         PROCEDURE CALCUL(ENTIER M);\n\
         ENTIER J, S;\n\
         DEBUT\n\
         S := 0;\n\
         POUR J := 1 JUSQUA M FAIRE S := S + J; FINFAIRE;\n\
         ECRIRE \"calcul \", S;\n\
         FIN;\n\
         DEBUT\n\
         K := 0;\n\
         A: QUAND TEMPS > 0.001 => BOUGE;\n\
         LONG;\n\
         CALCUL(10);\n\
         TANTQUE EN_DEPL(1) FAIRE K := K + 1; FINFAIRE;\n\
         CALCUL(20);\n\
         ECRIRE \"fin\";\n\
         FIN;\n\
         ",
        &[],
    );
    assert!(r.ok, "{}", r.stderr);
    let l = lines(&r);
    let heads: Vec<&str> = l
        .iter()
        .map(|x| x.rsplit_once(' ').map_or(x.as_str(), |p| p.0))
        .collect();
    assert_eq!(
        heads,
        [
            "bouge",
            "long",
            "calcul",
            "bouge fin 7 2.5",
            "calcul",
            "fin"
        ],
        "{l:?}"
    );
    assert_eq!(l[1], "long VRAI");
    assert_eq!(l[2], "calcul 55");
    assert_eq!(l[4], "calcul 210");
    let t = |k: usize| l[k].rsplit(' ').next().unwrap().parse::<f64>().unwrap();
    assert!((t(0) - 0.02).abs() < 100.0 * WORD, "{l:?}");
    // BOUGE goes on once its motion has ended
    let end = r.motions()[0]["end_s"].as_f64().unwrap();
    assert!(t(3) >= end && t(3) < end + 100.0 * WORD, "{l:?} {end}");
}
