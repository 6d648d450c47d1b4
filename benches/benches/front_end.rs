//! Front-end speed: lexing, parsing and checking a generated 20,000-line
//! program (budget: ≤ 20 ms for the whole check).
//!
//! Results are dropped outside the timing (`iter_with_large_drop`): `lm
//! check` leaves its trees to the process exit (`std::mem::forget`), so
//! freeing them is no part of what a user waits for. `front_end_cpu`
//! reports the time with the drop as well.

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use lm::check::CheckOptions;
use lm::diagnostic::FileId;
use lm::frontend::{compile_sources, Depth, FsLoader};
use std::hint::black_box;

fn front_end(c: &mut Criterion) {
    let src = lm_benches::generated_program(20_000);
    assert_eq!(src.lines().count(), 20_000);
    let files = vec![("grand.lm".to_string(), src.clone())];
    let check = compile_sources(
        &files,
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    assert!(
        check.diagnostics.is_empty(),
        "the generated program must check clean: {:?}",
        &check.diagnostics[..1]
    );
    let mut g = c.benchmark_group("front_end_20k_lines");
    g.throughput(Throughput::Bytes(src.len() as u64));
    g.bench_function("lex", |b| {
        b.iter_with_large_drop(|| lm::syntax::lexer::lex(black_box(&src), FileId(0)))
    });
    g.bench_function("parse", |b| {
        b.iter_with_large_drop(|| lm::syntax::parse(black_box(&src), FileId(0)))
    });
    g.bench_function("check", |b| {
        b.iter_with_large_drop(|| {
            compile_sources(
                black_box(&files),
                Depth::Check,
                &CheckOptions::default(),
                &mut FsLoader,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, front_end);
criterion_main!(benches);
