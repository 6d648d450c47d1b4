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

use lm::math::{Iso3, Mat3, Real, Rot3, Vec3};
use nalgebra as na;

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
    fn anchor(&self) -> Vec3 {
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

/// A direction equation `R a = b` and the relations it came from.
#[derive(Clone, Copy, Debug)]
struct Pair {
    a: Vec3,
    b: Vec3,
    src: [usize; 2],
    /// From the difference of two point-like constraints: `|a| = |b|` is
    /// itself a condition.
    derived: bool,
}

impl Pair {
    fn sources(&self) -> Vec<usize> {
        if self.derived {
            vec![self.src[0], self.src[1]]
        } else {
            vec![self.src[0]]
        }
    }
}

fn angle_between(a: &Vec3, b: &Vec3) -> Real {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The part of `v` orthogonal to the unit vector `u`.
fn perp(u: &Vec3, v: &Vec3) -> Vec3 {
    v - u * u.dot(v)
}

/// Two unit vectors orthogonal to the unit vector `u` and to each other.
fn orthonormal_pair(u: &Vec3) -> (Vec3, Vec3) {
    let seed = if u.x.abs() < 0.6 {
        Vec3::x()
    } else if u.y.abs() < 0.6 {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let e1 = perp(u, &seed).normalize();
    (e1, u.cross(&e1))
}

fn merge(mut a: Vec<usize>, b: &[usize]) -> Vec<usize> {
    a.extend_from_slice(b);
    a.sort_unstable();
    a.dedup();
    a
}

/// The rotation taking unit `a` to unit `b` by the smallest angle.
fn minimal_rotation(a: &Vec3, b: &Vec3) -> Rot3 {
    Rot3::rotation_between(a, b).unwrap_or_else(|| {
        // a = −b: a half turn about any axis orthogonal to a.
        let (e, _) = orthonormal_pair(a);
        Rot3::from_axis_angle(&na::Unit::new_unchecked(e), lm::math::PI)
    })
}

/// The frame whose columns are `e1`, the unit part of `e2` orthogonal to
/// it, and their cross product.
fn triad(e1: &Vec3, e2: &Vec3) -> Mat3 {
    let x = *e1;
    let y = perp(&x, e2).normalize();
    let z = x.cross(&y);
    Mat3::from_columns(&[x, y, z])
}

/// What the direction equations seen so far fix of R.
enum RotState {
    Free,
    /// One equation: R is known up to a turn about `first.b`.
    Axis {
        first: Pair,
    },
    /// Two independent ones fix R; they are kept to name them if a later
    /// one disagrees.
    Fixed {
        r: Mat3,
        first: Pair,
        second: Pair,
    },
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

/// The angle θ about the unit axis `s` for which `Rot(s, θ) · q` is the
/// rotation of smallest angle (largest trace).
fn nearest_identity_angle(q: &Rot3, s: &Vec3) -> Real {
    let m = q.to_rotation_matrix().into_inner();
    let a = m.trace() - s.dot(&(m * s));
    let b = (s.cross_matrix() * m).trace();
    b.atan2(a)
}

/// Call `f` with every direction equation of the relations, in order:
/// the direct ones first, then those derived from pairs of point-like
/// relations. Nothing is collected, so a situation costs no allocation.
fn for_each_direction_pair(
    cs: &[Constraint],
    mut f: impl FnMut(Pair) -> Result<(), SolveError>,
) -> Result<(), SolveError> {
    for (i, c) in cs.iter().enumerate() {
        let (a, b) = match (c.relation, c.placed, c.reference) {
            (
                Relation::Against(_),
                Entity::Plane { normal: a, .. },
                Entity::Plane { normal: b, .. },
            ) => (a, -b),
            (
                Relation::ParallelPlanes(_),
                Entity::Plane { normal: a, .. },
                Entity::Plane { normal: b, .. },
            ) => (a, b),
            (
                Relation::Aligned | Relation::ParallelLines,
                Entity::Line { direction: a, .. },
                Entity::Line { direction: b, .. },
            ) => (a, b),
            _ => continue,
        };
        f(Pair {
            a,
            b,
            src: [i, i],
            derived: false,
        })?;
    }
    // Differences of point-like constraints eliminate the translation and
    // leave direction equations of their own.
    let pointlike = |c: &Constraint| matches!(c.relation, Relation::On | Relation::Aligned);
    for (k, ck) in cs.iter().enumerate().filter(|(_, c)| pointlike(c)) {
        for (l, cl) in cs
            .iter()
            .enumerate()
            .skip(k + 1)
            .filter(|(_, c)| pointlike(c))
        {
            let pair = match (ck.placed, ck.reference, cl.placed, cl.reference) {
                (Entity::Point(q1), Entity::Point(q2), Entity::Point(r1), Entity::Point(r2)) => {
                    Some((r1 - q1, r2 - q2))
                }
                (
                    Entity::Point(q1),
                    Entity::Point(q2),
                    Entity::Line {
                        point: p1,
                        direction: u1,
                    },
                    Entity::Line {
                        point: p2,
                        direction: u2,
                    },
                )
                | (
                    Entity::Line {
                        point: p1,
                        direction: u1,
                    },
                    Entity::Line {
                        point: p2,
                        direction: u2,
                    },
                    Entity::Point(q1),
                    Entity::Point(q2),
                ) => Some((perp(&u1, &(p1 - q1)), perp(&u2, &(p2 - q2)))),
                (
                    Entity::Line {
                        point: p1,
                        direction: u1,
                    },
                    Entity::Line {
                        point: p2,
                        direction: u2,
                    },
                    Entity::Line {
                        point: s1,
                        direction: v1,
                    },
                    Entity::Line {
                        point: s2,
                        direction: v2,
                    },
                ) if u1.cross(&v1).norm() < 1e-12 && u2.cross(&v2).norm() < 1e-12 => {
                    Some((perp(&u1, &(s1 - p1)), perp(&u2, &(s2 - p2))))
                }
                _ => None,
            };
            if let Some((a, b)) = pair {
                f(Pair {
                    a,
                    b,
                    src: [k, l],
                    derived: true,
                })?;
            }
        }
    }
    Ok(())
}

fn solve_rotation(cs: &[Constraint], opts: &SolveOptions) -> Result<Mat3, SolveError> {
    let mut state = RotState::Free;
    // Two unit vectors are within tol_rad of each other exactly when their
    // chord is within this.
    let chord_tol = 2.0 * (opts.tol_rad / 2.0).sin();
    for_each_direction_pair(cs, |pair| {
        let (na_, nb) = (pair.a.norm(), pair.b.norm());
        if pair.derived {
            if (na_ - nb).abs() > opts.tol_mm {
                return Err(SolveError::Incompatible {
                    relations: pair.sources(),
                    mismatch: Mismatch::Distance {
                        reference: nb,
                        required: na_,
                    },
                });
            }
            if na_ < opts.tol_mm {
                return Ok(());
            }
        }
        let (a, b) = (pair.a / na_, pair.b / nb);
        let unit = Pair { a, b, ..pair };
        state = match state {
            RotState::Free => RotState::Axis { first: unit },
            RotState::Axis { first } => {
                // The angles α (placed side) and β (reference side) agree
                // to tol_rad exactly when the points (cos, sin) on the unit
                // circle are within the chord 2 sin(tol_rad / 2): no atan2
                // unless they disagree.
                let (ca, sa) = (first.a.dot(&a), first.a.cross(&a).norm());
                let (cb, sb) = (first.b.dot(&b), first.b.cross(&b).norm());
                if ((ca - cb).powi(2) + (sa - sb).powi(2)).sqrt() > chord_tol {
                    let alpha = sa.atan2(ca);
                    let beta = sb.atan2(cb);
                    return Err(SolveError::Incompatible {
                        relations: merge(first.sources(), &unit.sources()),
                        mismatch: Mismatch::Angle {
                            reference: beta,
                            required: alpha,
                        },
                    });
                }
                if sa < opts.tol_rad {
                    RotState::Axis { first }
                } else {
                    RotState::Fixed {
                        r: triad(&first.b, &b) * triad(&first.a, &a).transpose(),
                        first,
                        second: unit,
                    }
                }
            }
            RotState::Fixed { r, first, second } => {
                let ra = r * a;
                if (ra - b).norm() > chord_tol {
                    let err = angle_between(&ra, &b);
                    return Err(SolveError::Incompatible {
                        relations: merge(
                            merge(first.sources(), &second.sources()),
                            &unit.sources(),
                        ),
                        mismatch: Mismatch::Direction(err),
                    });
                }
                RotState::Fixed { r, first, second }
            }
        };
        Ok(())
    })?;
    Ok(match state {
        RotState::Free => Mat3::identity(),
        RotState::Axis { first } => minimal_rotation(&first.a, &first.b)
            .to_rotation_matrix()
            .into_inner(),
        RotState::Fixed { r, .. } => r,
    })
}

/// The linear equations `n · t = c` (n unit) of relation `c` given R: at
/// most three, returned with their count.
fn translation_rows(c: &Constraint, r: &Mat3) -> ([(Vec3, Real); 3], usize) {
    let mut out = [(Vec3::zeros(), 0.0); 3];
    let n = match (c.relation, c.placed, c.reference) {
        (
            Relation::Against(d) | Relation::ParallelPlanes(d),
            Entity::Plane { point: p1, .. },
            Entity::Plane {
                point: p2,
                normal: n2,
            },
        ) => {
            out[0] = (n2, d + n2.dot(&(p2 - r * p1)));
            1
        }
        (
            Relation::Aligned,
            Entity::Line { point: p1, .. },
            Entity::Line {
                point: p2,
                direction: u2,
            },
        ) => {
            let (e1, e2) = orthonormal_pair(&u2);
            let w = p2 - r * p1;
            out[0] = (e1, e1.dot(&w));
            out[1] = (e2, e2.dot(&w));
            2
        }
        (Relation::On, Entity::Point(q1), Entity::Point(q2)) => {
            let w = q2 - r * q1;
            out[0] = (Vec3::x(), w.x);
            out[1] = (Vec3::y(), w.y);
            out[2] = (Vec3::z(), w.z);
            3
        }
        _ => 0,
    };
    (out, n)
}

/// The translation rows of some of the relations, given R: generated on
/// each pass rather than stored, which costs less than a buffer for
/// situations of a few relations.
#[derive(Clone, Copy)]
struct Rows<'a> {
    cs: &'a [Constraint],
    r: &'a Mat3,
    /// The relations taken, by index; `None` for all of them.
    which: Option<&'a [usize]>,
}

impl Rows<'_> {
    fn for_each(&self, mut f: impl FnMut(&Vec3, Real)) {
        let mut one = |c: &Constraint| {
            let (rows, n) = translation_rows(c, self.r);
            for (nv, cv) in &rows[..n] {
                f(nv, *cv);
            }
        };
        match self.which {
            None => self.cs.iter().for_each(&mut one),
            Some(w) => w.iter().for_each(|&i| one(&self.cs[i])),
        }
    }
}

/// The normal equations' matrix M, inverted or decomposed.
enum Normal {
    Inverse(Mat3),
    Eigen(na::SymmetricEigen<Real, na::U3>),
}

impl Normal {
    /// The minimum-norm solution of `M t = g`.
    fn solve(&self, g: &Vec3) -> Vec3 {
        match self {
            Normal::Inverse(mi) => mi * g,
            Normal::Eigen(eig) => {
                let mut t = Vec3::zeros();
                for i in 0..3 {
                    // Rows are unit vectors: eigenvalues are counts of
                    // aligned rows, so anything this small is a missing
                    // direction.
                    if eig.eigenvalues[i] > 1e-10 {
                        let v = eig.eigenvectors.column(i);
                        t += v * (v.dot(g) / eig.eigenvalues[i]);
                    }
                }
                t
            }
        }
    }
}

/// Least squares of the rows (minimum norm where they leave freedom).
fn least_squares(rows: Rows) -> Vec3 {
    let mut m = Mat3::zeros();
    let mut g = Vec3::zeros();
    rows.for_each(|n, c| {
        m += n * n.transpose();
        g += n * c;
    });
    // Rows are unit vectors, so the eigenvalues of M are at most its trace
    // and the smallest is at least det / trace²: when det ≥ 1e-6 trace³, M
    // has full rank with a condition number ≤ 1e6 and the closed-form
    // inverse does; otherwise the eigen-decomposition finds the rank.
    let tr = m.trace();
    let det = m.determinant();
    let inverse = if det > 1e-6 * tr * tr * tr {
        m.try_inverse()
    } else {
        None
    };
    let solver = match inverse {
        Some(mi) => Normal::Inverse(mi),
        None => Normal::Eigen(na::SymmetricEigen::new(m)),
    };
    let pseudo_solve = |g: &Vec3| solver.solve(g);
    let mut t = pseudo_solve(&g);
    // One step of refinement on the residuals wins back the digits the
    // normal equations lose to conditioning.
    let mut gr = Vec3::zeros();
    rows.for_each(|n, c| gr += n * (c - n.dot(&t)));
    t += pseudo_solve(&gr);
    t
}

fn max_residual(rows: Rows, t: &Vec3) -> Real {
    let mut worst: Real = 0.0;
    rows.for_each(|n, c| worst = worst.max((n.dot(t) - c).abs()));
    worst
}

fn consistent(cs: &[Constraint], which: &[usize], r: &Mat3, tol: Real) -> bool {
    let rows = Rows {
        cs,
        r,
        which: Some(which),
    };
    max_residual(rows, &least_squares(rows)) <= tol
}

fn solve_translation(cs: &[Constraint], r: &Mat3, opts: &SolveOptions) -> Result<Vec3, SolveError> {
    let rows = Rows { cs, r, which: None };
    let t = least_squares(rows);
    if max_residual(rows, &t) <= opts.tol_mm {
        return Ok(t);
    }
    // Find where it first fails, then the smallest earlier group that
    // contradicts that relation.
    let all: Vec<usize> = (0..cs.len()).collect();
    let mut first = cs.len() - 1;
    for i in 0..cs.len() {
        if !consistent(cs, &all[..=i], r, opts.tol_mm) {
            first = i;
            break;
        }
    }
    let mut group: Vec<usize> = (0..first).collect();
    let mut k = 0;
    while k < group.len() {
        let mut trial = group.clone();
        trial.remove(k);
        trial.push(first);
        if consistent(cs, &trial, r, opts.tol_mm) {
            k += 1;
        } else {
            group.remove(k);
        }
    }
    let t0 = least_squares(Rows {
        cs,
        r,
        which: Some(&group),
    });
    let offset = max_residual(
        Rows {
            cs,
            r,
            which: Some(&[first]),
        },
        &t0,
    );
    let mismatch = match (group.as_slice(), cs[first].reference) {
        ([j], Entity::Plane { normal: nb, .. })
            if matches!(cs[*j].reference, Entity::Plane { .. }) =>
        {
            plane_gap(&cs[*j], &cs[first], r, &t0, &nb).unwrap_or(Mismatch::Offset(offset))
        }
        _ => Mismatch::Offset(offset),
    };
    group.push(first);
    Err(SolveError::Incompatible {
        relations: group,
        mismatch,
    })
}

/// Two plane relations whose reference planes are parallel: how far apart
/// the reference planes are, and how far apart the placed side needs them.
fn plane_gap(ca: &Constraint, cb: &Constraint, r: &Mat3, t: &Vec3, nb: &Vec3) -> Option<Mismatch> {
    let (
        Entity::Plane {
            point: pa,
            normal: na_,
        },
        Entity::Plane { point: pb, .. },
    ) = (ca.reference, cb.reference)
    else {
        return None;
    };
    if na_.cross(nb).norm() > 1e-9 {
        return None;
    }
    let (Relation::Against(db) | Relation::ParallelPlanes(db)) = cb.relation else {
        return None;
    };
    let Entity::Plane { point: p1b, .. } = cb.placed else {
        return None;
    };
    let world_p1b = r * p1b + t;
    // Where relation b wants its reference plane, measured along na.
    let wanted_b = nb.dot(&world_p1b) - db;
    let sign = na_.dot(nb);
    let required = (sign * wanted_b - na_.dot(&pa)).abs();
    let reference = na_.dot(&(pb - pa)).abs();
    Some(Mismatch::PlaneGap {
        reference,
        required,
    })
}

/// A row of the twist Jacobian: `(ω / L, v)`.
type Row = na::Vector6<Real>;

const RANK_TOL: Real = 1e-7;

/// An orthonormal set of at most six rows, on the stack.
#[derive(Clone, Copy)]
struct Basis {
    v: [Row; 6],
    len: usize,
}

impl Default for Basis {
    fn default() -> Self {
        Basis {
            v: [Row::zeros(); 6],
            len: 0,
        }
    }
}

impl Basis {
    fn vectors(&self) -> &[Row] {
        &self.v[..self.len]
    }

    /// The part of `row` orthogonal to the basis. A second Gram–Schmidt
    /// pass is made only when the first cancelled most of the row ("twice
    /// is enough": then orthogonality holds to working precision) but not
    /// all of it: a projection never lengthens a vector, so a residual
    /// already below [`RANK_TOL`] stays below it.
    fn residual(&self, row: &Row) -> Row {
        let project = |mut v: Row| {
            for b in self.vectors() {
                v -= b * b.dot(&v);
            }
            v
        };
        let v = project(*row);
        let n2 = v.norm_squared();
        if n2 < 0.25 * row.norm_squared() && n2 > RANK_TOL * RANK_TOL {
            project(v)
        } else {
            v
        }
    }

    /// Whether `row` (unit) lies in the span, to [`RANK_TOL`].
    fn spans(&self, row: &Row) -> bool {
        self.len == 6 || self.residual(row).norm() <= RANK_TOL
    }

    /// Add `row` (unit) if it is independent of the basis.
    fn add(&mut self, row: &Row) -> bool {
        if self.len == 6 {
            return false;
        }
        let v = self.residual(row);
        let n = v.norm();
        if n > RANK_TOL {
            self.v[self.len] = v / n;
            self.len += 1;
            true
        } else {
            false
        }
    }
}

/// The Jacobian rows of one relation (at most four: an alignment's two
/// direction and two position rows).
#[derive(Clone, Copy)]
struct RelationRows {
    r: [Row; 4],
    n: usize,
}

impl RelationRows {
    fn rows(&self) -> &[Row] {
        &self.r[..self.n]
    }
}

/// The first-order equations of the relations at a placement, in twist
/// coordinates `(ω·L, v)` of the reference frame (L a length scale so that
/// rotation and translation columns weigh alike).
struct Jacobian {
    /// Orthonormal basis of the row space.
    basis: Basis,
    /// Rows of each relation, normalised.
    rows: Vec<RelationRows>,
    removed: Vec<u32>,
    scale: Real,
}

impl Jacobian {
    fn at(cs: &[Constraint], placed: &Iso3) -> Jacobian {
        let scale = cs
            .iter()
            .map(|c| {
                placed
                    .transform_point(&c.placed.anchor().into())
                    .coords
                    .norm()
            })
            .fold(1.0, Real::max);
        let mut rows = Vec::with_capacity(cs.len());
        for c in cs {
            let p = c.placed.transformed(placed);
            let mut rs = RelationRows {
                r: [Row::zeros(); 4],
                n: 0,
            };
            let mut push = |w: Vec3, v: Vec3| {
                let row = Row::new(w.x / scale, w.y / scale, w.z / scale, v.x, v.y, v.z);
                let n = row.norm();
                if n > 0.0 {
                    rs.r[rs.n] = row / n;
                    rs.n += 1;
                }
            };
            // R b fixed: no turn about the two axes across b, e1 and
            // e2 = b × e1 (the rows of b × e1 and b × e2, i.e. e2 and −e1).
            let dir_rows = |e1: &Vec3, e2: &Vec3, push: &mut dyn FnMut(Vec3, Vec3)| {
                push(*e2, Vec3::zeros());
                push(-e1, Vec3::zeros());
            };
            match (c.relation, p, c.reference) {
                (
                    Relation::Against(_) | Relation::ParallelPlanes(_),
                    Entity::Plane { point, .. },
                    Entity::Plane { normal, .. },
                ) => {
                    let (e1, e2) = orthonormal_pair(&normal);
                    dir_rows(&e1, &e2, &mut push);
                    push(point.cross(&normal), normal);
                }
                (Relation::Aligned, Entity::Line { point, .. }, Entity::Line { direction, .. }) => {
                    let (e1, e2) = orthonormal_pair(&direction);
                    dir_rows(&e1, &e2, &mut push);
                    push(point.cross(&e1), e1);
                    push(point.cross(&e2), e2);
                }
                (Relation::ParallelLines, _, Entity::Line { direction, .. }) => {
                    let (e1, e2) = orthonormal_pair(&direction);
                    dir_rows(&e1, &e2, &mut push);
                }
                (Relation::On, Entity::Point(point), _) => {
                    for e in [Vec3::x(), Vec3::y(), Vec3::z()] {
                        push(point.cross(&e), e);
                    }
                }
                _ => {}
            }
            rows.push(rs);
        }
        let mut basis = Basis::default();
        let removed = rows
            .iter()
            .map(|rs| rs.rows().iter().filter(|r| basis.add(r)).count() as u32)
            .collect();
        Jacobian {
            basis,
            rows,
            removed,
            scale,
        }
    }

    fn null_dim(&self) -> usize {
        6 - self.basis.len
    }

    fn null_space(&self) -> Vec<Row> {
        let mut all = self.basis;
        let mut null = Vec::new();
        for i in 0..6 {
            if all.len == 6 {
                break;
            }
            let e = Row::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
            if all.add(&e) {
                null.push(all.v[all.len - 1]);
            }
        }
        null
    }

    /// Whether the twist (ω, v) violates no relation to first order.
    fn is_free_twist(&self, w: &Vec3, v: &Vec3) -> bool {
        let z = Row::new(
            w.x * self.scale,
            w.y * self.scale,
            w.z * self.scale,
            v.x,
            v.y,
            v.z,
        );
        let n = z.norm();
        n > 0.0
            && self
                .basis
                .vectors()
                .iter()
                .all(|b| (b.dot(&z) / n).abs() < RANK_TOL * 10.0)
    }

    /// Discount the twist (ω, v) as if a relation forbade it.
    fn add_twist_row(&mut self, w: &Vec3, v: &Vec3) {
        let z = Row::new(
            w.x * self.scale,
            w.y * self.scale,
            w.z * self.scale,
            v.x,
            v.y,
            v.z,
        );
        let n = z.norm();
        if n > 0.0 {
            self.basis.add(&(z / n));
        }
    }

    /// The freedoms left, in reference coordinates.
    fn freedoms(&self, placed: &Iso3, opts: &SolveOptions) -> Vec<Freedom> {
        let null = self.null_space();
        if null.is_empty() {
            return Vec::new();
        }
        // Free translations: null vectors with no rotation part.
        let mut trans_basis: Vec<Row> = Vec::new();
        let mut rot_basis: Vec<Row> = Vec::new();
        // Reduce: split the null space into its ω = 0 part and the rest by
        // Gram–Schmidt on the ω components.
        let mut omegas: Vec<Row> = Vec::new();
        let mut reduced: Vec<Row> = Vec::new();
        for z in &null {
            let mut z = *z;
            for (o, r) in omegas.iter().zip(&reduced) {
                let k = o.dot(&z);
                z -= r * k;
            }
            let w = Row::new(z[0], z[1], z[2], 0.0, 0.0, 0.0);
            let wn = w.norm();
            if wn > RANK_TOL {
                omegas.push(w / wn);
                reduced.push(z / wn);
            } else {
                trans_basis.push(z);
            }
        }
        let mut dirs: Vec<Vec3> = Vec::new();
        for z in &trans_basis {
            let mut v = Vec3::new(z[3], z[4], z[5]);
            for d in &dirs {
                v -= d * d.dot(&v);
            }
            if v.norm() > RANK_TOL {
                dirs.push(v.normalize());
            }
        }
        rot_basis.extend(reduced);
        let origin = placed.translation.vector;
        let mut out: Vec<Freedom> = Vec::new();
        let screws: Vec<(Vec3, Vec3)> = rot_basis
            .iter()
            .map(|z| {
                let w = Vec3::new(z[0], z[1], z[2]) / self.scale;
                let mut v = Vec3::new(z[3], z[4], z[5]);
                for d in &dirs {
                    v -= d * d.dot(&v);
                }
                (w, v)
            })
            .collect();
        if screws.len() == 3 {
            // Three turns: about a common point when v = Q × ω for all.
            let mut m = Mat3::zeros();
            let mut g = Vec3::zeros();
            for (w, v) in &screws {
                // v = Q × ω = −[ω]× Q
                let a = -w.cross_matrix();
                m += a.transpose() * a;
                g += a.transpose() * v;
            }
            if let Some(q) = m.try_inverse().map(|mi| mi * g) {
                if screws
                    .iter()
                    .all(|(w, v)| (q.cross(w) - v).norm() <= opts.tol_mm * w.norm().max(1.0))
                {
                    out.push(Freedom::RotationAboutPoint { point: q });
                    out.extend(dirs.iter().map(|d| Freedom::Translation { direction: *d }));
                    return out;
                }
            }
        }
        for (w, v) in screws {
            let w2 = w.norm_squared();
            let axis = w / w2.sqrt();
            let foot = w.cross(&v) / w2;
            // The axis point nearest the placed object's origin.
            let point = foot + axis * axis.dot(&(origin - foot));
            let pitch = w.dot(&v) / w2;
            out.push(Freedom::Rotation {
                point: clean(point),
                axis: clean(axis),
                pitch: if pitch.abs() < opts.tol_mm {
                    0.0
                } else {
                    pitch
                },
            });
        }
        out.extend(dirs.iter().map(|d| Freedom::Translation {
            direction: clean(*d),
        }));
        out
    }

    /// A smallest set of earlier relations whose equations already hold
    /// all of relation `i`'s (minimal: none of it can be left out).
    ///
    /// Greedy deletion among the earlier relations that removed DOF
    /// themselves (the others add nothing to the span): each candidate is
    /// dropped when the ones kept before it and all those after it still
    /// imply relation `i`. The kept ones' basis grows as the scan goes, so
    /// each test only orthogonalises the candidates after it.
    fn minimal_group(&self, i: usize) -> Vec<usize> {
        let candidates: Vec<usize> = (0..i).filter(|&j| self.removed[j] > 0).collect();
        let mut kept = Basis::default();
        let mut group = Vec::new();
        for (k, &j) in candidates.iter().enumerate() {
            let mut without = kept;
            for &l in &candidates[k + 1..] {
                for r in self.rows[l].rows() {
                    without.add(r);
                }
            }
            if !self.rows[i].rows().iter().all(|r| without.spans(r)) {
                group.push(j);
                for r in self.rows[j].rows() {
                    kept.add(r);
                }
            }
        }
        group
    }
}

/// Round away the last-bit noise of reported vectors (1e-12 mm).
fn clean(v: Vec3) -> Vec3 {
    v.map(|x| {
        let r = (x * 1e9).round() / 1e9;
        if (x - r).abs() < 1e-12 {
            r + 0.0
        } else {
            x
        }
    })
}
