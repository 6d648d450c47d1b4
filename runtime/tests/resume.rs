//! Stop and resume (LM-EX, issue #21): `lm run --checkpoint FILE` stopped
//! by the operator's `q` (or a signal), then `lm run --resume FILE`: the
//! resumed run's trace rows and output are, byte for byte, those of the
//! uninterrupted run after the stop point, and its report is the
//! uninterrupted one's plus `resumed_at`. A changed program, cell or
//! option, and a corrupt or truncated checkpoint, are clear errors.

#[path = "support/run.rs"]
mod run;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// `lm run ARGS` in `dir` with `stdin`.
fn lm(dir: &Path, args: &[&str], stdin: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("lm runs");
    let mut input = child.stdin.take().expect("a pipe");
    let _ = input.write_all(stdin.as_bytes());
    drop(input);
    child.wait_with_output().expect("lm ends")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A trace's header and rows.
fn trace(dir: &Path, name: &str) -> (String, Vec<String>) {
    let t = std::fs::read_to_string(dir.join(name)).expect("a trace");
    let mut lines = t.lines().map(String::from);
    let header = lines.next().unwrap_or_default();
    (header, lines.collect())
}

fn report(dir: &Path, name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).expect("a report")).expect("JSON")
}

/// The default cell with absolute model paths, written in `dir` (so that
/// the test can change it), plus `extra` TOML.
fn cell_in(dir: &Path, extra: &str) -> PathBuf {
    let models = run::root().join("models").display().to_string();
    let default = std::fs::read_to_string(run::root().join("models/cells/default.toml")).unwrap();
    let cell = default.replace("\"../", &format!("\"{models}/")) + extra;
    let p = dir.join("cell.toml");
    std::fs::write(&p, cell).unwrap();
    p
}

/// One case: the program, the keys that stop it (`q` last), the whole
/// standard input and what is left of it for the resumed run.
struct Case<'a> {
    src: &'a str,
    keys: &'a str,
    stdin: &'a str,
    stdin_rest: &'a str,
    /// extra `lm run` options for all three runs
    args: &'a [&'a str],
    /// files written beside the program (name, text)
    files: &'a [(&'a str, &'a str)],
}

/// What a case gave: the folder (kept until the end of the test) and the
/// number of rows before the stop.
struct Resumed {
    dir: tempfile::TempDir,
    stopped_rows: usize,
}

/// Runs `c` uninterrupted, stopped with a checkpoint, and resumed; checks
/// that the stopped and resumed traces and outputs join into the
/// uninterrupted ones byte for byte, and the reports agree.
fn check(c: &Case) -> Resumed {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("main.lm"), c.src).unwrap();
    std::fs::write(d.join("keys"), c.keys).unwrap();
    for (name, t) in c.files {
        std::fs::write(d.join(name), t).unwrap();
    }
    let with = |more: &[&'static str]| -> Vec<String> {
        let mut v: Vec<String> = ["main.lm"].iter().map(|s| s.to_string()).collect();
        v.extend(c.args.iter().map(|s| s.to_string()));
        v.extend(more.iter().map(|s| s.to_string()));
        v
    };
    fn refs(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }

    let full_args = with(&["--trace", "full.csv", "--report", "full.json"]);
    let full = lm(d, &refs(&full_args), c.stdin);
    assert!(full.status.success(), "{}", text(&full.stderr));

    let stop_args = with(&[
        "--mode",
        "step",
        "--keys",
        "keys",
        "--trace",
        "a.csv",
        "--report",
        "a.json",
        "--checkpoint",
        "ck.json",
    ]);
    let stopped = lm(d, &refs(&stop_args), c.stdin);
    let err = text(&stopped.stderr);
    assert!(stopped.status.success(), "{err}");
    assert!(err.contains("stopped by the operator (q)"), "{err}");
    assert!(err.contains("the run's context is in ck.json"), "{err}");
    assert_eq!(report(d, "a.json")["status"], "stopped");

    let resume_args = with(&[
        "--resume", "ck.json", "--trace", "b.csv", "--report", "b.json",
    ]);
    let resumed = lm(d, &refs(&resume_args), c.stdin_rest);
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));

    let (hf, rf) = trace(d, "full.csv");
    let (ha, ra) = trace(d, "a.csv");
    let (hb, rb) = trace(d, "b.csv");
    assert_eq!(ha, hf);
    assert_eq!(hb, hf);
    assert!(!rb.is_empty(), "the resumed run made no row");
    assert!(!ra.is_empty(), "the stopped run made no row");
    assert!(ra.len() < rf.len());
    assert_eq!(
        ra[..],
        rf[..ra.len()],
        "the stopped run's rows are the first ones"
    );
    assert_eq!(
        rb[..],
        rf[ra.len()..],
        "the resumed rows are the rest, byte for byte"
    );
    // standard output: the stopped run's then the resumed one's
    let mut out = stopped.stdout.clone();
    out.extend_from_slice(&resumed.stdout);
    assert_eq!(text(&out), text(&full.stdout));
    // the report: the uninterrupted one, plus where the run resumed
    let mut b = report(d, "b.json");
    let at = b
        .as_object_mut()
        .unwrap()
        .remove("resumed_at")
        .expect("resumed_at");
    let a = report(d, "a.json");
    assert_eq!(at["line"], a["stopped"]["line"]);
    assert_eq!(b, report(d, "full.json"));
    Resumed {
        stopped_rows: ra.len(),
        dir,
    }
}

