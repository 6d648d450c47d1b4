//! Data-driven `lm fmt` tests: every `tests/fmt/*.lm` is translated to
//! both tables and compared with `NAME.en.expected` and `NAME.fr.expected`.
//! One test per file; `LM_BLESS=1 cargo test` rewrites them; review the
//! diff by hand.

use lm::diagnostic::FileId;
use lm::syntax::token::Lang;
use std::path::{Path, PathBuf};

#[path = "support/golden.rs"]
mod golden;

fn tr(text: &str, lang: Lang) -> String {
    lm::fmt::translate(text, &lm::syntax::parse(text, FileId(0)), lang)
}

/// One input: both tables round-trip, each output is a fixed point and
/// equals its expected file.
fn check(f: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
    let mut failures = Vec::new();
    // fr → en → fr is fr, and en → fr → en is en.
    let (en, fr) = (tr(&text, Lang::En), tr(&text, Lang::Fr));
    if tr(&en, Lang::Fr) != fr || tr(&fr, Lang::En) != en {
        failures.push(format!("{}: the two tables do not round-trip", f.display()));
    }
    for (lang, ext) in [(Lang::En, "en.expected"), (Lang::Fr, "fr.expected")] {
        let got = tr(&text, lang);
        // Translating again changes nothing: the output is a fixed point.
        if tr(&got, lang) != got {
            failures.push(format!("{}: {ext} is not a fixed point", f.display()));
        }
        if let Err(e) = golden::compare(&f.with_extension(ext), &got, false) {
            failures.push(e);
        }
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}

fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmt");
    let tests = golden::files(&dir, "lm", 5)
        .into_iter()
        .map(|f| {
            let name = golden::name_of(&f);
            (name, Box::new(move || check(&f)) as golden::Test)
        })
        .collect();
    golden::run(tests)
}
