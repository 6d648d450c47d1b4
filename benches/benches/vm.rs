//! The executive's background task: an integer loop, a real and vector
//! loop, procedure calls, and loading (decode + fusion) of an executable.
//!
//! `cargo bench -p lm-benches --bench vm`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use lm::check::CheckOptions;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm::lme::Executable;
use lm::vm::{self, Program, RunConfig};

fn exe(src: &str) -> Executable {
    let c = compile_sources(
        &[("bench.lm".to_string(), src.to_string())],
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objs = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .expect("compiles");
    lm::link::link(&objs, &[]).expect("links")
}

const N: u64 = 1_000_000;

fn int_loop() -> String {
    format!(
        "PROGRAMME B;\nENTIER I, S;\nDEBUT\nS := 0;\nPOUR I := 1 JUSQUA {N} FAIRE\n  S := S + I - 2*(I/3);\nFINFAIRE;\nECRIRE S;\nFIN;\n"
    )
}

fn real_loop() -> String {
    format!(
        "PROGRAMME B;\nENTIER I;\nREEL X;\nVECTEUR V;\nDEBUT\nX := 0.; V := VECT(0,0,0);\nPOUR I := 1 JUSQUA {N} FAIRE\n  X := X + SQRT(REE(I)) * 0.5;\n  V := V + VECT(X, 1, 0) * 0.001;\nFINFAIRE;\nECRIRE X, V;\nFIN;\n"
    )
}

fn calls() -> String {
    format!(
        "PROGRAMME B;\nENTIER I, S;\nFONCTION F(ENTIER K): ENTIER;\nDEBUT\nRETOUR K + 1;\nFIN;\nDEBUT\nS := 0;\nPOUR I := 1 JUSQUA {N} FAIRE S := F(S); FINFAIRE;\nECRIRE S;\nFIN;\n"
    )
}

fn bench(c: &mut Criterion) {
    let config = RunConfig::default();
    let mut g = c.benchmark_group("vm");
    g.throughput(Throughput::Elements(N));
    g.sample_size(20);
    for (name, src) in [
        ("int_loop", int_loop()),
        ("real_vector_loop", real_loop()),
        ("calls", calls()),
    ] {
        let p = Program::load(&exe(&src)).expect("loads");
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut out = Vec::new();
                vm::run(&p, &config, &mut std::io::empty(), &mut out).expect("runs");
                out
            })
        });
    }
    g.finish();
    let x = exe(&std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../runtime/tests/golden/run/procs.lm"
    ))
    .expect("procs.lm"));
    let bytes = lm::lme::codec::write_executable(&x);
    c.bench_function("load_procs_lmx", |b| {
        b.iter(|| {
            Program::load(&lm::lme::codec::read_executable(&bytes).expect("reads")).expect("loads")
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
