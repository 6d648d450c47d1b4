//! Rendering diagnostics for people (`FILE:LINE:COL: error: …` then the
//! annotated source, via codespan-reporting), as the lm binary does.

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor::Buffer, Config, DisplayStyle};
use lm::diagnostic::{Diagnostic, Severity, SourceMap};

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
