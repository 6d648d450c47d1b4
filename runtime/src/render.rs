//! Rendering diagnostics for people (`FILE:LINE:COL: error: …` then the
//! annotated source, via codespan-reporting) and for tools (JSON).
//!
//! Shared by the binaries (`lm`, `lmgeo`, `lmtraj`); it renders to strings
//! and never prints, so the library stays free of output.

use crate::diagnostic::{Diagnostic, Severity, SourceMap};
use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor::Buffer, Config, DisplayStyle};

fn files_of(sources: &SourceMap) -> SimpleFiles<String, String> {
    let mut files = SimpleFiles::new();
    for f in sources.files() {
        files.add(f.name.clone(), f.text.clone());
    }
    files
}

fn to_cs(d: &Diagnostic) -> CsDiagnostic<usize> {
    let sev = match d.severity {
        Severity::Error => CsSeverity::Error,
        Severity::Warning => CsSeverity::Warning,
        Severity::Note => CsSeverity::Note,
    };
    let mut labels = vec![Label::primary(d.span.file.0 as usize, d.span.range())];
    for (s, l) in &d.labels {
        labels.push(Label::secondary(s.file.0 as usize, s.range()).with_message(l.clone()));
    }
    CsDiagnostic::new(sev)
        .with_message(d.message.clone())
        .with_labels(labels)
        .with_notes(d.notes.clone())
}

/// The first line every consumer can parse.
pub fn first_line(sources: &SourceMap, d: &Diagnostic) -> String {
    let (file, line, col) = sources.locate(d.span);
    format!("{file}:{line}:{col}: {}: {}", d.severity, d.message)
}

/// Human rendering: the first line, then the source with markers.
pub fn human(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let files = files_of(sources);
    let config = Config {
        display_style: DisplayStyle::Rich,
        ..Config::default()
    };
    let mut out = String::new();
    for d in diags {
        out.push_str(&first_line(sources, d));
        out.push('\n');
        // A file that could not be read (or is empty) has no source to
        // show: an empty snippet would only puzzle.
        if sources.get(d.span.file).text.is_empty() {
            for n in &d.notes {
                out.push_str(&format!("  = {n}\n"));
            }
            continue;
        }
        let mut buf = Buffer::no_color();
        if term::emit(&mut buf, &config, &files, &to_cs(d)).is_ok() {
            let text = String::from_utf8_lossy(buf.as_slice()).into_owned();
            // codespan's own header repeats the message: keep the snippet.
            for line in text.lines().skip(1) {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

/// Machine rendering: a JSON array of diagnostics.
pub fn json(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let items: Vec<serde_json::Value> = diags
        .iter()
        .map(|d| {
            let (file, line, col) = sources.locate(d.span);
            let end = crate::diagnostic::Span {
                start: d.span.end,
                ..d.span
            };
            let (_, end_line, end_col) = sources.locate(end);
            let labels: Vec<serde_json::Value> = d
                .labels
                .iter()
                .map(|(s, m)| {
                    let (f, l, c) = sources.locate(*s);
                    serde_json::json!({ "file": f, "line": l, "column": c, "message": m })
                })
                .collect();
            serde_json::json!({
                "file": file,
                "line": line,
                "column": col,
                "end_line": end_line,
                "end_column": end_col,
                "severity": d.severity.to_string(),
                "message": d.message,
                "labels": labels,
                "notes": d.notes,
            })
        })
        .collect();
    serde_json::to_string_pretty(&items).unwrap_or_else(|_| "[]".to_string())
}

/// A cell error for people, as the compiler's: `FILE:LINE:COL: error:
/// KEY: message`, the key's line with a marker, the other places it
/// concerns (every missing key) and a `help:` where the fix is obvious.
/// The cell text is read again for the snippet; without it (or without a
/// place) only the first line and the help are written.
pub fn cell_error(e: &crate::cell::CellError) -> String {
    // A URDF error with a line is shown in the URDF, the cell's key after.
    if let crate::cell::CellErrorKind::Urdf { source } = &e.kind {
        if source.place().is_some() {
            let mut out = urdf_error(source);
            out.push_str(&format!(
                "  = note: the URDF of {}, {}\n",
                e.key.trim_end_matches(".urdf"),
                e.place()
            ));
            return out;
        }
    }
    let text =
        e.at.as_ref()
            .and_then(|_| std::fs::read_to_string(&e.file).ok());
    let mut out = match (&e.at, text) {
        (Some(at), Some(text)) if at.span.end <= text.len() => {
            let mut sources = SourceMap::new();
            let file = sources.add(e.file.display().to_string(), text);
            let span = |r: &std::ops::Range<usize>| {
                crate::diagnostic::Span::new(file, r.start, r.end.max(r.start))
            };
            let mut d = Diagnostic::error(span(&at.span), e.message());
            for (at, label) in &e.also {
                d = d.with_label(span(&at.span), label.clone());
            }
            if let Some(h) = &e.help {
                d = d.with_note(format!("help: {h}"));
            }
            return human(&sources, &[d]);
        }
        _ => format!("{}: error: {}\n", e.place(), e.message()),
    };
    if let Some(h) = &e.help {
        out.push_str(&format!("  = help: {h}\n"));
    }
    out
}

/// A URDF error for people: `FILE:LINE:COL: error: message` with the
/// offending element's line when the error has a place in the text.
pub fn urdf_error(e: &crate::robot::UrdfError) -> String {
    let text = e.to_string();
    match e.place() {
        Some((file, line)) => {
            let prefix = format!("{}:{line}: ", file.display());
            let message = text.strip_prefix(&prefix).unwrap_or(&text);
            let source = std::fs::read_to_string(file).unwrap_or_default();
            match line_span(&source, line) {
                Some((start, end)) => {
                    let mut sources = SourceMap::new();
                    let id = sources.add(file.display().to_string(), source);
                    let span = crate::diagnostic::Span::new(id, start, end);
                    human(&sources, &[Diagnostic::error(span, message)])
                }
                None => format!("{}:{line}:1: error: {message}\n", file.display()),
            }
        }
        None => {
            let file = e.file().display().to_string();
            let message = text.strip_prefix(&format!("{file}: ")).unwrap_or(&text);
            format!("{file}: error: {message}\n")
        }
    }
}

/// The first tag of line `line` (1-based) of `text`: its bytes from the
/// first non-blank to the first `>` (the whole line without one).
fn line_span(text: &str, line: usize) -> Option<(usize, usize)> {
    let mut start = 0;
    for _ in 1..line {
        start += text[start..].find('\n')? + 1;
    }
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let lead = text[start..end].len() - text[start..end].trim_start().len();
    let begin = start + lead;
    let end = text[begin..end].find('>').map_or(end, |i| begin + i + 1);
    Some((begin, end.max(begin)))
}
