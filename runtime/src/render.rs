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
