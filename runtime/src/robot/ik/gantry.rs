//! The gantry (PPPR: three independent slides and a turn about the last
//! axis): 1 configuration.

use nalgebra as na;

use super::subproblem::{angle_about, normal_to};
use super::{IkSolver, RawFailure, Screws};
use crate::math::{Iso3, Real, Vec3};
use crate::robot::chain::{Chain, JointKind, JointVec};

#[derive(Clone, Debug)]
pub(super) struct Gantry {
    /// Inverse of [d0 d1 d2].
    d_inv: na::Matrix3<Real>,
    x_normal: Vec3,
}

impl IkSolver {
    pub(super) fn gantry(chain: &Chain, s: &Screws) -> Option<Gantry> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 4 || !(0..3).all(|i| kinds[i].is_prismatic()) || kinds[3].is_prismatic() {
            return None;
        }
        let d = na::Matrix3::from_columns(&[s.w[0], s.w[1], s.w[2]]);
        if d.determinant().abs() < 1e-6 {
            return None;
        }
        Some(Gantry {
            d_inv: d.try_inverse()?,
            x_normal: normal_to(&s.w[3]),
        })
    }

    pub(super) fn solve_gantry(&self, g: &Gantry, target: &Iso3) -> Result<JointVec, RawFailure> {
        let s = &self.screws;
        let w3 = s.w[3];
        let r_err = target.rotation * s.m0.rotation.inverse();
        let tilt = (r_err * w3).dot(&w3).clamp(-1.0, 1.0).acos();
        if tilt > 1e-9 {
            return Err(RawFailure::Orientation { angle: tilt });
        }
        let q3 = angle_about(&w3, &g.x_normal, &(r_err * g.x_normal));
        let wrist = s.p[3] + s.rot(3, q3) * (s.m0.translation.vector - s.p[3]);
        let d = g.d_inv * (target.translation.vector - wrist);
        let q = JointVec::from_array([d.x, d.y, d.z, q3]);
        Ok(q)
    }
}
