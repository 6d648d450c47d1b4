//! Runs one front-end stage on the generated 20,000-line program N times and
//! prints the thread CPU time per run (minimum and median), which stays
//! honest on a machine shared with other builds. Usage:
//! `front_end_cpu [lex|parse|check] [N]`.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use lm::check::CheckOptions;
use lm::diagnostic::FileId;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm_benches::thread_cpu_time;
use std::hint::black_box;
fn main() {
    let mut args = std::env::args().skip(1);
    let stage = args.next().unwrap_or_else(|| "check".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(50);
    let src = lm_benches::generated_program(20_000);
    let files = vec![("grand.lm".to_string(), src.clone())];
    let mut times = Vec::with_capacity(n);
    let mut total = 0usize;
    for _ in 0..n {
        let t0 = thread_cpu_time();
        // The result is dropped inside the timing, as criterion's `iter` does.
        total += match stage.as_str() {
            "lex" => lm::syntax::lexer::lex(black_box(&src), FileId(0))
                .tokens
                .len(),
            "parse" => lm::syntax::parse(black_box(&src), FileId(0)).roles.len(),
            _ => compile_sources(
                black_box(&files),
                Depth::Check,
                &CheckOptions::default(),
                &mut FsLoader,
            )
            .diagnostics
            .len(),
        };
        times.push(thread_cpu_time() - t0);
    }
    times.sort();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "{stage}: {n} runs, thread CPU per run: min {:.2} ms, median {:.2} ms (checksum {total})",
        ms(times[0]),
        ms(times[n / 2])
    );
}
