//! `lm run (FILE.lm... | FILE.lmx) [options]`: compile and link on the fly,
//! or load an executable, then run it; runtime errors are reported as
//! `FILE:LINE:COL: error: MESSAGE` with the source line.

use crate::link::{link_inputs, read_input, Input};
use crate::render;
use clap::{Args, ValueEnum};
use lm::diagnostic::{Diagnostic, SourceMap, Span};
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
    if a.cell.is_some() {
        Some("--cell")
    } else if a.trace.is_some() {
        Some("--trace")
    } else if a.plot.is_some() {
        Some("--plot")
    } else if a.replay.is_some() {
        Some("--replay")
    } else if a.mode != Mode::Auto {
        Some("--mode")
    } else if a.keys.is_some() {
        Some("--keys")
    } else if a.realtime {
        Some("--realtime")
    } else if a.speed.is_some() {
        Some("--speed")
    } else if a.collisions.is_some() {
        Some("--collisions")
    } else {
        None
    }
}

fn json_str(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

fn write_report(path: &Path, result: &Result<vm::RunSummary, RuntimeError>) -> std::io::Result<()> {
    let text = match result {
        Ok(s) => format!(
            "{{ \"status\": \"ok\", \"duration_s\": {}, \"instructions\": {}, \"errors\": [], \"warnings\": [], \"collisions\": [], \"robots\": [], \"motions\": [] }}\n",
            s.time_s, s.instructions
        ),
        Err(e) => format!(
            "{{ \"status\": \"error\", \"duration_s\": {}, \"errors\": [ {{ \"line\": {}, \"column\": {}, \"message\": {} }} ], \"warnings\": [], \"collisions\": [], \"robots\": [], \"motions\": [] }}\n",
            e.time_s,
            e.line,
            e.col,
            json_str(&e.kind.to_string())
        ),
    };
    std::fs::write(path, text)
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
        let objects = match crate::compile::objects_of(&args.files) {
            Ok(o) => o,
            Err(c) => return c,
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
    let config = RunConfig {
        max_time: args.max_time,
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
    let result = vm::run(&program, &config, &mut input, &mut output);
    let _ = output.flush();
    drop(output);
    if let Some(r) = &args.report {
        if let Err(e) = write_report(r, &result) {
            eprintln!("{}: error: cannot write the report: {e}", r.display());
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
