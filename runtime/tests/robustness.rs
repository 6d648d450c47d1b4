//! Issue #13: no input makes `lm` panic, hang or write outside its place
//! (cli.md, lm.md §3). Each test runs the built binary on a bad input in a
//! fresh temporary folder and asserts the exit status and the message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn lm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lm"))
}

/// A fresh folder for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lm-robustness-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(cmd: &mut Command) -> Output {
    cmd.stdin(Stdio::null()).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn program(body: &str) -> String {
    format!("PROGRAMME p;\nENTIER i;\nDEBUT\n{body}\nFIN;\n")
}

/// `lm check` on a deep program: one error naming the limit, status 1.
fn assert_too_deep(name: &str, text: &str) {
    let d = dir(name);
    let f = write(&d, "deep.lm", text);
    let o = run(lm().arg("check").arg(&f));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.matches(": error: ").count(), 1, "{e}");
    assert!(e.contains("error: nested deeper than 256 levels"), "{e}");
}

#[test]
fn si_nested_5000_deep_is_one_error() {
    let n = 5000;
    let body = "SI VRAI ALORS\n".repeat(n) + "i := 1;\n" + &"FINSI;\n".repeat(n);
    assert_too_deep("si", &program(&body));
}

#[test]
fn parentheses_nested_20000_deep_are_one_error() {
    let n = 20000;
    let body = format!("i := {}1{};", "(".repeat(n), ")".repeat(n));
    assert_too_deep("paren", &program(&body));
}

#[test]
fn debut_nested_10000_deep_is_one_error() {
    let n = 10000;
    let body = "DEBUT\n".repeat(n) + "i := 1;\n" + &"FIN;\n".repeat(n);
    assert_too_deep("debut", &program(&body));
}

#[test]
fn unary_minus_nested_10000_deep_is_one_error() {
    let body = format!("i := {}1;", "- ".repeat(10000));
    assert_too_deep("neg", &program(&body));
}

#[test]
fn nesting_within_the_limit_works() {
    let n = 200;
    let body = "SI VRAI ALORS\n".repeat(n) + "i := 7; ECRIRE(i);\n" + &"FINSI;\n".repeat(n);
    let d = dir("within");
    let f = write(&d, "p.lm", &program(&body));
    let o = run(lm().arg("run").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "7");
}

#[test]
fn flat_sum_of_50000_terms_runs() {
    let body = format!("i := {};\nECRIRE(i);", vec!["1"; 50000].join("+"));
    let d = dir("sum");
    let f = write(&d, "p.lm", &program(&body));
    for sub in ["check", "run"] {
        let o = run(lm().arg(sub).arg(&f));
        assert!(o.status.success(), "lm {sub}: {}", stderr(&o));
    }
    let o = run(lm().arg("run").arg(&f));
    assert_eq!(stdout(&o).trim(), "50000");
    let o = run(lm().args(["fmt", "--lang", "en"]).arg(&f));
    assert!(o.status.success(), "lm fmt: {}", stderr(&o));
    let obj = d.join("p.lmo");
    let o = run(lm().arg("compile").arg(&f).arg("-o").arg(&obj));
    assert!(o.status.success(), "lm compile: {}", stderr(&o));
}

/// A shell pipeline, for the tests of closed and full outputs.
fn sh(script: &str) -> Output {
    Command::new("sh").arg("-c").arg(script).output().unwrap()
}

fn long_object(name: &str) -> (PathBuf, PathBuf) {
    let d = dir(name);
    let body = "ECRIRE(1);\n".repeat(2000);
    let f = write(&d, "p.lm", &program(&body));
    let obj = d.join("p.lmo");
    let o = run(lm().arg("compile").arg(&f).arg("-o").arg(&obj));
    assert!(o.status.success(), "{}", stderr(&o));
    (d, obj)
}

#[test]
fn broken_pipe_ends_quietly() {
    let (_d, obj) = long_object("pipe");
    let o = sh(&format!(
        "'{}' dis '{}' | head -1 >/dev/null; echo ${{PIPESTATUS:-}}",
        env!("CARGO_BIN_EXE_lm"),
        obj.display()
    ));
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.is_empty(), "{e}");
    // the status itself, without a shell's pipeline rules
    let mut child = lm()
        .arg("dis")
        .arg(&obj)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert!(
        // 141 = 128 + SIGPIPE: lm ends as a tool killed by SIGPIPE would
        matches!(out.status.code(), Some(0) | Some(141)) || out.status.signal() == Some(13),
        "{:?} {}",
        out.status,
        stderr(&out)
    );
    assert!(!stderr(&out).contains("panicked"));
}

