//! Runs the 20,000-line check N times (for CPU-time measurement with
//! `/usr/bin/time` or callgrind on a loaded machine). Usage: front_end_cpu STAGE N
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use lm::check::CheckOptions;
use lm::diagnostic::FileId;
use lm::frontend::{compile_sources, Depth, FsLoader};
fn main() {
    let mut args = std::env::args().skip(1);
    let stage = args.next().unwrap_or_else(|| "check".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let src = lm_benches::generated_program(20_000);
    let files = vec![("grand.lm".to_string(), src.clone())];
    let mut total = 0usize;
    for _ in 0..n {
        total += match stage.as_str() {
            "lex" => lm::syntax::lexer::lex(&src, FileId(0)).tokens.len(),
            "parse" => lm::syntax::parse(&src, FileId(0)).roles.len(),
            _ => compile_sources(
                &files,
                Depth::Check,
                &CheckOptions::default(),
                &mut FsLoader,
            )
            .diagnostics
            .len(),
        };
    }
    println!("{total}");
}