const MOVES: &str = "PROGRAMME MOUVEMENTS;\nDEBUT\n\
    ECRIRE \"un\";\n\
    DEPLACER AXE 1 DE 0.2;\n\
    ECRIRE \"deux\";\n\
    DEPLACER AXE 2 DE -0.1;\n\
    DEPLACER AXE 3 DE 0.15;\n\
    ECRIRE \"trois\";\n\
    DEPLACER AXE 1 DE -0.2;\n\
    FIN;\n";

#[test]
fn a_motion_sequence_resumes_where_the_operator_stopped_it() {
    let r = check(&Case {
        src: MOVES,
        keys: "\n\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &[],
        files: &[],
    });
    assert!(r.stopped_rows > 0);
}

#[test]
fn a_motion_in_flight_at_the_stop_goes_on_after_the_resume() {
    // the step mode waits before OUVRIR with the SANS ATTENTE motion
    // running: q there stops it in flight
    let r = check(&Case {
        src: "PROGRAMME VOL;\nENTIER I, X;\nDEBUT\n\
              X := 0;\n\
              DEPLACER AXE 1 DE 0.3 SANS ATTENTE;\n\
              ECRIRE \"parti\";\n\
              POUR I := 1 JUSQUA 50000 FAIRE X := X + 1; FINFAIRE;\n\
              OUVRIR PINCE;\n\
              DEPLACER AXE 2 DE 0.1;\n\
              ECRIRE \"fin\";\n\
              FIN;\n",
        keys: "\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &[],
        files: &[],
    });
    let a = report(r.dir.path(), "a.json");
    // the motion had started and not ended when the run stopped
    let m = &a["motions"][0];
    let (start, planned, end) = (
        m["start_s"].as_f64().unwrap(),
        m["planned_s"].as_f64().unwrap(),
        m["end_s"].as_f64().unwrap(),
    );
    assert!(end > start && end < start + planned - 0.05, "{a}");
    assert!(r.stopped_rows > 2);
}

#[test]
fn a_codebut_program_resumes_with_its_tasks_where_they_were() {
    check(&Case {
        src: "PROGRAMME TACHES;\nENTIER I, X;\nDEBUT\n\
              CODEBUT\n\
                P: DEBUT\n\
                     POUR I := 1 JUSQUA 3 FAIRE ENVOYER I A Q; DEPLACER AXE 1 DE 0.05; FINFAIRE;\n\
                   FIN;\n\
                Q: DEBUT\n\
                     POUR I := 1 JUSQUA 3 FAIRE RECEVOIR X DE P; ECRIRE \"Q \", X, \" \", TEMPS; FINFAIRE;\n\
                   FIN;\n\
              COFIN;\n\
              DEPLACER AXE 2 DE 0.1;\n\
              ECRIRE \"fin\";\n\
              FIN;\n",
        keys: "\n\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &[],
        files: &[],
    });
}

#[test]
fn a_quand_monitor_resumes_and_fires_as_in_the_whole_run() {
    check(&Case {
        src: "PROGRAMME SURVEILLES;\nDEBUT\n\
              DEPLACER AXE 2 DE 0.1;\n\
              QUAND TEMPS > 0.5 => ECRIRE \"quand a \", TEMPS;\n\
              DEPLACER AXE 1 DE 0.3 JUSQUA TEMPS > 0.7;\n\
              ECRIRE \"arrete a \", TEMPS;\n\
              DEPLACER AXE 1 DE -0.1;\n\
              FIN;\n",
        keys: "\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &[],
        files: &[],
    });
}

