//! Mesh files: COLLADA (with its unit and node transforms), file
//! extensions in any case, and vertices that are not finite points.

use lm::math::Vec3;
use lm::robot::mesh::{MeshError, TriMesh};
use std::path::PathBuf;

fn mesh(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/meshes")
        .join(name)
}

fn close(a: &Vec3, b: &Vec3) -> bool {
    // mesh files hold f32 coordinates
    (a - b).norm() < 1e-4
}

#[test]
fn collada_is_read_with_its_unit() {
    // 10 cm cube, standing on z = 0; metres → mm as the URDF loader
    // scales.
    for name in ["cube_cm.dae", "CUBE_UPPER.DAE"] {
        let m = TriMesh::load(&mesh(name), Vec3::repeat(1000.0)).unwrap();
        assert_eq!(m.triangles.len(), 12, "{name}");
        assert!(m.vertices.len() >= 8, "{name}");
        let (lo, hi) = m.bounds();
        assert!(close(&lo, &Vec3::new(-50.0, -50.0, 0.0)), "{name}: {lo}");
        assert!(close(&hi, &Vec3::new(50.0, 50.0, 100.0)), "{name}: {hi}");
    }
}

/// A node's `<matrix>` translation is in the file's unit as its vertices
/// are: 5 cm is 50 mm (mesh-loader alone made it 5 m, ≈ 4950 mm here).
#[test]
fn a_collada_node_translation_is_in_the_files_unit() {
    let m = TriMesh::load(&mesh("cube_cm_matrix.dae"), Vec3::repeat(1000.0)).unwrap();
    let (lo, hi) = m.bounds();
    assert!(close(&lo, &Vec3::new(0.0, -50.0, 0.0)), "{lo}");
    assert!(close(&hi, &Vec3::new(100.0, 50.0, 100.0)), "{hi}");
}

#[test]
fn a_nan_vertex_is_refused_naming_the_file_and_vertex() {
    let e = TriMesh::load(&mesh("nan_vertex.obj"), Vec3::repeat(1.0)).unwrap_err();
    assert!(matches!(e, MeshError::NonFinite { vertex: 3, .. }), "{e:?}");
    let m = e.to_string();
    assert!(m.contains("nan_vertex.obj"), "{m}");
    assert!(m.contains("vertex 3 is not a finite point"), "{m}");
}

/// Found by the `cell` fuzz target: mesh-loader indexed an empty position
/// array (an accessor whose parameter type is not `float`) and panicked.
#[test]
fn a_collada_file_whose_parts_do_not_fit_is_refused_not_a_panic() {
    let e = TriMesh::load(&mesh("collada_bad_accessor.dae"), Vec3::repeat(1.0)).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::Parse {
                format: "COLLADA",
                ..
            }
        ),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(
        m.contains("collada_bad_accessor.dae: not a valid COLLADA mesh"),
        "{m}"
    );
}

#[test]
fn an_unknown_format_names_the_formats_read() {
    let e = TriMesh::load(&mesh("model.ply"), Vec3::repeat(1.0)).unwrap_err();
    assert!(e.to_string().contains("expected .obj, .stl or .dae"), "{e}");
}
