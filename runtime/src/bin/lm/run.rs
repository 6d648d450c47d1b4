//! `lm run (FILE.lm... | FILE.lmx) [options]`: compile and link on the fly,
//! or load an executable, then run it; runtime errors are reported as
//! `FILE:LINE:COL: error: MESSAGE` with the source line.

use crate::link::{link_inputs, read_input, Input};
use crate::operator::{KeyScript, TerminalKeys, TerminalPendant};
use crate::pace::Pacer;
use clap::{Args, ValueEnum};
use lm::cell::{Cell, CellOptions};
use lm::diagnostic::{Diagnostic, SourceMap, Span};
use lm::executive::checkpoint::{GatedOutput, LoggedPendant, ReplayStdin, Session};
use lm::executive::modfon::{RunMode, OPERATOR_STOP};
use lm::executive::trace::{Tee, Thinned, TraceCsv, TraceSink, PLOT_ROWS};
use lm::executive::Executive;
use lm::render;
use lm::vm::files::create_no_follow;
use lm::vm::{self, FilePolicy, Program, RunConfig, RuntimeError, StopFlag};
use serde_json::{json, Value};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Mode {
    Auto,
    Cycle,
    Line,
    Step,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Collisions {
    Error,
    Warn,
}

#[derive(Args)]
pub struct RunArgs {
    /// source files (one holds the PROGRAMME) or one executable (.lmx)
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// the cell file (robots, tools, objects; cell.md); default
    /// models/cells/default.toml
    #[arg(long, value_name = "CELL")]
    cell: Option<PathBuf>,
    /// the seed of every random draw (cell.md: the objects' uncertainty,
    /// the force and camera noise); default the cell's [executive] seed
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// write one CSV row per trajectory sample and robot (t, line, joints,
    /// joint speeds, pose)
    #[arg(long, value_name = "T.csv")]
    trace: Option<PathBuf>,
    /// write a JSON report of the run (status, errors, robots, motions)
    #[arg(long, value_name = "R.json")]
    report: Option<PathBuf>,
    /// draw the joints, their speeds and the path of each robot (SVG)
    #[arg(long, value_name = "P.svg")]
    plot: Option<PathBuf>,
    /// write a 3D replay of the run: one self-contained HTML file (the
    /// cell and the robots' motion, the TCP path, the collisions; play,
    /// pause, speed, time slider; no network)
    #[arg(long, value_name = "R.html")]
    replay: Option<PathBuf>,
    /// how the operator steps the run (MODFON): straight through (auto),
    /// or waiting for a key before each turn of a CYCLE (cycle), before
    /// each source line (line) or before each physical action: a motion,
    /// each segment of a VIA motion, a tool action (step); the keys a, c,
    /// l, s switch mode, q stops
    #[arg(long, value_enum, default_value_t = Mode::Auto)]
    mode: Mode,
    /// the operator's keys, one a line (a, c, l, s, q, or an empty line to
    /// go on); without it the keys are read from the terminal
    #[arg(long, value_name = "FILE")]
    keys: Option<PathBuf>,
    /// repeat each CYCLE N times (0: until stopped)
    #[arg(long, value_name = "N")]
    cycles: Option<u64>,
    /// end the run after S seconds of executive time
    #[arg(long, value_name = "S", default_value_t = 3600.0)]
    max_time: f64,
    /// run at the pace of the wall clock (the trace and report are those
    /// of an unpaced run)
    #[arg(long)]
    realtime: bool,
    /// with --realtime, run K times faster than the wall clock
    #[arg(long, value_name = "K")]
    speed: Option<f64>,
    /// a collision stops the run (error, the default) or is only reported
    /// (warn)
    #[arg(long, value_enum)]
    collisions: Option<Collisions>,
    /// the folder where relative file paths are taken
    #[arg(long = "files", value_name = "DIR")]
    files_dir: Option<PathBuf>,
    /// let the program open files anywhere
    #[arg(long)]
    allow_any_path: bool,
    /// when the run is stopped (the operator's q, Ctrl-C, SIGTERM,
    /// SIGHUP), write its context to FILE for --resume
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// go on with the run stopped with --checkpoint FILE (the same program
    /// files, cell and options): its trace and output from the stop on
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
}

/// Writes a report (serde_json: a non-finite number is `null`, never
/// invalid JSON; docs/decisions-executive.md).
fn write_json(path: &Path, value: &Value) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    text.push('\n');
    write_output(path, text.as_bytes())
}

