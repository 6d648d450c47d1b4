//! The six-axis arm with a spherical wrist (axes 2 and 3 parallel, 4–6
//! meeting at the wrist centre): 8 configurations, shoulder × elbow × wrist.

use nalgebra as na;

use super::subproblem::{
    angle_about, line_distance, nearest_point, normal_to, parallel, planar_2r, rot_cs, trig_roots,
    Angle,
};
use super::{IkSolver, RawFailure, Screws, Solutions, STRUCTURE_EPS};
use crate::math::{Iso3, Real, Rot3, Vec3};
use crate::robot::chain::{Chain, JointKind, JointVec};

#[derive(Clone, Debug)]
pub(super) struct Wrist6 {
    /// The wrist centre at q = 0 (base frame) and in the flange frame.
    c0: Vec3,
    c_in_flange: na::Point3<Real>,
    /// A unit vector normal to axis 5, for its angle.
    x5: Vec3,
}

impl IkSolver {
    pub(super) fn wrist6(chain: &Chain, s: &Screws) -> Option<Wrist6> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 6 || kinds.iter().any(|k| k.is_prismatic()) {
            return None;
        }
        let w = &s.w;
        let p = &s.p;
        if !parallel(&w[1], &w[2]) || parallel(&w[0], &w[1]) {
            return None;
        }
        if parallel(&w[3], &w[4]) || parallel(&w[4], &w[5]) {
            return None;
        }
        let c0 = nearest_point(&p[3..6], &w[3..6])?;
        let tol = STRUCTURE_EPS * chain.reach.max(1.0);
        if (3..6).any(|i| line_distance(&c0, &p[i], &w[i]) > tol) {
            return None;
        }
        // Parallel axes 1 and 2 must be distinct, and the centre off axis 2.
        if line_distance(&p[2], &p[1], &w[1]) < tol || line_distance(&c0, &p[2], &w[2]) < tol {
            return None;
        }
        Some(Wrist6 {
            c0,
            c_in_flange: s.m0.inverse_transform_point(&na::Point3::from(c0)),
            x5: normal_to(&w[5]),
        })
    }

    pub(super) fn solve_wrist6(
        &self,
        wr: &Wrist6,
        target: &Iso3,
        h: &dyn Fn(usize) -> Real,
        out: &mut Solutions,
    ) {
        let s = &self.screws;
        let (w, p) = (&s.w, &s.p);
        let u = w[1];
        let ct = (target * wr.c_in_flange).coords;
        // Joint 0: the wrist centre's height along the parallel axes is
        // fixed, u·(e^{-ξ0 q0} c_t) = u·c0.
        let v = ct - p[0];
        let wv = w[0].dot(&v);
        let uw = u.dot(&w[0]);
        let a = u.dot(&v) - wv * uw;
        let b = -u.dot(&w[0].cross(&v));
        let c = u.dot(&wr.c0) - u.dot(&p[0]) - wv * uw;
        let q0s = match trig_roots(a, b, c, "the wrist centre's offset from the first axis") {
            Ok(Some(r)) => r,
            Ok(None) => [Angle::of(h(0)); 2],
            Err(f) => {
                out.iter_mut().for_each(|o| *o = Err(f));
                return;
            }
        };
        let rt = target.rotation * s.m0.rotation.inverse();
        // Axes 1 and 2 are parallel: their two turns are one about w1.
        let sigma = w[1].dot(&w[2]).signum();
        for (si, &q0) in q0s.iter().enumerate() {
            let r0 = rot_cs(&w[0], q0.neg());
            let c1 = p[0] + r0 * v;
            let arm = match planar_2r(&w[1], &p[1], &w[2], &p[2], &wr.c0, &c1, h(2), None) {
                Ok(a) => a,
                Err(f) => {
                    for e in 0..2 {
                        for wb in 0..2 {
                            out[si | e << 1 | wb << 2] = Err(f);
                        }
                    }
                    continue;
                }
            };
            for (ei, &(q1, q2)) in arm.iter().enumerate() {
                let q12 = Angle {
                    q: q1.q + sigma * q2.q,
                    c: q1.c * q2.c - sigma * q1.s * q2.s,
                    s: q1.s * q2.c + sigma * q1.c * q2.s,
                };
                let r_arm = r0.inverse() * rot_cs(&w[1], q12);
                let rw = r_arm.inverse() * rt;
                let wrists = wrist_solve(&w[3], &w[4], &w[5], &wr.x5, &rw, h(3), None);
                for (wi, sol) in wrists.iter().enumerate() {
                    out[si | ei << 1 | wi << 2] = match sol {
                        Ok((q3, q4, q5)) => {
                            let q = JointVec::from_array([q0.q, q1.q, q2.q, *q3, *q4, *q5]);
                            Ok(q)
                        }
                        Err(f) => Err(*f),
                    };
                }
            }
        }
    }
}

