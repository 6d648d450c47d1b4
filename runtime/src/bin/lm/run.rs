//! `lm run (FILE.lm... | FILE.lmx) [options]`: compile and link on the fly,
//! or load an executable, then run it; runtime errors are reported as
//! `FILE:LINE:COL: error: MESSAGE` with the source line.

use crate::link::{link_inputs, read_input, Input};
use clap::{Args, ValueEnum};
use lm::cell::{Cell, CellOptions};
use lm::diagnostic::{Diagnostic, SourceMap, Span};
use lm::executive::Executive;
use lm::render;
use lm::vm::{self, FilePolicy, Program, RunConfig, RuntimeError};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    #[arg(long)]
    cell: Option<PathBuf>,
    #[arg(long)]
    seed: Option<u64>,
    #[arg(long)]
    trace: Option<PathBuf>,
    /// write a JSON report of the run
    #[arg(long)]
    report: Option<PathBuf>,
    #[arg(long)]
    plot: Option<PathBuf>,
    #[arg(long)]
    replay: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Mode::Auto)]
    mode: Mode,
    #[arg(long)]
    keys: Option<PathBuf>,
    /// repeat each CYCLE N times (0: until stopped)
    #[arg(long)]
    cycles: Option<u64>,
    /// end the run after S seconds of executive time
    #[arg(long, default_value_t = 3600.0)]
    max_time: f64,
    #[arg(long)]
    realtime: bool,
    #[arg(long)]
    speed: Option<f64>,
    #[arg(long, value_enum)]
    collisions: Option<Collisions>,
    /// the folder where relative file paths are taken
    #[arg(long = "files", value_name = "DIR")]
    files_dir: Option<PathBuf>,
    /// let the program open files anywhere
    #[arg(long)]
    allow_any_path: bool,
}

/// Options that need the cell and the motion executive.
fn unavailable(a: &RunArgs) -> Option<&'static str> {
    if a.replay.is_some() {
        Some("--replay")
    } else if a.mode != Mode::Auto {
        Some("--mode")
    } else if a.keys.is_some() {
        Some("--keys")
    } else if a.realtime {
        Some("--realtime")
    } else if a.speed.is_some() {
        Some("--speed")
    } else {
        None
    }
}

fn json_str(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// The report of a program that did not compile: status `error`, its
/// errors, nothing run.
fn write_compile_report(path: &Path, errors: &[(u32, u32, String)]) -> std::io::Result<()> {
    let errors: Vec<String> = errors
        .iter()
        .map(|(line, col, m)| {
            format!(
                "{{ \"line\": {line}, \"column\": {col}, \"message\": {} }}",
                json_str(m)
            )
        })
        .collect();
    std::fs::write(
        path,
        format!(
            "{{ \"status\": \"error\", \"duration_s\": 0, \"errors\": [{}], \"warnings\": [], \"collisions\": [],\n  \"robots\": [],\n  \"motions\": [] }}\n",
            errors.join(", ")
        ),
    )
}

fn write_report(
    path: &Path,
    result: &Result<vm::RunSummary, RuntimeError>,
    exec: &Executive,
) -> std::io::Result<()> {
    let (status, duration, instructions, errors) = match result {
        Ok(s) => ("ok", s.time_s, Some(s.instructions), String::new()),
        Err(e) => (
            "error",
            e.time_s,
            None,
            format!(
                "{{ \"line\": {}, \"column\": {}, \"message\": {} }}",
                e.line,
                e.col,
                json_str(&e.kind.to_string())
            ),
        ),
    };
    let robots: Vec<String> = exec
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let peaks: Vec<String> = r.peak_torque.iter().map(|t| format!("{t}")).collect();
            let clearance = clearance_json(exec.contacts.robot_clearance(i), "min_clearance_mm");
            format!(
                "{{ \"name\": {}, \"moves\": {}, \"path_mm\": {}, \"max_joint_speed_ratio\": {}, \"max_joint_acc_ratio\": {}, \"max_tracking_error\": {}, \"peak_joint_torques\": [{}], {clearance} }}",
                json_str(&r.name),
                r.moves,
                r.path_mm,
                r.max_speed_ratio,
                r.max_acc_ratio,
                r.max_tracking_error,
                peaks.join(", ")
            )
        })
        .collect();
    let warnings: Vec<String> = exec
        .warnings
        .iter()
        .map(|w| {
            format!(
                "{{ \"line\": {}, \"column\": 1, \"message\": {} }}",
                w.line,
                json_str(&w.message)
            )
        })
        .collect();
    let warnings = warnings.join(", ");
    let motions: Vec<String> = exec
        .motions
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let clearance = clearance_json(exec.contacts.motion_clearance(i), "clearance_mm");
            format!(
                "{{ \"robot\": {}, \"line\": {}, \"kind\": \"{}\", \"start_s\": {}, \"planned_s\": {}, \"end_s\": {}, \"stopped_by\": {}, {clearance} }}",
                m.robot,
                m.line,
                m.kind,
                m.start_s,
                m.planned_s,
                m.end_s,
                m.stopped_by.map_or("null".to_string(), |l| l.to_string())
            )
        })
        .collect();
    let collisions: Vec<String> = exec
        .contacts
        .events
        .iter()
        .map(|c| {
            format!(
                "{{ \"t\": {}, \"line\": {}, \"a\": {}, \"b\": {} }}",
                c.t,
                c.line,
                json_str(&c.a),
                json_str(&c.b)
            )
        })
        .collect();
    let collisions = collisions.join(", ");
    let text = format!(
        "{{ \"status\": \"{status}\", \"duration_s\": {duration},{} \"errors\": [{errors}], \"warnings\": [{warnings}], \"collisions\": [{collisions}],\n  \"robots\": [{}],\n  \"motions\": [\n    {}\n  ] }}\n",
        instructions.map_or(String::new(), |n| format!(" \"instructions\": {n},")),
        robots.join(", "),
        motions.join(",\n    ")
    );
    std::fs::write(path, text)
}

