//! Inverse dynamics by the recursive Newton–Euler algorithm, from the URDF
//! inertials, with gravity; and the check of joint efforts against the
//! URDF `<limit effort>`.
//!
//! Internally lengths are [mm] and masses [kg], so forces come out in
//! kg·mm/s² (= 10⁻³ N); the result is scaled once to [N·mm] for revolute
//! joints and [N] for prismatic ones.

use thiserror::Error;

use super::chain::{Chain, JointKind, JointVec, MAX_JOINTS};
use crate::math::{Iso3, Mat3, Real, Vec3};

/// Standard gravity [mm/s²].
pub const STANDARD_GRAVITY: Real = 9810.0;

/// kg·mm/s² → N.
const N_PER_KG_MM_S2: Real = 1e-3;

/// Reusable buffers of the recursion, so that it never allocates.
#[derive(Clone, Debug)]
pub struct DynamicsWorkspace {
    rot: [Mat3; MAX_JOINTS],
    pos: [Vec3; MAX_JOINTS],
    force: [Vec3; MAX_JOINTS],
    moment: [Vec3; MAX_JOINTS],
}

impl Default for DynamicsWorkspace {
    fn default() -> Self {
        DynamicsWorkspace {
            rot: [Mat3::identity(); MAX_JOINTS],
            pos: [Vec3::zeros(); MAX_JOINTS],
            force: [Vec3::zeros(); MAX_JOINTS],
            moment: [Vec3::zeros(); MAX_JOINTS],
        }
    }
}

/// A joint effort beyond what the URDF allows.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DynamicsError {
    #[error("joint `{joint}` needs {effort:.3} {unit}, beyond its limit {limit:.3} {unit}")]
    EffortLimit {
        joint: String,
        effort: Real,
        limit: Real,
        unit: &'static str,
    },
    #[error("expected {expected} joint values, got {got}")]
    WrongJointCount { expected: usize, got: usize },
}

impl Chain {
    /// Joint efforts [N·mm | N] producing accelerations `qdd` at positions
    /// `q` and speeds `qd`, with `gravity` [mm/s²] given in the base frame
    /// (e.g. `(0, 0, -9810)`).
    pub fn inverse_dynamics(
        &self,
        q: &[Real],
        qd: &[Real],
        qdd: &[Real],
        gravity: &Vec3,
        ws: &mut DynamicsWorkspace,
    ) -> JointVec {
        let n = self.dof().min(q.len()).min(qd.len()).min(qdd.len());
        self.rnea(
            n,
            |i| self.joints[i].child_in_parent(q[i]),
            qd,
            qdd,
            gravity,
            ws,
        )
    }

    /// [`Chain::inverse_dynamics`] from each body's frame in its parent
    /// body's frame at q (`joints_in_parent[i]` =
    /// `joints[i].child_in_parent(q[i])`, as the FK pass of the same q
    /// gives them: [`Chain::bodies_joints_flange_and_jacobian`]): bit for
    /// bit the same torques without the joints' trigonometry again.
    pub fn inverse_dynamics_of(
        &self,
        joints_in_parent: &[Iso3],
        qd: &[Real],
        qdd: &[Real],
        gravity: &Vec3,
        ws: &mut DynamicsWorkspace,
    ) -> JointVec {
        let n = self
            .dof()
            .min(joints_in_parent.len())
            .min(qd.len())
            .min(qdd.len());
        self.rnea(n, |i| joints_in_parent[i], qd, qdd, gravity, ws)
    }

