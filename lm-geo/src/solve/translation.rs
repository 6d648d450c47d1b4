//! The translation of a situation given its rotation: every relation is
//! linear in t (`n · t = c`), solved by least squares with rank detection;
//! when they disagree, the smallest group of relations that does.

use super::{Constraint, Entity, Mismatch, Relation, SolveError, SolveOptions};
use lm::math::{orthonormal_pair, Mat3, Real, Vec3};
use nalgebra as na;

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

pub(super) fn solve_translation(
    cs: &[Constraint],
    r: &Mat3,
    opts: &SolveOptions,
) -> Result<Vec3, SolveError> {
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
