//! `lm repl` (cli.md): scripted sessions over standard input, one folder
//! per case in `tests/repl/` with `session.txt` (the lines typed, MANUEL's
//! keys and LIRE's input among them) and `args` (options after `lm repl`,
//! optional); `expected.txt` is the transcript (stdout and stderr as
//! written), then, when the session did `:save saved.lm`, what `lm run
//! saved.lm` prints. `LM_BLESS=1` rewrites the transcripts.
//!
//! Beyond the transcripts: the lines a session's ECRIREs wrote with `> `
//! are the lines `lm run` of its saved program writes (the saved program
//! replays to the same values), and one session goes through a
//! pseudo-terminal (the line editor's path).

#[path = "support/golden.rs"]
mod golden;

use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn lm() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lm"));
    // no history file written by a test
    c.env("LM_REPL_HISTORY", "");
    c
}

/// Runs `lm ARGS` in `dir` with `stdin` from a file; stdout and stderr in
/// one text, in the order written; and the exit status.
fn run_in(dir: &Path, args: &[&str], stdin: Option<&Path>) -> Result<(String, i32), String> {
    let log = dir.join(".log");
    let f = std::fs::File::create(&log).map_err(|e| e.to_string())?;
    let g = f.try_clone().map_err(|e| e.to_string())?;
    let input = match stdin {
        Some(p) => Stdio::from(std::fs::File::open(p).map_err(|e| e.to_string())?),
        None => Stdio::null(),
    };
    let status = lm()
        .current_dir(dir)
        .args(args)
        .stdin(input)
        .stdout(f)
        .stderr(g)
        .status()
        .map_err(|e| e.to_string())?;
    let out = std::fs::read_to_string(&log).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(&log);
    Ok((out, status.code().unwrap_or(-1)))
}

/// The lines a program wrote with the `> ` mark.
fn marked(text: &str) -> Vec<&str> {
    text.lines().filter(|l| l.starts_with("> ")).collect()
}

fn transcript(case: &Path) -> Result<String, String> {
    let work = tempfile::tempdir().map_err(|e| e.to_string())?;
    for e in std::fs::read_dir(case).map_err(|e| e.to_string())? {
        let p = e.map_err(|e| e.to_string())?.path();
        if p.is_file() {
            let name = p.file_name().unwrap_or_default();
            std::fs::copy(&p, work.path().join(name)).map_err(|e| e.to_string())?;
        }
    }
    let cell = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    let cell = cell.to_string_lossy().into_owned();
    let args = std::fs::read_to_string(case.join("args")).unwrap_or_default();
    let mut argv: Vec<&str> = vec!["repl", "--cell", &cell];
    argv.extend(args.split_whitespace());
    let (out, status) = run_in(work.path(), &argv, Some(&case.join("session.txt")))?;
    let mut s = String::new();
    let _ = writeln!(s, "$ lm repl {} < session.txt", args.trim());
    let _ = writeln!(s, "--- exit status {status}");
    let _ = writeln!(s, "--- stdout and stderr\n{out}");
    let saved = work.path().join("saved.lm");
    if saved.is_file() {
        let text = std::fs::read_to_string(&saved).map_err(|e| e.to_string())?;
        let (run, status) = run_in(work.path(), &["run", "saved.lm", "--cell", &cell], None)?;
        let _ = writeln!(s, "--- saved.lm\n{text}");
        let _ = writeln!(s, "--- lm run saved.lm: exit status {status}\n{run}");
        // the saved program replays the session's values
        if marked(&run) != marked(&out) {
            return Err(format!(
                "lm run saved.lm wrote other values than the session:\n--- session\n{}\n--- run\n{}",
                marked(&out).join("\n"),
                marked(&run).join("\n")
            ));
        }
        if status != 0 {
            return Err(format!("lm run saved.lm failed:\n{run}"));
        }
    }
    Ok(s)
}

/// The teaching session of issue #21: declare frames, move, inspect, undo
/// (DISTANCE to the saved pose back to 0), move again, teach two poses,
/// save; checked beyond its transcript.
fn teach_session_goes_back_and_saves() -> Result<(), String> {
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/repl/teach");
    let t = transcript(&case)?;
    let must = [
        "DISTANCE(ROBOT, P1) = 0.",
        "D : REEL = (unassigned)",
        "taught: DEPLACER ROBOT A TRSF(",
    ];
    for m in must {
        if !t.contains(m) {
            return Err(format!("the transcript lacks `{m}`:\n{t}"));
        }
    }
    if t.matches("taught: ").count() != 2 {
        return Err(format!("two poses taught expected:\n{t}"));
    }
    Ok(())
}

