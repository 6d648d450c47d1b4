//! The entities a situation relates (planes, lines, points), the five
//! relations of lm-geo.md §2, and the constraint pairing them.

use lm::math::{Iso3, Real, Vec3};

/// A named entity's geometry, in some object's frame [mm].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Entity {
    /// `normal` is a unit vector pointing out of the material.
    Plane {
        point: Vec3,
        normal: Vec3,
    },
    /// `direction` is a unit vector.
    Line {
        point: Vec3,
        direction: Vec3,
    },
    Point(Vec3),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EntityKind {
    Plane,
    Line,
    Point,
}

impl EntityKind {
    pub fn name(self) -> &'static str {
        match self {
            EntityKind::Plane => "a plane",
            EntityKind::Line => "a line",
            EntityKind::Point => "a point",
        }
    }
}

impl Entity {
    pub fn kind(&self) -> EntityKind {
        match self {
            Entity::Plane { .. } => EntityKind::Plane,
            Entity::Line { .. } => EntityKind::Line,
            Entity::Point(_) => EntityKind::Point,
        }
    }

    /// The same entity expressed in another frame: `t` maps this entity's
    /// frame into that one.
    pub fn transformed(&self, t: &Iso3) -> Entity {
        match *self {
            Entity::Plane { point, normal } => Entity::Plane {
                point: t.transform_point(&point.into()).coords,
                normal: t.rotation * normal,
            },
            Entity::Line { point, direction } => Entity::Line {
                point: t.transform_point(&point.into()).coords,
                direction: t.rotation * direction,
            },
            Entity::Point(p) => Entity::Point(t.transform_point(&p.into()).coords),
        }
    }

    /// A point of the entity.
    pub(super) fn anchor(&self) -> Vec3 {
        match *self {
            Entity::Plane { point, .. } | Entity::Line { point, .. } | Entity::Point(point) => {
                point
            }
        }
    }
}

/// The five relations of lm-geo.md §2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Relation {
    /// `EST-CONTRE(d)`: normals opposite, placed plane d [mm] in front of
    /// the reference plane along its normal.
    Against(Real),
    /// `EST-PARALLELE-A(d)` between planes: normals equal, distance d [mm].
    ParallelPlanes(Real),
    /// `EST-ALIGNE-AVEC`: the same line, directions equal.
    Aligned,
    /// `EST-PARALLELE-A` between lines: directions equal.
    ParallelLines,
    /// `EST-SUR`: the same point.
    On,
}

impl Relation {
    /// The DOF the relation removes when nothing else constrains the pair.
    pub fn nominal_dof(self) -> u32 {
        match self {
            Relation::Against(_) | Relation::ParallelPlanes(_) | Relation::On => 3,
            Relation::Aligned => 4,
            Relation::ParallelLines => 2,
        }
    }

    /// The entity kinds it relates (placed, reference).
    pub fn kinds(self) -> EntityKind {
        match self {
            Relation::Against(_) | Relation::ParallelPlanes(_) => EntityKind::Plane,
            Relation::Aligned | Relation::ParallelLines => EntityKind::Line,
            Relation::On => EntityKind::Point,
        }
    }
}

/// One relation with the geometry of its two entities, each in its own
/// object's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constraint {
    pub relation: Relation,
    pub placed: Entity,
    pub reference: Entity,
}

/// An axis of revolution of the placed object, in its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub point: Vec3,
    /// Unit vector.
    pub direction: Vec3,
}
