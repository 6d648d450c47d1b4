//! Runs one front-end stage on the generated 20,000-line program N times and
//! prints the thread CPU time per run (minimum and median), without and
//! with freeing the result; thread CPU time stays honest on a machine
//! shared with other builds. Usage: `front_end_cpu [lex|parse|check] [N]`.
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
    // Per run: the stage's work, and the work plus freeing its result.
    let mut work = Vec::with_capacity(n);
    let mut with_drop = Vec::with_capacity(n);
    let mut total = 0usize;
    for _ in 0..n {
        let t0 = thread_cpu_time();
        let (count, result): (usize, Box<dyn std::any::Any>) = match stage.as_str() {
            "lex" => {
                let l = lm::syntax::lexer::lex(black_box(&src), FileId(0));
                (l.tokens.len(), Box::new(l))
            }
            "parse" => {
                let p = lm::syntax::parse(black_box(&src), FileId(0));
                (p.roles.len(), Box::new(p))
            }
            _ => {
                let c = compile_sources(
                    black_box(&files),
                    Depth::Check,
                    &CheckOptions::default(),
                    &mut FsLoader,
                );
                (c.diagnostics.len(), Box::new(c))
            }
        };
        let t1 = thread_cpu_time();
        drop(black_box(result));
        let t2 = thread_cpu_time();
        total += count;
        work.push(t1 - t0);
        with_drop.push(t2 - t0);
    }
    work.sort();
    with_drop.sort();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "{stage}: {n} runs, thread CPU per run: min {:.2} ms, median {:.2} ms; with the drop of the result: min {:.2} ms, median {:.2} ms (checksum {total})",
        ms(work[0]),
        ms(work[n / 2]),
        ms(with_drop[0]),
        ms(with_drop[n / 2])
    );
}