#[test]
fn full_device_is_an_error_with_status_1() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let (_d, obj) = long_object("full");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = lm().arg("dis").arg(&obj).stdout(full).output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains("error: cannot write to standard output"), "{e}");
}

#[test]
fn full_stderr_does_not_panic() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let d = dir("fullerr");
    let f = write(&d, "p.lm", "PROGRAMME p; DEBUT x := ; FIN;\n");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = lm().arg("check").arg(&f).stderr(full).output().unwrap();
    // status 1 for the program's error; a panic would be 101
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn outputs_are_checked_before_the_run() {
    let d = dir("outputs");
    let f = write(&d, "p.lm", &program("ECRIRE(\"ran\");"));
    let sub = d.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let cases: Vec<(&str, PathBuf, &str)> = vec![
        ("--trace", d.join("missing/t.csv"), "cannot write the trace"),
        ("--report", sub.clone(), "it is a directory"),
        ("--report", f.clone(), "it is the program's input"),
        ("--plot", f.clone(), "it is the program's input"),
    ];
    let before = std::fs::read(&f).unwrap();
    for (opt, path, msg) in cases {
        let o = run(lm().arg("run").arg(&f).arg(opt).arg(&path));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{opt} {}: {e}", path.display());
        assert!(e.contains(msg), "{opt}: {e}");
        assert!(stdout(&o).is_empty(), "the program ran: {}", stdout(&o));
        assert_eq!(std::fs::read(&f).unwrap(), before, "the source was changed");
    }
}

#[test]
fn a_program_that_does_not_compile_leaves_no_empty_trace_and_a_report_of_why() {
    let d = dir("outputs-nocompile");
    let f = write(&d, "p.lm", "PROGRAMME p;\nDEBUT\nX := ;\nFIN;\n");
    let (t, r) = (d.join("t.csv"), d.join("r.json"));
    let o = run(lm()
        .arg("run")
        .arg(&f)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // no run, no trace; the report says why
    assert!(!t.exists(), "an empty trace was left behind");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    assert_eq!(report["status"], "error");
    assert_eq!(report["errors"][0]["line"], 3);
}

#[test]
fn run_of_an_object_says_it_needs_an_executable_or_sources() {
    let (_d, obj) = long_object("runlmo");
    let o = run(lm().arg("run").arg(&obj));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("error: `lm run` takes one executable (.lmx) or source files (.lm)"),
        "{e}"
    );
    assert!(e.contains("help: link it first"), "{e}");
}

#[test]
fn fmt_leaves_a_file_with_syntax_errors_unchanged() {
    let d = dir("fmt");
    let text = "PROGRAMME p;\nDEBUT\nSI ALORS;\nFIN;\n";
    let f = write(&d, "bad.lm", text);
    let o = run(lm().args(["fmt", "--lang", "en"]).arg(&f));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("error: the file has syntax errors; it is left unchanged"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), text);
}

#[test]
fn utf8_bom_is_skipped() {
    let d = dir("bom");
    let text = format!("\u{feff}{}", program("ECRIRE(5);"));
    let f = write(&d, "p.lm", &text);
    let o = run(lm().arg("run").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "5");
    let o = run(lm().args(["fmt", "--lang", "en"]).arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
    let out = std::fs::read_to_string(&f).unwrap();
    assert!(out.starts_with("\u{feff}PROGRAM p;"), "{out}");
}

#[test]
fn integer_values_down_to_i64_min_are_values() {
    let d = dir("imin");
    let body = "i := -9223372036854775807 - 1;\nECRIRE(i);\nECRIRE(i + 1);";
    let f = write(&d, "p.lm", &program(body));
    let o = run(lm().arg("run").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o).split_whitespace().collect::<Vec<_>>(),
        ["-9223372036854775808", "-9223372036854775807"]
    );
    // below it is still an overflow
    let f = write(&d, "q.lm", &program("i := -9223372036854775807 - 2;"));
    let o = run(lm().arg("run").arg(&f));
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("overflow"), "{}", stderr(&o));
}

