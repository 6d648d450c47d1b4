//! Entities taken from named groups (`g` / `o`) of an OBJ mesh: a plane
//! fitted to a face group, a line through an edge group, each checked to
//! 0.01 mm.

use crate::solve::Entity;
use lm::math::{Mat3, Real, Vec3};
use std::path::{Path, PathBuf};

/// How far a group's vertices may stray from its plane or line [mm].
pub const FLATNESS_MM: Real = 0.01;

/// Why a model's mesh gives no entity. Reading the file is runtime's
/// ([`lm::robot::MeshError`]); what is added here is about the groups.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error(transparent)]
    Read(#[from] lm::robot::MeshError),
    #[error("an STL file has no groups: {path} can serve as MAILLAGE only, FACE and ARETE need an OBJ mesh")]
    NoGroups { path: PathBuf },
    #[error("no group `{group}` in the mesh {path}")]
    NoGroup { group: String, path: PathBuf },
    #[error("the group `{group}` of {path} is not planar: a vertex is {deviation:.4} mm off its best plane (at most 0.01 mm)")]
    NotPlanar {
        group: String,
        path: PathBuf,
        deviation: Real,
    },
    #[error("the group `{group}` of {path} is not straight: a vertex is {deviation:.4} mm off its best line (at most 0.01 mm)")]
    NotStraight {
        group: String,
        path: PathBuf,
        deviation: Real,
    },
    #[error("the group `{group}` of {path} has too few vertices ({count}) for {what}")]
    TooFew {
        group: String,
        path: PathBuf,
        count: usize,
        what: &'static str,
    },
}

/// A group: its polygons' corners, one point per corner (a vertex shared
/// by two polygons counts twice in the fit, as it weighs in both), and the
/// polygons as indices into `points`.
#[derive(Clone, Debug, Default)]
struct Group {
    points: Vec<Vec3>,
    polygons: Vec<Vec<usize>>,
}

/// An OBJ mesh's groups [mm].
#[derive(Clone, Debug)]
pub struct Mesh {
    path: PathBuf,
    groups: Vec<(String, Group)>,
}

impl Mesh {
    pub fn load(path: &Path) -> Result<Mesh, MeshError> {
        let is_stl = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
        if is_stl {
            // Accepted as a display/collision mesh; groups are asked for later.
            std::fs::metadata(path).map_err(|source| lm::robot::MeshError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            return Ok(Mesh {
                path: path.to_path_buf(),
                groups: Vec::new(),
            });
        }
        let mut groups: Vec<(String, Group)> = Vec::new();
        // Blocks of one name, wherever they are in the file, make one group.
        for block in lm::robot::load_obj_groups(path)? {
            let gi = match groups.iter().position(|(n, _)| *n == block.name) {
                Some(i) => i,
                None => {
                    groups.push((block.name.clone(), Group::default()));
                    groups.len() - 1
                }
            };
            let g = &mut groups[gi].1;
            for face in &block.faces {
                let mut poly = Vec::with_capacity(face.len());
                for &i in face {
                    g.points.push(block.vertices[i as usize]);
                    poly.push(g.points.len() - 1);
                }
                g.polygons.push(poly);
            }
        }
        Ok(Mesh {
            path: path.to_path_buf(),
            groups,
        })
    }

    fn group(&self, name: &str) -> Result<&Group, MeshError> {
        if self.groups.is_empty() {
            return Err(MeshError::NoGroups {
                path: self.path.clone(),
            });
        }
        self.groups
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, g)| g)
            .ok_or_else(|| MeshError::NoGroup {
                group: name.to_string(),
                path: self.path.clone(),
            })
    }

    /// The plane of a face group, its normal oriented as the faces' winding
    /// (counter-clockwise seen from outside, the OBJ convention).
    pub fn plane(&self, name: &str) -> Result<Entity, MeshError> {
        let g = self.group(name)?;
        if g.points.len() < 3 {
            return Err(MeshError::TooFew {
                group: name.into(),
                path: self.path.clone(),
                count: g.points.len(),
                what: "a plane",
            });
        }
        let (c, eig) = spread(&g.points);
        let (imin, _) =
            eig.eigenvalues
                .iter()
                .enumerate()
                .fold(
                    (0, Real::INFINITY),
                    |b, (i, &v)| if v < b.1 { (i, v) } else { b },
                );
        let mut normal: Vec3 = eig.eigenvectors.column(imin).into();
        // Newell's normal of the polygons gives the outward side.
        let mut newell = Vec3::zeros();
        for poly in &g.polygons {
            for k in 0..poly.len() {
                let a = g.points[poly[k]];
                let b = g.points[poly[(k + 1) % poly.len()]];
                newell += (a - c).cross(&(b - c));
            }
        }
        if newell.dot(&normal) < 0.0 {
            normal = -normal;
        }
        let deviation = g
            .points
            .iter()
            .map(|p| (p - c).dot(&normal).abs())
            .fold(0.0, Real::max);
        if deviation > FLATNESS_MM {
            return Err(MeshError::NotPlanar {
                group: name.into(),
                path: self.path.clone(),
                deviation,
            });
        }
        Ok(Entity::Plane { point: c, normal })
    }

    /// The line through an edge group, directed from its first vertex
    /// towards the farthest one.
    pub fn line(&self, name: &str) -> Result<Entity, MeshError> {
        let g = self.group(name)?;
        let first = g.points.first().copied().unwrap_or_default();
        let far = g.points.iter().copied().fold(first, |b, p| {
            if (p - first).norm() > (b - first).norm() {
                p
            } else {
                b
            }
        });
        if (far - first).norm() < 1e-9 {
            return Err(MeshError::TooFew {
                group: name.into(),
                path: self.path.clone(),
                count: g.points.len(),
                what: "a line (two distinct vertices)",
            });
        }
        let (c, eig) = spread(&g.points);
        let (imax, _) =
            eig.eigenvalues
                .iter()
                .enumerate()
                .fold(
                    (0, Real::NEG_INFINITY),
                    |b, (i, &v)| if v > b.1 { (i, v) } else { b },
                );
        let mut direction: Vec3 = eig.eigenvectors.column(imax).into();
        if direction.dot(&(far - first)) < 0.0 {
            direction = -direction;
        }
        let deviation = g
            .points
            .iter()
            .map(|p| {
                let d = p - c;
                (d - direction * direction.dot(&d)).norm()
            })
            .fold(0.0, Real::max);
        if deviation > FLATNESS_MM {
            return Err(MeshError::NotStraight {
                group: name.into(),
                path: self.path.clone(),
                deviation,
            });
        }
        Ok(Entity::Line {
            point: c,
            direction,
        })
    }
}

/// Centroid and eigen-decomposition of the scatter matrix.
fn spread(points: &[Vec3]) -> (Vec3, nalgebra::SymmetricEigen<Real, nalgebra::U3>) {
    let c = points.iter().sum::<Vec3>() / points.len() as Real;
    let mut m = Mat3::zeros();
    for p in points {
        let d = p - c;
        m += d * d.transpose();
    }
    (c, nalgebra::SymmetricEigen::new(m))
}