#[test]
fn lire_reads_the_checkpoints_input_then_the_new_one() {
    check(&Case {
        src: "PROGRAMME ENTREES;\nENTIER A, B;\nDEBUT\n\
              DEPLACER AXE 1 DE 0.1;\n\
              LIRE A;\n\
              ECRIRE \"a \", A;\n\
              DEPLACER AXE 2 DE 0.05 * A;\n\
              LIRE B;\n\
              DEPLACER AXE 3 DE 0.05 * B;\n\
              ECRIRE \"somme \", A + B;\n\
              FIN;\n",
        keys: "\nq\n",
        stdin: "2\n3\n",
        stdin_rest: "3\n",
        args: &[],
        files: &[],
    });
}

#[test]
fn manuel_with_a_jog_script_resumes_after_its_jogs() {
    // stopped at the DEPLACER after MANUEL: the resumed run's MANUEL takes
    // the script's jogs again, silently, and goes on from the same pose
    let models = run::root().join("models").display().to_string();
    let default = std::fs::read_to_string(run::root().join("models/cells/default.toml")).unwrap();
    let cell =
        default.replace("\"../", &format!("\"{models}/")) + "\n[manual]\njog = \"jog.txt\"\n";
    check(&Case {
        src: "PROGRAMME APPRENDRE;\nREPERE P1;\nDEBUT\n\
              P1 := ROBOT;\n\
              DEPLACER AXE 2 DE 0.1;\n\
              MANUEL;\n\
              ECRIRE \"appris \", ROBOT;\n\
              DEPLACER ROBOT A P1;\n\
              ECRIRE \"revenu \", ROBOT;\n\
              FIN;\n",
        // the waits: DEPLACER, MANUEL, DEPLACER (q)
        keys: "\n\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &["--cell", "cell.toml"],
        files: &[
            ("cell.toml", &cell),
            ("jog.txt", "DE TRSF(0,0,-50,0,0,0)\nAXE 1 0.1\nRENDRE\n"),
        ],
    });
}

/// COMPTEUR (20) counts its reads; every request is logged in
/// `requests.log` of the working folder.
const DEVICE: &str = "#!/bin/sh\nn=0\n\
    while read op ch t v; do\n\
      echo \"$op $ch $t\" >> requests.log\n\
      case \"$op $ch\" in\n\
        \"R 20\") n=$((n+1)); echo $n ;;\n\
        *) echo ok ;;\n\
      esac\n\
    done\n";

#[test]
fn a_process_channel_is_replayed_from_the_checkpoint_not_asked_again() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let script = d.join("device.sh");
    std::fs::write(&script, DEVICE).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let cell = cell_in(
        d,
        "\n[[channel]]\nnumber = 20\nname = \"COMPTEUR\"\nkind = \"integer\"\ncommand = [\"./device.sh\"]\n",
    );
    std::fs::write(
        d.join("main.lm"),
        "PROGRAMME VOIES;\nENTIER I, J;\nDEBUT\n\
         LIRE I SUR VOIE COMPTEUR;\nLIRE J SUR VOIE COMPTEUR;\n\
         DEPLACER AXE 1 DE 0.1 * (I + J);\n\
         DEPLACER AXE 2 DE 0.1;\n\
         ECRIRE \"i \", I, \" j \", J;\n\
         FIN;\n",
    )
    .unwrap();
    std::fs::write(d.join("keys"), "\nq\n").unwrap();
    let cell = cell.display().to_string();
    let full = lm(d, &["main.lm", "--cell", &cell, "--trace", "full.csv"], "");
    assert!(full.status.success(), "{}", text(&full.stderr));
    let stopped = lm(
        d,
        &[
            "main.lm",
            "--cell",
            &cell,
            "--mode",
            "step",
            "--keys",
            "keys",
            "--trace",
            "a.csv",
            "--checkpoint",
            "ck.json",
        ],
        "",
    );
    assert!(stopped.status.success(), "{}", text(&stopped.stderr));
    std::fs::remove_file(d.join("requests.log")).unwrap();
    let resumed = lm(
        d,
        &[
            "main.lm", "--cell", &cell, "--resume", "ck.json", "--trace", "b.csv",
        ],
        "",
    );
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    // the device was not asked again: its reads came from the checkpoint
    assert!(!d.join("requests.log").exists());
    let (_, rf) = trace(d, "full.csv");
    let (_, ra) = trace(d, "a.csv");
    let (_, rb) = trace(d, "b.csv");
    assert_eq!(rb[..], rf[ra.len()..]);
    assert_eq!(
        text(&stopped.stdout) + &text(&resumed.stdout),
        text(&full.stdout)
    );
    assert_eq!(text(&full.stdout), "i 1 j 2\n");
}

