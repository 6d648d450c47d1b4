//! lmtraj end to end: parse a `.lmt`, plan it, resample it into a table of
//! about 1,000 rows and write the table text; compared in BENCHMARKS.md
//! ("Planner") with TOPP-RA on the same paths (benches/peers/planner_peers.py).
//! Each run is timed twice: on the wall clock (`planner/…`) and on the
//! thread's CPU time (`planner_cpu/…`, `lm_benches::thread_cpu_time`), which
//! leaves out the waits for a core on the shared machine.

// The allocator of the lmtraj binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use lm::diagnostic::FileId;
use lm_benches::{thread_cpu_time, PLANNER_CASES};
use lm_planner::{plan, Method, PlanConfig};

fn run(text: &str, cfg: &PlanConfig) -> Result<usize, usize> {
    plan(black_box(text), FileId(0), cfg)
        .map(|p| p.table_text().len())
        .map_err(|d| d.len())
}

fn bench(c: &mut Criterion) {
    for &(name, text) in PLANNER_CASES {
        for (method, label) in [(Method::Pass, "pass"), (Method::Optimal, "optimal")] {
            let cfg = PlanConfig {
                method,
                ..PlanConfig::default()
            };
            let rows = plan(text, FileId(0), &cfg).map(|p| p.table().rows.len());
            assert!(
                matches!(rows, Ok(n) if (995..=1005).contains(&n)),
                "{name}: {rows:?}"
            );
            let id = format!("lmtraj_{label}_{name}_1000_rows");
            c.benchmark_group("planner")
                .bench_function(&id, |b| b.iter(|| black_box(run(text, &cfg))));
            c.benchmark_group("planner_cpu").bench_function(&id, |b| {
                b.iter_custom(|iters| {
                    let start = thread_cpu_time();
                    for _ in 0..iters {
                        black_box(run(text, &cfg)).ok();
                    }
                    thread_cpu_time().saturating_sub(start)
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
