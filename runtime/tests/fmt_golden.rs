//! Data-driven `lm fmt` tests: every `tests/fmt/*.lm` is translated to
//! both tables and compared with `NAME.en.expected` and `NAME.fr.expected`.
//! `LM_BLESS=1 cargo test` rewrites them; review the diff by hand.

use lm::diagnostic::FileId;
use lm::syntax::token::Lang;
use std::path::PathBuf;

#[test]
fn fmt_golden() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmt");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/fmt exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lm"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "the fmt folder lost its files");
    let bless = std::env::var_os("LM_BLESS").is_some();
    let mut failures = Vec::new();
    let tr = |text: &str, lang| lm::fmt::translate(text, &lm::syntax::parse(text, FileId(0)), lang);
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read input");
        // fr → en → fr is fr, and en → fr → en is en.
        let (en, fr) = (tr(&text, Lang::En), tr(&text, Lang::Fr));
        if tr(&en, Lang::Fr) != fr || tr(&fr, Lang::En) != en {
            failures.push(format!("{}: the two tables do not round-trip", f.display()));
        }
        for (lang, ext) in [(Lang::En, "en.expected"), (Lang::Fr, "fr.expected")] {
            let got = lm::fmt::translate(&text, &lm::syntax::parse(&text, FileId(0)), lang);
            // Translating again changes nothing: the output is a fixed point.
            let again = lm::fmt::translate(&got, &lm::syntax::parse(&got, FileId(0)), lang);
            if again != got {
                failures.push(format!("{}: {ext} is not a fixed point", f.display()));
            }
            let exp = f.with_extension(ext);
            if bless {
                std::fs::write(&exp, &got).expect("write expected");
            } else if std::fs::read_to_string(&exp).unwrap_or_default() != got {
                failures.push(format!(
                    "{} differs from {}:\n{got}",
                    f.display(),
                    exp.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
