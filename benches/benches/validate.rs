//! `lm validate`'s costs: the per-run overhead (a fresh executive of the
//! default cell, its world, the run's folder, the outcome) on a program
//! that does almost nothing, and a batch of 200 short runs (a program of
//! three joint moves, ~1.5 s of executive time each) on one job and on two.
//!
//! Budgets (issue #20): overhead ≤ 2 ms per run; 2 jobs ≥ 1.8× as fast as 1
//! on this 2-core machine.

use criterion::{criterion_group, criterion_main, Criterion};
use lm::cell::{Cell, CellOptions};
use lm::validate::{self, BatchCell, BatchConfig, BatchProgram};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn program(name: &str, src: &str, dir: &Path) -> BatchProgram {
    let f = dir.join(name);
    std::fs::write(&f, src).expect("the bench's program");
    let (p, c) = BatchProgram::compile(&[f]);
    assert!(p.compiled.iter().all(|b| b.is_ok()), "{:?}", c.diagnostics);
    p
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("lm-bench-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cell = Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .expect("default cell");
    let cells = vec![BatchCell {
        name: "default".into(),
        cell: Arc::new(cell),
    }];
    let empty = program(
        "empty.lm",
        "PROGRAMME VIDE;\nENTIER I;\nDEBUT\nI := 1;\nFIN;\n",
        &dir,
    );
    let moves = program(
        "moves.lm",
        "PROGRAMME MOVES;\nTRSF DEPART;\nDEBUT\nDEPART := ROBOT(1);\n\
         DEPLACER AXE 1 A 0.5;\nDEPLACER AXE 2 DE -0.2, AXE 3 DE 0.3;\n\
         DEPLACER ROBOT(1) A DEPART EN LIBRE;\nFIN;\n",
        &dir,
    );
    let config = BatchConfig::default();
    let folders = validate::RunFolders::new().unwrap();
    c.bench_function("validate/run overhead (empty program, default cell)", |b| {
        let run = validate::RunOf {
            program: &empty,
            build: 0,
            cell: &cells[0].cell,
            seed: 1,
            config: &config,
            folders: &folders,
        };
        b.iter(|| run.run())
    });
    let mut g = c.benchmark_group("validate/batch of 200 runs");
    g.sample_size(10);
    let programs = vec![moves];
    for jobs in [1usize, 2] {
        let config = BatchConfig {
            seeds: 200,
            jobs,
            ..BatchConfig::default()
        };
        g.bench_function(format!("{jobs} job(s)"), |b| {
            b.iter(|| {
                let runs = validate::run_batch(&programs, &cells, &config, &|_| {}).unwrap();
                assert!(runs.iter().all(|r| r.outcome.passed()));
                runs
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
