//! The one door to parry3d-f64: the robot module's shapes and meshes turned
//! into parry shapes, and the queries the other files ask. parry is built on
//! the same nalgebra as [`crate::math`], so poses cross as they are.

pub use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Point;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

use crate::math::{Iso3, Real, Vec3};
use crate::robot::{Shape, TriMesh};

/// A collision shape ready for the queries.
#[derive(Clone)]
pub struct CollisionShape {
    shape: SharedShape,
    /// radius of a sphere about the shape's origin holding it [mm]
    pub radius: Real,
    /// how its box in STATION is found at every placement
    boxing: Boxing,
}

/// The cheap way to a placed shape's box. parry's own `compute_aabb` goes
/// through support points (six for a cylinder, every vertex for a hull):
/// it was a third of the collision cost of a motion sample.
#[derive(Clone, Copy, Debug)]
enum Boxing {
    /// parry's exact box (cuboids, balls and capsules are already cheap)
    Exact,
    /// a cylinder about its local y axis (parry's convention), radius and
    /// half length [mm]: the exact box in closed form
    Cylinder { radius: Real, half: Real },
    /// the box of the local box turned with the shape (a hull): holds the
    /// shape, at most √3 times looser, and costs one rotation
    Turned(Aabb),
}

impl std::fmt::Debug for CollisionShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionShape")
            .field("radius", &self.radius)
            .finish()
    }
}

impl CollisionShape {
    fn new(shape: SharedShape) -> CollisionShape {
        let s = shape.compute_local_bounding_sphere();
        let radius = s.center().coords.norm() + s.radius();
        let boxing = if let Some(c) = shape.as_cylinder() {
            Boxing::Cylinder {
                radius: c.radius,
                half: c.half_height,
            }
        } else if shape.as_convex_polyhedron().is_some() {
            Boxing::Turned(shape.compute_local_aabb())
        } else {
            Boxing::Exact
        };
        CollisionShape {
            shape,
            radius,
            boxing,
        }
    }

    /// A URDF shape, with the pose correction from the URDF's axis
    /// convention (cylinders along z) to parry's (along y); `None` for a
    /// degenerate mesh (no volume).
    pub fn of(shape: &Shape) -> Option<(CollisionShape, Iso3)> {
        let quarter_x = Iso3::rotation(Vec3::x() * std::f64::consts::FRAC_PI_2);
        Some(match shape {
            Shape::Box { half_extents } => (
                CollisionShape::new(SharedShape::cuboid(
                    half_extents.x,
                    half_extents.y,
                    half_extents.z,
                )),
                Iso3::identity(),
            ),
            Shape::Cylinder {
                radius,
                half_length,
            } => (
                CollisionShape::new(SharedShape::cylinder(*half_length, *radius)),
                quarter_x,
            ),
            Shape::Capsule {
                radius,
                half_length,
            } => (
                CollisionShape::new(SharedShape::capsule_z(*half_length, *radius)),
                Iso3::identity(),
            ),
            Shape::Sphere { radius } => (
                CollisionShape::new(SharedShape::ball(*radius)),
                Iso3::identity(),
            ),
            Shape::Mesh(m) => (CollisionShape::hull(m, false)?, Iso3::identity()),
        })
    }

    /// The convex hull of a mesh [mm] (mirrored in x when `mirror`, for the
    /// second finger of a gripper); `None` when the points span no volume.
    pub fn hull(mesh: &TriMesh, mirror: bool) -> Option<CollisionShape> {
        let sx = if mirror { -1.0 } else { 1.0 };
        let points: Vec<Point<Real>> = mesh
            .vertices
            .iter()
            .map(|v| Point::new(sx * v.x, v.y, v.z))
            .collect();
        SharedShape::convex_hull(&points).map(CollisionShape::new)
    }

