//! The rotation of a situation in closed form: the direction equations
//! `R a = b` (plane normals, line directions, differences of point-like
//! relations) fix R as a triad, or up to a turn about one axis.

use super::{Constraint, Entity, Mismatch, Relation, SolveError, SolveOptions};
use lm::math::{angle_between, orthonormal_pair, perp, Mat3, Real, Rot3, Vec3};
use nalgebra as na;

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

/// The angle θ about the unit axis `s` for which `Rot(s, θ) · q` is the
/// rotation of smallest angle (largest trace).
pub(super) fn nearest_identity_angle(q: &Rot3, s: &Vec3) -> Real {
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

pub(super) fn solve_rotation(cs: &[Constraint], opts: &SolveOptions) -> Result<Mat3, SolveError> {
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
