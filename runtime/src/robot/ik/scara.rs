//! The SCARA (RRPR, all axes parallel): 2 configurations (elbow).

use nalgebra as na;

use super::subproblem::{angle_about, line_distance, normal_to, parallel, planar_2r};
use super::{IkSolver, RawFailure, Screws, Solutions, STRUCTURE_EPS};
use crate::math::{Iso3, Real, Vec3};
use crate::robot::chain::{Chain, JointKind, JointVec};

#[derive(Clone, Debug)]
pub(super) struct Scara {
    /// A point of axis 3 in the flange frame.
    p3_in_flange: na::Point3<Real>,
    x_normal: Vec3,
}

impl IkSolver {
    pub(super) fn scara(chain: &Chain, s: &Screws) -> Option<Scara> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 4
            || !kinds[2].is_prismatic()
            || [0, 1, 3].iter().any(|&i| kinds[i].is_prismatic())
        {
            return None;
        }
        let w = &s.w;
        if !(1..4).all(|i| parallel(&w[0], &w[i])) {
            return None;
        }
        let tol = STRUCTURE_EPS * chain.reach.max(1.0);
        if line_distance(&s.p[1], &s.p[0], &w[0]) < tol
            || line_distance(&s.p[3], &s.p[1], &w[1]) < tol
        {
            return None;
        }
        Some(Scara {
            p3_in_flange: s.m0.inverse_transform_point(&na::Point3::from(s.p[3])),
            x_normal: normal_to(&w[0]),
        })
    }

    pub(super) fn solve_scara(
        &self,
        sc: &Scara,
        target: &Iso3,
        h: &dyn Fn(usize) -> Real,
        out: &mut Solutions,
    ) {
        let s = &self.screws;
        let (w, p) = (&s.w, &s.p);
        let u = w[0];
        let r_err = target.rotation * s.m0.rotation.inverse();
        let tilt = (r_err * u).dot(&u).clamp(-1.0, 1.0).acos();
        if tilt > 1e-9 {
            out[0] = Err(RawFailure::Orientation { angle: tilt });
            out[1] = out[0];
            return;
        }
        let theta = angle_about(&u, &sc.x_normal, &(r_err * sc.x_normal));
        let ct = (target * sc.p3_in_flange).coords;
        let q2 = u.dot(&(ct - p[3])) / u.dot(&w[2]);
        let c0 = p[3] + w[2] * q2;
        match planar_2r(&w[0], &p[0], &w[1], &p[1], &c0, &ct, h(1), None) {
            Ok(arm) => {
                for (ei, &(a0, a1)) in arm.iter().enumerate() {
                    let (q0, q1) = (a0.q, a1.q);
                    let (s0, s1, s3) = (u.dot(&w[0]), u.dot(&w[1]), u.dot(&w[3]));
                    let q3 = s3 * (theta - s0 * q0 - s1 * q1);
                    let q = JointVec::from_array([q0, q1, q2, q3]);
                    out[ei] = Ok(q);
                }
            }
            Err(f) => {
                out[0] = Err(f);
                out[1] = Err(f);
            }
        }
    }
}
