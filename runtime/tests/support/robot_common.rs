//! Shared helpers of the robot tests: model paths, loading, seeded joint
//! vectors and pose comparison.
#![allow(dead_code)]

use std::path::PathBuf;

use lm::math::{Iso3, Real, Vec3};
use lm::robot::{load_urdf, Chain, JointVec, TriMesh, UrdfOptions};

/// example-robot-data's `share/example-robot-data` folder: from
/// `EXAMPLE_ROBOT_DATA_SHARE`, or found by the `python3` on PATH (as
/// benches/peers/make_data.py finds it); None without the package.
pub fn example_robot_data_share() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("EXAMPLE_ROBOT_DATA_SHARE") {
        return Some(PathBuf::from(p));
    }
    let script = "from importlib.metadata import distribution\n\
                  from pathlib import Path\n\
                  d = distribution('example-robot-data')\n\
                  print(next(Path(d.locate_file(f)).parent for f in d.files \
                  if str(f).endswith('share/example-robot-data/package.xml')))";
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn model(rel: &str) -> PathBuf {
    repo().join("models").join(rel)
}

pub fn load(rel: &str) -> Chain {
    match load_urdf(&model(rel), &UrdfOptions::default()) {
        Ok(l) => l.chain,
        Err(e) => panic!("{rel}: {e}"),
    }
}

/// A tiny seeded generator (SplitMix64), so test data is reproducible
/// without another dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * ((self.next_u64() >> 11) as Real / (1u64 << 53) as Real)
    }
}

/// A random joint vector strictly inside the limits (continuous joints in
/// (−π, π)), `margin` of each range kept free at both ends.
pub fn random_q(chain: &Chain, rng: &mut Rng, margin: Real) -> JointVec {
    let mut q = chain.zero();
    for (v, j) in q.iter_mut().zip(&chain.joints) {
        let (lo, hi) = if j.limits.min.is_finite() {
            (j.limits.min, j.limits.max)
        } else {
            (-3.1, 3.1)
        };
        let m = (hi - lo) * margin;
        *v = rng.uniform(lo + m, hi - m);
    }
    q
}

/// Position error [mm] and angle error [rad] between two poses.
pub fn pose_diff(a: &Iso3, b: &Iso3) -> (Real, Real) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

/// A box mesh [mm] from `lo` to `hi`.
pub fn box_mesh(lo: Vec3, hi: Vec3) -> TriMesh {
    let vertices = (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    TriMesh {
        vertices,
        triangles,
    }
}