/// Writes a whole output of the run, never through a symbolic link.
fn write_output(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = create_no_follow(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// The signals that stop a run (cli.md), with the names the report and
/// the message give them. The status of a stopped run is 128 + the number.
const STOP_SIGNALS: [(i32, &str); 3] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
    (signal_hook::consts::SIGHUP, "SIGHUP"),
];

/// From here on, SIGINT, SIGTERM and SIGHUP raise `stop` (with the
/// signal's number) instead of killing the process; a second one of them
/// kills it as if nothing were registered (a run stuck where the flag is
/// not polled, e.g. a LIRE waiting for its terminal, can still be ended).
fn stop_on_signals(stop: &StopFlag) -> std::io::Result<()> {
    let armed = Arc::new(std::sync::atomic::AtomicBool::new(false));
    for (sig, _) in STOP_SIGNALS {
        // in this order: the first signal finds `armed` false, then arms it
        signal_hook::flag::register_conditional_default(sig, Arc::clone(&armed))?;
        signal_hook::flag::register(sig, Arc::clone(&armed))?;
        signal_hook::flag::register_usize(sig, stop.shared(), sig as usize)?;
    }
    Ok(())
}

/// The `--mode` as the executive's.
fn mode_of(m: Mode) -> RunMode {
    match m {
        Mode::Auto => RunMode::Auto,
        Mode::Cycle => RunMode::Cycle,
        Mode::Line => RunMode::Line,
        Mode::Step => RunMode::Step,
    }
}

/// The name of stop code `code` (a signal number, or the operator's `q`).
fn signal_name(code: usize) -> &'static str {
    if code == OPERATOR_STOP {
        return "the operator (q)";
    }
    STOP_SIGNALS
        .iter()
        .find(|(s, _)| *s as usize == code)
        .map_or("a signal", |(_, n)| n)
}

/// The executive time a stopped run reached [s] (`Executive::time_reached`).
fn stop_time(e: &RuntimeError, exec: &Executive) -> f64 {
    exec.time_reached(e.time_s)
}

/// What the run's trace rows feed: the CSV file and the plot's rows.
#[derive(Default)]
struct RunTrace {
    /// `--checkpoint` / `--resume`: rows counted; before the resume point
    /// they feed only the whole run's pictures (plot, replay)
    gate: Option<Arc<Session>>,
    csv: Option<TraceCsv<BufWriter<File>>>,
    plot: Option<Thinned>,
    /// the replay's rows
    replay: Option<Thinned>,
    /// `--realtime`: each row waits for the wall clock
    pace: Option<Pacer>,
}

impl TraceSink for RunTrace {
    fn row(&mut self, row: &lm::executive::TraceRow) {
        if self.gate.as_ref().is_some_and(|g| !g.row()) {
            for t in [&mut self.plot, &mut self.replay].into_iter().flatten() {
                t.row(row);
            }
            if let Some(p) = &mut self.pace {
                p.restart_at(row.t);
            }
            return;
        }
        if let Some(p) = &mut self.pace {
            p.reach(row.t);
        }
        match (&mut self.csv, &mut self.plot) {
            (Some(c), Some(p)) => Tee(c, p).row(row),
            (Some(c), None) => c.row(row),
            (None, Some(p)) => p.row(row),
            (None, None) => {}
        }
        if let Some(r) = &mut self.replay {
            r.row(row);
        }
    }

    fn dilation(&mut self, t: f64, k: f64) {
        if let Some(p) = &mut self.pace {
            p.dilate(t, k);
        }
    }
}