#[test]
fn unassigned_integer_is_still_reported() {
    let d = dir("unset");
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nENTIER i, j;\nDEBUT\nj := i;\nFIN;\n",
    );
    let o = run(lm().arg("run").arg(&f));
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("error: I is read before it is given a value"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn pour_up_to_i64_max_ends_without_overflow() {
    let d = dir("pour");
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nENTIER i, n;\nDEBUT\nn := 0;\n\
         POUR i := 9223372036854775805 JUSQUA 9223372036854775807 FAIRE\nn := n + 1;\nFINFAIRE;\n\
         ECRIRE(n);\n\
         POUR i := -9223372036854775806 JUSQUA -9223372036854775807 - 1 PAS -1 FAIRE\nn := n + 1;\nFINFAIRE;\n\
         ECRIRE(n);\nFIN;\n",
    );
    let o = run(lm().arg("run").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o).split_whitespace().collect::<Vec<_>>(),
        ["3", "6"]
    );
}

#[test]
fn report_json_is_valid_with_serde() {
    let d = dir("report");
    let f = write(&d, "p.lm", &program("ECRIRE(1);"));
    let r = d.join("r.json");
    let o = run(lm().arg("run").arg(&f).arg("--report").arg(&r));
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    assert_eq!(v["status"], "ok");
    assert!(v["instructions"].as_u64().is_some());
    assert!(v["motions"].as_array().is_some());
}

#[test]
fn dangling_symlink_does_not_let_a_write_escape() {
    let d = dir("dangling");
    let outside = dir("dangling-outside").join("created.txt");
    std::os::unix::fs::symlink(&outside, d.join("out.txt")).unwrap();
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nFICHIER SORTIE RES = \"out.txt\";\nDEBUT\nECRIRE 1 DANS RES;\nFIN;\n",
    );
    let o = run(lm().arg("run").arg(&f));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("is outside the program's folder"), "{e}");
    assert!(!outside.exists(), "the write created {}", outside.display());
    // the same through the --files folder
    let files = dir("dangling-files");
    std::os::unix::fs::symlink(&outside, files.join("out.txt")).unwrap();
    let o = run(lm().arg("run").arg(&f).arg("--files").arg(&files));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!outside.exists());
}

#[test]
fn fifo_named_by_fichier_is_refused_not_opened() {
    let d = dir("fifo");
    let fifo = d.join("pipe.txt");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return;
    }
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nFICHIER ENTREE DON = \"pipe.txt\";\nENTIER N;\nDEBUT\nLIRE N DANS DON;\nFIN;\n",
    );
    let t = std::time::Instant::now();
    let o = run(lm().arg("run").arg(&f));
    let e = stderr(&o);
    assert!(t.elapsed().as_secs() < 10);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("not a regular file"), "{e}");
}

#[test]
fn inclure_is_confined_like_fichier() {
    let d = dir("inclure");
    for (inc, msg) in [
        ("/etc/passwd", "is outside the including file's folder"),
        ("../x.lm", "is outside the including file's folder"),
    ] {
        let f = write(
            &d,
            "p.lm",
            &format!("PROGRAMME p;\nINCLURE \"{inc}\";\nDEBUT\nFIN;\n"),
        );
        let o = run(lm().arg("check").arg(&f));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(msg), "{e}");
        assert!(
            !e.contains("root:"),
            "an outside file's lines were shown: {e}"
        );
    }
    // a link in the folder that leads out
    std::os::unix::fs::symlink("/etc/passwd", d.join("link.lm")).unwrap();
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nINCLURE \"link.lm\";\nDEBUT\nFIN;\n",
    );
    let o = run(lm().arg("check").arg(&f));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("leads outside the including file's folder"),
        "{e}"
    );
    assert!(!e.contains("root:"), "{e}");
    // inside is fine
    write(&d, "decl.lm", "ENTIER j;\n");
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nINCLURE \"decl.lm\";\nDEBUT\nj := 2;\nFIN;\n",
    );
    let o = run(lm().arg("check").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn dis_shows_source_lines_only_from_the_objects_folder() {
    let d = dir("dis");
    let f = write(&d, "p.lm", &program("ECRIRE(1);"));
    let obj = d.join("p.lmo");
    let o = run(lm().arg("compile").arg(&f).arg("-o").arg(&obj));
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(lm().arg("dis").arg(&obj));
    assert!(stdout(&o).contains("ECRIRE(1)"), "{}", stdout(&o));
    // an object naming an outside file as its source: its lines are not shown
    let mut object = lm::lme::codec::read_object(&std::fs::read(&obj).unwrap()).unwrap();
    let secret = dir("dis-outside").join("secret.lm");
    std::fs::write(&secret, "SECRET LINE\n".repeat(10)).unwrap();
    for name in [
        secret.to_string_lossy().into_owned(),
        "../x/secret.lm".into(),
    ] {
        object.source = name;
        std::fs::write(&obj, lm::lme::codec::write_object(&object)).unwrap();
        let o = run(lm().arg("dis").arg(&obj));
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!stdout(&o).contains("SECRET"), "{}", stdout(&o));
    }
}

