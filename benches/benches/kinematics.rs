//! Robot-model hot paths on the PUMA 560 (six axes, spherical wrist):
//! direct kinematics, Jacobian, closed-form IK (all 8 configurations), the
//! full IK call (configuration kept, limits, polish), damped least squares
//! from a warm start, and RNEA. Inputs are the peers' (benches/peers):
//! the 50 joint vectors of runtime/tests/data/puma560_fk.csv, warm starts
//! q + 0.1 rad, and the 30 rows of puma560_rnea.csv.
//!
//! `LM_BENCH_CLOCK=thread-cpu` measures the benchmark thread's CPU time
//! instead of wall time: on a machine shared with other builds the thread
//! is often descheduled, and wall time then counts the waiting too.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::measurement::Measurement;
use criterion::Criterion;
use lm::math::{Iso3, Real, Vec3};
use lm::robot::ik::{dls, empty_solutions};
use lm::robot::{load_urdf, Chain, DynamicsWorkspace, IkConfig, IkSolver, UrdfOptions};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn rows(name: &str) -> Vec<Vec<Real>> {
    let text = std::fs::read_to_string(repo().join("runtime/tests/data").join(name))
        .expect("reference data");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse().expect("number"))
                .collect()
        })
        .collect()
}

fn puma() -> Chain {
    load_urdf(
        &repo().join("models/puma560/puma560.urdf"),
        &UrdfOptions::default(),
    )
    .expect("PUMA URDF")
    .chain
}

fn kinematics<M: Measurement>(c: &mut Criterion<M>) {
    let chain = puma();
    let ik = IkSolver::for_chain(&chain);
    let qs: Vec<Vec<Real>> = rows("puma560_fk.csv")
        .into_iter()
        .map(|r| r[..6].to_vec())
        .collect();
    let targets: Vec<Iso3> = qs.iter().map(|q| chain.flange_in_base(q)).collect();
    let warm: Vec<Vec<Real>> = qs
        .iter()
        .map(|q| {
            q.iter()
                .zip(&chain.joints)
                .map(|(v, j)| (v + 0.1).clamp(j.limits.min, j.limits.max))
                .collect()
        })
        .collect();
    let config = IkConfig::default();

    let mut g = c.benchmark_group("kinematics");
    let mut i = 0;
    g.bench_function("fk/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(chain.flange_in_base(black_box(&qs[i])))
        })
    });
    g.bench_function("jacobian/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(chain.jacobian(black_box(&qs[i])))
        })
    });
    g.bench_function("singularity_measure/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(chain.singularity_measure(black_box(&qs[i])))
        })
    });
    let mut sols = empty_solutions();
    g.bench_function("ik_closed_form_all8/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(ik.solve_all(black_box(&targets[i]), &warm[i], &mut sols));
        })
    });
    g.bench_function("ik_solve_keep_configuration/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(ik.solve(&chain, black_box(&targets[i]), &warm[i], &config)).ok()
        })
    });
    let known: Vec<_> = warm
        .iter()
        .map(|q| ik.configuration_of(&chain, q))
        .collect();
    g.bench_function("ik_solve_known_configuration/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(ik.solve_in(&chain, black_box(&targets[i]), &warm[i], known[i], &config)).ok()
        })
    });
    g.bench_function("ik_dls_warm/puma560", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(dls(&chain, black_box(&targets[i]), &warm[i], &config)).ok()
        })
    });
    g.finish();

    let rnea_rows = rows("puma560_rnea.csv");
    let mut ws = DynamicsWorkspace::default();
    let gravity = Vec3::new(0.0, 0.0, -9810.0);
    let mut g = c.benchmark_group("dynamics");
    let mut k = 0;
    g.bench_function("rnea/puma560", |b| {
        b.iter(|| {
            k = (k + 1) % rnea_rows.len();
            let r = &rnea_rows[k];
            black_box(chain.inverse_dynamics(
                black_box(&r[0..6]),
                black_box(&r[6..12]),
                black_box(&r[12..18]),
                &gravity,
                &mut ws,
            ))
        })
    });
    g.finish();
}

fn main() {
    if std::env::var("LM_BENCH_CLOCK").as_deref() == Ok("thread-cpu") {
        let mut c = Criterion::default()
            .with_measurement(lm_benches::ThreadCpuTime)
            .configure_from_args();
        kinematics(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        kinematics(&mut c);
        c.final_summary();
    }
}
