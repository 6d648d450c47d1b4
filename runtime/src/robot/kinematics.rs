//! Direct kinematics of a [`Chain`]: the flange and every body and link in
//! the base frame, the geometric Jacobian and a singularity measure.
//!
//! The hot functions take joint values as slices and write into fixed-size
//! values, so they never allocate. A joint vector shorter than the chain
//! leaves the remaining joints at their zero; callers check lengths at the
//! boundary ([`Chain::check_len`]).

mod lu6;

use nalgebra as na;

pub use lu6::Lu6;

use super::chain::{Chain, JointKind, MAX_JOINTS};
use crate::math::{Iso3, Real, Vec3};

/// Geometric Jacobian: column `j` is the flange (or tool point) twist per
/// unit speed of joint `j`, rows 0..3 linear [mm/s per rad/s or mm/s per
/// mm/s], rows 3..6 angular [rad/s per unit], in the base frame. Columns
/// past the chain's joint count are zero.
pub type Jacobian = na::SMatrix<Real, 6, MAX_JOINTS>;

/// A joint vector of the wrong length reached a checked entry point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("expected {expected} joint values, got {got}")]
pub struct JointCountError {
    pub expected: usize,
    pub got: usize,
}

impl Chain {
    /// `Ok` when `q` has one value per joint.
    pub fn check_len(&self, q: &[Real]) -> Result<(), JointCountError> {
        if q.len() == self.dof() {
            Ok(())
        } else {
            Err(JointCountError {
                expected: self.dof(),
                got: q.len(),
            })
        }
    }

    /// The flange frame in the base frame at joint values `q`.
    #[inline]
    pub fn flange_in_base(&self, q: &[Real]) -> Iso3 {
        let mut t = Iso3::identity();
        for (j, &qi) in self.joints.iter().zip(q) {
            t *= j.child_in_parent(qi);
        }
        t * self.flange_in_body
    }

    /// Every body frame in the base frame; `out[0]` is the base (identity).
    /// `out` must hold `dof() + 1` frames; extra entries are left alone.
    #[inline]
    pub fn body_poses_into(&self, q: &[Real], out: &mut [Iso3]) {
        if out.is_empty() {
            return;
        }
        out[0] = Iso3::identity();
        let mut t = Iso3::identity();
        for (i, (j, &qi)) in self.joints.iter().zip(q).enumerate() {
            t *= j.child_in_parent(qi);
            if let Some(slot) = out.get_mut(i + 1) {
                *slot = t;
            }
        }
    }

    /// Every body frame in the base frame, base first.
    pub fn body_poses(&self, q: &[Real]) -> [Iso3; MAX_JOINTS + 1] {
        let mut out = [Iso3::identity(); MAX_JOINTS + 1];
        self.body_poses_into(q, &mut out);
        out
    }

    /// Every URDF link of the chain with its frame in the base frame.
    pub fn link_poses(&self, q: &[Real]) -> Vec<(&str, Iso3)> {
        let bodies = self.body_poses(q);
        self.bodies
            .iter()
            .enumerate()
            .flat_map(|(b, body)| {
                let pose = bodies[b];
                body.links
                    .iter()
                    .map(move |l| (l.name.as_str(), pose * l.link_in_body))
            })
            .collect()
    }

    /// The frame of link `name` in the base frame, if the chain has it.
    pub fn link_in_base(&self, q: &[Real], name: &str) -> Option<Iso3> {
        let (b, link) = self.find_link(name)?;
        Some(self.body_poses(q)[b] * link.link_in_body)
    }

    /// Geometric Jacobian at the flange origin.
    #[inline]
    pub fn jacobian(&self, q: &[Real]) -> Jacobian {
        self.jacobian_at(q, &Vec3::zeros())
    }

    /// Geometric Jacobian at the point `point_in_flange` [mm] (e.g. the
    /// tool centre) of the flange frame.
    pub fn jacobian_at(&self, q: &[Real], point_in_flange: &Vec3) -> Jacobian {
        self.flange_and_jacobian_at(q, point_in_flange).1
    }

    /// The flange in the base frame and the geometric Jacobian at its
    /// origin from one pass over the joints (a path sample needs both: the
    /// pose to check the IK answer, the Jacobian for the singularity
    /// measure and the joint speeds). Bit for bit what
    /// [`Chain::flange_in_base`] and [`Chain::jacobian`] give.
    #[inline]
    pub fn flange_and_jacobian(&self, q: &[Real]) -> (Iso3, Jacobian) {
        self.flange_and_jacobian_at(q, &Vec3::zeros())
    }