/// A motion longer than --max-time ends the run at --max-time with the
/// error, and the report says so.
fn assert_motion_bounded(name: &str, with: &str) {
    let d = dir(name);
    let f = write(
        &d,
        "p.lm",
        &format!("PROGRAMME p;\nDEBUT\nDEPLACER AXE 1 A 0.5 AVEC {with};\nFIN;\n"),
    );
    let r = d.join("r.json");
    let t = std::time::Instant::now();
    let o = run(lm()
        .arg("run")
        .arg(&f)
        .args(["--max-time", "1", "--report"])
        .arg(&r));
    let e = stderr(&o);
    assert!(t.elapsed().as_secs() < 20, "took {:?}", t.elapsed());
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("error: the run exceeded --max-time 1 s of executive time"),
        "{e}"
    );
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    assert_eq!(v["status"], "error");
    let dur = v["duration_s"].as_f64().unwrap();
    assert!(dur <= 1.1, "duration {dur}");
}

#[test]
fn max_time_bounds_a_motion_with_duree_1e7() {
    assert_motion_bounded("duree", "DUREE = 1E7");
}

#[test]
fn max_time_bounds_a_motion_with_vitesse_1e_12() {
    assert_motion_bounded("vitesse", "VITESSE = 1E-12");
}

#[test]
fn check_refuses_the_array_sizes_compile_refuses() {
    let d = dir("array-size");
    for (bounds, cells) in [
        ("4294967296", "4294967296"),
        ("5000000000", "5000000000"),
        ("4194305", "4194305"),
        ("100000,100000", "10000000000"),
    ] {
        let f = write(
            &d,
            "p.lm",
            &format!("PROGRAMME p;\nTABLEAU({bounds}) ENTIER t;\nDEBUT\nFIN;\n"),
        );
        let want = format!(
            "p.lm:2:9: error: this array has {cells} elements; an array holds at most 4194304 (2^22) memory cells"
        );
        let o = run(lm().arg("check").arg(&f));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(&want), "{e}");
        let o = run(lm().arg("compile").arg(&f).arg("-o").arg(d.join("p.lmo")));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(&want), "{e}");
    }
    // within the limit both accept it
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nTABLEAU(1000,1000) ENTIER t;\nDEBUT\nFIN;\n",
    );
    let o = run(lm().arg("check").arg(&f));
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn cell_rates_and_periods_outside_their_floor_and_ceiling_are_cell_errors() {
    let d = dir("cell-range");
    let f = write(&d, "p.lm", "PROGRAMME p;\nDEBUT\nFIN;\n");
    let cells = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cells/errors");
    for (cell, msg) in [
        (
            "joint_acceleration_tiny.toml",
            "robot 1 (puma).joint_acceleration value 3: expected a number within [1e-6, 1e12] rad/s² or mm/s², found 1e-300",
        ),
        (
            "cartesian_acceleration_huge.toml",
            "robot 1 (puma).cartesian.acceleration: expected a number within [1e-6, 1e12] mm/s², found 1e308",
        ),
        (
            "executive_period_too_long.toml",
            "executive.trajectory_period: expected a number within [1e-6, 1e1] s, found 20",
        ),
        (
            "joint_speed_zero.toml",
            "robot 1 (puma).joint_speed value 1: expected a number within [1e-6, 1e9] rad/s or mm/s, found 0",
        ),
    ] {
        let t = std::time::Instant::now();
        let o = run(lm().arg("run").arg(&f).arg("--cell").arg(cells.join(cell)));
        let e = stderr(&o);
        assert!(t.elapsed().as_secs() < 10);
        assert_eq!(o.status.code(), Some(1), "{e}");
        // the file once, at the key's line and column
        assert!(e.contains(&format!("{cell}:")), "{e}");
        assert!(e.contains(&format!(": error: {msg}")), "{e}");
        assert_eq!(e.matches(cell).count(), 2, "first line and snippet: {e}");
    }
}

