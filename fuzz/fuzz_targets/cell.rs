//! Cells on arbitrary input: the cell loader on arbitrary TOML (with a real
//! URDF, meshes and a finger beside it, so that a valid robot section goes
//! as far as loading them), the URDF loader on arbitrary text, and the mesh
//! loaders (OBJ, STL, COLLADA) on arbitrary bytes. Nothing may panic or
//! hang; a loaded cell's numbers are finite where the loader promises it.
//!
//! The first byte chooses the loader, the rest is its input:
//! 0 cell TOML, 1 URDF, 2 OBJ, 3 STL, 4 COLLADA (others: cell TOML).
//!
//! `cargo +nightly fuzz run cell` (from this folder's parent).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::cell::{Cell, CellOptions};
use lm::math::Vec3;
use lm::robot::mesh::TriMesh;
use lm::robot::urdf::{parse_urdf, UrdfOptions};
use std::path::PathBuf;
use std::sync::OnceLock;

/// A private folder with the models a fuzzed cell may name: `arm.urdf`
/// (the SCARA), `finger.obj`, `cube.obj`.
fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("lm-fuzz-cell-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
        for (from, to) in [
            ("scara/scara.urdf", "arm.urdf"),
            ("puma560/puma560.urdf", "puma.urdf"),
            ("gripper/finger.obj", "finger.obj"),
            ("objects/cube.obj", "cube.obj"),
        ] {
            std::fs::copy(format!("{models}/{from}"), d.join(to)).unwrap();
        }
        d
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else { return };
    let dir = dir();
    match which {
        1..=4 => {
            if which == 1 {
                let Ok(text) = std::str::from_utf8(rest) else { return };
                let _ = parse_urdf(text, &dir.join("fuzz.urdf"), &UrdfOptions::default());
                return;
            }
            let ext = ["obj", "stl", "dae"][which as usize - 2];
            let path = dir.join(format!("fuzz.{ext}"));
            std::fs::write(&path, rest).unwrap();
            if let Ok(m) = TriMesh::load(&path, Vec3::new(1.0, 1.0, 1.0)) {
                assert!(!m.triangles.is_empty());
                assert!(m.vertices.iter().all(|v| v.iter().all(|c| c.is_finite())));
                let n = m.vertices.len();
                assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
            }
        }
        _ => {
            let Ok(text) = std::str::from_utf8(rest) else { return };
            if let Ok(c) = Cell::parse(text, &dir.join("cell.toml"), &CellOptions::default()) {
                let e = &c.executive;
                assert!(e.trajectory_period.is_finite() && e.trajectory_period > 0.0);
                assert!(e.servo_period.is_finite() && e.servo_period > 0.0);
                assert!(e.controller_ips.is_finite() && e.controller_ips > 0.0);
                for r in &c.robots {
                    assert!(r.joint_acceleration.iter().all(|a| a.is_finite() && *a > 0.0));
                    for j in &r.arm.chain.joints {
                        assert!(j.limits.velocity.is_finite() && j.limits.velocity > 0.0);
                    }
                }
            }
        }
    }
});