#[test]
fn a_run_stopped_by_sigterm_resumes_from_where_the_signal_found_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("main.lm"),
        "PROGRAMME LONG;\nENTIER I;\nDEBUT\n\
         POUR I := 1 JUSQUA 4 FAIRE\n\
           DEPLACER AXE 1 DE 0.3; DEPLACER AXE 1 DE -0.3; ECRIRE \"tour \", I;\n\
         FINFAIRE;\n\
         FIN;\n",
    )
    .unwrap();
    let full = lm(d, &["main.lm", "--trace", "full.csv"], "");
    assert!(full.status.success(), "{}", text(&full.stderr));
    // paced, so that the signal comes in the middle of the run, wherever
    // that is: the resumed rows must be the rest of the run's
    let child = Command::new(env!("CARGO_BIN_EXE_lm"))
        .args([
            "run",
            "main.lm",
            "--realtime",
            "--speed",
            "1",
            "--trace",
            "a.csv",
            "--checkpoint",
            "ck.json",
        ])
        .current_dir(d)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the trace is created just before the signals are taken and the run
    // starts (however slow the machine is to compile and load the cell)
    let begun = std::time::Instant::now();
    while !d.join("a.csv").exists() && begun.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(800));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let stopped = child.wait_with_output().unwrap();
    let err = text(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(128 + 15), "{err}");
    assert!(err.contains("the run's context is in ck.json"), "{err}");
    let ck: Value = serde_json::from_slice(&std::fs::read(d.join("ck.json")).unwrap()).unwrap();
    assert_eq!(ck["stop"]["by"], "signal");
    let resumed = lm(
        d,
        &["main.lm", "--resume", "ck.json", "--trace", "b.csv"],
        "",
    );
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    let (_, rf) = trace(d, "full.csv");
    let (_, ra) = trace(d, "a.csv");
    let (_, rb) = trace(d, "b.csv");
    assert!(ra.len() < rf.len(), "the signal came after the run's end");
    assert_eq!(ra[..], rf[..ra.len()]);
    assert_eq!(rb[..], rf[ra.len()..]);
    assert_eq!(
        text(&stopped.stdout) + &text(&resumed.stdout),
        text(&full.stdout)
    );
}

#[test]
fn a_checkpoint_resumes_in_the_automatic_mode_and_can_be_stopped_again() {
    // stopped at the second motion, resumed in step mode and stopped again
    // at the fourth, resumed to the end: the three traces join
    let r = check(&Case {
        src: MOVES,
        keys: "\nq\n",
        stdin: "",
        stdin_rest: "",
        args: &[],
        files: &[],
    });
    let d = r.dir.path();
    std::fs::write(d.join("keys2"), "\n\nq\n").unwrap();
    let again = lm(
        d,
        &[
            "main.lm",
            "--resume",
            "ck.json",
            "--mode",
            "step",
            "--keys",
            "keys2",
            "--trace",
            "b2.csv",
            "--checkpoint",
            "ck2.json",
        ],
        "",
    );
    assert!(again.status.success(), "{}", text(&again.stderr));
    let last = lm(
        d,
        &["main.lm", "--resume", "ck2.json", "--trace", "c.csv"],
        "",
    );
    assert!(last.status.success(), "{}", text(&last.stderr));
    let (_, rf) = trace(d, "full.csv");
    let (_, ra) = trace(d, "a.csv");
    let (_, rb) = trace(d, "b2.csv");
    let (_, rc) = trace(d, "c.csv");
    assert!(!rb.is_empty() && !rc.is_empty());
    let joined: Vec<String> = ra.into_iter().chain(rb).chain(rc).collect();
    assert_eq!(joined, rf);
}

