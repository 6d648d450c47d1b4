//! LM-GEO speed: one situation of four relations solved (budget ≤ 5 µs),
//! and a 1,000-situation program translated to LM (budget < 10 ms).
//!
//! `LM_BENCH_CLOCK=thread-cpu` measures the benchmark thread's CPU time
//! instead of wall time: on a machine shared with other builds the thread
//! is often descheduled, and wall time then counts the waiting too.

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::measurement::Measurement;
use criterion::Criterion;
use lm::math::Vec3;
use lm_geo::solve::{solve, Constraint, Entity, Relation, SolveOptions};
use lm_geo::{translate, ModelSource, Options};
use std::hint::black_box;
use std::path::PathBuf;

fn plane(p: [f64; 3], n: [f64; 3]) -> Entity {
    Entity::Plane {
        point: Vec3::new(p[0], p[1], p[2]),
        normal: Vec3::new(n[0], n[1], n[2]),
    }
}

/// The thesis' prise-boite (ch. 5 §5.2) with the example's models.
fn prise_boite() -> Vec<Constraint> {
    let a = 6.0 * 2f64.sqrt();
    vec![
        Constraint {
            relation: Relation::Against(50.0),
            placed: plane([0.0, 0.0, 40.0], [0.0, 0.0, 1.0]),
            reference: plane([0.0, 0.0, 90.0 - a], [0.0, 0.0, -1.0]),
        },
        Constraint {
            relation: Relation::Against(0.0),
            placed: plane([-20.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            reference: plane([20.0 - a, 0.0, 0.0], [1.0, 0.0, 0.0]),
        },
        Constraint {
            relation: Relation::Against(0.0),
            placed: plane([20.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            reference: plane([-20.0 - a, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        },
        Constraint {
            relation: Relation::ParallelPlanes(25.0),
            placed: plane([0.0, 10.0, 20.0], [0.0, 1.0, 0.0]),
            reference: plane([0.0, 15.0, 0.0], [0.0, -1.0, 0.0]),
        },
    ]
}

/// A peg (line + plane) and a shaft-like key (line), four relations with
/// a derived direction pair.
fn shaft() -> Vec<Constraint> {
    let line = |p: [f64; 3], d: [f64; 3]| Entity::Line {
        point: Vec3::new(p[0], p[1], p[2]),
        direction: Vec3::new(d[0], d[1], d[2]),
    };
    vec![
        Constraint {
            relation: Relation::Aligned,
            placed: line([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            reference: line([10.0, 0.0, 100.0], [0.0, 1.0, 0.0]),
        },
        Constraint {
            relation: Relation::Against(15.0),
            placed: plane([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
            reference: plane([0.0, -20.0, 0.0], [0.0, 1.0, 0.0]),
        },
        Constraint {
            relation: Relation::ParallelLines,
            placed: line([5.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            reference: line([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        },
        Constraint {
            relation: Relation::On,
            placed: Entity::Point(Vec3::new(0.0, 0.0, 0.0)),
            reference: Entity::Point(Vec3::new(10.0, -5.0, 100.0)),
        },
    ]
}

struct Models {
    dir: PathBuf,
}

impl ModelSource for Models {
    fn model(&mut self, spelling: &str) -> Option<(PathBuf, String)> {
        let p = self.dir.join(format!("{}.geo", spelling.to_lowercase()));
        std::fs::read_to_string(&p).ok().map(|t| (p, t))
    }
    fn cell(&mut self) -> Result<(PathBuf, String), String> {
        Err("no cell".into())
    }
}

/// A program of `n` grasp situations at different heights, each used once.
fn program(n: usize) -> String {
    let mut s = String::from("PROGRAMME grand;\n  OBJET pince LIE A ROBOT;\n  OBJET boite;\n");
    for i in 0..n {
        s.push_str(&format!(
            "  SITUATION prise_{i};\n    haut DE pince EST-CONTRE({}) r1 DE boite;\n    mors_1 DE pince EST-CONTRE(0) r2 DE boite;\n    mors_2 DE pince EST-CONTRE(0) r3 DE boite;\n    face_1 DE pince EST-PARALLELE-A({}) r4 DE boite;\n  FINSITUATION;\n",
            20 + i % 60,
            10 + i % 30
        ));
    }
    s.push_str("DEBUT\n");
    for i in 0..n {
        s.push_str(&format!("  DEPLACER ROBOT POUR REALISER prise_{i};\n"));
    }
    s.push_str("FIN;\n");
    s
}

fn geo<M: Measurement>(c: &mut Criterion<M>) {
    let opts = SolveOptions::default();
    let pb = prise_boite();
    let sh = shaft();
    assert!(solve(&pb, None, &opts).is_ok());
    assert!(solve(&sh, None, &opts).is_ok());
    let mut g = c.benchmark_group("geo");
    g.bench_function("solve_prise_boite_4_relations", |b| {
        b.iter(|| solve(black_box(&pb), None, &opts))
    });
    g.bench_function("solve_shaft_4_relations", |b| {
        b.iter(|| solve(black_box(&sh), None, &opts))
    });
    let src = program(1000);
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/prise_boite/models");
    let o = Options::default();
    let t = translate("grand.lmg", &src, &mut Models { dir: dir.clone() }, &o);
    assert!(
        !t.has_errors() && t.geometry.situations.len() == 1000,
        "{:?}",
        t.diagnostics.first()
    );
    g.sample_size(20);
    g.bench_function("translate_1000_situations", |b| {
        b.iter(|| {
            translate(
                "grand.lmg",
                black_box(&src),
                &mut Models { dir: dir.clone() },
                &o,
            )
        })
    });
    g.finish();
}

fn main() {
    if std::env::var("LM_BENCH_CLOCK").as_deref() == Ok("thread-cpu") {
        let mut c = Criterion::default()
            .with_measurement(lm_benches::ThreadCpuTime)
            .configure_from_args();
        geo(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        geo(&mut c);
        c.final_summary();
    }
}