    /// [`Chain::flange_and_jacobian`] with every body frame in the base
    /// frame, base first (bit for bit [`Chain::body_poses`]), from the same
    /// pass: a path sample's pose for the collision world.
    #[inline]
    pub fn bodies_flange_and_jacobian(
        &self,
        q: &[Real],
    ) -> ([Iso3; MAX_JOINTS + 1], Iso3, Jacobian) {
        let mut bodies = [Iso3::identity(); MAX_JOINTS + 1];
        let (flange, jac) = self.pass(q, &Vec3::zeros(), Some(&mut bodies), None);
        (bodies, flange, jac)
    }

    /// [`Chain::bodies_flange_and_jacobian`] into `bodies` (entries past
    /// `dof() + 1` left as they are), with each
    /// body's frame in its parent body's frame, `joints[i]` =
    /// `joints[i].child_in_parent(q[i])` bit for bit (the RNEA of the same
    /// q needs them: [`Chain::inverse_dynamics_of`]).
    #[inline]
    pub fn bodies_joints_flange_and_jacobian(
        &self,
        q: &[Real],
        bodies: &mut [Iso3; MAX_JOINTS + 1],
        joints: &mut [Iso3; MAX_JOINTS],
    ) -> (Iso3, Jacobian) {
        self.pass(q, &Vec3::zeros(), Some(bodies), Some(joints))
    }

    fn flange_and_jacobian_at(&self, q: &[Real], point_in_flange: &Vec3) -> (Iso3, Jacobian) {
        self.pass(q, point_in_flange, None, None)
    }

