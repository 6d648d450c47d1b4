//! lmtraj end to end: parse a `.lmt`, plan it, resample it into a table of
//! about 1,000 rows and write the table text; compared in BENCHMARKS.md
//! ("Planner") with TOPP-RA on the same paths (benches/peers/planner_peers.py).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use lm::diagnostic::FileId;
use lm_planner::{plan, Method, PlanConfig};

/// The TOPP-RA twins of planner/tests/data/peers, with PERIODE set so that
/// each table has about 1,000 rows.
const CASES: &[(&str, &str)] = &[
    (
        "line_x",
        "TRAJECTORY line_x; PERIOD 1.8167*MS; LIMITS SPEED 300, ACCELERATION 2000;
         SEGMENT C FROM 0 TO 500; X = C; Y = 0; Z = 0; V = 1E6; ENDSEGMENT; END;",
    ),
    (
        "circle_r100",
        "TRAJECTORY circle_r100; PERIOD 2.2456*MS; LIMITS SPEED 300, ACCELERATION 2000;
         SEGMENT C FROM 0 TO 2*PI; X = 100*cos(C); Y = 100*sin(C); Z = 0; V = 1E6;
         ENDSEGMENT; END;",
    ),
];

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("planner");
    for &(name, text) in CASES {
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
            g.bench_function(format!("lmtraj_{label}_{name}_1000_rows"), |b| {
                b.iter(|| {
                    let p = plan(black_box(text), FileId(0), &cfg).map_err(|d| d.len());
                    black_box(p.map(|p| p.table_text().len()))
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
