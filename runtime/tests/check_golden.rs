//! Data-driven checker tests: every `tests/check/*.lm` is checked (parse
//! only for `*.syntax.lm`) and its diagnostics compared with the `.expected`
//! file beside it, one test per file. `LM_BLESS=1 cargo test` rewrites the
//! expected files; review the diff by hand before committing.

use lm::check::CheckOptions;
use lm::frontend::{compile_paths, Depth};
use std::path::{Path, PathBuf};

#[path = "support/golden.rs"]
mod golden;

fn render(path: &Path) -> String {
    let depth = if path.to_string_lossy().ends_with(".syntax.lm") {
        Depth::Syntax
    } else {
        Depth::Check
    };
    let c = compile_paths(&[path.to_path_buf()], depth, &CheckOptions::default());
    let root = path.to_string_lossy().into_owned();
    let mut out = String::new();
    let loc = |span| {
        let (f, l, col) = c.sources.locate(span);
        if f == root {
            format!("{l}:{col}")
        } else {
            let short = Path::new(f)
                .file_name()
                .map_or(f.to_string(), |n| n.to_string_lossy().into_owned());
            format!("{short}:{l}:{col}")
        }
    };
    for d in &c.diagnostics {
        out.push_str(&format!("{}: {}: {}\n", loc(d.span), d.severity, d.message));
        for (s, m) in &d.labels {
            out.push_str(&format!("    {}: {m}\n", loc(*s)));
        }
        for n in &d.notes {
            out.push_str(&format!("    note: {n}\n"));
        }
    }
    // Paths inside messages, relative to the golden folder.
    let dir = format!(
        "{}/",
        path.parent()
            .map_or(String::new(), |d| d.to_string_lossy().into_owned())
    );
    let out = out.replace(&dir, "");
    let mut out = out;
    if out.is_empty() {
        out.push_str("(no diagnostics)\n");
    }
    out
}

fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/check");
    let tests = golden::files(&dir, "lm", 10)
        .into_iter()
        .map(|f| {
            let name = golden::name_of(&f);
            let test = move || golden::compare(&f.with_extension("expected"), &render(&f), false);
            (name, Box::new(test) as golden::Test)
        })
        .collect();
    golden::run(tests)
}
