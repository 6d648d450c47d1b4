//! The model base: `.geo` text, entities from OBJ groups, and the errors
//! that name the group.

use lm::diagnostic::FileId;
use lm_geo::model::parse;
use lm_geo::solve::Entity;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models")
}

fn errors(text: &str) -> Vec<String> {
    match parse(text, FileId(0), &dir().join("m.geo")) {
        Ok(m) => panic!("parsed: {m:?}"),
        Err(ds) => ds.into_iter().map(|d| d.message).collect(),
    }
}

#[test]
fn a_face_from_the_mesh_is_fitted_and_oriented() {
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/prise_boite/models/pince.geo");
    let text = std::fs::read_to_string(&p).expect("pince.geo");
    let m = parse(&text, FileId(0), &p).expect("pince parses");
    let Some(Entity::Plane { point, normal }) = m.entity("FACE_1").map(|e| e.entity) else {
        panic!("{m:?}");
    };
    assert!(
        (point.y - 10.0).abs() < 1e-12 && (normal.y - 1.0).abs() < 1e-12,
        "{point:?} {normal:?}"
    );
}

#[test]
fn a_warped_face_and_a_bent_edge_are_errors_naming_the_group() {
    let e = errors("OBJET o; MAILLAGE \"tordu.obj\"; PLAN p FACE \"tordu\"; FINOBJET;");
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].contains("the group `tordu`") && e[0].contains("is not planar"),
        "{e:?}"
    );
    let e = errors("OBJECT o; MESH \"tordu.obj\"; LINE l EDGE \"coude\"; ENDOBJECT;");
    assert!(
        e[0].contains("the group `coude`") && e[0].contains("is not straight"),
        "{e:?}"
    );
    let e = errors("OBJET o; MAILLAGE \"tordu.obj\"; PLAN p FACE \"absent\"; FINOBJET;");
    assert!(e[0].contains("no group `absent`"), "{e:?}");
}

#[test]
fn a_non_finite_vertex_is_refused_by_the_shared_reader() {
    let e = errors("OBJET o; MAILLAGE \"nan.obj\"; PLAN p FACE \"creux\"; FINOBJET;");
    assert!(
        e[0].contains("nan.obj") && e[0].contains("vertex 3 is not a finite point"),
        "{e:?}"
    );
    let e = errors("OBJET o; MAILLAGE \"absent.obj\"; FINOBJET;");
    assert!(
        e[0].contains("absent.obj") && e[0].contains("cannot read the mesh"),
        "{e:?}"
    );
}

#[test]
fn syntax_errors_point_into_the_model() {
    let e = errors("OBJET o;\n  PLAN p POINT (0, 0) NORMALE (0, 0, 1);\nFINOBJET;");
    assert_eq!(e, vec!["expected `,`, found `)`".to_string()]);
    let e = errors("OBJET o; PLAN p POINT (0,0,0) NORMALE (0,0,0); SYMETRIE AXE p; FINOBJET;");
    assert!(e.iter().any(|m| m.contains("not a direction")), "{e:?}");
}