    /// The recursion over the first `n` joints, `x(i)` the body frame `i +
    /// 1` in body `i`'s.
    #[inline]
    fn rnea(
        &self,
        n: usize,
        x: impl Fn(usize) -> Iso3,
        qd: &[Real],
        qdd: &[Real],
        gravity: &Vec3,
        ws: &mut DynamicsWorkspace,
    ) -> JointVec {
        let dof = self.dof();
        let mut tau = self.zero();
        // Forward: speeds and accelerations of each body, in its own frame.
        // The base accelerates upwards by −g, which adds gravity to every body.
        let mut omega = Vec3::zeros();
        let mut alpha = Vec3::zeros();
        let mut acc = -gravity;
        for i in 0..n {
            let j = &self.joints[i];
            let x = x(i);
            let r = x.rotation.to_rotation_matrix().into_inner();
            let p = x.translation.vector;
            let rt = r.transpose();
            let z = j.axis.into_inner();
            // Linear acceleration of the new origin, still in parent axes.
            let acc_parent = acc + alpha.cross(&p) + omega.cross(&omega.cross(&p));
            let omega_in = rt * omega;
            let alpha_in = rt * alpha;
            match j.kind {
                JointKind::Prismatic => {
                    omega = omega_in;
                    alpha = alpha_in;
                    acc = rt * acc_parent + omega.cross(&z) * (2.0 * qd[i]) + z * qdd[i];
                }
                JointKind::Revolute | JointKind::Continuous => {
                    omega = omega_in + z * qd[i];
                    alpha = alpha_in + omega_in.cross(&z) * qd[i] + z * qdd[i];
                    acc = rt * acc_parent;
                }
            }
            let body = &self.bodies[i + 1].inertial;
            let c = body.com;
            let acc_c = acc + alpha.cross(&c) + omega.cross(&omega.cross(&c));
            ws.rot[i] = r;
            ws.pos[i] = p;
            ws.force[i] = acc_c * body.mass;
            ws.moment[i] = body.inertia * alpha + omega.cross(&(body.inertia * omega));
        }
        // Backward: what each joint transmits to the body after it.
        let mut f_next = Vec3::zeros();
        let mut n_next = Vec3::zeros();
        for i in (0..n).rev() {
            let c = self.bodies[i + 1].inertial.com;
            // The child's wrench, turned into this body's axes.
            let (f_child, n_child, p_child) = if i + 1 < dof {
                (
                    ws.rot[i + 1] * f_next,
                    ws.rot[i + 1] * n_next,
                    ws.pos[i + 1],
                )
            } else {
                (Vec3::zeros(), Vec3::zeros(), Vec3::zeros())
            };
            let f = ws.force[i] + f_child;
            let m = ws.moment[i] + n_child + c.cross(&ws.force[i]) + p_child.cross(&f_child);
            let z = self.joints[i].axis.into_inner();
            tau[i] = N_PER_KG_MM_S2
                * match self.joints[i].kind {
                    JointKind::Prismatic => f.dot(&z),
                    JointKind::Revolute | JointKind::Continuous => m.dot(&z),
                };
            f_next = f;
            n_next = m;
        }
        tau
    }

    /// Efforts needed just to hold the arm still at `q` against `gravity`.
    pub fn gravity_torques(
        &self,
        q: &[Real],
        gravity: &Vec3,
        ws: &mut DynamicsWorkspace,
    ) -> JointVec {
        let zero = [0.0; MAX_JOINTS];
        self.inverse_dynamics(q, &zero[..self.dof()], &zero[..self.dof()], gravity, ws)
    }

    /// `Ok` when every effort is within its joint's URDF limit (joints
    /// without one are not checked); otherwise the first joint beyond.
    pub fn check_efforts(&self, tau: &[Real]) -> Result<(), DynamicsError> {
        if tau.len() != self.dof() {
            return Err(DynamicsError::WrongJointCount {
                expected: self.dof(),
                got: tau.len(),
            });
        }
        for (j, &t) in self.joints.iter().zip(tau) {
            if let Some(limit) = j.limits.effort {
                if t.abs() > limit {
                    return Err(DynamicsError::EffortLimit {
                        joint: j.name.clone(),
                        effort: t,
                        limit,
                        unit: if j.kind.is_prismatic() { "N" } else { "N·mm" },
                    });
                }
            }
        }
        Ok(())
    }
}