/// Reads what the pty's master gives until `want` is seen anew (answering the
/// line editor's cursor position request), or the time is out.
fn read_until(
    master: &mut std::fs::File,
    seen: &mut String,
    want: &str,
    limit: Duration,
) -> Result<(), String> {
    let start = Instant::now();
    let mut buf = [0u8; 4096];
    // only what comes after what was seen before
    let from = seen.len();
    while !seen[from..].contains(want) {
        if start.elapsed() > limit {
            return Err(format!(
                "`{want}` not seen on the terminal; it shows:\n{seen:?}"
            ));
        }
        match master.read(&mut buf) {
            Ok(0) => return Err(format!("the terminal closed before `{want}`:\n{seen:?}")),
            Ok(n) => {
                let chunk = String::from_utf8_lossy(&buf[..n]);
                // the editor asks where the cursor is: column 1
                if chunk.contains("\x1b[6n") {
                    master.write_all(b"\x1b[1;1R").map_err(|e| e.to_string())?;
                }
                seen.push_str(&chunk);
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            // EIO: the child closed its side
            Err(e) => return Err(format!("{e} before `{want}`:\n{seen:?}")),
        }
    }
    Ok(())
}

/// A statement typed at the line editor on a pseudo-terminal, then `:quit`.
fn line_editor_on_a_terminal() -> Result<(), String> {
    use rustix::pty::{grantpt, openpt, ptsname, unlockpt, OpenptFlags};
    let master = openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY).map_err(|e| e.to_string())?;
    grantpt(&master).map_err(|e| e.to_string())?;
    unlockpt(&master).map_err(|e| e.to_string())?;
    rustix::termios::tcsetwinsize(
        &master,
        rustix::termios::Winsize {
            ws_row: 24,
            ws_col: 80,
            ws_xpixel: 0,
            ws_ypixel: 0,
        },
    )
    .map_err(|e| e.to_string())?;
    let name = ptsname(&master, Vec::new()).map_err(|e| e.to_string())?;
    let slave = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(name.to_string_lossy().as_ref())
        .map_err(|e| e.to_string())?;
    let cell = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    let work = tempfile::tempdir().map_err(|e| e.to_string())?;
    let mut child = lm()
        .current_dir(work.path())
        .env("TERM", "xterm")
        .arg("repl")
        .arg("--cell")
        .arg(&cell)
        .stdin(slave.try_clone().map_err(|e| e.to_string())?)
        .stdout(slave.try_clone().map_err(|e| e.to_string())?)
        .stderr(slave)
        .spawn()
        .map_err(|e| e.to_string())?;
    // a session that hangs is killed: the master's read then ends (EIO)
    let pid = child.id().to_string();
    let (done, watch) = std::sync::mpsc::channel::<()>();
    let watchdog = std::thread::spawn(move || {
        if watch.recv_timeout(Duration::from_secs(90)).is_err() {
            let _ = Command::new("kill").arg("-9").arg(&pid).status();
        }
    });
    let mut master = std::fs::File::from(master);
    let mut seen = String::new();
    let limit = Duration::from_secs(60);
    let result = (|| {
        read_until(&mut master, &mut seen, "lm> ", limit)?;
        // a line typed while the last one runs would be the editor's to
        // lose: each waits for the prompt
        master
            .write_all(b"ENTIER N; N := 6;\r")
            .map_err(|e| e.to_string())?;
        read_until(&mut master, &mut seen, "lm> ", limit)?;
        // completion: `ECRI` + Tab is ECRIRE
        master
            .write_all(b"ECRI\t N * 7;\r")
            .map_err(|e| e.to_string())?;
        read_until(&mut master, &mut seen, "42", limit)?;
        master.write_all(b":quit\r").map_err(|e| e.to_string())?;
        let start = Instant::now();
        loop {
            if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
                return if status.success() {
                    Ok(())
                } else {
                    Err(format!("lm repl ended with {status}:\n{seen:?}"))
                };
            }
            if start.elapsed() > limit {
                return Err(format!("lm repl did not end at :quit:\n{seen:?}"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    })();
    if result.is_err() {
        let _ = child.kill();
        let _ = child.wait();
    }
    let _ = done.send(());
    let _ = watchdog.join();
    result
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/repl");
    let dirs = golden::case_dirs(&root, "session.txt", 2);
    let mut tests: Vec<(String, golden::Test)> = vec![
        (
            "teach_session_goes_back_and_saves".to_string(),
            Box::new(teach_session_goes_back_and_saves),
        ),
        (
            "line_editor_on_a_terminal".to_string(),
            Box::new(line_editor_on_a_terminal),
        ),
    ];
    tests.extend(dirs.into_iter().map(|d| {
        let name = golden::name_of(&d);
        let test: golden::Test = Box::new(move || {
            let got = transcript(&d)?;
            golden::compare(&d.join("expected.txt"), &got, false)
        });
        (name, test)
    }));
    golden::run(tests)
}
