//! Debug aid: parse files and print the diagnostics with line:col.
use lm::diagnostic::SourceMap;
fn main() {
    for path in std::env::args().skip(1) {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut sm = SourceMap::new();
        let id = sm.add(path.clone(), text.clone());
        let p = lm::syntax::parse(&text, id);
        for d in &p.diagnostics {
            let (f, l, c) = sm.locate(d.span);
            println!("{f}:{l}:{c}: {}: {}", d.severity, d.message);
        }
        if std::env::var("DUMP").is_ok() {
            println!("{:#?}", p.file);
        }
    }
}
