//! The JUnit XML report (`lm validate --junit`, cli.md): one `<testcase>`
//! per run, classname the program's file, name the cell and the seed; a
//! failing run's `<failure>` message starts with its kind and its
//! `FILE:LINE:COL`.

use super::report::BatchReport;
use std::fmt::Write;

/// The report as JUnit XML (one `<testsuite>` per program).
pub fn junit(report: &BatchReport) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let s = &report.summary;
    let _ = writeln!(
        x,
        "<testsuites name=\"lm validate\" tests=\"{}\" failures=\"{}\">",
        s.runs, s.failed
    );
    for file in &report.batch.files {
        let runs: Vec<_> = report.runs.iter().filter(|r| &r.file == file).collect();
        if runs.is_empty() {
            continue;
        }
        let failures = runs.iter().filter(|r| !r.outcome.passed()).count();
        let time: f64 = runs.iter().map(|r| r.outcome.duration_s).sum();
        let _ = writeln!(
            x,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" time=\"{}\">",
            escape(file),
            runs.len(),
            failures,
            seconds(time)
        );
        for r in runs {
            let _ = write!(
                x,
                "    <testcase classname=\"{}\" name=\"{} seed {}\" time=\"{}\"",
                escape(&r.file),
                escape(&r.cell),
                r.seed,
                seconds(r.outcome.duration_s)
            );
            match &r.outcome.failure {
                None => x.push_str("/>\n"),
                Some(f) => {
                    let _ = writeln!(
                        x,
                        ">\n      <failure type=\"{}\" message=\"{}\">{}</failure>\n    </testcase>",
                        f.kind,
                        escape(&f.to_string()),
                        escape(&details(r))
                    );
                }
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    x
}

/// The body of a failure: the message, then what replays the run and the
/// end of what it printed.
fn details(r: &super::RunResult) -> String {
    let mut d = String::new();
    if let Some(f) = &r.outcome.failure {
        let _ = writeln!(d, "{f}");
    }
    let _ = writeln!(
        d,
        "replay: lm run {} --cell {} --seed {}",
        r.file, r.cell, r.seed
    );
    if let Some(out) = r.outcome.output.as_deref().filter(|o| !o.is_empty()) {
        let _ = write!(d, "output (end):\n{out}");
    }
    d
}

/// A time attribute [s]: finite, no exponent.
fn seconds(t: f64) -> String {
    if t.is_finite() {
        format!("{t:.6}")
    } else {
        "0".to_string()
    }
}

/// Text for an XML attribute or element; characters XML 1.0 cannot hold
/// become U+FFFD.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\t' | '\n' | '\r' => o.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => o.push('\u{FFFD}'),
            c => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    #[test]
    fn escapes_markup_and_control_characters() {
        assert_eq!(
            super::escape("a<b & \"c\"\u{1}"),
            "a&lt;b &amp; &quot;c&quot;\u{FFFD}"
        );
    }
}
