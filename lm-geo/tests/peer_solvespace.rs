//! The solver against SolveSpace (python-solvespace, a numerical geometric
//! constraint solver) on the same situations: tests/data/solvespace.json,
//! written by benches/peers/solvespace_peer.py. Complete situations agree
//! to 1e-6 mm on the placed frame's origin and on points 100 mm along its
//! axes; every situation's count of free DOF is SolveSpace's.

use lm::math::Vec3;
use lm_geo::solve::{solve, Constraint, Entity, Relation, SolveError, SolveOptions};
use serde_json::Value;
use std::path::PathBuf;

fn data() -> Value {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/solvespace.json");
    let text = std::fs::read_to_string(&p).expect("tests/data/solvespace.json");
    serde_json::from_str(&text).expect("valid JSON")
}

fn vec3(v: &Value) -> Vec3 {
    let a = v.as_array().expect("a 3-vector");
    assert_eq!(a.len(), 3);
    Vec3::new(
        a[0].as_f64().expect("number"),
        a[1].as_f64().expect("number"),
        a[2].as_f64().expect("number"),
    )
}

fn entity(v: &Value) -> Entity {
    let p = vec3(&v["point"]);
    match v["kind"].as_str().expect("kind") {
        "plane" => Entity::Plane {
            point: p,
            normal: vec3(&v["normal"]),
        },
        "line" => Entity::Line {
            point: p,
            direction: vec3(&v["direction"]),
        },
        "point" => Entity::Point(p),
        k => panic!("unknown entity kind {k}"),
    }
}

fn constraint(v: &Value) -> Constraint {
    let d = || v["distance"].as_f64().expect("a distance");
    let relation = match v["relation"].as_str().expect("relation") {
        "against" => Relation::Against(d()),
        "parallel_planes" => Relation::ParallelPlanes(d()),
        "aligned" => Relation::Aligned,
        "parallel_lines" => Relation::ParallelLines,
        "on" => Relation::On,
        r => panic!("unknown relation {r}"),
    };
    Constraint {
        relation,
        placed: entity(&v["placed"]),
        reference: entity(&v["reference"]),
    }
}

#[test]
fn situations_agree_with_solvespace() {
    let doc = data();
    let lever = doc["lever_mm"].as_f64().expect("lever_mm");
    let cases = doc["situations"].as_array().expect("situations");
    let (mut complete, mut free) = (0, 0);
    for case in cases {
        let name = case["name"].as_str().expect("name");
        let cs: Vec<Constraint> = case["constraints"]
            .as_array()
            .expect("constraints")
            .iter()
            .map(constraint)
            .collect();
        let peer = &case["solvespace"];
        let peer_dof = peer["dof"]
            .as_u64()
            .unwrap_or_else(|| panic!("{name}: SolveSpace found no answer: {peer}"));
        // No SYMETRIE axis: SolveSpace has none, a turn about one is a
        // freedom for both.
        let ours = solve(&cs, None, &SolveOptions::default());
        let our_dof: u64 = match &ours {
            Ok(_) => 0,
            Err(SolveError::Underconstrained { freedoms }) => {
                freedoms.iter().map(|f| u64::from(f.dof())).sum()
            }
            Err(e) => panic!("{name}: {e}"),
        };
        assert_eq!(our_dof, peer_dof, "{name}: free DOF");
        let Ok(sol) = ours else {
            free += 1;
            continue;
        };
        let t = sol.placed_in_reference;
        let origin = vec3(&peer["origin"]);
        let axes: Vec<Vec3> = peer["axes"]
            .as_array()
            .expect("axes")
            .iter()
            .map(vec3)
            .collect();
        let ours_at = |local: Vec3| t.transform_point(&local.into()).coords;
        let mut worst: f64 = (ours_at(Vec3::zeros()) - origin).norm();
        for (k, axis) in axes.iter().enumerate() {
            let e = Vec3::from_fn(|i, _| if i == k { lever } else { 0.0 });
            worst = worst.max((ours_at(e) - (origin + axis * lever)).norm());
        }
        assert!(
            worst < 1e-6,
            "{name}: {worst:e} mm from SolveSpace's answer\nours {t:?}\npeer {peer}"
        );
        complete += 1;
    }
    // The data file holds both kinds; an emptied one fails here.
    assert!(
        complete >= 13 && free >= 5,
        "{complete} complete, {free} free"
    );
}