    /// One pass over the joints: the flange, the Jacobian at
    /// `point_in_flange` and, when asked, the body frames and the joint
    /// transforms.
    #[inline]
    fn pass(
        &self,
        q: &[Real],
        point_in_flange: &Vec3,
        mut bodies: Option<&mut [Iso3; MAX_JOINTS + 1]>,
        mut joints: Option<&mut [Iso3; MAX_JOINTS]>,
    ) -> (Iso3, Jacobian) {
        let mut frames = [Iso3::identity(); MAX_JOINTS];
        let mut t = Iso3::identity();
        if let Some(b) = bodies.as_deref_mut() {
            b[0] = t;
        }
        for (i, (j, &qi)) in self.joints.iter().zip(q).enumerate() {
            // The joint frame (where the axis lives) before its own motion.
            frames[i] = t * j.origin;
            let x = j.child_in_parent(qi);
            t = if j.kind.is_prismatic() {
                t * x
            } else {
                // t · x: a revolute joint's x has the joint origin's
                // translation, so the body's origin is the joint frame's,
                // the same sum of the same terms (`Isometry * Isometry` is
                // t.r · x.t + t.t): only the rotation is composed again
                Iso3::from_parts(frames[i].translation, t.rotation * x.rotation)
            };
            if let Some(b) = bodies.as_deref_mut() {
                b[i + 1] = t;
            }
            if let Some(out) = joints.as_deref_mut() {
                out[i] = x;
            }
        }
        let flange = t * self.flange_in_body;
        let point = flange.transform_point(&na::Point3::from(*point_in_flange));
        let mut jac = Jacobian::zeros();
        for (i, j) in self.joints.iter().enumerate() {
            let axis = frames[i].rotation * j.axis.into_inner();
            match j.kind {
                JointKind::Prismatic => {
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&axis);
                }
                JointKind::Revolute | JointKind::Continuous => {
                    let r = point.coords - frames[i].translation.vector;
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&axis.cross(&r));
                    jac.fixed_view_mut::<3, 1>(3, i).copy_from(&axis);
                }
            }
        }
        (flange, jac)
    }

    /// The Jacobian made dimensionless: linear rows divided by
    /// [`Chain::reach`], prismatic columns multiplied by it.
    pub fn scaled_jacobian(&self, jac: &Jacobian) -> Jacobian {
        let mut s = *jac;
        let l = self.reach;
        for i in 0..MAX_JOINTS {
            for r in 0..3 {
                s[(r, i)] /= l;
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            if j.kind.is_prismatic() {
                for r in 0..6 {
                    s[(r, i)] *= l;
                }
            }
        }
        s
    }

    /// How far from a singularity `q` is: the inverse condition number
    /// σ_min / σ_max of the scaled Jacobian at the flange, over its
    /// min(6, dof) largest singular values. 1 is isotropic, 0 singular.
    pub fn singularity_measure(&self, q: &[Real]) -> Real {
        self.singularity_measure_of(&self.jacobian(q))
    }

    /// [`Chain::singularity_measure`] from the Jacobian at the flange.
    pub fn singularity_measure_of(&self, jac: &Jacobian) -> Real {
        let s = self.scaled_jacobian(jac);
        let k = self.dof().min(6);
        if k == 0 {
            return 0.0;
        }
        // The zero columns past dof add zero singular values only.
        let svd = na::linalg::SVD::new(s, false, false);
        let mut ev: [Real; 6] = [0.0; 6];
        for (e, v) in ev.iter_mut().zip(svd.singular_values.iter()) {
            *e = *v;
        }
        ev.sort_by(|a, b| b.total_cmp(a));
        if ev[0] <= 0.0 {
            return 0.0;
        }
        ev[k - 1] / ev[0]
    }

    /// `Some(measure)` when [`Chain::singularity_measure`] at `q` is below
    /// `threshold`, `None` otherwise. Cheap away from singularities: with
    /// G the Gram matrix of the scaled Jacobian (k = min(6, dof) square),
    /// measure² ≥ det G / ‖J‖_F^{2k}, so the singular values are only
    /// computed when that bound does not clear the threshold.
    pub fn singularity_below(&self, q: &[Real], threshold: Real) -> Option<Real> {
        self.singularity_below_of(&self.jacobian(q), threshold)
    }

    /// [`Chain::singularity_below`] of a chain of six revolute joints from
    /// its Jacobian at the flange and that Jacobian's determinant (from an
    /// LU the caller solves with as well): the scaled Jacobian is square,
    /// so det G = det(S)² with det S = det J / reach³, and the
    /// singular values are only computed when the bound does not clear the
    /// threshold.
    pub fn singularity_below_square(
        &self,
        jac: &Jacobian,
        det: Real,
        threshold: Real,
    ) -> Option<Real> {
        let l = self.reach;
        let det_s = det / (l * l * l);
        let mut frob2 = 0.0;
        for c in 0..6 {
            for r in 0..6 {
                let x = if r < 3 { jac[(r, c)] / l } else { jac[(r, c)] };
                frob2 += x * x;
            }
        }
        if frob2 > 0.0 && det_s * det_s / frob2.powi(6) >= threshold * threshold {
            return None;
        }
        let m = self.singularity_measure_of(jac);
        (m < threshold).then_some(m)
    }

    /// [`Chain::singularity_below`] from the Jacobian at the flange (one
    /// already computed for something else).
    pub fn singularity_below_of(&self, jac: &Jacobian, threshold: Real) -> Option<Real> {
        let s = self.scaled_jacobian(jac);
        let n = self.dof();
        let k = n.min(6);
        if k > 0 {
            let frob2 = s.norm_squared();
            let det = if n >= 6 {
                (s * s.transpose()).determinant()
            } else {
                let jtj = s.transpose() * s;
                // The n×n leading block: the other columns are zero.
                leading_det(&jtj, n)
            };
            if frob2 > 0.0 && det > 0.0 && det / frob2.powi(k as i32) >= threshold * threshold {
                return None;
            }
        }
        let m = self.singularity_measure_of(jac);
        (m < threshold).then_some(m)
    }
}

/// Determinant of the leading n×n block of an 8×8 matrix (n < 8), by
/// Gaussian elimination with partial pivoting on a stack copy.
fn leading_det(m: &na::SMatrix<Real, MAX_JOINTS, MAX_JOINTS>, n: usize) -> Real {
    let mut a = *m;
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[(i, c)].abs().total_cmp(&a[(j, c)].abs()))
            .unwrap_or(c);
        if a[(p, c)] == 0.0 {
            return 0.0;
        }
        if p != c {
            a.swap_rows(p, c);
            det = -det;
        }
        det *= a[(c, c)];
        for r in c + 1..n {
            let f = a[(r, c)] / a[(c, c)];
            for k in c..n {
                a[(r, k)] -= f * a[(c, k)];
            }
        }
    }
    det
}