#[test]
fn lmx_source_naming_a_fifo_or_device_is_not_opened() {
    let d = dir("lmx-fifo");
    let f = write(&d, "p.lm", &program("i := 0;\ni := 1 / i;"));
    let obj = d.join("p.lmo");
    let exe = d.join("p.lmx");
    let o = run(lm().arg("compile").arg(&f).arg("-o").arg(&obj));
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(lm().arg("link").arg(&obj).arg("-o").arg(&exe));
    assert!(o.status.success(), "{}", stderr(&o));
    let fifo = d.join("pipe.lm");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let mut names = vec!["/dev/zero".to_string()];
    if made.is_ok_and(|s| s.success()) {
        names.push(fifo.to_string_lossy().into_owned());
    }
    let mut x = lm::lme::codec::read_executable(&std::fs::read(&exe).unwrap()).unwrap();
    for name in names {
        for s in x.sources.iter_mut() {
            *s = name.clone();
        }
        std::fs::write(&exe, lm::lme::codec::write_executable(&x)).unwrap();
        let t = std::time::Instant::now();
        let o = run(lm().arg("run").arg(&exe));
        let e = stderr(&o);
        assert!(t.elapsed().as_secs() < 10, "{name}: took {:?}", t.elapsed());
        assert_eq!(o.status.code(), Some(1), "{name}: {e}");
        assert!(e.starts_with(&format!("{name}:5:")), "{name}: {e}");
        assert!(e.contains(": error: "), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

/// A program that never ends, moving the robot back and forth.
const ENDLESS_MOTION: &str = "PROGRAMME p;\nDEBUT\nTANTQUE VRAI FAIRE\n  DEPLACER AXE 1 A 0.5;\n  DEPLACER AXE 1 A -0.5;\nFINFAIRE;\nFIN;\n";

/// A program that never ends and never moves (the VM's own loop).
const ENDLESS_LOOP: &str = "PROGRAMME p;\nENTIER i;\nDEBUT\ni := 0;\nTANTQUE VRAI FAIRE\n  i := i + 1;\n  SI i > 1000000 ALORS i := 0; FINSI;\nFINFAIRE;\nFIN;\n";

/// Starts `lm run` on `source` with trace, report and plot; once the run
/// is under way (the trace has rows on disk, or half a second for a
/// program that does not move) sends `signal` and waits for the end.
/// Returns the status, stderr, the report and the trace.
fn run_and_signal(
    name: &str,
    source: &str,
    signal: &str,
) -> (std::process::ExitStatus, String, serde_json::Value, String) {
    let d = dir(name);
    let f = write(&d, "p.lm", source);
    let (t, r, p) = (d.join("t.csv"), d.join("r.json"), d.join("p.svg"));
    let mut child = lm()
        .arg("run")
        .arg(&f)
        .arg("--trace")
        .arg(&t)
        .arg("--report")
        .arg(&r)
        .arg("--plot")
        .arg(&p)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let moves = source.contains("DEPLACER");
    loop {
        std::thread::sleep(std::time::Duration::from_millis(50));
        let under_way = match moves {
            true => std::fs::metadata(&t).is_ok_and(|m| m.len() > 100_000),
            false => start.elapsed().as_millis() > 500,
        };
        if under_way {
            break;
        }
        assert!(start.elapsed().as_secs() < 30, "the run did not get going");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended by itself"
        );
    }
    let killed = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(killed.success());
    let sent = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed().as_secs() > 20 {
            let _ = child.kill();
            panic!("the run did not end within 20 s of {signal}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let mut e = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut e).unwrap();
    let report = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    let trace = std::fs::read_to_string(&t).unwrap();
    let svg = std::fs::read_to_string(&p).unwrap_or_default();
    if moves {
        assert!(svg.starts_with("<svg"), "no plot: {e}");
    }
    (status, e, report, trace)
}

/// The run ends with 128 + the signal's number, a `stopped` report naming
/// the signal, and a trace of whole rows up to the stop.
fn assert_stopped(name: &str, signal: &str, status: i32) {
    let (s, e, report, trace) = run_and_signal(name, ENDLESS_MOTION, signal);
    assert_eq!(s.code(), Some(status), "{e}");
    assert!(
        e.contains(&format!("note: the run was stopped by SIG{signal} at t = ")),
        "{e}"
    );
    assert!(!e.contains("error"), "{e}");
    assert_eq!(report["status"], "stopped", "{report}");
    assert_eq!(report["stopped"]["signal"], format!("SIG{signal}"));
    assert_eq!(report["errors"].as_array().unwrap().len(), 0);
    let moves = report["motions"].as_array().unwrap().len();
    assert!(moves >= 2, "{moves} motions");
    let lines: Vec<&str> = trace.lines().collect();
    assert!(lines.len() > 100, "{} trace lines", lines.len());
    assert!(lines[0].starts_with("t,robot,line,segment,q1"));
    assert!(trace.ends_with('\n'), "the last row is cut");
    let fields = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == fields));
    let last_t: f64 = lines
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // the report's time is where the trace ends, or a few LM-E words
    // later when the signal came between two motions (the VM's clock went
    // on through the loop's words; the trace has no row for them)
    let dur = report["duration_s"].as_f64().unwrap();
    assert!(
        dur >= last_t - 1e-9 && dur - last_t < 1e-4,
        "duration {dur}, last row {last_t}"
    );
}

#[test]
fn sigint_stops_a_run_with_its_trace_report_and_plot() {
    assert_stopped("sigint", "INT", 130);
}

#[test]
fn sigterm_stops_a_run_with_its_trace_report_and_plot() {
    assert_stopped("sigterm", "TERM", 143);
}

#[test]
fn sighup_stops_a_run_with_its_trace_report_and_plot() {
    assert_stopped("sighup", "HUP", 129);
}

#[test]
fn a_signal_stops_a_loop_that_never_moves() {
    let (s, e, report, trace) = run_and_signal("sigint-loop", ENDLESS_LOOP, "INT");
    assert_eq!(s.code(), Some(130), "{e}");
    assert_eq!(report["status"], "stopped", "{report}");
    // somewhere in the loop (lines 5 to 8)
    let line = report["stopped"]["line"].as_u64().unwrap();
    assert!((5..=8).contains(&line), "{report}");
    assert!(report["duration_s"].as_f64().unwrap() > 0.0);
    // nothing moved: the trace is its header
    assert_eq!(trace.lines().count(), 1, "{trace}");
}

/// `--trace`, `--report` and `--plot` naming a symbolic link (to a file
/// outside, or dangling) are refused before the run; the link's target is
/// neither written nor created.
#[test]
fn outputs_through_a_symlink_are_refused() {
    let d = dir("out-link");
    let outside = dir("out-link-outside");
    let f = write(&d, "p.lm", &program("ECRIRE(\"ran\");"));
    let kept = write(&outside, "kept.txt", "KEEP");
    for opt in ["--trace", "--report", "--plot"] {
        for (k, target) in [kept.clone(), outside.join("new.txt")].iter().enumerate() {
            let link = d.join(format!("link{k}{opt}"));
            std::os::unix::fs::symlink(target, &link).unwrap();
            let o = run(lm().arg("run").arg(&f).arg(opt).arg(&link));
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{opt}: {e}");
            assert!(e.contains("it is a symbolic link"), "{opt}: {e}");
            assert!(stdout(&o).is_empty(), "the program ran");
        }
        assert_eq!(std::fs::read_to_string(&kept).unwrap(), "KEEP", "{opt}");
        assert!(
            !outside.join("new.txt").exists(),
            "{opt} created the target"
        );
    }
}

/// A FICHIER written through a symbolic link: refused even when the link
/// leads inside the folder (the file is opened with O_NOFOLLOW, so a link
/// put there after the path was checked cannot lead the write out).
#[test]
fn fichier_written_through_a_symlink_is_refused() {
    let d = dir("fichier-link");
    let real = write(&d, "real.txt", "KEEP");
    std::os::unix::fs::symlink(&real, d.join("out.txt")).unwrap();
    let f = write(
        &d,
        "p.lm",
        "PROGRAMME p;\nFICHIER SORTIE RES = \"out.txt\";\nDEBUT\nECRIRE 1 DANS RES;\nFIN;\n",
    );
    let o = run(lm().arg("run").arg(&f));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("out.txt: it is a symbolic link"), "{e}");
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "KEEP");
    // --allow-any-path follows links, as asked
    let o = run(lm().arg("run").arg(&f).arg("--allow-any-path"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&real).unwrap().trim(), "1");
}
