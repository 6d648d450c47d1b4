//! The checkers of `.lmg` and `.lmt` files, `lmgeo` and `lmtraj`, run on
//! a copy of the buffer: their crates use `lm`, so `lm` cannot link them
//! (a dependency cycle); their `FILE:LINE:COL: severity: message` lines
//! are read back as diagnostics.

use super::analysis::Doc;
use super::text::{position_of_line_col, LineIndex};
use lsp_types::{Diagnostic, DiagnosticSeverity, Position, Range};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A checker past this much wall time is stopped (a `.lmt` plans the whole
/// motion; the editor must not wait for ever).
const TIMEOUT: Duration = Duration::from_secs(20);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    Geo,
    Traj,
}

impl Tool {
    fn program(self) -> &'static str {
        match self {
            Tool::Geo => "lmgeo",
            Tool::Traj => "lmtraj",
        }
    }
}

/// Where the checkers are: beside the running `lm`, else on `PATH`.
#[derive(Clone, Debug, Default)]
pub struct Tools {
    pub lmgeo: Option<PathBuf>,
    pub lmtraj: Option<PathBuf>,
}

impl Tools {
    pub fn find() -> Tools {
        let beside = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf));
        let path_dirs: Vec<PathBuf> = std::env::var_os("PATH")
            .map(|p| std::env::split_paths(&p).collect())
            .unwrap_or_default();
        let find = |name: &str| {
            beside
                .iter()
                .chain(&path_dirs)
                .map(|d| d.join(name))
                .find(|p| p.is_file())
        };
        Tools {
            lmgeo: find("lmgeo"),
            lmtraj: find("lmtraj"),
        }
    }

    fn get(&self, tool: Tool) -> Option<&Path> {
        match tool {
            Tool::Geo => self.lmgeo.as_deref(),
            Tool::Traj => self.lmtraj.as_deref(),
        }
    }
}

fn at_start(severity: DiagnosticSeverity, message: String) -> Diagnostic {
    Diagnostic {
        range: Range::default(),
        severity: Some(severity),
        source: Some("lm".into()),
        message,
        ..Diagnostic::default()
    }
}

/// The checker's diagnostics of `doc`'s text (as typed, not as saved).
pub fn check(tools: &Tools, tool: Tool, doc: &Doc) -> Vec<Diagnostic> {
    let Some(program) = tools.get(tool) else {
        return vec![at_start(
            DiagnosticSeverity::WARNING,
            format!(
                "{} was found neither beside `lm` nor on PATH: this file is not checked",
                tool.program()
            ),
        )];
    };
    match run(program, tool, doc) {
        Ok(d) => d,
        Err(why) => vec![at_start(
            DiagnosticSeverity::WARNING,
            format!("{} could not check this file: {why}", tool.program()),
        )],
    }
}

fn run(program: &Path, tool: Tool, doc: &Doc) -> Result<Vec<Diagnostic>, String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let file_name = doc
        .path
        .as_deref()
        .and_then(Path::file_name)
        .map_or_else(|| std::ffi::OsString::from("buffer"), |f| f.to_os_string());
    let copy = dir.path().join(&file_name);
    std::fs::write(&copy, &doc.text).map_err(|e| e.to_string())?;
    let home = doc.path.as_deref().and_then(Path::parent);
    let mut cmd = Command::new(program);
    cmd.arg(&copy);
    match tool {
        Tool::Geo => {
            cmd.arg("-o").arg(dir.path().join("out.lm"));
            // Models and the cell are found next to the program: the
            // document's folder, not the copy's.
            if let Some(home) = home {
                cmd.arg("--models").arg(home);
                let cell = home.join("cell.toml");
                if cell.is_file() {
                    cmd.arg("--cell").arg(cell);
                }
            }
        }
        Tool::Traj => {
            cmd.arg("-o").arg(dir.path().join("out.traj"));
        }
    }
    if let Some(home) = home {
        cmd.current_dir(home);
    }
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    // stderr is read on a thread so that a chatty checker cannot block
    // on a full pipe while we wait for it.
    let mut err = child.stderr.take().ok_or("no standard error")?;
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(_)) => break,
            Ok(None) if start.elapsed() > TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("it took longer than {} s", TIMEOUT.as_secs()));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(e.to_string()),
        }
    }
    let stderr = reader.join().unwrap_or_default();
    Ok(parse_output(&stderr, &copy.to_string_lossy(), &doc.text))
}

/// `FILE:LINE:COL: severity: message` lines (and their `= note` lines) of
/// a checker's standard error; those about `copy` are placed in `text`,
/// others (a model file) at the document's start with their place.
pub fn parse_output(stderr: &str, copy: &str, text: &str) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    let index = LineIndex::new(text);
    for line in stderr.lines() {
        if let Some(note) = line.trim_start().strip_prefix("= ") {
            if let Some(last) = out.last_mut() {
                last.message.push('\n');
                last.message.push_str(note);
            }
            continue;
        }
        // the source snippets under a first line are indented or framed
        if line.starts_with(char::is_whitespace) || line.contains('│') {
            continue;
        }
        let Some((place, severity, message)) = split_first_line(line) else {
            continue;
        };
        let (file, line_no, col) = place;
        let range = if file == copy {
            let start = position_of_line_col(text, line_no, col);
            let s = index.offset(start);
            let word_end = text[s..]
                .char_indices()
                .find(|(_, c)| !(c.is_alphanumeric() || *c == '_' || *c == '-'))
                .map_or(text.len(), |(i, _)| s + i);
            Range::new(start, index.position(word_end.max(s)))
        } else {
            Range::new(Position::new(0, 0), Position::new(0, 0))
        };
        let message = if file == copy {
            message.to_string()
        } else {
            format!("in {file}:{line_no}:{col}: {message}")
        };
        out.push(Diagnostic {
            range,
            severity: Some(severity),
            source: Some("lm".into()),
            message,
            ..Diagnostic::default()
        });
    }
    out
}

/// `((file, line, col), severity, message)` of a first line; a line
/// without a column (`FILE: error: …`) is at line 1, column 1.
fn split_first_line(line: &str) -> Option<((&str, u32, u32), DiagnosticSeverity, &str)> {
    for (word, sev) in [
        (": error: ", DiagnosticSeverity::ERROR),
        (": warning: ", DiagnosticSeverity::WARNING),
        (": note: ", DiagnosticSeverity::INFORMATION),
    ] {
        let Some(i) = line.find(word) else { continue };
        let (place, message) = (&line[..i], &line[i + word.len()..]);
        let mut parts = place.rsplitn(3, ':');
        let (c, l, f) = (parts.next(), parts.next(), parts.next());
        let place = match (
            f,
            l.and_then(|l| l.parse().ok()),
            c.and_then(|c| c.parse().ok()),
        ) {
            (Some(f), Some(l), Some(c)) => (f, l, c),
            _ => (place, 1, 1),
        };
        return Some((place, sev, message));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_first_lines_and_notes() {
        let text = "OBJET pièce;\nSITUATION s;\n";
        let err =
            "/t/a.lmg:2:11: error: no model `s`\n  = help: add s.geo\n/m/x.geo:3:1: warning: odd\n";
        let d = parse_output(err, "/t/a.lmg", text);
        assert_eq!(d.len(), 2);
        assert_eq!(
            d[0].range,
            Range::new(Position::new(1, 10), Position::new(1, 11))
        );
        assert_eq!(d[0].message, "no model `s`\nhelp: add s.geo");
        assert!(d[1].message.starts_with("in /m/x.geo:3:1: "));
    }
}