/// A stopped run of MOVES with its checkpoint, in a fresh folder.
fn stopped_moves(extra: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("main.lm"), MOVES).unwrap();
    std::fs::write(d.join("keys"), "\nq\n").unwrap();
    let mut args = vec![
        "main.lm",
        "--mode",
        "step",
        "--keys",
        "keys",
        "--checkpoint",
        "ck.json",
    ];
    args.extend_from_slice(extra);
    let o = lm(d, &args, "");
    assert!(o.status.success(), "{}", text(&o.stderr));
    dir
}

#[test]
fn a_changed_program_cell_or_option_is_a_clear_error_naming_it() {
    let dir = stopped_moves(&[]);
    let d = dir.path();
    // the program
    let src = MOVES.replace("0.15", "0.25");
    std::fs::write(d.join("main.lm"), src).unwrap();
    let o = lm(d, &["main.lm", "--resume", "ck.json"], "");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ck.json: error: cannot resume: the program changed since the checkpoint: main.lm differs"),
        "{err}"
    );
    std::fs::write(d.join("main.lm"), MOVES).unwrap();
    // an option that shapes the run
    let o = lm(d, &["main.lm", "--resume", "ck.json", "--seed", "99"], "");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--seed 99 differs from the checkpoint's"),
        "{err}"
    );
    assert!(
        err.contains("help: resume with the stopped run's --seed"),
        "{err}"
    );
    // the cell
    let cell = cell_in(d, "");
    let cell = cell.display().to_string();
    let o = lm(d, &["main.lm", "--resume", "ck.json", "--cell", &cell], "");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the cell changed since the checkpoint"),
        "{err}"
    );
    // nothing was written
    assert!(!d.join("b.csv").exists());
}

#[test]
fn a_changed_model_is_named() {
    // the same cell text, its robot's URDF (a copy beside it) changed
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let root = run::root();
    let urdf = std::fs::read_to_string(root.join("models/puma560/puma560.urdf")).unwrap();
    std::fs::write(d.join("robot.urdf"), &urdf).unwrap();
    let models = root.join("models").display().to_string();
    let default = std::fs::read_to_string(root.join("models/cells/default.toml")).unwrap();
    let cell = default
        .replace("\"../puma560/puma560.urdf\"", "\"robot.urdf\"")
        .replace("\"../", &format!("\"{models}/"));
    std::fs::write(d.join("cell.toml"), cell).unwrap();
    std::fs::write(d.join("main.lm"), MOVES).unwrap();
    std::fs::write(d.join("keys"), "\nq\n").unwrap();
    let o = lm(
        d,
        &[
            "main.lm",
            "--cell",
            "cell.toml",
            "--mode",
            "step",
            "--keys",
            "keys",
            "--checkpoint",
            "ck.json",
        ],
        "",
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    // a joint's effort limit changed in the URDF, the cell's text the same
    let changed = urdf.replacen("effort=\"", "effort=\"1", 1);
    assert_ne!(changed, urdf, "the URDF has an effort limit");
    std::fs::write(d.join("robot.urdf"), changed).unwrap();
    let o = lm(
        d,
        &["main.lm", "--cell", "cell.toml", "--resume", "ck.json"],
        "",
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("the model of robot 1"), "{err}");
}

#[test]
fn a_corrupt_or_truncated_checkpoint_is_a_clear_error() {
    let dir = stopped_moves(&[]);
    let d = dir.path();
    let good = std::fs::read(d.join("ck.json")).unwrap();
    for (name, bytes) in [
        ("truncated", good[..good.len() / 2].to_vec()),
        ("empty", Vec::new()),
        ("binary", vec![0xff, 0x00, 0x17]),
        (
            "wrong format",
            text(&good)
                .replace("\"lm-checkpoint\"", "\"other\"")
                .into_bytes(),
        ),
        (
            "bad hex",
            text(&good)
                .replace("\"stdin\": \"\"", "\"stdin\": \"zz\"")
                .into_bytes(),
        ),
    ] {
        std::fs::write(d.join("bad.json"), &bytes).unwrap();
        let o = lm(d, &["main.lm", "--resume", "bad.json"], "");
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.starts_with("bad.json:"), "{name}: {err}");
        assert!(err.contains(": error: "), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let o = lm(d, &["main.lm", "--resume", "missing.json"], "");
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("missing.json: error: cannot read the checkpoint"));
}
