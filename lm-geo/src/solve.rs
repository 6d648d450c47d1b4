//! The situation solver: relations between entities of two objects → the
//! transform `T = reference → placed`, by the closed-form method of the
//! thesis (ch. 5 §5.3).
//!
//! The relations become vector equations. Those on directions (`R a = b`:
//! plane normals, line directions, and the differences of point-like
//! constraints, which eliminate the translation) fix the rotation in closed
//! form: two independent ones give it as a triad, one leaves a turn about
//! its axis. With R known, every relation is linear in the translation
//! (`n · t = c`), solved by least squares with rank detection. The freedoms
//! left are read from the null space of the relations' first-order
//! (twist) Jacobian at the solution, which also says how many DOF each
//! relation removed. No numerical iteration is used anywhere.

mod dof;
mod entity;
mod rotation;
mod translation;

pub use entity::{Axis, Constraint, Entity, EntityKind, Relation};

use dof::Jacobian;
use lm::math::{Iso3, Real, Rot3, Vec3};
use nalgebra as na;
use rotation::{nearest_identity_angle, solve_rotation};
use translation::solve_translation;

/// Tolerances of the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Two lengths closer than this agree [mm].
    pub tol_mm: Real,
    /// Two directions closer than this agree [rad].
    pub tol_rad: Real,
}

impl Default for SolveOptions {
    fn default() -> Self {
        // Mesh-fitted entities are good to ~1e-7; exact data to ~1e-15.
        SolveOptions {
            tol_mm: 1e-6,
            tol_rad: 1e-7,
        }
    }
}

/// One way the placed object can still move, in the reference frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Freedom {
    /// Turn about the axis through `point` along `axis` (unit); `pitch`
    /// [mm/rad] is non-zero for a screw motion.
    Rotation {
        point: Vec3,
        axis: Vec3,
        pitch: Real,
    },
    /// Turn about any axis through `point` (three rotational DOF).
    RotationAboutPoint { point: Vec3 },
    /// Slide along `direction` (unit).
    Translation { direction: Vec3 },
}

impl Freedom {
    pub fn dof(&self) -> u32 {
        match self {
            Freedom::RotationAboutPoint { .. } => 3,
            _ => 1,
        }
    }
}

/// How two conflicting relations disagree, for a precise message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mismatch {
    /// Angles between directions [rad]: the reference entities make
    /// `reference` but the placed ones `required`.
    Angle { reference: Real, required: Real },
    /// Two plane relations on parallel planes: the reference planes are
    /// `reference` [mm] apart, the placed planes require `required`.
    PlaneGap { reference: Real, required: Real },
    /// Distances between point-like entities [mm].
    Distance { reference: Real, required: Real },
    /// A direction off by this much [rad].
    Direction(Real),
    /// A position off by this much [mm].
    Offset(Real),
}

/// Why a situation has no unique solution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("relation {relation} relates {placed} to {reference}, but it needs two of {expected}")]
    WrongKinds {
        /// 0-based.
        relation: usize,
        placed: &'static str,
        reference: &'static str,
        expected: &'static str,
    },
    #[error("the situation is not explicit enough ({} free DOF)", freedoms.iter().map(Freedom::dof).sum::<u32>())]
    Underconstrained { freedoms: Vec<Freedom> },
    #[error("relations {relations:?} are incompatible ({mismatch:?})")]
    Incompatible {
        /// 0-based, increasing; the last one is where it was found.
        relations: Vec<usize>,
        mismatch: Mismatch,
    },
}

/// A relation that removes nothing more than earlier ones already did.
#[derive(Clone, Debug, PartialEq)]
pub struct Redundancy {
    /// 0-based.
    pub relation: usize,
    /// The earlier relations that already impose it (0-based, minimal).
    pub implied_by: Vec<usize>,
}

/// A solved situation.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The placed frame in the reference frame.
    pub placed_in_reference: Iso3,
    /// DOF each relation removed, in order.
    pub removed: Vec<u32>,
    pub redundant: Vec<Redundancy>,
    /// The angle [rad] about the SYMETRIE axis picked (nearest the
    /// identity) when that turn was the only one left.
    pub symmetry_pick: Option<Real>,
}

/// Check the relations' entity kinds.
pub fn check_kinds(constraints: &[Constraint]) -> Result<(), SolveError> {
    for (i, c) in constraints.iter().enumerate() {
        let want = c.relation.kinds();
        if c.placed.kind() != want || c.reference.kind() != want {
            return Err(SolveError::WrongKinds {
                relation: i,
                placed: c.placed.kind().name(),
                reference: c.reference.kind().name(),
                expected: match want {
                    EntityKind::Plane => "planes",
                    EntityKind::Line => "lines",
                    EntityKind::Point => "points",
                },
            });
        }
    }
    Ok(())
}

/// Normalise directions so callers may pass any non-zero vector.
fn normalised(c: &Constraint) -> Constraint {
    let n = |e: Entity| match e {
        Entity::Plane { point, normal } => Entity::Plane {
            point,
            normal: normal.normalize(),
        },
        Entity::Line { point, direction } => Entity::Line {
            point,
            direction: direction.normalize(),
        },
        p => p,
    };
    Constraint {
        relation: c.relation,
        placed: n(c.placed),
        reference: n(c.reference),
    }
}

/// Solve one situation. `symmetry` is the placed object's axis of
/// revolution, if it has one.
pub fn solve(
    constraints: &[Constraint],
    symmetry: Option<Axis>,
    opts: &SolveOptions,
) -> Result<Solution, SolveError> {
    check_kinds(constraints)?;
    let cs: Vec<Constraint> = constraints.iter().map(normalised).collect();
    let r = solve_rotation(&cs, opts)?;
    let t = solve_translation(&cs, &r, opts)?;
    let mut placed = Iso3::from_parts(
        na::Translation3::from(t),
        // R is orthonormal to working precision (a product of triads):
        // the closed-form conversion, no iteration.
        Rot3::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(r)),
    );
    let mut jac = Jacobian::at(&cs, &placed);
    let mut symmetry_pick = None;
    let mut freedoms = jac.freedoms(&placed, opts);
    if !freedoms.is_empty() {
        if let Some(axis) = symmetry {
            let s = placed.rotation * axis.direction.normalize();
            let c = placed.transform_point(&axis.point.into()).coords;
            let v = c.cross(&s);
            if jac.is_free_twist(&s, &v) {
                if jac.null_dim() == 1 {
                    let theta = nearest_identity_angle(&placed.rotation, &s);
                    let turn = Rot3::from_axis_angle(&na::Unit::new_unchecked(s), theta);
                    let t2 = turn * (placed.translation.vector - c) + c;
                    placed = Iso3::from_parts(na::Translation3::from(t2), turn * placed.rotation);
                    jac = Jacobian::at(&cs, &placed);
                    symmetry_pick = Some(theta);
                    freedoms.clear();
                } else {
                    // Report what is left once the turn about the axis is
                    // discounted.
                    jac.add_twist_row(&s, &v);
                    freedoms = jac.freedoms(&placed, opts);
                }
            }
        }
    }
    if !freedoms.is_empty() {
        return Err(SolveError::Underconstrained { freedoms });
    }
    let redundant = jac
        .removed
        .iter()
        .enumerate()
        .filter(|(_, &k)| k == 0)
        .map(|(i, _)| Redundancy {
            relation: i,
            implied_by: jac.minimal_group(i),
        })
        .collect();
    Ok(Solution {
        placed_in_reference: placed,
        removed: jac.removed,
        redundant,
        symmetry_pick,
    })
}
