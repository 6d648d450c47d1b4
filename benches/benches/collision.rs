//! The collision check per trajectory sample: the default cell's PUMA 560
//! with its two fingers against a table and ten objects (the cell's cube and
//! pallet and eight more cubes on the table and around the arm), one sample
//! being the swept check of the step from the last joints (conservative
//! advancement over the straight joint line, the broad phase on grown
//! boxes) and the clearance to every solid not the robot's. The arm goes
//! through a cycle of 20 ms steps of a joint motion at full speed that
//! passes 10–60 mm above the objects.
//!
//! The figure of merit is the time per sample (wall, or the thread's CPU
//! time with `LM_BENCH_CLOCK=thread-cpu`).

use criterion::measurement::Measurement;
use criterion::Criterion;
use lm::cell::{Cell, CellOptions};
use lm::collision::World;
use lm::executive::contacts::Contacts;
use lm::math::{Iso3, Real, Vec3};
use lm::robot::TriMesh;
use std::path::Path;

fn cube(h: Real) -> TriMesh {
    let mut vertices = Vec::new();
    for k in 0..8 {
        let s = |b: usize| if k & b == 0 { -h } else { h };
        vertices.push(Vec3::new(s(1), s(2), s(4) + h));
    }
    TriMesh {
        vertices,
        triangles: vec![
            [0, 1, 2],
            [1, 3, 2],
            [4, 6, 5],
            [5, 6, 7],
            [0, 4, 1],
            [1, 4, 5],
        ],
    }
}

/// The world: the default cell (table, cube, pallet) and eight more cubes.
fn world() -> (World, Vec<Vec<Real>>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    let cell = Cell::load(&path, &CellOptions::default()).expect("default cell");
    let mut w = Contacts::for_cell(&cell).world;
    for k in 0..8 {
        let a = k as Real * 0.4 - 1.4;
        let pose = Iso3::translation(650.0 * a.cos(), 650.0 * a.sin(), 0.0);
        w.add_object(&format!("box{k}"), &cube(25.0), pose).unwrap();
    }
    // a cycle of joint samples: joint 1 swinging ±1 rad over the objects
    // with the arm lowered, 20 ms apart at 2 rad/s on joint 1
    let home = cell.robots[0].home;
    let mut qs = Vec::new();
    for i in 0..100 {
        let phase = (i as Real / 100.0) * std::f64::consts::TAU;
        let mut q = home.as_slice().to_vec();
        q[0] = phase.sin();
        q[1] -= 0.72 + 0.05 * (2.0 * phase).cos();
        qs.push(q);
    }
    (w, qs)
}

fn bench<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let (mut w, qs) = world();
    assert_eq!(
        w.solids
            .iter()
            .filter(|s| s.name.starts_with("box"))
            .count(),
        8
    );
    let mut i = 0usize;
    let mut tracker = lm::collision::ClearanceTracker::default();
    let mut closest = Real::INFINITY;
    w.place(0, &qs[0]);
    let mut step = |w: &mut World| {
        i = (i + 1) % qs.len();
        let hit = w.sweep(0, &qs[i], &|_, _| false).hit;
        // the clearance as the executive measures it: only pairs whose
        // lower bound is below the best found and below the closest
        // approach of the motion so far (the cycle is taken as one motion)
        if i == 0 {
            closest = Real::INFINITY;
        }
        let c = w.clearance_tracked(0, &mut tracker, closest);
        if let Some(c) = c {
            closest = c.distance;
        }
        (hit.is_none(), c.map(|c| c.distance))
    };
    // the cycle touches nothing, and passes close
    let mut min = Real::INFINITY;
    let queries: u32 = (1..=qs.len())
        .map(|k| {
            let mut w2 = w.clone();
            w2.place(0, &qs[k - 1]);
            w2.sweep(0, &qs[k % qs.len()], &|_, _| false).queries
        })
        .sum();
    eprintln!(
        "collision/sample: {:.1} distance queries per swept step",
        queries as Real / qs.len() as Real
    );
    for _ in 0..qs.len() {
        let (free, c) = step(&mut w);
        assert!(free, "the bench cycle must not collide");
        min = min.min(c.unwrap_or(Real::INFINITY));
    }
    eprintln!("collision/sample: closest approach over the cycle {min:.1} mm");
    if let Ok(path) = std::env::var("LM_COLLISION_SCENE") {
        write_scene(&path, &w, &qs);
    }
    c.bench_function("collision/sample", |b| b.iter(|| step(&mut w)));
}

/// The bench's world for benches/peers/collision_fcl.py: every solid
/// (name, robot's or not, shape) and its pose in STATION at each sample of
/// the cycle (x y z and quaternion w x y z), as JSON.
fn write_scene(path: &str, w: &World, qs: &[Vec<Real>]) {
    use lm::collision::adapter::ShapeDescription as D;
    let v3 = |v: &[Real; 3]| format!("[{}, {}, {}]", v[0], v[1], v[2]);
    let mut w = w.clone();
    let own = w.robots[0].solids.clone();
    let mut solids = Vec::new();
    for (id, s) in w.solids.iter().enumerate() {
        let shape = match s.shape.describe() {
            D::Cuboid(h) => format!("{{\"cuboid\": {}}}", v3(&h)),
            D::Cylinder {
                radius,
                half_length,
            } => format!("{{\"cylinder_y\": [{radius}, {half_length}]}}"),
            D::Ball(r) => format!("{{\"ball\": {r}}}"),
            D::Capsule { a, b, radius } => {
                format!("{{\"capsule\": [{}, {}, {radius}]}}", v3(&a), v3(&b))
            }
            D::Hull(p) => format!(
                "{{\"hull\": [{}]}}",
                p.iter().map(v3).collect::<Vec<_>>().join(", ")
            ),
        };
        solids.push(format!(
            "{{\"name\": \"{}\", \"robot\": {}, \"shape\": {shape}}}",
            s.name,
            own.contains(&id)
        ));
    }
    // the pairs LM checks (robot's solid first)
    let pairs: Vec<String> = w
        .pairs_of(0)
        .iter()
        .map(|(a, b)| format!("[{a}, {b}]"))
        .collect();
    let mut samples = Vec::new();
    for q in qs {
        w.place(0, q);
        let poses: Vec<String> = (0..w.solids.len())
            .map(|id| {
                let p = w.pose(id);
                let t = p.translation.vector;
                let r = p.rotation;
                format!(
                    "[{}, {}, {}, {}, {}, {}, {}]",
                    t.x, t.y, t.z, r.w, r.i, r.j, r.k
                )
            })
            .collect();
        samples.push(format!("[{}]", poses.join(", ")));
    }
    let json = format!(
        "{{\"generator\": \"benches/benches/collision.rs (LM_COLLISION_SCENE)\",\n \"solids\": [{}],\n \"pairs\": [{}],\n \"samples\": [{}]}}\n",
        solids.join(",\n  "),
        pairs.join(", "),
        samples.join(",\n  ")
    );
    std::fs::write(path, json).expect("write the scene");
    eprintln!("collision/sample: scene written to {path}");
}

/// `LM_BENCH_CLOCK=thread-cpu` measures the thread's CPU time (a loaded
/// machine inflates wall time), as the kinematics bench does.
fn main() {
    if std::env::var("LM_BENCH_CLOCK").as_deref() == Ok("thread-cpu") {
        let mut c = Criterion::default()
            .with_measurement(lm_benches::ThreadCpuTime)
            .configure_from_args();
        bench(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        bench(&mut c);
        c.final_summary();
    }
}