    /// What the shape is, in its own frame [mm], for peers that rebuild it
    /// (benches/peers): a cuboid's half extents, a cylinder (about y) or a
    /// capsule (a segment), a ball, or a hull's vertices.
    pub fn describe(&self) -> ShapeDescription {
        if let Some(c) = self.shape.as_cuboid() {
            ShapeDescription::Cuboid(c.half_extents.into())
        } else if let Some(c) = self.shape.as_cylinder() {
            ShapeDescription::Cylinder {
                radius: c.radius,
                half_length: c.half_height,
            }
        } else if let Some(b) = self.shape.as_ball() {
            ShapeDescription::Ball(b.radius)
        } else if let Some(c) = self.shape.as_capsule() {
            ShapeDescription::Capsule {
                a: c.segment.a.coords.into(),
                b: c.segment.b.coords.into(),
                radius: c.radius,
            }
        } else if let Some(h) = self.shape.as_convex_polyhedron() {
            ShapeDescription::Hull(h.points().iter().map(|p| p.coords.into()).collect())
        } else {
            ShapeDescription::Hull(Vec::new())
        }
    }

    /// Its axis-aligned box in STATION at `pose`.
    pub fn aabb(&self, pose: &Iso3) -> Aabb {
        match self.boxing {
            Boxing::Exact => self.shape.compute_aabb(pose),
            Boxing::Cylinder { radius, half } => {
                // along STATION axis k the cylinder reaches h·|a_k| from its
                // centre by its axis a and r·√(1 − a_k²) by its discs
                let a = pose.rotation * Vec3::y();
                let c = pose.translation.vector;
                let e = Vec3::from_fn(|k, _| {
                    half * a[k].abs() + radius * (1.0 - a[k] * a[k]).max(0.0).sqrt()
                });
                Aabb::new((c - e).into(), (c + e).into())
            }
            Boxing::Turned(local) => local.transform_by(pose),
        }
    }
}

/// A collision shape in its own frame [mm] (see [`CollisionShape::describe`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeDescription {
    Cuboid([Real; 3]),
    /// about the local y axis
    Cylinder {
        radius: Real,
        half_length: Real,
    },
    Ball(Real),
    Capsule {
        a: [Real; 3],
        b: [Real; 3],
        radius: Real,
    },
    Hull(Vec<[Real; 3]>),
}

/// The distance between two placed shapes [mm] (0 when they overlap).
pub fn distance(a: &CollisionShape, pa: &Iso3, b: &CollisionShape, pb: &Iso3) -> Real {
    // every pair of the shapes made here (convex, primitives) is supported
    query::distance(pa, &*a.shape.0, pb, &*b.shape.0).unwrap_or(0.0)
}

/// How deep two placed shapes overlap [mm] (0 when they only touch or are
/// apart).
pub fn penetration(a: &CollisionShape, pa: &Iso3, b: &CollisionShape, pb: &Iso3) -> Real {
    match query::contact(pa, &*a.shape.0, pb, &*b.shape.0, 0.0) {
        Ok(Some(c)) => (-c.dist).max(0.0),
        _ => 0.0,
    }
}

/// The contact region of two overlapping shapes: the normal on `a`'s
/// surface pointing into `b` (in STATION) and the points of parry's contact
/// manifold where they overlap, each with how deep [mm] (none when they
/// only touch or are apart). A face pressed on a face gives the corners of
/// the overlap (a polygon clipped by parry), an edge two points, a vertex
/// one.
pub fn contact_patch(
    a: &CollisionShape,
    pa: &Iso3,
    b: &CollisionShape,
    pb: &Iso3,
) -> Option<(Vec3, Vec<(Vec3, Real)>)> {
    use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
    let pos12 = pa.inv_mul(pb);
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    let ok = DefaultQueryDispatcher
        .contact_manifolds(
            &pos12,
            &*a.shape.0,
            &*b.shape.0,
            0.0,
            &mut manifolds,
            &mut None,
        )
        .is_ok();
    let mut normal = None;
    let mut points = Vec::new();
    if ok {
        for m in &manifolds {
            for p in m.points.iter().filter(|p| p.dist < 0.0) {
                normal.get_or_insert(pa.rotation * m.local_n1);
                points.push((
                    ((pa * p.local_p1).coords + (pb * p.local_p2).coords) * 0.5,
                    -p.dist,
                ));
            }
        }
    }
    if points.is_empty() {
        // a pair the manifolds do not cover: parry's single deepest point
        if let Ok(Some(c)) = query::contact(pa, &*a.shape.0, pb, &*b.shape.0, 0.0) {
            if c.dist < 0.0 {
                let mid = (c.point1.coords + c.point2.coords) * 0.5;
                return Some((c.normal1.into_inner(), vec![(mid, -c.dist)]));
            }
        }
        return None;
    }
    normal.map(|n| (n, points))
}