/// `--trace`: one row per trajectory sample and robot (cli.md).
/// `"key": mm, "clearance_bodies": [a, b]` (null and [] when nothing was
/// measured).
fn clearance_json(c: Option<lm::executive::contacts::ClearanceRecord>, key: &str) -> String {
    match c {
        Some(c) => format!(
            "\"{key}\": {}, \"clearance_bodies\": [{}, {}]",
            c.distance,
            json_str(&c.a),
            json_str(&c.b)
        ),
        None => format!("\"{key}\": null, \"clearance_bodies\": []"),
    }
}

fn write_trace(path: &Path, exec: &Executive) -> std::io::Result<()> {
    let n = exec.robots.iter().map(|r| r.q.len()).max().unwrap_or(0);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut head = String::from("t,robot,line,segment");
    for p in ["q", "qd"] {
        for j in 1..=n {
            head.push_str(&format!(",{p}{j}"));
        }
    }
    head.push_str(",x,y,z,psi,theta,phi");
    writeln!(out, "{head}")?;
    for r in &exec.trace {
        write!(out, "{},{},{},{}", r.t, r.robot, r.line, r.segment)?;
        for v in [&r.q, &r.qd] {
            for j in 0..n {
                match v.get(j) {
                    Some(x) => write!(out, ",{x}")?,
                    None => write!(out, ",")?,
                }
            }
        }
        for x in r.pose {
            write!(out, ",{x}")?;
        }
        writeln!(out)?;
    }
    out.flush()
}

/// The cell file: `--cell`, else `models/cells/default.toml` from the
/// working directory, else the one of this source tree.
fn cell_path(a: &RunArgs) -> PathBuf {
    if let Some(c) = &a.cell {
        return c.clone();
    }
    let local = PathBuf::from("models/cells/default.toml");
    if local.exists() {
        return local;
    }
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/cells/default.toml"
    ))
}

/// The runtime error as a diagnostic on its source line, when the source
/// can be read; else just the first line.
fn render_runtime(e: &RuntimeError) -> String {
    let first = format!("{}:{}:{}: error: {}\n", e.file, e.line, e.col, e.kind);
    let Ok(text) = std::fs::read_to_string(&e.file) else {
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
    let end = begin
        + f.text[begin..]
            .find(|c: char| c == ';' || c == '\n')
            .unwrap_or(0);
    let d = Diagnostic::error(Span::new(id, begin, end.max(begin)), e.kind.to_string());
    render::human(&map, &[d])
}

pub fn run(args: RunArgs) -> ExitCode {
    if let Some(opt) = unavailable(&args) {
        eprintln!("error: {opt} is not available in this build (the cell and the motion executive are not part of it yet)");
        return ExitCode::from(1);
    }
    if !(args.max_time > 0.0) {
        eprintln!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(2);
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
        let objects = match crate::compile::objects_or_errors(&args.files) {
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
    let cell_file = cell_path(&args);
    let cell = match Cell::load(&cell_file, &CellOptions::from_env()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{}: error: {e}", cell_file.display());
            return ExitCode::from(1);
        }
    };
    let mut exec = Executive::for_cell(&cell);
    exec.record_trace = args.trace.is_some() || args.plot.is_some();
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
        },
        ..RunConfig::default()
    };
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let stdout = std::io::stdout();
    let mut output = std::io::BufWriter::new(stdout.lock());
    let result = vm::run_with(&program, &config, &mut input, &mut output, &mut exec);
    let _ = output.flush();
    drop(output);
    for w in &exec.warnings {
        eprintln!("{}:{}:1: warning: {}", w.file, w.line, w.message);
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
        if let Err(e) = write_report(r, &result, &exec) {
            eprintln!("{}: error: cannot write the report: {e}", r.display());
        }
    }
    if let Some(t) = &args.trace {
        if let Err(e) = write_trace(t, &exec) {
            eprintln!("{}: error: cannot write the trace: {e}", t.display());
        }
    }
    if let Some(p) = &args.plot {
        match lm::plot::svg(&exec.trace) {
            Ok(text) => {
                if let Err(e) = std::fs::write(p, text) {
                    eprintln!("{}: error: cannot write the plot: {e}", p.display());
                }
            }
            Err(e) => eprintln!("{}: error: {e}", p.display()),
        }
    }
    match result {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprint!("{}", render_runtime(&e));
            ExitCode::from(1)
        }
    }
}