impl IkSolver {
    /// The closed-form solution of one configuration (bit 0 shoulder, bit 1
    /// elbow, bit 2 wrist), bit for bit what [`IkSolver::solve_wrist6`]
    /// writes into `out[config]`, without the other seven (a path sample
    /// keeps its configuration).
    pub(super) fn solve_wrist6_one(
        &self,
        wr: &Wrist6,
        target: &Iso3,
        h: &dyn Fn(usize) -> Real,
        config: u8,
    ) -> Result<JointVec, RawFailure> {
        let (si, ei, wi) = (
            (config & 1) as usize,
            (config >> 1 & 1) as usize,
            (config >> 2 & 1) as usize,
        );
        let s = &self.screws;
        let (w, p) = (&s.w, &s.p);
        let u = w[1];
        let ct = (target * wr.c_in_flange).coords;
        let v = ct - p[0];
        let wv = w[0].dot(&v);
        let uw = u.dot(&w[0]);
        let a = u.dot(&v) - wv * uw;
        let b = -u.dot(&w[0].cross(&v));
        let c = u.dot(&wr.c0) - u.dot(&p[0]) - wv * uw;
        let q0 = match trig_roots(a, b, c, "the wrist centre's offset from the first axis")? {
            Some(r) => r[si],
            None => Angle::of(h(0)),
        };
        let rt = target.rotation * s.m0.rotation.inverse();
        let sigma = w[1].dot(&w[2]).signum();
        let r0 = rot_cs(&w[0], q0.neg());
        let c1 = p[0] + r0 * v;
        let (q1, q2) = planar_2r(&w[1], &p[1], &w[2], &p[2], &wr.c0, &c1, h(2), Some(ei))?[ei];
        let q12 = Angle {
            q: q1.q + sigma * q2.q,
            c: q1.c * q2.c - sigma * q1.s * q2.s,
            s: q1.s * q2.c + sigma * q1.c * q2.s,
        };
        let r_arm = r0.inverse() * rot_cs(&w[1], q12);
        let rw = r_arm.inverse() * rt;
        let (q3, q4, q5) = wrist_solve(&w[3], &w[4], &w[5], &wr.x5, &rw, h(3), Some(wi))[wi]?;
        Ok(JointVec::from_array([q0.q, q1.q, q2.q, q3, q4, q5]))
    }
}

/// Spherical wrist: Rot(w3,q3) Rot(w4,q4) Rot(w5,q5) = `rw`, two branches
/// (with `only`, that one alone; the other is left a placeholder).
#[inline]
fn wrist_solve(
    w3: &Vec3,
    w4: &Vec3,
    w5: &Vec3,
    x5: &Vec3,
    rw: &Rot3,
    hint3: Real,
    only: Option<usize>,
) -> [Result<(Real, Real, Real), RawFailure>; 2] {
    let t = rw * w5;
    let k = w3.dot(&t);
    let w45 = w4.dot(w5);
    let w34 = w3.dot(w4);
    let a = w3.dot(w5) - w45 * w34;
    let b = w3.dot(&w4.cross(w5));
    let c = k - w34 * w45;
    let roots = match trig_roots(a, b, c, "the wrist's reach in orientation") {
        Ok(Some(r)) => r,
        Ok(None) => [Angle::of(0.0); 2],
        Err(f) => return [Err(f), Err(f)],
    };
    let tp = t - w3 * w3.dot(&t);
    let t5 = rw.inverse() * w3;
    let t5p = t5 - w5 * w5.dot(&t5);
    let mut out = [Ok((0.0, 0.0, 0.0)); 2];
    for (b, (o, a4)) in out.iter_mut().zip(roots).enumerate() {
        if only.is_some_and(|k| k != b) {
            continue;
        }
        let q4 = a4.q;
        let r4 = rot_cs(w4, a4);
        let v = r4 * w5;
        let vp = v - w3 * w3.dot(&v);
        let q3 = if vp.norm() < 1e-9 || tp.norm() < 1e-9 {
            // Axes 3 and 5 aligned: only q3 + q5 matters; keep q3.
            hint3
        } else {
            angle_about(w3, &vp, &tp)
        };
        // q5 the same way from the other end: rwᵀ w3 = R5ᵀ R4ᵀ w3.
        let v5 = r4.inverse() * w3;
        let v5p = v5 - w5 * w5.dot(&v5);
        let q5 = if vp.norm() < 1e-9 || tp.norm() < 1e-9 || v5p.norm() < 1e-9 || t5p.norm() < 1e-9 {
            let r3 = Rot3::from_axis_angle(&na::Unit::new_unchecked(*w3), q3);
            let r5 = (r3 * r4).inverse() * rw;
            angle_about(w5, x5, &(r5 * x5))
        } else {
            -angle_about(w5, &v5p, &t5p)
        };
        *o = Ok((q3, q4, q5));
    }
    out
}
