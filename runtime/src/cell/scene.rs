//! The `[[object]]` and `[[camera]]` sections: the parts in the cell, the
//! uncertainty of where they are, and the cameras VISION reads.

use std::path::PathBuf;
use std::sync::Arc;

use serde::Deserialize;

use super::{pose6, CellError, Ctx};
use crate::math::{Iso3, Vec3};
use crate::robot::TriMesh;

/// A position and an angle spread [mm, rad] (standard deviations).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    #[serde(default)]
    pub position: f64,
    #[serde(default)]
    pub angle: f64,
}

impl Uncertainty {
    fn check(&self, ctx: &Ctx, key: &str) -> Result<Uncertainty, CellError> {
        Ok(Uncertainty {
            position: ctx.non_negative(&format!("{key}.position"), self.position)?,
            angle: ctx.non_negative(&format!("{key}.angle"), self.angle)?,
        })
    }
}

/// `[[object]]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    pub name: String,
    /// The number VISION(id, k) locates.
    pub id: u32,
    /// OBJ or STL [mm].
    pub mesh: PathBuf,
    /// `[x, y, z, psi, theta, phi]` in STATION [mm, rad].
    #[serde(default)]
    pub pose: [f64; 6],
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// Part of the cell's furniture (a table, a fixture fixed in STATION):
    /// fingers closing on it do not take it (docs/decisions-tools.md).
    #[serde(default)]
    pub fixture: bool,
}

/// A checked object.
#[derive(Clone, Debug)]
pub struct CellObject {
    pub name: String,
    pub id: u32,
    pub mesh: Arc<TriMesh>,
    /// the convex pieces of a non-convex part: the named groups of an OBJ
    /// mesh that has several (each one's points, in the object's frame);
    /// empty for a mesh taken whole, as its convex hull
    pub pieces: Vec<TriMesh>,
    pub mesh_path: PathBuf,
    pub pose_in_station: Iso3,
    pub uncertainty: Uncertainty,
    /// a fixture: never grasped by the fingers
    pub fixture: bool,
}

pub(crate) fn check_objects(
    ctx: &Ctx,
    raw: &[ObjectSection],
) -> Result<Vec<CellObject>, CellError> {
    let mut out: Vec<CellObject> = Vec::with_capacity(raw.len());
    for (i, o) in raw.iter().enumerate() {
        let key = format!("object[{i}]");
        if o.name.is_empty() {
            return Err(ctx.invalid(format!("{key}.name"), "a non-empty name", "\"\""));
        }
        if out.iter().any(|p| p.name == o.name) {
            return Err(ctx.invalid(format!("{key}.name"), "a name no other object has", &o.name));
        }
        if out.iter().any(|p| p.id == o.id) {
            return Err(ctx.invalid(format!("{key}.id"), "an id no other object has", o.id));
        }
        let mesh_key = format!("{key}.mesh");
        let mesh_path = ctx.existing_path(&mesh_key, &o.mesh)?;
        let mesh = TriMesh::load(&mesh_path, Vec3::repeat(1.0))
            .map_err(|source| ctx.mesh(&mesh_key, source))?;
        let pieces = obj_pieces(&mesh_path).map_err(|source| ctx.mesh(&mesh_key, source))?;
        if let Some(k) = pieces.iter().position(|p| !spans_volume(&p.vertices)) {
            return Err(ctx.invalid(
                mesh_key,
                "groups that each span a volume (each group of an OBJ of several is a convex piece)",
                format!("group {} is flat", k + 1),
            ));
        }
        out.push(CellObject {
            name: o.name.clone(),
            id: o.id,
            mesh: Arc::new(mesh),
            pieces,
            mesh_path,
            pose_in_station: pose6(ctx, &format!("{key}.pose"), &o.pose)?,
            uncertainty: o.uncertainty.check(ctx, &format!("{key}.uncertainty"))?,
            fixture: o.fixture,
        });
    }
    Ok(out)
}

/// The convex pieces of an OBJ mesh of several named groups (`g` or `o`
/// lines): each group with faces is one piece, its points those its faces
/// use (the collision world takes each piece's convex hull). None for
/// another format or an OBJ of one group: the whole mesh is one hull.
fn obj_pieces(path: &std::path::Path) -> Result<Vec<TriMesh>, crate::robot::MeshError> {
    let is_obj = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if !is_obj {
        return Ok(Vec::new());
    }
    let pieces: Vec<TriMesh> = crate::robot::load_obj_groups(path)?
        .into_iter()
        .filter_map(|g| {
            let mut used: Vec<u32> = g
                .faces
                .iter()
                .filter(|f| f.len() >= 3)
                .flatten()
                .copied()
                .collect();
            used.sort_unstable();
            used.dedup();
            let vertices: Vec<Vec3> = used
                .iter()
                .filter_map(|&i| g.vertices.get(i as usize).copied())
                .collect();
            (!vertices.is_empty()).then_some(TriMesh {
                vertices,
                triangles: Vec::new(),
            })
        })
        .collect();
    Ok(if pieces.len() > 1 { pieces } else { Vec::new() })
}

/// Whether points span a volume (not all on one plane) [mm].
fn spans_volume(points: &[Vec3]) -> bool {
    let Some(a) = points.first() else {
        return false;
    };
    let Some(b) = points.iter().find(|p| (*p - a).norm() > 1e-9) else {
        return false;
    };
    let Some(n) = points
        .iter()
        .map(|c| (b - a).cross(&(c - a)))
        .find(|n| n.norm() > 1e-9)
    else {
        return false;
    };
    points
        .iter()
        .any(|d| n.normalize().dot(&(d - a)).abs() > 1e-6)
}

/// `[[camera]]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// k of VISION(n, k).
    pub id: u32,
    #[serde(default)]
    pub noise: Uncertainty,
    /// VISION(id) reports this object's pose.
    #[serde(default)]
    pub tracks: Option<String>,
    /// Or a point moving along a path file (seam following).
    #[serde(default)]
    pub tracks_path: Option<PathBuf>,
}

/// What a camera's VISION(k) with one argument follows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tracking {
    Nothing,
    /// The object of that name.
    Object(String),
    /// A path file.
    Path(PathBuf),
}

/// A checked camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub id: u32,
    pub noise: Uncertainty,
    pub tracks: Tracking,
}

pub(crate) fn check_cameras(
    ctx: &Ctx,
    raw: &[CameraSection],
    objects: &[CellObject],
) -> Result<Vec<Camera>, CellError> {
    let mut out: Vec<Camera> = Vec::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        let key = format!("camera[{i}]");
        if out.iter().any(|o| o.id == c.id) {
            return Err(ctx.invalid(format!("{key}.id"), "an id no other camera has", c.id));
        }
        let tracks = match (&c.tracks, &c.tracks_path) {
            (Some(_), Some(_)) => {
                return Err(ctx.invalid(
                    format!("{key}.tracks_path"),
                    "either tracks or tracks_path, not both",
                    "both",
                ))
            }
            (Some(name), None) => {
                if !objects.iter().any(|o| &o.name == name) {
                    return Err(ctx.invalid(
                        format!("{key}.tracks"),
                        "the name of an [[object]] of the cell",
                        name,
                    ));
                }
                Tracking::Object(name.clone())
            }
            (None, Some(p)) => Tracking::Path(ctx.existing_path(&format!("{key}.tracks_path"), p)?),
            (None, None) => Tracking::Nothing,
        };
        out.push(Camera {
            id: c.id,
            noise: c.noise.check(ctx, &format!("{key}.noise"))?,
            tracks,
        });
    }
    Ok(out)
}
