//! The freedoms left and the DOF each relation removed: the null space of
//! the relations' first-order (twist) Jacobian at the solution.

use super::{Constraint, Entity, Freedom, Relation, SolveOptions};
use lm::math::{orthonormal_pair, Iso3, Mat3, Real, Vec3};
use nalgebra as na;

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
pub(super) struct Jacobian {
    /// Orthonormal basis of the row space.
    basis: Basis,
    /// Rows of each relation, normalised.
    rows: Vec<RelationRows>,
    pub(super) removed: Vec<u32>,
    scale: Real,
}

impl Jacobian {
    pub(super) fn at(cs: &[Constraint], placed: &Iso3) -> Jacobian {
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

    pub(super) fn null_dim(&self) -> usize {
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
    pub(super) fn is_free_twist(&self, w: &Vec3, v: &Vec3) -> bool {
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
    pub(super) fn add_twist_row(&mut self, w: &Vec3, v: &Vec3) {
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
    pub(super) fn freedoms(&self, placed: &Iso3, opts: &SolveOptions) -> Vec<Freedom> {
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
    pub(super) fn minimal_group(&self, i: usize) -> Vec<usize> {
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