/// The report of a program that did not compile: status `error`, its
/// errors, nothing run.
fn write_compile_report(path: &Path, errors: &[(u32, u32, String)]) -> std::io::Result<()> {
    let errors: Vec<Value> = errors
        .iter()
        .map(|(line, col, m)| json!({ "line": line, "column": col, "message": m }))
        .collect();
    write_json(
        path,
        &json!({
            "status": "error",
            "duration_s": 0,
            "errors": errors,
            "warnings": [],
            "collisions": [],
            "robots": [],
            "motions": [],
        }),
    )
}

/// The report's `errors` for a runtime error: one entry, or for a
/// deadlock one per waiting task (lm.md §9: each waiting line).
fn error_entries(e: &RuntimeError) -> Vec<Value> {
    match &e.kind {
        vm::ErrorKind::Deadlock { waits } if !waits.is_empty() => waits
            .iter()
            .map(|w| {
                json!({
                    "line": w.line,
                    "column": w.col,
                    "file": w.file,
                    "task": w.task,
                    "message": format!("deadlock: {}", w.what),
                })
            })
            .collect(),
        _ => vec![json!({ "line": e.line, "column": e.col, "message": e.kind.to_string() })],
    }
}

fn write_report(
    path: &Path,
    result: &Result<vm::RunSummary, RuntimeError>,
    stopped_by: Option<usize>,
    exec: &Executive,
) -> std::io::Result<()> {
    let resumed = exec.checkpoint.as_ref().and_then(|s| s.resumed_at());
    let (status, duration, instructions, errors) = match result {
        Ok(s) => ("ok", s.time_s, Some(s.instructions), vec![]),
        // a stop is no error of the program: where it was is in `stopped`
        Err(e) if stopped_by.is_some() => ("stopped", stop_time(e, exec), None, vec![]),
        Err(e) => ("error", e.time_s, None, error_entries(e)),
    };
    let robots: Vec<Value> = exec
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut v = json!({
                "name": r.name,
                "moves": r.moves,
                "path_mm": r.path_mm,
                "max_joint_speed_ratio": r.max_speed_ratio,
                "max_joint_acc_ratio": r.max_acc_ratio,
                "max_tracking_error": r.max_tracking_error,
                "peak_joint_torques": r.peak_torque,
            });
            clearance_json(&mut v, exec.contacts.robot_clearance(i), "min_clearance_mm");
            v
        })
        .collect();
    let warnings: Vec<Value> = exec
        .warnings
        .iter()
        .map(|w| json!({ "line": w.line, "column": 1, "message": w.message }))
        .collect();
    let mut report = serde_json::Map::new();
    report.insert("status".into(), json!(status));
    if let (Some(code), Err(e)) = (stopped_by, result) {
        let by = if code == OPERATOR_STOP {
            json!({ "key": "q", "line": e.line, "column": e.col })
        } else {
            json!({ "signal": signal_name(code), "line": e.line, "column": e.col })
        };
        report.insert("stopped".into(), by);
    }
    report.insert("duration_s".into(), json!(duration));
    if let Some(n) = instructions {
        report.insert("instructions".into(), json!(n));
    }
    report.insert("errors".into(), json!(errors));
    report.insert("warnings".into(), json!(warnings));
    let collisions: Vec<Value> = exec
        .contacts
        .events
        .iter()
        .map(|c| json!({ "t": c.t, "line": c.line, "a": c.a, "b": c.b }))
        .collect();
    report.insert("collisions".into(), json!(collisions));
    report.insert("robots".into(), json!(robots));
    // where the cell's objects are at the end, and who holds them
    let world = &exec.contacts.world;
    let objects: Vec<Value> = (0..world.solids.len())
        .filter_map(|id| {
            let held = world.holder(id);
            // an object of several pieces is reported once, by its first
            let shown = !world.is_later_piece(id);
            (shown && (world.is_fixed(id) || held.is_some())).then(|| {
                let s = &world.solids[id];
                json!({
                    "name": s.name,
                    "pose": lm::math::trsf_params(&world.pose(id)),
                    "held_by": held.map(|r| r + 1),
                })
            })
        })
        .collect();
    report.insert("objects".into(), json!(objects));
    if let Some(p) = resumed {
        // the one field a resumed run's report has that the uninterrupted
        // run's has not
        report.insert(
            "resumed_at".into(),
            json!({ "t": p.t, "file": p.file, "line": p.line, "column": p.column }),
        );
    }
    let mut out = BufWriter::new(create_no_follow(path)?);
    serde_json::to_writer_pretty(
        &mut out,
        &Report {
            rest: &report,
            motions: Motions(exec),
        },
    )
    .map_err(std::io::Error::other)?;
    out.write_all(b"\n")?;
    out.flush()
}

