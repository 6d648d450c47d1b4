//! Phase timings of a 1,000-situation translation (a profiling aid):
//! `cargo run --release -p lm-geo --example timing [-- ROUNDS]`; with
//! many rounds it is also a workload for `perf record`.
use std::time::{Duration, Instant};

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let mut s = String::from("PROGRAMME grand;\n  OBJET pince LIE A ROBOT;\n  OBJET boite;\n");
    for i in 0..1000 {
        s.push_str(&format!("  SITUATION prise_{i};\n    haut DE pince EST-CONTRE({}) r1 DE boite;\n    mors_1 DE pince EST-CONTRE(0) r2 DE boite;\n    mors_2 DE pince EST-CONTRE(0) r3 DE boite;\n    face_1 DE pince EST-PARALLELE-A({}) r4 DE boite;\n  FINSITUATION;\n", 20 + i % 60, 10 + i % 30));
    }
    s.push_str("DEBUT\n");
    for i in 0..1000 {
        s.push_str(&format!("  DEPLACER ROBOT POUR REALISER prise_{i};\n"));
    }
    s.push_str("FIN;\n");
    let mut sums = [Duration::ZERO; 4];
    for _ in 0..rounds {
        let t0 = Instant::now();
        let p = lm::syntax::parse(&s, lm::diagnostic::FileId(0));
        let t1 = Instant::now();
        let mut models = lm_geo::FsModels {
            program_dir: "examples/prise_boite".into(),
            models_dir: None,
            cell: None,
        };
        let mut sm = lm::diagnostic::SourceMap::new();
        sm.add("x", s.clone());
        let (geo, d) = lm_geo::program::build(
            &p.file,
            &s,
            &mut sm,
            &mut models,
            &lm_geo::Options::default(),
        );
        let t2 = Instant::now();
        let (out, _, _) = lm_geo::codegen::generate(&s, &p, &geo);
        let t3 = Instant::now();
        let whole = lm_geo::translate("x", &s, &mut models, &lm_geo::Options::default());
        let t4 = Instant::now();
        assert!(!whole.has_errors() && d.iter().all(|d| !d.is_error()) && !out.is_empty());
        for (k, dt) in [t1 - t0, t2 - t1, t3 - t2, t4 - t3].into_iter().enumerate() {
            sums[k] += dt;
        }
    }
    let n = rounds.max(1) as u32;
    println!(
        "mean of {rounds}: parse {:?} build {:?} codegen {:?}; translate() {:?}",
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n
    );
}
