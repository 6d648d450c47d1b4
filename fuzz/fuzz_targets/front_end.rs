//! Lexer + parser + checker + formatter on arbitrary text: no panic, no
//! hang, and every span inside the text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::check::CheckOptions;
use lm::frontend::{compile_sources, Depth};
use lm::syntax::include::IncludeLoader;
use lm::syntax::token::Lang;

/// Includes resolve to nothing: the fuzzer must not read the disk.
struct NoFiles;
impl IncludeLoader for NoFiles {
    fn load(&mut self, _: &str, path: &str) -> Result<(String, String), String> {
        Err(format!("{path}: no files while fuzzing"))
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let files = vec![("fuzz.lm".to_string(), text.to_string())];
    let c = compile_sources(&files, Depth::Check, &CheckOptions::default(), &mut NoFiles);
    for d in &c.diagnostics {
        assert!(d.span.start <= d.span.end);
        assert!((d.span.end as usize) <= c.sources.get(d.span.file).text.len());
    }
    let parsed = &c.parsed[0];
    for lang in [Lang::Fr, Lang::En] {
        let out = lm::fmt::translate(text, parsed, lang);
        let _ = lm::syntax::parse(&out, lm::diagnostic::FileId(0));
    }
});