/// The report: `rest` and `motions`, keys in serde_json's sorted order
/// (the bytes a whole `Value` would give).
struct Report<'a> {
    rest: &'a serde_json::Map<String, Value>,
    motions: Motions<'a>,
}

impl serde::Serialize for Report<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.rest.len() + 1))?;
        let mut motions = Some(&self.motions);
        for (k, v) in self.rest {
            if k.as_str() > "motions" {
                if let Some(x) = motions.take() {
                    m.serialize_entry("motions", x)?;
                }
            }
            m.serialize_entry(k, v)?;
        }
        if let Some(x) = motions {
            m.serialize_entry("motions", x)?;
        }
        m.end()
    }
}

/// The report's `motions`, each made as it is written: a long run has
/// tens of thousands, and a whole `Value` tree of them costs ~2 kB each.
struct Motions<'a>(&'a Executive);

impl serde::Serialize for Motions<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let exec = self.0;
        s.collect_seq(exec.motions.iter().enumerate().map(|(i, m)| {
            let mut v = json!({
                "robot": m.robot,
                "line": m.line,
                "kind": m.kind.to_string(),
                "start_s": m.start_s,
                "planned_s": m.planned_s,
                "end_s": m.end_s,
                "stopped_by": m.stopped_by,
            });
            clearance_json(&mut v, exec.contacts.motion_clearance(i), "clearance_mm");
            v
        }))
    }
}

/// The clearance `key` [mm] and the two bodies it was measured between
/// (null and none when nothing was measured).
fn clearance_json(v: &mut Value, c: Option<lm::executive::contacts::ClearanceRecord>, key: &str) {
    let (d, bodies) = match c {
        Some(c) => (json!(c.distance), json!([c.a, c.b])),
        None => (Value::Null, json!([])),
    };
    if let Value::Object(m) = v {
        m.insert(key.to_string(), d);
        m.insert("clearance_bodies".to_string(), bodies);
    }
}

/// Whether `out` can take an output of the run: not a directory nor any
/// other non-regular file, not one of `inputs`, and writable (opened
/// without truncating; a file that did not exist is left created).
fn check_output(out: &Path, inputs: &[PathBuf]) -> Result<(), String> {
    // the entry itself: a link (dangling or not) could send the output
    // anywhere, over anything
    if std::fs::symlink_metadata(out).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err("it is a symbolic link (outputs are never written through one)".into());
    }
    if let Ok(meta) = std::fs::metadata(out) {
        if meta.is_dir() {
            return Err("it is a directory".into());
        }
        if !meta.is_file() {
            return Err("it is not a regular file".into());
        }
        if let Ok(real) = std::fs::canonicalize(out) {
            for i in inputs {
                if std::fs::canonicalize(i).is_ok_and(|r| r == real) {
                    return Err(format!("it is the program's input {}", i.display()));
                }
            }
        }
    }
    use std::os::unix::fs::OpenOptionsExt;
    let existed = std::fs::symlink_metadata(out).is_ok();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .custom_flags(libc::O_NOFOLLOW)
        .open(out)
        .map(drop)
        .map_err(|e| e.to_string())?;
    // the probe leaves nothing behind: a program that then fails to compile
    // must not leave an empty trace or report for a reader to trip on
    if !existed {
        let _ = std::fs::remove_file(out);
    }
    Ok(())
}

/// The runtime error as a diagnostic on its source line, when the source
/// can be read; else just the first line.
fn render_runtime(e: &RuntimeError) -> String {
    let help = e.kind.help();
    let mut first = format!("{}:{}:{}: error: {}\n", e.file, e.line, e.col, e.kind);
    if let Some(h) = &help {
        first.push_str(&format!("help: {h}\n"));
    }
    // The name comes from the executable: a FIFO or a device there would
    // block or never end, so only a regular file is opened.
    let Some(text) = std::fs::metadata(&e.file)
        .ok()
        .filter(|m| m.is_file())
        .and_then(|_| std::fs::read_to_string(&e.file).ok())
    else {
        return first;
    };
    let mut map = SourceMap::new();
    let id = map.add(e.file.clone(), text);
    let f = map.get(id);
    let Some(&start) = f.line_starts().get(e.line.saturating_sub(1) as usize) else {
        return first;
    };
    let line_text = &f.text[start as usize..];
    let off: usize = line_text
        .chars()
        .take(e.col.saturating_sub(1) as usize)
        .map(char::len_utf8)
        .sum();
    let begin = start as usize + off;
    let end = begin + f.text[begin..].find([';', '\n']).unwrap_or(0);
    let mut d = Diagnostic::error(Span::new(id, begin, end.max(begin)), e.kind.to_string());
    if let Some(h) = help {
        d = d.with_note(format!("help: {h}"));
    }
    render::human(&map, &[d])
}

pub fn run(args: RunArgs) -> ExitCode {
    // NaN is refused too
    if args.max_time.is_nan() || args.max_time <= 0.0 {
        eprintln!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(2);
    }
    if let Some(k) = args.speed {
        if !(k.is_finite() && k > 0.0) {
            eprintln!("error: --speed must be a positive number (K times real time)");
            return ExitCode::from(2);
        }
        if !args.realtime {
            eprintln!("error: --speed K paces a --realtime run");
            eprintln!("help: add --realtime");
            return ExitCode::from(2);
        }
    }
    use std::io::IsTerminal;
    if args.mode != Mode::Auto && args.keys.is_none() && !std::io::stdin().is_terminal() {
        eprintln!(
            "error: --mode {} waits for the operator's keys, and standard input is not a terminal",
            mode_of(args.mode).name()
        );
        eprintln!("help: give the keys in a file: --keys FILE (one a line: a, c, l, s, q, or an empty line to go on)");
        return ExitCode::from(2);
    }
    // the keys are checked before anything runs
    // (a script is checked in the automatic mode too, which never reads it)
    let keys: Option<Box<dyn lm::executive::modfon::Keys>> = match (&args.keys, args.mode) {
        (Some(k), mode) => match KeyScript::load(k) {
            Ok(s) => {
                (mode != Mode::Auto).then(|| Box::new(s) as Box<dyn lm::executive::modfon::Keys>)
            }
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        },
        (None, Mode::Auto) => None,
        (None, _) => match TerminalKeys::open() {
            Ok(t) => Some(Box::new(t)),
            Err(m) => {
                eprintln!("error: {m}");
                return ExitCode::from(1);
            }
        },
    };
    if let Some(p) = args
        .files
        .iter()
        .find(|p| p.extension().is_some_and(|e| e == "lmo" || e == "lml"))
    {
        eprintln!(
            "{}: error: `lm run` takes one executable (.lmx) or source files (.lm), not an object or a library",
            p.display()
        );
        eprintln!(
            "help: link it first: lm link {} -o PROGRAM.lmx",
            p.display()
        );
        return ExitCode::from(1);
    }
    // Before anything runs (its side effects included): every output can
    // be written and is none of the program's inputs.
    let resume = match &args.resume {
        Some(r) => match crate::resume::load(r) {
            Ok(c) => Some(c),
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        },
        None => None,
    };
    for (what, out) in [
        ("trace", &args.trace),
        ("report", &args.report),
        ("plot", &args.plot),
        ("replay", &args.replay),
        ("checkpoint", &args.checkpoint),
    ] {
        if let Some(out) = out {
            if let Err(m) = check_output(out, &args.files) {
                eprintln!("{}: error: cannot write the {what}: {m}", out.display());
                return ExitCode::from(1);
            }
        }
    }
    // the cell first: its channel names are constants of the program
    let cell_file = crate::default_cell::cell_or_default(args.cell.as_ref());
    let mut cell = match Cell::load(&cell_file, &CellOptions::from_env()) {
        Ok(c) => {
            // remarks of the loading (default flange, skipped visual meshes)
            for n in &c.notes {
                eprintln!("note: {n}");
            }
            c
        }
        Err(e) => {
            eprint!("{}", lm::render::cell_error(&e));
            return ExitCode::from(1);
        }
    };
    // --seed replaces the cell's: every draw of the run comes from it
    if let Some(seed) = args.seed {
        cell.executive.seed = seed;
    }
    let is_exe = args.files.len() == 1 && args.files[0].extension().is_some_and(|e| e == "lmx");
    let exe = if is_exe {
        match read_input(&args.files[0]) {
            Ok(Input::Executable(x)) => x,
            Ok(_) => {
                eprintln!(
                    "{}: error: not an executable (.lmx)",
                    args.files[0].display()
                );
                return ExitCode::from(1);
            }
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        }
    } else {
        let opts = crate::compile::options_for_cell(&cell);
        let objects = match crate::compile::objects_or_errors(&args.files, &opts) {
            Ok(o) => o,
            Err(errors) => {
                // the run never started, but a pipeline reading the report
                // still learns why
                if let Some(r) = &args.report {
                    if let Err(e) = write_compile_report(r, &errors) {
                        eprintln!("{}: error: cannot write the report: {e}", r.display());
                    }
                }
                return ExitCode::from(1);
            }
        };
        match link_inputs(&objects, &[]) {
            Ok(x) => x,
            Err(c) => return c,
        }
    };
    let fingerprint = if args.checkpoint.is_some() || resume.is_some() {
        let settings = crate::resume::RunSettings {
            seed: cell.executive.seed,
            cycles: args.cycles,
            max_time: args.max_time,
            warn_collisions: args.collisions == Some(Collisions::Warn),
            files_dir: args.files_dir.as_deref(),
            allow_any_path: args.allow_any_path,
        };
        match crate::resume::fingerprint(&args.files, &exe, &cell_file, &cell, &settings) {
            Ok(f) => Some(f),
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        }
    } else {
        None
    };
    if let (Some(cp), Some(now), Some(path)) = (&resume, &fingerprint, &args.resume) {
        if let Err(m) = cp.fingerprint.compare(now) {
            eprintln!("{}: error: cannot resume: {m}", path.display());
            if let Some(h) = m.help() {
                eprintln!("help: {h}");
            }
            return ExitCode::from(1);
        }
    }
    let program = match Program::load(&exe) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}: error: {e}", args.files[0].display());
            return ExitCode::from(1);
        }
    };
    let program_dir = args.files[0]
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        })
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let mut exec = Executive::for_cell(&cell);
    // the rows go to the file as they are made, and the plot keeps a
    // bounded sample of them: a long run never holds its trace
    exec.record_trace = false;
    let run_trace = Arc::new(Mutex::new(RunTrace::default()));
    if let Some(t) = &args.trace {
        let joints = exec.robots.iter().map(|r| r.q.len()).max().unwrap_or(0);
        let csv = create_no_follow(t)
            .and_then(|f| TraceCsv::new(BufWriter::with_capacity(1 << 16, f), joints));
        match csv {
            Ok(c) => lock(&run_trace).csv = Some(c),
            Err(e) => {
                eprintln!("{}: error: cannot write the trace: {e}", t.display());
                return ExitCode::from(1);
            }
        }
    }
    if args.plot.is_some() {
        lock(&run_trace).plot = Some(Thinned::new(PLOT_ROWS));
    }
    // the world as the run starts: the replay's first frame
    let replay_start = args
        .replay
        .as_ref()
        .map(|_| lm::replay::Start::of(&exec.contacts.world));
    if args.replay.is_some() {
        lock(&run_trace).replay = Some(Thinned::new(lm::replay::REPLAY_ROWS));
    }
    if args.realtime {
        lock(&run_trace).pace = Some(Pacer::new(args.speed.unwrap_or(1.0)));
    }
    if let Some(keys) = keys {
        exec.modfon = Some(lm::executive::modfon::Modfon::new(mode_of(args.mode), keys));
    }
    // --checkpoint / --resume: the session that counts where the run is,
    // logs what it reads and, resuming, replays it up to the stop point
    let session = fingerprint.is_some().then(|| {
        Arc::new(Session::new(
            exec.stop.clone(),
            resume.as_ref(),
            exec.modfon.is_some(),
        ))
    });
    if let Some(s) = &session {
        exec.checkpoint = Some(Arc::clone(s));
        lock(&run_trace).gate = Some(Arc::clone(s));
        crate::resume::log_process_channels(&mut exec, &cell, s);
    }
    if args.trace.is_some()
        || args.plot.is_some()
        || args.replay.is_some()
        || args.realtime
        || session.is_some()
    {
        exec.trace_sink = Some(Box::new(Arc::clone(&run_trace)));
    }
    if cell.manual.jog == lm::cell::Jog::Terminal {
        let terminal: Box<dyn lm::executive::manual::Pendant> = Box::new(TerminalPendant::new());
        exec.pendant = Some(match &session {
            Some(s) => Box::new(LoggedPendant::new(terminal, Arc::clone(s))),
            None => terminal,
        });
    }
    exec.max_time = args.max_time;
    if args.collisions == Some(Collisions::Warn) {
        exec.contacts.on_contact = lm::executive::contacts::OnContact::Warn;
    }
    let config = RunConfig {
        max_time: args.max_time,
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        cycles: args.cycles,
        files: FilePolicy {
            program_dir,
            files_dir: args.files_dir.clone(),
            allow_any_path: args.allow_any_path,
            overlay: None,
        },
    };
    let stdin = std::io::stdin();
    let mut input: Box<dyn std::io::BufRead> = match &session {
        Some(s) => Box::new(ReplayStdin::new(
            resume
                .as_ref()
                .map_or_else(Vec::new, |c| c.inputs.stdin.clone()),
            stdin.lock(),
            Arc::clone(s),
        )),
        None => Box::new(stdin.lock()),
    };
    let stdout = std::io::stdout();
    // an operator stepping the run (or jogging at the terminal) sees each
    // ECRIRE line as it is written, between the places where the run waited
    let operated = exec.modfon.is_some() || cell.manual.jog == lm::cell::Jog::Terminal;
    let mut output: Box<dyn Write> = if operated {
        Box::new(std::io::LineWriter::new(stdout.lock()))
    } else {
        Box::new(std::io::BufWriter::new(stdout.lock()))
    };
    if let Some(s) = &session {
        // counted and, before the resume point, muted (before the buffer:
        // what is counted is what the program wrote)
        output = Box::new(GatedOutput::new(output, Arc::clone(s)));
    }
    if let Err(e) = stop_on_signals(&exec.stop) {
        eprintln!("error: cannot take SIGINT, SIGTERM and SIGHUP: {e}");
        return ExitCode::from(1);
    }
    let result = vm::run_with(&program, &config, &mut input, &mut output, &mut exec);
    // the run's last stretch (after its last sample) is paced too
    if let Some(p) = &mut lock(&run_trace).pace {
        let end = match &result {
            Ok(s) => s.time_s,
            Err(e) => stop_time(e, &exec),
        };
        p.reach(end);
    }
    // a stop that ended the run (one after its end changes nothing)
    let stopped = match &result {
        Err(_) => exec.stop.raised(),
        Ok(_) => None,
    };
    let mut status_override = None;
    if let (Some(s), Some(path)) = (&session, &args.resume) {
        // stopped again before the resume point: nothing to check yet
        if stopped.is_none() || s.live() {
            if let Err(m) = s.check_resumed() {
                eprintln!("{}: error: {m}", path.display());
                status_override = Some(ExitCode::from(1));
            }
        }
    }
    if let (Some(s), Some(path), Some(code), Err(e), Some(f)) =
        (&session, &args.checkpoint, stopped, &result, &fingerprint)
    {
        let cp = s.checkpoint(
            f.clone(),
            code,
            (&e.file, e.line, e.col),
            stop_time(e, &exec),
        );
        match write_output(path, cp.to_text().as_bytes()) {
            Ok(()) => eprintln!(
                "note: the run's context is in {0}: `lm run … --resume {0}` goes on from {1}:{2}",
                path.display(),
                cp.stop.file,
                cp.stop.line
            ),
            Err(err) => {
                eprintln!(
                    "{}: error: cannot write the checkpoint: {err}",
                    path.display()
                );
                status_override = Some(ExitCode::from(1));
            }
        }
    }
    if let (Some(path), None) = (&args.checkpoint, stopped) {
        eprintln!(
            "note: the run was not stopped: no checkpoint was written to {}",
            path.display()
        );
    }
    let _ = output.flush();
    drop(output);
    for w in &exec.warnings {
        // a path motion's warning knows its line, not its file: the
        // program's first file (where a one-file program's lines are)
        let file = if w.file.is_empty() {
            args.files[0].display().to_string()
        } else {
            w.file.clone()
        };
        eprintln!("{}:{}:1: warning: {}", file, w.line, w.message);
    }
    if exec.contacts.on_contact == lm::executive::contacts::OnContact::Warn {
        // the executive knows the line of a contact, not its file: the
        // program's first file (where a one-file program's lines are)
        for c in &exec.contacts.events {
            eprintln!(
                "{}:{}:1: warning: collision of {} with {} at t = {:.4} s",
                args.files[0].display(),
                c.line,
                c.a,
                c.b,
                c.t
            );
        }
    }
    if let Some(r) = &args.report {
        if let Err(e) = write_report(r, &result, stopped, &exec) {
            eprintln!("{}: error: cannot write the report: {e}", r.display());
        }
    }
    drop(exec.trace_sink.take());
    let RunTrace {
        csv, plot, replay, ..
    } = std::mem::take(&mut *lock(&run_trace));
    if let (Some(t), Some(csv)) = (&args.trace, csv) {
        if let Err(e) = csv.finish() {
            eprintln!("{}: error: cannot write the trace: {e}", t.display());
        }
    }
    if let (Some(p), Some(rows)) = (&args.plot, plot) {
        match lm::plot::svg(&rows.into_rows(), &lm::plot::PlotOptions::of_cell(&cell)) {
            Ok(text) => {
                if let Err(e) = write_output(p, text.as_bytes()) {
                    eprintln!("{}: error: cannot write the plot: {e}", p.display());
                }
            }
            Err(e) => eprintln!("{}: error: {e}", p.display()),
        }
    }
    // a run that failed or was stopped: its replay up to there
    if let (Some(p), Some(rows), Some(start)) = (&args.replay, replay, &replay_start) {
        let scene = lm::replay::scene(
            &cell,
            &exec,
            start,
            &rows.into_rows(),
            &lm::replay::SceneOptions::default(),
        );
        let title = args.files[0].display().to_string();
        if let Err(e) = write_output(p, lm::replay::html(&scene, &title).as_bytes()) {
            eprintln!("{}: error: cannot write the replay: {e}", p.display());
        }
    }
    if let Some(code) = status_override {
        return code;
    }
    match (result, stopped) {
        (Ok(_), _) => ExitCode::SUCCESS,
        (Err(e), Some(OPERATOR_STOP)) => {
            eprintln!(
                "{}:{}:{}: note: the run was stopped by the operator (q) at t = {} s; its trace and report go up to there",
                e.file,
                e.line,
                e.col,
                stop_time(&e, &exec)
            );
            ExitCode::SUCCESS
        }
        (Err(e), Some(code)) => {
            eprintln!(
                "{}:{}:{}: note: the run was stopped by {} at t = {} s; its trace and report go up to there",
                e.file,
                e.line,
                e.col,
                signal_name(code),
                stop_time(&e, &exec)
            );
            ExitCode::from((128 + code).min(255) as u8)
        }
        (Err(e), None) => {
            eprint!("{}", render_runtime(&e));
            ExitCode::from(1)
        }
    }
}

/// The run's trace sinks (a poisoned lock still holds them: the rows are
/// written, whatever panicked).
fn lock(t: &Mutex<RunTrace>) -> std::sync::MutexGuard<'_, RunTrace> {
    t.lock().unwrap_or_else(|p| p.into_inner())
}
